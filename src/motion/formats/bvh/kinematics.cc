// BVH forward kinematics: Euler channels in file order, degrees.
#include <cmath>

#include "headmotion/motion/formats/bvh/bvh.h"

namespace headmotion::motion {

Eigen::Quaterniond BvhLocalRotation(const BvhFile& file, int joint, int64_t frame) {
  HM_ASSERT(joint >= 0 && joint < static_cast<int>(file.joints.size()));
  HM_ASSERT(frame >= -1 && frame < file.frames());
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (frame < 0) return q;
  const BvhJoint& j = file.joints[joint];
  const double* row = file.frame(frame) + j.first_channel;
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  for (size_t c = 0; c < j.channels.size(); ++c) {
    if (!IsBvhRotation(j.channels[c])) continue;
    // Each later channel rotates inside the frame of the earlier ones: R = R1 * R2 * R3.
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(
                row[c] * kDegree, Eigen::Vector3d::Unit(BvhChannelAxis(j.channels[c]))));
  }
  return q.normalized();
}

void BvhForwardKinematics(const BvhFile& file, int64_t frame, BvhPose* pose) {
  HM_ASSERT(pose != nullptr);
  HM_ASSERT(frame >= -1 && frame < file.frames());
  size_t n = file.joints.size();
  pose->rotation.resize(n);
  pose->position.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const BvhJoint& j = file.joints[i];
    Eigen::Vector3d t = j.offset;
    if (frame >= 0) {
      const double* row = file.frame(frame) + j.first_channel;
      for (size_t c = 0; c < j.channels.size(); ++c) {
        if (!IsBvhRotation(j.channels[c])) t[BvhChannelAxis(j.channels[c])] = row[c];
      }
    }
    Eigen::Quaterniond local = BvhLocalRotation(file, static_cast<int>(i), frame);
    if (j.parent < 0) {
      pose->rotation[i] = local;
      pose->position[i] = t;
    } else {
      HM_ASSERT(static_cast<size_t>(j.parent) < i);
      const Eigen::Quaterniond& parent = pose->rotation[j.parent];
      pose->rotation[i] = (parent * local).normalized();
      pose->position[i] = pose->position[j.parent] + parent * t;
    }
  }
}

}  // namespace headmotion::motion
