// headmotion evaluation, styles: does `synth --style SPEAKER` move like that speaker?
// (docs/evaluation.md, "Styles"; the measured table: docs/evaluation-results.md.)
//
// A nearest-centroid classifier on motion statistics (StyleFeatures: per axis the amplitude,
// two angular-speed quantiles and the dominant frequency, as logarithms, standardised) is
// fitted on windows of the recorded takes of every speaker; each held-out take's speech is
// synthesised once per speaker style of a database built without it, and every output is
// assigned to the nearest speaker. The confusion table counts requested against assigned.
//
//   EvalRequest request{.manifest = "corpus/manifest.json", .leave_one_out = true};
//   Result<StyleReport> r = RunStyleEvaluation(request, EvalParams{}, {}, {});
//   HM_RETURN_IF_ERROR(WriteStyleReport(*r, "eval/"));   // styles.json, styles.md
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/evaluation/baselines.h"
#include "headmotion/evaluation/evaluate.h"

namespace headmotion::evaluation {

// Per axis (yaw, pitch, roll): log amplitude (std of the angle, deg), log median and log 90th
// percentile of the absolute angular velocity (deg/s), log dominant frequency (Hz, the peak of
// the smoothed periodogram within [StyleParams::min_hz, max_hz]).
inline constexpr size_t kStyleFeatureCount = 12;
const std::vector<std::string>& StyleFeatureNames();

struct StyleParams {
  double window_s = 10.0;  // Windows of the recorded takes the classifier is fitted on.
  double hop_s = 5.0;
  double min_hz = 0.1;  // Band of the dominant frequency.
  double max_hz = 4.0;
  double step_hz = 0.02;   // Its resolution.
  double smooth_hz = 0.1;  // The periodogram is averaged over +-this before its peak is taken.
};

// The features of the valid frames of `series` (gaps held); NaN entries when fewer than 8
// frames are valid.
std::vector<double> StyleFeatures(const AngleSeries& series, const StyleParams& params);

// Nearest centroid in features standardised by their pooled within-class standard deviation.
class NearestCentroid {
 public:
  // samples[i] belongs to labels[i]; fails with fewer than two classes or a non-finite sample.
  static Result<NearestCentroid> Fit(const std::vector<std::vector<double>>& samples,
                                     const std::vector<std::string>& labels);
  // The nearest class (ties: the first in classes() order) and the distances to every class.
  std::string Classify(const std::vector<double>& features,
                       std::vector<double>* distances = nullptr) const;
  const std::vector<std::string>& classes() const { return classes_; }

 private:
  std::vector<std::string> classes_;  // Sorted.
  std::vector<std::vector<double>> centroids_;
  std::vector<double> scale_;
};

// One synthesis with --style `requested`.
struct StyleRun {
  std::string take_id;  // The held-out take whose speech was used.
  uint64_t seed = 0;    // Of the synthesis: 0 the best path, others variants (EvalParams::seeds).
  std::string requested;
  std::string assigned;
  std::vector<double> distances;  // To every speaker, in StyleReport::speakers order.
};

struct StyleReport {
  std::string manifest;
  int seeds = 1;  // Syntheses per held-out take and speaker (seeds 0 .. seeds - 1).
  std::vector<std::string> speakers;        // Sorted: the rows and columns of the table.
  std::vector<std::vector<int>> confusion;  // [requested][assigned] counts.
  std::vector<StyleRun> runs;
  double accuracy = 0.0;  // Share of runs assigned to the requested speaker.
  // The classifier on the recorded takes themselves (each take's whole motion, leave-one-out
  // fits excluded): how separable the speakers are at all.
  double recorded_accuracy = 0.0;
  size_t recorded_count = 0;
  StyleParams params;
};

// Held-out takes as RunEvaluation chooses them (request.holdout, request.leave_one_out);
// params.synthesis is used with direction.styles set to each speaker in turn.
Result<StyleReport> RunStyleEvaluation(const EvalRequest& request, const EvalParams& params,
                                       const StyleParams& style,
                                       const std::function<void(const EvalProgress&)>& progress);

std::string StyleReportToJson(const StyleReport& report);
std::string StyleReportToMarkdown(const StyleReport& report);
// Creates `dir` when needed and writes styles.json and styles.md atomically.
Status WriteStyleReport(const StyleReport& report, const std::string& dir);

}  // namespace headmotion::evaluation
