// headmotion database summary: what `headmotion db info` prints, as numbers.
//
//   Result<Database> db = Database::Open("default.hmdb");
//   DatabaseSummary s = Summarize(*db);
//   std::cout << FormatSummary(*db, s);
#pragma once

#include <array>
#include <string>
#include <vector>

#include "headmotion/database/database.h"

namespace headmotion::database {

struct Distribution {
  size_t count = 0;
  double mean = 0.0;
  double std = 0.0;  // Population standard deviation.
  double min = 0.0;
  double p10 = 0.0;
  double median = 0.0;
  double p90 = 0.0;
  double max = 0.0;
};

// Quantiles by linear interpolation between order statistics; all zero when empty.
Distribution Describe(std::vector<double> values);

struct TakeSummary {
  std::string id;
  std::string speaker;
  std::vector<std::string> styles;  // StylesOf the take.
  bool mirrored = false;
  double audio_s = 0.0;
  size_t phrases = 0;
  size_t segments = 0;
  size_t usable_segments = 0;     // With complete motion.
  double motion_coverage = 0.0;   // Share of the frames with a motion sample.
  Distribution segment_length_s;  // Whole segments (pitch segment + tail).
};

// One style (database::StylesOf) and how much of the database carries it.
struct StyleSummary {
  std::string tag;
  size_t recordings = 0;  // Takes with it, mirrored copies not counted.
  double audio_s = 0.0;   // Their audio.
  double motion_s = 0.0;  // Their motion frames, mirrored copies included.
};

struct AxisRange {
  double min = 0.0;
  double max = 0.0;
};

struct DatabaseSummary {
  size_t takes = 0;
  size_t recordings = 0;  // Takes that are not mirrored copies.
  std::vector<std::string> speakers;
  std::vector<StyleSummary> styles;  // Sorted by tag.
  size_t phrases = 0;
  size_t segments = 0;
  size_t usable_segments = 0;
  // Segments labelled with a nod, a shake, a tilt (gestures.h), mirrored copies included.
  std::array<size_t, 3> gesture_segments{};
  double audio_s = 0.0;   // Audio of the recordings (mirrored copies not counted again).
  double motion_s = 0.0;  // Motion frames of all takes, mirrored copies included.
  Distribution segment_length_s;
  Distribution voiced_length_s;
  Distribution tail_length_s;
  // Over every frame with motion: yaw, pitch, roll (degrees) and tx, ty, tz (metres; takes
  // with translation only).
  std::array<AxisRange, 3> angle_deg{};
  std::array<AxisRange, 3> translation_m{};
  bool any_translation = false;
  std::vector<TakeSummary> per_take;
};

DatabaseSummary Summarize(const Database& db);

// Human-readable report: totals, build parameters, per-take table, ranges.
std::string FormatSummary(const Database& db, const DatabaseSummary& summary);
// The same as JSON, for tools.
std::string SummaryToJson(const Database& db, const DatabaseSummary& summary);

}  // namespace headmotion::database
