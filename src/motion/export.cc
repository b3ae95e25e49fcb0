// Output formats: names, option checks and the dispatch by extension.
#include "headmotion/motion/export.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/face_csv/face_csv.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/formats/motion_json/motion_json.h"
#include "headmotion/motion/frame_rate.h"

namespace headmotion::motion {
namespace {

constexpr OutputFormat kOutputFormats[] = {OutputFormat::kCsv, OutputFormat::kBvh,
                                           OutputFormat::kJson, OutputFormat::kGltf,
                                           OutputFormat::kGlb};
std::string SupportedExtensions() {
  std::string out;
  for (OutputFormat f : kOutputFormats)
    out += std::string(out.empty() ? "." : ", .") + OutputFormatName(f);
  return out;
}

// Well-formed UTF-8 as JSON writers demand it (no overlong forms, surrogates or code points
// past U+10FFFF): names are checked up front rather than failing inside the writer.
bool IsUtf8(std::string_view text) {
  size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    size_t extra = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // Range of the first continuation byte.
    if (c < 0x80) {
      extra = 0;
    } else if (c >= 0xC2 && c <= 0xDF) {
      extra = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      extra = 2;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      extra = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return false;
    }
    if (text.size() - i <= extra) return false;
    for (size_t k = 1; k <= extra; ++k) {
      const auto d = static_cast<unsigned char>(text[i + k]);
      if (k == 1 ? (d < lo || d > hi) : (d & 0xC0) != 0x80) return false;
    }
    i += extra + 1;
  }
  return true;
}

Status CheckName(const std::string& name, const char* field) {
  auto bad = [&](const std::string& why) {
    return MakeError(ErrorCode::kInvalidArgument, "", std::string("option ") + field,
                     "name '" + name.substr(0, 40) + "' " + why);
  };
  if (name.empty()) return bad("is empty");
  if (name.size() > 256) return bad("is longer than 256 bytes");
  for (char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) return bad("holds a control character");
  }
  if (name.find_first_of("{}") != std::string::npos) return bad("holds a brace");
  if (name.front() == ' ' || name.back() == ' ') return bad("starts or ends with a blank");
  if (!IsUtf8(name)) return bad("is not valid UTF-8");
  return Status::Ok();
}

}  // namespace

const char* OutputFormatName(OutputFormat format) {
  switch (format) {
    case OutputFormat::kCsv:
      return "csv";
    case OutputFormat::kBvh:
      return "bvh";
    case OutputFormat::kJson:
      return "json";
    case OutputFormat::kGltf:
      return "gltf";
    case OutputFormat::kGlb:
      return "glb";
    case OutputFormat::kLiveLinkCsv:
      return "livelink-csv";
  }
  return "unknown";
}

Result<OutputFormat> OutputFormatFromPath(const std::string& path) {
  if (path == "-") {
    return MakeError(ErrorCode::kInvalidArgument, path, "",
                     "standard output has no extension to choose the format by (supported: " +
                         SupportedExtensions() + ")");
  }
  const std::string extension = ToLower(std::filesystem::path(path).extension().string());
  for (OutputFormat f : kOutputFormats) {
    if (extension == std::string(".") + OutputFormatName(f)) return f;
  }
  return MakeError(ErrorCode::kInvalidArgument, path, "",
                   (extension.empty() ? std::string("output has no extension")
                                      : "unsupported output extension '" + extension + "'") +
                       " (supported: " + SupportedExtensions() + ")");
}

bool IsTextFormat(OutputFormat format) { return format != OutputFormat::kGlb; }

Result<OutputFormat> ParseOutputFormat(const std::string& name) {
  const std::string lower = ToLower(name);
  std::string names;
  for (OutputFormat f : {OutputFormat::kCsv, OutputFormat::kBvh, OutputFormat::kJson,
                         OutputFormat::kGltf, OutputFormat::kGlb, OutputFormat::kLiveLinkCsv}) {
    if (lower == OutputFormatName(f)) return f;
    names += std::string(names.empty() ? "" : ", ") + OutputFormatName(f);
  }
  return MakeError(ErrorCode::kInvalidArgument, "", "",
                   "unknown output format '" + name + "' (formats: " + names + ")");
}

Result<RetargetSetup> CheckRigOutput(const ExportOptions& options, OutputFormat format) {
  const Rig& rig = *options.target_rig;
  const bool gltf = format == OutputFormat::kGltf || format == OutputFormat::kGlb;
  if (rig.format == RigFormat::kBvh ? format != OutputFormat::kBvh : !gltf) {
    return MakeError(
        ErrorCode::kInvalidArgument, rig.file_name, "",
        std::string("motion on a ") +
            (rig.format == RigFormat::kBvh ? "BVH target rig is written as .bvh"
                                           : "glTF target rig is written as .gltf or .glb") +
            ", not ." + OutputFormatName(format));
  }
  return ResolveRetarget(rig, options.retarget);
}

Status ValidateExportOptions(const ExportOptions& options) {
  HM_RETURN_IF_ERROR(CheckName(options.joint_name, "joint_name"));
  HM_RETURN_IF_ERROR(CheckName(options.parent_name, "parent_name"));
  HM_RETURN_IF_ERROR(CheckName(options.animation_name, "animation_name"));
  HM_RETURN_IF_ERROR(ValidateRetargetOptions(options.retarget));
  if (ToLower(options.joint_name) == ToLower(options.parent_name)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "option parent_name",
                     "the head joint and its parent need different names");
  }
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v) && v < 1e6; };
  if (!positive(options.neck_offset_m)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "option neck_offset_m",
                     "neck offset must be a positive length in metres");
  }
  if (!positive(options.head_length_m)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "option head_length_m",
                     "head length must be a positive length in metres");
  }
  if (!positive(options.bvh_metres_per_unit)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "option bvh_metres_per_unit",
                     "BVH unit must be a positive size in metres (0.01 for centimetres)");
  }
  if (options.bvh_decimals < 1 || options.bvh_decimals > 17) {
    return MakeError(ErrorCode::kInvalidArgument, "", "option bvh_decimals",
                     "BVH decimals must be within 1..17");
  }
  return Status::Ok();
}

Result<std::string> FormatHeadTrack(const HeadTrack& track, OutputFormat format,
                                    const ExportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateExportOptions(options));
  // What is written must read back: the readers refuse implausible rates (frame_rate.h).
  HM_RETURN_IF_ERROR(CheckFrameRate(track.fps, ErrorCode::kInvalidArgument, "", "fps"));
  if (options.target_rig) {
    Result<RetargetSetup> setup = CheckRigOutput(options, format);
    if (!setup) return setup.error();
    if (format == OutputFormat::kBvh) {
      Result<BvhFile> bvh = RigMotionToBvh(track, *options.target_rig, *setup, options);
      if (!bvh) return bvh.error();
      BvhWriteOptions write;
      write.decimals = options.bvh_decimals;
      return FormatBvh(*bvh, write);
    }
    return FormatGltfRigMotion(track, *options.target_rig, *setup, options,
                               format == OutputFormat::kGlb);
  }
  switch (format) {
    case OutputFormat::kCsv: {
      if (options.translation || !track.has_translation()) return FormatHeadTrackCsv(track);
      HeadTrack rotation_only = track;
      rotation_only.translations_m.clear();
      return FormatHeadTrackCsv(rotation_only);
    }
    case OutputFormat::kBvh: {
      Result<BvhFile> bvh = HeadTrackToBvh(track, options);
      if (!bvh) return bvh.error();
      BvhWriteOptions write;
      write.decimals = options.bvh_decimals;
      return FormatBvh(*bvh, write);
    }
    case OutputFormat::kJson:
      return FormatMotionJson(track, options);
    case OutputFormat::kGltf:
      return FormatGltf(track, options, /*binary=*/false);
    case OutputFormat::kGlb:
      return FormatGltf(track, options, /*binary=*/true);
    case OutputFormat::kLiveLinkCsv:
      return FormatLiveLinkCsv(track);
  }
  return MakeError(ErrorCode::kInternal, "no writer for the output format");
}

Status WriteHeadTrack(const HeadTrack& track, const std::string& path, OutputFormat format,
                      const ExportOptions& options) {
  if (path == "-" && !IsTextFormat(format)) {
    return MakeError(ErrorCode::kInvalidArgument, path, "",
                     std::string("the binary .") + OutputFormatName(format) +
                         " format is not written to standard output; give a file name");
  }
  Result<std::string> bytes = FormatHeadTrack(track, format, options);
  if (!bytes) {
    Error error = bytes.error();
    error.file = path;  // The output is what failed, whatever the source was called.
    return error;
  }
  return WriteFileAtomic(path, *bytes, /*binary=*/!IsTextFormat(format));
}

Status WriteHeadTrack(const HeadTrack& track, const std::string& path,
                      const ExportOptions& options) {
  if (path == "-") return WriteHeadTrack(track, path, OutputFormat::kCsv, options);
  Result<OutputFormat> format = OutputFormatFromPath(path);
  if (!format) return format.error();
  return WriteHeadTrack(track, path, *format, options);
}

}  // namespace headmotion::motion
