// A head track as a two-joint BVH skeleton (parent -> head), the form BVH tools import.
#include "headmotion/motion/export.h"

#include <cmath>
#include <numbers>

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
