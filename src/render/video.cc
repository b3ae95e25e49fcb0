#include "headmotion/render/video.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "headmotion/audio/decode.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/child_process.h"
#include "headmotion/core/text.h"
#include "render/subprocess.h"

namespace headmotion::render {
namespace {

namespace fs = std::filesystem;

Status CheckOutputPath(const std::string& path) {
  if (!EndsWith(ToLower(path), ".mp4")) {
    return MakeError(ErrorCode::kInvalidArgument, path, "",
                     "unsupported video format (the name must end in .mp4)");
  }
  return CheckWritable(path);
}

Status CheckOptions(const VideoOptions& options, size_t tracks, int width, int height) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "video size " + std::to_string(width) + "x" + std::to_string(height) +
                         " must be positive and even in both directions (H.264 4:2:0)");
  }
  if (!options.labels.empty() && options.labels.size() != tracks) {
    return MakeError(ErrorCode::kInvalidArgument,
                     std::to_string(options.labels.size()) + " labels given for " +
                         std::to_string(tracks) + " motion files (give one per file)");
  }
  if (options.crf < 0 || options.crf > 51) {
    return MakeError(ErrorCode::kInvalidArgument, "crf must be 0 - 51");
  }
  if (options.preset.empty() ||
      options.preset.find_first_not_of("abcdefghijklmnopqrstuvwxyz") != std::string::npos) {
    return MakeError(ErrorCode::kInvalidArgument, "invalid x264 preset '" + options.preset + "'");
  }
  if (options.audio_bitrate_kbps < 16 || options.audio_bitrate_kbps > 512) {
    return MakeError(ErrorCode::kInvalidArgument, "audio bitrate must be 16 - 512 kbit/s");
  }
  if (!(options.stall_timeout_s > 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "the stall timeout must be positive");
  }
  if (options.fps < 0.0 || !std::isfinite(options.fps)) {
    return MakeError(ErrorCode::kInvalidArgument, "fps must be positive");
  }
  return Status::Ok();
}

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

}  // namespace

void DefaultFrameSize(size_t tracks, int* width, int* height) {
  *height = 480;
  *width = tracks <= 1 ? 640 : 480 * static_cast<int>(tracks);
}

std::vector<std::string> Labels(const VideoOptions& options,
                                const std::vector<motion::HeadTrack>& tracks) {
  if (!options.labels.empty()) return options.labels;
  std::vector<std::string> labels;
  for (const motion::HeadTrack& t : tracks) {
    labels.push_back(t.info.source_file.empty()
                         ? std::string("track ") + std::to_string(labels.size() + 1)
                         : fs::path(t.info.source_file).filename().string());
  }
  return labels;
}

Result<Image> RenderStill(std::vector<motion::HeadTrack> tracks, double time_s,
                          const VideoOptions& options) {
  if (tracks.empty()) return MakeError(ErrorCode::kInvalidArgument, "no head track to render");
  int width = options.width, height = options.height;
  if (width == 0 && height == 0) DefaultFrameSize(tracks.size(), &width, &height);
  HM_RETURN_IF_ERROR(CheckOptions(options, tracks.size(), width, height));
  if (!std::isfinite(time_s)) return MakeError(ErrorCode::kInvalidArgument, "time must be finite");
  std::vector<std::string> labels = Labels(options, tracks);
  Result<TrackPoses> poses = TrackPoses::Create(std::move(tracks), options.fps);
  if (!poses) return poses.error();
  Result<FrameRenderer> frames = FrameRenderer::Create(width, height, labels, options.layout);
  if (!frames) return frames.error();
  const double at = std::round((time_s - poses->start_time_s()) * poses->fps());
  const int64_t frame =
      static_cast<int64_t>(std::clamp(at, 0.0, static_cast<double>(poses->frame_count() - 1)));
  std::vector<HeadPose> pose(poses->track_count());
  for (size_t k = 0; k < pose.size(); ++k) pose[k] = poses->Pose(k, frame);
  Image image(width, height);
  frames->Render(pose, poses->time_s(frame), &image);
  return image;
}

Result<VideoReport> WriteVideo(std::vector<motion::HeadTrack> tracks, const std::string& path,
                               const VideoOptions& options) {
  if (tracks.empty()) return MakeError(ErrorCode::kInvalidArgument, "no head track to render");
  int width = options.width, height = options.height;
  if (width == 0 && height == 0) DefaultFrameSize(tracks.size(), &width, &height);
  HM_RETURN_IF_ERROR(CheckOptions(options, tracks.size(), width, height));
  HM_RETURN_IF_ERROR(CheckOutputPath(path));
  VideoReport report;
  if (!options.audio_path.empty()) {
    Result<audio::AudioInfo> info = audio::Probe(options.audio_path);
    if (!info) return info.error().InFile(options.audio_path);
    if (info->frames <= 0) {
      return MakeError(ErrorCode::kData, options.audio_path, "", "the recording is empty");
    }
    report.has_audio = true;
  }
  Result<std::string> ffmpeg = FindProgram(options.ffmpeg);
  if (!ffmpeg) {
    Error e = ffmpeg.error();
    e.message += " (video encoding runs the ffmpeg program; install Debian's ffmpeg package)";
    return e;
  }

  std::vector<std::string> labels = Labels(options, tracks);
  Result<TrackPoses> poses = TrackPoses::Create(std::move(tracks), options.fps);
  if (!poses) return poses.error();
  Result<FrameRenderer> frames = FrameRenderer::Create(width, height, labels, options.layout);
  if (!frames) return frames.error();

  report.frames = poses->frame_count();
  report.fps = poses->fps();
  report.duration_s = poses->duration_s();
  report.width = width;
  report.height = height;

  // ffmpeg writes a temporary file beside the target, renamed over it once complete.
  ExternalOutput temp;
  HM_RETURN_IF_ERROR(temp.Open(path, ".mp4"));
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {"-hide_banner",
                                   "-nostdin",
                                   "-loglevel",
                                   "error",
                                   "-y",
                                   "-f",
                                   "rawvideo",
                                   "-pix_fmt",
                                   "rgb24",
                                   "-video_size",
                                   size,
                                   "-framerate",
                                   FormatDouble(report.fps, 12),
                                   "-i",
                                   "pipe:0"};
  if (report.has_audio) {
    const double start = poses->start_time_s();
    if (start > 0.0) {
      args.insert(args.end(), {"-ss", FormatDouble(start, 12)});
    }
    args.insert(args.end(), {"-i", options.audio_path, "-map", "0:v:0", "-map", "1:a:0"});
    // Pads with silence so that a recording shorter than the motion still lasts as long as
    // the video; -t below cuts a longer one. A track starting before the audio delays it.
    std::string filter = "apad";
    if (start < 0.0) {
      filter = "adelay=delays=" + FormatDouble(-start * 1000.0, 9) + ":all=1," + filter;
    }
    args.insert(args.end(), {"-af", filter, "-c:a", "aac", "-b:a",
                             std::to_string(options.audio_bitrate_kbps) + "k"});
  } else {
    args.insert(args.end(), {"-map", "0:v:0"});
  }
  args.insert(args.end(),
              {"-c:v", "libx264", "-preset", options.preset, "-crf", std::to_string(options.crf),
               "-pix_fmt", "yuv420p", "-t", FormatDouble(report.duration_s, 12), "-movflags",
               "+faststart", "-f", "mp4", temp.temp_path()});

  Subprocess encoder;
  HM_RETURN_IF_ERROR(encoder.Start(*ffmpeg, args));
  auto ffmpeg_error = [&](const std::string& what) {
    std::string line = ReplaceAll(encoder.LastErrorLine(), temp.temp_path(), path);
    return MakeError(ErrorCode::kIo, path, "", what + (line.empty() ? std::string() : ": " + line));
  };

  Image image(width, height);
  std::vector<HeadPose> pose(poses->track_count());
  for (int64_t f = 0; f < report.frames; ++f) {
    for (size_t k = 0; k < pose.size(); ++k) pose[k] = poses->Pose(k, f);
    frames->Render(pose, poses->time_s(f), &image);
    Status sent = encoder.Write(image.rgb.data(), image.rgb.size(), options.stall_timeout_s);
    if (!sent) {
      Result<int> code = encoder.Finish(options.stall_timeout_s);
      std::string what = "ffmpeg stopped at frame " + std::to_string(f) + " (" +
                         sent.error().message +
                         (code ? ", exit " + std::to_string(*code) : std::string()) + ")";
      return ffmpeg_error(what);
    }
    if (options.progress) options.progress(f + 1, report.frames);
  }
  Result<int> code = encoder.Finish(options.stall_timeout_s);
  if (!code) return code.error().InFile(path);
  if (*code != 0) return ffmpeg_error("ffmpeg failed (exit " + std::to_string(*code) + ")");
  std::error_code ec;
  if (fs::file_size(temp.temp_path(), ec) == 0 || ec) {
    return MakeError(ErrorCode::kIo, path, "", "ffmpeg wrote no output");
  }
  HM_RETURN_IF_ERROR(temp.Commit());
  return report;
}

}  // namespace headmotion::render
