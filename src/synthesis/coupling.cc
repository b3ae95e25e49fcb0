#include "headmotion/synthesis/coupling.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "headmotion/core/parallel.h"
#include "synthesis/rotation.h"

namespace headmotion::synthesis {

namespace {

// Centred moving average over `window` frames (odd), over the frames that exist at the ends.
// Column `col` of a frames x `stride` row-major array, in place.
void BoxSmoothColumn(std::vector<double>& x, size_t stride, size_t col, int64_t window) {
  const auto n = static_cast<int64_t>(x.size() / stride);
  const int64_t half = std::max<int64_t>(0, window / 2);
  std::vector<double> prefix(static_cast<size_t>(n) + 1, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    prefix[static_cast<size_t>(i) + 1] =
        prefix[static_cast<size_t>(i)] + x[static_cast<size_t>(i) * stride + col];
  }
  for (int64_t i = 0; i < n; ++i) {
    const int64_t a = std::max<int64_t>(0, i - half), b = std::min(n, i + half + 1);
    x[static_cast<size_t>(i) * stride + col] =
        (prefix[static_cast<size_t>(b)] - prefix[static_cast<size_t>(a)]) /
        static_cast<double>(b - a);
  }
}

// Mean 0 and standard deviation 1 over the rows with use[i] (all when empty); a constant
// column becomes 0.
void Standardize(std::vector<double>& x, size_t stride, size_t col,
                 const std::vector<uint8_t>& use) {
  const size_t n = x.size() / stride;
  double sum = 0.0, sum2 = 0.0, count = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!use.empty() && use[i] == 0) continue;
    const double v = x[i * stride + col];
    sum += v;
    sum2 += v * v;
    count += 1.0;
  }
  const double mean = count > 0.0 ? sum / count : 0.0;
  const double var = count > 1.0 ? std::max(0.0, sum2 / count - mean * mean) : 0.0;
  const double inv = var > 1e-18 ? 1.0 / std::sqrt(var) : 0.0;
  for (size_t i = 0; i < n; ++i) x[i * stride + col] = (x[i * stride + col] - mean) * inv;
}

int64_t WindowFrames(double smooth_s, double step_s) {
  return std::max<int64_t>(1, std::llround(smooth_s / step_s)) | 1;
}

// Central difference of column `col` into column `out` (one-sided at the ends).
void Derive(std::vector<double>& x, size_t stride, size_t col, size_t out, double step_s) {
  const size_t n = x.size() / stride;
  if (n < 2) {
    for (size_t i = 0; i < n; ++i) x[i * stride + out] = 0.0;
    return;
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
    x[i * stride + out] =
        (x[b * stride + col] - x[a * stride + col]) / (static_cast<double>(b - a) * step_s);
  }
}

// The motion columns of one take (frames x kMotion) and which frames have a velocity.
std::vector<double> MotionColumns(const database::Database& db, size_t take, double smooth_s,
                                  std::vector<uint8_t>& valid) {
  const database::TakeInfo& info = db.take(take);
  const auto n = static_cast<size_t>(info.frame_count);
  constexpr size_t kStride = CouplingModel::kMotion;
  const Eigen::Quaterniond neutral = info.neutral.rotation.cast<double>();
  std::vector<Eigen::Vector3d> phi(n, Eigen::Vector3d::Zero());
  std::vector<uint8_t> has(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!db.has_motion(take, static_cast<int64_t>(i))) continue;
    phi[i] = RelativeTo(db.pose(take, static_cast<int64_t>(i)).rotation.cast<double>(), neutral);
    has[i] = 1;
  }
  std::vector<double> x(n * kStride, 0.0);
  valid.assign(n, 0);
  const double step = info.frame_step_s;
  for (size_t i = 1; i + 1 < n; ++i) {
    if (has[i - 1] == 0 || has[i + 1] == 0) continue;
    const Eigen::Vector3d w = (phi[i + 1] - phi[i - 1]) / (2.0 * step);
    for (size_t a = 0; a < 3; ++a) x[i * kStride + a] = w[static_cast<Eigen::Index>(a)];
    x[i * kStride + 3] = w.norm();
    valid[i] = 1;
  }
  const int64_t window = WindowFrames(smooth_s, step);
  for (size_t c = 0; c < kStride; ++c) {
    BoxSmoothColumn(x, kStride, c, window);
    Standardize(x, kStride, c, valid);
  }
  return x;
}

}  // namespace

std::vector<double> CouplingSpeechColumns(std::span<const double> f0_hz,
                                          std::span<const double> intensity_db, double step_s,
                                          double smooth_s) {
  constexpr size_t kStride = CouplingModel::kSpeech;
  const size_t n = std::min(f0_hz.size(), intensity_db.size());
  std::vector<double> x(n * kStride, 0.0);
  // log F0 linear through unvoiced stretches, held at the ends; voicing 0/1.
  std::optional<size_t> last;
  for (size_t i = 0; i < n; ++i) {
    x[i * kStride + 1] = intensity_db[i];
    if (!(f0_hz[i] > 0.0)) continue;
    x[i * kStride + 4] = 1.0;
    x[i * kStride] = std::log(f0_hz[i]);
    const size_t from = last ? *last + 1 : 0;
    for (size_t j = from; j < i; ++j) {
      const double u = last ? static_cast<double>(j - *last) / static_cast<double>(i - *last) : 1.0;
      x[j * kStride] = last ? (1.0 - u) * x[*last * kStride] + u * x[i * kStride] : x[i * kStride];
    }
    last = i;
  }
  if (last) {
    for (size_t j = *last + 1; j < n; ++j) x[j * kStride] = x[*last * kStride];
  }
  const int64_t window = WindowFrames(smooth_s, step_s);
  for (size_t c : {0, 1, 4}) BoxSmoothColumn(x, kStride, c, window);
  Derive(x, kStride, 0, 2, step_s);
  Derive(x, kStride, 1, 3, step_s);
  for (size_t c = 0; c < kStride; ++c) Standardize(x, kStride, c, {});
  return x;
}

CouplingModel CouplingModel::Fit(const database::Database& db, double smooth_s) {
  CouplingModel model;
  model.smooth_s_ = smooth_s;
  constexpr int kIn = kSpeech + 1;
  using Gram = Eigen::Matrix<double, kIn, kIn>;
  using Cross = Eigen::Matrix<double, kIn, kMotion>;
  // Per take (in parallel): its normal equations and its segments' descriptors; summed in
  // take order, so the model does not depend on the number of threads.
  struct Part {
    Gram xtx = Gram::Zero();
    Cross xty = Cross::Zero();
    double rows = 0.0;
  };
  std::vector<Part> parts(db.take_count());
  model.recorded_.assign(db.segment_count() * kDescriptor, 0.0f);
  ParallelFor(db.take_count(), 0, [&](size_t t) {
    const database::TakeInfo& info = db.take(t);
    if (info.motion_frames == 0) return;
    Part& part = parts[t];
    std::vector<uint8_t> valid;
    const std::vector<double> y = MotionColumns(db, t, smooth_s, valid);
    const auto n = static_cast<size_t>(info.frame_count);
    std::vector<double> f0(n), intensity(n);
    for (size_t i = 0; i < n; ++i) {
      f0[i] = db.f0_hz(t, static_cast<int64_t>(i));
      intensity[i] = db.intensity_db(t, static_cast<int64_t>(i));
    }
    const std::vector<double> x = CouplingSpeechColumns(f0, intensity, info.frame_step_s, smooth_s);
    for (size_t i = 0; i < n; ++i) {
      if (valid[i] == 0) continue;
      Eigen::Matrix<double, kIn, 1> xi;
      xi[0] = 1.0;
      for (int c = 0; c < kSpeech; ++c) xi[c + 1] = x[i * kSpeech + static_cast<size_t>(c)];
      Eigen::Matrix<double, 1, kMotion> yi;
      for (int c = 0; c < kMotion; ++c) yi[c] = y[i * kMotion + static_cast<size_t>(c)];
      part.xtx.selfadjointView<Eigen::Lower>().rankUpdate(xi);
      part.xty += xi * yi;
      part.rows += 1.0;
    }
    for (int64_t s = info.first_segment; s < info.first_segment + info.segment_count; ++s) {
      const database::SegmentRecord rec = db.segment(static_cast<size_t>(s));
      Describe(y, rec.begin, rec.end, &model.recorded_[static_cast<size_t>(s) * kDescriptor]);
    }
  });
  Gram xtx = Gram::Zero();
  Cross xty = Cross::Zero();
  double rows = 0.0;
  for (const Part& part : parts) {
    xtx += part.xtx;
    xty += part.xty;
    rows += part.rows;
  }
  xtx = xtx.selfadjointView<Eigen::Lower>();
  if (rows < 10.0 * kIn) return model;
  const Gram gram = xtx;
  const double ridge = 1e-3 * rows;
  for (int c = 1; c < kIn; ++c) xtx(c, c) += ridge;
  const Cross w = xtx.ldlt().solve(xty);
  model.weights_.assign(w.data(), w.data() + w.size());  // Column-major: [motion][speech].
  // The RMS of each motion column's prediction over the frames; a column predicted at less
  // than kUsedShare of the largest (a turn's side, with the mirrored takes) is left out.
  std::array<double, kMotion> rms{};
  double most = 0.0;
  for (int m = 0; m < kMotion; ++m) {
    rms[static_cast<size_t>(m)] = std::sqrt(std::max(0.0, w.col(m).dot(gram * w.col(m)) / rows));
    most = std::max(most, rms[static_cast<size_t>(m)]);
  }
  for (int m = 0; m < kMotion; ++m) {
    model.used_[static_cast<size_t>(m)] =
        most > 0.0 && rms[static_cast<size_t>(m)] >= kUsedShare * most;
  }
  model.fitted_ = true;
  return model;
}

std::span<const float> CouplingModel::Recorded(int64_t segment) const {
  return {recorded_.data() + static_cast<size_t>(segment) * kDescriptor,
          static_cast<size_t>(kDescriptor)};
}

std::vector<double> CouplingModel::PredictFrames(std::span<const double> speech) const {
  const size_t n = speech.size() / kSpeech;
  std::vector<double> y(n * kMotion, 0.0);
  if (!fitted_) return y;
  constexpr size_t kIn = kSpeech + 1;
  for (size_t i = 0; i < n; ++i) {
    for (size_t m = 0; m < kMotion; ++m) {
      double v = weights_[m * kIn];
      for (size_t c = 0; c < kSpeech; ++c) v += weights_[m * kIn + c + 1] * speech[i * kSpeech + c];
      y[i * kMotion + m] = v;
    }
  }
  return y;
}

void CouplingModel::Describe(std::span<const double> motion, int64_t begin, int64_t end,
                             float* out) {
  const auto n = static_cast<int64_t>(motion.size() / kMotion);
  begin = std::clamp<int64_t>(begin, 0, n);
  end = std::clamp<int64_t>(end, begin, n);
  const int64_t length = end - begin;
  for (int w = 0; w < kWindows; ++w) {
    int64_t a = begin + length * w / kWindows, b = begin + length * (w + 1) / kWindows;
    if (b <= a) b = std::min(n, a + 1);
    for (int m = 0; m < kMotion; ++m) {
      double sum = 0.0;
      for (int64_t i = a; i < b; ++i) sum += motion[static_cast<size_t>(i * kMotion + m)];
      out[w * kMotion + m] = b > a ? static_cast<float>(sum / static_cast<double>(b - a)) : 0.0f;
    }
  }
}

std::vector<float> CouplingModel::Predict(const prosody::Segmentation& segmentation,
                                          std::span<const double> intensity_db) const {
  const prosody::CleanPitch& pitch = segmentation.pitch();
  std::vector<double> f0(static_cast<size_t>(pitch.size()));
  for (int64_t i = 0; i < pitch.size(); ++i) f0[static_cast<size_t>(i)] = pitch.f0_hz(i);
  const std::vector<double> speech =
      CouplingSpeechColumns(f0, intensity_db, segmentation.step_s(), smooth_s_);
  const std::vector<double> y = PredictFrames(speech);
  std::vector<float> out(segmentation.segments().size() * kDescriptor, 0.0f);
  for (size_t s = 0; s < segmentation.segments().size(); ++s) {
    const prosody::Segment& seg = segmentation.segments()[s];
    Describe(y, seg.begin, seg.end, &out[s * kDescriptor]);
  }
  return out;
}

double CouplingModel::Agreement(std::span<const float> predicted,
                                std::span<const float> recorded) const {
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (size_t i = 0; i < predicted.size() && i < recorded.size(); ++i) {
    if (!used_[i % kMotion]) continue;
    ab += static_cast<double>(predicted[i]) * recorded[i];
    aa += static_cast<double>(predicted[i]) * predicted[i];
    bb += static_cast<double>(recorded[i]) * recorded[i];
  }
  return aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
}

}  // namespace headmotion::synthesis
