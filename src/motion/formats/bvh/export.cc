// A head track as a two-joint BVH skeleton (parent -> head), the form BVH tools import.
#include "headmotion/motion/export.h"

#include <cmath>
#include <numbers>
#include <optional>

#include "headmotion/core/text.h"
#include "headmotion/motion/rotation.h"
#include "motion/export_internal.h"

namespace headmotion::motion {
namespace internal {

Status CheckExportable(const HeadTrack& track, const char* format_name, bool needs_every_frame) {
  HM_RETURN_IF_ERROR(Validate(track));
  if (!needs_every_frame) return Status::Ok();
  std::vector<Gap> gaps = track.Gaps();
  if (gaps.empty()) return Status::Ok();
  int64_t missing = 0;
  for (const Gap& g : gaps) missing += g.frame_count;
  return MakeError(ErrorCode::kData, "", "frame " + std::to_string(gaps.front().first_frame),
                   std::to_string(missing) + " frames have no head sample (first gap at " +
                       FormatDouble(track.time_s(gaps.front().first_frame), 6) + " s) and " +
                       format_name +
                       " cannot mark gaps: fill them first, or write .csv or .json, "
                       "which keep the validity mask");
}

}  // namespace internal

namespace {

BvhChannel RotationChannel(char axis) {
  return axis == 'X'   ? BvhChannel::kXrotation
         : axis == 'Y' ? BvhChannel::kYrotation
                       : BvhChannel::kZrotation;
}

// The multiple of 360 degrees that puts `angle` nearest `previous`: Euler angles that stay
// continuous across the +-180 wrap keep curve editors and interpolating importers smooth.
double Unwrapped(double angle, double previous) {
  return angle - 360.0 * std::round((angle - previous) / 360.0);
}

}  // namespace

Result<BvhFile> HeadTrackToBvh(const HeadTrack& track, const ExportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateExportOptions(options));
  HM_RETURN_IF_ERROR(internal::CheckExportable(track, "BVH", true));
  const bool translation = options.translation && track.has_translation();
  const double unit = options.bvh_metres_per_unit;
  const char* order = RotationOrderName(options.rotation_order);

  BvhFile bvh;
  BvhJoint root;
  root.name = options.parent_name;
  root.channels = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
  for (int k = 0; k < 3; ++k) root.channels.push_back(RotationChannel(order[k]));
  BvhJoint head;
  head.name = options.joint_name;
  head.parent = 0;
  head.offset = Eigen::Vector3d(0.0, options.neck_offset_m / unit, 0.0);
  head.first_channel = 6;
  if (translation) {
    head.channels = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
  }
  for (int k = 0; k < 3; ++k) head.channels.push_back(RotationChannel(order[k]));
  BvhJoint end;
  end.parent = 1;
  end.end_site = true;
  end.offset = Eigen::Vector3d(0.0, options.head_length_m / unit, 0.0);
  end.first_channel = head.first_channel + static_cast<int>(head.channels.size());
  bvh.channel_count = end.first_channel;
  bvh.joints = {root, head, end};
  bvh.frame_time_s = 1.0 / track.fps;
  bvh.declared_frames = track.size();

  bvh.values.reserve(static_cast<size_t>(track.size()) * static_cast<size_t>(bvh.channel_count));
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (int64_t i = 0; i < track.size(); ++i) {
    bvh.values.insert(bvh.values.end(), 6, 0.0);  // The parent stays at rest.
    if (translation) {
      for (int k = 0; k < 3; ++k) bvh.values.push_back(track.translations_m[i][k] / unit);
    }
    Eigen::Vector3d angles =
        ToEulerAngles(track.rotations[i], options.rotation_order) * kDegreesPerRadian;
    for (int k = 0; k < 3; ++k) {
      if (i > 0) angles[k] = Unwrapped(angles[k], previous[k]);
      bvh.values.push_back(angles[k]);
    }
    previous = angles;
  }
  HM_RETURN_IF_ERROR(CheckBvhFile(bvh));
  return bvh;
}

}  // namespace headmotion::motion

namespace headmotion::motion {

Result<BvhFile> RigMotionToBvh(const HeadTrack& track, const Rig& rig, const RetargetSetup& setup,
                               const ExportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateExportOptions(options));
  HM_RETURN_IF_ERROR(internal::CheckExportable(track, "BVH", true));
  if (!rig.bvh) {
    return MakeError(ErrorCode::kInvalidArgument, rig.file_name, "",
                     "a glTF target rig is written as .gltf or .glb, not .bvh (BVH bones have no "
                     "rest orientation to keep)");
  }
  BvhFile bvh = *rig.bvh;
  bvh.file_name.clear();
  bvh.notes.clear();
  std::vector<int> joint_of_bone;  // Rig joint -> BVH joint.
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    if (!bvh.joints[j].end_site) joint_of_bone.push_back(static_cast<int>(j));
  }
  // The columns and Euler order of a bone's rotation channels.
  struct Rotated {
    int joint = -1;
    std::vector<int> columns;
    RotationOrder order = RotationOrder::kYXZ;
  };
  auto rotated = [&](int bone) -> Result<Rotated> {
    Rotated r;
    r.joint = joint_of_bone[static_cast<size_t>(bone)];
    const BvhJoint& joint = bvh.joints[static_cast<size_t>(r.joint)];
    std::string axes;
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      if (!IsBvhRotation(joint.channels[c])) continue;
      r.columns.push_back(joint.first_channel + static_cast<int>(c));
      axes += static_cast<char>('X' + BvhChannelAxis(joint.channels[c]));
    }
    Result<RotationOrder> order = ParseRotationOrder(axes);
    if (axes.size() != 3 || !order) {
      return MakeError(ErrorCode::kData, rig.file_name, "line " + std::to_string(joint.line),
                       "joint " + joint.name +
                           " needs three rotation channels about X, Y and Z to carry the head "
                           "motion (it has '" +
                           axes + "')");
    }
    r.order = *order;
    return r;
  };
  Result<Rotated> head = rotated(setup.head);
  if (!head) return head.error();
  std::optional<Rotated> neck;
  if (setup.neck >= 0 && setup.neck_share > 0.0) {
    Result<Rotated> n = rotated(setup.neck);
    if (!n) return n.error();
    neck = *n;
  }
  // Every other channel holds the rest pose: rotations zero, positions at the rig's first
  // frame (a root's place in the scene) or, in a file without frames, at the OFFSET.
  std::vector<double> rest(static_cast<size_t>(bvh.channel_count), 0.0);
  for (const BvhJoint& joint : bvh.joints) {
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      if (IsBvhRotation(joint.channels[c])) continue;
      const size_t column = static_cast<size_t>(joint.first_channel) + c;
      rest[column] = rig.bvh->frames() > 0 ? rig.bvh->frame(0)[column]
                                           : joint.offset[BvhChannelAxis(joint.channels[c])];
    }
  }
  bvh.frame_time_s = 1.0 / track.fps;
  bvh.declared_frames = track.size();
  bvh.declared_frames_line = 0;
  bvh.values.clear();
  bvh.values.reserve(rest.size() * static_cast<size_t>(track.size()));
  Eigen::Vector3d previous_head = Eigen::Vector3d::Zero(), previous_neck = previous_head;
  auto put = [&](const Rotated& r, const Eigen::Quaterniond& q, Eigen::Vector3d* previous,
                 size_t row, bool first) {
    Eigen::Vector3d angles = ToEulerAngles(q, r.order) * kDegreesPerRadian;
    for (int k = 0; k < 3; ++k) {
      if (!first) angles[k] = Unwrapped(angles[k], (*previous)[k]);
      bvh.values[row + static_cast<size_t>(r.columns[static_cast<size_t>(k)])] = angles[k];
    }
    *previous = angles;
  };
  for (int64_t i = 0; i < track.size(); ++i) {
    const size_t row = bvh.values.size();
    bvh.values.insert(bvh.values.end(), rest.begin(), rest.end());
    const RigPose pose = RetargetPose(setup, rig, track.rotations[i]);
    put(*head, pose.head_local, &previous_head, row, i == 0);
    if (neck) put(*neck, pose.neck_local, &previous_neck, row, i == 0);
  }
  HM_RETURN_IF_ERROR(CheckBvhFile(bvh));
  return bvh;
}

}  // namespace headmotion::motion
