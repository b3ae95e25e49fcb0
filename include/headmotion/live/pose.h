// headmotion live: one head pose on its way to an avatar app, and the conversions into the
// conventions the receiving apps use.
//
//   live::Pose pose = live::PoseAt(track, frame, /*media_offset_s=*/0.0);
//   live::UnityPose unity = live::ToUnity(pose);         // VMC, VRChat OSC
//   live::OpenTrackPose ot = live::ToOpenTrack(pose);    // opentrack UDP input
//
// Every Pose is in the canonical head frame of motion/head_track.h (right-handed, +Y up, the
// face looking along +Z, +X to the subject's left); docs/live.md gives each mapping in words.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string_view>

#include "headmotion/motion/head_track.h"

namespace headmotion::live {

// A bone of a target rig (motion/rig.h) with its local rotation: relative to its parent, in the
// rig's axes, replacing its rest rotation (motion::RetargetPose).
struct BoneRotation {
  std::string_view name;  // Points into the rig, which outlives the pose.
  Eigen::Quaterniond local = Eigen::Quaterniond::Identity();
};

struct Pose {
  double time_s = 0.0;  // Media time: the track's timeline (seconds), as the audio plays.
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // Unit, canonical frame.
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();       // Canonical frame, metres.
  // With a target rig (PlayOptions::rig): the head bone, then the neck bone when it carries a
  // share; bone_count of them are set.
  std::array<BoneRotation, 2> bones = {};
  int bone_count = 0;
};

// Frame `frame` of `track` (0 <= frame < size), its time shifted by `media_offset_s` (a loop's
// start); translation zero when the track has none.
Pose PoseAt(const motion::HeadTrack& track, int64_t frame, double media_offset_s);

// Canonical yaw, pitch and roll in degrees (R = Ry(yaw) Rx(pitch) Rz(roll)).
struct EulerDegrees {
  double yaw = 0.0, pitch = 0.0, roll = 0.0;
};
EulerDegrees ToEulerDegrees(const Pose& pose);

// Unity's frame: left-handed, +Y up, +Z forward (the avatar's face), +X the avatar's right.
// Points map as (x, y, z) -> (-x, y, z), rotations as q = (w, x, y, z) -> (w, x, -y, -z).
// euler_deg is Unity's Transform.eulerAngles order (Z, then X, then Y about fixed axes):
// x = pitch (positive looks down), y = -yaw (positive turns right), z = -roll.
struct UnityPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;
  Eigen::Vector3d euler_deg = Eigen::Vector3d::Zero();
};
UnityPose ToUnity(const Pose& pose);

// opentrack's UDP input: x, y, z in centimetres (x to the user's right, y up, z toward the
// screen the user faces), yaw (positive turns right), pitch (positive looks down) and roll
// (positive tilts the right ear down) in degrees.
struct OpenTrackPose {
  double x_cm = 0.0, y_cm = 0.0, z_cm = 0.0;
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};
OpenTrackPose ToOpenTrack(const Pose& pose);

// Live Link Face's HeadYaw, HeadPitch, HeadRoll (radians): the inverse of the ARKit CSV
// importer's mapping (docs/formats/arkit-csv.md): HeadYaw = -yaw, HeadPitch = pitch,
// HeadRoll = -roll.
struct LiveLinkHead {
  double yaw_rad = 0.0, pitch_rad = 0.0, roll_rad = 0.0;
};
LiveLinkHead ToLiveLink(const Pose& pose);

}  // namespace headmotion::live
