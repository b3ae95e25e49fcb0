#include "headmotion/evaluation/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>

#include "evaluation/held_out.h"
#include "headmotion/core/parallel.h"
#include "headmotion/core/text.h"
#include "headmotion/corpus/manifest.h"
#include "headmotion/database/build.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/rotation.h"
#include "headmotion/synthesis/matching.h"
#include "headmotion/synthesis/stream.h"
#include "headmotion/synthesis/synthesize.h"

namespace headmotion::evaluation {

namespace internal {

bool Related(const corpus::Take& held, const corpus::Take& candidate) {
  return candidate.id == held.id || candidate.id == held.duplicate_of ||
         candidate.duplicate_of == held.id ||
         (!held.duplicate_of.empty() && candidate.duplicate_of == held.duplicate_of) ||
         candidate.audio_path == held.audio_path || candidate.motion_path == held.motion_path;
}

Result<AngleSeries> EvalAngles(const motion::HeadTrack& track, double start_s, double fps,
                               int64_t frames) {
  Result<motion::HeadTrack> sampled = motion::SampleTimeline(track, start_s, fps, frames);
  if (!sampled) return sampled.error();
  return AnglesOf(*sampled);
}

int64_t TimelineFrames(const database::AnalyzedTake& take, double fps) {
  const pitch::FrameGrid& grid = take.pitch.grid;
  if (grid.count < 2) return 0;
  return static_cast<int64_t>(
             std::floor(static_cast<double>(grid.count - 1) * grid.step_s * fps + 1e-9)) +
         1;
}

std::vector<const database::AnalyzedTake*> HeldOutCorpus::TrainingFor(size_t h) const {
  std::vector<const database::AnalyzedTake*> training;
  for (size_t i = 0; i < db_count; ++i) {
    if (!Related(*held[h], *refs[i].take)) training.push_back(&analysed[i]);
  }
  return training;
}

Result<HeldOutCorpus> PrepareHeldOut(const EvalRequest& request, const EvalParams& params,
                                     const std::function<void(const EvalProgress&)>& progress) {
  HeldOutCorpus c;
  Result<corpus::Manifest> manifest = corpus::ReadManifest(request.manifest);
  if (!manifest) return manifest.error();
  c.manifest = std::make_unique<corpus::Manifest>(std::move(*manifest));
  if (!request.db_manifest.empty() && request.db_manifest != request.manifest) {
    Result<corpus::Manifest> m = corpus::ReadManifest(request.db_manifest);
    if (!m) return m.error();
    c.db_manifest = std::make_unique<corpus::Manifest>(std::move(*m));
  }
  const corpus::Manifest* db_manifest = c.db_manifest ? c.db_manifest.get() : c.manifest.get();
  if (request.leave_one_out) c.held = c.manifest->PrimaryTakes();
  for (const std::string& id : request.holdout) {
    const corpus::Take* t = c.manifest->Find(id);
    if (t == nullptr) {
      return MakeError(ErrorCode::kNotFound, c.manifest->path, "--holdout",
                       "no take with id '" + id + "'");
    }
    if (std::find(c.held.begin(), c.held.end(), t) == c.held.end()) c.held.push_back(t);
  }
  if (c.held.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "no held-out take: give --holdout or --leave-one-out");
  }
  // Every take to analyse, once: the database manifest's primary takes and the held-out ones.
  for (const corpus::Take* t : db_manifest->PrimaryTakes()) c.refs.push_back({db_manifest, t});
  c.db_count = c.refs.size();
  for (const corpus::Take* t : c.held) {
    size_t found = c.refs.size();
    for (size_t i = 0; i < c.refs.size(); ++i) {
      if (c.refs[i].manifest == c.manifest.get() && c.refs[i].take == t) found = i;
    }
    if (found == c.refs.size()) c.refs.push_back({c.manifest.get(), t});
    c.held_ref.push_back(found);
  }
  std::vector<std::optional<Result<database::AnalyzedTake>>> analysed(c.refs.size());
  size_t done = 0;
  ParallelFor(
      c.refs.size(), params.jobs,
      [&](size_t i) {
        analysed[i] = database::AnalyzeTake(*c.refs[i].manifest, *c.refs[i].take, params.build);
      },
      [&](size_t i) {
        ++done;
        if (progress) progress({"analyse", done, c.refs.size(), c.refs[i].take->id});
      });
  for (auto& a : analysed) {
    if (!a->ok()) return a->error();
    c.analysed.push_back(std::move(a->value()));
  }
  return c;
}

}  // namespace internal

namespace {

using internal::EvalAngles;
using internal::TimelineFrames;

enum System : size_t {
  kReal,
  kStill,
  kNoise,
  kMismatched,
  kProcedural,
  kHeadmotion,
  kGreedy,
  kNoStage1,
  kLive,
  kSystemCount
};

enum Metric : size_t {
  kCca,
  kCcaNull,
  kBeat,
  kBeatNull,
  kHellingerVelocity,
  kHellingerAcceleration,
  kAmplitudeRatio,
  kSeamJerk,
  kCouplingGain,
  kMaxSegmentShare,
  kSegmentsPerMinute,
  kVariantDistance,
  kCouplingGainPooled,
  kHoldShare,
  kHoldMean,
  kLowFrequencyShare,
  kOnsetShift,
  kMetricCount
};

bool IsSeeded(size_t s) { return s != kReal && s != kStill; }

// Kinematics of an angle series in degrees: per axis angle, velocity, acceleration, jerk by
// repeated central differences; `ok` marks frames whose +-2 neighbours all have samples.
struct Kinematics {
  std::array<std::vector<double>, 3> angle, velocity, acceleration, jerk;
  std::vector<double> speed, jerk_magnitude;
  std::vector<uint8_t> ok;
};

Kinematics KinematicsOf(const AngleSeries& series) {
  Kinematics k;
  const size_t n = series.ypr.size();
  k.ok.assign(n, 0);
  for (size_t i = 2; i + 2 < n; ++i) {
    bool all = true;
    for (size_t j = i - 2; j <= i + 2; ++j) all = all && series.valid[j] != 0;
    k.ok[i] = all ? 1 : 0;
  }
  const AngleSeries held = HoldGaps(series);
  for (int axis = 0; axis < 3; ++axis) {
    auto& a = k.angle[static_cast<size_t>(axis)];
    a.resize(n);
    for (size_t i = 0; i < n; ++i) a[i] = held.ypr[i](axis) * motion::kDegreesPerRadian;
    k.velocity[static_cast<size_t>(axis)] = Derivative(a, series.fps);
    k.acceleration[static_cast<size_t>(axis)] =
        Derivative(k.velocity[static_cast<size_t>(axis)], series.fps);
    k.jerk[static_cast<size_t>(axis)] =
        Derivative(k.acceleration[static_cast<size_t>(axis)], series.fps);
  }
  k.speed.assign(n, 0.0);
  k.jerk_magnitude.assign(n, 0.0);
  if (n < 2) return k;
  for (size_t i = 0; i < n; ++i) {
    double v2 = 0.0;
    double j2 = 0.0;
    for (size_t axis = 0; axis < 3; ++axis) {
      v2 += k.velocity[axis][i] * k.velocity[axis][i];
      j2 += k.jerk[axis][i] * k.jerk[axis][i];
    }
    k.speed[i] = k.ok[i] != 0 ? std::sqrt(v2) : 0.0;
    k.jerk_magnitude[i] = std::sqrt(j2);
  }
  return k;
}

std::vector<double> Masked(const std::vector<double>& x, const std::vector<uint8_t>& mask) {
  std::vector<double> out;
  for (size_t i = 0; i < x.size() && i < mask.size(); ++i) {
    if (mask[i] != 0) out.push_back(x[i]);
  }
  return out;
}

// The held-out take's speech on the evaluation timeline.
struct Speech {
  Eigen::MatrixXd prosody;           // n x 5: log F0, intensity, their derivatives, voicing.
  std::vector<double> intensity_db;  // Per evaluation frame (unsmoothed).
  std::vector<double> beats_s;       // Segment onsets (pitch-accent onsets), timeline s.
};

Speech SpeechOf(const database::AnalyzedTake& take, int64_t frames, const EvalParams& params) {
  const prosody::CleanPitch& clean = take.segmentation.pitch();
  const pitch::FrameGrid& grid = clean.grid();
  const auto count = static_cast<size_t>(grid.count);
  // log F0 through unvoiced stretches: linear between the voiced neighbours, held at the ends.
  std::vector<double> logf0(count, 0.0);
  std::vector<double> voicing(count, 0.0);
  std::vector<double> intensity(count, 0.0);
  std::optional<size_t> last;
  for (size_t i = 0; i < count; ++i) {
    intensity[i] = take.pitch.frames[i].intensity_db;
    if (!clean.voiced(static_cast<int64_t>(i))) continue;
    voicing[i] = 1.0;
    logf0[i] = std::log(clean.f0_hz(static_cast<int64_t>(i)));
    if (last && *last + 1 < i) {
      for (size_t j = *last + 1; j < i; ++j) {
        const double u = static_cast<double>(j - *last) / static_cast<double>(i - *last);
        logf0[j] = (1.0 - u) * logf0[*last] + u * logf0[i];
      }
    } else if (!last) {
      for (size_t j = 0; j < i; ++j) logf0[j] = logf0[i];
    }
    last = i;
  }
  if (last) {
    for (size_t j = *last + 1; j < count; ++j) logf0[j] = logf0[*last];
  }
  const double rate = 1.0 / grid.step_s;
  const int window = static_cast<int>(std::lround(params.prosody_smooth_s * rate)) | 1;
  const std::vector<double> f = BoxSmooth(logf0, window);
  const std::vector<double> e = BoxSmooth(intensity, window);
  const std::vector<double> v = BoxSmooth(voicing, window);
  const std::vector<double> df = Derivative(f, rate);
  const std::vector<double> de = Derivative(e, rate);
  Speech speech;
  speech.prosody.setZero(frames, 5);
  speech.intensity_db.assign(static_cast<size_t>(frames), 0.0);
  for (int64_t k = 0; k < frames && count > 1; ++k) {
    const auto i = static_cast<size_t>(
        std::clamp<int64_t>(std::llround(static_cast<double>(k) / params.fps * rate), 0,
                            static_cast<int64_t>(count) - 1));
    speech.prosody.row(k) << f[i], e[i], df[i], de[i], v[i];
    speech.intensity_db[static_cast<size_t>(k)] = intensity[i];
  }
  for (const prosody::Segment& s : take.segmentation.segments()) {
    speech.beats_s.push_back(clean.time_s(s.begin) - grid.first_time_s);
  }
  return speech;
}

// Shifts (frames) of the null pairings: evenly spread over [min_shift, n - min_shift], or
// over [n / 4, 3 n / 4] for a take too short for that.
std::vector<int64_t> NullShifts(int64_t n, const EvalParams& params) {
  std::vector<int64_t> shifts;
  const int count = std::max(1, params.null_shifts);
  auto lo = static_cast<double>(std::llround(params.min_shift_s * params.fps));
  auto hi = static_cast<double>(n) - lo;
  if (hi - lo < static_cast<double>(count)) {
    lo = static_cast<double>(n) / 4.0;
    hi = 3.0 * static_cast<double>(n) / 4.0;
  }
  for (int j = 0; j < count; ++j) {
    const double u = count == 1 ? 0.5 : static_cast<double>(j) / static_cast<double>(count - 1);
    shifts.push_back(std::max<int64_t>(1, std::llround(lo + u * (hi - lo))));
  }
  return shifts;
}

// CCA between the speech prosody and a system's motion features, with the motion shifted
// circularly by `shift` frames (0 = the real pairing).
double CcaOf(const Speech& speech, const Kinematics& real, const Kinematics& sys,
             const std::array<std::vector<double>, 4>& features, int64_t shift) {
  const auto n = static_cast<int64_t>(sys.ok.size());
  std::vector<int64_t> rows;
  for (int64_t k = 0; k < n; ++k) {
    const auto j = static_cast<size_t>((k + shift) % n);
    if (real.ok[static_cast<size_t>(k)] != 0 && sys.ok[j] != 0) rows.push_back(k);
  }
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), speech.prosody.cols());
  Eigen::MatrixXd y(static_cast<Eigen::Index>(rows.size()), 4);
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto j = static_cast<size_t>((rows[r] + shift) % n);
    x.row(static_cast<Eigen::Index>(r)) = speech.prosody.row(rows[r]);
    for (size_t c = 0; c < 4; ++c)
      y(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = features[c][j];
  }
  return FirstCanonicalCorrelation(x, y);
}

struct SystemRun {
  AngleSeries series;
  std::optional<synthesis::Explanation> explanation;
  std::string note;  // The mismatched source.
};

// The metrics of one system run that do not need other runs (coupling gain and variant
// distance are filled in later).
std::vector<double> ScoreRun(const SystemRun& run, const Speech& speech, const Kinematics& real,
                             const EvalParams& params, double duration_s) {
  std::vector<double> m(kMetricCount, kNaN);
  const Kinematics sys = KinematicsOf(run.series);
  std::vector<uint8_t> mask(sys.ok.size());
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = (sys.ok[i] != 0 && real.ok[i] != 0) ? 1 : 0;
  // Kinematics.
  double hv = 0.0, ha = 0.0, amp = 0.0;
  int amp_axes = 0;
  for (size_t axis = 0; axis < 3; ++axis) {
    hv += SampleHellinger(Masked(real.velocity[axis], mask), Masked(sys.velocity[axis], mask),
                          params.histogram);
    ha += SampleHellinger(Masked(real.acceleration[axis], mask),
                          Masked(sys.acceleration[axis], mask), params.histogram);
    const double real_sd = StdDev(Masked(real.angle[axis], mask));
    if (real_sd > 1e-9) {
      amp += StdDev(Masked(sys.angle[axis], mask)) / real_sd;
      ++amp_axes;
    }
  }
  m[kHellingerVelocity] = hv / 3.0;
  m[kHellingerAcceleration] = ha / 3.0;
  m[kAmplitudeRatio] = amp_axes > 0 ? amp / amp_axes : kNaN;
  // Hold and shift.
  const HoldShiftParams& hs = params.hold_shift;
  const HoldStats hold = HoldStatsOf(sys.speed, sys.ok, hs.hold_speed_deg_s, params.fps);
  m[kHoldShare] = hold.share;
  m[kHoldMean] = hold.mean_s;
  m[kLowFrequencyShare] = LowFrequencyShare({sys.angle[0], sys.angle[1], sys.angle[2]}, params.fps,
                                            hs.low_frequency_hz);
  std::vector<double> shifts;
  const auto frames = static_cast<int64_t>(run.series.ypr.size());
  for (double t : speech.beats_s) {
    const auto a = std::llround((t - hs.shift_before_s) * params.fps);
    const auto b = std::llround((t + hs.shift_after_s) * params.fps);
    if (a < 0 || b >= frames) continue;
    const auto ia = static_cast<size_t>(a), ib = static_cast<size_t>(b);
    if (run.series.valid[ia] == 0 || run.series.valid[ib] == 0) continue;
    double d2 = 0.0;
    for (size_t axis = 0; axis < 3; ++axis) {
      const double d = sys.angle[axis][ib] - sys.angle[axis][ia];
      d2 += d * d;
    }
    shifts.push_back(std::sqrt(d2));
  }
  m[kOnsetShift] = shifts.empty() ? kNaN : Mean(shifts);
  // Coupling: smoothed velocities and speed against the prosody.
  const int window = static_cast<int>(std::lround(params.prosody_smooth_s * params.fps)) | 1;
  std::array<std::vector<double>, 4> features;
  for (size_t axis = 0; axis < 3; ++axis) {
    std::vector<double> v = sys.velocity[axis];
    for (size_t i = 0; i < v.size(); ++i) v[i] = sys.ok[i] != 0 ? v[i] : 0.0;
    features[axis] = BoxSmooth(v, window);
  }
  features[3] = BoxSmooth(sys.speed, window);
  const auto n = static_cast<int64_t>(sys.ok.size());
  m[kCca] = CcaOf(speech, real, sys, features, 0);
  const std::vector<double> peaks = SpeedPeaks(sys.speed, params.fps, params.peaks);
  m[kBeat] = BeatConsistency(peaks, speech.beats_s, params.beat_sigma_s);
  std::vector<double> cca_null, beat_null;
  const double span_s = static_cast<double>(n) / params.fps;
  for (int64_t shift : NullShifts(n, params)) {
    cca_null.push_back(CcaOf(speech, real, sys, features, shift));
    std::vector<double> shifted;
    const double by = static_cast<double>(shift) / params.fps;
    for (double t : peaks) shifted.push_back(std::fmod(t - by + span_s, span_s));
    beat_null.push_back(BeatConsistency(shifted, speech.beats_s, params.beat_sigma_s));
  }
  m[kCcaNull] = Mean(cca_null);
  m[kBeatNull] = Mean(beat_null);
  // Seams and repetition, for the synthesised motion.
  if (run.explanation) {
    const synthesis::Explanation& ex = *run.explanation;
    std::vector<double> seam;
    for (size_t i = 1; i < ex.segments.size(); ++i) {
      const auto f = std::llround((ex.segments[i].begin_s - run.series.start_time_s) * params.fps);
      double worst = kNaN;
      for (int64_t j = f - 1; j <= f + 1; ++j) {
        if (j < 0 || j >= n || sys.ok[static_cast<size_t>(j)] == 0) continue;
        const double v = sys.jerk_magnitude[static_cast<size_t>(j)];
        worst = std::isnan(worst) ? v : std::max(worst, v);
      }
      if (!std::isnan(worst)) seam.push_back(worst);
    }
    const double real_p95 = Percentile(Masked(real.jerk_magnitude, real.ok), 95.0);
    m[kSeamJerk] = !seam.empty() && real_p95 > 0.0 ? Percentile(seam, 95.0) / real_p95 : kNaN;
    std::map<int64_t, double> used;
    for (const synthesis::SegmentChoice& c : ex.segments)
      used[c.chosen.segment] += c.end_s - c.begin_s;
    double most = 0.0;
    for (const auto& [segment, seconds] : used) most = std::max(most, seconds);
    m[kMaxSegmentShare] = duration_s > 0.0 ? most / duration_s : kNaN;
    m[kSegmentsPerMinute] =
        duration_s > 0.0 ? static_cast<double>(used.size()) / (duration_s / 60.0) : kNaN;
  }
  return m;
}

double VariantDistance(const AngleSeries& a, const AngleSeries& b) {
  double sum = 0.0;
  size_t count = 0;
  for (size_t i = 0; i < a.ypr.size() && i < b.ypr.size(); ++i) {
    if (a.valid[i] == 0 || b.valid[i] == 0) continue;
    sum += (a.ypr[i] - b.ypr[i]).squaredNorm();
    ++count;
  }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) * motion::kDegreesPerRadian : kNaN;
}

MetricValue Aggregate(const std::vector<double>& values) {
  std::vector<double> finite;
  for (double v : values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  if (finite.empty()) return {kNaN, kNaN};
  return {Mean(finite), SampleStd(finite)};
}

uint64_t SeedOf(const std::string& take_id, size_t system, int seed) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a of the take id.
  for (char c : take_id) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return h ^ (static_cast<uint64_t>(system) << 32) ^ static_cast<uint64_t>(seed + 1);
}

// What every system of one held-out take is run on.
struct TakeContext {
  const corpus::Take* held = nullptr;
  const std::vector<const database::AnalyzedTake*>* training = nullptr;
  const EvalParams* params = nullptr;
  const database::Database* db = nullptr;
  const synthesis::InputAnalysis* input = nullptr;
  const synthesis::CouplingModel* coupling = nullptr;  // Of db, shared by the runs.
  const audio::Signal* audio = nullptr;  // The held-out take's speech, for the live system.
  std::vector<const AngleSeries*> train_angles = {};
  NoiseModel noise = {};
  AngleSeries real = {};
  Speech speech = {};
  int64_t frames = 0;
  double t0 = 0.0;  // The timeline's start on the take's audio (s).
};

// The streaming synthesiser on a recording, fed in chunks of 10 ms as a microphone would.
Result<motion::HeadTrack> LiveMotion(const audio::Signal& signal, const database::Database& db,
                                     const synthesis::SynthesisParams& params,
                                     const synthesis::LiveParams& live,
                                     synthesis::Explanation& explanation) {
  Result<synthesis::StreamSynthesizer> stream =
      synthesis::StreamSynthesizer::Create(db, signal.sample_rate, params, live);
  if (!stream) return stream.error().InFile(signal.source.path);
  stream->LogChoices(&explanation.segments);
  const auto chunk = static_cast<size_t>(std::max(1.0, std::round(signal.sample_rate / 100.0)));
  std::vector<synthesis::StreamPose> poses;
  for (size_t at = 0; at < signal.samples.size(); at += chunk) {
    const size_t count = std::min(chunk, signal.samples.size() - at);
    Status pushed = stream->Push(std::span<const float>(signal.samples.data() + at, count));
    if (!pushed) return pushed.error().InFile(signal.source.path);
    stream->Pull(poses);
  }
  HM_RETURN_IF_ERROR(stream->Finish());
  stream->Pull(poses);
  return synthesis::PosesToTrack(poses, params.output.fps, params.output.translation);
}

// Run `k` of system `s`.
Result<SystemRun> RunSystem(const TakeContext& c, size_t s, int k) {
  const EvalParams& params = *c.params;
  const int64_t n = c.frames;
  SystemRun run;
  const uint64_t seed = SeedOf(c.held->id, s, k);
  switch (s) {
    case kReal:
      run.series = c.real;
      break;
    case kStill:
      run.series = c.real;
      std::fill(run.series.ypr.begin(), run.series.ypr.end(), Eigen::Vector3d::Zero());
      std::fill(run.series.valid.begin(), run.series.valid.end(), uint8_t{1});
      break;
    case kNoise:
      run.series = NoiseMotion(c.noise, n, c.t0, seed);
      break;
    case kMismatched: {
      // Pick the source take explicitly so that the report can name it.
      const size_t pick = static_cast<size_t>(seed % c.train_angles.size());
      Result<AngleSeries> m = MismatchedMotion({c.train_angles[pick]}, n, c.t0, seed);
      if (!m) return m.error();
      run.series = std::move(*m);
      run.note = (*c.training)[pick]->info.id;
      break;
    }
    case kProcedural:
      run.series = ProceduralMotion(c.speech.intensity_db, params.fps, c.t0, c.noise.std_rad,
                                    params.procedural, seed);
      break;
    case kLive: {
      synthesis::SynthesisParams sp = params.synthesis;
      sp.output.fps = params.fps;
      sp.output.translation = false;
      sp.output.seed = static_cast<uint64_t>(k);
      synthesis::Explanation ex;
      Result<motion::HeadTrack> m = LiveMotion(*c.audio, *c.db, sp, params.live, ex);
      if (!m) return m.error();
      run.explanation = std::move(ex);
      Result<AngleSeries> a = EvalAngles(*m, c.t0, params.fps, n);
      if (!a) return a.error();
      run.series = std::move(*a);
      break;
    }
    default: {
      synthesis::SynthesisParams sp = params.synthesis;
      sp.output.fps = params.fps;
      sp.output.translation = false;
      sp.output.seed = static_cast<uint64_t>(k);
      synthesis::SynthesisOptions options;
      options.coupling = c.coupling;
      if (s == kGreedy) options.search = synthesis::SearchMode::kGreedy;
      if (s == kNoStage1) sp.match.phrases = 0;
      Result<synthesis::SynthesisResult> r = synthesis::Synthesize(*c.input, *c.db, sp, options);
      if (!r) return r.error();
      Result<AngleSeries> a = EvalAngles(r->motion, c.t0, params.fps, n);
      if (!a) return a.error();
      run.series = std::move(*a);
      run.explanation = std::move(r->explanation);
      break;
    }
  }
  return run;
}

// Every system's scores over its runs: per-run metrics, the coupling gain against the real
// and mismatched runs, and the distance between variants.
std::vector<SystemScores> ScoreSystems(const std::vector<std::vector<SystemRun>>& runs,
                                       const TakeContext& c, const Kinematics& real,
                                       double duration_s) {
  std::vector<std::vector<std::vector<double>>> values(kSystemCount);
  for (size_t s = 0; s < kSystemCount; ++s) {
    for (const SystemRun& run : runs[s]) {
      values[s].push_back(ScoreRun(run, c.speech, real, *c.params, duration_s));
    }
  }
  auto mean_of = [&](size_t s, size_t metric) {
    std::vector<double> v;
    for (const auto& r : values[s]) v.push_back(r[metric]);
    return Aggregate(v).mean;
  };
  const double cca_real = mean_of(kReal, kCca);
  const double cca_chance = mean_of(kMismatched, kCca);
  for (size_t s = 0; s < kSystemCount; ++s) {
    for (auto& r : values[s]) {
      r[kCouplingGain] = CouplingGain(r[kCca], cca_chance, cca_real);
      r[kCouplingGainPooled] = r[kCouplingGain];
    }
  }
  std::vector<SystemScores> out;
  for (size_t s = 0; s < kSystemCount; ++s) {
    SystemScores scores;
    scores.system = SystemNames()[s];
    for (size_t metric = 0; metric < kMetricCount; ++metric) {
      std::vector<double> v;
      if (metric == kVariantDistance) {
        for (size_t a = 0; a < runs[s].size(); ++a) {
          for (size_t b = a + 1; b < runs[s].size(); ++b) {
            v.push_back(VariantDistance(runs[s][a].series, runs[s][b].series));
          }
        }
      } else {
        for (const auto& r : values[s]) v.push_back(r[metric]);
      }
      scores.metrics.push_back(Aggregate(v));
    }
    out.push_back(std::move(scores));
  }
  return out;
}

// Every run's motion as head-track CSV in DIR/<take>/<system>[.seed<k>].csv.
Status WriteRuns(const std::vector<std::vector<SystemRun>>& runs, const std::string& root,
                 const std::string& take_id) {
  const std::filesystem::path dir = std::filesystem::path(root) / take_id;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return MakeError(ErrorCode::kIo, dir.string(), "", "cannot create: " + ec.message());
  for (size_t s = 0; s < kSystemCount; ++s) {
    for (size_t k = 0; k < runs[s].size(); ++k) {
      const std::string name =
          SystemNames()[s] + (k == 0 ? std::string() : ".seed" + std::to_string(k)) + ".csv";
      HM_RETURN_IF_ERROR(
          motion::WriteHeadTrackCsv(TrackOf(runs[s][k].series), (dir / name).string()));
    }
  }
  return Status::Ok();
}

Result<TakeEvaluation> EvaluateTake(const corpus::Take& held,
                                    const database::AnalyzedTake& analysed,
                                    const std::vector<const database::AnalyzedTake*>& training,
                                    const EvalRequest& request, const EvalParams& params) {
  TakeEvaluation out;
  out.take_id = held.id;
  out.audio = held.audio_path;
  const int64_t n = TimelineFrames(analysed, params.fps);
  if (n < 8) {
    return MakeError(ErrorCode::kData, held.audio_path, "",
                     "take '" + held.id + "' is too short to evaluate");
  }
  out.frames = n;
  out.duration_s = static_cast<double>(n) / params.fps;
  for (const database::AnalyzedTake* t : training) out.database_takes.push_back(t->info.id);
  if (training.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "no database take left once '" + held.id + "' and its twins are left out");
  }
  Result<database::Database> db =
      database::AssembleDatabase(training, params.build, {request.db_manifest, ""});
  if (!db) return db.error();
  TakeContext c{.held = &held,
                .training = &training,
                .params = &params,
                .db = &*db,
                .frames = n,
                .t0 = analysed.pitch.grid.first_time_s};
  const synthesis::CouplingModel coupling = synthesis::CouplingModel::Fit(*db);
  c.coupling = &coupling;
  // The training takes' motion on their own evaluation timelines.
  std::vector<AngleSeries> train_angles;
  for (const database::AnalyzedTake* t : training) {
    Result<AngleSeries> a = EvalAngles(t->motion, t->pitch.grid.first_time_s, params.fps,
                                       TimelineFrames(*t, params.fps));
    if (!a) return a.error();
    train_angles.push_back(std::move(*a));
  }
  for (const AngleSeries& a : train_angles) c.train_angles.push_back(&a);
  Result<NoiseModel> noise = FitNoiseModel(c.train_angles, params.noise_order);
  if (!noise) return noise.error();
  c.noise = std::move(*noise);
  c.noise.fps = params.fps;

  Result<AngleSeries> real_angles = EvalAngles(analysed.motion, c.t0, params.fps, n);
  if (!real_angles) return real_angles.error();
  c.real = std::move(*real_angles);
  const Kinematics real = KinematicsOf(c.real);
  c.speech = SpeechOf(analysed, n, params);
  out.speech_beats_s = c.speech.beats_s;
  Result<synthesis::InputAnalysis> input = synthesis::AnalyzeInputPitch(analysed.pitch, *db);
  if (!input) return input.error();
  c.input = &*input;
  Result<audio::Signal> audio = audio::DecodeMono(held.audio_path);
  if (!audio) return audio.error();
  c.audio = &*audio;

  const int seeds = std::max(1, params.seeds);
  std::vector<std::vector<SystemRun>> runs(kSystemCount);
  for (size_t s = 0; s < kSystemCount; ++s) {
    const int count = IsSeeded(s) ? seeds : 1;
    for (int k = 0; k < count; ++k) {
      Result<SystemRun> run = RunSystem(c, s, k);
      if (!run) return run.error();
      if (s == kMismatched) out.mismatched_sources.push_back(run->note);
      runs[s].push_back(std::move(*run));
    }
  }
  out.systems = ScoreSystems(runs, c, real, out.duration_s);
  for (size_t s = 0; s < kSystemCount; ++s) out.curves.push_back(runs[s][0].series);
  if (!request.write_motion_dir.empty()) {
    HM_RETURN_IF_ERROR(WriteRuns(runs, request.write_motion_dir, held.id));
  }
  return out;
}

}  // namespace

std::vector<std::string> SynthesisParamNames() { return synthesis::TunableSynthesisParamNames(); }

Status SetSynthesisParam(synthesis::SynthesisParams* params, std::string_view assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string_view::npos) {
    return MakeError(ErrorCode::kInvalidArgument, "--synthesis-param", std::string(assignment),
                     "expected NAME=VALUE");
  }
  const std::string name(Trim(assignment.substr(0, eq)));
  const std::optional<double> value = ParseDouble(Trim(assignment.substr(eq + 1)));
  if (!value || !std::isfinite(*value)) {
    return MakeError(ErrorCode::kInvalidArgument, "--synthesis-param", name,
                     "the value is not a number");
  }
  Status set = synthesis::SetSynthesisParam(*params, name, *value);
  if (!set) return set.error().InFile("--synthesis-param");
  return Status::Ok();
}

const std::vector<std::string>& SystemNames() {
  static const std::vector<std::string> names = {"real",
                                                 "still",
                                                 "noise",
                                                 "mismatched",
                                                 "procedural",
                                                 "headmotion",
                                                 "headmotion-greedy",
                                                 "headmotion-no-stage1",
                                                 "headmotion-live"};
  HM_ASSERT(names.size() == kSystemCount);
  return names;
}

const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> names = {"cca",
                                                 "cca_null",
                                                 "beat_consistency",
                                                 "beat_consistency_null",
                                                 "hellinger_velocity",
                                                 "hellinger_acceleration",
                                                 "amplitude_ratio",
                                                 "seam_jerk_p95_ratio",
                                                 "coupling_gain",
                                                 "max_segment_share",
                                                 "segments_per_minute",
                                                 "variant_distance",
                                                 "coupling_gain_pooled",
                                                 "hold_share",
                                                 "hold_mean_s",
                                                 "low_frequency_share",
                                                 "onset_shift_deg"};
  HM_ASSERT(names.size() == kMetricCount);
  return names;
}

namespace {

// A take's mean of metric m for system s.
double TakeMean(const EvalReport& report, size_t take, size_t s, size_t m) {
  return report.takes[take].systems[s].metrics[m].mean;
}

// The mean over the takes in `pick` of f(take), leaving out takes where it is not finite.
template <typename F>
double MeanOver(const std::vector<size_t>& pick, F f) {
  double sum = 0.0;
  size_t count = 0;
  for (size_t t : pick) {
    const double v = f(t);
    if (!std::isfinite(v)) continue;
    sum += v;
    ++count;
  }
  return count > 0 ? sum / static_cast<double>(count) : kNaN;
}

// The pooled coupling gain of system s over the takes in `pick`.
double PooledGain(const EvalReport& report, const std::vector<size_t>& pick, size_t s) {
  auto cca = [&](size_t system) {
    return MeanOver(pick, [&](size_t t) { return TakeMean(report, t, system, kCca); });
  };
  return CouplingGain(cca(s), cca(kMismatched), cca(kReal));
}

// The summary's bootstrap intervals and the paired differences against the procedural rule.
// One fixed seed per metric, so that the report is reproducible.
void AddIntervals(EvalReport& report) {
  const size_t n = report.takes.size();
  const int draws = report.params.bootstrap_draws;
  for (size_t s = 0; s < kSystemCount; ++s) {
    for (size_t m = 0; m < kMetricCount; ++m) {
      const Interval ci = BootstrapInterval(
          n,
          [&](const std::vector<size_t>& pick) {
            if (m == kCouplingGainPooled) return PooledGain(report, pick, s);
            return MeanOver(pick, [&](size_t t) { return TakeMean(report, t, s, m); });
          },
          draws, 0x9e3779b9ULL * (m + 1));
      report.summary[s][m].ci_low = ci.low;
      report.summary[s][m].ci_high = ci.high;
    }
  }
  for (size_t s : {static_cast<size_t>(kHeadmotion), static_cast<size_t>(kLive)}) {
    for (size_t m : {static_cast<size_t>(kCca), static_cast<size_t>(kCouplingGainPooled)}) {
      // Take by take, the per-take gain stands for the pooled one in the count.
      const size_t per_take = m == kCouplingGainPooled ? static_cast<size_t>(kCouplingGain) : m;
      auto difference = [&](const std::vector<size_t>& pick) {
        if (m == kCouplingGainPooled) {
          return PooledGain(report, pick, s) - PooledGain(report, pick, kProcedural);
        }
        return MeanOver(pick, [&](size_t t) {
          return TakeMean(report, t, s, m) - TakeMean(report, t, kProcedural, m);
        });
      };
      std::vector<size_t> all(n);
      std::iota(all.begin(), all.end(), size_t{0});
      PairedDifference d;
      d.system = SystemNames()[s];
      d.baseline = SystemNames()[kProcedural];
      d.metric = MetricNames()[m];
      d.mean = difference(all);
      const Interval ci = BootstrapInterval(n, difference, draws, 0x51ed27ULL * (m + 1) + s);
      d.ci_low = ci.low;
      d.ci_high = ci.high;
      for (size_t t = 0; t < n; ++t) {
        const double a = TakeMean(report, t, s, per_take);
        const double b = TakeMean(report, t, kProcedural, per_take);
        if (!std::isfinite(a) || !std::isfinite(b)) continue;
        ++d.takes;
        if (a > b) ++d.higher;
      }
      report.differences.push_back(std::move(d));
    }
  }
}

}  // namespace

Result<EvalReport> RunEvaluation(const EvalRequest& request, const EvalParams& params,
                                 const std::function<void(const EvalProgress&)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  if (!(params.fps >= 1.0 && params.fps <= 1000.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "evaluation fps must lie in [1, 1000]");
  }
  if (params.seeds < 1 || params.seeds > 100) {
    return MakeError(ErrorCode::kInvalidArgument, "--seeds must lie in [1, 100]");
  }
  HM_RETURN_IF_ERROR(params.synthesis.Validate());
  HM_RETURN_IF_ERROR(params.build.Validate());
  Result<internal::HeldOutCorpus> c = internal::PrepareHeldOut(request, params, progress);
  if (!c) return c.error();
  const std::vector<const corpus::Take*>& held = c->held;
  // Evaluation per held-out take.
  std::vector<std::optional<Result<TakeEvaluation>>> results(held.size());
  size_t done = 0;
  ParallelFor(
      held.size(), params.jobs,
      [&](size_t h) {
        results[h] = EvaluateTake(*held[h], c->HeldAnalysis(h), c->TrainingFor(h), request, params);
      },
      [&](size_t h) {
        ++done;
        if (progress) progress({"evaluate", done, held.size(), held[h]->id});
      });
  EvalReport report;
  report.manifest = request.manifest;
  report.db_manifest = request.db_manifest.empty() ? request.manifest : request.db_manifest;
  report.params = params;
  for (auto& r : results) {
    if (!r->ok()) return r->error();
    report.takes.push_back(std::move(r->value()));
  }
  report.summary.assign(kSystemCount, std::vector<MetricValue>(kMetricCount));
  for (size_t s = 0; s < kSystemCount; ++s) {
    for (size_t m = 0; m < kMetricCount; ++m) {
      std::vector<double> v;
      for (const TakeEvaluation& t : report.takes) v.push_back(t.systems[s].metrics[m].mean);
      report.summary[s][m] = Aggregate(v);
    }
  }
  // The pooled gain: the same ratio of the mean CCAs over the takes, steadier than the mean of
  // per-take ratios when a short take's real motion is barely above chance.
  for (size_t s = 0; s < kSystemCount; ++s) {
    report.summary[s][kCouplingGainPooled] = {
        CouplingGain(report.summary[s][kCca].mean, report.summary[kMismatched][kCca].mean,
                     report.summary[kReal][kCca].mean),
        kNaN};
  }
  AddIntervals(report);
  report.runtime_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace headmotion::evaluation
