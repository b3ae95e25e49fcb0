// `headmotion render MOTION [MOTION...] [--audio AUDIO] -o OUT.mp4 [--labels A,B,...]
//                    [--size WxH] [--fps F]`
// Draws each head track as a ball head, side by side, and encodes an MP4 with the speech.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_args.h"
#include "command.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/import.h"
#include "headmotion/render/video.h"

namespace headmotion::cli {
namespace {

struct RenderArgs {
  std::vector<std::string> motions;
  std::string audio;
  std::string output;
  std::vector<std::string> labels;
  std::string size;
  double fps = 0.0;
  int crf = 20;
  std::string preset = "veryfast";
  std::string ffmpeg = "ffmpeg";
  bool quiet = false;
  double still_time_s = 0.0;
};

Status ParseSize(const std::string& text, int* width, int* height) {
  const std::string lower = ToLower(text);  // Split returns views into it.
  std::vector<std::string_view> parts = Split(lower, 'x');
  std::optional<long long> w, h;
  if (parts.size() == 2) {
    w = ParseInt(parts[0]);
    h = ParseInt(parts[1]);
  }
  if (!w || !h || *w <= 0 || *h <= 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--size '" + text + "' must be WIDTHxHEIGHT in pixels, e.g. 640x480");
  }
  if (*w > 16384 || *h > 16384) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--size '" + text + "' is too large: width and height are at most 16384");
  }
  *width = static_cast<int>(*w);
  *height = static_cast<int>(*h);
  return Status::Ok();
}

int Run(const RenderArgs& args) {
  render::VideoOptions options;
  if (!args.size.empty()) {
    Status parsed = ParseSize(args.size, &options.width, &options.height);
    if (!parsed) return ReportError(parsed.error());
  }
  if (!args.labels.empty() && args.labels.size() != args.motions.size()) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument,
                                 "--labels gives " + std::to_string(args.labels.size()) +
                                     " labels for " + std::to_string(args.motions.size()) +
                                     " motion files (give one per file)"));
  }
  std::vector<FileUse> files;
  for (const std::string& m : args.motions) files.push_back({m, "a motion input", false});
  if (!args.audio.empty()) files.push_back({args.audio, "the audio (--audio)", false});
  files.push_back({args.output, "the output (-o)", true});
  if (int refused = CheckFiles(files)) return refused;
  // A pipe or device as audio is read once (ffmpeg and the decoder both read it).
  std::optional<ReadableInput> audio;
  if (!args.audio.empty()) {
    Result<ReadableInput> opened = OpenAudioArgument(args.audio);
    if (!opened) return ReportError(opened.error());
    audio.emplace(std::move(*opened));
  }
  options.fps = args.fps;
  options.labels = args.labels;
  options.audio_path = audio ? audio->path() : std::string();
  options.crf = args.crf;
  options.preset = args.preset;
  options.ffmpeg = args.ffmpeg;
  std::vector<motion::HeadTrack> tracks;
  for (const std::string& path : args.motions) {
    Result<motion::HeadTrack> track = motion::ImportHeadTrack(path, {});
    if (!track) return ReportError(track.error().InFile(path));
    tracks.push_back(std::move(*track));
  }
  if (EndsWith(ToLower(args.output), ".png")) {
    // A still: the frame at --time.
    Result<render::Image> image =
        render::RenderStill(std::move(tracks), args.still_time_s, options);
    if (!image) return ReportError(audio ? audio->Attribute(image.error()) : image.error());
    Status written = render::WritePng(*image, args.output);
    if (!written) return ReportError(written.error());
    return 0;
  }
  const bool progress = !args.quiet && isatty(STDERR_FILENO);
  if (progress) {
    options.progress = [](int64_t done, int64_t total) {
      if (done % 10 == 0 || done == total) {
        std::fprintf(stderr, "\rrendering frame %lld of %lld (%d%%)", static_cast<long long>(done),
                     static_cast<long long>(total), static_cast<int>(100 * done / total));
        std::fflush(stderr);
      }
    };
  }
  Result<render::VideoReport> report = render::WriteVideo(std::move(tracks), args.output, options);
  if (progress) std::fprintf(stderr, "\r\033[K");
  if (!report) return ReportError(audio ? audio->Attribute(report.error()) : report.error());
  std::cout << "rendered " << report->frames << " frames (" << FormatDouble(report->fps, 6)
            << " fps, " << FormatDouble(report->duration_s, 6) << " s, " << report->width << "x"
            << report->height << (report->has_audio ? ", with audio" : ", no audio") << ") -> "
            << args.output << "\n";
  return 0;
}

}  // namespace
}  // namespace headmotion::cli

HM_REGISTER_COMMAND(render, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<headmotion::cli::RenderArgs>();
  auto* sub = app.add_subcommand(
      "render", "Render head tracks as ball heads side by side into an MP4 video with the speech");
  sub->add_option("MOTION", args->motions,
                  "Head tracks: head-track CSV from 'import' or any capture file import reads")
      ->required();
  sub->add_option("--audio", args->audio,
                  "Speech to mux (WAV, FLAC, ...); without it the video has no sound");
  sub->add_option("-o,--output", args->output,
                  "Video to write (.mp4), or .png for the one frame at --time")
      ->required();
  sub->add_option("--time", args->still_time_s,
                  "With a .png output: the time of the frame (s on the audio timeline)");
  sub->add_option("--labels", args->labels, "Panel labels, one per MOTION (default: file names)")
      ->delimiter(',');
  sub->add_option("--size", args->size,
                  "Frame size WxH, even (default 640x480 for one track, 480N x 480 for N)");
  sub->add_option("--fps", args->fps, "Frame rate (default: the first track's)")
      ->check(headmotion::cli::Number(0.1, 1000));
  sub->add_option("--crf", args->crf, "H.264 quality, 0 - 51 (lower is better)")
      ->check(headmotion::cli::WholeNumber(0, 51))
      ->capture_default_str();
  sub->add_option("--preset", args->preset, "x264 speed preset")->capture_default_str();
  sub->add_option("--ffmpeg", args->ffmpeg, "The ffmpeg program (name on PATH or path)")
      ->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "No progress line on a terminal");
  return [args] { return headmotion::cli::Run(*args); };
});
