// `headmotion plot-pitch AUDIO -o FIG.png|svg [--floor HZ] [--ceiling HZ]`
// Draws the raw pitch contour above the cleaned and segmented one (the paper's Figure 2).
#include <filesystem>
#include <memory>

#include "cli_args.h"
#include "command.h"
#include "headmotion/audio/decode.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/prosody/plot.h"
#include "headmotion/prosody/segmentation.h"

namespace {

struct PlotPitchArgs {
  std::string audio;
  std::string output;
  headmotion::pitch::PitchParams params;
};

int Run(const PlotPitchArgs& args) {
  using namespace headmotion;
  // The output name is checked first so that a wrong extension costs no analysis.
  auto format = prosody::ImageFormatFromPath(args.output);
  if (!format) return cli::ReportError(format.error());
  if (int refused = cli::CheckFiles({{args.audio, "the audio input", false},
                                     {args.output, "the figure (-o)", true}})) {
    return refused;
  }
  auto signal = audio::DecodeMono(args.audio);
  if (!signal) return cli::ReportError(signal.error());
  auto track = pitch::TrackPitch(*signal, args.params);
  if (!track) return cli::ReportError(track.error().InFile(args.audio));
  auto segmentation = prosody::SegmentPitch(*track, {});
  if (!segmentation) return cli::ReportError(segmentation.error().InFile(args.audio));
  if (segmentation->segments().empty()) {
    cli::ReportWarning(args.audio + ": no voiced speech found; the figure has no segments");
  }
  prosody::PitchPlotOptions options;
  options.title = std::filesystem::path(args.audio).filename().string();
  Status written = prosody::WritePitchFigure(*track, *segmentation, args.output, options);
  if (!written) return cli::ReportError(written.error());
  return 0;
}

}  // namespace

HM_REGISTER_NAMED_COMMAND(
    plot_pitch, "plot-pitch", [](CLI::App& app) -> headmotion::cli::CommandRunner {
      auto args = std::make_shared<PlotPitchArgs>();
      auto* sub = app.add_subcommand(
          "plot-pitch", "Draw the raw and the cleaned, segmented pitch contour of a recording");
      sub->add_option("audio", args->audio, "Speech recording (WAV, FLAC, Ogg, MP3, ...)")
          ->required();
      sub->add_option("-o,--output", args->output, "Figure to write (.png or .svg)")->required();
      sub->add_option("--floor", args->params.floor_hz, "Pitch tracker floor in Hz")
          ->capture_default_str();
      sub->add_option("--ceiling", args->params.ceiling_hz, "Pitch tracker ceiling in Hz")
          ->capture_default_str();
      return [args] { return Run(*args); };
    });
