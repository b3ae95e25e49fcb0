// headmotion motion: a character's skeleton (a "target rig") and head motion retargeted onto it.
//
// A head track says how the head turns relative to the body, in the canonical head frame of
// head_track.h. A real character's head bone has its own rest orientation (rolled, tilted,
// Z-up rigs, Mixamo's 0.01-scaled armatures...), so copying the track's quaternion into the
// bone's local rotation puts the motion on the wrong axes. Retargeting writes, per frame, the
// local rotation of the rig's head (and neck) bone such that, with every other bone in its rest
// pose, the head's world orientation is the synthesised rotation applied to its rest
// orientation, in the character's own facing (docs/formats/retarget.md):
//
//   Result<Rig> rig = ReadRig("character.glb");              // .bvh, .gltf or .glb
//   RetargetOptions options;  options.neck_share = 0.3;      // head found by name
//   Result<RetargetSetup> setup = ResolveRetarget(*rig, options);
//   RigPose pose = RetargetPose(*setup, track.rotations[i]);  // local rotations, rig axes
//
// The export writers (export.h, ExportOptions::target_rig) write the rig's skeleton with these
// rotations: a BVH rig as .bvh, a glTF rig as .gltf or .glb.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/formats/bvh/bvh.h"

namespace headmotion::motion {

// One bone (BVH joint, glTF node) in its rest pose, relative to its parent.
struct RigJoint {
  std::string name;
  int parent = -1;  // Index into Rig::joints; -1 for a root.
  Eigen::Quaterniond rest_rotation = Eigen::Quaterniond::Identity();  // Local, unit.
  Eigen::Vector3d rest_translation = Eigen::Vector3d::Zero();         // Local, file units.
  Eigen::Vector3d rest_scale = Eigen::Vector3d::Ones();               // Local.
};

enum class RigFormat { kBvh, kGltf };

// Validity rules (ReadRig and the parsers guarantee them): parents are valid indices and form
// no cycle; rotations are unit quaternions; scales are positive.
struct Rig {
  std::string file_name;
  RigFormat format = RigFormat::kBvh;
  std::vector<RigJoint> joints;  // BVH: the file's joints without End Sites; glTF: its nodes.
  // v_canonical = canonical_from_rig * v_rig for directions in the rig's world axes: how the
  // character faces. glTF: identity (+Y up, the front faces +Z, by the specification); BVH:
  // read from the rest pose's left/right joint pairs (ResolveBvhHead).
  Eigen::Quaterniond canonical_from_rig = Eigen::Quaterniond::Identity();
  std::string facing;  // How canonical_from_rig was found, for messages and `inspect`.
  // BVH rigs: the file, whose hierarchy (End Sites and channel lists too) is written back.
  std::optional<BvhFile> bvh;
  // glTF rigs: the joints (Rig::joints indices) of each skin, and the scene's root nodes.
  std::vector<std::vector<int>> skins;
  std::vector<int> roots;

  // Joint index by name (case-insensitive), or -1.
  int Find(std::string_view name) const;
  // Rest orientation of a joint in the rig's world axes (product of rest rotations from the
  // root; uniform scales do not rotate).
  Eigen::Quaterniond RestWorldRotation(int joint) const;
  // Rest transform of a joint in world units (rotations, translations and scales).
  Eigen::Affine3d RestWorldTransform(int joint) const;
};

// A BVH file's skeleton (joints in their rest pose: every joint frame aligned with the file's
// axes), its facing detected from the rest pose. `head` names the joint the facing is read
// around (empty: found as RetargetOptions does).
Result<Rig> RigFromBvh(const BvhFile& file, const std::string& head = "");
// .bvh, .gltf or .glb by the extension (case-insensitive); errors name the file.
Result<Rig> ReadRig(const std::string& path, const std::string& head = "");

struct RetargetOptions {
  // Head bone (case-insensitive). Empty: the bone named "head", else one whose name ends in
  // "head" after a prefix ("mixamorig:Head", "J_Bip_C_Head"), else the shortest name holding
  // "head" that is not an end or top marker.
  std::string head;
  // Neck bone, an ancestor of the head (case-insensitive). Empty: the head's parent.
  std::string neck;
  // Part of the rotation carried by the neck, 0..1: the neck turns by the fraction `neck_share`
  // of the rotation (same axis, scaled angle) and the head by the rest, so that the head's
  // world orientation is the whole rotation whatever the share. 0: the head alone.
  double neck_share = 0.0;
};

// Fails on a share outside 0..1 or a name the rig does not hold (the error lists its bones).
Status ValidateRetargetOptions(const RetargetOptions& options);

// The head and neck a track is retargeted onto, with the rest orientations the poses need.
struct RetargetSetup {
  int head = -1;
  int neck = -1;  // -1: no neck (the head is a root); the head then carries everything.
  double neck_share = 0.0;
  Eigen::Quaterniond rig_from_canonical = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond head_rest_world = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond head_parent_rest_world = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond neck_rest_world = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond neck_parent_rest_world = Eigen::Quaterniond::Identity();
};

Result<RetargetSetup> ResolveRetarget(const Rig& rig, const RetargetOptions& options);

// Local rotations (relative to each bone's parent, rig axes, replacing the rest rotation) of
// the neck and head for one canonical head rotation. neck_local is the neck's rest rotation
// when the share is 0.
struct RigPose {
  Eigen::Quaterniond head_local = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond neck_local = Eigen::Quaterniond::Identity();
};
RigPose RetargetPose(const RetargetSetup& setup, const Rig& rig,
                     const Eigen::Quaterniond& rotation);

// The rotation `fraction` of the way from identity to `rotation` (same axis, scaled angle,
// the short way round).
Eigen::Quaterniond PartialRotation(const Eigen::Quaterniond& rotation, double fraction);

}  // namespace headmotion::motion
