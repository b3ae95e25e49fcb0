// headmotion motion: writing a HeadTrack in the formats animators use.
//
// The output format follows the file's extension (case-insensitive):
//   .csv   head-track CSV (head_track_csv.h): time, quaternion, yaw/pitch/roll, translation
//   .bvh   BVH: a two-joint skeleton (parent -> head) with the motion on the head joint
//   .json  motion JSON (motion_json.h, docs/formats/motion-json.md), versioned
//   .gltf  glTF 2.0 with the buffer embedded as a data URI (gltf.h); .glb the binary container
//
//   ExportOptions options;                      // defaults: translation on, joint "head"
//   options.translation = false;                // rotation only (--no-translation)
//   HM_RETURN_IF_ERROR(WriteHeadTrack(track, "take.glb", options));
//   Result<std::string> bvh = FormatHeadTrack(track, OutputFormat::kBvh, options);
//
// Every writer maps the canonical head frame of head_track.h straight onto its file's axes:
// BVH and glTF are both Y-up with the character facing +Z, so no axis change is needed
// (docs/formats/export.md). Everything written reads back through ImportHeadTrack (import.h).
// Files are written atomically: a failure never leaves a partial file.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/export_options.h"
#include "headmotion/motion/formats/bvh/bvh.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion {

// kLiveLinkCsv: the CSV of Epic's Live Link Face app (face_csv.h, FormatLiveLinkCsv), chosen
// by name only (its files end in .csv, which is the head-track CSV).
enum class OutputFormat { kCsv, kBvh, kJson, kGltf, kGlb, kLiveLinkCsv };

// "csv", "bvh", "json", "gltf", "glb" (the extension without its dot), "livelink-csv".
const char* OutputFormatName(OutputFormat format);
// By name, case-insensitive: the names above; fails listing them.
Result<OutputFormat> ParseOutputFormat(const std::string& name);
// From the extension of `path`, case-insensitive; fails with the supported extensions listed.
// "-" (standard output) has no extension: it is refused here; callers choose a format.
Result<OutputFormat> OutputFormatFromPath(const std::string& path);
// True for the formats that can go to standard output (all but .glb).
bool IsTextFormat(OutputFormat format);
// With options.target_rig: fails unless `format` suits the rig (.bvh for a BVH rig, .gltf or
// .glb for a glTF rig) and its head and neck resolve; gives the resolved setup.
Result<RetargetSetup> CheckRigOutput(const ExportOptions& options, OutputFormat format);

// The file contents for `format` (binary bytes for kGlb). Fails on a track that does not
// Validate, and for BVH and glTF on a track with invalid frames (they cannot mark gaps:
// fill them with FillGaps, or write .csv or .json, which keep the validity mask).
Result<std::string> FormatHeadTrack(const HeadTrack& track, OutputFormat format,
                                    const ExportOptions& options = {});
// Writes in the format of the path's extension, atomically; "-" writes CSV to standard output.
Status WriteHeadTrack(const HeadTrack& track, const std::string& path,
                      const ExportOptions& options = {});
// Writes in `format` whatever the extension; "-" is standard output for the text formats.
Status WriteHeadTrack(const HeadTrack& track, const std::string& path, OutputFormat format,
                      const ExportOptions& options = {});

// A head track written as its frames come, for tracks too long to hold at once (hours of
// synthesised motion): CSV and BVH rows are written part by part; JSON, glTF and GLB, whose
// layouts need every frame first, gather the parts and are written by Commit. The file
// appears only when Commit succeeds (atomically); a writer dropped before leaves nothing.
// Writes the same bytes as WriteHeadTrack on the whole track, except that time_s in CSV is
// computed per part (start_time_s + i / fps).
class HeadTrackWriter {
 public:
  // `frames` at `fps` will follow, with translation when `translation` (and the options
  // write it). Fails on an unwritable path or invalid options. Standard output ("-") takes
  // the text formats; CSV and BVH rows reach it part by part, so a failure in a later part
  // leaves the earlier rows there (a file is never left partial).
  static Result<std::unique_ptr<HeadTrackWriter>> Open(const std::string& path, OutputFormat format,
                                                       const ExportOptions& options, int64_t frames,
                                                       double fps, bool translation);
  HeadTrackWriter(const HeadTrackWriter&) = delete;
  HeadTrackWriter& operator=(const HeadTrackWriter&) = delete;
  ~HeadTrackWriter();

  // The next frames, at the declared rate, with translation as declared.
  Status Append(const HeadTrack& part);
  // Fails unless exactly the declared frames were appended.
  Status Commit();

 private:
  HeadTrackWriter();
  struct State;
  std::unique_ptr<State> state_;
};

// The BVH skeleton and frames written for .bvh: ROOT parent_name (6 channels, all zero) ->
// JOINT joint_name (OFFSET 0 neck 0; Xposition Yposition Zposition when translation is
// written, then the three rotation channels in rotation_order) -> End Site (0 head_length 0).
// Reading it back with ImportHeadTrack (head joint_name) gives the track's rotations.
Result<BvhFile> HeadTrackToBvh(const HeadTrack& track, const ExportOptions& options = {});

// The BVH rig's own file (rig.bvh: hierarchy, offsets, channel lists) with one frame per track
// frame: the head's (and, with a neck share, the neck's) rotation channels retargeted
// (RetargetPose, in each joint's own channel order), every other rotation channel 0, position
// channels at the rig's first frame (or its OFFSETs when it has no frames). Fails on a glTF
// rig or a head or neck joint without three rotation channels.
Result<BvhFile> RigMotionToBvh(const HeadTrack& track, const Rig& rig, const RetargetSetup& setup,
                               const ExportOptions& options = {});

}  // namespace headmotion::motion
