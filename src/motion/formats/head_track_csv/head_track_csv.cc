#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/frame_rate.h"
#include "headmotion/motion/rotation.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

void AppendCsvNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "nan";
    return;
  }
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ptr);
}

std::string LineAt(int64_t line, const std::string& column) {
  return "line " + std::to_string(line) + ", column " + column;
}

}  // namespace

Result<std::string> FormatHeadTrackCsv(const HeadTrack& track) {
  HM_RETURN_IF_ERROR(Validate(track));
  const bool has_t = track.has_translation(), has_r = !track.residual_mm.empty(),
             has_v = !track.valid.empty();
  std::string out = "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg";
  if (has_t) out += ",tx_m,ty_m,tz_m";
  if (has_r) out += ",residual_mm";
  if (has_v) out += ",valid";
  out += '\n';
  out.reserve(out.size() + static_cast<size_t>(track.size()) * 200);
  for (int64_t i = 0; i < track.size(); ++i) {
    const Eigen::Quaterniond& q = track.rotations[i];
    AppendCsvNumber(out, track.time_s(i));
    for (double v : {q.w(), q.x(), q.y(), q.z()}) {
      out += ',';
      AppendCsvNumber(out, v);
    }
    YawPitchRoll a{NAN, NAN, NAN};
    if (q.coeffs().allFinite() && q.norm() > 0.0) a = ToYawPitchRoll(q);
    for (double v : {a.yaw, a.pitch, a.roll}) {
      out += ',';
      AppendCsvNumber(out, v * kDegreesPerRadian);
    }
    if (has_t) {
      for (int k = 0; k < 3; ++k) {
        out += ',';
        AppendCsvNumber(out, track.translations_m[i][k]);
      }
    }
    if (has_r) {
      out += ',';
      AppendCsvNumber(out, static_cast<double>(track.residual_mm[i]));
    }
    if (has_v) out += track.valid[i] ? ",1" : ",0";
    out += '\n';
  }
  return out;
}

Status WriteHeadTrackCsv(const HeadTrack& track, const std::string& path) {
  Result<std::string> text = FormatHeadTrackCsv(track);
  if (!text) return text.error().InFile(path);
  return WriteFileAtomic(path, *text);
}

Result<HeadTrack> ParseHeadTrackCsv(std::string_view text, const std::string& file_name,
                                    const HeadTrackCsvReadOptions& options) {
  auto fail = [&](const std::string& location, const std::string& message) {
    return MakeError(ErrorCode::kFormat, file_name, location, message);
  };
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<std::string_view> lines = SplitLines(text);
  if (lines.empty() || Trim(lines[0]).empty()) {
    return fail("line 1", "no header row: expected time_s,qw,qx,qy,qz,...");
  }
  std::vector<std::string> names;
  for (std::string_view name : Split(Trim(lines[0]), ',')) names.emplace_back(Trim(name));
  auto find = [&](const char* name) -> int {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int time_col = find("time_s");
  const int q_cols[4] = {find("qw"), find("qx"), find("qy"), find("qz")};
  const int angle_cols[3] = {find("yaw_deg"), find("pitch_deg"), find("roll_deg")};
  const int t_cols[3] = {find("tx_m"), find("ty_m"), find("tz_m")};
  const int residual_col = find("residual_mm"), valid_col = find("valid");
  auto count_present = [](const int* cols, int n) {
    int present = 0;
    for (int i = 0; i < n; ++i) present += cols[i] >= 0;
    return present;
  };
  if (time_col < 0) return fail("line 1", "header has no time_s column");
  const int q_present = count_present(q_cols, 4), angles_present = count_present(angle_cols, 3),
            t_present = count_present(t_cols, 3);
  if (q_present != 4 && q_present != 0) {
    return fail("line 1", "header has only some of the quaternion columns qw,qx,qy,qz");
  }
  if (q_present == 0 && angles_present != 3) {
    return fail("line 1", "header needs the columns qw,qx,qy,qz or yaw_deg,pitch_deg,roll_deg");
  }
  if (t_present != 0 && t_present != 3) {
    return fail("line 1", "header has only some of the translation columns tx_m,ty_m,tz_m");
  }

  // The columns this reader takes values from; others may hold anything.
  std::vector<bool> used(names.size(), false);
  auto use = [&](int col) {
    if (col >= 0) used[col] = true;
  };
  use(time_col);
  use(residual_col);
  use(valid_col);
  for (int k = 0; k < 3; ++k) use(t_cols[k]);
  if (q_present == 4) {
    for (int k = 0; k < 4; ++k) use(q_cols[k]);
  } else {
    for (int k = 0; k < 3; ++k) use(angle_cols[k]);
  }

  HeadTrack track;
  track.info.source_file = file_name;
  track.info.format = "head-track-csv";
  std::vector<double> times;
  std::vector<int64_t> line_numbers;
  std::vector<double> row(names.size());
  for (size_t l = 1; l < lines.size(); ++l) {
    const auto line_number = static_cast<int64_t>(l) + 1;
    std::string_view line = Trim(lines[l]);
    if (line.empty()) continue;
    std::vector<std::string_view> fields = Split(line, ',');
    if (fields.size() != names.size()) {
      return fail("line " + std::to_string(line_number),
                  "row has " + std::to_string(fields.size()) + " fields, the header has " +
                      std::to_string(names.size()));
    }
    for (size_t c = 0; c < fields.size(); ++c) {
      row[c] = NAN;
      if (!used[c]) continue;
      std::string_view field = Trim(fields[c]);
      if (ToLower(field) == "nan") continue;
      std::optional<double> v = ParseDouble(field);
      if (!v) {
        return fail(LineAt(line_number, names[c]),
                    internal::QuoteToken(field) + " is not a number");
      }
      row[c] = *v;
    }
    bool valid = true;
    if (valid_col >= 0) {
      double v = row[valid_col];
      if (v != 0.0 && v != 1.0) return fail(LineAt(line_number, "valid"), "must be 0 or 1");
      valid = v == 1.0;
      track.valid.push_back(valid ? 1 : 0);
    }
    if (std::isnan(row[time_col])) {
      return fail(LineAt(line_number, "time_s"), "time is not a number");
    }
    // Frames without a sample may hold "nan"; valid frames need every value.
    for (size_t c = 0; c < names.size() && valid; ++c) {
      if (used[c] && std::isnan(row[c])) {
        return fail(LineAt(line_number, names[c]), "nan in a frame marked valid");
      }
    }
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    if (q_present == 4) {
      q = Eigen::Quaterniond(row[q_cols[0]], row[q_cols[1]], row[q_cols[2]], row[q_cols[3]]);
    } else {
      q = FromYawPitchRoll({row[angle_cols[0]] / kDegreesPerRadian,
                            row[angle_cols[1]] / kDegreesPerRadian,
                            row[angle_cols[2]] / kDegreesPerRadian});
    }
    if (!q.coeffs().allFinite()) {
      q = Eigen::Quaterniond::Identity();  // Only reachable for frames marked invalid.
    } else if (double norm = q.norm(); std::abs(norm - 1.0) > 1e-12) {
      if (valid && std::abs(norm - 1.0) > 1e-3) {
        return fail(LineAt(line_number, "qw"),
                    "quaternion is not of unit length (norm " + FormatDouble(norm) + ")");
      }
      if (norm > 0.0)
        q.coeffs() /= norm;
      else
        q = Eigen::Quaterniond::Identity();
    }
    track.rotations.push_back(q);
    if (t_present == 3) {
      Eigen::Vector3d t(row[t_cols[0]], row[t_cols[1]], row[t_cols[2]]);
      track.translations_m.push_back(t.allFinite() ? t : Eigen::Vector3d::Zero());
    }
    if (residual_col >= 0) {
      double r = row[residual_col];
      track.residual_mm.push_back(std::isfinite(r) ? static_cast<float>(r) : 0.0f);
    }
    times.push_back(row[time_col]);
    line_numbers.push_back(line_number);
  }
  if (times.empty()) return fail("line 2", "no frame rows after the header");

  if (options.fps) {
    HM_RETURN_IF_ERROR(CheckFrameRate(*options.fps, ErrorCode::kInvalidArgument, "", "option fps"));
    track.fps = *options.fps;
  } else {
    if (times.size() < 2) {
      return fail("line 2", "a single frame does not give the frame rate; state it (fps option)");
    }
    double span = times.back() - times.front();
    if (!(span > 0.0)) {
      return fail(LineAt(line_numbers.back(), "time_s"), "times do not increase");
    }
    track.fps = static_cast<double>(times.size() - 1) / span;
    if (std::string why = FrameRateProblem(track.fps); !why.empty()) {
      return fail(LineAt(line_numbers.back(), "time_s"), "the times give " + why);
    }
  }
  track.start_time_s = times.front();
  const double tolerance = 0.01 / track.fps + 1e-9;
  for (size_t i = 0; i < times.size(); ++i) {
    double expected = track.time_s(static_cast<int64_t>(i));
    if (std::abs(times[i] - expected) > tolerance) {
      return fail(LineAt(line_numbers[i], "time_s"),
                  "time " + FormatDouble(times[i]) + " s breaks the even spacing (expected " +
                      FormatDouble(expected) + " s at " + FormatDouble(track.fps) + " fps)");
    }
  }
  Status valid = Validate(track);
  if (!valid) return valid.error().InFile(file_name);
  return track;
}

Result<HeadTrack> ReadHeadTrackCsv(const std::string& path,
                                   const HeadTrackCsvReadOptions& options) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  return ParseHeadTrackCsv(*text, path, options);
}

}  // namespace headmotion::motion
