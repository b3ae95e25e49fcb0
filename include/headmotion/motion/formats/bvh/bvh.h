// headmotion motion: BVH (Biovision Hierarchy) motion files.
//
// A BVH file is a joint hierarchy (offsets and channel lists) followed by a frame table. This
// header gives the raw file (parse, write, forward kinematics) and the extraction of a head
// track from it, which ImportBvh (import.h) wraps:
//
//   Result<BvhFile> bvh = ReadBvh("take.bvh");
//   BvhHeadOptions options;                  // defaults: joint "Head", nearest spine ancestor
//   options.frame_time_s = 1.0 / 15.0;       // when the header's timing is known to be wrong
//   Result<HeadTrack> track = BvhToHeadTrack(*bvh, options);
//   HM_RETURN_IF_ERROR(WriteBvh(*bvh, "copy.bvh"));
//
// Conventions (docs/formats/bvh.md has the details):
//  - Rotation channels are Euler angles in degrees, applied in the order they are listed: for
//    "CHANNELS 3 Zrotation Xrotation Yrotation" the local rotation is Rz * Rx * Ry and a point
//    in the joint's frame maps to the parent's frame as p_parent = t + Rz * Rx * Ry * p_joint.
//  - Position channels replace the OFFSET on the axes they cover (the root's position is
//    absolute in file units); axes without a channel keep the OFFSET.
//  - In the rest pose (all channels zero, OFFSET kept) every joint frame is aligned with the
//    file's axes; the skeleton's facing is read from that pose.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion {

enum class BvhChannel : uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation,
};

// "Xposition", ..., "Zrotation".
const char* BvhChannelName(BvhChannel channel);
// Axis 0, 1, 2 for X, Y, Z.
int BvhChannelAxis(BvhChannel channel);
bool IsBvhRotation(BvhChannel channel);

struct BvhJoint {
  std::string name;                                  // Empty for an End Site.
  int parent = -1;                                   // Index into BvhFile::joints; -1 for a ROOT.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // From the parent, in file units.
  std::vector<BvhChannel> channels;                  // In file order; empty for an End Site.
  int first_channel = 0;  // Column of channels[0] in a frame row (End Site: next free column).
  bool end_site = false;
  int line = 0;  // Line of the declaration (0 when built).
};

struct BvhFile {
  std::string file_name;           // For messages; empty when built in memory.
  std::vector<BvhJoint> joints;    // Depth-first file order: a parent precedes its children.
  int channel_count = 0;           // Values per frame row (sum of all channel lists).
  int64_t declared_frames = 0;     // "Frames:" as written in the header.
  int declared_frames_line = 0;    // Line of "Frames:" (0 when built).
  double frame_time_s = 0.0;       // "Frame Time:" as written in the header.
  std::vector<double> values;      // Frame-major: frames() rows of channel_count values.
  std::vector<std::string> notes;  // Irregularities met while reading (count mismatch...).

  // Frame rows actually present (may differ from declared_frames).
  int64_t frames() const {
    return channel_count > 0 ? static_cast<int64_t>(values.size()) / channel_count : 0;
  }
  const double* frame(int64_t i) const {
    return values.data() + static_cast<size_t>(i) * static_cast<size_t>(channel_count);
  }
  bool frame_count_mismatch() const { return declared_frames != frames(); }
};

// Parses BVH text. `file_name` only names the source in error messages. Errors carry the
// line and column (1-based, columns count bytes). A "Frames:" count that disagrees with the
// rows present is not an error here: it is recorded in notes and frame_count_mismatch().
Result<BvhFile> ParseBvh(std::string_view text, const std::string& file_name = "");
Result<BvhFile> ReadBvh(const std::string& path);

// Checks the invariants a BvhFile needs (parents precede children, channel columns are
// contiguous in joint order, End Sites have no channels or children, values fill whole rows,
// names are single-line and non-empty). The writer and the kinematics rely on them.
Status CheckBvhFile(const BvhFile& file);

struct BvhWriteOptions {
  int decimals = 6;  // Digits after the point for offsets and frame values (fixed notation).
};

// BVH text of `file`, tab-indented; "Frames:" states the rows present (frames()).
Result<std::string> FormatBvh(const BvhFile& file, const BvhWriteOptions& options = {});
// The same in two pieces, for a file written as its frames come: the hierarchy and the
// MOTION header declaring `frames` frames, then the rows of `file`'s frames. FormatBvh is
// FormatBvhHeader(file, file.frames()) followed by FormatBvhFrames(file).
Result<std::string> FormatBvhHeader(const BvhFile& file, int64_t frames,
                                    const BvhWriteOptions& options = {});
Result<std::string> FormatBvhFrames(const BvhFile& file, const BvhWriteOptions& options = {});
// Writes atomically ("-" writes to standard output).
Status WriteBvh(const BvhFile& file, const std::string& path, const BvhWriteOptions& options = {});

// Local rotation of a joint at a frame: the product of its rotation channels in file order.
Eigen::Quaterniond BvhLocalRotation(const BvhFile& file, int joint, int64_t frame);

// Global (file-space) pose of every joint at one frame.
struct BvhPose {
  std::vector<Eigen::Quaterniond> rotation;  // Joint frame -> file axes.
  std::vector<Eigen::Vector3d> position;     // Joint origin, file units.
};
// frame == -1 gives the rest pose (channels zero, offsets only). Preconditions (asserted):
// CheckBvhFile(file) passes and -1 <= frame < frames().
void BvhForwardKinematics(const BvhFile& file, int64_t frame, BvhPose* pose);

// Index of the joint named `name` (case-insensitive, End Sites excluded), or kNotFound with
// the available names.
Result<int> FindBvhJoint(const BvhFile& file, const std::string& name);

struct BvhHeadOptions {
  // Head joint: empty means "Head" (case-insensitive), else the shortest joint name
  // containing "head".
  std::string head;
  // Reference joint, "world" for none. Empty: the nearest ancestor of the head whose name
  // contains "spine" or "chest" (in BEAT/ZEGGS skeletons: Spine3), else the root joint.
  std::string reference;
  // Replaces the header's "Frame Time" (seconds); required when the header's "Frames:"
  // disagrees with the rows present, since the timing is then in doubt.
  std::optional<double> frame_time_s;
  // Size of one file unit in metres. Empty: detected from the rest skeleton's extent
  // (0.3..3 units: metres, 30..300: centimetres, 300..3000: millimetres; else centimetres).
  std::optional<double> metres_per_unit;
  // Emit the head position (relative to the reference joint, canonical axes, metres).
  bool translation = true;
};

// What BvhToHeadTrack decided about a skeleton.
struct BvhHeadSetup {
  int head = -1;
  int reference = -1;  // -1: world.
  // v_canonical = canonical_from_file * v_file; a proper rotation.
  Eigen::Matrix3d canonical_from_file = Eigen::Matrix3d::Identity();
  std::string
      facing;  // How the basis was found, e.g. "left +X, up +Y, face +Z (3 left/right pairs)".
  double metres_per_unit = 0.01;
  std::string units;                  // e.g. "cm (detected: rest skeleton spans 172.4 units)".
  std::vector<std::string> warnings;  // Guesses a user should know about (assumed facing...).
};

Result<BvhHeadSetup> ResolveBvhHead(const BvhFile& file, const BvhHeadOptions& options);

// Head orientation (and optionally position) per frame in the canonical head frame of
// head_track.h, relative to the reference joint. Fails on a frame-count mismatch without a
// frame_time_s override, explaining the mismatch and the fix.
Result<HeadTrack> BvhToHeadTrack(const BvhFile& file, const BvhHeadOptions& options);

}  // namespace headmotion::motion
