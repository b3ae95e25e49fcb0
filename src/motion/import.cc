// The importer table: format names, detection from content, and dispatch.
#include "headmotion/motion/import.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/video/video.h"
#include "headmotion/motion/rotation.h"

namespace headmotion::motion {
namespace {

namespace fs = std::filesystem;

constexpr MotionFormat kConcreteFormats[] = {
    MotionFormat::kBvh,          MotionFormat::kC3d,        MotionFormat::kSmplxNpz,
    MotionFormat::k3dmmMat,      MotionFormat::kArkitCsv,   MotionFormat::kOpenFaceCsv,
    MotionFormat::kHeadTrackCsv, MotionFormat::kMotionJson, MotionFormat::kGltf,
    MotionFormat::kVideo,
};

// A readable regular file, or a located reason why not.
Status CheckInputFile(const std::string& path) {
  std::error_code ec;
  fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    return MakeError(ErrorCode::kNotFound, path, "", "no such file");
  }
  if (fs::is_directory(status)) {
    return MakeError(ErrorCode::kInvalidArgument, path, "", "is a directory, not a motion file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return MakeError(ErrorCode::kIo, path, "", std::string("cannot read: ") + std::strerror(errno));
  }
  return Status::Ok();
}

Result<std::string> ReadPrefix(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return MakeError(ErrorCode::kIo, path, "", std::string("cannot read: ") + std::strerror(errno));
  }
  std::string bytes(max_bytes, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(max_bytes));
  if (in.bad()) return MakeError(ErrorCode::kIo, path, "", "read failed");
  bytes.resize(static_cast<size_t>(in.gcount()));
  return bytes;
}

std::string_view SkipBomAndSpace(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t' || text.front() == '\r' ||
                           text.front() == '\n')) {
    text.remove_prefix(1);
  }
  return text;
}

// True when `text` holds the key-value pair "format": "headmotion-motion" (any blanks).
bool NamesMotionJsonFormat(std::string_view text) {
  for (size_t at = text.find("\"format\""); at != std::string_view::npos;
       at = text.find("\"format\"", at + 1)) {
    std::string_view rest = text.substr(at + 8);
    rest = SkipBomAndSpace(rest);
    if (rest.empty() || rest.front() != ':') continue;
    rest = SkipBomAndSpace(rest.substr(1));
    if (rest.substr(0, 19) == "\"headmotion-motion\"") return true;
  }
  return false;
}

Error OptionError(const std::string& path, const char* option, const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, path, std::string("option ") + option, message);
}

}  // namespace

Status ValidateImportOptions(const ImportOptions& options, const std::string& path) {
  if (options.fps) {
    HM_RETURN_IF_ERROR(
        CheckFrameRate(*options.fps, ErrorCode::kInvalidArgument, path, "option fps"));
  }
  if (options.frame_time_s) {
    if (std::string why = FrameTimeProblem(*options.frame_time_s); !why.empty()) {
      return OptionError(path, "frame_time", why);
    }
  }
  if (options.fps && options.frame_time_s) {
    const double from_time = 1.0 / *options.frame_time_s;
    if (std::abs(*options.fps - from_time) > 1e-6 * from_time) {
      return OptionError(path, "fps",
                         "frame time " + FormatDouble(*options.frame_time_s) +
                             " s and frame rate " + FormatDouble(*options.fps) +
                             " fps disagree: give one of them");
    }
  }
  if (!(options.min_confidence >= 0.0 && options.min_confidence <= 1.0)) {
    return OptionError(path, "min_confidence",
                       "must lie within [0, 1], found " + FormatDouble(options.min_confidence));
  }
  if (options.angle_columns_begin < 0) {
    return OptionError(
        path, "angle_columns",
        "must start at column 0 or later, found " + std::to_string(options.angle_columns_begin));
  }
  if (options.translation_columns_begin < 0) {
    return OptionError(path, "translation_columns",
                       "must start at column 0 or later, found " +
                           std::to_string(options.translation_columns_begin));
  }
  return Status::Ok();
}

std::optional<double> RequestedFrameRate(const ImportOptions& options) {
  if (options.fps) return options.fps;
  if (options.frame_time_s) return 1.0 / *options.frame_time_s;
  return std::nullopt;
}

const char* MotionFormatName(MotionFormat format) {
  switch (format) {
    case MotionFormat::kAuto:
      return "auto";
    case MotionFormat::kBvh:
      return "bvh";
    case MotionFormat::kC3d:
      return "c3d";
    case MotionFormat::kSmplxNpz:
      return "smplx-npz";
    case MotionFormat::k3dmmMat:
      return "3dmm-mat";
    case MotionFormat::kArkitCsv:
      return "arkit-csv";
    case MotionFormat::kOpenFaceCsv:
      return "openface-csv";
    case MotionFormat::kHeadTrackCsv:
      return "head-track-csv";
    case MotionFormat::kMotionJson:
      return "motion-json";
    case MotionFormat::kGltf:
      return "gltf";
    case MotionFormat::kVideo:
      return "video";
  }
  return "unknown";
}

Result<MotionFormat> ParseMotionFormat(const std::string& name) {
  std::string lower = ToLower(Trim(name));
  if (lower == "auto") return MotionFormat::kAuto;
  std::string names = "auto";
  for (MotionFormat f : kConcreteFormats) {
    if (lower == MotionFormatName(f)) return f;
    names += std::string(", ") + MotionFormatName(f);
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "unknown motion format '" + name + "' (expected one of: " + names + ")");
}

Result<MotionFormat> DetectMotionFormat(const std::string& path) {
  HM_RETURN_IF_ERROR(CheckInputFile(path));
  // CSV headers can be several kilobytes (OpenFace writes ~700 columns).
  Result<std::string> prefix = ReadPrefix(path, 64 * 1024);
  if (!prefix) return prefix.error();
  const std::string& bytes = *prefix;
  if (bytes.empty()) return MakeError(ErrorCode::kFormat, path, "", "file is empty");
  std::string_view text = SkipBomAndSpace(bytes);
  if (ToLower(text.substr(0, 9)) == "hierarchy") return MotionFormat::kBvh;
  if (bytes.size() >= 4 && bytes.compare(0, 4, "PK\x03\x04", 4) == 0)
    return MotionFormat::kSmplxNpz;
  if (bytes.compare(0, 19, "MATLAB 5.0 MAT-file") == 0) return MotionFormat::k3dmmMat;
  std::string extension = ToLower(fs::path(path).extension().string());
  // C3D: byte 2 is the key 0x50; byte 1, the parameter block number, is small (usually 2),
  // which tells it apart from text whose second character is 'P'.
  if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[1]) == 0x50 &&
      (static_cast<unsigned char>(bytes[0]) < 0x20 || extension == ".c3d")) {
    return MotionFormat::kC3d;
  }
  std::string_view first_line = text.substr(0, text.find('\n'));
  if (first_line.find("HeadYaw") != std::string_view::npos) return MotionFormat::kArkitCsv;
  if (first_line.find("pose_Rx") != std::string_view::npos) return MotionFormat::kOpenFaceCsv;
  if (first_line.rfind("time_s,", 0) == 0 &&
      (first_line.find(",qw") != std::string_view::npos ||
       first_line.find(",yaw_deg") != std::string_view::npos)) {
    return MotionFormat::kHeadTrackCsv;
  }
  if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) return MotionFormat::kGltf;
  if (!text.empty() && text.front() == '{') {
    // Both are JSON objects: headmotion's names its format, glTF has an "asset".
    if (NamesMotionJsonFormat(text)) return MotionFormat::kMotionJson;
    if (text.find("\"asset\"") != std::string_view::npos || extension == ".gltf") {
      return MotionFormat::kGltf;
    }
    if (extension == ".json") return MotionFormat::kMotionJson;  // Its reader says what is wrong.
  }
  if (extension == ".bvh") return MotionFormat::kBvh;
  if (extension == ".c3d") return MotionFormat::kC3d;
  if (extension == ".npz") return MotionFormat::kSmplxNpz;
  if (extension == ".mat") return MotionFormat::k3dmmMat;
  if (extension == ".gltf" || extension == ".glb") return MotionFormat::kGltf;
  if (LooksLikeVideo(bytes, extension)) return MotionFormat::kVideo;
  if (extension == ".csv") {
    return MakeError(ErrorCode::kUnsupported, path, "line 1",
                     "CSV header has neither HeadYaw (ARKit), pose_Rx (OpenFace) nor "
                     "time_s,qw,... (head-track CSV) columns; give the format with --format");
  }
  return MakeError(ErrorCode::kUnsupported, path, "",
                   "cannot tell the motion format from the content or the extension; give it "
                   "with --format (bvh, c3d, smplx-npz, 3dmm-mat, arkit-csv, openface-csv, "
                   "head-track-csv, motion-json, gltf, video)");
}

namespace {

Result<MotionFormat> ResolveFormat(const std::string& path, MotionFormat format) {
  if (format == MotionFormat::kAuto) return DetectMotionFormat(path);
  HM_RETURN_IF_ERROR(CheckInputFile(path));
  return format;
}

Result<HeadTrack> Dispatch(MotionFormat format, const std::string& path,
                           const ImportOptions& options) {
  switch (format) {
    case MotionFormat::kBvh:
      return ImportBvh(path, options);
    case MotionFormat::kC3d:
      return ImportC3d(path, options);
    case MotionFormat::kSmplxNpz:
      return ImportSmplxNpz(path, options);
    case MotionFormat::k3dmmMat:
      return Import3dmmMat(path, options);
    case MotionFormat::kArkitCsv:
      return ImportArkitCsv(path, options);
    case MotionFormat::kOpenFaceCsv:
      return ImportOpenFaceCsv(path, options);
    case MotionFormat::kHeadTrackCsv:
      return ImportHeadTrackCsv(path, options);
    case MotionFormat::kMotionJson:
      return ImportMotionJson(path, options);
    case MotionFormat::kGltf:
      return ImportGltf(path, options);
    case MotionFormat::kVideo:
      return ImportVideo(path, options);
    case MotionFormat::kAuto:
      break;
  }
  return MakeError(ErrorCode::kInternal, path, "", "no importer for the resolved format");
}

}  // namespace

Result<HeadTrack> ImportHeadTrack(const std::string& path, const ImportOptions& options) {
  Result<MotionFormat> format = ResolveFormat(path, options.format);
  if (!format) return format.error();
  Result<HeadTrack> track = Dispatch(*format, path, options);
  if (!track) return track.error().InFile(path);
  if (track->info.source_file.empty()) track->info.source_file = path;
  if (track->info.format.empty()) track->info.format = MotionFormatName(*format);
  Status valid = Validate(*track);
  if (!valid) return valid.error().InFile(path);
  return track;
}

Result<InspectReport> InspectMotionFile(const std::string& path, const ImportOptions& options) {
  Result<MotionFormat> format = ResolveFormat(path, options.format);
  if (!format) return format.error();
  Result<InspectReport> report = [&]() -> Result<InspectReport> {
    switch (*format) {
      case MotionFormat::kBvh:
        return InspectBvh(path, options);
      case MotionFormat::kC3d:
        return InspectC3d(path, options);
      case MotionFormat::kSmplxNpz:
        return InspectSmplxNpz(path, options);
      case MotionFormat::k3dmmMat:
        return Inspect3dmmMat(path, options);
      case MotionFormat::kArkitCsv:
        return InspectArkitCsv(path, options);
      case MotionFormat::kOpenFaceCsv:
        return InspectOpenFaceCsv(path, options);
      case MotionFormat::kHeadTrackCsv:
        return InspectHeadTrackCsv(path, options);
      case MotionFormat::kMotionJson:
        return InspectMotionJson(path, options);
      case MotionFormat::kGltf:
        return InspectGltf(path, options);
      case MotionFormat::kVideo:
        return InspectVideo(path, options);
      case MotionFormat::kAuto:
        break;
    }
    return MakeError(ErrorCode::kInternal, path, "", "no inspector for the resolved format");
  }();
  if (!report) return report.error().InFile(path);
  if (report->format.empty()) report->format = MotionFormatName(*format);

  ImportOptions import_options = options;
  import_options.format = *format;
  if (*format == MotionFormat::kBvh && !options.frame_time_s && !options.fps) {
    // The angles do not depend on the timing: a doubtful header (already explained in the
    // notes) should not hide them.
    import_options.frame_time_s = report->fps > 0.0 ? 1.0 / report->fps : 1.0;
  }
  Result<HeadTrack> track = ImportHeadTrack(path, import_options);
  if (!track) {
    const std::string& why = track.error().message;
    bool said = false;  // The inspector may have met the same problem already.
    for (const std::string& note : report->notes)
      said = said || note.find(why) != std::string::npos;
    if (!said) report->notes.push_back("import with these options fails: " + why);
    return report;
  }
  // Import notes the inspector already stated (in its own words) are not repeated.
  auto stated = [&](const std::string& note) {
    for (const std::string& existing : report->notes) {
      if (existing == note) return true;
      size_t prefix = std::min<size_t>(24, note.size());
      if (existing.compare(0, prefix, note, 0, prefix) == 0) return true;
    }
    return false;
  };
  for (const std::string& note : track->info.notes) {
    if (!stated(note)) report->notes.push_back(note);
  }
  // Per-axis min, max and (population) standard deviation over the valid frames.
  struct Axis {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    double mean = 0.0, m2 = 0.0;  // Welford's running mean and sum of squared deviations.
  };
  Axis axes[3];
  int64_t count = 0;
  report->gap_frames = 0;
  for (int64_t i = 0; i < track->size(); ++i) {
    if (!track->is_valid(i)) {
      ++report->gap_frames;
      continue;
    }
    YawPitchRoll a = ToYawPitchRoll(track->rotations[i]);
    const double values[3] = {a.yaw, a.pitch, a.roll};
    ++count;
    for (int k = 0; k < 3; ++k) {
      Axis& axis = axes[k];
      axis.lo = std::min(axis.lo, values[k]);
      axis.hi = std::max(axis.hi, values[k]);
      double delta = values[k] - axis.mean;
      axis.mean += delta / static_cast<double>(count);
      axis.m2 += delta * (values[k] - axis.mean);
    }
  }
  if (count > 0) {
    auto sd = [count](const Axis& axis) { return std::sqrt(axis.m2 / static_cast<double>(count)); };
    report->min_angles = {axes[0].lo, axes[1].lo, axes[2].lo};
    report->max_angles = {axes[0].hi, axes[1].hi, axes[2].hi};
    report->std_angles = {sd(axes[0]), sd(axes[1]), sd(axes[2])};
    report->has_angles = true;
  }
  if (report->gap_frames > 0) {
    report->notes.push_back(std::to_string(report->gap_frames) + " frames without a head sample");
  }
  return report;
}

std::string InspectReportToJson(const InspectReport& report, const std::string& path) {
  nlohmann::json items = nlohmann::json::array();
  for (const std::string& item : report.items) {
    const bool head = std::find(report.head_items.begin(), report.head_items.end(), item) !=
                      report.head_items.end();
    items.push_back({{"name", item}, {"head", head}});
  }
  nlohmann::json doc = {{"file", path},
                        {"format", report.format},
                        {"frames", report.frames},
                        {"fps", nullptr},
                        {"duration_s", nullptr},
                        {"items", items},
                        {"head_candidates", report.head_items},
                        {"gap_frames", nullptr},
                        {"head_rotation_deg", nullptr},
                        {"notes", report.notes}};
  if (report.fps > 0.0) {
    doc["fps"] = report.fps;
    doc["duration_s"] = static_cast<double>(report.frames) / report.fps;
  }
  if (report.has_angles) {
    auto axis = [](double lo, double hi, double sd) {
      return nlohmann::json{{"min", lo * kDegreesPerRadian},
                            {"max", hi * kDegreesPerRadian},
                            {"std", sd * kDegreesPerRadian}};
    };
    doc["gap_frames"] = report.gap_frames;
    doc["head_rotation_deg"] = {
        {"yaw", axis(report.min_angles.yaw, report.max_angles.yaw, report.std_angles.yaw)},
        {"pitch", axis(report.min_angles.pitch, report.max_angles.pitch, report.std_angles.pitch)},
        {"roll", axis(report.min_angles.roll, report.max_angles.roll, report.std_angles.roll)}};
  }
  // Names from a file may hold any bytes: invalid UTF-8 is replaced, never a thrown error.
  return doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace headmotion::motion
