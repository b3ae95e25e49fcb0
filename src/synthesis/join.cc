#include "headmotion/synthesis/join.h"

#include <algorithm>
#include <cmath>

#include "headmotion/core/random.h"
#include "synthesis/rotation.h"

namespace headmotion::synthesis {

namespace {

int64_t FramesOf(double seconds, double step_s) {
  return std::max<int64_t>(1, std::llround(seconds / step_s));
}

// Three passes of a running mean approximate a Gaussian of `sigma` frames; ends clamp.
void GaussianLowPass(std::vector<Eigen::Vector3d>& v, double sigma) {
  if (v.size() < 2 || sigma <= 0.0) return;
  const auto half =
      static_cast<int64_t>(std::lround(0.5 * (std::sqrt(4.0 * sigma * sigma + 1.0) - 1.0)));
  if (half < 1) return;
  const auto n = static_cast<int64_t>(v.size());
  std::vector<Eigen::Vector3d> tmp(v.size());
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    auto at = [&](int64_t i) -> const Eigen::Vector3d& {
      return v[static_cast<size_t>(std::clamp<int64_t>(i, 0, n - 1))];
    };
    for (int64_t i = -half; i <= half; ++i) sum += at(i);
    const double scale = 1.0 / static_cast<double>(2 * half + 1);
    for (int64_t i = 0; i < n; ++i) {
      tmp[static_cast<size_t>(i)] = sum * scale;
      sum += at(i + half + 1) - at(i - half);
    }
    v.swap(tmp);
  }
}

}  // namespace

Placement SegmentPlacement(const database::Database& db, int64_t segment, int64_t begin,
                           int64_t end) {
  const database::SegmentRecord rec = db.segment(static_cast<size_t>(segment));
  return {.begin = begin,
          .end = end,
          .segment = segment,
          .take = rec.take,
          .source_begin = rec.begin,
          .source_end = rec.end};
}

MotionCurve RecordedMotion(const database::Database& db, int64_t take, int64_t source_begin,
                           int64_t source_end, int64_t length) {
  HM_ASSERT(source_end > source_begin && length >= 1);
  const auto t = static_cast<size_t>(take);
  const database::TakeInfo& info = db.take(t);
  const Eigen::Quaterniond neutral = info.neutral.rotation.cast<double>();
  const Eigen::Vector3d neutral_pos = info.neutral.translation.cast<double>();
  MotionCurve m;
  m.step_s = db.build().params.pitch.time_step_s;
  m.first_time_s = db.time_s(t, source_begin);
  const int64_t src_len = source_end - source_begin;
  m.phi.resize(static_cast<size_t>(length));
  m.position.resize(static_cast<size_t>(length));
  for (int64_t i = 0; i < length; ++i) {
    const double src = length == 1 ? 0.0
                                   : static_cast<double>(i) * static_cast<double>(src_len - 1) /
                                         static_cast<double>(length - 1);
    const auto i0 = std::min<int64_t>(static_cast<int64_t>(std::floor(src)), src_len - 1);
    const int64_t i1 = std::min<int64_t>(i0 + 1, src_len - 1);
    const double u = src - static_cast<double>(i0);
    const database::Pose a = db.pose(t, source_begin + i0);
    const database::Pose b = db.pose(t, source_begin + i1);
    const Eigen::Quaterniond q =
        a.rotation.cast<double>().slerp(u, b.rotation.cast<double>()).normalized();
    m.phi[static_cast<size_t>(i)] = RelativeTo(q, neutral);
    m.position[static_cast<size_t>(i)] =
        info.has_translation ? Eigen::Vector3d((1.0 - u) * a.translation.cast<double>() +
                                               u * b.translation.cast<double>() - neutral_pos)
                             : Eigen::Vector3d::Zero();
  }
  return m;
}

MotionCurve SegmentMotion(const database::Database& db, int64_t segment, int64_t length) {
  const Placement p = SegmentPlacement(db, segment, 0, length);
  return RecordedMotion(db, p.take, p.source_begin, p.source_end, length);
}

int64_t RecordedRun(const database::Database& db, int64_t take, int64_t frame, int direction,
                    int64_t limit) {
  const auto t = static_cast<size_t>(take);
  const int64_t frames = db.take(t).frame_count;
  int64_t n = 0;
  for (int64_t f = direction < 0 ? frame - 1 : frame; n < limit && f >= 0 && f < frames;
       f += direction < 0 ? -1 : 1) {
    if (!db.has_motion(t, f)) break;
    ++n;
  }
  return n;
}

IdleSway::IdleSway(const database::Database& db, const JoinParams& params, uint64_t seed,
                   std::vector<int64_t> takes, double rate)
    : db_(&db),
      params_(params),
      takes_(std::move(takes)),
      rate_(rate),
      rng_(seed ^ 0x1d1e5a7f00d5eedULL),
      step_(db.build().params.pitch.time_step_s),
      piece_(FramesOf(params.idle_piece_s, step_)),
      exhausted_(params.idle_amplitude == 0.0) {}

bool IdleSway::NextPiece() {
  const database::Database& db = *db_;
  const double sigma = params_.idle_sigma_s / step_;
  const auto pad = static_cast<int64_t>(std::ceil(3.0 * sigma));
  // A stretch of recorded motion without gaps; shorter pieces when none is found.
  int64_t take = -1, start = 0;
  for (int64_t len = piece_; len >= 8 && take < 0; len /= 2) {
    for (int attempt = 0; attempt < 32 && take < 0; ++attempt) {
      const auto t = takes_.empty() ? static_cast<int64_t>(rng_.Below(db.take_count()))
                                    : takes_[rng_.Below(takes_.size())];
      const database::TakeInfo& info = db.take(static_cast<size_t>(t));
      if (info.frame_count < len) continue;
      const auto s =
          static_cast<int64_t>(rng_.Below(static_cast<uint64_t>(info.frame_count - len + 1)));
      bool complete = true;
      for (int64_t i = s; i < s + len && complete; ++i) {
        complete = db.has_motion(static_cast<size_t>(t), i);
      }
      if (complete) {
        take = t;
        start = s;
        piece_ = len;
      }
    }
  }
  if (take < 0) return false;  // No motion to sway with: the head stays neutral.
  const database::TakeInfo& info = db.take(static_cast<size_t>(take));
  const Eigen::Quaterniond neutral = info.neutral.rotation.cast<double>();
  const Eigen::Vector3d neutral_pos = info.neutral.translation.cast<double>();
  phi_.clear();
  pos_.clear();
  // Padded by the filter's reach where the take has motion, so the ends are not flattened.
  int64_t lo = start, hi = start + piece_;
  while (lo > 0 && start - lo < pad && db.has_motion(static_cast<size_t>(take), lo - 1)) --lo;
  while (hi < info.frame_count && hi - start - piece_ < pad &&
         db.has_motion(static_cast<size_t>(take), hi)) {
    ++hi;
  }
  for (int64_t i = lo; i < hi; ++i) {
    const database::Pose p = db.pose(static_cast<size_t>(take), i);
    phi_.push_back(RelativeTo(p.rotation.cast<double>(), neutral));
    pos_.push_back(info.has_translation ? Eigen::Vector3d(p.translation.cast<double>() - neutral_pos)
                                        : Eigen::Vector3d::Zero());
  }
  GaussianLowPass(phi_, sigma);
  GaussianLowPass(pos_, sigma);
  // Each piece starts where the previous one ended; the offset this needs fades out over
  // half the piece, slowly enough to stay a sway.
  offset_ = start - lo;
  const Eigen::Vector3d p0 = params_.idle_amplitude * phi_[static_cast<size_t>(offset_)];
  const Eigen::Vector3d x0 = params_.idle_amplitude * pos_[static_cast<size_t>(offset_)];
  d_phi_ = started_ ? Eigen::Vector3d(last_phi_ - p0) : Eigen::Vector3d::Zero();
  d_pos_ = started_ ? Eigen::Vector3d(last_pos_ - x0) : Eigen::Vector3d::Zero();
  fade_ = std::max(1.0, 0.5 * static_cast<double>(piece_));
  index_ = 0;
  position_ = 0.0;
  length_ = piece_;
  return true;
}

void IdleSway::Next(Eigen::Vector3d& phi, Eigen::Vector3d& position) {
  if (!exhausted_ && index_ >= length_) exhausted_ = !NextPiece();
  if (exhausted_) {
    phi.setZero();
    position.setZero();
    return;
  }
  if (rate_ != 1.0) {
    // The piece played faster or slower: linear between its frames; the offset to the
    // previous piece fades over the same played frames.
    const double at = static_cast<double>(offset_) + position_;
    const auto i0 = std::min(static_cast<size_t>(at), phi_.size() - 1);
    const size_t i1 = std::min(i0 + 1, phi_.size() - 1);
    const double u = at - static_cast<double>(i0);
    const double g = RaisedCosineDecay(position_ / fade_);
    phi = params_.idle_amplitude * ((1.0 - u) * phi_[i0] + u * phi_[i1]) + g * d_phi_;
    position = params_.idle_amplitude * ((1.0 - u) * pos_[i0] + u * pos_[i1]) + g * d_pos_;
    last_phi_ = phi;
    last_pos_ = position;
    started_ = true;
    position_ += rate_;
    index_ = static_cast<int64_t>(std::ceil(position_ - 1e-9));
    return;
  }
  const auto src = static_cast<size_t>(offset_ + index_);
  const double g = RaisedCosineDecay(static_cast<double>(index_) / fade_);
  phi = params_.idle_amplitude * phi_[src] + g * d_phi_;
  position = params_.idle_amplitude * pos_[src] + g * d_pos_;
  last_phi_ = phi;
  last_pos_ = position;
  started_ = true;
  ++index_;
}

size_t IdleSway::memory_bytes() const {
  return (phi_.capacity() + pos_.capacity()) * sizeof(Eigen::Vector3d);
}

MotionCurve IdleMotion(const database::Database& db, int64_t frames, double first_time_s,
                       const JoinParams& params, uint64_t seed, const std::vector<int64_t>& takes,
                       double rate) {
  MotionCurve curve;
  curve.step_s = db.build().params.pitch.time_step_s;
  curve.first_time_s = first_time_s;
  const auto n = static_cast<size_t>(std::max<int64_t>(frames, 0));
  curve.phi.resize(n);
  curve.position.resize(n);
  IdleSway sway(db, params, seed, takes, rate);
  for (size_t k = 0; k < n; ++k) sway.Next(curve.phi[k], curve.position[k]);
  return curve;
}

void PlacePhrase(const database::Database& db, const std::vector<Placement>& placements,
                 const JoinParams& params, int64_t fade_limit, MotionCurve& curve,
                 std::vector<int64_t>* seams) {
  if (placements.empty()) return;
  const double step = curve.step_s;
  const double drift_frames = std::max(1.0, params.drift_time_s / step);
  const int64_t end = placements.back().end;
  HM_ASSERT(placements.front().begin >= 0 && end <= curve.size());
  const Eigen::Vector3d before_phi = curve.phi[static_cast<size_t>(end - 1)];
  const Eigen::Vector3d before_pos = curve.position[static_cast<size_t>(end - 1)];
  const Placement* previous = nullptr;
  for (const Placement& pl : placements) {
    const int64_t length = pl.end - pl.begin;
    HM_ASSERT(length >= 1);
    const MotionCurve m = RecordedMotion(db, pl.take, pl.source_begin, pl.source_end, length);
    Eigen::Vector3d d_phi = Eigen::Vector3d::Zero(), d_pos = Eigen::Vector3d::Zero();
    if (pl.begin > 0) {
      const auto prev = static_cast<size_t>(pl.begin - 1);
      const Eigen::Vector3d step_phi =
          length > 1 ? Eigen::Vector3d(m.phi[1] - m.phi[0]) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d step_pos =
          length > 1 ? Eigen::Vector3d(m.position[1] - m.position[0]) : Eigen::Vector3d::Zero();
      d_phi = curve.phi[prev] + step_phi - m.phi[0];
      d_pos = curve.position[prev] + step_pos - m.position[0];
    }
    for (int64_t i = 0; i < length; ++i) {
      const double g = RaisedCosineDecay(static_cast<double>(i) / drift_frames);
      const auto k = static_cast<size_t>(pl.begin + i);
      curve.phi[k] = m.phi[static_cast<size_t>(i)] + g * d_phi;
      curve.position[k] = m.position[static_cast<size_t>(i)] + g * d_pos;
    }
    const bool continues =
        previous != nullptr && previous->take == pl.take && previous->source_end == pl.source_begin;
    if (seams != nullptr && !continues) seams->push_back(pl.begin);
    previous = &pl;
  }
  // Fade back into what the curve held after the phrase.
  const Eigen::Vector3d d_phi = curve.phi[static_cast<size_t>(end - 1)] - before_phi;
  const Eigen::Vector3d d_pos = curve.position[static_cast<size_t>(end - 1)] - before_pos;
  const double fade = std::max(1.0, params.idle_blend_s / step);
  const int64_t stop =
      std::min<int64_t>({curve.size(), fade_limit, end + static_cast<int64_t>(std::ceil(fade))});
  for (int64_t f = end; f < stop; ++f) {
    const double g = RaisedCosineDecay(static_cast<double>(f - end + 1) / fade);
    curve.phi[static_cast<size_t>(f)] += g * d_phi;
    curve.position[static_cast<size_t>(f)] += g * d_pos;
  }
  if (seams != nullptr && end < curve.size()) seams->push_back(end);
}

void SmoothSeams(const std::vector<int64_t>& seams, const JoinParams& params, MotionCurve& curve) {
  const double w = std::max(1.0, params.seam_smooth_s / curve.step_s);
  const double sigma = 0.5 * w;
  const auto radius = static_cast<int64_t>(std::ceil(3.0 * sigma));
  std::vector<double> kernel;
  double sum = 0.0;
  for (int64_t r = -radius; r <= radius; ++r) {
    kernel.push_back(std::exp(-0.5 * static_cast<double>(r * r) / (sigma * sigma)));
    sum += kernel.back();
  }
  for (double& k : kernel) k /= sum;
  const int64_t n = curve.size();
  const auto reach = static_cast<int64_t>(std::ceil(2.0 * w));
  std::vector<Eigen::Vector3d> phi, pos;
  for (int64_t s : seams) {
    const int64_t lo = std::max<int64_t>(0, s - reach), hi = std::min<int64_t>(n, s + reach);
    if (hi <= lo) continue;
    phi.assign(static_cast<size_t>(hi - lo), Eigen::Vector3d::Zero());
    pos.assign(static_cast<size_t>(hi - lo), Eigen::Vector3d::Zero());
    for (int64_t f = lo; f < hi; ++f) {
      for (int64_t r = -radius; r <= radius; ++r) {
        const auto src = static_cast<size_t>(std::clamp<int64_t>(f + r, 0, n - 1));
        const double k = kernel[static_cast<size_t>(r + radius)];
        phi[static_cast<size_t>(f - lo)] += k * curve.phi[src];
        pos[static_cast<size_t>(f - lo)] += k * curve.position[src];
      }
    }
    for (int64_t f = lo; f < hi; ++f) {
      // Seam between frames s - 1 and s: the weight peaks there and falls to 0 at the reach.
      const double d = std::abs(static_cast<double>(f) + 0.5 - static_cast<double>(s));
      const double b = std::max(0.0, 1.0 - d / static_cast<double>(reach));
      const auto k = static_cast<size_t>(f);
      curve.phi[k] = (1.0 - b) * curve.phi[k] + b * phi[static_cast<size_t>(f - lo)];
      curve.position[k] = (1.0 - b) * curve.position[k] + b * pos[static_cast<size_t>(f - lo)];
    }
  }
}

motion::HeadTrack ToOutput(const MotionCurve& curve, double duration_s,
                           const OutputParams& params) {
  return ToOutputFrames(curve, 0, std::max<int64_t>(1, std::llround(duration_s * params.fps)),
                        params);
}

motion::HeadTrack ToOutputFrames(const MotionCurve& curve, int64_t first, int64_t count,
                                 const OutputParams& params) {
  motion::HeadTrack track;
  track.fps = params.fps;
  track.start_time_s = static_cast<double>(first) / params.fps;
  track.info.format = "headmotion";
  const auto frames = static_cast<size_t>(std::max<int64_t>(count, 0));
  track.rotations.resize(frames, Eigen::Quaterniond::Identity());
  if (params.translation) track.translations_m.assign(frames, Eigen::Vector3d::Zero());
  if (params.still || curve.size() == 0) return track;
  const int64_t n = curve.size();
  for (size_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(first + static_cast<int64_t>(k)) / params.fps;
    const double src =
        std::clamp((t - curve.first_time_s) / curve.step_s, 0.0, static_cast<double>(n - 1));
    const auto i0 = std::min<int64_t>(static_cast<int64_t>(std::floor(src)), n - 1);
    const int64_t i1 = std::min<int64_t>(i0 + 1, n - 1);
    const double u = src - static_cast<double>(i0);
    const Eigen::Vector3d phi =
        (1.0 - u) * curve.phi[static_cast<size_t>(i0)] + u * curve.phi[static_cast<size_t>(i1)];
    track.rotations[k] = ExpRotation(params.intensity * phi);
    if (params.translation) {
      track.translations_m[k] =
          params.intensity * ((1.0 - u) * curve.position[static_cast<size_t>(i0)] +
                              u * curve.position[static_cast<size_t>(i1)]);
    }
  }
  return track;
}

}  // namespace headmotion::synthesis
