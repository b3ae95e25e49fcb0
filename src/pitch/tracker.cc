#include "headmotion/pitch/tracker.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/large_buffer.h"
#include "headmotion/core/parallel.h"
#include "headmotion/core/text.h"
#include "headmotion/pitch/path_finder.h"
#include "pitch/autocorrelation.h"
#include "pitch/frame_analyzer.h"
#include "pitch/frame_kernels.h"
#include "pitch/speaker_range.h"

namespace headmotion::pitch {
namespace {

constexpr double kPi = std::numbers::pi;
// Power of a full-scale (1.0) signal is taken as 1 Pa^2, as Praat does; dB re (20 uPa)^2.
constexpr double kReferencePower = 4e-10;
constexpr float kMinIntensityDb = 0.0f;

Error ParamError(const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, message);
}

// The Hanning window of Boersma (1993) and its frame geometry at one sample rate:
// window length 2 * half samples (a whole number of samples close to periods_per_window
// periods of the floor), centred between samples half - 1 and half.
struct WindowShape {
  WindowShape(const PitchParams& p, double fs) {
    auto nsamp = static_cast<int>(std::floor(p.window_s() * fs));
    half = std::max(nsamp / 2 - 1, 2);
    n = 2 * half;
    half_period = static_cast<int>(std::floor(fs / p.floor_hz)) / 2 + 1;
    window.resize(n);
    for (int i = 0; i < n; ++i) {
      window[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * kPi * (i + 1) / (n + 1)));
      sum += window[i];
    }
  }
  // Samples needed beyond each end of the window (for the local mean).
  int extra() const { return std::max(0, half_period - half); }

  // Local mean over one longest period on either side of the centre (not the whole window),
  // so the DC removed is that of the part that dominates the windowed frame.
  double LocalMean(const float* x) const {
    const int count = 2 * half_period;
    return internal::ChainedSum(kernel, x + half - half_period, count) / count;
  }

  int half = 0, n = 0, half_period = 0;
  std::vector<float> window;
  double sum = 0.0;
  internal::Kernel kernel = internal::BestKernel();  // For the loops over the frame.
};

// Peak and intensity of a frame.
class FrameLevels {
 public:
  FrameLevels(const PitchParams& params, double fs) : shape_(params, fs) {}
  const WindowShape& shape() const { return shape_; }

  // Returns the local mean, which the correlation reuses.
  double Measure(const float* x, double global_peak, FrameAnalysis& out) const {
    const double mean = shape_.LocalMean(x);
    const float* w = shape_.window.data();
    const double power = internal::WindowedPower(shape_.kernel, x, w, shape_.n, mean) / shape_.sum;
    // Local peak of the windowed frame within half a longest period of the centre.
    const int lo = std::max(0, shape_.half - shape_.half_period);
    const int hi = std::min(shape_.n, shape_.half + shape_.half_period);
    const double peak = internal::WindowedPeak(shape_.kernel, x, w, lo, hi, mean);
    out.intensity_db =
        power > 0.0 ? std::max(kMinIntensityDb,
                               static_cast<float>(10.0 * std::log10(power / kReferencePower)))
                    : kMinIntensityDb;
    out.local_peak =
        global_peak > 0.0 ? static_cast<float>(std::min(1.0, peak / global_peak)) : 0.0f;
    return mean;
  }

 private:
  WindowShape shape_;
};

// The autocorrelation candidates of a frame: everything that depends only on the parameters
// and the analysis rate is computed once, and the per-frame buffers are reused (no allocation
// inside the frame loop).
class FrameCorrelator {
 public:
  // `shape` is the window the frame levels use (same rate); it must outlive the correlator.
  FrameCorrelator(const PitchParams& params, double fs, const WindowShape& shape)
      : p_(params),
        fs_(fs),
        shape_(shape),
        r_max_(shape.n / 2),
        min_lag_(std::max(2, static_cast<int>(std::floor(fs / params.ceiling_hz)))),
        max_lag_(std::min(static_cast<int>(std::floor(fs / params.floor_hz)) + 2, r_max_ - 1)),
        // The search reads r up to the longest lag plus the interpolation depth.
        top_(std::min(r_max_, max_lag_ + std::max(params.interpolation_depth, kSearchDepth))),
        // ...and down to the shortest lag less that depth (and one for the peak test).
        first_(std::max(0, min_lag_ - std::max(params.interpolation_depth, kSearchDepth) - 1)),
        core_from_(std::max({first_, 1, min_lag_ - 1 - kSearchDepth})),
        core_to_(std::max(core_from_, std::min(top_, max_lag_ + 1 + kSearchDepth) + 1)),
        autocorrelator_(shape.n, top_ + 1, first_) {
    // r(tau) is trusted up to half the window (r_max_): beyond it the window's own
    // autocorrelation is too small to divide by. The window's own autocorrelation comes by
    // the same route as the signal's.
    std::copy(shape_.window.begin(), shape_.window.end(), autocorrelator_.frame());
    const float* rw = autocorrelator_.Compute();
    inv_window_r_.assign(static_cast<size_t>(top_ + 1), 0.0f);
    inv_window_r_[0] = 1.0f;
    for (int lag = std::max(first_, 1); lag <= top_; ++lag) inv_window_r_[lag] = rw[0] / rw[lag];
    // r at lags -top_ .. top_ (r is even), so that the interpolation reads it in one run.
    mirrored_.assign(static_cast<size_t>(2 * top_ + 1), 0.0f);
    r_ = mirrored_.data() + top_;
    for (int depth : {kSearchDepth, params.interpolation_depth}) {
      WindowSteps steps;
      steps.delta = kPi / (depth + 0.5);
      for (int m = 0; m <= 2 * depth; ++m) {
        steps.cos_m.push_back(std::cos(m * steps.delta));
        steps.sin_m.push_back(std::sin(m * steps.delta));
      }
      steps_.push_back(std::move(steps));
    }
  }

  // Appends the voiced candidates of the frame starting at x (local mean `mean`) to
  // `candidates` (which holds the unvoiced one) and raises `periodicity` to the strongest.
  void Correlate(const float* x, double mean, float& periodicity,
                 std::vector<Candidate>& candidates) {
    const int n = shape_.n;
    float* frame = autocorrelator_.frame();
    internal::WindowFrame(shape_.kernel, x, shape_.window.data(), n, mean, frame);
    // The lags the peak search and the refinement read; the full-depth heights add the lags
    // around each peak as they need them (Need), so that a frame whose peaks lie in one part
    // of the range does not correlate the rest. Each lag is the same number either way.
    raw_ = autocorrelator_.Compute(core_from_, core_to_);
    const float r0 = raw_[0];
    if (!(r0 > 0.0f)) return;
    inv_r0_ = 1.0f / r0;
    r_[0] = raw_[0] * inv_r0_ * inv_window_r_[0];
    from_ = to_ = core_from_;
    if (autocorrelator_.has_every_lag()) from_ = to_ = std::max(first_, 1);
    Normalize(from_, autocorrelator_.has_every_lag() ? top_ + 1 : core_to_);

    const int keep = p_.max_candidates - 1;
    const double threshold = 0.5 * p_.voicing_threshold;
    for (int lag = min_lag_; lag <= max_lag_; ++lag) {
      float r = r_[lag];
      if (!(r > threshold && r > r_[lag - 1] && r >= r_[lag + 1])) continue;
      double place = 0.0, strength = 0.0;
      RefineMaximum(lag, &place, &strength);
      if (strength > 1.0) strength = 1.0 / strength;  // Short windows can overshoot 1.
      double f = fs_ / place;
      if (!(f < p_.ceiling_hz) || !std::isfinite(f)) continue;
      Candidate c{static_cast<float>(f), static_cast<float>(strength)};
      periodicity = std::max(periodicity, c.strength);
      if (static_cast<int>(candidates.size()) - 1 < keep) {
        candidates.push_back(c);
        continue;
      }
      // Full: replace the weakest if this one ranks higher (octave cost included).
      size_t weakest = 1;
      double weakest_rank = Rank(candidates[1]);
      for (size_t i = 2; i < candidates.size(); ++i) {
        double rank = Rank(candidates[i]);
        if (rank < weakest_rank) {
          weakest_rank = rank;
          weakest = i;
        }
      }
      if (Rank(c) > weakest_rank) candidates[weakest] = c;
    }
  }

 private:
  static constexpr int kSearchDepth = 8;
  // cos(m delta) and sin(m delta) for the interpolation window's steps m = 0 .. 2 depth.
  struct WindowSteps {
    double delta = 0.0;
    std::vector<double> cos_m, sin_m;
  };

  double Rank(const Candidate& c) const {
    return c.strength - p_.octave_cost * std::log2(p_.floor_hz / c.frequency_hz);
  }

  // r at a fractional lag by windowed sinc interpolation (r is even: r(-t) = r(t)); `which`
  // selects the search depth (0) or the full depth (1).
  double Interpolate(double x, int which) {
    const int depth =
        which == 0 ? std::min(kSearchDepth, p_.interpolation_depth) : p_.interpolation_depth;
    const WindowSteps& steps = steps_[which == 0 && p_.interpolation_depth >= kSearchDepth ? 0 : 1];
    auto left = static_cast<int>(std::floor(x));
    // Stay inside the range computed, using the symmetry on the left.
    int lo = std::max(left - depth + 1, -top_);
    int hi = std::min(left + depth, top_);
    Need(lo, hi);
    if (x == std::floor(x)) return r_[left];  // Exactly on a sample.
    double s = std::sin(kPi * x) / kPi;
    // The window 0.5 + 0.5 cos(pi d / (depth + 0.5)) at d = x - j = (x - lo) - m for
    // m = j - lo: cos(a - m delta) = cos a cos(m delta) + sin a sin(m delta), from the table,
    // so that no term waits on the one before.
    const double angle = (x - lo) * steps.delta;
    return internal::WindowedSincSum(kernel_, r_ + lo, hi - lo + 1, x - lo, (lo & 1) ? -s : s,
                                     std::cos(angle), std::sin(angle), steps.cos_m.data(),
                                     steps.sin_m.data());
  }

  // Parabolic estimate, then two parabolic refinements on a short sinc interpolant (the
  // place of the maximum depends on the nearest samples only), then the height at that place
  // with the full interpolation depth.
  void RefineMaximum(int lag, double* place, double* strength) {
    double a = r_[lag - 1], b = r_[lag], c = r_[lag + 1];
    double d2 = 2.0 * b - a - c;
    double x = lag + (d2 > 0.0 ? 0.5 * (c - a) / d2 : 0.0);
    x = std::clamp(x, lag - 0.5, lag + 0.5);
    double fx = Interpolate(x, 0);
    for (double h : {0.1, 0.01}) {
      double fl = Interpolate(x - h, 0), fr = Interpolate(x + h, 0);
      double curvature = fl + fr - 2.0 * fx;
      double step = curvature < 0.0 ? 0.5 * h * (fl - fr) / curvature : 0.0;
      step = std::clamp(step, -h, h);
      if (fl > fx && fl >= fr && step > -h * 0.999) step = -h;  // Keep climbing if needed.
      if (fr > fx && fr > fl && step < h * 0.999) step = h;
      double nx = x + step;
      double fn = Interpolate(nx, 0);
      if (fn >= fx) {
        x = nx;
        fx = fn;
      }
    }
    *place = x;
    *strength = Interpolate(x, 1);
  }

  // r_[lag] (and r_[-lag]) for lags [from, to) from the frame's raw autocorrelation.
  void Normalize(int from, int to) {
    for (int lag = from; lag < to; ++lag) {
      r_[lag] = r_[-lag] = raw_[lag] * inv_r0_ * inv_window_r_[lag];
    }
    from_ = std::min(from_, from);
    to_ = std::max(to_, to);
  }

  // Makes r_[lo ..= hi] (lo >= -top_, hi <= top_) the frame's, adding the lags missing.
  void Need(int lo, int hi) {
    const int from = std::max(lo, 1);  // r_[-lag] is r_[lag]; lag 0 is always there.
    const int to = std::max(hi, -lo) + 1;
    if (from < from_) {
      autocorrelator_.More(from, from_);
      Normalize(from, from_);
    }
    if (to > to_) {
      autocorrelator_.More(to_, to);
      Normalize(to_, to);
    }
  }

  PitchParams p_;
  double fs_;
  const WindowShape& shape_;
  int r_max_, min_lag_, max_lag_, top_;
  int first_;  // Lags (0, first_) are not computed: no peak's interpolation reaches them.
  // The lags the peak search reads (the tests of each lag's neighbours and the refinement's
  // short interpolation), computed first: [core_from_, core_to_).
  int core_from_, core_to_;
  internal::FrameAutocorrelator autocorrelator_;
  const float* raw_ = nullptr;  // The frame's raw autocorrelation (autocorrelator_'s).
  float inv_r0_ = 0.0f;
  int from_ = 0, to_ = 0;  // r_ holds the frame's lags [from_, to_) (and lag 0).
  internal::Kernel kernel_ = internal::BestKernel();
  std::vector<float> inv_window_r_, mirrored_;
  float* r_ = nullptr;  // mirrored_[top_]: r_[lag] for |lag| <= top_.
  std::vector<WindowSteps> steps_;
};

// Samples [offset, offset + size) of a signal of `total` samples: all of it, or the part of a
// streamed file held in memory. As floats (`data`), or as the file's own 16-bit integers
// (`integers`; each sample is the integer / 32768, the float that decoding gives).
struct SampleSpan {
  const float* data = nullptr;
  int64_t offset = 0;
  int64_t size = 0;
  int64_t total = 0;
  const int16_t* integers = nullptr;  // Instead of `data`.
};

// Gives a pointer to `length` samples starting at `start`, with `extra` readable samples on
// both sides, zero-padding through `scratch` near the ends of the signal (and converting
// integers through it). The span holds every sample of the signal that the range needs.
const float* FrameSamples(const SampleSpan& x, int64_t start, int length, int extra,
                          std::vector<float>& scratch) {
  const int64_t first = start - extra, last = start + length + extra;
  if (x.data && first >= 0 && last <= x.total) {
    HM_ASSERT(first >= x.offset && last <= x.offset + x.size);
    return x.data + (start - x.offset);
  }
  scratch.resize(static_cast<size_t>(last - first));
  const int64_t from = std::clamp<int64_t>(first, 0, x.total);
  const int64_t to = std::clamp<int64_t>(last, from, x.total);
  HM_ASSERT(from == to || (from >= x.offset && to <= x.offset + x.size));
  float* out = scratch.data() - first;  // out[j] is sample j.
  std::fill(out + first, out + from, 0.0f);
  if (x.integers) {
    constexpr float kScale = 1.0f / 32768.0f;
    const int16_t* in = x.integers - x.offset;
    for (int64_t j = from; j < to; ++j) out[j] = static_cast<float>(in[j]) * kScale;
  } else {
    std::copy(x.data + (from - x.offset), x.data + (to - x.offset), out + from);
  }
  std::fill(out + to, out + last, 0.0f);
  return scratch.data() + extra;
}

// First sample of the window centred at t: sample i is centred at (i + 0.5) / fs and the
// window spans [left - half + 1, left + half] around the sample `left` just before t.
int64_t WindowStart(double t, double fs, int half) {
  auto left = static_cast<int64_t>(std::floor(t * fs - 0.5));
  return left - half + 1;
}

}  // namespace

Status PitchParams::Validate(double sample_rate) const {
  HM_RETURN_IF_ERROR(Validate());
  auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_positive(sample_rate)) return ParamError("sample rate must be positive");
  if (ceiling_hz >= 0.5 * sample_rate) {
    return MakeError(ErrorCode::kData,
                     "sample rate " + std::to_string(static_cast<long>(sample_rate)) +
                         " Hz is too low for a pitch ceiling of " +
                         std::to_string(static_cast<long>(ceiling_hz)) + " Hz (needs more than " +
                         std::to_string(static_cast<long>(2 * ceiling_hz)) + " Hz)");
  }
  if (std::floor(window_s() * sample_rate) < 8) {
    return MakeError(ErrorCode::kData, "sample rate too low for the analysis window");
  }
  return Status::Ok();
}

FrameGrid MakeFrameGrid(double duration_s, double window_s, double step_s) {
  FrameGrid grid;
  grid.step_s = step_s;
  if (duration_s < window_s || step_s <= 0.0) return grid;
  grid.count = static_cast<int64_t>(std::floor((duration_s - window_s) / step_s + 1e-9)) + 1;
  grid.first_time_s = 0.5 * duration_s - 0.5 * static_cast<double>(grid.count - 1) * step_s;
  return grid;
}

int64_t PitchTrack::voiced_count() const {
  return std::count_if(frames.begin(), frames.end(),
                       [](const PitchFrame& f) { return f.f0_hz > 0.0; });
}

namespace {

// Frames are held in memory (with their candidates while the path is searched): a grid of
// more frames than this comes from an absurd time step, refused before any allocation.
constexpr double kMaxFrames = 20e6;  // 46 hours at 120 frames per second.

Status CheckFrameCount(double duration_s, const PitchParams& params) {
  const double frames = duration_s / params.time_step_s;
  if (frames <= kMaxFrames) return Status::Ok();
  return MakeError(ErrorCode::kInvalidArgument,
                   "a time step of " + FormatDouble(params.time_step_s, 6) + " s gives " +
                       FormatDouble(frames, 3) + " frames for " + FormatDouble(duration_s, 6) +
                       " s of audio, more than the limit of 20 million (use a time step of at "
                       "least " +
                       FormatDouble(duration_s / kMaxFrames, 3) + " s)");
}

Error TooShort(double duration_s, const PitchParams& params) {
  return MakeError(ErrorCode::kData, "audio is " + std::to_string(duration_s) +
                                         " s long, shorter than one pitch analysis window (" +
                                         std::to_string(params.window_s()) + " s)");
}

// Frames [k0, k1) of `grid`; `global_peak` is the peak of |x - mean| over the whole signal.
class RangeAnalyzer {
 public:
  RangeAnalyzer(const PitchParams& params, double fs)
      : params_(params), fs_(fs), levels_(params, fs), correlator_(params, fs, levels_.shape()) {
    candidates_.reserve(static_cast<size_t>(params.max_candidates));
  }

  // The samples frames [k0, k1) read: [first, last) clipped to the signal.
  std::pair<int64_t, int64_t> Needs(const FrameGrid& grid, int64_t k0, int64_t k1,
                                    int64_t total) const {
    const WindowShape& ls = levels_.shape();
    const int64_t first = WindowStart(grid.time_s(k0), fs_, ls.half) - ls.extra();
    const int64_t last = WindowStart(grid.time_s(k1 - 1), fs_, ls.half) + ls.n + ls.extra();
    return {std::clamp<int64_t>(first, 0, total), std::clamp<int64_t>(last, 0, total)};
  }

  // Frames [k0, k1) into out[0, k1 - k0), which hold no candidates yet.
  void Analyze(const SampleSpan& x, double global_peak, const FrameGrid& grid, int64_t k0,
               int64_t k1, FrameAnalysis* out) {
    const WindowShape& ls = levels_.shape();
    for (int64_t k = k0; k < k1; ++k) {
      const double t = grid.time_s(k);
      const float* xs = FrameSamples(x, WindowStart(t, fs_, ls.half), ls.n, ls.extra(), scratch_);
      AnalyzeFrame(xs, t, global_peak, out[k - k0]);
    }
  }

  const WindowShape& shape() const { return levels_.shape(); }

  // The frame centred at t whose window starts at xs (xs[-extra, n + extra) readable); `out`
  // holds no candidates yet.
  void AnalyzeFrame(const float* xs, double t, double global_peak, FrameAnalysis& out) {
    // A frame whose unvoiced strength beats the best possible voiced score by more than two
    // voicing switches is unvoiced on every path, so its autocorrelation is not needed.
    const double vt = params_.voicing_threshold;
    const double switch_cost = params_.voiced_unvoiced_cost * 0.01 / params_.time_step_s;
    const double sure_unvoiced = 1.0 + 2.0 * switch_cost;
    out.time_s = t;
    const double local_mean = levels_.Measure(xs, global_peak, out);
    double unvoiced = params_.silence_threshold > 0.0
                          ? 2.0 - out.local_peak / (params_.silence_threshold / (1.0 + vt))
                          : 0.0;
    unvoiced = vt + std::max(0.0, unvoiced);
    const bool correlate = out.local_peak > 0.0f && unvoiced <= sure_unvoiced;
    // The candidates are gathered in the analyzer's buffer and copied to a vector of their
    // own size: a frame keeps 8 bytes per candidate it has, not per candidate it might have.
    candidates_.clear();
    candidates_.push_back({0.0f, static_cast<float>(unvoiced)});
    if (correlate) correlator_.Correlate(xs, local_mean, out.periodicity, candidates_);
    out.candidates.assign(candidates_.begin(), candidates_.end());
  }

 private:
  const PitchParams& params_;
  double fs_;
  FrameLevels levels_;
  FrameCorrelator correlator_;
  std::vector<float> scratch_;
  std::vector<Candidate> candidates_;  // The frame's, while it is analysed.
};

// RangeAnalyzer's frames on up to `jobs` threads (ResolveJobs, at each call): consecutive
// blocks of frames, each analysed by one of a pool of analyzers, made when a thread first
// needs one and reused after. A frame's analysis depends on its samples, the global peak and
// the parameters only (the analyzer's buffers are overwritten before they are read), so the
// frames are bit for bit those of one RangeAnalyzer, whatever the threads and blocks.
class ParallelRangeAnalyzer {
 public:
  // `params` must outlive the analyzer.
  ParallelRangeAnalyzer(const PitchParams& params, double fs, int jobs)
      : params_(params), fs_(fs), jobs_(jobs) {
    idle_.push_back(std::make_unique<RangeAnalyzer>(params_, fs_));
    first_ = idle_.front().get();
  }

  std::pair<int64_t, int64_t> Needs(const FrameGrid& grid, int64_t k0, int64_t k1,
                                    int64_t total) const {
    return first_->Needs(grid, k0, k1, total);
  }

  // Frames [k0, k1) of `grid` into `frames` (resized to k1 - k0). `ready(from, to)`, when
  // given, runs on the calling thread while the threads work, once for each run of frames
  // [from, to) (indices into `frames`) that has become complete, in order, covering all.
  void Analyze(const SampleSpan& x, double global_peak, const FrameGrid& grid, int64_t k0,
               int64_t k1, std::vector<FrameAnalysis>& frames,
               const std::function<void(size_t, size_t)>& ready = {}) {
    const int64_t count = k1 - k0;
    headmotion::internal::AssignLarge(frames, static_cast<size_t>(count), FrameAnalysis{});
    const int threads = ResolveJobs(jobs_);
    // Several blocks per thread, so that a thread slowed by other work on its core does not
    // hold up the others at the end; large enough that handing them out costs nothing. A
    // search that follows the analysis (`ready`) waits only for the last block: smaller
    // blocks then.
    const int64_t most = ready ? 256 : 1024;
    const int64_t block =
        threads == 1 ? count
                     : std::clamp<int64_t>((count + 8 * threads - 1) / (8 * threads), 32, most);
    const auto blocks = static_cast<size_t>((count + block - 1) / block);
    // Blocks are handed out in order and finish in about that order: the complete prefix
    // grows as they do.
    std::vector<char> finished;
    size_t prefix = 0;
    std::function<void(size_t)> done;
    if (ready) {
      finished.assign(blocks, 0);
      done = [&](size_t b) {
        finished[b] = 1;
        const size_t from = prefix;
        while (prefix < blocks && finished[prefix]) ++prefix;
        if (prefix == from) return;
        ready(from * static_cast<size_t>(block),
              std::min(prefix * static_cast<size_t>(block), static_cast<size_t>(count)));
      };
    }
    ForEach(
        blocks,
        [&](size_t b, RangeAnalyzer& analyzer) {
          const int64_t from = k0 + static_cast<int64_t>(b) * block;
          const int64_t to = std::min(k1, from + block);
          analyzer.Analyze(x, global_peak, grid, from, to, frames.data() + (from - k0));
        },
        done);
  }

  // work(i, analyzer) for every i in [0, count), on up to `jobs` threads; done(i) on the
  // calling thread after each (ParallelFor).
  template <typename Work>
  void ForEach(size_t count, Work&& work, const std::function<void(size_t)>& done = {}) {
    ParallelFor(
        count, jobs_,
        [&](size_t i) {
          std::unique_ptr<RangeAnalyzer> analyzer = Take();
          work(i, *analyzer);
          std::lock_guard<std::mutex> lock(mutex_);
          idle_.push_back(std::move(analyzer));
        },
        done);
  }

 private:
  std::unique_ptr<RangeAnalyzer> Take() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) {
        std::unique_ptr<RangeAnalyzer> analyzer = std::move(idle_.back());
        idle_.pop_back();
        return analyzer;
      }
    }
    return std::make_unique<RangeAnalyzer>(params_, fs_);
  }

  const PitchParams& params_;
  double fs_;
  int jobs_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<RangeAnalyzer>> idle_;
  const RangeAnalyzer* first_ = nullptr;  // For Needs (every analyzer's shape is the same).
};

// Sum and extremes of samples, for the global mean and peak.
struct SignalLevels {
  double sum = 0.0;
  float lo = 0.0f, hi = 0.0f;
};

// Levels of x[0, n) added to `levels` (whose extremes start at the first sample seen).
SignalLevels MeasureLevels(const float* x, int64_t n, SignalLevels levels = {}, bool first = true) {
  if (n <= 0) return levels;
  if (first) levels.lo = levels.hi = x[0];
  float lo = levels.lo, hi = levels.hi;
  levels.sum += internal::ChainedTerms(n, [x, &lo, &hi](int64_t i) {
    lo = std::min(lo, x[i]);
    hi = std::max(hi, x[i]);
    return static_cast<double>(x[i]);
  });
  levels.lo = lo;
  levels.hi = hi;
  return levels;
}

// MeasureLevels of the samples integers[0, n) / 32768, the same numbers: every partial sum of
// such samples is a multiple of 2^-15 below 2^38 in size, so the float sums are exact in any
// order, and equal to the integers' sum scaled.
SignalLevels MeasureIntegerLevels(const int16_t* x, int64_t n) {
  SignalLevels levels;
  if (n <= 0) return levels;
  int64_t sum = 0;
  int16_t lo = x[0], hi = x[0];
  constexpr int64_t kBlock = 1 << 16;  // Sums of a block fit in 32 bits.
  for (int64_t from = 0; from < n; from += kBlock) {
    const int64_t to = std::min(n, from + kBlock);
    int32_t part = 0;
    for (int64_t i = from; i < to; ++i) {
      part += x[i];
      lo = std::min(lo, x[i]);
      hi = std::max(hi, x[i]);
    }
    sum += part;
  }
  constexpr double kScale = 1.0 / 32768.0;
  levels.sum = static_cast<double>(sum) * kScale;
  levels.lo = static_cast<float>(lo) * static_cast<float>(kScale);
  levels.hi = static_cast<float>(hi) * static_cast<float>(kScale);
  return levels;
}

// Peak of |x - mean| from the extremes: max(max - mean, mean - min).
double GlobalPeak(double mean, float lo, float hi) {
  return std::max(static_cast<double>(hi) - mean, mean - static_cast<double>(lo));
}

// MeasureLevels of a decoded signal that arrives in blocks of any size, with the same numbers
// as one call over all of it: ChainedTerms' four running sums carry over from block to block
// (a quad that a block leaves incomplete waits for the next), and the last samples that make
// no quad go to the first sum at the end, as ChainedTerms' tail does.
class LevelMeter {
 public:
  void Add(const float* x, int64_t n) {
    if (n <= 0) return;
    if (count_ == 0) lo_ = hi_ = x[0];
    int64_t i = 0;
    for (; i < n && pending_ > 0 && pending_ < 4; ++i) Take(x[i], quad_[pending_++]);
    if (pending_ == 4) Flush();
    if (pending_ == 0 && i + 4 <= n) {
      // The four sums in the lanes of two vectors (each lane adds its terms in order), the
      // extremes per lane and then across (the same extremes in any order: decoded samples
      // are finite, and the sign of a zero extreme does not change the global peak); 16-byte
      // vectors, which the baseline instruction set keeps in registers.
      using V2D = double __attribute__((vector_size(16)));
      using V2F = float __attribute__((vector_size(8)));
      using V4F = float __attribute__((vector_size(16)));
      V2D part01 = {part_[0], part_[1]}, part23 = {part_[2], part_[3]};
      V4F lo = {lo_, lo_, lo_, lo_}, hi = {hi_, hi_, hi_, hi_};
      for (; i + 4 <= n; i += 4) {
        V4F v;
        std::memcpy(&v, x + i, sizeof v);
        const V2F v01 = __builtin_shufflevector(v, v, 0, 1);
        const V2F v23 = __builtin_shufflevector(v, v, 2, 3);
        part01 += __builtin_convertvector(v01, V2D);
        part23 += __builtin_convertvector(v23, V2D);
        lo = v < lo ? v : lo;
        hi = hi < v ? v : hi;
      }
      const double part[4] = {part01[0], part01[1], part23[0], part23[1]};
      for (int j = 0; j < 4; ++j) {
        part_[j] = part[j];
        lo_ = std::min(lo_, lo[j]);
        hi_ = std::max(hi_, hi[j]);
      }
    }
    for (; i < n; ++i) Take(x[i], quad_[pending_++]);
    if (pending_ == 4) Flush();
    count_ += n;
  }

  SignalLevels Levels() const {
    double first = part_[0];
    for (int j = 0; j < pending_; ++j) first += static_cast<double>(quad_[j]);
    SignalLevels levels;
    levels.sum += (first + part_[1]) + (part_[2] + part_[3]);
    levels.lo = lo_;
    levels.hi = hi_;
    return levels;
  }

 private:
  void Take(float v, float& slot) {
    lo_ = std::min(lo_, v);
    hi_ = std::max(hi_, v);
    slot = v;
  }
  void Flush() {
    for (int j = 0; j < 4; ++j) part_[j] += static_cast<double>(quad_[j]);
    pending_ = 0;
  }

  double part_[4] = {0.0, 0.0, 0.0, 0.0};
  float quad_[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  int pending_ = 0;  // Samples in quad_.
  int64_t count_ = 0;
  float lo_ = 0.0f, hi_ = 0.0f;
};

}  // namespace

// The per-frame analysis of RangeAnalyzer for pitch/frame_analyzer.h.
struct internal::FrameAnalyzer::Impl {
  Impl(const PitchParams& p, double fs) : params(p), analyzer(params, fs) {}
  PitchParams params;
  RangeAnalyzer analyzer;  // Refers to `params`: Impl stays where it was allocated.
};

internal::FrameAnalyzer::FrameAnalyzer(const PitchParams& params, double fs)
    : impl_(std::make_unique<Impl>(params, fs)), fs_(fs) {}
internal::FrameAnalyzer::~FrameAnalyzer() = default;
int internal::FrameAnalyzer::window_samples() const { return impl_->analyzer.shape().n; }
int internal::FrameAnalyzer::extra() const { return impl_->analyzer.shape().extra(); }
int64_t internal::FrameAnalyzer::WindowStart(double t) const {
  return pitch::WindowStart(t, fs_, impl_->analyzer.shape().half);
}
void internal::FrameAnalyzer::Analyze(const float* x, double t, double global_peak,
                                      FrameAnalysis& out) {
  out.local_peak = out.intensity_db = out.periodicity = 0.0f;
  out.candidates.clear();
  impl_->analyzer.AnalyzeFrame(x, t, global_peak, out);
}
double internal::SignalPeak(double mean, float lo, float hi) { return GlobalPeak(mean, lo, hi); }
double internal::WholeSignalPeak(const float* x, int64_t n) {
  const SignalLevels levels = MeasureLevels(x, n);
  return GlobalPeak(levels.sum / static_cast<double>(std::max<int64_t>(n, 1)), levels.lo,
                    levels.hi);
}

namespace {

// The chosen candidates of `analysis` as pitch frames, frames [from, to) into out[0, to - from).
void WriteChosen(const std::vector<FrameAnalysis>& analysis, const std::vector<int>& chosen,
                 size_t from, size_t to, PitchFrame* out) {
  for (size_t k = from; k < to; ++k) {
    const FrameAnalysis& a = analysis[k];
    const Candidate& c = a.candidates[static_cast<size_t>(chosen[k])];
    PitchFrame& f = out[k - from];
    f.time_s = a.time_s;
    f.f0_hz = c.frequency_hz;
    f.strength = c.frequency_hz > 0.0f ? c.strength : a.periodicity;
    f.intensity_db = a.intensity_db;
  }
}

// The same, appended to `out`.
void AppendChosen(const std::vector<FrameAnalysis>& analysis, const std::vector<int>& chosen,
                  size_t from, size_t to, std::vector<PitchFrame>& out) {
  const size_t start = out.size();
  out.resize(start + (to - from));
  WriteChosen(analysis, chosen, from, to, out.data() + start);
}

std::vector<int> ChoosePath(const std::vector<FrameAnalysis>& analysis, const PitchParams& params) {
  return Backtrack(RunForward(BuildLattice(analysis, params)));
}

// Frames [k0, k1) of `grid` analysed into `frames` and the best path through them
// (ChoosePath's), searched on the calling thread as the threads finish blocks of frames.
std::vector<int> AnalyzeAndChoose(ParallelRangeAnalyzer& analyzers, const SampleSpan& x,
                                  double global_peak, const FrameGrid& grid, int64_t k0, int64_t k1,
                                  const PitchParams& params, std::vector<FrameAnalysis>& frames) {
  ForwardSearch search(params, k1 - k0);
  analyzers.Analyze(x, global_peak, grid, k0, k1, frames, [&](size_t from, size_t to) {
    for (size_t k = from; k < to; ++k) search.Add(frames[k]);
  });
  return Backtrack(search.Finish());
}

// PitchParams::speaker_range (pitch/speaker_range.h).
constexpr double kMinVoicedS = 0.25;      // Voiced time the first pass needs to narrow the range.
constexpr double kFirstPassMostS = 60.0;  // Frames the first pass analyses at most...
constexpr double kFirstPassPieceS = 2.0;  // ...in pieces this long, when the file is longer.

// Frames [first, second) of `grid` that the first pass analyses: all, or for long recordings
// pieces spread evenly over it.
std::vector<std::pair<int64_t, int64_t>> FirstPassPieces(const FrameGrid& grid) {
  const int64_t most = std::max<int64_t>(1, std::llround(kFirstPassMostS / grid.step_s));
  if (grid.count <= most) return {{0, grid.count}};
  const int64_t piece = std::max<int64_t>(1, std::llround(kFirstPassPieceS / grid.step_s));
  const int64_t n = std::max<int64_t>(2, most / piece);
  std::vector<std::pair<int64_t, int64_t>> pieces;
  for (int64_t i = 0; i < n; ++i) {
    const int64_t k0 = (grid.count - piece) * i / (n - 1);
    pieces.emplace_back(k0, k0 + piece);
  }
  return pieces;
}

// Appends the voiced F0 of the path `chosen` through `frames` to `f0`.
void AppendVoicedF0(const std::vector<FrameAnalysis>& frames, const std::vector<int>& chosen,
                    std::vector<float>& f0) {
  for (size_t k = 0; k < frames.size(); ++k) {
    const float hz = frames[k].candidates[static_cast<size_t>(chosen[k])].frequency_hz;
    if (hz > 0.0f) f0.push_back(hz);
  }
}

// The voiced F0 of the first pass over [floor_hz, ceiling_hz], piece after piece, each
// analysed and searched on its own; `hold(from, to)` gives a span holding samples [from, to)
// of the signal, going forward through it. Each piece's frames go to the threads.
template <typename Hold>
Result<std::vector<float>> FirstPassF0(const PitchParams& params, double fs, double global_peak,
                                       const FrameGrid& grid, int64_t total, int jobs,
                                       Hold&& hold) {
  ParallelRangeAnalyzer analyzers(params, fs, jobs);
  std::vector<FrameAnalysis> frames;
  std::vector<float> f0;
  for (const auto& [k0, k1] : FirstPassPieces(grid)) {
    const auto [from, to] = analyzers.Needs(grid, k0, k1, total);
    Result<SampleSpan> x = hold(from, to);
    if (!x) return x.error();
    AppendVoicedF0(frames,
                   AnalyzeAndChoose(analyzers, *x, global_peak, grid, k0, k1, params, frames), f0);
  }
  return f0;
}

// The same for a signal held whole. When there are pieces enough to keep the threads busy,
// whole pieces go to the threads (fewer, larger tasks than blocks of each piece's frames).
std::vector<float> FirstPassF0(const PitchParams& params, double fs, double global_peak,
                               const FrameGrid& grid, const SampleSpan& all, int jobs) {
  const std::vector<std::pair<int64_t, int64_t>> pieces = FirstPassPieces(grid);
  if (pieces.size() < 4 * static_cast<size_t>(ResolveJobs(jobs))) {
    return *FirstPassF0(params, fs, global_peak, grid, all.total, jobs,
                        [&](int64_t, int64_t) -> Result<SampleSpan> { return all; });
  }
  std::vector<std::vector<float>> piece_f0(pieces.size());
  ParallelRangeAnalyzer analyzers(params, fs, jobs);
  analyzers.ForEach(pieces.size(), [&](size_t i, RangeAnalyzer& analyzer) {
    const auto [k0, k1] = pieces[i];
    std::vector<FrameAnalysis> frames(static_cast<size_t>(k1 - k0));
    analyzer.Analyze(all, global_peak, grid, k0, k1, frames.data());
    AppendVoicedF0(frames, ChoosePath(frames, params), piece_f0[i]);
  });
  std::vector<float> f0;
  for (const std::vector<float>& p : piece_f0) f0.insert(f0.end(), p.begin(), p.end());
  return f0;
}

// The parameters of the final pass: `params` with the speaker's range when the first pass
// found enough voiced frames (`voiced_f0`, reordered here).
PitchParams SearchParams(const PitchParams& params, std::vector<float> voiced_f0) {
  PitchParams search = params;
  search.speaker_range = false;
  if (static_cast<double>(voiced_f0.size()) * params.time_step_s < kMinVoicedS) return search;
  auto quantile = [&](double q) {
    auto at = voiced_f0.begin() +
              static_cast<std::ptrdiff_t>(q * static_cast<double>(voiced_f0.size() - 1));
    std::nth_element(voiced_f0.begin(), at, voiced_f0.end());
    return static_cast<double>(*at);
  };
  const double q1 = quantile(0.25), q3 = quantile(0.75);
  // Voiced F0 lies within [floor, ceiling], so the narrowed floor stays below the ceiling.
  internal::NarrowToSpeaker(params, q1, q3, search);
  return search;
}

// The samples of a streamed file that the current piece reads, held in memory.
struct StreamWindow {
  StreamWindow(std::string p, audio::MonoStream s, int64_t n)
      : path(std::move(p)), stream(std::move(s)), total(n) {}
  std::string path;
  audio::MonoStream stream;
  int64_t total;               // Samples in the file.
  std::vector<float> samples;  // samples[i] is sample `offset` + i.
  int64_t offset = 0;
  bool exhausted = false;

  // Holds samples [from, to) (clipped to the file), dropping those before `from` as it reads,
  // so that memory holds the range and one block; ranges go forward through the file.
  Result<SampleSpan> Hold(int64_t from, int64_t to) {
    while (true) {
      const int64_t drop = std::min<int64_t>(from - offset, std::ssize(samples));
      if (drop > 0) {
        samples.erase(samples.begin(), samples.begin() + drop);
        offset += drop;
      }
      if (exhausted || offset + std::ssize(samples) >= to) break;
      Result<bool> more = stream.Read(samples);
      if (!more) return more.error();
      exhausted = !*more;
    }
    if (offset + std::ssize(samples) < to) {
      return MakeError(ErrorCode::kData, path, "", "the file changed while it was read");
    }
    return SampleSpan{samples.data(), offset, std::ssize(samples), total};
  }
};

Result<StreamWindow> OpenWindow(const std::string& path, const audio::DecodeOptions& decode,
                                int64_t total) {
  Result<audio::MonoStream> stream = audio::MonoStream::Open(path, decode);
  if (!stream) return stream.error();
  return StreamWindow(path, std::move(*stream), total);
}

}  // namespace

namespace {

// A whole signal ready for analysis: Praat's frame grid and the global peak.
struct WholeSignal {
  FrameGrid grid;
  double global_peak = 0.0;
  SampleSpan all;
};

// The samples `all` (all.total of them, at `sample_rate`) with their levels (MeasureLevels').
Result<WholeSignal> Prepare(const SampleSpan& all, double sample_rate, const PitchParams& params,
                            const SignalLevels& levels) {
  HM_RETURN_IF_ERROR(params.Validate(sample_rate));
  const int64_t n = all.total;
  const double duration_s = static_cast<double>(n) / sample_rate;
  HM_RETURN_IF_ERROR(CheckFrameCount(duration_s, params));
  WholeSignal whole;
  whole.grid = MakeFrameGrid(duration_s, params.window_s(), params.time_step_s);
  if (whole.grid.count == 0) return TooShort(duration_s, params);
  const double mean = levels.sum / static_cast<double>(std::max<int64_t>(n, 1));
  whole.global_peak = GlobalPeak(mean, levels.lo, levels.hi);
  whole.all = all;
  return whole;
}

SampleSpan SpanOf(const audio::Signal& signal) {
  const auto n = static_cast<int64_t>(signal.samples.size());
  return {signal.samples.data(), 0, n, n};
}

Result<WholeSignal> Prepare(const audio::Signal& signal, const PitchParams& params) {
  const SampleSpan all = SpanOf(signal);
  return Prepare(all, signal.sample_rate, params, MeasureLevels(all.data, all.total));
}

}  // namespace

Result<std::vector<FrameAnalysis>> AnalyzeFrames(const audio::Signal& signal,
                                                 const PitchParams& params, FrameGrid* grid_out,
                                                 int jobs) {
  Result<WholeSignal> whole = Prepare(signal, params);
  if (!whole) return whole.error();
  ParallelRangeAnalyzer analyzers(params, signal.sample_rate, jobs);
  std::vector<FrameAnalysis> frames;
  analyzers.Analyze(whole->all, whole->global_peak, whole->grid, 0, whole->grid.count, frames);
  if (grid_out) *grid_out = whole->grid;
  return frames;
}

namespace {

// The track of a prepared whole signal at `fs`, lasting `duration_s`.
PitchTrack TrackWhole(const WholeSignal& whole, double fs, double duration_s,
                      const PitchParams& params, const TrackOptions& options) {
  PitchTrack track;
  track.params = params;
  track.sample_rate = fs;
  track.duration_s = duration_s;
  track.grid = whole.grid;
  PitchParams search = params;
  if (params.speaker_range) {
    search = SearchParams(
        params, FirstPassF0(params, fs, whole.global_peak, track.grid, whole.all, options.jobs));
  }
  track.search_floor_hz = search.floor_hz;
  track.search_ceiling_hz = search.ceiling_hz;
  ParallelRangeAnalyzer analyzers(search, fs, options.jobs);
  std::vector<FrameAnalysis> analysis;
  const std::vector<int> chosen = AnalyzeAndChoose(
      analyzers, whole.all, whole.global_peak, track.grid, 0, track.grid.count, search, analysis);
  // In blocks on the threads: reading each frame's candidates is a walk through the heap.
  headmotion::internal::AssignLarge(track.frames, analysis.size(), PitchFrame{});
  constexpr size_t kBlock = 4096;
  ParallelFor((analysis.size() + kBlock - 1) / kBlock, options.jobs, [&](size_t b) {
    const size_t from = b * kBlock, to = std::min(analysis.size(), from + kBlock);
    WriteChosen(analysis, chosen, from, to, track.frames.data() + from);
  });
  if (options.keep_candidates) track.analysis = std::move(analysis);
  return track;
}

// A file decoded whole. One channel of 16-bit PCM at its own rate is kept as the integers
// (half the memory; converted frame by frame as the analysis reads them, to the same floats),
// read in parts on the threads; anything else as audio::DecodeMono's floats, with the levels
// measured block by block as it is read, while each block is still in the cache.
struct DecodedFile {
  audio::Signal signal;                 // Without samples when `integers` holds them.
  std::unique_ptr<int16_t[]> integers;  // `count` samples; sample i is integers[i] / 32768.
  int64_t count = 0;
  SignalLevels levels;

  SampleSpan All() const {
    if (integers) return {nullptr, 0, count, count, integers.get()};
    return SpanOf(signal);
  }
};

// The levels of two parts of a signal as one (the integer levels' sums are exact).
SignalLevels Join(const SignalLevels& a, const SignalLevels& b) {
  return {a.sum + b.sum, std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}

// The `frames` integers of a one-channel 16-bit PCM file into out.integers, in up to `jobs`
// parts of at least a million samples, each read by a stream of its own (`first`, already
// open, reads part 0) into its own pages, which it maps first (PrefaultPages), and measured
// while in the cache. A part that ends early is the file's truncation.
Status ReadIntegerParts(const std::string& path, const audio::DecodeOptions& decode,
                        audio::MonoStream& first, int64_t frames, int jobs, DecodedFile& out) {
  constexpr int64_t kLeastPart = int64_t{1} << 20;
  const int64_t parts =
      std::clamp<int64_t>(frames / kLeastPart, 1, static_cast<int64_t>(ResolveJobs(jobs)));
  out.integers.reset(new int16_t[static_cast<size_t>(frames)]);
  out.count = frames;
  headmotion::internal::AdviseHugePages(out.integers.get(), static_cast<size_t>(frames) * 2);
  std::vector<Status> status(static_cast<size_t>(parts));
  std::vector<SignalLevels> levels(static_cast<size_t>(parts));
  ParallelFor(static_cast<size_t>(parts), jobs, [&](size_t p) {
    const int64_t from = frames * static_cast<int64_t>(p) / parts;
    const int64_t to = frames * static_cast<int64_t>(p + 1) / parts;
    int16_t* part = out.integers.get() + from;
    headmotion::internal::PrefaultPages(part, static_cast<size_t>(to - from) * 2);
    std::optional<audio::MonoStream> own;
    audio::MonoStream* stream = &first;
    if (p > 0) {
      Result<audio::MonoStream> opened = audio::MonoStream::Open(path, decode);
      if (!opened) {
        status[p] = opened.error();
        return;
      }
      own.emplace(std::move(*opened));
      stream = &*own;
      if (Status moved = stream->SeekIntegers(from); !moved) {
        status[p] = moved;
        return;
      }
    }
    Result<int64_t> got = stream->ReadIntegersInto(part, to - from);
    if (!got) {
      status[p] = got.error();
      return;
    }
    if (*got < to - from) {
      status[p] =
          MakeError(ErrorCode::kFormat, path, "",
                    "truncated: the header declares " + std::to_string(frames) +
                        " samples but only " + std::to_string(from + *got) + " could be decoded");
      return;
    }
    levels[p] = MeasureIntegerLevels(part, to - from);
  });
  for (const Status& s : status) HM_RETURN_IF_ERROR(s);
  out.levels = levels[0];
  for (size_t p = 1; p < levels.size(); ++p) out.levels = Join(out.levels, levels[p]);
  return Status::Ok();
}

Result<DecodedFile> DecodeWhole(const std::string& path, const audio::DecodeOptions& decode,
                                int jobs) {
  Result<audio::MonoStream> stream = audio::MonoStream::Open(path, decode);
  if (!stream) return stream.error();
  DecodedFile out;
  audio::Signal& signal = out.signal;
  signal.sample_rate = stream->sample_rate();
  signal.source = stream->source();
  // As DecodeMono: the header's frame count is a hint, at most what the bytes could hold.
  std::error_code ec;
  uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) bytes = 0;
  const audio::AudioInfo& info = stream->source();
  // One channel of 16-bit PCM holds at most half its bytes in samples: a header that claims
  // more is read block by block as any other file (and then fails as truncated).
  if (stream->integers() && static_cast<uint64_t>(info.frames) <= bytes / 2) {
    HM_RETURN_IF_ERROR(ReadIntegerParts(path, decode, *stream, info.frames, jobs, out));
    signal.source.frames = out.count;
    return out;
  }
  auto hint = std::min<uint64_t>(static_cast<uint64_t>(info.frames), bytes * 16 + 1024);
  hint = static_cast<uint64_t>(static_cast<double>(hint) * signal.sample_rate / info.sample_rate) +
         1024;
  headmotion::internal::ReserveLarge(signal.samples, static_cast<size_t>(hint));
  LevelMeter meter;
  while (true) {
    const size_t before = signal.samples.size();
    Result<bool> more = stream->Read(signal.samples);
    if (!more) return more.error();
    if (!*more) break;
    meter.Add(signal.samples.data() + before, static_cast<int64_t>(signal.samples.size() - before));
  }
  signal.source = stream->source();
  out.levels = meter.Levels();
  return out;
}

}  // namespace

Result<PitchTrack> TrackPitch(const audio::Signal& signal, const PitchParams& params,
                              const TrackOptions& options) {
  Result<WholeSignal> whole = Prepare(signal, params);
  if (!whole) return whole.error().InFile(signal.source.path);
  return TrackWhole(*whole, signal.sample_rate, signal.duration_s(), params, options);
}

struct PitchFileStream::State {
  State(const PitchParams& pp, const PitchParams& search_params, const FileTrackOptions& o,
        double fs, StreamWindow w)
      : params(pp),
        search(search_params),
        options(o),
        sample_rate(fs),
        analyzers(search, fs, o.jobs),
        window(std::move(w)) {}
  PitchParams params;
  PitchParams search;  // The final pass's parameters.
  FileTrackOptions options;
  double sample_rate;
  ParallelRangeAnalyzer analyzers;  // Refers to `search`: State stays where it was allocated.
  StreamWindow window;
  FrameGrid grid;
  double duration_s = 0.0;
  double global_peak = 0.0;
  int64_t next = 0;  // First frame of the next piece.
  std::vector<FrameAnalysis> analysis;
};

PitchFileStream::PitchFileStream(std::unique_ptr<State> state) : state_(std::move(state)) {}
PitchFileStream::PitchFileStream(PitchFileStream&&) noexcept = default;
PitchFileStream& PitchFileStream::operator=(PitchFileStream&&) noexcept = default;
PitchFileStream::~PitchFileStream() = default;
const FrameGrid& PitchFileStream::grid() const { return state_->grid; }
const PitchParams& PitchFileStream::params() const { return state_->params; }
double PitchFileStream::search_floor_hz() const { return state_->search.floor_hz; }
double PitchFileStream::search_ceiling_hz() const { return state_->search.ceiling_hz; }
double PitchFileStream::sample_rate() const { return state_->sample_rate; }
double PitchFileStream::duration_s() const { return state_->duration_s; }
int64_t PitchFileStream::next_frame() const { return state_->next; }

Result<PitchFileStream> PitchFileStream::Open(const std::string& path, const PitchParams& params,
                                              const FileTrackOptions& options) {
  // Reading 1: the length, mean and extremes that the frame grid and the silence threshold
  // need (Praat's global peak is over the whole sound).
  Result<audio::MonoStream> first = audio::MonoStream::Open(path, options.decode);
  if (!first) return first.error();
  const double fs = first->sample_rate();
  if (Status valid = params.Validate(fs); !valid) return valid.error().InFile(path);
  int64_t total = 0;
  SignalLevels levels;
  std::vector<float> block;
  while (true) {
    block.clear();
    Result<bool> more = first->Read(block);
    if (!more) return more.error();
    if (!*more) break;
    const auto size = static_cast<int64_t>(block.size());
    levels = MeasureLevels(block.data(), size, levels, total == 0);
    total += size;
  }
  const double mean = levels.sum / static_cast<double>(std::max<int64_t>(total, 1));
  const double duration_s = static_cast<double>(total) / fs;
  if (Status frames = CheckFrameCount(duration_s, params); !frames) {
    return frames.error().InFile(path);
  }
  const FrameGrid grid = MakeFrameGrid(duration_s, params.window_s(), params.time_step_s);
  if (grid.count == 0) return TooShort(duration_s, params).InFile(path);
  const double global_peak = GlobalPeak(mean, levels.lo, levels.hi);
  // Reading 2, with speaker_range: the first pass, over pieces in file order.
  PitchParams search = params;
  if (params.speaker_range) {
    Result<StreamWindow> window = OpenWindow(path, options.decode, total);
    if (!window) return window.error();
    Result<std::vector<float>> f0 =
        FirstPassF0(params, fs, global_peak, grid, total, options.jobs,
                    [&](int64_t from, int64_t to) { return window->Hold(from, to); });
    if (!f0) return f0.error();
    search = SearchParams(params, std::move(*f0));
  }
  // The last reading goes with the pieces.
  Result<StreamWindow> window = OpenWindow(path, options.decode, total);
  if (!window) return window.error();
  auto state = std::make_unique<State>(params, search, options, fs, std::move(*window));
  state->duration_s = duration_s;
  state->grid = grid;
  state->global_peak = global_peak;
  return PitchFileStream(std::move(state));
}

Result<bool> PitchFileStream::Next(std::vector<PitchFrame>& out) {
  // Each piece is searched with `overlap` frames of context on both sides (the best path
  // forgets its start within a few frames), holding only the samples the piece reads.
  State& s = *state_;
  const FrameGrid& grid = s.grid;
  if (s.next >= grid.count) return false;
  const auto piece = std::max<int64_t>(1, std::llround(s.options.piece_s / s.params.time_step_s));
  const auto overlap =
      std::max<int64_t>(0, std::llround(s.options.overlap_s / s.params.time_step_s));
  const int64_t k0 = s.next;
  const int64_t k1 = std::min(grid.count, k0 + piece);
  const int64_t a = std::max<int64_t>(0, k0 - overlap);
  const int64_t b = std::min(grid.count, k1 + overlap);
  const auto [need_from, need_to] = s.analyzers.Needs(grid, a, b, s.window.total);
  Result<SampleSpan> x = s.window.Hold(need_from, need_to);
  if (!x) return x.error();
  const std::vector<int> chosen =
      AnalyzeAndChoose(s.analyzers, *x, s.global_peak, grid, a, b, s.search, s.analysis);
  AppendChosen(s.analysis, chosen, static_cast<size_t>(k0 - a), static_cast<size_t>(k1 - a), out);
  s.next = k1;
  return true;
}

Result<PitchTrack> TrackPitchFile(const std::string& path, const PitchParams& params,
                                  const FileTrackOptions& options) {
  Result<audio::AudioInfo> info = audio::Probe(path, options.decode);
  if (!info) return info.error();
  if (info->duration_s() <= options.whole_below_s) {
    Result<DecodedFile> decoded = DecodeWhole(path, options.decode, options.jobs);
    if (!decoded) return decoded.error();
    const double fs = decoded->signal.sample_rate;
    Result<WholeSignal> whole = Prepare(decoded->All(), fs, params, decoded->levels);
    if (!whole) return whole.error().InFile(path);
    TrackOptions track_options;
    track_options.jobs = options.jobs;
    return TrackWhole(*whole, fs, static_cast<double>(whole->all.total) / fs, params,
                      track_options);
  }
  Result<PitchFileStream> stream = PitchFileStream::Open(path, params, options);
  if (!stream) return stream.error();
  PitchTrack track;
  track.params = params;
  track.search_floor_hz = stream->search_floor_hz();
  track.search_ceiling_hz = stream->search_ceiling_hz();
  track.sample_rate = stream->sample_rate();
  track.duration_s = stream->duration_s();
  track.grid = stream->grid();
  track.frames.reserve(static_cast<size_t>(track.grid.count));
  while (true) {
    Result<bool> more = stream->Next(track.frames);
    if (!more) return more.error();
    if (!*more) break;
  }
  return track;
}

}  // namespace headmotion::pitch
