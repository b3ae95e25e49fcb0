#include "headmotion/pitch/stream.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "headmotion/core/text.h"
#include "pitch/frame_analyzer.h"
#include "pitch/speaker_range.h"

namespace headmotion::pitch {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Resolution of the online F0 histogram: 1/48 octave (25 cents, 1.5 %), far finer than the
// factors above, and a few hundred bins for any range.
constexpr int kBinsPerOctave = 48;
// The range changes when a bound moves by more than this many bins (1/16 octave, 4.4 %).
constexpr double kHysteresisBins = 3.0;

Error StreamError(const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, message);
}

// Voiced F0 heard so far, as a log-frequency histogram over [floor, ceiling]: its quartiles
// for the speaker's range in bounded memory.
class F0Histogram {
 public:
  F0Histogram(double floor_hz, double ceiling_hz)
      : floor_hz_(floor_hz),
        counts_(static_cast<size_t>(std::ceil(std::log2(ceiling_hz / floor_hz) * kBinsPerOctave)) +
                1) {}

  void Add(double f0_hz) {
    const double bin = std::floor(std::log2(f0_hz / floor_hz_) * kBinsPerOctave);
    const auto i =
        static_cast<size_t>(std::clamp(bin, 0.0, static_cast<double>(counts_.size() - 1)));
    ++counts_[i];
    ++total_;
  }
  int64_t total() const { return total_; }

  // The value of rank floor(q (total - 1)) in sorted order (the rule of tracker.cc), as the
  // centre of its bin.
  double Quantile(double q) const {
    const auto rank = static_cast<int64_t>(q * static_cast<double>(total_ - 1));
    int64_t below = 0;
    size_t i = 0;
    for (; i + 1 < counts_.size(); ++i) {
      below += counts_[i];
      if (below > rank) break;
    }
    return floor_hz_ * std::exp2((static_cast<double>(i) + 0.5) / kBinsPerOctave);
  }
  size_t memory_bytes() const { return counts_.capacity() * sizeof(int64_t); }

 private:
  double floor_hz_;
  std::vector<int64_t> counts_;
  int64_t total_ = 0;
};

}  // namespace

Status StreamParams::Validate() const {
  if (lag_frames < 0 || lag_frames > 100000) {
    return StreamError("the stream's lag must lie in [0, 100000] frames");
  }
  if (!std::isfinite(first_frame_s)) return StreamError("the first frame time must be finite");
  if (!(peak_hint >= 0.0) || !std::isfinite(peak_hint)) {
    return StreamError("the peak hint must be finite and >= 0");
  }
  if (!(peak_floor >= 0.0) || !std::isfinite(peak_floor)) {
    return StreamError("the peak floor must be finite and >= 0");
  }
  if (!(peak_warmup_s >= 0.0) || !(peak_warmup_s <= 60.0)) {
    return StreamError("the peak warm-up must lie in [0, 60] s");
  }
  if (!(range_min_voiced_s >= 0.0) || !std::isfinite(range_min_voiced_s)) {
    return StreamError("the voiced time before the range narrows must be finite and >= 0");
  }
  if (!(range_update_s > 0.0) || !std::isfinite(range_update_s)) {
    return StreamError("the range update interval must be finite and positive");
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// FixedLagPath

FixedLagPath::FixedLagPath(int width, int lag, float octave_jump_cost, float voiced_unvoiced_cost)
    : width_(width), lag_(lag) {
  HM_ASSERT(width > 0 && lag >= 0);
  costs_.width = width;
  costs_.octave_jump_cost = octave_jump_cost;
  costs_.voiced_unvoiced_cost = voiced_unvoiced_cost;
  const size_t ring = static_cast<size_t>(lag + 1) * static_cast<size_t>(width);
  frequency_.assign(ring, -1.0f);
  back_.assign(ring, -1);
  score_.assign(static_cast<size_t>(width), -kInf);
  next_score_.assign(static_cast<size_t>(width), -kInf);
}

int FixedLagPath::Push(const float* frequency_hz, const float* local_score) {
  // The forward step of RunForward (path_finder.cc), one frame, over a ring of lag + 1 frames.
  const size_t w = static_cast<size_t>(width_);
  const size_t ring = static_cast<size_t>(lag_ + 1);
  const size_t cur = static_cast<size_t>(frames_ % static_cast<int64_t>(ring)) * w;
  const size_t prev =
      static_cast<size_t>((frames_ + static_cast<int64_t>(ring) - 1) % static_cast<int64_t>(ring)) *
      w;
  std::copy(frequency_hz, frequency_hz + w, frequency_.begin() + static_cast<std::ptrdiff_t>(cur));
  for (size_t j2 = 0; j2 < w; ++j2) {
    next_score_[j2] = -kInf;
    back_[cur + j2] = -1;
    const float f2 = frequency_hz[j2];
    if (f2 < 0.0f) continue;
    if (frames_ == 0) {
      next_score_[j2] = local_score[j2];
      continue;
    }
    double best = -kInf;
    int best_j1 = -1;
    for (size_t j1 = 0; j1 < w; ++j1) {
      const float f1 = frequency_[prev + j1];
      if (f1 < 0.0f) continue;
      const double value = score_[j1] - TransitionCost(costs_, f1, f2);
      if (value > best) {  // Strict: ties keep the lowest index.
        best = value;
        best_j1 = static_cast<int>(j1);
      }
    }
    next_score_[j2] = best + local_score[j2];
    back_[cur + j2] = best_j1;
  }
  score_.swap(next_score_);
  ++frames_;
  if (frames_ <= lag_) return -1;
  return Trace(frames_ - 1, frames_ - 1 - lag_);
}

// The node of frame `to` on the best path ending in frame `from` (to <= from, both in the ring).
int FixedLagPath::Trace(int64_t from, int64_t to) const {
  const size_t w = static_cast<size_t>(width_);
  const auto ring = static_cast<int64_t>(lag_ + 1);
  int best = 0;
  for (size_t j = 1; j < w; ++j) {
    if (score_[j] > score_[static_cast<size_t>(best)]) best = static_cast<int>(j);
  }
  for (int64_t k = from; k > to; --k) {
    best = back_[static_cast<size_t>(k % ring) * w + static_cast<size_t>(best)];
  }
  return best;
}

float FixedLagPath::Frequency(int64_t k, int node) const {
  HM_ASSERT(k >= frames_ - 1 - lag_ && k < frames_ && node >= 0 && node < width_);
  const auto slot = static_cast<size_t>(k % static_cast<int64_t>(lag_ + 1));
  return frequency_[slot * static_cast<size_t>(width_) + static_cast<size_t>(node)];
}

void FixedLagPath::Finish(std::vector<int>& chosen) {
  const int64_t first = std::max<int64_t>(0, frames_ - lag_);
  for (int64_t k = first; k < frames_; ++k) chosen.push_back(Trace(frames_ - 1, k));
  frames_ = 0;
  std::fill(score_.begin(), score_.end(), -kInf);
}

size_t FixedLagPath::memory_bytes() const {
  return frequency_.capacity() * sizeof(float) + back_.capacity() * sizeof(int) +
         (score_.capacity() + next_score_.capacity()) * sizeof(double);
}

// ---------------------------------------------------------------------------------------------
// PitchStream

struct PitchStream::State {
  State(double fs, const PitchParams& p, const StreamParams& s)
      : sample_rate(fs), params(p), stream(s), search(p) {
    search.speaker_range = false;
  }

  double sample_rate;
  PitchParams params;  // As given.
  StreamParams stream;
  PitchParams search;  // The final pass's range (== params' when not narrowed).
  Status status;
  bool finished = false;

  FrameGrid grid;  // count unused: the stream's length is not known.
  double window_s = 0.0;
  int width = 0;
  int lag = 0;
  float octave_jump_cost = 0.0f, voiced_unvoiced_cost = 0.0f;

  // Analysis over the given range (the only pass without speaker_range, the first pass with
  // it) and, once the range narrows, the final pass's.
  std::unique_ptr<internal::FrameAnalyzer> given;
  std::unique_ptr<internal::FrameAnalyzer> narrowed;
  FrameAnalysis given_frame, narrowed_frame;
  std::unique_ptr<FixedLagPath> first_path, final_path;
  std::unique_ptr<F0Histogram> histogram;
  int64_t update_frames = 1;

  // Samples: a ring written twice (at i and i + capacity), so that any run of up to
  // `capacity` recent samples is contiguous.
  std::vector<float> ring;
  int64_t capacity = 0;
  std::vector<float> scratch;  // A window with zeros outside the samples heard.
  int64_t heard = 0;
  int64_t warmup_samples = 0;
  double sum = 0.0;
  float lo = 0.0f, hi = 0.0f;

  int64_t next_frame = 0;  // Next frame to analyse...
  int64_t ready_at = 0;    // ...once this many samples have been heard.
  int64_t returned = 0;

  // The frames analysed but not yet decided, by frame modulo lag + 1.
  std::vector<Candidate> slot_candidates;  // (lag + 1) x width.
  std::vector<double> slot_time;
  std::vector<float> slot_intensity, slot_periodicity;
  std::vector<float> node_frequency, node_score;  // One frame's nodes, for the path.
  std::vector<float> first_frequency, first_score;
  std::vector<int> chosen;

  void Init();
  int64_t FramesFitting(int64_t samples) const;
  int64_t ReadyAt(int64_t k) const;
  double Peak() const;
  const float* Window(const internal::FrameAnalyzer& a, double t);
  void AnalyzeNext(std::vector<PitchFrame>& out);
  void FillNodes(const FrameAnalysis& a, const PitchParams& p, std::vector<float>& frequency,
                 std::vector<float>& score) const;
  void UpdateRange();
  void Emit(int64_t k, int node, std::vector<PitchFrame>& out);
};

void PitchStream::State::Init() {
  const double fs = sample_rate;
  window_s = params.window_s();
  grid.step_s = params.time_step_s;
  grid.first_time_s = stream.first_frame_s < 0.0 ? 0.5 * window_s : stream.first_frame_s;
  width = params.max_candidates;
  lag = stream.lag_frames;
  const double correction = 0.01 / params.time_step_s;  // As BuildLattice.
  octave_jump_cost = static_cast<float>(params.octave_jump_cost * correction);
  voiced_unvoiced_cost = static_cast<float>(params.voiced_unvoiced_cost * correction);
  PitchParams single = params;
  single.speaker_range = false;
  given = std::make_unique<internal::FrameAnalyzer>(single, fs);
  final_path = std::make_unique<FixedLagPath>(width, lag, octave_jump_cost, voiced_unvoiced_cost);
  if (params.speaker_range) {
    first_path = std::make_unique<FixedLagPath>(width, lag, octave_jump_cost, voiced_unvoiced_cost);
    histogram = std::make_unique<F0Histogram>(params.floor_hz, params.ceiling_hz);
    update_frames = std::max<int64_t>(1, std::llround(stream.range_update_s / params.time_step_s));
  }
  // The widest window (the given floor's) with its margins and one frame step of samples, or
  // the warm-up's samples and its last frames' windows.
  warmup_samples = static_cast<int64_t>(std::ceil(stream.peak_warmup_s * fs));
  const int64_t span = given->window_samples() + 2 * given->extra() +
                       static_cast<int64_t>(std::ceil(params.time_step_s * fs)) + 64 +
                       warmup_samples;
  capacity = static_cast<int64_t>(std::bit_ceil(static_cast<uint64_t>(span)));
  ring.assign(static_cast<size_t>(2 * capacity), 0.0f);
  scratch.assign(static_cast<size_t>(given->window_samples() + 2 * given->extra()), 0.0f);
  const size_t slots = static_cast<size_t>(lag + 1);
  slot_candidates.assign(slots * static_cast<size_t>(width), Candidate{});
  slot_time.assign(slots, 0.0);
  slot_intensity.assign(slots, 0.0f);
  slot_periodicity.assign(slots, 0.0f);
  for (auto* v : {&node_frequency, &node_score, &first_frequency, &first_score}) {
    v->assign(static_cast<size_t>(width), 0.0f);
  }
  chosen.reserve(slots);
  given_frame.candidates.reserve(static_cast<size_t>(width));
  narrowed_frame.candidates.reserve(static_cast<size_t>(width));
  ready_at = ReadyAt(0);
}

// Frames whose window (of the given floor) fits in the first `samples` samples: the rule of
// MakeFrameGrid, so that with first_frame_s = grid.first_time_s the count equals the grid's.
int64_t PitchStream::State::FramesFitting(int64_t samples) const {
  const double duration_s = static_cast<double>(samples) / sample_rate;
  const double room = (duration_s - 0.5 * window_s - grid.first_time_s) / grid.step_s + 1e-9;
  return room < 0.0 ? 0 : static_cast<int64_t>(std::floor(room)) + 1;
}

// Samples needed before frame k is analysed: its window and margins, and the window of the
// given floor fits (FramesFitting).
int64_t PitchStream::State::ReadyAt(int64_t k) const {
  const int64_t end = given->WindowStart(grid.time_s(k)) + given->window_samples() + given->extra();
  const double fit_s = grid.time_s(k) + 0.5 * window_s;
  int64_t n = std::max<int64_t>(end, static_cast<int64_t>(std::floor(fit_s * sample_rate)) - 2);
  n = std::max<int64_t>(n, 1);
  while (FramesFitting(n) <= k) ++n;
  return std::max(n, warmup_samples);
}

double PitchStream::State::Peak() const {
  if (stream.peak_hint > 0.0) return stream.peak_hint;
  const double mean = heard > 0 ? sum / static_cast<double>(heard) : 0.0;
  return std::max(stream.peak_floor, internal::SignalPeak(mean, lo, hi));
}

// The samples of the window centred at t of analyser `a`, with its margins readable.
const float* PitchStream::State::Window(const internal::FrameAnalyzer& a, double t) {
  const int extra = a.extra();
  const int64_t from = a.WindowStart(t) - extra;
  const int64_t to = from + a.window_samples() + 2 * extra;
  HM_ASSERT(from >= heard - capacity);
  if (from >= 0 && to <= heard) {
    return ring.data() + (from & (capacity - 1)) + extra;
  }
  for (int64_t j = from; j < to; ++j) {
    scratch[static_cast<size_t>(j - from)] =
        j >= 0 && j < heard ? ring[static_cast<size_t>(j & (capacity - 1))] : 0.0f;
  }
  return scratch.data() + extra;
}

void PitchStream::State::FillNodes(const FrameAnalysis& a, const PitchParams& p,
                                   std::vector<float>& frequency, std::vector<float>& score) const {
  // As BuildLattice: unused nodes hold frequency -1 and are never chosen.
  std::fill(frequency.begin(), frequency.end(), -1.0f);
  std::fill(score.begin(), score.end(), -std::numeric_limits<float>::infinity());
  const size_t n = std::min(a.candidates.size(), static_cast<size_t>(width));
  for (size_t j = 0; j < n; ++j) {
    frequency[j] = a.candidates[j].frequency_hz;
    score[j] = LocalScore(a.candidates[j], p);
  }
}

// The final pass's range from the first pass's voiced F0 so far (tracker.cc's SearchParams).
void PitchStream::State::UpdateRange() {
  if (static_cast<double>(histogram->total()) * params.time_step_s < stream.range_min_voiced_s ||
      histogram->total() == 0) {
    return;
  }
  PitchParams next = search;
  internal::NarrowToSpeaker(params, histogram->Quantile(0.25), histogram->Quantile(0.75), next);
  // A new range means a new analysis window: only for a change of more than kHysteresisBins
  // (or back to the given range), so that a quartile wavering at a bin edge does not rebuild
  // the analysis every update.
  auto moved = [](double a, double b) {
    return std::abs(std::log2(a / b)) * kBinsPerOctave > kHysteresisBins;
  };
  const bool narrowed_now =
      search.floor_hz != params.floor_hz || search.ceiling_hz != params.ceiling_hz;
  if (narrowed_now && !moved(next.floor_hz, search.floor_hz) &&
      !moved(next.ceiling_hz, search.ceiling_hz)) {
    return;
  }
  if (!next.Validate(sample_rate)) return;  // A window too short for the rate: keep the range.
  search = next;
  if (search.floor_hz == params.floor_hz && search.ceiling_hz == params.ceiling_hz) {
    narrowed.reset();
  } else {
    narrowed = std::make_unique<internal::FrameAnalyzer>(search, sample_rate);
  }
}

void PitchStream::State::Emit(int64_t k, int node, std::vector<PitchFrame>& out) {
  HM_ASSERT(k == returned);
  const size_t slot = static_cast<size_t>(k % (lag + 1));
  const Candidate& c =
      slot_candidates[slot * static_cast<size_t>(width) + static_cast<size_t>(node)];
  PitchFrame f;  // As AppendChosen (tracker.cc).
  f.time_s = slot_time[slot];
  f.f0_hz = c.frequency_hz;
  f.strength = c.frequency_hz > 0.0f ? c.strength : slot_periodicity[slot];
  f.intensity_db = slot_intensity[slot];
  out.push_back(f);
  ++returned;
}

void PitchStream::State::AnalyzeNext(std::vector<PitchFrame>& out) {
  const int64_t k = next_frame++;
  const double t = grid.time_s(k);
  const double peak = Peak();
  given->Analyze(Window(*given, t), t, peak, given_frame);
  if (first_path) {
    FillNodes(given_frame, params, first_frequency, first_score);
    const int node = first_path->Push(first_frequency.data(), first_score.data());
    if (node >= 0) {
      // The first pass's frame k - lag is still in its path's ring.
      const float f0 = first_path->Frequency(k - lag, node);
      if (f0 > 0.0f) histogram->Add(f0);
    }
    if (k % update_frames == 0) UpdateRange();
  }
  const FrameAnalysis* a = &given_frame;
  if (narrowed) {
    narrowed->Analyze(Window(*narrowed, t), t, peak, narrowed_frame);
    a = &narrowed_frame;
  }
  const size_t slot = static_cast<size_t>(k % (lag + 1));
  std::fill_n(slot_candidates.begin() + static_cast<std::ptrdiff_t>(slot * width), width,
              Candidate{});
  std::copy_n(a->candidates.begin(), std::min(a->candidates.size(), static_cast<size_t>(width)),
              slot_candidates.begin() + static_cast<std::ptrdiff_t>(slot * width));
  slot_time[slot] = a->time_s;
  slot_intensity[slot] = a->intensity_db;
  slot_periodicity[slot] = a->periodicity;
  FillNodes(*a, search, node_frequency, node_score);
  const int node = final_path->Push(node_frequency.data(), node_score.data());
  if (node >= 0) Emit(k - lag, node, out);
}

PitchStream::PitchStream(double sample_rate, const PitchParams& params, const StreamParams& stream)
    : state_(std::make_unique<State>(sample_rate, params, stream)) {
  State& s = *state_;
  s.status = params.Validate(sample_rate);
  if (s.status) s.status = stream.Validate();
  if (s.status) s.Init();
}

PitchStream::~PitchStream() = default;
PitchStream::PitchStream(PitchStream&&) noexcept = default;
PitchStream& PitchStream::operator=(PitchStream&&) noexcept = default;

const Status& PitchStream::status() const { return state_->status; }

Status PitchStream::Push(std::span<const float> samples, std::vector<PitchFrame>& out) {
  State& s = *state_;
  if (!s.status) return s.status;
  if (s.finished) return StreamError("samples pushed after the stream finished");
  const int64_t mask = s.capacity - 1;
  for (const float x : samples) {
    if (!std::isfinite(x)) {
      s.status = MakeError(ErrorCode::kData, "",
                           "sample " + std::to_string(s.heard) + " (" +
                               FormatDouble(static_cast<double>(s.heard) / s.sample_rate) + " s)",
                           "sample is not a finite number");
      return s.status;
    }
    const auto at = static_cast<size_t>(s.heard & mask);
    s.ring[at] = s.ring[at + static_cast<size_t>(s.capacity)] = x;
    if (s.heard == 0) s.lo = s.hi = x;
    s.lo = std::min(s.lo, x);
    s.hi = std::max(s.hi, x);
    s.sum += x;
    ++s.heard;
    while (s.heard >= s.ready_at) {
      s.AnalyzeNext(out);
      s.ready_at = s.ReadyAt(s.next_frame);
    }
  }
  return Status::Ok();
}

Status PitchStream::Finish(std::vector<PitchFrame>& out) {
  State& s = *state_;
  if (!s.status) return s.status;
  if (s.finished) return Status::Ok();
  s.finished = true;
  // Frames whose window fits but whose margins reach past the end read zeros there, as
  // AnalyzeFrames does at the end of a signal.
  const int64_t count = s.FramesFitting(s.heard);
  while (s.next_frame < count) s.AnalyzeNext(out);
  s.chosen.clear();
  s.final_path->Finish(s.chosen);
  const int64_t first = s.next_frame - static_cast<int64_t>(s.chosen.size());
  for (size_t i = 0; i < s.chosen.size(); ++i) {
    s.Emit(first + static_cast<int64_t>(i), s.chosen[i], out);
  }
  return Status::Ok();
}

int64_t PitchStream::samples_pushed() const { return state_->heard; }
int64_t PitchStream::frames_returned() const { return state_->returned; }
double PitchStream::search_floor_hz() const { return state_->search.floor_hz; }
double PitchStream::search_ceiling_hz() const { return state_->search.ceiling_hz; }
int PitchStream::lag_frames() const { return state_->stream.lag_frames; }

double PitchStream::latency_s() const {
  const State& s = *state_;
  return s.stream.lag_frames * s.params.time_step_s + 0.5 * s.params.window_s();
}

size_t PitchStream::memory_bytes() const {
  const State& s = *state_;
  if (!s.given) return 0;
  size_t bytes = s.ring.capacity() * sizeof(float) + s.scratch.capacity() * sizeof(float) +
                 s.slot_candidates.capacity() * sizeof(Candidate) +
                 s.slot_time.capacity() * sizeof(double) +
                 (s.slot_intensity.capacity() + s.slot_periodicity.capacity()) * sizeof(float) +
                 (s.given_frame.candidates.capacity() + s.narrowed_frame.candidates.capacity()) *
                     sizeof(Candidate) +
                 s.chosen.capacity() * sizeof(int) + s.final_path->memory_bytes();
  if (s.first_path) bytes += s.first_path->memory_bytes() + s.histogram->memory_bytes();
  return bytes;
}

}  // namespace headmotion::pitch
