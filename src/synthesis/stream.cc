#include "headmotion/synthesis/stream.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <optional>
#include <string>
#include <unordered_map>

#include "headmotion/core/random.h"
#include "headmotion/core/text.h"
#include "headmotion/prosody/features.h"
#include "headmotion/prosody/segmentation.h"
#include "headmotion/synthesis/join.h"
#include "headmotion/synthesis/matching.h"
#include "headmotion/synthesis/path.h"
#include "synthesis/rotation.h"

namespace headmotion::synthesis {

namespace {

using Eigen::Vector3d;

// How far a candidate may start from the frame the playing recording has reached and still
// count as its continuation (the consecutive bonus): the input's segments are not as long as
// the recorded ones, so the recording runs ahead of or behind its own segment boundaries.
constexpr double kContinueToleranceS = 0.1;
// A chosen recording is played faster or slower, within these rates, so that its voiced part
// ends where the input's does and its tail where the input's next onset is, as far as the
// lookahead shows them (the batch synthesis resamples each segment to the input's length).
constexpr double kMinRate = 0.6;
constexpr double kMaxRate = 1.7;
// The rate follows its target through a one-pole filter of this time constant (s), so that
// the motion's velocity does not jump.
constexpr double kRateSmoothingS = 0.15;
// Bins of the online range histogram per octave (0.1 semitone).
constexpr double kRangeBinsPerOctave = 120.0;
// The online range is re-estimated every this many frames.
constexpr int64_t kRangeUpdateFrames = 30;

// The plausible F0 range of prosody::EstimateRange, from the voiced F0 heard so far: the same
// quantiles, margin and median limit, from a histogram of log F0.
class OnlineRange {
 public:
  explicit OnlineRange(const prosody::SegmentationParams& params) : params_(params) {
    lo_ = std::log2(params.absolute_floor_hz);
    const double hi = std::log2(params.absolute_ceiling_hz);
    bins_.assign(static_cast<size_t>(std::ceil((hi - lo_) * kRangeBinsPerOctave)) + 1, 0);
    Update();
  }

  void Add(double f0_hz) {
    if (!(f0_hz >= params_.absolute_floor_hz && f0_hz <= params_.absolute_ceiling_hz)) return;
    const auto bin = static_cast<size_t>((std::log2(f0_hz) - lo_) * kRangeBinsPerOctave);
    ++bins_[std::min(bin, bins_.size() - 1)];
    ++count_;
  }

  void Update() {
    prosody::PitchRange r{params_.absolute_floor_hz, params_.absolute_ceiling_hz};
    if (count_ >= params_.min_range_frames) {
      const double median = Quantile(0.5);
      const double lo =
          std::max(Quantile(params_.range_low_quantile) - params_.range_margin_octaves,
                   median - params_.range_median_octaves);
      const double hi =
          std::min(Quantile(params_.range_high_quantile) + params_.range_margin_octaves,
                   median + params_.range_median_octaves);
      r.floor_hz = std::max(r.floor_hz, std::exp2(lo));
      r.ceiling_hz = std::min(r.ceiling_hz, std::exp2(hi));
    }
    if (params_.floor_hz > 0.0) r.floor_hz = params_.floor_hz;
    if (params_.ceiling_hz > 0.0) r.ceiling_hz = params_.ceiling_hz;
    if (r.floor_hz < r.ceiling_hz) range_ = r;
  }

  const prosody::PitchRange& range() const { return range_; }

 private:
  // The q quantile of log2 F0, linear within a bin.
  double Quantile(double q) const {
    const double target = q * static_cast<double>(count_);
    int64_t below = 0;
    for (size_t b = 0; b < bins_.size(); ++b) {
      if (static_cast<double>(below + bins_[b]) >= target && bins_[b] > 0) {
        const double u = (target - static_cast<double>(below)) / static_cast<double>(bins_[b]);
        return lo_ + (static_cast<double>(b) + std::clamp(u, 0.0, 1.0)) / kRangeBinsPerOctave;
      }
      below += bins_[b];
    }
    return lo_ + static_cast<double>(bins_.size()) / kRangeBinsPerOctave;
  }

  prosody::SegmentationParams params_;
  double lo_ = 0.0;
  std::vector<int64_t> bins_;
  int64_t count_ = 0;
  prosody::PitchRange range_;
};

// One cleaned frame.
struct CleanFrame {
  double f0_hz = 0.0;  // 0 = unvoiced.
  uint8_t flags = 0;   // prosody::FrameFlag bits.
};

// prosody::CleanTrack on a sliding window of raw frames: frame j is cleaned with the frames
// from j - back to the newest, which it treats as the end of the track, and the range of the
// moment. `back` covers the outlier window and a gap and a blip before the frame, so that
// only the lookahead limits what the cleaning knows.
class WindowCleaner {
 public:
  WindowCleaner(const prosody::SegmentationParams& params, double step_s)
      : params_(params), step_(step_s) {
    back_ = prosody::FramesOf(params.outlier_window_s, step_s) +
            prosody::FramesOf(params.max_gap_s, step_s) +
            prosody::FramesOf(params.min_voiced_s, step_s) + 2;
    pad_ =
        static_cast<size_t>(std::max<int64_t>(1, prosody::FramesOf(params.min_voiced_s, step_s)));
  }

  void Add(const pitch::PitchFrame& frame) { raw_.push_back(frame); }

  // Cleans the window [first(), last()] with `range`, first dropping the frames before
  // keep_after - back; at_end: the newest frame is the last of the stream.
  void Clean(const prosody::PitchRange& range, int64_t keep_after, bool at_end = false) {
    // Drop frames no longer needed: everything before keep_after - back.
    while (static_cast<int64_t>(raw_.size()) > 0 && first_ < keep_after - back_) {
      raw_.pop_front();
      ++first_;
    }
    pitch::PitchTrack track;
    track.frames.assign(raw_.begin(), raw_.end());
    // Before the end of the stream the newest frame is held for a blip's length, so that a
    // voiced run still going on is not taken for a blip, nor a gap still open for a short one.
    if (!at_end && !raw_.empty()) track.frames.insert(track.frames.end(), pad_, raw_.back());
    track.grid.count = static_cast<int64_t>(track.frames.size());
    track.grid.step_s = step_;
    track.grid.first_time_s = 0.0;
    prosody::SegmentationParams p = params_;
    p.floor_hz = range.floor_hz;
    p.ceiling_hz = range.ceiling_hz;
    Result<prosody::CleanPitch> clean = prosody::CleanTrack(track, p);
    clean_.assign(raw_.size(), CleanFrame{});
    // The tracker's frames are finite and the range valid, so the cleaning does not fail;
    // were it to, the window would count as unvoiced rather than stop the stream.
    if (!clean) return;
    for (size_t i = 0; i < raw_.size(); ++i) {
      clean_[i] = {clean->f0_hz(static_cast<int64_t>(i)), clean->flags(static_cast<int64_t>(i))};
    }
  }

  int64_t first() const { return first_; }
  int64_t last() const { return first_ + static_cast<int64_t>(raw_.size()) - 1; }
  // Of the last Clean; first() <= frame <= last().
  const CleanFrame& at(int64_t frame) const { return clean_[static_cast<size_t>(frame - first_)]; }
  size_t memory_bytes() const {
    return raw_.size() * sizeof(pitch::PitchFrame) + clean_.capacity() * sizeof(CleanFrame);
  }

 private:
  prosody::SegmentationParams params_;
  double step_;
  int64_t back_ = 0;
  size_t pad_ = 1;
  int64_t first_ = 0;
  std::deque<pitch::PitchFrame> raw_;
  std::vector<CleanFrame> clean_;
};

// A segment heard, for the stage-1 features of the recent speech.
struct HeardSegment {
  int64_t begin = 0;
  int64_t voiced_end = 0;  // Provisional while the segment is the newest.
  int64_t phrase = 0;
};

// How much longer than the pose offset the velocity offset of a join takes to fade (see
// Blend): measured on the leave-one-out evaluation, docs/streaming.md, "Quality".
constexpr double kVelocityFadeFactor = 2.5;

// An offset added to a motion from `start` on so that it continues the previous frames in
// position and velocity: the pose difference fades to zero over `frames`, the velocity
// difference over `velocity_frames`, each by a quintic Hermite term (h0: from value 1, h1:
// from slope 1, both with zero value, slope and curvature at their end), so that the offset
// starts with the differences and ends with zero velocity and acceleration. The acceleration
// is not continued: the measured accelerations are noisy (the captures are interpolated),
// and forcing their difference to zero within the fade put most of the jerk into the joins.
struct Blend {
  int64_t start = 0;
  double frames = 1.0, velocity_frames = 1.0;
  Vector3d d0 = Vector3d::Zero(), d1 = Vector3d::Zero();

  Vector3d At(int64_t frame) const {
    const auto t = static_cast<double>(frame - start);
    Vector3d out = Vector3d::Zero();
    if (const double u = t / frames; u < 1.0) {
      const double u3 = u * u * u;
      out += (1.0 - u3 * (10.0 - 15.0 * u + 6.0 * u * u)) * d0;
    }
    if (const double u = t / velocity_frames; u < 1.0) {
      const double u3 = u * u * u;
      out += ((u - u3 * (6.0 - 8.0 * u + 3.0 * u * u)) * velocity_frames) * d1;
    }
    return out;
  }
};

// Velocity of motion is measured over kSlopeFrames frames: the captures are often sampled
// more coarsely than the 120 Hz timeline and interpolated linearly, so that differences of
// neighbouring frames are steps, not slopes.
constexpr int kSlopeFrames = 4;

// The recent values of a motion channel, newest first.
struct History {
  std::array<Vector3d, kSlopeFrames + 1> v{};  // Eigen leaves these uninitialised; see count.
  int count = 0;
  // The newest value, zero before any.
  Vector3d newest() const { return count > 0 ? v[0] : Vector3d::Zero(); }
  void Push(const Vector3d& x) {
    for (size_t i = v.size() - 1; i > 0; --i) v[i] = v[i - 1];
    v[0] = x;
    count = std::min(count + 1, static_cast<int>(v.size()));
  }
  // Per frame.
  Vector3d velocity() const {
    return count > kSlopeFrames ? Vector3d((v[0] - v[kSlopeFrames]) / kSlopeFrames)
                                : Vector3d::Zero();
  }
};

// The blend that continues `h` into a motion whose values at 0 and kSlopeFrames frames are
// m0 and m1, the pose difference fading over `frames`.
Blend ContinueInto(const History& h, const Vector3d& m0, const Vector3d& m1, int64_t start,
                   double frames) {
  Blend b;
  b.start = start;
  b.frames = std::max(1.0, frames);
  b.velocity_frames = kVelocityFadeFactor * b.frames;
  if (h.count == 0) return b;
  const Vector3d vel = h.velocity();
  b.d0 = h.v[0] + vel - m0;
  b.d1 = vel - (m1 - m0) / kSlopeFrames;
  return b;
}

// How the lookahead is shared: the pitch (cleaning, and the contour matched at an onset) gets
// the first kPitchLookaheadS of it, the joins (smoothed with the frames after them) the rest,
// up to kSeamDelayMaxS; what is left over goes to the pitch again. Measured on the
// leave-one-out evaluation, docs/streaming.md, "Quality": below 0.05 s of pitch lookahead
// the coupling falls steeply, and more than 1/15 s of smoothing delay gains little.
constexpr double kPitchLookaheadS = 0.05;
constexpr double kSeamDelayMaxS = 1.0 / 15.0;

// The motion's frames, delayed by `delay` frames so that each join can be smoothed with the
// frames that follow it, as the batch synthesis smooths its seams (JoinParams::seam_smooth_s).
// A frame within reach of a join (`delay` frames before it, 3 x `delay` after it) is blended
// with a Gaussian average (sigma 0.75 x `delay`) of the frames from 2.25 x `delay` before it
// to `delay` after it; the blend weight is 1 at the join and falls linearly to 0 at the reach.
// The kernel leans on the past because only `delay` frames of future exist; the long reach
// after the join spreads the acceleration step that the join's offset leaves (it continues
// pose and velocity only). Frame by frame, so the output does not depend on chunking.
class SeamSmoother {
 public:
  using Frame = std::pair<Vector3d, Vector3d>;  // Rotation vector, position.

  explicit SeamSmoother(int64_t delay)
      : delay_(std::max<int64_t>(0, delay)),
        past_(std::llround(2.25 * static_cast<double>(delay_))),
        after_(3 * delay_) {
    const double sigma = std::max(0.5, 0.75 * static_cast<double>(delay_));
    double sum = 0.0;
    for (int64_t r = -past_; r <= delay_; ++r) {
      kernel_.push_back(std::exp(-0.5 * static_cast<double>(r * r) / (sigma * sigma)));
      sum += kernel_.back();
    }
    for (double& k : kernel_) k /= sum;
  }

  int64_t delay() const { return delay_; }
  // Frames given out so far (frame indices 0 .. done() - 1).
  int64_t done() const { return done_; }

  // A join between frames `frame` - 1 and `frame`; frame >= the newest frame pushed.
  void Seam(int64_t frame) { seams_.push_back(frame); }

  // The next frame of the motion; appends to `out` the frame `delay` frames before it once
  // that is final.
  void Push(const Frame& frame, std::deque<Frame>& out) {
    frames_.push_back(frame);
    const int64_t newest = first_ + static_cast<int64_t>(frames_.size()) - 1;
    if (newest - delay_ >= done_) Emit(newest, out);
  }

  // At the end of the motion: every frame not given out yet, the missing future taken as the
  // last frame.
  void Finish(std::deque<Frame>& out) {
    const int64_t newest = first_ + static_cast<int64_t>(frames_.size()) - 1;
    while (done_ <= newest) Emit(newest, out);
  }

  size_t memory_bytes() const {
    return frames_.size() * sizeof(Frame) + seams_.size() * sizeof(int64_t) +
           kernel_.size() * sizeof(double);
  }

 private:
  // Gives out frame done_, with the frames up to `newest` known.
  void Emit(int64_t newest, std::deque<Frame>& out) {
    const int64_t f = done_;
    while (!seams_.empty() && seams_.front() + after_ < f) seams_.pop_front();
    double weight = 0.0;
    for (int64_t seam : seams_) {
      // The join lies between frames seam - 1 and seam.
      const double d = static_cast<double>(f) + 0.5 - static_cast<double>(seam);
      const auto reach = static_cast<double>(std::max<int64_t>(1, d < 0.0 ? delay_ : after_));
      weight = std::max(weight, 1.0 - std::abs(d) / reach);
    }
    const Frame& self = frames_[static_cast<size_t>(f - first_)];
    if (weight <= 0.0) {
      out.push_back(self);
    } else {
      Frame mean{Vector3d::Zero(), Vector3d::Zero()};
      for (int64_t r = -past_; r <= delay_; ++r) {
        const Frame& x = frames_[static_cast<size_t>(std::clamp(f + r, first_, newest) - first_)];
        const double k = kernel_[static_cast<size_t>(r + past_)];
        mean.first += k * x.first;
        mean.second += k * x.second;
      }
      out.emplace_back((1.0 - weight) * self.first + weight * mean.first,
                       (1.0 - weight) * self.second + weight * mean.second);
    }
    ++done_;
    // Frames older than the kernel's reach into the past are no longer needed.
    while (first_ < done_ - past_) {
      frames_.pop_front();
      ++first_;
    }
  }

  int64_t delay_, past_, after_;
  std::vector<double> kernel_;
  std::deque<Frame> frames_;  // Frames first_ ...
  int64_t first_ = 0;
  std::deque<int64_t> seams_;
  int64_t done_ = 0;
};

// Recorded motion at a fractional frame of a take (slerp between its neighbours), relative
// to the take's neutral pose; false where the take has no motion.
bool RecordedAt(const database::Database& db, int64_t take, double frame, Vector3d& phi,
                Vector3d& position) {
  const auto t = static_cast<size_t>(take);
  const database::TakeInfo& info = db.take(t);
  const auto i0 = static_cast<int64_t>(std::floor(frame));
  if (i0 < 0 || i0 >= info.frame_count || !db.has_motion(t, i0)) return false;
  const int64_t i1 = std::min(i0 + 1, info.frame_count - 1);
  const double u = db.has_motion(t, i1) ? frame - static_cast<double>(i0) : 0.0;
  const database::Pose a = db.pose(t, i0), b = db.pose(t, i1);
  const Eigen::Quaterniond q =
      a.rotation.cast<double>().slerp(u, b.rotation.cast<double>()).normalized();
  phi = RelativeTo(q, info.neutral.rotation.cast<double>());
  position = info.has_translation ? Vector3d((1.0 - u) * a.translation.cast<double>() +
                                             u * b.translation.cast<double>() -
                                             info.neutral.translation.cast<double>())
                                  : Vector3d::Zero();
  return true;
}

}  // namespace

Status LiveParams::Validate() const {
  if (!(lookahead_s >= 0.0 && lookahead_s <= 2.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "lookahead_s",
                     "must lie in [0, 2] s, not " + FormatDouble(lookahead_s));
  }
  if (!(context_s >= 0.5 && context_s <= 60.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "context_s",
                     "must lie in [0.5, 60] s, not " + FormatDouble(context_s));
  }
  return pitch.Validate();
}

struct StreamSynthesizer::State {
  State(const database::Database& database, double audio_rate, const SynthesisParams& p,
        const LiveParams& l, Direction prepared)
      : db(&database),
        direction(std::move(prepared)),
        sample_rate(audio_rate),
        params(p),
        live(l),
        seg(DirectedSegmentation(database.build().params.segmentation, p.direction)),
        step(database.build().params.pitch.time_step_s),
        pitch(audio_rate, database.build().params.pitch, l.pitch),
        range(seg),
        cleaner(seg, step),
        index(PhraseIndex::Build(database, &direction)),
        sway(database, p.join, p.output.seed, direction.StyledTakes(), direction.activity),
        noise(p.output.seed * 0x2545f4914f6cdd1dULL + 1),
        smoother(SeamDelay(l.lookahead_s, step)) {
    // Of the lookahead, the smoother's delay goes to the joins, the rest to the pitch.
    total_lookahead = std::max<int64_t>(0, std::llround(l.lookahead_s / step));
    lookahead = total_lookahead - smoother.delay();
    min_pause = std::max<int64_t>(1, prosody::FramesOf(seg.min_pause_s, step));
    continue_tolerance = prosody::FramesOf(kContinueToleranceS, step);
    drift_frames = std::max(1.0, p.join.drift_time_s / step);
    blend_frames = std::max(1.0, p.join.idle_blend_s / step);
    rate_alpha = 1.0 - std::exp(-step / kRateSmoothingS);
    lead_out = prosody::FramesOf(p.join.lead_out_s, step);
  }

  // Analysis: Ingest takes a pitch frame in; OnPitchFrame also finalises the frame the
  // lookahead now allows.
  void Ingest(const pitch::PitchFrame& f);
  void OnPitchFrame(const pitch::PitchFrame& f);
  void FinalizeFrame(int64_t j);
  void OnOnset(int64_t j);
  std::optional<Candidate> Choose(int64_t j, const std::vector<Candidate>& candidates);
  std::vector<Candidate> MatchPrefix(int64_t j, const std::vector<PhraseMatch>& near) const;
  prosody::PhraseFeatures RecentFeatures(int64_t j) const;
  // Motion.
  void StartRecording(int64_t take, int64_t source, int64_t j);
  void MotionFrame(int64_t j);
  double TargetRate(int64_t j) const;
  // Whether `segment` starts near where the recording playing has got to.
  bool Continues(const database::SegmentRecord& segment) const {
    return playing && segment.take == take &&
           std::abs(static_cast<double>(segment.begin) - source) <=
               static_cast<double>(continue_tolerance);
  }
  void EmitPoses(bool all);
  // Shapes by the cues the frames of `curve` from index `first` on.
  void ShapeFrom(size_t first);
  static int64_t SeamDelay(double lookahead_s, double step_s) {
    const int64_t total = std::max<int64_t>(0, std::llround(lookahead_s / step_s));
    const int64_t pitch = std::llround(kPitchLookaheadS / step_s);
    const auto most = static_cast<int64_t>(std::floor(kSeamDelayMaxS / step_s + 1e-9));
    return std::clamp<int64_t>(total - pitch, 0, most);
  }
  Status Fail(Error e) {
    status = Status(std::move(e));
    return status;
  }

  const database::Database* db;
  Direction direction;
  double sample_rate;
  SynthesisParams params;
  LiveParams live;
  prosody::SegmentationParams seg;
  double step;
  pitch::PitchStream pitch;
  OnlineRange range;
  WindowCleaner cleaner;
  PhraseIndex index;
  IdleSway sway;
  SplitMix64 noise;
  Status status = Status::Ok();
  bool finished = false;

  int64_t total_lookahead = 0;  // LiveParams::lookahead_s in frames:
  int64_t lookahead = 0;        // the pitch's part (the smoother's delay is the rest).
  int64_t min_pause = 1, continue_tolerance = 0, lead_out = 0;
  double drift_frames = 1.0, blend_frames = 1.0, rate_alpha = 1.0;
  double first_frame_s = 0.0;  // Centre of pitch frame 0.
  int64_t frames_in = 0;       // Pitch frames received.
  int64_t frames_final = 0;    // Cleaned, segmented and moved.
  std::vector<pitch::PitchFrame> scratch;

  // Segmentation of the final frames.
  bool voiced = false;           // Frame frames_final - 1 was voiced.
  int64_t last_voiced_end = -1;  // One past the last voiced final frame; -1 before any.
  int64_t phrases = 0, segments = 0;
  std::deque<HeardSegment> heard;                   // Within the stage-1 context.
  std::deque<std::pair<int64_t, double>> measured;  // Measured voiced frames: frame, semitones.

  // Path.
  std::unordered_map<int64_t, double> used;  // Recorded segment -> time last chosen (s).
  std::optional<SegmentEnds> last_chosen;
  std::vector<SegmentChoice>* log = nullptr;

  // Motion.
  bool playing = false;
  int64_t take = 0;                         // The recording playing,
  double source = 0.0;                      // its (fractional) frame for the next frame,
  double rate = 1.0;                        // the frames it advances per frame,
  database::SegmentRecord playing_segment;  // and the segment chosen there.
  int64_t idle_after = -1;                  // Frame from which a finished phrase fades to idle.
  Blend blend_phi, blend_pos;
  History hist_phi, hist_pos;
  SeamSmoother smoother;
  CueStream cues;  // PushCue; shapes each frame the smoother gives out (cues.h).
  std::deque<std::pair<Vector3d, Vector3d>> curve;  // Final frames not yet needed by poses.
  int64_t curve_first = 0;                          // Frame index of curve.front().

  // Output.
  int64_t poses_done = 0;
  std::vector<StreamPose> pending;
  int64_t poses_pulled = 0;
  int64_t samples = 0;
};

void StreamSynthesizer::State::Ingest(const pitch::PitchFrame& f) {
  if (frames_in == 0) first_frame_s = f.time_s;
  if (f.f0_hz > 0.0) range.Add(f.f0_hz);
  if (frames_in % kRangeUpdateFrames == 0) range.Update();
  cleaner.Add(f);
  ++frames_in;
}

void StreamSynthesizer::State::OnPitchFrame(const pitch::PitchFrame& f) {
  Ingest(f);
  const int64_t j = frames_in - 1 - lookahead;
  if (j < 0) return;
  cleaner.Clean(range.range(), j);
  FinalizeFrame(j);
}

prosody::PhraseFeatures StreamSynthesizer::State::RecentFeatures(int64_t j) const {
  // The segments within the context, the newest with the voiced length seen so far.
  prosody::PhraseFeatures out;
  double voiced_s = 0.0, unvoiced_s = 0.0, span_s = 0.0;
  int64_t unvoiced_count = 0;
  for (size_t k = 0; k < heard.size(); ++k) {
    const HeardSegment& g = heard[k];
    voiced_s += static_cast<double>(g.voiced_end - g.begin) * step;
    const bool next_same = k + 1 < heard.size() && heard[k + 1].phrase == g.phrase;
    if (next_same) {
      unvoiced_s += static_cast<double>(heard[k + 1].begin - g.voiced_end) * step;
      ++unvoiced_count;
      span_s += static_cast<double>(heard[k + 1].begin - g.begin) * step;
    } else {
      // The phrase's last segment (or the newest): its voiced part and a tail to the lookahead.
      const int64_t end =
          k + 1 == heard.size() ? std::max(g.voiced_end, j + lookahead + 1) : g.voiced_end;
      span_s += static_cast<double>(end - g.begin) * step;
    }
  }
  const auto count = static_cast<double>(heard.size());
  out.values[prosody::kSpeakingRate] = count / std::max(span_s, step);
  out.values[prosody::kMeanVoiced] = voiced_s / count;
  out.values[prosody::kMeanUnvoiced] =
      unvoiced_count > 0 ? unvoiced_s / static_cast<double>(unvoiced_count) : 0.0;
  double lo = INFINITY, hi = -INFINITY, sum = 0.0, sum2 = 0.0, m = 0.0;
  auto add = [&](double st) {
    lo = std::min(lo, st);
    hi = std::max(hi, st);
    sum += st;
    sum2 += st * st;
    m += 1.0;
  };
  for (const auto& [frame, st] : measured) add(st);
  // The newest segment's frames within the lookahead (provisional).
  for (int64_t i = j + 1; i <= cleaner.last(); ++i) {
    const CleanFrame& c = cleaner.at(i);
    if (c.f0_hz <= 0.0) break;
    if ((c.flags & prosody::kInterpolated) == 0) add(prosody::SemitonesOf(c.f0_hz));
  }
  if (m == 0.0) add(prosody::SemitonesOf(cleaner.at(j).f0_hz));
  const double mean = sum / m;
  out.values[prosody::kF0Min] = lo;
  out.values[prosody::kF0Max] = hi;
  out.values[prosody::kF0Mean] = mean;
  out.values[prosody::kF0Std] = std::sqrt(std::max(0.0, sum2 / m - mean * mean));
  return out;
}

std::vector<Candidate> StreamSynthesizer::State::MatchPrefix(
    int64_t j, const std::vector<PhraseMatch>& near) const {
  // The contour seen from the onset to the lookahead, in semitones re the recent mean.
  const prosody::PhraseFeatures raw = RecentFeatures(j);
  const double mean = raw[prosody::kF0Mean];
  std::vector<double> prefix;
  bool ended = false;
  for (int64_t i = j; i <= cleaner.last(); ++i) {
    const CleanFrame& c = cleaner.at(i);
    if (c.f0_hz <= 0.0) {
      ended = true;
      break;
    }
    prefix.push_back(prosody::SemitonesOf(c.f0_hz) - mean);
  }
  if (finished) ended = true;
  const auto m = static_cast<int64_t>(prefix.size());
  const MatchParams& mp = params.match;
  std::vector<Candidate> all;
  for (size_t r = 0; r < near.size(); ++r) {
    const database::PhraseRecord ph = db->phrase(static_cast<size_t>(near[r].phrase));
    const double db_mean =
        db->phrase_features(static_cast<size_t>(near[r].phrase))[prosody::kF0Mean];
    for (int64_t s = ph.first_segment; s < ph.first_segment + ph.segment_count; ++s) {
      const database::SegmentRecord rec = db->segment(static_cast<size_t>(s));
      if (!rec.usable() || !direction.allows(rec.take)) continue;
      const int64_t v = rec.voiced_length();
      const int64_t overlap = std::min(m, v);
      double sq = 0.0;
      for (int64_t k = 0; k < overlap; ++k) {
        const double st =
            prosody::SemitonesOf(db->f0_hz(static_cast<size_t>(rec.take), rec.begin + k)) - db_mean;
        const double d = st - prefix[static_cast<size_t>(k)];
        sq += d * d;
      }
      Candidate c;
      c.segment = s;
      c.phrase_rank = static_cast<int64_t>(r);
      c.phrase_distance = near[r].distance;
      c.pdist = overlap > 0 ? std::sqrt(sq / static_cast<double>(overlap)) : 0.0;
      // The input's voiced length is known when its voiced part ended within the lookahead;
      // otherwise only that it is at least m.
      const double md = static_cast<double>(std::max<int64_t>(m, 1));
      c.ldist = ended ? std::abs(static_cast<double>(v - m)) / md
                      : static_cast<double>(std::max<int64_t>(0, m - v)) / md;
      c.dtotal = mp.c * c.pdist + (1.0 - mp.c) * c.ldist;
      c.cost = c.dtotal;
      if (direction.biases()) {
        c.style = direction.StyleCostOf(rec.take);
        c.activity = direction.ActivityCostOf(s);
        c.cost += c.style + c.activity;
      }
      all.push_back(c);
    }
  }
  const size_t keep = std::min(all.size(), static_cast<size_t>(mp.candidates));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(keep), all.end(),
                    [](const Candidate& a, const Candidate& b) {
                      return a.cost < b.cost || (a.cost == b.cost && a.segment < b.segment);
                    });
  all.resize(keep);
  return all;
}

std::optional<Candidate> StreamSynthesizer::State::Choose(
    int64_t j, const std::vector<Candidate>& candidates) {
  if (candidates.empty()) return std::nullopt;
  const PathParams& pp = params.path;
  const double now_s = first_frame_s + static_cast<double>(j) * step;
  // Where the motion is: the last frame's pose and velocity, as the ends of a segment.
  SegmentEnds from;
  from.segment = -2;
  from.source = -2;
  from.end_phi = hist_phi.newest();
  from.end_w = hist_phi.velocity() / step;
  double best = INFINITY;
  std::optional<Candidate> chosen;
  for (const Candidate& c : candidates) {
    const SegmentEnds to = EndsOf(*db, c.segment);
    const database::SegmentRecord rec = db->segment(static_cast<size_t>(c.segment));
    TransitionTerms t = Transition(from, to, pp);
    if (Continues(rec)) {
      t.consecutive = -pp.consecutive_bonus;
    }
    if (last_chosen && last_chosen->source == to.source) t.repeat = pp.repeat_penalty;
    double extra = params.output.seed != 0 ? -pp.variation * noise.Gumbel() : 0.0;
    auto it = used.find(to.source);
    if (it != used.end() && now_s - it->second < pp.repeat_window_s) extra += pp.repeat_penalty;
    const double cost = pp.alpha * c.cost + pp.beta * t.total() + extra;
    if (cost < best) {
      best = cost;
      chosen = c;
    }
  }
  const SegmentEnds ends = EndsOf(*db, chosen->segment);
  if (log != nullptr) {
    if (!log->empty() && log->back().end_s < log->back().begin_s) log->back().end_s = now_s;
    const database::SegmentRecord rec = db->segment(static_cast<size_t>(chosen->segment));
    SegmentChoice sc;
    sc.input_segment = segments - 1;
    sc.input_phrase = phrases - 1;
    sc.begin_s = now_s;
    sc.end_s = -1.0;
    sc.chosen = *chosen;
    sc.take = db->take(static_cast<size_t>(rec.take)).id;
    sc.take_begin_s = db->time_s(static_cast<size_t>(rec.take), rec.begin);
    sc.take_end_s = db->time_s(static_cast<size_t>(rec.take), rec.end);
    sc.path_cost = best;
    log->push_back(std::move(sc));
  }
  used[ends.source] = now_s;
  last_chosen = ends;
  // Forget uses older than the window.
  for (auto it = used.begin(); it != used.end();) {
    it = now_s - it->second >= pp.repeat_window_s ? used.erase(it) : std::next(it);
  }
  return chosen;
}

void StreamSynthesizer::State::OnOnset(int64_t j) {
  ++segments;
  const bool new_phrase = last_voiced_end < 0 || j - last_voiced_end >= min_pause;
  if (new_phrase) ++phrases;
  heard.push_back({j, j + 1, phrases});
  // Keep the context: segments whose start lies within context_s of phrase time.
  const auto context = static_cast<int64_t>(std::llround(live.context_s / step));
  int64_t span = 0;
  size_t keep = heard.size();
  for (size_t k = heard.size(); k-- > 0;) {
    const int64_t end = k + 1 < heard.size() && heard[k + 1].phrase == heard[k].phrase
                            ? heard[k + 1].begin
                            : std::max(heard[k].voiced_end, j + 1);
    span += end - heard[k].begin;
    if (span > context && k + 1 < heard.size()) break;
    keep = k;
  }
  heard.erase(heard.begin(), heard.begin() + static_cast<std::ptrdiff_t>(keep));
  const int64_t oldest = heard.front().begin;
  while (!measured.empty() && measured.front().first < oldest) measured.pop_front();
  // The newest segment's voiced length as far as the lookahead shows it.
  int64_t v = j + 1;
  while (v <= cleaner.last() && cleaner.at(v).f0_hz > 0.0) ++v;
  heard.back().voiced_end = v;

  const prosody::PhraseFeatures z = db->build().normalizer.Apply(RecentFeatures(j));
  const std::vector<PhraseMatch> near = NearestPhrases(index, z, params.match);
  const std::optional<Candidate> c = Choose(j, MatchPrefix(j, near));
  if (!c) return;
  const database::SegmentRecord rec = db->segment(static_cast<size_t>(c->segment));
  // The recording playing goes on into the chosen segment when that is where it has got to;
  // any other choice is joined.
  if (!Continues(rec)) StartRecording(rec.take, rec.begin, j);
  playing_segment = rec;
  idle_after = -1;
}

void StreamSynthesizer::State::FinalizeFrame(int64_t j) {
  const CleanFrame c = cleaner.at(j);
  const bool v = c.f0_hz > 0.0;
  if (v && !voiced) OnOnset(j);
  if (v) {
    if ((c.flags & prosody::kInterpolated) == 0) {
      measured.emplace_back(j, prosody::SemitonesOf(c.f0_hz));
    }
    last_voiced_end = j + 1;
    if (!heard.empty()) heard.back().voiced_end = std::max(heard.back().voiced_end, j + 1);
  } else if (last_voiced_end >= 0 && j + 1 - last_voiced_end == min_pause && playing) {
    // A pause long enough to end the phrase: the recording plays on as a lead-out, then the
    // motion fades into idle sway.
    idle_after = std::max(j + 1, last_voiced_end + lead_out);
  }
  voiced = v;
  MotionFrame(j);
  frames_final = j + 1;
}

void StreamSynthesizer::State::StartRecording(int64_t t, int64_t s, int64_t j) {
  Vector3d phi[2], pos[2];
  if (!RecordedAt(*db, t, static_cast<double>(s), phi[0], pos[0])) return;  // Keep what plays.
  if (!RecordedAt(*db, t, static_cast<double>(s + kSlopeFrames), phi[1], pos[1])) {
    phi[1] = phi[0];
    pos[1] = pos[0];
  }
  blend_phi = ContinueInto(hist_phi, phi[0], phi[1], j, drift_frames);
  blend_pos = ContinueInto(hist_pos, pos[0], pos[1], j, drift_frames);
  smoother.Seam(j);
  playing = true;
  take = t;
  source = static_cast<double>(s);
  rate = 1.0;
}

double StreamSynthesizer::State::TargetRate(int64_t j) const {
  // The input's voiced end and next onset, where the lookahead shows them.
  const int64_t horizon = cleaner.last() + 1;
  int64_t voiced_end = -1, next_onset = -1;
  for (int64_t i = j; i < horizon; ++i) {
    const bool v = cleaner.at(i).f0_hz > 0.0;
    if (voiced_end < 0 && !v && i > 0) voiced_end = i;
    if (voiced_end >= 0 && v) {
      next_onset = i;
      break;
    }
  }
  if (!voiced && voiced_end < 0) voiced_end = j;  // Already in the tail.
  const database::SegmentRecord& g = playing_segment;
  auto towards = [&](double recorded_left, int64_t input_end, bool known) {
    const double input_left = static_cast<double>(std::max<int64_t>(1, input_end - j));
    const double r = recorded_left / input_left;
    // Unknown end: the input lasts at least to the horizon; only slow down for it.
    return known ? r : std::min(1.0, r);
  };
  // Past the chosen segment (a lead-out, or a recording played on) at the activity's pace, as
  // the offline lead-outs.
  double target = source >= static_cast<double>(g.end) ? direction.activity : 1.0;
  if (source < static_cast<double>(g.voiced_end)) {
    target = voiced_end >= 0 ? towards(static_cast<double>(g.voiced_end) - source, voiced_end, true)
                             : towards(static_cast<double>(g.voiced_end) - source, horizon, false);
  } else if (source < static_cast<double>(g.end) && voiced_end >= 0 && voiced_end <= j) {
    target = next_onset >= 0 ? towards(static_cast<double>(g.end) - source, next_onset, true)
                             : towards(static_cast<double>(g.end) - source, horizon, false);
  }
  return std::clamp(target, kMinRate, kMaxRate);
}

void StreamSynthesizer::State::MotionFrame(int64_t j) {
  Vector3d idle_phi, idle_pos;
  sway.Next(idle_phi, idle_pos);
  Vector3d phi = idle_phi, pos = idle_pos;
  if (playing) {
    const bool stop =
        (idle_after >= 0 && j >= idle_after) || !RecordedAt(*db, take, source, phi, pos);
    if (stop) {
      if (log != nullptr && !log->empty() && log->back().end_s < log->back().begin_s) {
        log->back().end_s = first_frame_s + static_cast<double>(j) * step;
      }
      // Into idle sway: continue from the last frame, fading over idle_blend_s.
      playing = false;
      idle_after = -1;
      phi = idle_phi;
      pos = idle_pos;
      Vector3d phi1, pos1;
      IdleSway ahead = sway;
      for (int k = 0; k < kSlopeFrames; ++k) ahead.Next(phi1, pos1);
      blend_phi = ContinueInto(hist_phi, idle_phi, phi1, j, blend_frames);
      blend_pos = ContinueInto(hist_pos, idle_pos, pos1, j, blend_frames);
      smoother.Seam(j);
    } else {
      rate += rate_alpha * (TargetRate(j) - rate);
      source += rate;
    }
  }
  phi += blend_phi.At(j);
  pos += blend_pos.At(j);
  hist_phi.Push(phi);
  hist_pos.Push(pos);
  const size_t before = curve.size();
  smoother.Push({phi, pos}, curve);
  ShapeFrom(before);
}

void StreamSynthesizer::State::ShapeFrom(size_t first) {
  // Cues shape what is output; the joining continues from the unshaped motion.
  for (size_t k = first; k < curve.size(); ++k) {
    const double t =
        first_frame_s + static_cast<double>(curve_first + static_cast<int64_t>(k)) * step;
    cues.Shape(t, curve[k].first, curve[k].second);
  }
}

void StreamSynthesizer::State::EmitPoses(bool all) {
  const OutputParams& out = params.output;
  const int64_t total =
      std::max<int64_t>(1, std::llround(static_cast<double>(samples) / sample_rate * out.fps));
  const int64_t n = smoother.done();  // Frames final after the seam smoothing.
  for (;;) {
    if (all && poses_done >= total) break;
    const double t = static_cast<double>(poses_done) / out.fps;
    double src = (t - first_frame_s) / step;
    if (n > 0) src = std::max(0.0, src);
    const auto i0 = static_cast<int64_t>(std::floor(src));
    if (!all && (n == 0 || i0 + 1 > n - 1)) break;  // Frame i0 + 1 is not final yet.
    StreamPose pose;
    pose.frame = poses_done;
    pose.time_s = t;
    if (n > 0) {
      const int64_t a = std::min(i0, n - 1), b = std::min(i0 + 1, n - 1);
      // Frames before a are no longer needed by any later pose.
      while (curve_first < a) {
        curve.pop_front();
        ++curve_first;
      }
      if (!out.still) {
        const double u = a == b ? 0.0 : src - static_cast<double>(a);
        const auto& fa = curve[static_cast<size_t>(a - curve_first)];
        const auto& fb = curve[static_cast<size_t>(b - curve_first)];
        pose.rotation = ExpRotation(out.intensity * ((1.0 - u) * fa.first + u * fb.first));
        if (out.translation) {
          pose.translation_m = out.intensity * ((1.0 - u) * fa.second + u * fb.second);
        }
      }
    }
    pending.push_back(pose);
    ++poses_done;
  }
}

StreamSynthesizer::StreamSynthesizer(std::unique_ptr<State> state) : state_(std::move(state)) {}
StreamSynthesizer::~StreamSynthesizer() = default;
StreamSynthesizer::StreamSynthesizer(StreamSynthesizer&&) noexcept = default;
StreamSynthesizer& StreamSynthesizer::operator=(StreamSynthesizer&&) noexcept = default;

Result<StreamSynthesizer> StreamSynthesizer::Create(const database::Database& db,
                                                    double sample_rate,
                                                    const SynthesisParams& params,
                                                    const LiveParams& live) {
  HM_RETURN_IF_ERROR(params.Validate());
  HM_RETURN_IF_ERROR(live.Validate());
  HM_RETURN_IF_ERROR(db.build().params.pitch.Validate(sample_rate));
  Result<Direction> direction = PrepareDirection(db, params.direction);
  if (!direction) return direction.error();
  SynthesisParams directed = params;
  directed.path = DirectedPath(params.path, params.direction);
  directed.match = DirectedMatch(params.match, params.direction);
  directed.join = DirectedJoin(params.join, params.direction);
  auto state = std::make_unique<State>(db, sample_rate, directed, live, std::move(*direction));
  HM_RETURN_IF_ERROR(state->pitch.status());
  return StreamSynthesizer(std::move(state));
}

Status StreamSynthesizer::Push(std::span<const float> samples) {
  State& s = *state_;
  if (!s.status) return s.status;
  if (s.finished) return MakeError(ErrorCode::kInvalidArgument, "the stream has finished");
  s.scratch.clear();
  if (Status st = s.pitch.Push(samples, s.scratch); !st) return s.Fail(st.error());
  s.samples += static_cast<int64_t>(samples.size());
  for (const pitch::PitchFrame& f : s.scratch) s.OnPitchFrame(f);
  s.EmitPoses(false);
  return Status::Ok();
}

Status StreamSynthesizer::Finish() {
  State& s = *state_;
  if (!s.status) return s.status;
  if (s.finished) return Status::Ok();
  s.scratch.clear();
  if (Status st = s.pitch.Finish(s.scratch); !st) return s.Fail(st.error());
  s.finished = true;
  for (const pitch::PitchFrame& f : s.scratch) s.Ingest(f);
  // The rest is cleaned with the end of the track as the end of the window.
  if (s.frames_final < s.frames_in) {
    s.cleaner.Clean(s.range.range(), s.frames_final, true);
    for (int64_t j = s.frames_final; j < s.frames_in; ++j) s.FinalizeFrame(j);
  }
  const size_t before = s.curve.size();
  s.smoother.Finish(s.curve);
  s.ShapeFrom(before);
  s.EmitPoses(true);
  if (s.log != nullptr && !s.log->empty() && s.log->back().end_s < s.log->back().begin_s) {
    s.log->back().end_s = s.first_frame_s + static_cast<double>(s.frames_final) * s.step;
  }
  return Status::Ok();
}

Status StreamSynthesizer::PushCue(const Cue& cue) {
  State& s = *state_;
  // Frames are final once the seam smoothing has given them out.
  const double final_s = s.first_frame_s + static_cast<double>(s.smoother.done()) * s.step;
  return s.cues.Push(*s.db, cue, final_s);
}

void StreamSynthesizer::LogChoices(std::vector<SegmentChoice>* log) { state_->log = log; }

void StreamSynthesizer::Pull(std::vector<StreamPose>& out) {
  State& s = *state_;
  out.insert(out.end(), s.pending.begin(), s.pending.end());
  s.poses_pulled += static_cast<int64_t>(s.pending.size());
  s.pending.clear();
}

double StreamSynthesizer::sample_rate() const { return state_->sample_rate; }
double StreamSynthesizer::lookahead_s() const {
  return static_cast<double>(state_->total_lookahead) * state_->step;
}
double StreamSynthesizer::latency_s() const { return lookahead_s() + state_->pitch.latency_s(); }

StreamStats StreamSynthesizer::stats() const {
  const State& s = *state_;
  return {.samples = s.samples,
          .frames = s.frames_final,
          .segments = s.segments,
          .phrases = s.phrases,
          .poses = s.poses_pulled};
}

size_t StreamSynthesizer::memory_bytes() const {
  const State& s = *state_;
  return s.pitch.memory_bytes() + s.cleaner.memory_bytes() + s.sway.memory_bytes() +
         s.smoother.memory_bytes() + s.curve.size() * sizeof(std::pair<Vector3d, Vector3d>) +
         s.heard.size() * sizeof(HeardSegment) +
         s.measured.size() * sizeof(std::pair<int64_t, double>) +
         s.used.size() * (sizeof(int64_t) + sizeof(double) + 2 * sizeof(void*)) +
         s.pending.capacity() * sizeof(StreamPose) +
         s.scratch.capacity() * sizeof(pitch::PitchFrame);
}

motion::HeadTrack PosesToTrack(const std::vector<StreamPose>& poses, double fps, bool translation) {
  motion::HeadTrack track;
  track.fps = fps;
  track.info.format = "headmotion";
  track.rotations.reserve(poses.size());
  for (const StreamPose& p : poses) track.rotations.push_back(p.rotation);
  if (translation) {
    track.translations_m.reserve(poses.size());
    for (const StreamPose& p : poses) track.translations_m.push_back(p.translation_m);
  }
  return track;
}

}  // namespace headmotion::synthesis
