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
#include "headmotion/motion/formats/bvh/bvh.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion {

enum class OutputFormat { kCsv, kBvh, kJson, kGltf, kGlb };

// "csv", "bvh", "json", "gltf", "glb" (the extension without its dot).
const char* OutputFormatName(OutputFormat format);
// From the extension of `path`, case-insensitive; fails with the supported extensions listed.
// "-" (standard output) has no extension: it is refused here; callers choose a format.
Result<OutputFormat> OutputFormatFromPath(const std::string& path);
// True for the formats that can go to standard output (all but .glb).
bool IsTextFormat(OutputFormat format);

// Order of the three elementary rotations of Euler angles, as BVH lists its channels: kZXY
// means R = Rz(a) * Rx(b) * Ry(c), each later rotation about an axis already rotated. The
// canonical yaw/pitch/roll of head_track.h is kYXZ.
enum class RotationOrder { kXYZ, kXZY, kYXZ, kYZX, kZXY, kZYX };

// "XYZ" ... "ZYX".
const char* RotationOrderName(RotationOrder order);
// Case-insensitive "XYZ" ... "ZYX"; fails naming the six orders.
Result<RotationOrder> ParseRotationOrder(const std::string& name);
// Angles in radians (a, b, c) about the order's three axes with R = R1(a) R2(b) R3(c). The
// middle angle lies in [-pi/2, pi/2]; at the singularity (|b| = pi/2) c is set to 0.
Eigen::Vector3d ToEulerAngles(const Eigen::Quaterniond& rotation, RotationOrder order);
Eigen::Quaterniond FromEulerAngles(const Eigen::Vector3d& angles, RotationOrder order);

struct ExportOptions {
  // Write the head translation when the track has one. False writes rotation only (e.g. for
  // --no-translation); a track without translation is always written rotation only.
  bool translation = true;
  // The head joint (BVH JOINT, glTF node, JSON "joint") carrying the motion.
  std::string joint_name = "head";
  // Its parent (BVH ROOT, glTF parent node): the frame the head orientation is relative to.
  std::string parent_name = "neck";
  // glTF scene and animation name; JSON "name".
  std::string animation_name = "head_motion";
  // Euler order of the BVH rotation channels and of the JSON "euler_deg" angles.
  // kYXZ writes the canonical yaw, pitch, roll; kZXY is the order most BVH tools write.
  RotationOrder rotation_order = RotationOrder::kYXZ;
  // Rest offset of the head joint above its parent (metres, along +Y): the neck length.
  // BVH OFFSET of the head joint; glTF rest translation of the head node.
  double neck_offset_m = 0.10;
  // Length of the head bone (metres, along +Y): the BVH End Site, the size of the glTF mesh.
  double head_length_m = 0.25;
  // Size of one BVH unit in metres: 0.01 writes centimetres (the usual BVH unit), 1 metres.
  double bvh_metres_per_unit = 0.01;
  // Digits after the decimal point of BVH values (degrees and units): 6 keeps rotations
  // within ~1e-8 rad of the track.
  int bvh_decimals = 6;
  // Give the glTF head node a small mesh (a head-sized box with a nose on +Z) so that viewers
  // show the motion; false writes nodes only.
  bool gltf_mesh = true;
};

// Checks the options (non-empty, distinct, single-line UTF-8 names; positive sizes).
Status ValidateExportOptions(const ExportOptions& options);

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
  // write it). Fails on an unwritable path or invalid options; standard output ("-") only
  // for CSV.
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

}  // namespace headmotion::motion
