// `headmotion pitch AUDIO [-o OUT] [--floor HZ] [--ceiling HZ] [--time-step S]
//                   [--format csv|json|pitchtier] [--single-pass] [--jobs N]`
// Extracts the pitch contour (Boersma 1993 autocorrelation, Praat's defaults, 120 frames/s),
// searching the speaker's own range within floor-ceiling unless --single-pass.
#include <memory>

#include "cli_args.h"
#include "command.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/audio/decode.h"
#include "headmotion/pitch/pitch_io.h"
#include "headmotion/pitch/tracker.h"

namespace {

struct PitchArgs {
  std::string audio;
  std::string output = "-";
  std::string format = "csv";
  headmotion::pitch::PitchParams params;
  bool single_pass = false;
  int jobs = 0;
};

int Run(const PitchArgs& args) {
  using namespace headmotion;
  auto format = pitch::ParsePitchFormat(args.format);
  if (!format) return cli::ReportError(format.error());
  pitch::PitchParams params = args.params;
  params.speaker_range = !args.single_pass;
  if (int refused = cli::CheckFiles({{args.audio, "the audio input", false},
                                     {args.output, "the pitch output (-o)", true}})) {
    return refused;
  }
  if (Status ok = CheckWritable(args.output); !ok) return cli::ReportError(ok.error());
  Result<ReadableInput> audio = cli::OpenAudioArgument(args.audio);
  if (!audio) return cli::ReportError(audio.error());
  pitch::FileTrackOptions options;
  options.jobs = args.jobs;
  auto track = pitch::TrackPitchFile(audio->path(), params, options);
  if (!track) return cli::ReportError(audio->Attribute(track.error().InFile(audio->path())));
  if (track->voiced_count() == 0) {
    cli::ReportWarning(args.audio + ": no voiced speech found; every frame is unvoiced");
  }
  Status written = pitch::WritePitchFile(*track, args.output, *format, args.audio);
  if (!written) return cli::ReportError(written.error());
  return 0;
}

}  // namespace

HM_REGISTER_COMMAND(pitch, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<PitchArgs>();
  auto* sub = app.add_subcommand("pitch", "Extract the pitch (F0) contour of a recording");
  sub->add_option("audio", args->audio, "Speech recording (WAV, FLAC, Ogg, MP3, ...)")->required();
  sub->add_option("-o,--output", args->output,
                  "Output file ('-' = stdout); an existing file is replaced atomically, a "
                  "read-only one never");
  sub->add_option("--floor", args->params.floor_hz, "Pitch floor in Hz")->capture_default_str();
  sub->add_option("--ceiling", args->params.ceiling_hz, "Pitch ceiling in Hz")
      ->capture_default_str();
  sub->add_option("--time-step", args->params.time_step_s, "Frame interval in seconds")
      ->check(headmotion::cli::Number(1e-4, 1))
      ->capture_default_str();
  sub->add_option("--format", args->format, "csv, json or pitchtier")
      ->check(CLI::IsMember({"csv", "json", "pitchtier"}))
      ->capture_default_str();
  sub->add_option("--silence-threshold", args->params.silence_threshold)->capture_default_str();
  sub->add_option("--voicing-threshold", args->params.voicing_threshold)->capture_default_str();
  sub->add_option("--octave-cost", args->params.octave_cost)->capture_default_str();
  sub->add_option("--octave-jump-cost", args->params.octave_jump_cost)->capture_default_str();
  sub->add_option("--voiced-unvoiced-cost", args->params.voiced_unvoiced_cost)
      ->capture_default_str();
  sub->add_option("--max-candidates", args->params.max_candidates)
      ->check(headmotion::cli::WholeNumber(2, 100))
      ->capture_default_str();
  sub->add_flag("--single-pass", args->single_pass,
                "Search the whole floor-ceiling range in one pass, as Praat does, instead of "
                "first finding the speaker's own range within it");
  sub->add_option("-j,--jobs", args->jobs,
                  "Threads analysing the frames (0 = one per core); the output is the same for "
                  "every value")
      ->check(headmotion::cli::WholeNumber(0, 4096));
  return [args] { return Run(*args); };
});
