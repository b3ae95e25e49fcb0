// headmotion motion: the choices every head-track writer takes (export.h, and the format
// writers under formats/ that export.h dispatches to).
//
//   ExportOptions options;                      // defaults: translation on, joint "head"
//   options.rotation_order = RotationOrder::kZXY;
//   HM_RETURN_IF_ERROR(ValidateExportOptions(options));
#pragma once

#include <memory>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/rig.h"
#include "headmotion/motion/rotation.h"

namespace headmotion::motion {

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
  // A character's skeleton to write the motion onto (rig.h, --target-rig): its head (and
  // neck) bones get the rotation in their own rest frames, every other bone stays at rest.
  // A BVH rig is written as .bvh, a glTF rig as .gltf or .glb; CSV and JSON are refused.
  // The translation, joint_name, parent_name, neck_offset_m, head_length_m, gltf_mesh and
  // rotation_order are then unused (the rig's names, offsets and channel orders are kept).
  // Null: the two-joint skeleton parent_name -> joint_name.
  std::shared_ptr<const Rig> target_rig;
  // Which bones of target_rig carry the motion, and the neck's share.
  RetargetOptions retarget;
};

// Checks the options (non-empty, distinct, single-line UTF-8 names; positive sizes).
Status ValidateExportOptions(const ExportOptions& options);

}  // namespace headmotion::motion
