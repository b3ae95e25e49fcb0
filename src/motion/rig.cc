// Target rigs: the skeleton of a BVH or glTF character, and head rotations retargeted onto its
// head and neck bones with their rest orientations respected (rig.h).
#include "headmotion/motion/rig.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

std::string RigJointList(const Rig& rig) {
  std::string out;
  for (size_t i = 0; i < rig.joints.size(); ++i) {
    if (i == 40) return out + ", ...";
    out += (i ? ", " : "") + internal::PrintableToken(rig.joints[i].name);
  }
  return out.empty() ? "none" : out;
}

// The head bone by the rule of RetargetOptions::head.
int FindRigHead(const Rig& rig) {
  int exact = -1, suffix = -1, contains = -1;
  for (size_t i = 0; i < rig.joints.size(); ++i) {
    const std::string lower = ToLower(rig.joints[i].name);
    const int index = static_cast<int>(i);
    if (lower == "head") {
      if (exact < 0) exact = index;
      continue;
    }
    const bool marker = lower.find("end") != std::string::npos ||
                        lower.find("top") != std::string::npos ||
                        lower.find("nub") != std::string::npos;
    if (lower.find("head") == std::string::npos || marker) continue;
    const auto shorter = [&](int than) {
      return than < 0 || lower.size() < rig.joints[static_cast<size_t>(than)].name.size();
    };
    if (EndsWith(lower, "head") && shorter(suffix)) suffix = index;
    if (shorter(contains)) contains = index;
  }
  return exact >= 0 ? exact : suffix >= 0 ? suffix : contains;
}

bool UniformPositiveScale(const Eigen::Vector3d& s) {
  const double lo = s.minCoeff(), hi = s.maxCoeff();
  return lo > 0.0 && hi - lo <= 1e-6 * hi;
}

}  // namespace

int Rig::Find(std::string_view name) const {
  const std::string wanted = ToLower(std::string(name));
  for (size_t i = 0; i < joints.size(); ++i) {
    if (ToLower(joints[i].name) == wanted) return static_cast<int>(i);
  }
  return -1;
}

Eigen::Quaterniond Rig::RestWorldRotation(int joint) const {
  Eigen::Quaterniond world = Eigen::Quaterniond::Identity();
  for (int j = joint; j >= 0; j = joints[static_cast<size_t>(j)].parent) {
    world = joints[static_cast<size_t>(j)].rest_rotation * world;
  }
  return world.normalized();
}

Eigen::Affine3d Rig::RestWorldTransform(int joint) const {
  Eigen::Affine3d world = Eigen::Affine3d::Identity();
  for (int j = joint; j >= 0; j = joints[static_cast<size_t>(j)].parent) {
    const RigJoint& b = joints[static_cast<size_t>(j)];
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    local.translate(b.rest_translation).rotate(b.rest_rotation).scale(b.rest_scale);
    world = local * world;
  }
  return world;
}

Result<Rig> RigFromBvh(const BvhFile& file, const std::string& head) {
  HM_RETURN_IF_ERROR(CheckBvhFile(file));
  Rig rig;
  rig.file_name = file.file_name;
  rig.format = RigFormat::kBvh;
  std::vector<int> index(file.joints.size(), -1);
  for (size_t i = 0; i < file.joints.size(); ++i) {
    const BvhJoint& j = file.joints[i];
    if (j.end_site) continue;
    RigJoint joint;
    joint.name = j.name;
    joint.parent = j.parent >= 0 ? index[static_cast<size_t>(j.parent)] : -1;
    joint.rest_translation = j.offset;
    index[i] = static_cast<int>(rig.joints.size());
    rig.joints.push_back(joint);
  }
  const int found = head.empty() ? FindRigHead(rig) : rig.Find(head);
  if (found < 0) {
    return MakeError(
        ErrorCode::kNotFound, file.file_name, "",
        (head.empty() ? std::string("no head bone found by name in the target rig; "
                                    "name it with --joint")
                      : "the target rig has no bone " + internal::QuoteToken(head) + " (--joint)") +
            " (bones: " + RigJointList(rig) + ")");
  }
  BvhHeadOptions options;
  options.head = rig.joints[static_cast<size_t>(found)].name;
  options.reference = "world";
  options.translation = false;
  Result<BvhHeadSetup> setup = ResolveBvhHead(file, options);
  if (!setup) return setup.error();
  rig.canonical_from_rig = Eigen::Quaterniond(setup->canonical_from_file).normalized();
  rig.facing = setup->facing;
  rig.bvh = file;
  // Only the first frame is used (the roots' places, RigMotionToBvh): a capture of minutes
  // need not be carried along.
  if (rig.bvh->frames() > 1) rig.bvh->values.resize(static_cast<size_t>(file.channel_count));
  rig.bvh->declared_frames = rig.bvh->frames();
  rig.bvh->notes.clear();
  return rig;
}

Result<Rig> ReadRig(const std::string& path, const std::string& head) {
  const std::string extension = ToLower(std::filesystem::path(path).extension().string());
  if (extension == ".bvh") {
    Result<BvhFile> bvh = ReadBvh(path);
    if (!bvh) return bvh.error();
    Result<Rig> rig = RigFromBvh(*bvh, head);
    if (!rig) return rig.error().InFile(path);
    return rig;
  }
  if (extension == ".gltf" || extension == ".glb") return ReadGltfRig(path);
  return MakeError(ErrorCode::kInvalidArgument, path, "",
                   "a target rig is a .bvh, .gltf or .glb file (not '" + extension + "')");
}

Status ValidateRetargetOptions(const RetargetOptions& options) {
  if (!(options.neck_share >= 0.0 && options.neck_share <= 1.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "option neck_share",
                     "the neck's share of the rotation must be within 0..1");
  }
  return Status::Ok();
}

Result<RetargetSetup> ResolveRetarget(const Rig& rig, const RetargetOptions& options) {
  HM_RETURN_IF_ERROR(ValidateRetargetOptions(options));
  auto fail = [&](const std::string& why) {
    return MakeError(ErrorCode::kNotFound, rig.file_name, "",
                     why + " (bones: " + RigJointList(rig) + ")");
  };
  RetargetSetup setup;
  setup.head = options.head.empty() ? FindRigHead(rig) : rig.Find(options.head);
  if (setup.head < 0) {
    return fail(options.head.empty()
                    ? "no head bone found by name in the target rig; name it with --joint"
                    : "the target rig has no bone " + internal::QuoteToken(options.head) +
                          " (--joint)");
  }
  const int head_parent = rig.joints[static_cast<size_t>(setup.head)].parent;
  if (options.neck.empty()) {
    setup.neck = head_parent;
  } else {
    setup.neck = rig.Find(options.neck);
    if (setup.neck < 0) {
      return fail("the target rig has no bone " + internal::QuoteToken(options.neck) +
                  " (--parent)");
    }
    bool ancestor = false;
    for (int j = head_parent; j >= 0; j = rig.joints[static_cast<size_t>(j)].parent) {
      ancestor = ancestor || j == setup.neck;
    }
    if (!ancestor) {
      return fail("the neck bone " + internal::QuoteToken(options.neck) +
                  " (--parent) is not an ancestor of the head bone " +
                  internal::QuoteToken(rig.joints[static_cast<size_t>(setup.head)].name));
    }
  }
  // Rotations compose through uniform scales only; a non-uniform one shears its children.
  for (int j = setup.head; j >= 0; j = rig.joints[static_cast<size_t>(j)].parent) {
    if (!UniformPositiveScale(rig.joints[static_cast<size_t>(j)].rest_scale)) {
      return MakeError(ErrorCode::kData, rig.file_name, "",
                       "bone " + internal::QuoteToken(rig.joints[static_cast<size_t>(j)].name) +
                           " has a non-uniform or negative scale: rotations of the head cannot "
                           "be kept exact below it; apply the scale in the authoring tool first");
    }
  }
  setup.neck_share = setup.neck >= 0 ? options.neck_share : 0.0;
  setup.rig_from_canonical = rig.canonical_from_rig.conjugate();
  setup.head_rest_world = rig.RestWorldRotation(setup.head);
  setup.head_parent_rest_world = rig.RestWorldRotation(head_parent);
  if (setup.neck >= 0) {
    setup.neck_rest_world = rig.RestWorldRotation(setup.neck);
    setup.neck_parent_rest_world =
        rig.RestWorldRotation(rig.joints[static_cast<size_t>(setup.neck)].parent);
  }
  return setup;
}

Eigen::Quaterniond PartialRotation(const Eigen::Quaterniond& rotation, double fraction) {
  Eigen::Quaterniond q = rotation.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::AngleAxisd axis_angle(q);
  return Eigen::Quaterniond(Eigen::AngleAxisd(axis_angle.angle() * fraction, axis_angle.axis()));
}

RigPose RetargetPose(const RetargetSetup& setup, const Rig& rig,
                     const Eigen::Quaterniond& rotation) {
  // The canonical rotation as a change of world orientation in the rig's axes.
  const Eigen::Quaterniond to_rig = setup.rig_from_canonical;
  const Eigen::Quaterniond head_delta = to_rig * rotation.normalized() * to_rig.conjugate();
  RigPose pose;
  Eigen::Quaterniond neck_delta = Eigen::Quaterniond::Identity();
  if (setup.neck >= 0) {
    neck_delta = to_rig * PartialRotation(rotation, setup.neck_share) * to_rig.conjugate();
    pose.neck_local =
        (setup.neck_parent_rest_world.conjugate() * neck_delta * setup.neck_rest_world)
            .normalized();
    if (setup.neck_share == 0.0) {
      pose.neck_local = rig.joints[static_cast<size_t>(setup.neck)].rest_rotation;
    }
  }
  // Everything below the neck turned by neck_delta: the head's parent is now at
  // neck_delta * its rest, and the head must end at head_delta * its rest.
  pose.head_local = (setup.head_parent_rest_world.conjugate() * neck_delta.conjugate() *
                     head_delta * setup.head_rest_world)
                        .normalized();
  return pose;
}

}  // namespace headmotion::motion
