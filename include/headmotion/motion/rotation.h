// headmotion motion: Euler angles in the six orders motion files use.
//
// Readers of files that store Euler angles (BVH channels, motion JSON "euler_deg") and the
// writers (export.h) share these; the canonical yaw/pitch/roll of head_track.h is kYXZ.
//
//   Result<RotationOrder> order = ParseRotationOrder("zxy");
//   Eigen::Quaterniond q = FromEulerAngles(angles_rad, *order);
//   Eigen::Vector3d back = ToEulerAngles(q, *order);   // equal to angles_rad off the singularity
#pragma once

#include <Eigen/Geometry>
#include <numbers>
#include <string>

#include "headmotion/core/result.h"

namespace headmotion::motion {

inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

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

}  // namespace headmotion::motion
