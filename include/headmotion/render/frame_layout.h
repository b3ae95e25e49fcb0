// headmotion render: several head tracks side by side in one video frame.
//
// The frame is cut into equal panels, left to right, one per track. Each panel shows the ball
// head of ball_head.h with the track's label at its top left and, at its bottom left, the pose
// as yaw / pitch / roll in degrees ("no data" where the track has no sample). The frame's
// bottom right shows the time in seconds on the audio timeline.
//
//   Result<render::FrameRenderer> frames = render::FrameRenderer::Create(1280, 480, {"a", "b"},
//   {}); render::Image image(1280, 480); std::vector<render::HeadPose> poses = {pose_a, pose_b};
//   frames->Render(poses, /*time_s=*/1.25, &image);
//
// TrackPoses puts tracks of any frame rates on one timeline: see below.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/render/ball_head.h"

namespace headmotion::render {

struct FrameLayoutOptions {
  BallHeadOptions head;
  bool show_angles = true;  // The per-panel yaw / pitch / roll readout.
  bool show_time = true;    // The time stamp.
  // Text size (pixels); 0 = from the frame's height (height / 26, 11 - 28 px).
  double text_size_px = 0.0;
};

struct PanelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

class FrameRenderer {
 public:
  // One panel per label (1 - 16 panels), each at least 32 x 32 px.
  static Result<FrameRenderer> Create(int width, int height, std::vector<std::string> labels,
                                      const FrameLayoutOptions& options);

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<PanelRect>& panels() const { return panels_; }

  // Draws one frame; `poses` holds one pose per panel. `image` must be width x height.
  void Render(std::span<const HeadPose> poses, double time_s, Image* image) const;

 private:
  struct Panel;
  FrameRenderer() = default;

  int width_ = 0;
  int height_ = 0;
  double text_px_ = 14.0;
  FrameLayoutOptions options_;
  std::vector<PanelRect> panels_;
  std::vector<std::shared_ptr<const Panel>> panel_state_;
};

// Tracks on one video timeline: frame 0 lies at the earliest start_time_s of the tracks
// (their common audio timeline), the last frame at the latest end, at `fps` frames per second.
// Tracks at another rate are resampled (motion::Resample, slerp). Each track's translation is
// drawn relative to its rest position, the mean of its valid frames' translations, so that a
// track whose head is offset from its reference joint is still centred. Frames before a track's
// start, after its end, or in its gaps are invalid poses.
class TrackPoses {
 public:
  // fps <= 0: the first track's rate.
  static Result<TrackPoses> Create(std::vector<motion::HeadTrack> tracks, double fps);

  double fps() const { return fps_; }
  double start_time_s() const { return start_s_; }
  int64_t frame_count() const { return frames_; }
  double duration_s() const { return static_cast<double>(frames_) / fps_; }
  double time_s(int64_t frame) const { return start_s_ + static_cast<double>(frame) / fps_; }
  size_t track_count() const { return tracks_.size(); }
  const motion::HeadTrack& track(size_t i) const { return tracks_[i]; }

  HeadPose Pose(size_t track, int64_t frame) const;

 private:
  TrackPoses() = default;
  double fps_ = 0.0;
  double start_s_ = 0.0;
  int64_t frames_ = 0;
  std::vector<motion::HeadTrack> tracks_;
  std::vector<Eigen::Vector3d> rest_m_;
};

// "yaw +12.3°  pitch -4.0°  roll +1.2°" for a rotation.
std::string FormatAngles(const Eigen::Quaterniond& rotation);

}  // namespace headmotion::render
