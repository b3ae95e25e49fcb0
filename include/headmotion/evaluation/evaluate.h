// headmotion evaluation: held-out real takes, every system scored against the recorded
// motion (the comparison of Chuang & Bregler's section 4, measured; docs/evaluation.md).
//
// For each held-out take: a database assembled in memory from the other takes (never the
// take, its duplicate_of twin, or their mirrors), every system's motion on the take's
// evaluation timeline (EvalParams::fps), and the metrics of metrics.h against the take's
// recorded motion. Every take is analysed once (database::AnalyzeTake); held-out takes are
// evaluated in parallel.
//
//   EvalRequest request;
//   request.manifest = "corpus/manifest.json";
//   request.leave_one_out = true;
//   Result<EvalReport> report = RunEvaluation(request, EvalParams{}, {});
//   HM_RETURN_IF_ERROR(WriteReport(*report, "eval/"));   // report.json, report.md, plots
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"
#include "headmotion/evaluation/baselines.h"
#include "headmotion/evaluation/metrics.h"
#include "headmotion/synthesis/params.h"
#include "headmotion/synthesis/stream.h"

namespace headmotion::evaluation {

// System and metric names, in report order (the report.json keys).
const std::vector<std::string>& SystemNames();
const std::vector<std::string>& MetricNames();

// Hold and shift (docs/evaluation.md, "Hold and shift"): how much of the time the head rests,
// how much of its motion is slow, how far it moves at voiced onsets.
struct HoldShiftParams {
  double hold_speed_deg_s = 5.0;  // hold_share / hold_mean_s: frames slower than this hold.
  double low_frequency_hz = 0.5;  // low_frequency_share: angle energy below this.
  double shift_before_s = 0.1;    // onset_shift_deg: the rotation from this before each
  double shift_after_s = 0.5;     // segment onset to this after it.
};

struct EvalParams {
  double fps = 30.0;  // Evaluation timeline rate (most captures are 25 - 30 fps).
  int seeds = 3;      // Seeds of the random systems and headmotion variants (0 = best path).
  int jobs = 0;       // Threads over held-out takes; 0 = one per core.
  double prosody_smooth_s = 0.5;  // Box window of the CCA features (prosody and motion).
  int null_shifts = 20;           // Time-shifted pairings per null value.
  double min_shift_s = 2.0;       // Smallest shift of a null pairing (s).
  double beat_sigma_s = 0.3;      // Beat consistency tolerance (s).
  int noise_order = 8;            // AR order of the noise baseline.
  HistogramParams histogram;
  PeakParams peaks;
  ProceduralParams procedural;
  HoldShiftParams hold_shift;
  int bootstrap_draws = 2000;  // Resamples of the takes for the summary's 95 % intervals.
  database::BuildParams build;
  synthesis::SynthesisParams synthesis;  // output.fps/seed/translation set per run.
  synthesis::LiveParams live;            // Of the system headmotion-live.
};

struct EvalRequest {
  std::string manifest;              // Held-out takes come from here.
  std::vector<std::string> holdout;  // Take ids; or
  bool leave_one_out = false;        // every primary take in turn.
  std::string db_manifest;           // Database takes from here (default: `manifest`).
  std::string write_motion_dir;      // When set: DIR/<take>/<system>.csv per system.
};

struct EvalProgress {
  std::string stage;  // "analyse" or "evaluate".
  size_t done = 0;
  size_t total = 0;
  std::string take_id;
};

struct MetricValue {
  double mean = 0.0;  // NaN when not defined for the system (null in JSON).
  double std = 0.0;
  // In the summary: the 95 % bootstrap interval of the mean over the takes (takes resampled
  // with replacement); NaN in a take's scores.
  double ci_low = std::numeric_limits<double>::quiet_NaN();
  double ci_high = std::numeric_limits<double>::quiet_NaN();
};

// A system against a baseline on one metric, take by take: the mean of the per-take
// differences (system - baseline; for coupling_gain_pooled the difference of the pooled
// gains), its 95 % bootstrap interval over the takes, and on how many takes the system is
// higher. "Above" in the docs means the interval lies above 0.
struct PairedDifference {
  std::string system, baseline, metric;
  double mean = 0.0, ci_low = 0.0, ci_high = 0.0;
  int higher = 0, takes = 0;
};

// One system's metrics for one take, each over the seeds.
struct SystemScores {
  std::string system;
  std::vector<MetricValue> metrics;  // In MetricNames() order.
};

struct TakeEvaluation {
  std::string take_id;
  std::string audio;  // The take's audio file (resolved path).
  double duration_s = 0.0;
  int64_t frames = 0;
  std::vector<std::string> database_takes;      // Source take ids the database was built from.
  std::vector<std::string> mismatched_sources;  // Per seed.
  std::vector<SystemScores> systems;            // In SystemNames() order.
  std::vector<AngleSeries> curves;              // Seed 0 per system, for the plots.
  std::vector<double> speech_beats_s;           // On the timeline (frame 0 at 0).
};

struct EvalReport {
  std::string manifest;
  std::string db_manifest;
  EvalParams params;
  std::vector<TakeEvaluation> takes;
  // summary[s][m]: mean and sample std over the takes of the per-take means, with the
  // bootstrap interval of the mean.
  std::vector<std::vector<MetricValue>> summary;
  // headmotion and headmotion-live against the procedural rule on cca and
  // coupling_gain_pooled.
  std::vector<PairedDifference> differences;
  double runtime_s = 0.0;
};

// Sets one synthesis parameter from "NAME=VALUE", NAME a field path of SynthesisParams such
// as "match.phrases" or "path.repeat_penalty" (the list: SynthesisParamNames()), so that
// a change of costs or weights can be scored without rebuilding. Fails on an unknown name or
// a value that is not a number.
Status SetSynthesisParam(synthesis::SynthesisParams* params, std::string_view assignment);
std::vector<std::string> SynthesisParamNames();

// Fails on an unreadable manifest, an unknown --holdout id, no held-out take, or a take
// whose files cannot be read (the error names them).
Result<EvalReport> RunEvaluation(const EvalRequest& request, const EvalParams& params,
                                 const std::function<void(const EvalProgress&)>& progress);

// report.json text: {"takes": [...], "summary": {SYSTEM: {METRIC: {"mean", "std"}}}, ...}.
std::string ReportToJson(const EvalReport& report);
// report.md text (table and the plot images, referenced by relative path).
std::string ReportToMarkdown(const EvalReport& report);
// Creates `dir` when needed and writes report.json, report.md and the plots atomically.
Status WriteReport(const EvalReport& report, const std::string& dir);

}  // namespace headmotion::evaluation
