#include "headmotion/evaluation/styles.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "evaluation/held_out.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/parallel.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/rotation.h"
#include "headmotion/synthesis/synthesize.h"

namespace headmotion::evaluation {

const std::vector<std::string>& StyleFeatureNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const char* axis : {"yaw", "pitch", "roll"}) {
      for (const char* f :
           {"log_amplitude_deg", "log_speed_p50_deg_s", "log_speed_p90_deg_s", "log_dominant_hz"}) {
        out.push_back(std::string(axis) + "." + f);
      }
    }
    return out;
  }();
  HM_ASSERT(names.size() == kStyleFeatureCount);
  return names;
}

namespace {

// The frequency of the largest periodogram value of x (Hann window, mean removed) on a grid
// of [lo, hi] (Hz); lo when x is constant.
double DominantFrequency(const std::vector<double>& x, double fps, const StyleParams& params) {
  const size_t n = x.size();
  const double mean = Mean(x);
  std::vector<double> w(n);
  for (size_t i = 0; i < n; ++i) {
    const double hann = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) /
                                             static_cast<double>(std::max<size_t>(1, n - 1)));
    w[i] = hann * (x[i] - mean);
  }
  std::vector<double> freqs, power;
  for (double f = params.min_hz; f <= params.max_hz + 1e-9; f += params.step_hz) {
    const double omega = 2.0 * M_PI * f / fps;
    double re = 0.0, im = 0.0;
    for (size_t i = 0; i < n; ++i) {
      re += w[i] * std::cos(omega * static_cast<double>(i));
      im -= w[i] * std::sin(omega * static_cast<double>(i));
    }
    freqs.push_back(f);
    power.push_back(re * re + im * im);
  }
  // The raw periodogram of a few seconds scatters; its peak is taken after a running mean
  // over +-smooth_hz.
  const auto half = static_cast<int64_t>(std::llround(params.smooth_hz / params.step_hz));
  const std::vector<double> smooth = BoxSmooth(power, static_cast<int>(2 * half + 1));
  size_t best = 0;
  for (size_t i = 1; i < smooth.size(); ++i) {
    if (smooth[i] > smooth[best]) best = i;
  }
  return freqs.empty() ? params.min_hz : freqs[best];
}

// A sub-series of frames [begin, begin + count).
AngleSeries Slice(const AngleSeries& s, int64_t begin, int64_t count) {
  AngleSeries out;
  out.fps = s.fps;
  out.start_time_s = s.start_time_s + static_cast<double>(begin) / s.fps;
  out.ypr.assign(s.ypr.begin() + begin, s.ypr.begin() + begin + count);
  out.valid.assign(s.valid.begin() + begin, s.valid.begin() + begin + count);
  return out;
}

size_t ValidCount(const AngleSeries& s) {
  return static_cast<size_t>(std::count(s.valid.begin(), s.valid.end(), uint8_t{1}));
}

}  // namespace

std::vector<double> StyleFeatures(const AngleSeries& series, const StyleParams& params) {
  std::vector<double> out(kStyleFeatureCount, kNaN);
  if (ValidCount(series) < 8) return out;
  const AngleSeries held = HoldGaps(series);
  // Logarithms of amplitudes and speeds below these floors count as the floors (a still head).
  constexpr double kFloorDeg = 1e-3;
  for (size_t axis = 0; axis < 3; ++axis) {
    std::vector<double> a;
    for (size_t i = 0; i < held.ypr.size(); ++i) {
      a.push_back(held.ypr[i](static_cast<Eigen::Index>(axis)) * motion::kDegreesPerRadian);
    }
    std::vector<double> speed = Derivative(a, series.fps);
    for (double& v : speed) v = std::abs(v);
    out[4 * axis + 0] = std::log(std::max(kFloorDeg, StdDev(a)));
    out[4 * axis + 1] = std::log(std::max(kFloorDeg, Percentile(speed, 50.0)));
    out[4 * axis + 2] = std::log(std::max(kFloorDeg, Percentile(speed, 90.0)));
    out[4 * axis + 3] = std::log(DominantFrequency(a, series.fps, params));
  }
  return out;
}

Result<NearestCentroid> NearestCentroid::Fit(const std::vector<std::vector<double>>& samples,
                                             const std::vector<std::string>& labels) {
  HM_ASSERT(samples.size() == labels.size());
  NearestCentroid c;
  c.classes_ = labels;
  std::sort(c.classes_.begin(), c.classes_.end());
  c.classes_.erase(std::unique(c.classes_.begin(), c.classes_.end()), c.classes_.end());
  if (c.classes_.size() < 2) {
    return MakeError(ErrorCode::kInvalidArgument, "a classifier needs samples of two classes");
  }
  const size_t dims = samples.front().size();
  for (const auto& s : samples) {
    if (s.size() != dims ||
        !std::all_of(s.begin(), s.end(), [](double v) { return std::isfinite(v); })) {
      return MakeError(ErrorCode::kInvalidArgument, "a classifier sample is not finite");
    }
  }
  c.centroids_.assign(c.classes_.size(), std::vector<double>(dims, 0.0));
  std::vector<size_t> counts(c.classes_.size(), 0);
  std::vector<size_t> class_of(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    class_of[i] = static_cast<size_t>(
        std::lower_bound(c.classes_.begin(), c.classes_.end(), labels[i]) - c.classes_.begin());
    ++counts[class_of[i]];
    for (size_t d = 0; d < dims; ++d) c.centroids_[class_of[i]][d] += samples[i][d];
  }
  for (size_t k = 0; k < c.classes_.size(); ++k) {
    for (double& v : c.centroids_[k]) v /= static_cast<double>(counts[k]);
  }
  // Pooled within-class deviation; the overall deviation when every class has one sample.
  const size_t dof = samples.size() - c.classes_.size();
  c.scale_.assign(dims, 0.0);
  for (size_t d = 0; d < dims; ++d) {
    double ss = 0.0, total = 0.0, mean = 0.0;
    for (size_t i = 0; i < samples.size(); ++i) {
      const double e = samples[i][d] - c.centroids_[class_of[i]][d];
      ss += e * e;
      mean += samples[i][d];
    }
    mean /= static_cast<double>(samples.size());
    for (const auto& s : samples) total += (s[d] - mean) * (s[d] - mean);
    const double sd = dof > 0 ? std::sqrt(ss / static_cast<double>(dof))
                              : std::sqrt(total / static_cast<double>(samples.size()));
    c.scale_[d] = sd > 1e-9 ? sd : 1.0;
  }
  return c;
}

std::string NearestCentroid::Classify(const std::vector<double>& features,
                                      std::vector<double>* distances) const {
  HM_ASSERT(features.size() == scale_.size());
  size_t best = 0;
  double best_d = INFINITY;
  if (distances != nullptr) distances->clear();
  for (size_t k = 0; k < classes_.size(); ++k) {
    double d2 = 0.0;
    for (size_t d = 0; d < features.size(); ++d) {
      const double z = (features[d] - centroids_[k][d]) / scale_[d];
      d2 += z * z;
    }
    const double dist = std::sqrt(d2);
    if (distances != nullptr) distances->push_back(dist);
    if (dist < best_d) {
      best_d = dist;
      best = k;
    }
  }
  return classes_[best];
}

namespace {

struct HeldOutStyles {
  std::vector<StyleRun> runs;
  std::optional<std::string> recorded;  // The classifier's label of the take's own motion.
};

// The classifier fitted on windows of the training takes' recorded motion.
Result<NearestCentroid> FitOnRecordings(const std::vector<const database::AnalyzedTake*>& training,
                                        const EvalParams& params, const StyleParams& style) {
  std::vector<std::vector<double>> samples;
  std::vector<std::string> labels;
  const auto window = std::max<int64_t>(8, std::llround(style.window_s * params.fps));
  const auto hop = std::max<int64_t>(1, std::llround(style.hop_s * params.fps));
  for (const database::AnalyzedTake* t : training) {
    Result<AngleSeries> a = internal::EvalAngles(t->motion, t->pitch.grid.first_time_s, params.fps,
                                                 internal::TimelineFrames(*t, params.fps));
    if (!a) return a.error();
    const int64_t n = a->size();
    const int64_t length = std::min(n, window);
    for (int64_t begin = 0; begin + length <= n; begin += hop) {
      const AngleSeries w = Slice(*a, begin, length);
      // A window mostly without motion samples says little about the speaker.
      if (4 * ValidCount(w) < 3 * static_cast<size_t>(length)) continue;
      samples.push_back(StyleFeatures(w, style));
      labels.push_back(t->info.speaker);
    }
  }
  return NearestCentroid::Fit(samples, labels);
}

Result<HeldOutStyles> EvaluateHeldOut(const internal::HeldOutCorpus& c, size_t h,
                                      const EvalRequest& request, const EvalParams& params,
                                      const StyleParams& style) {
  const corpus::Take& held = *c.held[h];
  const database::AnalyzedTake& analysed = c.HeldAnalysis(h);
  const std::vector<const database::AnalyzedTake*> training = c.TrainingFor(h);
  if (training.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "no database take left once '" + held.id + "' and its twins are left out");
  }
  Result<NearestCentroid> classifier = FitOnRecordings(training, params, style);
  if (!classifier) return classifier.error().InFile(held.id);
  Result<database::Database> db =
      database::AssembleDatabase(training, params.build, {request.db_manifest, ""});
  if (!db) return db.error();
  Result<synthesis::InputAnalysis> input = synthesis::AnalyzeInputPitch(analysed.pitch, *db);
  if (!input) return input.error();
  const int64_t n = internal::TimelineFrames(analysed, params.fps);
  const double t0 = analysed.pitch.grid.first_time_s;
  HeldOutStyles out;
  // Every speaker's style, with the best path and params.seeds - 1 variants.
  const int seeds = std::max(1, params.seeds);
  for (const std::string& speaker : classifier->classes()) {
    for (int k = 0; k < seeds; ++k) {
      synthesis::SynthesisParams sp = params.synthesis;
      sp.output.fps = params.fps;
      sp.output.translation = false;
      sp.output.seed = static_cast<uint64_t>(k);
      sp.direction.styles = {speaker};
      Result<synthesis::SynthesisResult> r = synthesis::Synthesize(*input, *db, sp);
      if (!r) return r.error();
      Result<AngleSeries> a = internal::EvalAngles(r->motion, t0, params.fps, n);
      if (!a) return a.error();
      StyleRun run{.take_id = held.id,
                   .seed = sp.output.seed,
                   .requested = speaker,
                   .assigned = {},
                   .distances = {}};
      run.assigned = classifier->Classify(StyleFeatures(*a, style), &run.distances);
      out.runs.push_back(std::move(run));
    }
  }
  const auto& classes = classifier->classes();
  if (std::find(classes.begin(), classes.end(), held.speaker) != classes.end()) {
    Result<AngleSeries> real = internal::EvalAngles(analysed.motion, t0, params.fps, n);
    if (!real) return real.error();
    out.recorded = classifier->Classify(StyleFeatures(*real, style));
  }
  return out;
}

}  // namespace

Result<StyleReport> RunStyleEvaluation(const EvalRequest& request, const EvalParams& params,
                                       const StyleParams& style,
                                       const std::function<void(const EvalProgress&)>& progress) {
  if (!(params.fps >= 1.0 && params.fps <= 1000.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "evaluation fps must lie in [1, 1000]");
  }
  if (!(style.window_s > 0.0 && style.hop_s > 0.0 && style.min_hz > 0.0 &&
        style.max_hz > style.min_hz && style.step_hz > 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "invalid style-classifier parameters");
  }
  HM_RETURN_IF_ERROR(params.synthesis.Validate());
  HM_RETURN_IF_ERROR(params.build.Validate());
  Result<internal::HeldOutCorpus> c = internal::PrepareHeldOut(request, params, progress);
  if (!c) return c.error();
  std::vector<std::optional<Result<HeldOutStyles>>> results(c->held.size());
  size_t done = 0;
  ParallelFor(
      c->held.size(), params.jobs,
      [&](size_t h) { results[h] = EvaluateHeldOut(*c, h, request, params, style); },
      [&](size_t h) {
        ++done;
        if (progress) progress({"styles", done, c->held.size(), c->held[h]->id});
      });
  StyleReport report;
  report.manifest = request.manifest;
  report.params = style;
  report.seeds = std::max(1, params.seeds);
  size_t recorded_right = 0;
  for (size_t h = 0; h < results.size(); ++h) {
    if (!results[h]->ok()) return results[h]->error();
    HeldOutStyles& r = results[h]->value();
    for (StyleRun& run : r.runs) report.runs.push_back(std::move(run));
    if (r.recorded) {
      ++report.recorded_count;
      recorded_right += *r.recorded == c->held[h]->speaker ? 1 : 0;
    }
  }
  for (const StyleRun& run : report.runs) {
    for (const std::string* s : {&run.requested, &run.assigned}) {
      if (std::find(report.speakers.begin(), report.speakers.end(), *s) == report.speakers.end()) {
        report.speakers.push_back(*s);
      }
    }
  }
  std::sort(report.speakers.begin(), report.speakers.end());
  const size_t k = report.speakers.size();
  report.confusion.assign(k, std::vector<int>(k, 0));
  auto index = [&](const std::string& s) {
    return static_cast<size_t>(std::find(report.speakers.begin(), report.speakers.end(), s) -
                               report.speakers.begin());
  };
  size_t right = 0;
  for (const StyleRun& run : report.runs) {
    ++report.confusion[index(run.requested)][index(run.assigned)];
    right += run.requested == run.assigned ? 1 : 0;
  }
  report.accuracy = report.runs.empty()
                        ? kNaN
                        : static_cast<double>(right) / static_cast<double>(report.runs.size());
  report.recorded_accuracy =
      report.recorded_count == 0
          ? kNaN
          : static_cast<double>(recorded_right) / static_cast<double>(report.recorded_count);
  return report;
}

std::string StyleReportToJson(const StyleReport& report) {
  using nlohmann::json;
  json runs = json::array();
  for (const StyleRun& r : report.runs) {
    runs.push_back({{"take", r.take_id},
                    {"seed", r.seed},
                    {"requested", r.requested},
                    {"assigned", r.assigned},
                    {"distances", r.distances}});
  }
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  const json doc = {
      {"format", "headmotion-style-evaluation"},
      {"version", 1},
      {"manifest", report.manifest},
      {"features", StyleFeatureNames()},
      {"seeds", report.seeds},
      {"window_s", report.params.window_s},
      {"hop_s", report.params.hop_s},
      {"speakers", report.speakers},
      {"confusion", report.confusion},
      {"accuracy", number(report.accuracy)},
      {"recorded_accuracy", number(report.recorded_accuracy)},
      {"recorded_count", report.recorded_count},
      {"runs", runs},
  };
  return doc.dump(2) + "\n";
}

std::string StyleReportToMarkdown(const StyleReport& report) {
  std::ostringstream out;
  size_t right = 0;
  for (const StyleRun& r : report.runs) right += r.requested == r.assigned ? 1 : 0;
  out << "# Styles\n\n";
  out << "Each held-out take's speech synthesised once per speaker style of a database without "
         "it and per seed (`synth --style SPEAKER --seed S`, S = 0 .. "
      << report.seeds - 1
      << ": the best path and its variants), each output assigned to the nearest speaker centroid "
         "of motion statistics fitted on the database's recorded takes (docs/evaluation.md, "
         "\"Styles\"). Rows: the requested speaker; columns: the assigned one.\n\n";
  out << "| requested \\ assigned |";
  for (const std::string& s : report.speakers) out << " " << s << " |";
  out << " runs | right |\n|---|";
  for (size_t i = 0; i < report.speakers.size() + 2; ++i) out << "---|";
  out << "\n";
  for (size_t i = 0; i < report.speakers.size(); ++i) {
    out << "| " << report.speakers[i] << " |";
    int total = 0;
    for (size_t j = 0; j < report.speakers.size(); ++j) {
      out << " " << (i == j ? "**" : "") << report.confusion[i][j] << (i == j ? "**" : "") << " |";
      total += report.confusion[i][j];
    }
    out << " " << total << " | " << report.confusion[i][i] << " |\n";
  }
  out << "\nAssigned to the requested speaker: " << right << " of " << report.runs.size() << " ("
      << FormatDouble(100.0 * report.accuracy, 3) << " %; chance "
      << FormatDouble(
             report.speakers.empty() ? 0.0 : 100.0 / static_cast<double>(report.speakers.size()), 3)
      << " %).\n";
  size_t best = 0, best_right = 0;
  for (const StyleRun& r : report.runs) {
    if (r.seed != 0) continue;
    ++best;
    best_right += r.requested == r.assigned ? 1 : 0;
  }
  if (report.seeds > 1 && best > 0) {
    out << "The best paths alone (seed 0): " << best_right << " of " << best << " ("
        << FormatDouble(100.0 * static_cast<double>(best_right) / static_cast<double>(best), 3)
        << " %).\n";
  }
  out << "The same classifier on the held-out takes' own recorded motion: "
      << FormatDouble(100.0 * report.recorded_accuracy, 3) << " % of " << report.recorded_count
      << " takes (those whose speaker has another take).\n";
  return out.str();
}

Status WriteStyleReport(const StyleReport& report, const std::string& dir) {
  HM_RETURN_IF_ERROR(internal::CreateReportFolder(dir));
  const std::filesystem::path base(dir);
  HM_RETURN_IF_ERROR(WriteFileAtomic((base / "styles.json").string(), StyleReportToJson(report)));
  return WriteFileAtomic((base / "styles.md").string(), StyleReportToMarkdown(report));
}

}  // namespace headmotion::evaluation
