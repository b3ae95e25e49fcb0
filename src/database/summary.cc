#include "headmotion/database/summary.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "headmotion/core/text.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::database {

Distribution Describe(std::vector<double> values) {
  Distribution d;
  d.count = values.size();
  if (values.empty()) return d;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  d.mean = sum / static_cast<double>(values.size());
  double ss = 0.0;
  for (double v : values) ss += (v - d.mean) * (v - d.mean);
  d.std = std::sqrt(ss / static_cast<double>(values.size()));
  auto q = [&](double p) {
    const double pos = p * static_cast<double>(values.size() - 1);
    const auto i = static_cast<size_t>(std::floor(pos));
    const size_t j = std::min(i + 1, values.size() - 1);
    const double u = pos - static_cast<double>(i);
    return (1.0 - u) * values[i] + u * values[j];
  };
  d.min = values.front();
  d.p10 = q(0.1);
  d.median = q(0.5);
  d.p90 = q(0.9);
  d.max = values.back();
  return d;
}

DatabaseSummary Summarize(const Database& db) {
  DatabaseSummary s;
  s.takes = db.take_count();
  s.phrases = db.phrase_count();
  s.segments = db.segment_count();
  const double step = db.build().params.pitch.time_step_s;
  std::set<std::string> speakers;
  std::map<std::string, StyleSummary> styles;
  std::vector<double> lengths, voiced, tails;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (auto& r : s.angle_deg) r = {kInf, -kInf};
  for (auto& r : s.translation_m) r = {kInf, -kInf};
  for (size_t t = 0; t < db.take_count(); ++t) {
    const TakeInfo& take = db.take(t);
    speakers.insert(take.speaker);
    TakeSummary ts;
    ts.id = take.id;
    ts.speaker = take.speaker;
    ts.styles = StylesOf(take);
    for (const std::string& tag : ts.styles) {
      StyleSummary& st = styles[tag];
      st.tag = tag;
      st.motion_s += static_cast<double>(take.motion_frames) * step;
      if (!take.mirrored) {
        ++st.recordings;
        st.audio_s += take.audio_duration_s;
      }
    }
    ts.mirrored = take.mirrored;
    ts.audio_s = take.audio_duration_s;
    ts.phrases = static_cast<size_t>(take.phrase_count);
    ts.segments = static_cast<size_t>(take.segment_count);
    ts.motion_coverage =
        static_cast<double>(take.motion_frames) / static_cast<double>(take.frame_count);
    if (!take.mirrored) {
      ++s.recordings;
      s.audio_s += take.audio_duration_s;
    }
    s.motion_s += static_cast<double>(take.motion_frames) * step;
    std::vector<double> take_lengths;
    for (int64_t i = take.first_segment; i < take.first_segment + take.segment_count; ++i) {
      const SegmentRecord seg = db.segment(static_cast<size_t>(i));
      if (seg.usable()) ++ts.usable_segments;
      const GestureKind g = db.gesture(static_cast<size_t>(i)).kind;
      if (g != GestureKind::kNone) ++s.gesture_segments[static_cast<size_t>(g) - 1];
      take_lengths.push_back(static_cast<double>(seg.length()) * step);
      if (!take.mirrored) {
        lengths.push_back(static_cast<double>(seg.length()) * step);
        voiced.push_back(static_cast<double>(seg.voiced_length()) * step);
        tails.push_back(static_cast<double>(seg.tail_length()) * step);
      }
    }
    ts.segment_length_s = Describe(std::move(take_lengths));
    s.usable_segments += ts.usable_segments;
    for (int64_t i = 0; i < take.frame_count; ++i) {
      if (!db.has_motion(t, i)) continue;
      const Pose p = db.pose(t, i);
      const motion::YawPitchRoll a = motion::ToYawPitchRoll(p.rotation.cast<double>());
      const double deg[3] = {a.yaw * 180.0 / M_PI, a.pitch * 180.0 / M_PI, a.roll * 180.0 / M_PI};
      for (int k = 0; k < 3; ++k) {
        s.angle_deg[k].min = std::min(s.angle_deg[k].min, deg[k]);
        s.angle_deg[k].max = std::max(s.angle_deg[k].max, deg[k]);
      }
      if (take.has_translation) {
        s.any_translation = true;
        for (int k = 0; k < 3; ++k) {
          s.translation_m[k].min = std::min<double>(s.translation_m[k].min, p.translation[k]);
          s.translation_m[k].max = std::max<double>(s.translation_m[k].max, p.translation[k]);
        }
      }
    }
    s.per_take.push_back(std::move(ts));
  }
  for (auto& r : s.angle_deg) {
    if (r.min > r.max) r = {};
  }
  if (!s.any_translation) {
    for (auto& r : s.translation_m) r = {};
  }
  s.speakers.assign(speakers.begin(), speakers.end());
  for (auto& [tag, st] : styles) s.styles.push_back(std::move(st));
  s.segment_length_s = Describe(std::move(lengths));
  s.voiced_length_s = Describe(std::move(voiced));
  s.tail_length_s = Describe(std::move(tails));
  return s;
}

namespace {

std::string Fixed(double v, int decimals) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << v;
  return out.str();
}

std::string DistributionLine(const Distribution& d) {
  return "mean " + Fixed(d.mean, 3) + " s, std " + Fixed(d.std, 3) + " s, min " + Fixed(d.min, 3) +
         ", p10 " + Fixed(d.p10, 3) + ", median " + Fixed(d.median, 3) + ", p90 " +
         Fixed(d.p90, 3) + ", max " + Fixed(d.max, 3);
}

nlohmann::json DistributionJson(const Distribution& d) {
  return {{"count", d.count}, {"mean", d.mean},     {"std", d.std}, {"min", d.min},
          {"p10", d.p10},     {"median", d.median}, {"p90", d.p90}, {"max", d.max}};
}

}  // namespace

std::string FormatSummary(const Database& db, const DatabaseSummary& s) {
  const BuildInfo& b = db.build();
  std::ostringstream out;
  out << "database     " << db.path() << " (format " << db.archive().format_version() << ", "
      << Fixed(static_cast<double>(db.archive().file_size()) / (1024.0 * 1024.0), 2) << " MiB)\n";
  out << "built from   " << (b.manifest.empty() ? "-" : b.manifest)
      << (b.manifest_name.empty() ? "" : " (" + b.manifest_name + ")") << " by headmotion "
      << b.tool_version << "\n";
  out << "takes        " << s.takes << " (" << s.recordings << " recordings"
      << (b.params.mirror ? ", each also mirrored" : "") << ")\n";
  out << "speakers     " << s.speakers.size() << ":";
  for (const std::string& sp : s.speakers) out << " " << sp;
  out << "\n";
  out << "styles       " << s.styles.size() << " (synth --style TAG):";
  for (const StyleSummary& st : s.styles) {
    out << "\n  " << std::left << std::setw(36) << st.tag << std::right << std::setw(8)
        << Fixed(st.audio_s, 1) << " s of audio in " << st.recordings
        << (st.recordings == 1 ? " recording" : " recordings");
  }
  out << "\n";
  out << "phrases      " << s.phrases << "\n";
  out << "segments     " << s.segments << " (" << s.usable_segments << " with complete motion)\n";
  out << "gestures     " << s.gesture_segments[0] << " nods, " << s.gesture_segments[1]
      << " shakes, " << s.gesture_segments[2] << " tilts"
      << (db.has_gestures() ? "" : " (not labelled: built before format 4)") << "\n";
  out << "duration     " << Fixed(s.audio_s, 1) << " s of audio, " << Fixed(s.motion_s, 1)
      << " s of motion (mirrored copies included)\n";
  out << "frame rate   " << FormatDouble(b.frame_rate_hz, 6) << " Hz; contour length "
      << b.contour_length << " points\n";
  out << "segments     " << DistributionLine(s.segment_length_s) << "\n";
  out << "pitch part   " << DistributionLine(s.voiced_length_s) << "\n";
  out << "tails        " << DistributionLine(s.tail_length_s) << "\n";
  const char* axes[3] = {"yaw", "pitch", "roll"};
  out << "motion range";
  for (int k = 0; k < 3; ++k) {
    out << (k == 0 ? " " : ", ") << axes[k] << " " << Fixed(s.angle_deg[k].min, 1) << " .. "
        << Fixed(s.angle_deg[k].max, 1) << " deg";
  }
  out << "\n";
  if (s.any_translation) {
    const char* t[3] = {"tx", "ty", "tz"};
    out << "translation ";
    for (int k = 0; k < 3; ++k) {
      out << (k == 0 ? " " : ", ") << t[k] << " " << Fixed(s.translation_m[k].min * 100.0, 1)
          << " .. " << Fixed(s.translation_m[k].max * 100.0, 1) << " cm";
    }
    out << "\n";
  }
  out << "\n";
  out << std::left << std::setw(38) << "take" << std::setw(24) << "speaker" << std::right
      << std::setw(8) << "audio s" << std::setw(9) << "phrases" << std::setw(10) << "segments"
      << std::setw(8) << "usable" << std::setw(11) << "mean seg s" << std::setw(9) << "motion"
      << "\n";
  for (const TakeSummary& t : s.per_take) {
    out << std::left << std::setw(38) << t.id << std::setw(24) << t.speaker << std::right
        << std::setw(8) << Fixed(t.audio_s, 1) << std::setw(9) << t.phrases << std::setw(10)
        << t.segments << std::setw(8) << t.usable_segments << std::setw(11)
        << Fixed(t.segment_length_s.mean, 3) << std::setw(8) << Fixed(100.0 * t.motion_coverage, 1)
        << "%\n";
  }
  return out.str();
}

std::string SummaryToJson(const Database& db, const DatabaseSummary& s) {
  nlohmann::json takes = nlohmann::json::array();
  for (const TakeSummary& t : s.per_take) {
    takes.push_back({{"id", t.id},
                     {"speaker", t.speaker},
                     {"styles", t.styles},
                     {"mirrored", t.mirrored},
                     {"audio_s", t.audio_s},
                     {"phrases", t.phrases},
                     {"segments", t.segments},
                     {"usable_segments", t.usable_segments},
                     {"motion_coverage", t.motion_coverage},
                     {"segment_length_s", DistributionJson(t.segment_length_s)}});
  }
  nlohmann::json styles = nlohmann::json::array();
  for (const StyleSummary& st : s.styles) {
    styles.push_back({{"tag", st.tag},
                      {"recordings", st.recordings},
                      {"audio_s", st.audio_s},
                      {"motion_s", st.motion_s}});
  }
  auto range = [](const AxisRange& r) { return nlohmann::json::array({r.min, r.max}); };
  nlohmann::json doc = {
      {"path", db.path()},
      {"format_version", db.archive().format_version()},
      {"file_bytes", db.archive().file_size()},
      {"manifest", db.build().manifest},
      {"tool_version", db.build().tool_version},
      {"frame_rate_hz", db.build().frame_rate_hz},
      {"contour_length", db.build().contour_length},
      {"mirror", db.build().params.mirror},
      {"takes", s.takes},
      {"recordings", s.recordings},
      {"speakers", s.speakers},
      {"styles", styles},
      {"phrases", s.phrases},
      {"segments", s.segments},
      {"usable_segments", s.usable_segments},
      {"gesture_segments",
       {{"nod", s.gesture_segments[0]},
        {"shake", s.gesture_segments[1]},
        {"tilt", s.gesture_segments[2]}}},
      {"audio_s", s.audio_s},
      {"motion_s", s.motion_s},
      {"segment_length_s", DistributionJson(s.segment_length_s)},
      {"voiced_length_s", DistributionJson(s.voiced_length_s)},
      {"tail_length_s", DistributionJson(s.tail_length_s)},
      {"angle_range_deg",
       {{"yaw", range(s.angle_deg[0])},
        {"pitch", range(s.angle_deg[1])},
        {"roll", range(s.angle_deg[2])}}},
      {"per_take", takes},
  };
  if (s.any_translation) {
    doc["translation_range_m"] = {{"x", range(s.translation_m[0])},
                                  {"y", range(s.translation_m[1])},
                                  {"z", range(s.translation_m[2])}};
  }
  return doc.dump(2) + "\n";
}

}  // namespace headmotion::database
