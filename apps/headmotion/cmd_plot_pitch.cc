// `headmotion plot-pitch AUDIO -o FIG.png|svg [--db DB] [--floor HZ] [--ceiling HZ]`
// Draws the raw pitch contour above the cleaned and segmented one (the paper's Figure 2),
// analysed as the motion database analyses speech.
#include <filesystem>
#include <memory>

#include "cli_args.h"
#include "command.h"
#include "headmotion/prosody/analysis.h"
#include "headmotion/render/pitch_plot.h"
#include "speech_options.h"

namespace {

struct PlotPitchArgs {
  std::string audio;
  std::string output;
  headmotion::cli::SpeechArgs speech;
};

int Run(const PlotPitchArgs& args) {
  using namespace headmotion;
  // The output name is checked first so that a wrong extension costs no analysis.
  auto format = render::ImageFormatFromPath(args.output);
  if (!format) return cli::ReportError(format.error());
  if (int refused = cli::CheckFiles({{args.audio, "the audio input", false},
                                     {args.output, "the figure (-o)", true}})) {
    return refused;
  }
  Result<prosody::SpeechParams> params = cli::ToSpeechParams(args.speech);
  if (!params) return cli::ReportError(params.error());
  Result<ReadableInput> audio = cli::OpenAudioArgument(args.audio);
  if (!audio) return cli::ReportError(audio.error());
  Result<prosody::SpeechAnalysis> speech = prosody::AnalyzeSpeechFile(audio->path(), *params);
  if (!speech) return cli::ReportError(audio->Attribute(speech.error()));
  if (speech->segmentation.segments().empty()) {
    cli::ReportWarning(args.audio + ": no voiced speech found; the figure has no segments");
  }
  render::PitchPlotOptions options;
  options.title = std::filesystem::path(args.audio).filename().string();
  Status written =
      render::WritePitchFigure(speech->pitch, speech->segmentation, args.output, options);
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
      headmotion::cli::AddSpeechOptions(sub, &args->speech);
      return [args] { return Run(*args); };
    });
