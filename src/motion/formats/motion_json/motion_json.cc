// The motion JSON writer (hand-formatted: one frame per line) and its reader (nlohmann-json).
#include "headmotion/motion/formats/motion_json/motion_json.h"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/json_text.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/frame_rate.h"
#include "headmotion/motion/rotation.h"
#include "motion/export_internal.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

using Json = nlohmann::json;

constexpr const char* kAxes = "right-handed, +Y up, face +Z, +X the subject's left";

void AppendJsonNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";  // JSON has no NaN; only frames without a sample hold one.
    return;
  }
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ptr);
}

// A JSON string literal; bytes that are not UTF-8 (file names can hold any) become U+FFFD.
std::string Quoted(const std::string& text) {
  return Json(text).dump(-1, ' ', false, Json::error_handler_t::replace);
}

template <typename Row>
void AppendRows(std::string& out, const char* key, int64_t n, Row row) {
  out += ",\n  \"";
  out += key;
  out += "\": [";
  for (int64_t i = 0; i < n; ++i) {
    out += i ? ",\n    " : "\n    ";
    row(i);
  }
  out += "\n  ]";
}

void AppendArray(std::string& out, std::initializer_list<double> values) {
  out += '[';
  bool first = true;
  for (double v : values) {
    if (!first) out += ", ";
    first = false;
    AppendJsonNumber(out, v);
  }
  out += ']';
}

}  // namespace

Result<std::string> FormatMotionJson(const HeadTrack& track, const ExportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateExportOptions(options));
  HM_RETURN_IF_ERROR(internal::CheckExportable(track, "motion JSON", false));
  const bool translation = options.translation && track.has_translation();
  const int64_t n = track.size();
  std::string out = "{\n  \"format\": \"" + std::string(kMotionJsonFormat) + "\",\n";
  out += "  \"version\": " + std::to_string(kMotionJsonVersion) + ",\n";
  out += "  \"name\": " + Quoted(options.animation_name) + ",\n";
  out += "  \"joint\": " + Quoted(options.joint_name) + ",\n";
  out += "  \"parent\": " + Quoted(options.parent_name) + ",\n";
  out += "  \"axes\": \"" + std::string(kAxes) + "\",\n";
  out += "  \"fps\": ";
  AppendJsonNumber(out, track.fps);
  out += ",\n  \"start_time_s\": ";
  AppendJsonNumber(out, track.start_time_s);
  out += ",\n  \"frames\": " + std::to_string(n) + ",\n  \"duration_s\": ";
  AppendJsonNumber(out, track.duration_s());
  out += ",\n  \"rotation_order\": \"" + std::string(RotationOrderName(options.rotation_order)) +
         "\",\n  \"source\": {\"file\": " + Quoted(track.info.source_file) +
         ", \"format\": " + Quoted(track.info.format) +
         ", \"reference\": " + Quoted(track.info.reference) +
         ", \"head\": " + Quoted(track.info.head) + "}";
  out.reserve(out.size() + static_cast<size_t>(n) * 160);
  AppendRows(out, "quaternions_wxyz", n, [&](int64_t i) {
    const Eigen::Quaterniond& q = track.rotations[i];
    AppendArray(out, {q.w(), q.x(), q.y(), q.z()});
  });
  AppendRows(out, "euler_deg", n, [&](int64_t i) {
    const Eigen::Quaterniond& q = track.rotations[i];
    Eigen::Vector3d a(NAN, NAN, NAN);
    if (q.coeffs().allFinite() && q.norm() > 0.0) {
      a = ToEulerAngles(q, options.rotation_order) * kDegreesPerRadian;
    }
    AppendArray(out, {a[0], a[1], a[2]});
  });
  if (translation) {
    AppendRows(out, "translations_m", n, [&](int64_t i) {
      const Eigen::Vector3d& t = track.translations_m[i];
      AppendArray(out, {t.x(), t.y(), t.z()});
    });
  }
  if (!track.valid.empty()) {
    out += ",\n  \"valid\": [";
    for (int64_t i = 0; i < n; ++i) out += (i ? ", " : "") + std::to_string(track.valid[i] ? 1 : 0);
    out += ']';
  }
  if (!track.residual_mm.empty()) {
    out += ",\n  \"residual_mm\": [";
    for (int64_t i = 0; i < n; ++i) {
      if (i) out += ", ";
      AppendJsonNumber(out, static_cast<double>(track.residual_mm[i]));
    }
    out += ']';
  }
  out += "\n}\n";
  return out;
}

namespace {

class Reader {
 public:
  Reader(const std::string& file_name) : file_(file_name) {}

  Error Fail(const std::string& field, const std::string& message,
             ErrorCode code = ErrorCode::kFormat) const {
    return MakeError(code, file_, field.empty() ? "top level" : "field " + field, message);
  }

  // A finite number, or nullopt for null when `allow_null`.
  Result<std::optional<double>> Number(const Json& value, const std::string& field,
                                       bool allow_null) const {
    if (value.is_null() && allow_null) return std::optional<double>();
    if (!value.is_number()) return Fail(field, "expected a number, found " + TypeName(value));
    double v = value.get<double>();
    if (!std::isfinite(v)) return Fail(field, "number is not finite");
    return std::optional<double>(v);
  }

  // An array of `n` rows of `width` numbers each (null entries allowed, returned as NaN).
  Result<std::vector<std::array<double, 4>>> Rows(const Json& root, const char* key, int64_t n,
                                                  size_t width) const {
    const Json& rows = root.at(key);
    if (!rows.is_array()) return Fail(key, "expected an array of frames, found " + TypeName(rows));
    if (static_cast<int64_t>(rows.size()) != n) {
      return Fail(key, "holds " + std::to_string(rows.size()) + " frames, \"frames\" says " +
                           std::to_string(n));
    }
    std::vector<std::array<double, 4>> out(static_cast<size_t>(n));
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::string at = std::string(key) + "[" + std::to_string(i) + "]";
      const Json& row = rows[i];
      if (!row.is_array() || row.size() != width) {
        return Fail(at, "expected an array of " + std::to_string(width) + " numbers");
      }
      for (size_t k = 0; k < width; ++k) {
        Result<std::optional<double>> v =
            Number(row[k], at + "[" + std::to_string(k) + "]", /*allow_null=*/true);
        if (!v) return v.error();
        out[i][k] = v->value_or(NAN);
      }
    }
    return out;
  }

  static std::string TypeName(const Json& value) { return value.type_name(); }

 private:
  std::string file_;
};

Result<HeadTrack> ParseDocument(const Json& root, const Reader& r,
                                const MotionJsonReadOptions& options) {
  if (!root.is_object())
    return r.Fail("", "a motion JSON file is one object, found " + Reader::TypeName(root));
  auto has = [&](const char* key) { return root.contains(key); };
  if (!has("format") || !root["format"].is_string()) {
    return r.Fail("format", std::string("missing: a motion JSON file states \"format\": \"") +
                                kMotionJsonFormat + "\"");
  }
  const std::string format = root["format"].get<std::string>();
  if (format != kMotionJsonFormat) {
    return r.Fail("format",
                  "is " + internal::QuoteToken(format) + ", not '" + kMotionJsonFormat + "'");
  }
  if (!has("version") || !root["version"].is_number_integer()) {
    return r.Fail("version", "missing or not an integer");
  }
  const auto version = root["version"].get<int64_t>();
  if (version > kMotionJsonVersion) {
    return r.Fail("version",
                  "version " + std::to_string(version) + " is newer than this reader (version " +
                      std::to_string(kMotionJsonVersion) + ")",
                  ErrorCode::kUnsupported);
  }
  if (version < 1) return r.Fail("version", "must be 1 or more");

  HeadTrack track;
  if (!has("fps")) return r.Fail("fps", "missing");
  Result<std::optional<double>> fps = r.Number(root["fps"], "fps", false);
  if (!fps) return fps.error();
  track.fps = **fps;
  if (std::string why = FrameRateProblem(track.fps); !why.empty()) return r.Fail("fps", why);
  if (has("start_time_s")) {
    Result<std::optional<double>> start = r.Number(root["start_time_s"], "start_time_s", false);
    if (!start) return start.error();
    track.start_time_s = **start;
  }
  if (!has("frames") || !root["frames"].is_number_integer()) {
    return r.Fail("frames", "missing or not an integer");
  }
  const auto n = root["frames"].get<int64_t>();
  if (n < 1) return r.Fail("frames", "must be 1 or more");
  if (has("duration_s")) {
    Result<std::optional<double>> duration = r.Number(root["duration_s"], "duration_s", false);
    if (!duration) return duration.error();
    const double expected = static_cast<double>(n) / track.fps;
    if (std::abs(**duration - expected) > 1e-6 * expected + 1e-9) {
      return r.Fail("duration_s", FormatDouble(**duration) + " s disagrees with frames / fps = " +
                                      FormatDouble(expected) + " s");
    }
  }
  if (options.fps) {
    HM_RETURN_IF_ERROR(CheckFrameRate(*options.fps, ErrorCode::kInvalidArgument, "", "option fps"));
    track.fps = *options.fps;
  }

  // Validity first: it decides where missing values are allowed.
  if (has("valid")) {
    const Json& valid = root["valid"];
    if (!valid.is_array() || static_cast<int64_t>(valid.size()) != n) {
      return r.Fail("valid", "expected an array of " + std::to_string(n) + " flags (0 or 1)");
    }
    track.valid.resize(static_cast<size_t>(n));
    for (size_t i = 0; i < valid.size(); ++i) {
      const Json& v = valid[i];
      if (v.is_boolean()) {
        track.valid[i] = v.get<bool>() ? 1 : 0;
      } else if (v.is_number_integer() && (v.get<int64_t>() == 0 || v.get<int64_t>() == 1)) {
        track.valid[i] = static_cast<uint8_t>(v.get<int64_t>());
      } else {
        return r.Fail("valid[" + std::to_string(i) + "]", "must be 0 or 1");
      }
    }
  }
  auto check_present = [&](const std::vector<std::array<double, 4>>& rows, const char* key,
                           size_t width) -> Status {
    for (size_t i = 0; i < rows.size(); ++i) {
      if (!track.is_valid(static_cast<int64_t>(i))) continue;
      for (size_t k = 0; k < width; ++k) {
        if (std::isnan(rows[i][k])) {
          return r.Fail(std::string(key) + "[" + std::to_string(i) + "][" + std::to_string(k) + "]",
                        "null in a frame with a sample");
        }
      }
    }
    return Status::Ok();
  };

  track.rotations.reserve(static_cast<size_t>(n));
  if (has("quaternions_wxyz")) {
    Result<std::vector<std::array<double, 4>>> rows = r.Rows(root, "quaternions_wxyz", n, 4);
    if (!rows) return rows.error();
    HM_RETURN_IF_ERROR(check_present(*rows, "quaternions_wxyz", 4));
    for (size_t i = 0; i < rows->size(); ++i) {
      const std::array<double, 4>& v = (*rows)[i];
      Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
      if (!q.coeffs().allFinite()) {
        q = Eigen::Quaterniond::Identity();  // Only frames without a sample get here.
      } else if (double norm = q.norm(); std::abs(norm - 1.0) > 1e-12) {
        if (track.is_valid(static_cast<int64_t>(i)) && std::abs(norm - 1.0) > 1e-3) {
          return r.Fail("quaternions_wxyz[" + std::to_string(i) + "]",
                        "quaternion is not of unit length (norm " + FormatDouble(norm) + ")");
        }
        q = norm > 0.0 ? Eigen::Quaterniond(q.coeffs() / norm) : Eigen::Quaterniond::Identity();
      }
      track.rotations.push_back(q);
    }
  } else if (has("euler_deg")) {
    if (!has("rotation_order") || !root["rotation_order"].is_string()) {
      return r.Fail("rotation_order", "missing: needed to read \"euler_deg\"");
    }
    Result<RotationOrder> order = ParseRotationOrder(root["rotation_order"].get<std::string>());
    if (!order) return r.Fail("rotation_order", order.error().message);
    Result<std::vector<std::array<double, 4>>> rows = r.Rows(root, "euler_deg", n, 3);
    if (!rows) return rows.error();
    HM_RETURN_IF_ERROR(check_present(*rows, "euler_deg", 3));
    for (const std::array<double, 4>& v : *rows) {
      Eigen::Vector3d a(v[0], v[1], v[2]);
      track.rotations.push_back(a.allFinite() ? FromEulerAngles(a / kDegreesPerRadian, *order)
                                              : Eigen::Quaterniond::Identity());
    }
  } else {
    return r.Fail("quaternions_wxyz",
                  "missing: the file holds neither quaternions_wxyz nor "
                  "euler_deg");
  }
  if (has("translations_m")) {
    Result<std::vector<std::array<double, 4>>> rows = r.Rows(root, "translations_m", n, 3);
    if (!rows) return rows.error();
    HM_RETURN_IF_ERROR(check_present(*rows, "translations_m", 3));
    for (const std::array<double, 4>& v : *rows) {
      Eigen::Vector3d t(v[0], v[1], v[2]);
      track.translations_m.push_back(t.allFinite() ? t : Eigen::Vector3d::Zero());
    }
  }
  if (has("residual_mm")) {
    const Json& residual = root["residual_mm"];
    if (!residual.is_array() || static_cast<int64_t>(residual.size()) != n) {
      return r.Fail("residual_mm", "expected an array of " + std::to_string(n) + " numbers");
    }
    for (size_t i = 0; i < residual.size(); ++i) {
      Result<std::optional<double>> v =
          r.Number(residual[i], "residual_mm[" + std::to_string(i) + "]", true);
      if (!v) return v.error();
      track.residual_mm.push_back(static_cast<float>(v->value_or(0.0)));
    }
  }
  if (has("joint") && root["joint"].is_string()) track.info.head = root["joint"].get<std::string>();
  if (has("parent") && root["parent"].is_string()) {
    track.info.reference = root["parent"].get<std::string>();
  }
  track.info.format = "motion-json";
  return track;
}

}  // namespace

Result<HeadTrack> ParseMotionJson(std::string_view text, const std::string& file_name,
                                  const MotionJsonReadOptions& options) {
  Reader reader(file_name);
  // A hand-edited file with a key twice is ambiguous: nlohmann alone would keep the last.
  headmotion::internal::JsonParseOptions json_options;
  json_options.refuse_duplicate_keys = true;
  Result<Json> parsed = headmotion::internal::ParseJson(text, file_name, json_options);
  if (!parsed) {
    // A repeated key is reported without a place; every motion JSON error names one.
    Error error = parsed.error();
    if (error.location.empty()) error.location = "JSON text";
    return error;
  }
  const Json& root = *parsed;
  try {
    Result<HeadTrack> track = ParseDocument(root, reader, options);
    if (!track) return track.error();
    track->info.source_file = file_name;
    Status valid = Validate(*track);
    if (!valid) return valid.error().InFile(file_name);
    return track;
  } catch (const std::exception& e) {
    // Every access above is type-checked first; this only guards against a missed case.
    return MakeError(ErrorCode::kInternal, file_name, "JSON document",
                     std::string("JSON: ") + e.what());
  }
}

Result<HeadTrack> ReadMotionJson(const std::string& path, const MotionJsonReadOptions& options) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  return ParseMotionJson(*text, path, options);
}

}  // namespace headmotion::motion
