// headmotion render: MP4 video of head tracks, side by side, with the speech they go with.
//
// Every frame is drawn by FrameRenderer (frame_layout.h) and piped as raw RGB into Debian's
// ffmpeg program, run as a child process (found on PATH; never linked), which encodes H.264
// (libx264, yuv420p) and muxes the audio as AAC into an MP4 file.
//
// Timeline: the video runs at `fps` (default: the first track's rate; other tracks are
// resampled) from the earliest track start to the latest track end (TrackPoses). The audio is
// placed on the same timeline (the tracks' start_time_s are times on the audio), cut at the
// video's end or padded with silence to it, so that both streams last equally long. Without an
// audio file the MP4 holds the video stream only.
//
// The output is written atomically: ffmpeg encodes into a temporary file beside the target,
// renamed over it only when ffmpeg succeeded; on any failure the temporary is removed, the child
// is reaped, and the Error names the file concerned.
//
//   render::VideoOptions options;
//   options.labels = {"captured", "synthesised"};
//   options.audio_path = "take.wav";
//   Status s = render::WriteVideo({captured, synthesised}, "side_by_side.mp4", options);
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/render/frame_layout.h"

namespace headmotion::render {

struct VideoOptions {
  // Frame size (pixels, both even). 0 x 0: 640 x 480 for one track, 480 N x 480 for N tracks.
  int width = 0;
  int height = 0;
  // Frames per second; 0 = the first track's rate.
  double fps = 0.0;
  // One per track; empty = the tracks' source file names.
  std::vector<std::string> labels;
  // Speech to mux (anything libsndfile reads); empty = video only.
  std::string audio_path;
  // The ffmpeg program: a name looked up on PATH, or a path.
  std::string ffmpeg = "ffmpeg";
  // libx264 constant rate factor (0 - 51, lower = better) and speed preset.
  int crf = 20;
  std::string preset = "veryfast";
  int audio_bitrate_kbps = 128;
  // ffmpeg is killed (and the run fails) when it reads no frame data for this long, or has not
  // exited this long after the last frame (seconds).
  double stall_timeout_s = 120.0;
  FrameLayoutOptions layout;
  // Called after each frame is handed to the encoder: (frames done, total).
  std::function<void(int64_t, int64_t)> progress;
};

struct VideoReport {
  int64_t frames = 0;
  double fps = 0.0;
  double duration_s = 0.0;
  int width = 0;
  int height = 0;
  bool has_audio = false;
};

// The default frame size of VideoOptions for `tracks` tracks.
void DefaultFrameSize(size_t tracks, int* width, int* height);

// Renders and encodes; see the overview.
Result<VideoReport> WriteVideo(std::vector<motion::HeadTrack> tracks, const std::string& path,
                               const VideoOptions& options);

// The one frame of that video nearest to `time_s` (seconds on the audio timeline; clamped to
// the video), e.g. to write as a PNG still. The audio and encoder options are not used.
Result<Image> RenderStill(std::vector<motion::HeadTrack> tracks, double time_s,
                          const VideoOptions& options);

}  // namespace headmotion::render
