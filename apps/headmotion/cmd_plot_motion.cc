// `headmotion plot-motion MOTION [--audio AUDIO] -o FIG.png|svg [--db DB]`
// Draws yaw, pitch and roll over time; with speech, its segmented pitch contour below
// (analysed as the motion database analyses speech).
#include <filesystem>
#include <memory>
#include <optional>

#include "cli_args.h"
#include "command.h"
#include "headmotion/motion/import.h"
#include "headmotion/prosody/analysis.h"
#include "headmotion/render/motion_plot.h"
#include "speech_options.h"

namespace headmotion::cli {
namespace {

struct PlotMotionArgs {
  std::string motion;
  std::string audio;
  std::string output;
  int width = 0;
  int height = 0;
  SpeechArgs speech;
};

int Run(const PlotMotionArgs& args) {
  // The output name is checked first so that a wrong extension costs no analysis.
  auto format = render::ImageFormatFromPath(args.output);
  if (!format) return ReportError(format.error());
  std::vector<FileUse> files = {{args.motion, "the motion input", false},
                                {args.output, "the figure (-o)", true}};
  if (!args.audio.empty()) files.push_back({args.audio, "the audio (--audio)", false});
  if (int refused = CheckFiles(files)) return refused;
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(args.motion, {});
  if (!track) return ReportError(track.error().InFile(args.motion));
  std::optional<prosody::Segmentation> segmentation;
  if (!args.audio.empty()) {
    Result<prosody::SpeechParams> params = ToSpeechParams(args.speech);
    if (!params) return ReportError(params.error());
    Result<ReadableInput> audio = OpenAudioArgument(args.audio);
    if (!audio) return ReportError(audio.error());
    Result<prosody::SpeechAnalysis> speech = prosody::AnalyzeSpeechFile(audio->path(), *params);
    if (!speech) return ReportError(audio->Attribute(speech.error()));
    if (speech->segmentation.segments().empty()) {
      ReportWarning(args.audio + ": no voiced speech found; the pitch panel has no segments");
    }
    segmentation = std::move(speech->segmentation);
  }
  render::MotionPlotOptions options;
  options.title = std::filesystem::path(args.motion).filename().string();
  if (!args.audio.empty()) {
    options.title += " with " + std::filesystem::path(args.audio).filename().string();
  }
  options.width_px = args.width;
  options.height_px = args.height;
  Status written = render::WriteMotionFigure(*track, segmentation ? &*segmentation : nullptr,
                                             args.output, options);
  if (!written) return ReportError(written.error());
  return 0;
}

}  // namespace
}  // namespace headmotion::cli

HM_REGISTER_NAMED_COMMAND(
    plot_motion, "plot-motion", [](CLI::App& app) -> headmotion::cli::CommandRunner {
      auto args = std::make_shared<headmotion::cli::PlotMotionArgs>();
      auto* sub = app.add_subcommand(
          "plot-motion",
          "Draw a head track's yaw, pitch and roll over time, with the speech's segments");
      sub->add_option("MOTION", args->motion,
                      "Head track: head-track CSV from 'import' or any capture file import reads")
          ->required();
      sub->add_option("--audio", args->audio, "Speech: adds its segmented pitch contour");
      sub->add_option("-o,--output", args->output, "Figure to write (.png or .svg)")->required();
      sub->add_option("--width", args->width, "Figure width in px (default: by duration)");
      sub->add_option("--height", args->height, "Figure height in px (default: by panels)");
      AddSpeechOptions(sub, &args->speech);
      return [args] { return headmotion::cli::Run(*args); };
    });
