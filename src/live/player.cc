#include "headmotion/live/player.h"

#include <chrono>
#include <cmath>
#include <thread>

namespace headmotion::live {
namespace {

using Clock = std::chrono::steady_clock;

bool Stopped(const PlayOptions& options) {
  return options.stop && options.stop->load(std::memory_order_relaxed);
}

// Sleeps until `due` in slices short enough to notice a stop request; false when stopped.
bool WaitUntil(Clock::time_point due, const PlayOptions& options) {
  constexpr auto kSlice = std::chrono::milliseconds(20);
  while (true) {
    if (Stopped(options)) return false;
    const auto now = Clock::now();
    if (now >= due) return true;
    std::this_thread::sleep_until(std::min(due, now + kSlice));
  }
}

// The rig's head (and sharing neck) rotations for the pose's head rotation.
void AddBones(const motion::Rig& rig, const motion::RetargetSetup& setup, Pose* pose) {
  const motion::RigPose bones = motion::RetargetPose(setup, rig, pose->rotation);
  pose->bones[0] = {rig.joints[static_cast<size_t>(setup.head)].name, bones.head_local};
  pose->bone_count = 1;
  if (setup.neck >= 0 && setup.neck_share > 0.0) {
    pose->bones[1] = {rig.joints[static_cast<size_t>(setup.neck)].name, bones.neck_local};
    pose->bone_count = 2;
  }
}

}  // namespace

Result<PlayReport> PlayTrack(const motion::HeadTrack& track, SenderSet& senders,
                             const PlayOptions& options) {
  if (!std::isfinite(options.speed) || options.speed <= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument, "", "", "--speed must be a number > 0");
  }
  HM_RETURN_IF_ERROR(motion::Validate(track));
  PlayReport report;
  const Clock::time_point start = Clock::now();
  const double duration = track.duration_s();
  for (int64_t loop = 0; loop == 0 || options.loop; ++loop) {
    ++report.loops;
    const double offset = static_cast<double>(loop) * duration;
    for (int64_t i = 0; i < track.size(); ++i) {
      const double wall_s = (offset + static_cast<double>(i) / track.fps) / options.speed;
      const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(wall_s));
      if (!WaitUntil(due, options)) {
        report.stopped = true;
        return report;
      }
      report.media_s = offset + static_cast<double>(i + 1) / track.fps;
      if (!track.is_valid(i)) continue;
      Pose pose = PoseAt(track, i, offset);
      if (options.rig && options.retarget) AddBones(*options.rig, *options.retarget, &pose);
      senders.Send(pose);
      ++report.poses;
    }
  }
  return report;
}

}  // namespace headmotion::live
