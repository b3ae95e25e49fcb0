// Rotation vectors: head orientations as small vectors around a neutral pose, the space in
// which segments are offset, blended and smoothed (angles stay well below 180 degrees).
#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace headmotion::synthesis {

// The rotation vector (axis * angle, radians) of q, on the shortest arc.
inline Eigen::Vector3d LogRotation(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // First order: q ~ (1, v) with angle 2|v|.
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

inline Eigen::Quaterniond ExpRotation(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12)
    return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

// Orientation q relative to the neutral n, as a rotation vector: q = exp(phi) n.
inline Eigen::Vector3d RelativeTo(const Eigen::Quaterniond& q, const Eigen::Quaterniond& n) {
  return LogRotation(q * n.conjugate());
}

// 1 at u <= 0, 0 at u >= 1, a raised cosine between: zero slope at both ends.
inline double RaisedCosineDecay(double u) {
  if (u <= 0.0) return 1.0;
  if (u >= 1.0) return 0.0;
  return 0.5 * (1.0 + std::cos(M_PI * u));
}

}  // namespace headmotion::synthesis
