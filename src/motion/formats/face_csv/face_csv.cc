// ARKit / Live Link Face and OpenFace CSV importers.
//
// Live Link Face (Unreal's ARKit face support): HeadYaw, HeadPitch, HeadRoll are the Unreal
// rotator of the tracked face, whose rest pose faces the phone, after Unreal's face-relative
// correction of ARKit's mirrored front-camera frame. In words: HeadYaw > 0 turns the face
// toward the subject's right, HeadPitch > 0 nods it down, HeadRoll > 0 tilts the top of the
// head toward the subject's left. The rotator composes yaw, then pitch, then roll about the
// face's up, side and forward axes, the same order as the canonical Ry * Rx * Rz, so
//   canonical (yaw, pitch, roll) = (-HeadYaw, HeadPitch, -HeadRoll).
//
// OpenFace: pose_R* are Euler angles of R = Rx * Ry * Rz in the OpenCV camera frame (x right,
// y down, z away from the camera); the head model's rest pose faces the camera, with its x
// toward the image right (the subject's left), y down, z away from the camera. The canonical
// frame is that frame turned 180 degrees about x (F = diag(1, -1, -1)), so
//   R_canonical = F R F = Rx(rx) * Ry(-ry) * Rz(-rz),
// and the translation (mm, camera frame) becomes metres in the same turned frame:
//   t = (Tx, -Ty, -Tz) / 1000.

#include "headmotion/motion/formats/face_csv/face_csv.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/face_csv/csv_table.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

// A take may skip frames, but a timeline far longer than its rows is a corrupt time column:
// refusing it bounds the allocation by the file size.
int64_t MaxGridFrames(size_t rows) { return static_cast<int64_t>(rows) * 16 + 1024; }

double SnapFps(double fps) {
  double rounded = std::round(fps);
  if (rounded > 0 && std::abs(fps - rounded) <= 0.01 * fps) return rounded;
  return fps;
}

// Median of the positive entries (sorted copy); nullopt if none.
std::optional<double> MedianPositive(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !(v > 0); }),
               values.end());
  if (values.empty()) return std::nullopt;
  // The lower median: with few samples, one long pause must not set the rate.
  auto mid = values.begin() + static_cast<std::ptrdiff_t>((values.size() - 1) / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// Samples at integer grid positions, turned into a track with gaps where positions are empty.
struct GridSamples {
  std::vector<int64_t> index;
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Eigen::Vector3d> translation;  // Empty when the source has none.
  std::vector<uint8_t> valid;
};

HeadTrack BuildTrack(const GridSamples& s, double fps) {
  HeadTrack t;
  t.fps = fps;
  const auto n = static_cast<size_t>(s.index.back() + 1);
  t.rotations.assign(n, Eigen::Quaterniond::Identity());
  if (!s.translation.empty()) t.translations_m.assign(n, Eigen::Vector3d::Zero());
  std::vector<uint8_t> valid(n, 0);
  for (size_t k = 0; k < s.index.size(); ++k) {
    auto i = static_cast<size_t>(s.index[k]);
    t.rotations[i] = s.rotation[k];
    if (!s.translation.empty()) t.translations_m[i] = s.translation[k];
    valid[i] = s.valid[k];
  }
  if (std::find(valid.begin(), valid.end(), 0) != valid.end()) t.valid = std::move(valid);
  return t;
}

std::string GapNote(const HeadTrack& t) {
  int64_t missing = 0;
  for (const Gap& g : t.Gaps()) missing += g.frame_count;
  if (missing == 0) return {};
  return std::to_string(missing) + " of " + std::to_string(t.size()) + " frames are gaps";
}

std::optional<int> TwoDigits(std::string_view s) {
  if (s.size() != 2 || s[0] < '0' || s[0] > '9' || s[1] < '0' || s[1] > '9') return std::nullopt;
  return (s[0] - '0') * 10 + (s[1] - '0');
}

}  // namespace

std::optional<ArkitTimecode> ParseArkitTimecode(std::string_view text) {
  text = Trim(text);
  // HH:MM:SS:FF or HH:MM:SS;FF (drop-frame), optionally followed by .fraction.
  if (text.size() < 10 || text[2] != ':' || text[5] != ':' || (text[8] != ':' && text[8] != ';')) {
    return std::nullopt;
  }
  auto h = TwoDigits(text.substr(0, 2));
  auto m = TwoDigits(text.substr(3, 2));
  auto s = TwoDigits(text.substr(6, 2));
  if (!h || !m || !s || *m > 59 || *s > 59 || *h > 99) return std::nullopt;
  std::string_view frame = text.substr(9);
  if (frame.empty() || frame.size() > 12 || frame[0] < '0' || frame[0] > '9') return std::nullopt;
  for (char c : frame) {
    if (!((c >= '0' && c <= '9') || c == '.')) return std::nullopt;
  }
  auto f = ParseDouble(frame);
  if (!f || *f < 0 || *f >= 1000) return std::nullopt;
  return ArkitTimecode{*h, *m, *s, *f};
}

Eigen::Quaterniond ArkitHeadRotation(double head_yaw, double head_pitch, double head_roll) {
  return FromYawPitchRoll({-head_yaw, head_pitch, -head_roll});
}

Eigen::Quaterniond OpenFaceHeadRotation(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(-ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(-rz, Eigen::Vector3d::UnitZ()))
      .normalized();
}

// ---------------------------------------------------------------------------------------------
// ARKit / Live Link Face

namespace {

struct ArkitColumns {
  size_t timecode, yaw, pitch, roll;
};

Result<ArkitColumns> FindArkitColumns(const CsvTable& table) {
  ArkitColumns c{};
  Result<size_t> r = table.RequireColumn("Timecode");
  if (!r) return r.error();
  c.timecode = *r;
  r = table.RequireColumn("HeadYaw");
  if (!r) return r.error();
  c.yaw = *r;
  r = table.RequireColumn("HeadPitch");
  if (!r) return r.error();
  c.pitch = *r;
  r = table.RequireColumn("HeadRoll");
  if (!r) return r.error();
  c.roll = *r;
  return c;
}

// The timecode's own frame rate is not written. A frame number just before a rollover to the
// next second shows it; without one, the largest frame number bounds it from below and 30
// (Live Link Face's default) is assumed when that allows.
struct TimecodeRate {
  double rate = 30;
  bool from_rollover = false;
};

TimecodeRate InferTimecodeRate(const std::vector<ArkitTimecode>& codes) {
  double max_frame = 0;
  double rollover = 0;
  for (size_t r = 0; r < codes.size(); ++r) {
    max_frame = std::max(max_frame, std::floor(codes[r].frame));
    if (r == 0) continue;
    const ArkitTimecode& a = codes[r - 1];
    const ArkitTimecode& b = codes[r];
    int sa = a.hours * 3600 + a.minutes * 60 + a.seconds;
    int sb = b.hours * 3600 + b.minutes * 60 + b.seconds;
    if (sb == sa + 1 && std::floor(b.frame) == 0) {
      rollover = std::max(rollover, std::floor(a.frame) + 1);
    }
  }
  TimecodeRate out;
  out.from_rollover = rollover > 0;
  double at_least = std::max(max_frame + 1, out.from_rollover ? rollover : 30.0);
  for (double rate : {24.0, 25.0, 30.0, 48.0, 50.0, 60.0, 100.0, 120.0}) {
    if (at_least <= rate) {
      out.rate = rate;
      return out;
    }
  }
  out.rate = at_least;
  return out;
}

struct ArkitTimes {
  std::vector<double> seconds;
  TimecodeRate rate;
};

Result<ArkitTimes> ReadArkitTimes(const CsvTable& table, size_t column) {
  ArkitTimes times;
  std::vector<ArkitTimecode> codes;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    std::optional<ArkitTimecode> tc = ParseArkitTimecode(table.rows[r][column]);
    if (!tc) {
      return MakeError(
          ErrorCode::kFormat, table.source, table.Location(r, column),
          internal::QuoteToken(table.rows[r][column]) + " is not a timecode HH:MM:SS:FF.fff");
    }
    codes.push_back(*tc);
  }
  times.rate = InferTimecodeRate(codes);
  double day = 0;
  for (size_t r = 0; r < codes.size(); ++r) {
    double t = codes[r].Seconds(times.rate.rate) + day;
    // A take recorded across midnight wraps from 23:59:59 to 00:00:00.
    if (r > 0 && t < times.seconds.back() - 43200.0) {
      day += 86400.0;
      t += 86400.0;
    }
    if (r > 0 && t < times.seconds.back()) {
      return MakeError(ErrorCode::kData, table.source, table.Location(r, column),
                       "timecode goes backwards");
    }
    times.seconds.push_back(t);
  }
  return times;
}

Result<HeadTrack> ArkitFromTable(const CsvTable& table, const ImportOptions& options) {
  const std::string& source = table.source;
  Result<ArkitColumns> cols = FindArkitColumns(table);
  if (!cols) return cols.error();
  if (table.rows.empty()) {
    return MakeError(ErrorCode::kData, source, "line 2", "the file has no frames");
  }
  Result<ArkitTimes> times = ReadArkitTimes(table, cols->timecode);
  if (!times) return times.error();

  double fps = 0;
  bool fps_from_data = !options.fps;
  if (options.fps) {
    fps = *options.fps;
  } else {
    std::vector<double> steps;
    for (size_t r = 1; r < times->seconds.size(); ++r) {
      steps.push_back(times->seconds[r] - times->seconds[r - 1]);
    }
    std::optional<double> step = MedianPositive(steps);
    if (!step) {
      return MakeError(ErrorCode::kData, source, "column Timecode",
                       "the timecodes do not advance, so the frame rate is unknown; give fps");
    }
    fps = SnapFps(1.0 / *step);
    if (std::string why = FrameRateProblem(fps); !why.empty()) {
      return MakeError(
          ErrorCode::kData, source, "column Timecode",
          "the timecodes step by " + FormatDouble(*step, 6) + " s: " + why + "; give fps");
    }
  }

  GridSamples s;
  const double t0 = times->seconds.front();
  int64_t duplicates = 0;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    double pos = (times->seconds[r] - t0) * fps;
    if (!(pos < static_cast<double>(MaxGridFrames(table.rows.size())))) {
      return MakeError(ErrorCode::kData, source, table.Location(r, cols->timecode),
                       "timecode jumps " + FormatDouble(times->seconds[r] - t0, 6) +
                           " s past the first frame, far beyond the file's " +
                           std::to_string(table.rows.size()) + " rows");
    }
    auto index = static_cast<int64_t>(std::llround(pos));
    if (!s.index.empty() && index < s.index.back()) {
      return MakeError(ErrorCode::kData, source, table.Location(r, cols->timecode),
                       "timecode goes backwards");
    }
    if (!s.index.empty() && index == s.index.back()) {
      ++duplicates;
      continue;
    }
    Result<double> yaw = table.Number(r, cols->yaw);
    if (!yaw) return yaw.error();
    Result<double> pitch = table.Number(r, cols->pitch);
    if (!pitch) return pitch.error();
    Result<double> roll = table.Number(r, cols->roll);
    if (!roll) return roll.error();
    s.index.push_back(index);
    s.rotation.push_back(ArkitHeadRotation(*yaw, *pitch, *roll));
    s.valid.push_back(1);
  }

  HeadTrack track = BuildTrack(s, fps);
  track.info.source_file = source;
  track.info.format = "arkit-csv";
  track.info.reference = "camera";
  track.info.head = "HeadYaw/HeadPitch/HeadRoll";
  track.info.notes.push_back("first timecode " +
                             std::string(Trim(table.rows.front()[cols->timecode])) +
                             ", timecode rate " + FormatDouble(times->rate.rate, 6) +
                             (times->rate.from_rollover ? "" : " (assumed)") +
                             (fps_from_data ? ", frame rate from the timecodes" : ""));
  if (duplicates) {
    track.info.notes.push_back(std::to_string(duplicates) +
                               " rows repeat a frame time and were dropped");
  }
  std::string gaps = GapNote(track);
  if (!gaps.empty()) track.info.notes.push_back(gaps + " (timecodes skipped)");
  return track;
}

}  // namespace

Result<HeadTrack> ParseArkitCsv(std::string_view text, const std::string& source,
                                const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, source));
  Result<CsvTable> table = ParseCsv(text, source);
  if (!table) return table.error();
  return ArkitFromTable(*table, options);
}

// ---------------------------------------------------------------------------------------------
// OpenFace

namespace {

struct OpenFaceColumns {
  size_t frame, confidence, success, rx, ry, rz;
  std::optional<size_t> face_id, timestamp, tx, ty, tz;
};

Result<OpenFaceColumns> FindOpenFaceColumns(const CsvTable& table) {
  OpenFaceColumns c{};
  size_t* required[] = {&c.frame, &c.confidence, &c.success, &c.rx, &c.ry, &c.rz};
  const char* names[] = {"frame", "confidence", "success", "pose_Rx", "pose_Ry", "pose_Rz"};
  for (int k = 0; k < 6; ++k) {
    Result<size_t> r = table.RequireColumn(names[k]);
    if (!r) return r.error();
    *required[k] = *r;
  }
  c.face_id = table.Column("face_id");
  c.timestamp = table.Column("timestamp");
  c.tx = table.Column("pose_Tx");
  c.ty = table.Column("pose_Ty");
  c.tz = table.Column("pose_Tz");
  int translations = (c.tx ? 1 : 0) + (c.ty ? 1 : 0) + (c.tz ? 1 : 0);
  if (translations != 0 && translations != 3) {
    return MakeError(ErrorCode::kFormat, table.source, "line 1",
                     "the header has only some of pose_Tx, pose_Ty, pose_Tz");
  }
  return c;
}

Result<HeadTrack> OpenFaceFromTable(const CsvTable& table, const ImportOptions& options) {
  const std::string& source = table.source;
  Result<OpenFaceColumns> cols = FindOpenFaceColumns(table);
  if (!cols) return cols.error();
  if (table.rows.empty()) {
    return MakeError(ErrorCode::kData, source, "line 2", "the file has no frames");
  }

  // FaceLandmarkVidMulti writes several faces per frame; the first face (lowest face_id,
  // normally 0) is the one imported.
  std::vector<long long> face_ids(table.rows.size(), 0);
  long long face = 0;
  if (cols->face_id) {
    face = std::numeric_limits<long long>::max();
    for (size_t r = 0; r < table.rows.size(); ++r) {
      Result<long long> id = table.Integer(r, *cols->face_id);
      if (!id) return id.error();
      face_ids[r] = *id;
      face = std::min(face, *id);
    }
  }

  std::vector<size_t> rows;
  std::vector<long long> frames;
  std::vector<double> stamps;
  int64_t other_face_rows = 0;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    if (face_ids[r] != face) {
      ++other_face_rows;
      continue;
    }
    Result<long long> frame = table.Integer(r, cols->frame);
    if (!frame) return frame.error();
    if (!frames.empty() && *frame <= frames.back()) {
      return MakeError(ErrorCode::kData, source, table.Location(r, cols->frame),
                       "frame " + std::to_string(*frame) + " does not follow frame " +
                           std::to_string(frames.back()));
    }
    if (!frames.empty() && *frame - frames.front() >= MaxGridFrames(table.rows.size())) {
      return MakeError(ErrorCode::kData, source, table.Location(r, cols->frame),
                       "frame number " + std::to_string(*frame) + " is far beyond the file's " +
                           std::to_string(table.rows.size()) + " rows");
    }
    if (cols->timestamp) {
      Result<double> ts = table.Number(r, *cols->timestamp);
      if (!ts) return ts.error();
      stamps.push_back(*ts);
    }
    rows.push_back(r);
    frames.push_back(*frame);
  }

  double fps = 0;
  if (options.fps) {
    fps = *options.fps;
  } else {
    std::vector<double> per_frame;
    for (size_t k = 1; k < stamps.size(); ++k) {
      per_frame.push_back((stamps[k] - stamps[k - 1]) /
                          static_cast<double>(frames[k] - frames[k - 1]));
    }
    std::optional<double> step = MedianPositive(per_frame);
    if (!step) {
      return MakeError(ErrorCode::kData, source, "column timestamp",
                       "no advancing timestamps, so the frame rate is unknown; give fps");
    }
    fps = SnapFps(1.0 / *step);
    if (std::string why = FrameRateProblem(fps); !why.empty()) {
      return MakeError(ErrorCode::kData, source, "column timestamp",
                       "the timestamps step by " + FormatDouble(*step, 6) + " s per frame: " + why +
                           "; give fps");
    }
  }

  GridSamples s;
  int64_t rejected = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    size_t r = rows[k];
    Result<double> success = table.Number(r, cols->success);
    if (!success) return success.error();
    Result<double> confidence = table.Number(r, cols->confidence);
    if (!confidence) return confidence.error();
    bool ok = *success != 0.0 && *confidence >= options.min_confidence;
    s.index.push_back(frames[k] - frames.front());
    s.valid.push_back(ok ? 1 : 0);
    if (!ok) {
      ++rejected;
      s.rotation.push_back(Eigen::Quaterniond::Identity());
      if (cols->tx) s.translation.push_back(Eigen::Vector3d::Zero());
      continue;
    }
    Result<double> rx = table.Number(r, cols->rx);
    if (!rx) return rx.error();
    Result<double> ry = table.Number(r, cols->ry);
    if (!ry) return ry.error();
    Result<double> rz = table.Number(r, cols->rz);
    if (!rz) return rz.error();
    s.rotation.push_back(OpenFaceHeadRotation(*rx, *ry, *rz));
    if (cols->tx) {
      Result<double> tx = table.Number(r, *cols->tx);
      if (!tx) return tx.error();
      Result<double> ty = table.Number(r, *cols->ty);
      if (!ty) return ty.error();
      Result<double> tz = table.Number(r, *cols->tz);
      if (!tz) return tz.error();
      s.translation.emplace_back(*tx / 1000.0, -*ty / 1000.0, -*tz / 1000.0);
    }
  }

  HeadTrack track = BuildTrack(s, fps);
  track.start_time_s = stamps.empty() ? 0.0 : stamps.front();
  track.info.source_file = source;
  track.info.format = "openface-csv";
  track.info.reference = "camera";
  track.info.head = "pose_Rx/pose_Ry/pose_Rz";
  if (other_face_rows) {
    track.info.notes.push_back("face_id " + std::to_string(face) + " imported; " +
                               std::to_string(other_face_rows) + " rows of other faces ignored");
  }
  if (rejected) {
    track.info.notes.push_back(std::to_string(rejected) +
                               " frames failed (success 0 or confidence below " +
                               FormatDouble(options.min_confidence, 4) + ")");
  }
  std::string gaps = GapNote(track);
  if (!gaps.empty()) track.info.notes.push_back(gaps);
  return track;
}

}  // namespace

Result<HeadTrack> ParseOpenFaceCsv(std::string_view text, const std::string& source,
                                   const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, source));
  Result<CsvTable> table = ParseCsv(text, source);
  if (!table) return table.error();
  return OpenFaceFromTable(*table, options);
}

// ---------------------------------------------------------------------------------------------
// File entry points (import.h).

namespace {

using FromTable = Result<HeadTrack> (*)(const CsvTable&, const ImportOptions&);

// The options checked, then the file read as a CSV table.
Result<CsvTable> ReadTable(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  return ParseCsv(*text, path);
}

Result<HeadTrack> ImportFaceCsv(const std::string& path, const ImportOptions& options,
                                FromTable from_table) {
  Result<CsvTable> table = ReadTable(path, options);
  if (!table) return table.error();
  return from_table(*table, options);
}

// The table's columns (head candidates among `head_columns`), and the import's frames, rate,
// notes and gaps, or why it fails.
Result<InspectReport> InspectFaceCsv(const std::string& path, const ImportOptions& options,
                                     const char* format,
                                     std::initializer_list<const char*> head_columns,
                                     FromTable from_table) {
  Result<CsvTable> table = ReadTable(path, options);
  if (!table) return table.error();
  InspectReport report;
  report.format = format;
  report.items = table->header;
  for (const char* name : head_columns) {
    if (table->Column(name)) report.head_items.emplace_back(name);
  }
  report.frames = static_cast<int64_t>(table->rows.size());
  Result<HeadTrack> track = from_table(*table, options);
  if (track) {
    report.frames = track->size();
    report.fps = track->fps;
    report.notes = track->info.notes;
    for (const Gap& g : track->Gaps()) report.gap_frames += g.frame_count;
  } else {
    report.notes.push_back(track.error().ToString());
  }
  return report;
}

}  // namespace

Result<HeadTrack> ImportArkitCsv(const std::string& path, const ImportOptions& options) {
  return ImportFaceCsv(path, options, &ArkitFromTable);
}

Result<HeadTrack> ImportOpenFaceCsv(const std::string& path, const ImportOptions& options) {
  return ImportFaceCsv(path, options, &OpenFaceFromTable);
}

Result<InspectReport> InspectArkitCsv(const std::string& path, const ImportOptions& options) {
  return InspectFaceCsv(path, options, "arkit-csv", {"HeadYaw", "HeadPitch", "HeadRoll"},
                        &ArkitFromTable);
}

Result<InspectReport> InspectOpenFaceCsv(const std::string& path, const ImportOptions& options) {
  return InspectFaceCsv(path, options, "openface-csv",
                        {"pose_Rx", "pose_Ry", "pose_Rz", "pose_Tx", "pose_Ty", "pose_Tz"},
                        &OpenFaceFromTable);
}

}  // namespace headmotion::motion
