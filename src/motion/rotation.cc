// Euler angles: order names and the conversions to and from quaternions.
#include "headmotion/motion/rotation.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "headmotion/core/text.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

constexpr RotationOrder kRotationOrders[] = {RotationOrder::kXYZ, RotationOrder::kXZY,
                                             RotationOrder::kYXZ, RotationOrder::kYZX,
                                             RotationOrder::kZXY, RotationOrder::kZYX};

// Axis indices (0 = X) of the three rotations of `order`.
std::array<int, 3> Axes(RotationOrder order) {
  const char* name = RotationOrderName(order);
  return {name[0] - 'X', name[1] - 'X', name[2] - 'X'};
}

}  // namespace

const char* RotationOrderName(RotationOrder order) {
  switch (order) {
    case RotationOrder::kXYZ:
      return "XYZ";
    case RotationOrder::kXZY:
      return "XZY";
    case RotationOrder::kYXZ:
      return "YXZ";
    case RotationOrder::kYZX:
      return "YZX";
    case RotationOrder::kZXY:
      return "ZXY";
    case RotationOrder::kZYX:
      return "ZYX";
  }
  return "YXZ";
}

Result<RotationOrder> ParseRotationOrder(const std::string& name) {
  std::string upper(Trim(name));
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  std::string names;
  for (RotationOrder order : kRotationOrders) {
    if (upper == RotationOrderName(order)) return order;
    names += std::string(names.empty() ? "" : ", ") + RotationOrderName(order);
  }
  return MakeError(
      ErrorCode::kInvalidArgument,
      "unknown rotation order " + internal::QuoteToken(name) + " (expected one of: " + names + ")");
}

Eigen::Vector3d ToEulerAngles(const Eigen::Quaterniond& rotation, RotationOrder order) {
  const auto [i, j, k] = Axes(order);
  // Cyclic orders (XYZ, YZX, ZXY) and the others differ only in the signs below.
  const double s = (j - i + 3) % 3 == 1 ? 1.0 : -1.0;
  const Eigen::Matrix3d r = rotation.normalized().toRotationMatrix();
  const double sin_b = std::clamp(s * r(i, k), -1.0, 1.0);
  Eigen::Vector3d angles;
  angles[1] = std::asin(sin_b);
  if (std::abs(sin_b) < 1.0 - 1e-12) {
    angles[0] = std::atan2(-s * r(j, k), r(k, k));
    angles[2] = std::atan2(-s * r(i, j), r(i, i));
  } else {
    // Gimbal lock: only a + c (or a - c) is defined; put it all in a.
    angles[0] = std::atan2(s * r(k, j), r(j, j));
    angles[2] = 0.0;
  }
  return angles;
}

Eigen::Quaterniond FromEulerAngles(const Eigen::Vector3d& angles, RotationOrder order) {
  const std::array<int, 3> axes = Axes(order);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int n = 0; n < 3; ++n) {
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angles[n], Eigen::Vector3d::Unit(axes[n])));
  }
  return q.normalized();
}

}  // namespace headmotion::motion
