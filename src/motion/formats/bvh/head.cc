// From a BVH skeleton to a head track: choosing the head and reference joints, reading the
// skeleton's facing and units from the rest pose, and mapping into the canonical head frame.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/bvh/bvh.h"
#include "headmotion/motion/frame_rate.h"
#include "motion/formats/bvh/internal.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

std::string JointList(const BvhFile& file) {
  std::string out;
  int listed = 0;
  for (const BvhJoint& j : file.joints) {
    if (j.end_site) continue;
    if (listed == 24) return out + ", ...";
    out += (listed++ ? ", " : "") + internal::PrintableToken(j.name);
  }
  return out;
}

bool Contains(const std::string& lower, std::string_view word) {
  return lower.find(word) != std::string::npos;
}

// Joints from the chain's root down to `joint`.
std::vector<int> PathFromRoot(const BvhFile& file, int joint) {
  std::vector<int> path;
  for (int j = joint; j >= 0; j = file.joints[j].parent) path.push_back(j);
  std::reverse(path.begin(), path.end());
  return path;
}

struct Transform {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

Transform ChainTransform(const BvhFile& file, const std::vector<int>& path, int64_t frame) {
  Transform g;
  for (int j : path) {
    const BvhJoint& joint = file.joints[j];
    Eigen::Vector3d t = joint.offset;
    const double* row = file.frame(frame) + joint.first_channel;
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      if (!IsBvhRotation(joint.channels[c])) t[BvhChannelAxis(joint.channels[c])] = row[c];
    }
    g.position += g.rotation * t;
    g.rotation = (g.rotation * BvhLocalRotation(file, j, frame)).normalized();
  }
  return g;
}

// The signed coordinate axis within ~25 degrees of `v`, or nullopt.
std::optional<Eigen::Vector3d> NearAxis(const Eigen::Vector3d& v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  if (std::abs(v[k]) < 0.9 * v.norm()) return std::nullopt;
  return Eigen::Vector3d::Unit(k) * (v[k] > 0 ? 1.0 : -1.0);
}

std::string DescribeAxis(const Eigen::Vector3d& v) {
  static const char* kAxes[] = {"X", "Y", "Z"};
  for (int k = 0; k < 3; ++k) {
    if (std::abs(std::abs(v[k]) - 1.0) < 1e-12) return std::string(v[k] > 0 ? "+" : "-") + kAxes[k];
  }
  return "(" + FormatDouble(v.x(), 3) + ", " + FormatDouble(v.y(), 3) + ", " +
         FormatDouble(v.z(), 3) + ")";
}

// The name a joint would have on the other side, if `lower_name` names a left-side joint.
std::optional<std::string> RightPartner(const std::string& name) {
  std::string lower = ToLower(name);
  size_t at = lower.find("left");
  if (at != std::string::npos) return lower.substr(0, at) + "right" + lower.substr(at + 4);
  // "LShoulder", "L_Hip", "l.arm": a one-letter side prefix.
  if (name.size() >= 3 && lower[0] == 'l' &&
      (std::isupper(static_cast<unsigned char>(name[1])) || name[1] == '_' || name[1] == '.')) {
    return "r" + lower.substr(1);
  }
  // "Shoulder_L", "arm.l": a one-letter side suffix.
  if (lower.size() >= 3 && lower.back() == 'l' &&
      (lower[lower.size() - 2] == '_' || lower[lower.size() - 2] == '.')) {
    return lower.substr(0, lower.size() - 1) + "r";
  }
  return std::nullopt;
}

struct Basis {
  Eigen::Matrix3d canonical_from_file = Eigen::Matrix3d::Identity();
  std::string facing;
  std::vector<std::string> warnings;
};

Basis DetectBasis(const BvhFile& file, const BvhPose& rest, int head) {
  Basis basis;
  // Up: from the chain's root to the head.
  int root = head;
  while (file.joints[root].parent >= 0) root = file.joints[root].parent;
  Eigen::Vector3d up = rest.position[head] - rest.position[root];
  std::string up_source = file.joints[root].name + "->" + file.joints[head].name;
  if (up.norm() < 1e-9) {
    up = Eigen::Vector3d::UnitY();
    up_source = "assumed";
    basis.warnings.push_back("the head is the root joint: assuming +Y is up");
  }
  up.normalize();
  // Left: the sum of (left - right) over joint pairs named for the two sides.
  std::map<std::string, int> by_name;
  for (size_t i = 0; i < file.joints.size(); ++i) {
    if (!file.joints[i].end_site)
      by_name.emplace(ToLower(file.joints[i].name), static_cast<int>(i));
  }
  Eigen::Vector3d left = Eigen::Vector3d::Zero();
  int pairs = 0;
  for (size_t i = 0; i < file.joints.size(); ++i) {
    if (file.joints[i].end_site) continue;
    std::optional<std::string> partner = RightPartner(file.joints[i].name);
    if (!partner) continue;
    auto it = by_name.find(*partner);
    if (it == by_name.end()) continue;
    Eigen::Vector3d d = rest.position[i] - rest.position[it->second];
    d -= d.dot(up) * up;
    if (d.norm() < 1e-9) continue;
    left += d;
    ++pairs;
  }
  std::string left_source = std::to_string(pairs) + " left/right joint pairs";
  if (pairs == 0 || left.norm() < 1e-9) {
    // The usual BVH convention (Y up, facing +Z) puts the subject's left on +X.
    left_source = "assumed: no left/right joint pairs";
    for (int axis : {0, 2, 1}) {
      Eigen::Vector3d candidate = Eigen::Vector3d::Unit(axis);
      left = candidate - candidate.dot(up) * up;
      if (left.norm() > 0.5) break;
    }
    basis.warnings.push_back("no left/right joint pairs: assuming the subject's left is " +
                             DescribeAxis(left.normalized()) + " of the file");
  }
  left.normalize();
  // Real skeletons are axis-aligned up to small rest-pose lean; snapping keeps that lean out
  // of the angles.
  std::optional<Eigen::Vector3d> up_axis = NearAxis(up), left_axis = NearAxis(left);
  if (up_axis && left_axis && std::abs(up_axis->dot(*left_axis)) < 0.5) {
    up = *up_axis;
    left = *left_axis;
  } else {
    left = (left - left.dot(up) * up).normalized();
  }
  Eigen::Vector3d face = left.cross(up);
  basis.canonical_from_file.row(0) = left.transpose();
  basis.canonical_from_file.row(1) = up.transpose();
  basis.canonical_from_file.row(2) = face.transpose();
  basis.facing = "subject's left " + DescribeAxis(left) + ", up " + DescribeAxis(up) + ", face " +
                 DescribeAxis(face) + " of the file (up from " + up_source + ", left from " +
                 left_source + ")";
  return basis;
}

}  // namespace

Result<int> FindBvhJoint(const BvhFile& file, const std::string& name) {
  std::string lower = ToLower(name);
  for (size_t i = 0; i < file.joints.size(); ++i) {
    if (!file.joints[i].end_site && ToLower(file.joints[i].name) == lower) {
      return static_cast<int>(i);
    }
  }
  return MakeError(ErrorCode::kNotFound, file.file_name, "",
                   "no joint named '" + name + "' (joints: " + JointList(file) + ")");
}

Result<BvhHeadSetup> ResolveBvhHead(const BvhFile& file, const BvhHeadOptions& options) {
  HM_RETURN_IF_ERROR(CheckBvhFile(file));
  BvhHeadSetup setup;
  if (!options.head.empty()) {
    Result<int> head = FindBvhJoint(file, options.head);
    if (!head) return head.error();
    setup.head = *head;
  } else {
    for (size_t i = 0; i < file.joints.size(); ++i) {
      const BvhJoint& j = file.joints[i];
      if (j.end_site) continue;
      std::string lower = ToLower(j.name);
      if (lower == "head") {
        setup.head = static_cast<int>(i);
        break;
      }
      if (Contains(lower, "head") &&
          (setup.head < 0 || j.name.size() < file.joints[setup.head].name.size())) {
        setup.head = static_cast<int>(i);
      }
    }
    if (setup.head < 0) {
      return MakeError(ErrorCode::kNotFound, file.file_name, "",
                       "no head joint: no joint is named Head or contains 'head'; choose one "
                       "with --head JOINT (joints: " +
                           JointList(file) + ")");
    }
  }
  if (ToLower(options.reference) == "world") {
    setup.reference = -1;
  } else if (!options.reference.empty()) {
    Result<int> reference = FindBvhJoint(file, options.reference);
    if (!reference) return reference.error();
    if (*reference == setup.head) {
      return MakeError(ErrorCode::kInvalidArgument, file.file_name, "",
                       "reference joint '" + options.reference + "' is the head joint itself");
    }
    setup.reference = *reference;
  } else {
    int topmost = -1;
    for (int j = file.joints[setup.head].parent; j >= 0; j = file.joints[j].parent) {
      std::string lower = ToLower(file.joints[j].name);
      if (Contains(lower, "spine") || Contains(lower, "chest")) {
        setup.reference = j;
        break;
      }
      topmost = j;
    }
    if (setup.reference < 0) setup.reference = topmost;  // The root; -1 (world) if head is root.
  }

  BvhPose rest;
  BvhForwardKinematics(file, -1, &rest);
  Basis basis = DetectBasis(file, rest, setup.head);
  setup.canonical_from_file = basis.canonical_from_file;
  setup.facing = std::move(basis.facing);
  setup.warnings = std::move(basis.warnings);

  if (options.metres_per_unit) {
    if (!(*options.metres_per_unit > 0.0) || !std::isfinite(*options.metres_per_unit)) {
      return MakeError(ErrorCode::kInvalidArgument, "BVH unit size must be positive");
    }
    setup.metres_per_unit = *options.metres_per_unit;
    setup.units = FormatDouble(setup.metres_per_unit) + " m per unit (given)";
  } else {
    Eigen::Vector3d lo = rest.position[0], hi = rest.position[0];
    for (const Eigen::Vector3d& p : rest.position) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    double span = (hi - lo).maxCoeff();
    std::string detected = " (detected: rest skeleton spans " + FormatDouble(span, 4) + " units)";
    if (span >= 0.3 && span <= 3.0) {
      setup.metres_per_unit = 1.0;
      setup.units = "m" + detected;
    } else if (span >= 30.0 && span <= 300.0) {
      setup.metres_per_unit = 0.01;
      setup.units = "cm" + detected;
    } else if (span >= 300.0 && span <= 3000.0) {
      setup.metres_per_unit = 0.001;
      setup.units = "mm" + detected;
    } else {
      setup.metres_per_unit = 0.01;
      setup.units = "cm (assumed: rest skeleton spans " + FormatDouble(span, 4) +
                    " units, not a human size in m, cm or mm)";
      setup.warnings.push_back("BVH units unclear: " + setup.units);
    }
  }
  return setup;
}

namespace internal {

std::string DescribeBvhFrameCountMismatch(const BvhFile& file, bool advise) {
  const int64_t declared = file.declared_frames, rows = file.frames();
  const double ft = file.frame_time_s;
  std::string text = "header says Frames: " + std::to_string(declared) + " at Frame Time " +
                     FormatDouble(ft, 7) + " s (" +
                     FormatDouble(static_cast<double>(declared) * ft, 5) +
                     " s) but the file holds " + std::to_string(rows) + " frame rows";
  if (!advise) return text;
  if (rows > 0 && declared > rows && ft > 0.0) {
    double ratio = static_cast<double>(declared) / static_cast<double>(rows);
    double k = std::round(ratio);
    if (k >= 2.0 && std::abs(ratio - k) < 0.05) {
      // Rate stated as 1/ft, usually an integer rate written with few digits (0.008333).
      double fps = 1.0 / ft;
      if (std::abs(fps - std::round(fps)) < 0.01) fps = std::round(fps);
      double true_ft = k / fps;
      return text + "; the rows look subsampled by " + FormatDouble(k, 6) + " (" +
             FormatDouble(fps / k, 6) + " fps, frame time " + FormatDouble(true_ft, 6) +
             " s): import with --frame-time " + FormatDouble(true_ft, 6) +
             " (manifest option frame_time), or with --frame-time " + FormatDouble(ft, 7) +
             " to keep the header's rate";
    }
  }
  return text +
         "; the file may be truncated or edited: import with --frame-time S (manifest "
         "option frame_time) giving the true frame time";
}

}  // namespace internal

Result<HeadTrack> BvhToHeadTrack(const BvhFile& file, const BvhHeadOptions& options) {
  Result<BvhHeadSetup> setup_result = ResolveBvhHead(file, options);
  if (!setup_result) return setup_result.error();
  const BvhHeadSetup& setup = *setup_result;
  const std::string frames_at =
      file.declared_frames_line > 0 ? "line " + std::to_string(file.declared_frames_line) : "";

  double frame_time = file.frame_time_s;
  HeadTrack track;
  if (options.frame_time_s) {
    if (std::string why = FrameTimeProblem(*options.frame_time_s); !why.empty()) {
      return MakeError(ErrorCode::kInvalidArgument, "frame time override " + why);
    }
    frame_time = *options.frame_time_s;
    if (file.frame_count_mismatch()) {
      track.info.notes.push_back(internal::DescribeBvhFrameCountMismatch(file, false) +
                                 "; using the frame time given, " + FormatDouble(frame_time, 7) +
                                 " s (" + FormatDouble(1.0 / frame_time, 6) + " fps)");
    } else if (std::abs(frame_time - file.frame_time_s) > 1e-9 * frame_time) {
      track.info.notes.push_back("Frame Time " + FormatDouble(file.frame_time_s, 7) +
                                 " s of the header replaced by " + FormatDouble(frame_time, 7) +
                                 " s");
    }
  } else if (file.frame_count_mismatch()) {
    return MakeError(ErrorCode::kData, file.file_name, frames_at,
                     internal::DescribeBvhFrameCountMismatch(file, true));
  } else if (!(frame_time > 0.0)) {
    return MakeError(ErrorCode::kData, file.file_name, frames_at,
                     "Frame Time is 0 in the header: give the frame time with --frame-time S");
  } else if (std::string why = FrameTimeProblem(frame_time); !why.empty()) {
    return MakeError(ErrorCode::kData, file.file_name, frames_at, "Frame Time " + why);
  }
  if (file.frames() == 0) {
    return MakeError(ErrorCode::kData, file.file_name, frames_at, "the file holds no frames");
  }

  track.fps = 1.0 / frame_time;
  const std::vector<int> head_path = PathFromRoot(file, setup.head);
  const std::vector<int> reference_path =
      setup.reference >= 0 ? PathFromRoot(file, setup.reference) : std::vector<int>{};
  const Eigen::Quaterniond basis(setup.canonical_from_file);
  const int64_t n = file.frames();
  track.rotations.reserve(static_cast<size_t>(n));
  if (options.translation) track.translations_m.reserve(static_cast<size_t>(n));
  Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
  for (int64_t f = 0; f < n; ++f) {
    Transform head = ChainTransform(file, head_path, f);
    Transform reference;
    if (setup.reference >= 0) reference = ChainTransform(file, reference_path, f);
    Eigen::Quaterniond relative = reference.rotation.conjugate() * head.rotation;
    Eigen::Quaterniond q = (basis * relative * basis.conjugate()).normalized();
    // Keep neighbouring quaternions on one hemisphere so the columns stay continuous.
    if (q.dot(previous) < 0.0) q.coeffs() = -q.coeffs();
    previous = q;
    track.rotations.push_back(q);
    if (options.translation) {
      Eigen::Vector3d p = reference.rotation.conjugate() * (head.position - reference.position);
      track.translations_m.push_back(setup.canonical_from_file * p * setup.metres_per_unit);
    }
  }
  track.info.source_file = file.file_name;
  track.info.format = "bvh";
  track.info.head = file.joints[setup.head].name;
  track.info.reference = setup.reference >= 0 ? file.joints[setup.reference].name : "world";
  for (const std::string& w : setup.warnings) track.info.notes.push_back(w);
  return track;
}

}  // namespace headmotion::motion
