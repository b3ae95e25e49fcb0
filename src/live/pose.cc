#include "headmotion/live/pose.h"

#include <cmath>

#include "headmotion/motion/rotation.h"

namespace headmotion::live {

Pose PoseAt(const motion::HeadTrack& track, int64_t frame, double media_offset_s) {
  Pose pose;
  pose.time_s = track.time_s(frame) + media_offset_s;
  pose.rotation = track.rotations[static_cast<size_t>(frame)].normalized();
  if (track.has_translation())
    pose.translation_m = track.translations_m[static_cast<size_t>(frame)];
  return pose;
}

EulerDegrees ToEulerDegrees(const Pose& pose) {
  const motion::YawPitchRoll ypr = motion::ToYawPitchRoll(pose.rotation);
  return {ypr.yaw * motion::kDegreesPerRadian, ypr.pitch * motion::kDegreesPerRadian,
          ypr.roll * motion::kDegreesPerRadian};
}

UnityPose ToUnity(const Pose& pose) {
  // Mirroring x is a change of handedness: a rotation M R M with M = diag(-1, 1, 1) keeps the
  // quaternion's w and x and negates y and z. In Unity's frame Ry, Rx, Rz compose in the same
  // order as the canonical ones, so its Euler angles are (pitch, -yaw, -roll).
  UnityPose unity;
  unity.position_m = {-pose.translation_m.x(), pose.translation_m.y(), pose.translation_m.z()};
  const Eigen::Quaterniond q = pose.rotation.normalized();
  unity.qw = q.w();
  unity.qx = q.x();
  unity.qy = -q.y();
  unity.qz = -q.z();
  const EulerDegrees e = ToEulerDegrees(pose);
  unity.euler_deg = {e.pitch, -e.yaw, -e.roll};
  return unity;
}

OpenTrackPose ToOpenTrack(const Pose& pose) {
  const EulerDegrees e = ToEulerDegrees(pose);
  OpenTrackPose ot;
  ot.x_cm = -pose.translation_m.x() * 100.0;
  ot.y_cm = pose.translation_m.y() * 100.0;
  ot.z_cm = pose.translation_m.z() * 100.0;
  ot.yaw_deg = -e.yaw;
  ot.pitch_deg = e.pitch;
  ot.roll_deg = e.roll;
  return ot;
}

LiveLinkHead ToLiveLink(const Pose& pose) {
  const motion::YawPitchRoll ypr = motion::ToYawPitchRoll(pose.rotation.normalized());
  return {-ypr.yaw, ypr.pitch, -ypr.roll};
}

}  // namespace headmotion::live
