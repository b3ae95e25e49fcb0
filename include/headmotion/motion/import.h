// headmotion motion: importers from capture formats into a HeadTrack.
//
//   ImportOptions options;               // defaults: auto-detect, nearest spine reference
//   Result<HeadTrack> track = ImportHeadTrack("take.bvh", options);
//   Result<InspectReport> report = InspectMotionFile("take.c3d", options);
//
// Every importer maps its source into the canonical head frame of head_track.h and fails with
// a located Error (file, line/column or byte offset, field) on malformed input.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/frame_rate.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion {

// Capture formats, then the files headmotion writes itself (export.h), which read back too.
enum class MotionFormat {
  kAuto,
  kBvh,
  kC3d,
  kSmplxNpz,
  k3dmmMat,
  kArkitCsv,
  kOpenFaceCsv,
  kHeadTrackCsv,  // head_track_csv.h
  kMotionJson,    // motion_json.h
  kGltf,          // gltf.h: .gltf and .glb
  kVideo,         // formats/video/video.h: any video ffmpeg reads (mp4, mov, mkv, webm, ...)
};

// "auto", "bvh", "c3d", "smplx-npz", "3dmm-mat", "arkit-csv", "openface-csv",
// "head-track-csv", "motion-json", "gltf", "video".
const char* MotionFormatName(MotionFormat format);
Result<MotionFormat> ParseMotionFormat(const std::string& name);
// Detects the format from content (magic bytes, header row) and falls back on the extension.
Result<MotionFormat> DetectMotionFormat(const std::string& path);

struct ImportOptions {
  MotionFormat format = MotionFormat::kAuto;
  // Orientation relative to this joint ("world" for none). Empty: the nearest spine/chest
  // ancestor of the head joint (BVH, SMPL-X).
  std::string reference;
  // Head joint (BVH: default "Head" or the closest match; SMPL-X: "head").
  std::string head;
  // Head markers for C3D (default: auto-detected, e.g. Plug-in Gait LFHD RFHD LBHD RBHD).
  std::vector<std::string> markers;
  // Overrides the frame time stated in the file (BVH "Frame Time").
  std::optional<double> frame_time_s;
  // Frame rate for formats that do not state one (3DMM .mat) or to override it.
  std::optional<double> fps;
  // 3DMM .mat: variable name and column ranges [begin, end).
  std::string mat_variable = "coeff";
  int angle_columns_begin = 224;
  int translation_columns_begin = 254;
  // OpenFace CSV: frames with confidence below this (or success == 0) become gaps.
  double min_confidence = 0.8;
};

// Checks the options without reading any file: fps and frame_time_s plausible rates
// (frame_rate.h) that agree when both are given, min_confidence within [0, 1], column starts >= 0.
// Every importer and inspector below calls it once before it reads; errors name the option
// ("option fps") and `path`, the file about to be read.
Status ValidateImportOptions(const ImportOptions& options, const std::string& path = "");

// The frame rate the options impose: fps, or 1 / frame_time_s; empty when neither is given.
// Meaningful for options that passed ValidateImportOptions.
std::optional<double> RequestedFrameRate(const ImportOptions& options);

Result<HeadTrack> ImportHeadTrack(const std::string& path, const ImportOptions& options);

Result<HeadTrack> ImportBvh(const std::string& path, const ImportOptions& options);
Result<HeadTrack> ImportC3d(const std::string& path, const ImportOptions& options);
Result<HeadTrack> ImportSmplxNpz(const std::string& path, const ImportOptions& options);
Result<HeadTrack> Import3dmmMat(const std::string& path, const ImportOptions& options);
Result<HeadTrack> ImportArkitCsv(const std::string& path, const ImportOptions& options);
Result<HeadTrack> ImportOpenFaceCsv(const std::string& path, const ImportOptions& options);
// The exported formats. `fps` (or 1 / frame_time_s) replaces the stated rate; glTF takes the
// node in `head`; markers and reference do not apply and are refused.
Result<HeadTrack> ImportHeadTrackCsv(const std::string& path, const ImportOptions& options);
Result<HeadTrack> ImportMotionJson(const std::string& path, const ImportOptions& options);
Result<HeadTrack> ImportGltf(const std::string& path, const ImportOptions& options);
// A video: head pose from face landmarks (formats/video/video.h); fps resamples, reference,
// head and markers are refused.
Result<HeadTrack> ImportVideo(const std::string& path, const ImportOptions& options);

// What a user needs before importing: printed by `headmotion inspect`.
struct InspectReport {
  std::string format;
  int64_t frames = 0;
  double fps = 0.0;
  std::vector<std::string> items;       // Joints, markers or columns.
  std::vector<std::string> head_items;  // The subset that are head candidates.
  std::vector<std::string> notes;       // Defects and warnings (frame-count mismatch, gaps).
  // Filled when the default import succeeds:
  int64_t gap_frames = 0;
  YawPitchRoll min_angles, max_angles, std_angles;  // radians
  bool has_angles = false;  // True when the import succeeded and the fields above are filled.
};

Result<InspectReport> InspectMotionFile(const std::string& path, const ImportOptions& options);

// The report as one JSON object (`headmotion inspect --json`, docs/formats/import.md): file,
// format, frames, fps and duration_s (null when the file states no rate), items as
// {"name", "head"} pairs, head_candidates, gap_frames, head_rotation_deg ({"yaw": {"min",
// "max", "std"}, ...} or null when the import failed) and notes. Names from the file are kept
// as they are (JSON escapes them).
std::string InspectReportToJson(const InspectReport& report, const std::string& path);

// Per-format inspection (InspectMotionFile dispatches to these). Each lists the file's items
// and marks head candidates; the angle ranges are filled by InspectMotionFile from the import.
Result<InspectReport> InspectBvh(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectC3d(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectSmplxNpz(const std::string& path, const ImportOptions& options);
Result<InspectReport> Inspect3dmmMat(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectArkitCsv(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectOpenFaceCsv(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectHeadTrackCsv(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectMotionJson(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectGltf(const std::string& path, const ImportOptions& options);
Result<InspectReport> InspectVideo(const std::string& path, const ImportOptions& options);

}  // namespace headmotion::motion
