// report.json, report.md and the figures of an evaluation.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "evaluation/held_out.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/evaluation/evaluate.h"
#include "headmotion/motion/rotation.h"
#include "render/cairo_library.h"
#include "render/plot_kit.h"

namespace headmotion::evaluation {
namespace {

using Json = nlohmann::ordered_json;

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// A take's scores, or with `intervals` the summary's (with "ci95": [low, high]).
Json ScoresJson(const std::vector<MetricValue>& metrics, bool intervals = false) {
  Json out = Json::object();
  for (size_t m = 0; m < metrics.size(); ++m) {
    Json v = {{"mean", Number(metrics[m].mean)}, {"std", Number(metrics[m].std)}};
    if (intervals) v["ci95"] = {Number(metrics[m].ci_low), Number(metrics[m].ci_high)};
    out[MetricNames()[m]] = std::move(v);
  }
  return out;
}

// "mean [low, high]".
std::string WithInterval(double mean, double low, double high, int digits) {
  if (!std::isfinite(mean)) return "—";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << mean;
  if (std::isfinite(low) && std::isfinite(high)) s << " [" << low << ", " << high << "]";
  return s.str();
}

std::string Cell(const MetricValue& v, int digits) {
  if (!std::isfinite(v.mean)) return "—";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v.mean;
  if (std::isfinite(v.std)) s << " ± " << v.std;
  return s.str();
}

size_t MetricIndex(const std::string& name) {
  const auto& names = MetricNames();
  return static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

std::string Table(const EvalReport& report, const std::vector<std::string>& metrics) {
  std::string out = "| system |";
  for (const std::string& m : metrics) out += " " + m + " |";
  out += "\n|---|";
  for (size_t i = 0; i < metrics.size(); ++i) out += "---|";
  out += "\n";
  for (size_t s = 0; s < SystemNames().size(); ++s) {
    out += "| " + SystemNames()[s] + " |";
    for (const std::string& m : metrics) {
      out += " " + Cell(report.summary[s][MetricIndex(m)], 3) + " |";
    }
    out += "\n";
  }
  return out;
}

// File-name form of a take id.
std::string Slug(const std::string& id) {
  std::string s = id;
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

// The systems drawn in the figures, with their colours.
struct Drawn {
  size_t system;
  render::PlotColor color;
};
const std::vector<Drawn>& DrawnSystems() {
  static const std::vector<Drawn> drawn = {{0, {0.0, 0.0, 0.0}},
                                           {5, {0.85, 0.1, 0.1}},
                                           {3, {0.15, 0.35, 0.85}},
                                           {4, {0.1, 0.6, 0.2}},
                                           {2, {0.55, 0.55, 0.55}}};
  return drawn;
}

void Polyline(cairo_t* cr, const render::PlotArea& area, const std::vector<double>& x,
              const std::vector<double>& y, const std::vector<uint8_t>* valid) {
  bool pen = false;
  for (size_t i = 0; i < x.size(); ++i) {
    if (valid != nullptr && (*valid)[i] == 0) {
      pen = false;
      continue;
    }
    const double v = std::clamp(y[i], area.v0, area.v1);
    if (pen) {
      render::Cairo().cairo_line_to(cr, area.X(x[i]), area.Y(v));
    } else {
      render::Cairo().cairo_move_to(cr, area.X(x[i]), area.Y(v));
      pen = true;
    }
  }
  render::Cairo().cairo_stroke(cr);
}

void Legend(cairo_t* cr, double right, double y) {
  for (auto it = DrawnSystems().rbegin(); it != DrawnSystems().rend(); ++it) {
    render::DrawLegendItem(cr, &right, y, SystemNames()[it->system], it->color,
                           render::LegendSwatch::kLine);
  }
}

const char* const kAxes[3] = {"yaw", "pitch", "roll"};

Result<std::string> AngleFigure(const TakeEvaluation& take, render::ImageFormat format) {
  const int width = std::clamp(static_cast<int>(take.duration_s * 40.0) + 160, 900, 3200);
  const int height = 3 * 240 + 80;
  return render::RenderFigure(format, width, height, [&](cairo_t* cr) {
    render::Cairo().cairo_set_source_rgb(cr, 1, 1, 1);
    render::Cairo().cairo_paint(cr);
    for (int axis = 0; axis < 3; ++axis) {
      double limit = 1.0;
      for (const AngleSeries& c : take.curves) {
        for (size_t i = 0; i < c.ypr.size(); ++i) {
          if (c.valid[i] != 0)
            limit = std::max(limit, std::abs(c.ypr[i](axis)) * motion::kDegreesPerRadian);
        }
      }
      render::PlotArea area{80.0, 50.0 + axis * 240.0, width - 110.0, 170.0,
                            0.0,  take.duration_s,     -limit,        limit};
      render::DrawPlotAxes(cr, area, axis == 0 ? take.take_id + ": head angles" : "",
                           std::string(kAxes[axis]) + " (deg)", axis == 2);
      for (const Drawn& d : DrawnSystems()) {
        const AngleSeries& c = take.curves[d.system];
        std::vector<double> t(c.ypr.size()), y(c.ypr.size());
        for (size_t i = 0; i < c.ypr.size(); ++i) {
          t[i] = static_cast<double>(i) / c.fps;
          y[i] = c.ypr[i](axis) * motion::kDegreesPerRadian;
        }
        render::Cairo().cairo_set_source_rgb(cr, d.color.r, d.color.g, d.color.b);
        render::Cairo().cairo_set_line_width(cr, d.system == 0 ? 2.0 : 1.2);
        Polyline(cr, area, t, y, &c.valid);
      }
    }
    Legend(cr, width - 30.0, 30.0);
  });
}

// Histogram densities of angular velocity per axis (shared bins per axis).
Result<std::string> KinematicsFigure(const TakeEvaluation& take, render::ImageFormat format) {
  const int width = 1400;
  const int height = 440;
  const int bins = 41;
  return render::RenderFigure(format, width, height, [&](cairo_t* cr) {
    render::Cairo().cairo_set_source_rgb(cr, 1, 1, 1);
    render::Cairo().cairo_paint(cr);
    const double panel = (width - 120.0) / 3.0;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<std::vector<double>> velocity(take.curves.size());
      for (size_t s = 0; s < take.curves.size(); ++s) {
        const AngleSeries& c = take.curves[s];
        for (size_t i = 1; i + 1 < c.ypr.size(); ++i) {
          if (c.valid[i - 1] == 0 || c.valid[i + 1] == 0) continue;
          velocity[s].push_back((c.ypr[i + 1](axis) - c.ypr[i - 1](axis)) * 0.5 * c.fps *
                                motion::kDegreesPerRadian);
        }
      }
      std::vector<double> abs_real;
      for (double v : velocity[0]) abs_real.push_back(std::abs(v));
      double limit = Percentile(abs_real, 99.0);
      if (!(limit > 0.0)) limit = 1.0;
      std::vector<std::vector<double>> density;
      double top = 1e-9;
      for (const Drawn& d : DrawnSystems()) {
        std::vector<double> h = Histogram(velocity[d.system], -limit, limit, bins);
        double sum = 0.0;
        for (double v : h) sum += v;
        const double width_bin = 2.0 * limit / bins;
        for (double& v : h) v = sum > 0.0 ? v / (sum * width_bin) : 0.0;
        for (double v : h) top = std::max(top, v);
        density.push_back(std::move(h));
      }
      render::PlotArea area{
          70.0 + axis * (panel + 20.0), 70.0, panel - 40.0, 300.0, -limit, limit, 0.0, top * 1.05};
      render::DrawPlotAxes(cr, area, std::string(kAxes[axis]) + " angular velocity",
                           "density (s/deg)", false);
      render::DrawPlotText(cr, area.x + area.width / 2, area.y + area.height + 36.0, "deg/s", 0.5,
                           12.0);
      for (size_t j = 0; j < DrawnSystems().size(); ++j) {
        const Drawn& d = DrawnSystems()[j];
        std::vector<double> x(bins);
        for (int b = 0; b < bins; ++b)
          x[static_cast<size_t>(b)] = -limit + (b + 0.5) * 2.0 * limit / bins;
        render::Cairo().cairo_set_source_rgb(cr, d.color.r, d.color.g, d.color.b);
        render::Cairo().cairo_set_line_width(cr, d.system == 0 ? 2.0 : 1.2);
        Polyline(cr, area, x, density[j], nullptr);
      }
    }
    Legend(cr, width - 30.0, 30.0);
  });
}

double SummaryMean(const EvalReport& report, size_t system, const std::string& metric) {
  return report.summary[system][MetricIndex(metric)].mean;
}

std::string F3(double v) {
  return std::isfinite(v) ? FormatDouble(std::round(v * 1000.0) / 1000.0, 6) : "—";
}

// A plain reading of the summary: where headmotion stands against each baseline.
std::string Reading(const EvalReport& report) {
  const auto& names = SystemNames();
  auto index = [&](const std::string& n) {
    return static_cast<size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const size_t hm = index("headmotion");
  std::ostringstream out;
  const double cca = SummaryMean(report, hm, "cca");
  out << "- Coupling: headmotion's first canonical correlation is " << F3(cca) << " (real "
      << F3(SummaryMean(report, index("real"), "cca")) << ", its own time-shifted null "
      << F3(SummaryMean(report, hm, "cca_null")) << ").";
  std::vector<std::string> beaten, not_beaten;
  for (const std::string b : {"still", "noise", "mismatched", "procedural"}) {
    const double v = SummaryMean(report, index(b), "cca");
    (cca > v ? beaten : not_beaten).push_back(b + " " + F3(v));
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  };
  if (!beaten.empty()) out << " It is above " << join(beaten) << ".";
  if (!not_beaten.empty()) out << " It is NOT above " << join(not_beaten) << ".";
  out << " Pooled coupling gain " << F3(SummaryMean(report, hm, "coupling_gain_pooled"))
      << " (0 = chance, 1 = the recorded motion; procedural "
      << F3(SummaryMean(report, index("procedural"), "coupling_gain_pooled")) << ", no stage 1 "
      << F3(SummaryMean(report, index("headmotion-no-stage1"), "coupling_gain_pooled"))
      << ", greedy " << F3(SummaryMean(report, index("headmotion-greedy"), "coupling_gain_pooled"))
      << ", live " << F3(SummaryMean(report, index("headmotion-live"), "coupling_gain_pooled"))
      << ").\n";
  const double beat_real = SummaryMean(report, index("real"), "beat_consistency");
  const double beat_null = SummaryMean(report, index("real"), "beat_consistency_null");
  const double beat_hm = SummaryMean(report, hm, "beat_consistency");
  const double beat_hm_null = SummaryMean(report, hm, "beat_consistency_null");
  out << "- Beats: the recorded motion scores " << F3(beat_real) << " against a null of "
      << F3(beat_null) << "; headmotion " << F3(beat_hm) << " against " << F3(beat_hm_null)
      << ", i.e. " << F3(beat_hm - beat_hm_null) << " above chance where the recorded motion is "
      << F3(beat_real - beat_null) << " above."
      << (std::abs(beat_real - beat_null) < 0.1
              ? " Segment onsets are dense, so every null lies high and the margins are small."
              : "")
      << "\n";
  out << "- Kinematics: Hellinger distance of angular velocity "
      << F3(SummaryMean(report, hm, "hellinger_velocity")) << " and acceleration "
      << F3(SummaryMean(report, hm, "hellinger_acceleration")) << " (mismatched real motion "
      << F3(SummaryMean(report, index("mismatched"), "hellinger_velocity")) << " / "
      << F3(SummaryMean(report, index("mismatched"), "hellinger_acceleration")) << ", noise "
      << F3(SummaryMean(report, index("noise"), "hellinger_velocity")) << ", procedural "
      << F3(SummaryMean(report, index("procedural"), "hellinger_velocity")) << ", still "
      << F3(SummaryMean(report, index("still"), "hellinger_velocity")) << "); amplitude ratio "
      << F3(SummaryMean(report, hm, "amplitude_ratio"))
      << " (the database mixes speakers who move more or less than the held-out one).\n";
  const double seam = SummaryMean(report, hm, "seam_jerk_p95_ratio");
  out << "- Seams: the 95th percentile of jerk at segment joins is " << F3(seam)
      << " times the recorded motion's 95th percentile of jerk"
      << (seam <= 1.0 ? " (joins no jerkier than the recorded motion's jerkiest 5 %)"
                      : " (joins jerkier than the recorded motion's jerkiest 5 %)")
      << "; without the Viterbi search "
      << F3(SummaryMean(report, index("headmotion-greedy"), "seam_jerk_p95_ratio")) << ".\n";
  out << "- Repetition: the most used database segment covers "
      << F3(SummaryMean(report, hm, "max_segment_share")) << " of the output; "
      << F3(SummaryMean(report, hm, "segments_per_minute"))
      << " distinct segments per minute; variants of different seeds differ by "
      << F3(SummaryMean(report, hm, "variant_distance")) << " deg RMS.\n";
  return out.str();
}

}  // namespace

std::string ReportToJson(const EvalReport& report) {
  Json takes = Json::array();
  for (const TakeEvaluation& t : report.takes) {
    Json systems = Json::object();
    for (const SystemScores& s : t.systems) systems[s.system] = ScoresJson(s.metrics);
    takes.push_back({{"id", t.take_id},
                     {"audio", t.audio},
                     {"duration_s", t.duration_s},
                     {"frames", t.frames},
                     {"database_takes", t.database_takes},
                     {"mismatched_sources", t.mismatched_sources},
                     {"systems", systems}});
  }
  Json summary = Json::object();
  for (size_t s = 0; s < report.summary.size(); ++s) {
    summary[SystemNames()[s]] = ScoresJson(report.summary[s], true);
  }
  Json differences = Json::array();
  for (const PairedDifference& d : report.differences) {
    differences.push_back({{"system", d.system},
                           {"baseline", d.baseline},
                           {"metric", d.metric},
                           {"mean", Number(d.mean)},
                           {"ci95", {Number(d.ci_low), Number(d.ci_high)}},
                           {"higher_on_takes", d.higher},
                           {"takes", d.takes}});
  }
  Json out = {{"takes", takes}, {"summary", summary}, {"differences", differences}};
  return out.dump(2) + "\n";
}

std::string ReportToMarkdown(const EvalReport& report) {
  const EvalParams& p = report.params;
  std::ostringstream md;
  md << "# headmotion evaluation\n\n";
  md << "Held-out takes of `" << report.manifest << "` (" << report.takes.size()
     << "), databases from `" << report.db_manifest << "` without each held-out take, its "
     << "duplicate_of twin and their mirrors. Timeline " << FormatDouble(p.fps, 4) << " fps; "
     << p.seeds << " seed(s) per random system and headmotion variant; " << p.null_shifts
     << " time-shifted pairings per null. Values: mean ± sample std over "
     << "the held-out takes of each take's mean over seeds (definitions: docs/evaluation.md). "
     << "Runtime " << FormatDouble(report.runtime_s, 3) << " s.\n\n";
  md << "## Speech-motion coupling\n\n"
     << Table(report, {"cca", "cca_null", "coupling_gain", "coupling_gain_pooled",
                       "beat_consistency", "beat_consistency_null"})
     << "\n## Kinematic realism, seams, repetition\n\n"
     << Table(report, {"hellinger_velocity", "hellinger_acceleration", "amplitude_ratio",
                       "seam_jerk_p95_ratio", "max_segment_share", "segments_per_minute",
                       "variant_distance"});
  md << "\n## Hold and shift\n\n"
     << Table(report, {"hold_share", "hold_mean_s", "low_frequency_share", "onset_shift_deg"});
  md << "\n## With 95 % intervals\n\nThe mean over the takes and its bootstrap interval ("
     << p.bootstrap_draws << " resamples of the takes).\n\n";
  const std::vector<std::string> headline = {
      "coupling_gain_pooled", "cca",         "amplitude_ratio",     "seam_jerk_p95_ratio",
      "hold_share",           "hold_mean_s", "low_frequency_share", "onset_shift_deg"};
  md << "| system |";
  for (const std::string& m : headline) md << " " << m << " |";
  md << "\n|---|";
  for (size_t i = 0; i < headline.size(); ++i) md << "---|";
  md << "\n";
  for (const std::string name : {"real", "procedural", "headmotion", "headmotion-live"}) {
    const auto s = static_cast<size_t>(std::find(SystemNames().begin(), SystemNames().end(), name) -
                                       SystemNames().begin());
    md << "| " << name << " |";
    for (const std::string& m : headline) {
      const MetricValue& v = report.summary[s][MetricIndex(m)];
      md << " " << WithInterval(v.mean, v.ci_low, v.ci_high, 3) << " |";
    }
    md << "\n";
  }
  md << "\n## Against the procedural rule\n\nPer take, system minus procedural (for the "
        "pooled gain, the difference of the pooled gains), with its bootstrap interval; "
        "\"above\" when the interval lies above 0.\n\n"
     << "| system | metric | difference [95 % interval] | higher on takes | verdict |\n"
     << "|---|---|---|---|---|\n";
  for (const PairedDifference& d : report.differences) {
    const char* verdict = d.ci_low > 0.0 ? "above" : d.ci_high < 0.0 ? "below" : "not decided";
    md << "| " << d.system << " | " << d.metric << " | "
       << WithInterval(d.mean, d.ci_low, d.ci_high, 3) << " | " << d.higher << " of " << d.takes
       << " | " << verdict << " |\n";
  }
  md << "\n## Reading\n\n" << Reading(report);
  md << "\n## First canonical correlation per take\n\n| take | s |";
  for (const std::string& s : SystemNames()) md << " " << s << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < SystemNames().size(); ++i) md << "---|";
  md << "\n";
  for (const TakeEvaluation& t : report.takes) {
    md << "| " << t.take_id << " | " << FormatDouble(t.duration_s, 3) << " |";
    for (const SystemScores& s : t.systems) md << " " << Cell({s.metrics[0].mean, NAN}, 3) << " |";
    md << "\n";
  }
  md << "\n## Figures\n\n";
  for (const TakeEvaluation& t : report.takes) {
    md << "### " << t.take_id << "\n\n![angles](angles_" << Slug(t.take_id) << ".png)\n\n"
       << "![kinematics](kinematics_" << Slug(t.take_id) << ".png)\n\n";
  }
  return md.str();
}

namespace internal {

Status CreateReportFolder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    return MakeError(ErrorCode::kIo, dir, "",
                     "cannot create the report folder: " + (ec ? ec.message() : "not a folder"));
  }
  return Status::Ok();
}

}  // namespace internal

Status WriteReport(const EvalReport& report, const std::string& dir) {
  HM_RETURN_IF_ERROR(internal::CreateReportFolder(dir));
  const std::filesystem::path base(dir);
  HM_RETURN_IF_ERROR(WriteFileAtomic((base / "report.json").string(), ReportToJson(report)));
  for (const TakeEvaluation& t : report.takes) {
    Result<std::string> angles = AngleFigure(t, render::ImageFormat::kPng);
    if (!angles) return angles.error();
    HM_RETURN_IF_ERROR(
        WriteFileAtomic((base / ("angles_" + Slug(t.take_id) + ".png")).string(), *angles, true));
    Result<std::string> kin = KinematicsFigure(t, render::ImageFormat::kPng);
    if (!kin) return kin.error();
    HM_RETURN_IF_ERROR(
        WriteFileAtomic((base / ("kinematics_" + Slug(t.take_id) + ".png")).string(), *kin, true));
  }
  return WriteFileAtomic((base / "report.md").string(), ReportToMarkdown(report));
}

}  // namespace headmotion::evaluation
