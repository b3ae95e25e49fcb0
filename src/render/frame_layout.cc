#include "headmotion/render/frame_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "headmotion/core/text.h"
#include "render/overlay.h"

namespace headmotion::render {
namespace {

constexpr Rgb8 kInk{25, 28, 36};
constexpr Rgb8 kPaper{255, 255, 255};
constexpr Rgb8 kMuted{95, 100, 112};
constexpr Rgb8 kSeparator{70, 74, 84};

std::string Degrees(const char* name, double radians) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%s %+.1f\u00b0", name, radians * 180.0 / M_PI);
  return buffer;
}

}  // namespace

struct FrameRenderer::Panel {
  Panel(int w, int h, const BallHeadOptions& options) : head(w, h, options) {}
  BallHeadRenderer head;
  TextOverlay label;
};

std::string FormatAngles(const Eigen::Quaterniond& rotation) {
  motion::YawPitchRoll a = motion::ToYawPitchRoll(rotation);
  return Degrees("yaw", a.yaw) + "  " + Degrees("pitch", a.pitch) + "  " + Degrees("roll", a.roll);
}

Result<FrameRenderer> FrameRenderer::Create(int width, int height, std::vector<std::string> labels,
                                            const FrameLayoutOptions& options) {
  if (Status cairo = LoadCairo(); !cairo) return cairo.error();
  const int n = static_cast<int>(labels.size());
  if (n < 1 || n > 16) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "frame layout: 1 - 16 panels (got " + std::to_string(n) + ")");
  }
  if (width < 32 * n || height < 32 || width > 16384 || height > 16384) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "frame layout: " + std::to_string(width) + "x" + std::to_string(height) +
                         " is too small for " + std::to_string(n) +
                         " panels of at least 32x32 px (or larger than 16384)");
  }
  if (!(options.head.view_height_m > 0.0) || !(options.head.camera_distance_m > 0.3) ||
      !std::isfinite(options.head.translation_gain)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "frame layout: the view height must be > 0 and the camera distance > 0.3 m");
  }
  FrameRenderer r;
  r.width_ = width;
  r.height_ = height;
  r.options_ = options;
  const double panel_w = static_cast<double>(width) / n;
  r.text_px_ = options.text_size_px > 0.0
                   ? options.text_size_px
                   : std::clamp(std::min(height / 26.0, panel_w / 12.0), 11.0, 28.0);
  for (int i = 0; i < n; ++i) {
    PanelRect rect;
    rect.x = i * width / n;
    rect.width = (i + 1) * width / n - rect.x;
    rect.height = height;
    r.panels_.push_back(rect);
    auto panel = std::make_shared<Panel>(rect.width, rect.height, options.head);
    TextStyle style;
    style.size_px = r.text_px_ * 1.1;
    style.bold = true;
    style.color = kInk;
    style.box = kPaper;
    style.box_opacity = 0.75;
    panel->label = MakeText(rect.x + 0.6 * r.text_px_, 1.6 * r.text_px_, labels[i], style);
    r.panel_state_.push_back(std::move(panel));
  }
  return r;
}

void FrameRenderer::Render(std::span<const HeadPose> poses, double time_s, Image* image) const {
  HM_ASSERT(image != nullptr && image->width == width_ && image->height == height_);
  HM_ASSERT(poses.size() == panels_.size());
  const double line = 1.25 * text_px_;
  for (size_t i = 0; i < panels_.size(); ++i) {
    const PanelRect& rect = panels_[i];
    const Panel& panel = *panel_state_[i];
    panel.head.Render(poses[i], image, rect.x, rect.y);
    Blend(panel.label, image);
    TextStyle style;
    style.size_px = text_px_;
    style.color = kMuted;
    if (!poses[i].valid) {
      style.align = 0.5;
      style.bold = true;
      DrawText(image, rect.x + 0.5 * rect.width, 0.5 * height_, "no data", style);
    } else if (options_.show_angles) {
      motion::YawPitchRoll a = motion::ToYawPitchRoll(poses[i].rotation);
      const std::string lines[3] = {Degrees("yaw", a.yaw), Degrees("pitch", a.pitch),
                                    Degrees("roll", a.roll)};
      const double x = rect.x + 0.6 * text_px_;
      const double y = height_ - 0.6 * text_px_;
      // One box behind the three lines, sized for the widest possible readout.
      const double box_w = TextWidth("pitch -180.0\u00b0", style);
      Mask box = DrawMask(
          static_cast<int>(x - 0.35 * text_px_), static_cast<int>(y - 2 * line - 1.1 * text_px_),
          static_cast<int>(box_w + 0.7 * text_px_), static_cast<int>(2 * line + 1.5 * text_px_),
          [](cairo_t* cr) { Cairo().cairo_paint(cr); });
      Blend(box, kPaper, 0.7, image);
      style.color = kInk;
      for (int k = 0; k < 3; ++k) DrawText(image, x, y - (2 - k) * line, lines[k], style);
    }
  }
  // Separators between panels.
  for (size_t i = 1; i < panels_.size(); ++i) {
    const int x = panels_[i].x;
    for (int y = 0; y < height_; ++y) {
      for (int dx = -1; dx <= 0; ++dx) {
        uint8_t* p = image->pixel(x + dx, y);
        p[0] = kSeparator.r;
        p[1] = kSeparator.g;
        p[2] = kSeparator.b;
      }
    }
  }
  if (options_.show_time) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.2f s", time_s);
    TextStyle style;
    style.size_px = text_px_;
    style.bold = true;
    style.color = kInk;
    style.align = 1.0;
    style.box = kPaper;
    style.box_opacity = 0.75;
    DrawText(image, width_ - 0.6 * text_px_, height_ - 0.6 * text_px_, stamp, style);
  }
}

Result<TrackPoses> TrackPoses::Create(std::vector<motion::HeadTrack> tracks, double fps) {
  if (tracks.empty()) return MakeError(ErrorCode::kInvalidArgument, "no head track to render");
  if (!(fps > 0.0)) fps = tracks.front().fps;
  if (!std::isfinite(fps) || fps > 1000.0) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "frame rate must be > 0 and at most 1000 fps (got " + FormatDouble(fps, 6) + ")");
  }
  TrackPoses poses;
  poses.fps_ = fps;
  double start = tracks.front().start_time_s, end = start;
  for (motion::HeadTrack& track : tracks) {
    Status valid = motion::Validate(track);
    if (!valid) return valid.error().InFile(track.info.source_file);
    if (std::abs(track.fps - fps) > 1e-9 * fps) {
      Result<motion::HeadTrack> resampled = motion::Resample(track, fps);
      if (!resampled) return resampled.error().InFile(track.info.source_file);
      track = std::move(*resampled);
    }
    start = std::min(start, track.start_time_s);
    end = std::max(end, track.start_time_s + track.duration_s());
    Eigen::Vector3d rest = Eigen::Vector3d::Zero();
    int64_t count = 0;
    for (int64_t i = 0; i < track.size() && track.has_translation(); ++i) {
      if (!track.is_valid(i)) continue;
      rest += track.translations_m[static_cast<size_t>(i)];
      ++count;
    }
    poses.rest_m_.push_back(count > 0 ? Eigen::Vector3d(rest / static_cast<double>(count))
                                      : Eigen::Vector3d::Zero());
  }
  poses.start_s_ = start;
  poses.frames_ = std::max<int64_t>(1, std::llround((end - start) * fps));
  poses.tracks_ = std::move(tracks);
  return poses;
}

HeadPose TrackPoses::Pose(size_t index, int64_t frame) const {
  const motion::HeadTrack& track = tracks_[index];
  HeadPose pose;
  const double at = (time_s(frame) - track.start_time_s) * fps_;
  const int64_t i = std::llround(at);
  if (i < 0 || i >= track.size() || !track.is_valid(i)) {
    pose.valid = false;
    return pose;
  }
  pose.rotation = track.rotations[static_cast<size_t>(i)];
  if (track.has_translation()) {
    pose.translation_m = track.translations_m[static_cast<size_t>(i)] - rest_m_[index];
  }
  return pose;
}

}  // namespace headmotion::render
