// `headmotion synth AUDIO... [-o OUT] [--db DB] [--fps F] [--seed S] [--variants K]
//  [--intensity X] [--still] [--style TAG,...] [--style-weight W] [--activity X]
//  [--no-translation] [--explain FILE.json] [--format EXT] [--jobs N] [--rate HZ]
//  [--sample-format s16le|f32le] [-q]`
// Speech in, head motion out. One input: OUT is the motion file (default <stem>.bvh in the
// current folder; "-" is standard output in --format). Several inputs, a directory, or
// --variants > 1: OUT is a folder (default .) receiving <stem>[-<k>].<format> per input and
// variant. Inputs are processed in parallel; a file that fails is reported and skipped, the
// others are still written. AUDIO "-" is standard input: any format libsndfile reads, or raw
// PCM with --rate (and --sample-format). Each file written gets one line on standard output
// (frames, duration, path) unless --quiet or the motion goes there.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include "cli_args.h"
#include "command.h"
#include "direction_options.h"
#include "export_options.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/parallel.h"
#include "headmotion/core/text.h"
#include "headmotion/database/database.h"
#include "headmotion/motion/export.h"
#include "headmotion/synthesis/synthesize.h"

namespace {

using namespace headmotion;
namespace fs = std::filesystem;

struct SynthArgs {
  std::vector<std::string> inputs;
  std::string output;
  std::string database;
  std::string explain;
  std::string format = "bvh";
  // --format livelink-csv: Live Link Face CSV, whatever -o's extension (files get .csv).
  bool livelink() const { return ToLower(format) == "livelink-csv"; }
  std::string extension() const { return livelink() ? "csv" : format; }
  // --fps, --seed, --intensity, --still; the translation follows --no-translation.
  synthesis::OutputParams params;
  synthesis::DirectionParams direction;  // --style, --style-weight, --activity.
  std::string cues;                      // --cues: JSON or CSV (docs/formats/cues.md).
  int variants = 1;
  cli::ExportArgs export_args;
  bool quiet = false;
  int jobs = 0;
  // --rate / --sample-format: standard input is headerless PCM in this layout.
  std::optional<int> raw_rate;
  std::string sample_format = "s16le";
  bool sample_format_given = false;
  bool to_stdout() const { return output == "-"; }
};

// One line naming the argument error, with the usage exit code of the other commands.
int UsageError(const std::string& what) {
  return cli::ReportError(MakeError(ErrorCode::kInvalidArgument, "", "", what));
}

// What is refused before any file is opened: raw PCM only on standard input, standard input
// once, and a named output for it; standard output for one text-format motion.
int CheckStreams(const SynthArgs& args) {
  const size_t stdin_inputs =
      static_cast<size_t>(std::count(args.inputs.begin(), args.inputs.end(), std::string("-")));
  if ((args.raw_rate || args.sample_format_given) && stdin_inputs == 0) {
    return UsageError("--rate and --sample-format describe raw PCM on standard input (audio -)");
  }
  if (stdin_inputs > 1) return UsageError("standard input (-) can be read only once");
  if (stdin_inputs == 1 && args.output.empty() && args.inputs.size() == 1 && args.variants == 1) {
    return UsageError(
        "audio from standard input: name the output with -o (a file, or - with --format for "
        "standard output)");
  }
  if (args.to_stdout()) {
    if (args.inputs.size() > 1 || args.variants > 1) {
      return UsageError("-o - (standard output) takes the motion of one input and one variant");
    }
    Result<motion::OutputFormat> format = motion::ParseOutputFormat(args.format);
    if (!format) return cli::ReportError(format.error());
    if (!motion::IsTextFormat(*format)) {
      return UsageError(std::string("-o -: the binary .") + motion::OutputFormatName(*format) +
                        " format is not written to standard output; give a file name");
    }
    if (!args.explain.empty() && args.explain == "-") {
      return UsageError("--explain - and -o - would share standard output");
    }
  }
  return 0;
}

bool IsAudioFile(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".wav", ".flac", ".ogg",  ".oga", ".opus",
                                                    ".mp3", ".aif",  ".aiff", ".au",  ".caf"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return kExtensions.count(ext) > 0;
}

// "speech.wav -> speech.bvh: 1234 frames, 41.1 s at 30 fps".
std::string Summary(const std::string& audio, const synthesis::Explanation& ex,
                    const std::string& output) {
  return EscapeForTerminal(audio) + " -> " + EscapeForTerminal(output) + ": " +
         std::to_string(ex.frames) + " frames, " + FormatDouble(ex.duration_s, 4) + " s at " +
         FormatDouble(ex.params.output.fps, 6) + " fps";
}

struct Job {
  std::string audio;
  std::string output;
  std::string explain;
  uint64_t seed = 0;
};

Result<std::vector<Job>> PlanJobs(const SynthArgs& args) {
  std::vector<std::string> audio;
  bool batch = args.inputs.size() > 1 || args.variants > 1;
  for (const std::string& in : args.inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      batch = true;
      std::vector<std::string> found;
      for (const fs::directory_entry& e : fs::directory_iterator(in, ec)) {
        if (e.is_regular_file() && IsAudioFile(e.path())) found.push_back(e.path().string());
      }
      if (ec) return MakeError(ErrorCode::kIo, in, "", "cannot list the folder: " + ec.message());
      if (found.empty())
        return MakeError(ErrorCode::kNotFound, in, "", "no audio files in the folder");
      std::sort(found.begin(), found.end());
      audio.insert(audio.end(), found.begin(), found.end());
    } else {
      audio.push_back(in);
    }
  }
  std::vector<Job> jobs;
  if (!batch) {
    Job j;
    j.audio = audio.front();
    j.output = args.output.empty() ? fs::path(j.audio).stem().string() + "." + args.extension()
                                   : args.output;
    j.explain = args.explain;
    j.seed = args.params.seed;
    jobs.push_back(j);
    return jobs;
  }
  const fs::path out_dir = args.output.empty() ? fs::path(".") : fs::path(args.output);
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
    return MakeError(ErrorCode::kInvalidArgument, out_dir.string(), "",
                     "with several inputs or variants, -o names a folder, not a file");
  }
  std::set<std::string> names;
  for (const std::string& a : audio) {
    for (int v = 0; v < args.variants; ++v) {
      // Standard input's files are called stdin[-k].<format>.
      const std::string stem = (a == "-" ? std::string("stdin") : fs::path(a).stem().string()) +
                               (args.variants > 1 ? "-" + std::to_string(v + 1) : "");
      if (!names.insert(stem).second) {
        return MakeError(
            ErrorCode::kInvalidArgument, a, "",
            "two inputs would write " + stem + "." + args.extension() + "; rename one");
      }
      Job j;
      j.audio = a;
      j.output = (out_dir / (stem + "." + args.extension())).string();
      if (!args.explain.empty())
        j.explain = (fs::path(args.explain) / (stem + ".explain.json")).string();
      j.seed = args.params.seed + static_cast<uint64_t>(v);
      jobs.push_back(j);
    }
  }
  return jobs;
}

int Run(const SynthArgs& args) {
  if (int refused = CheckStreams(args)) return refused;
  // The output format is checked before any work.
  Result<std::vector<Job>> jobs = PlanJobs(args);
  if (!jobs) return cli::ReportError(jobs.error());
  Result<motion::ExportOptions> export_options = cli::ToExportOptions(args.export_args);
  if (!export_options) return cli::ReportError(export_options.error());
  for (const Job& j : *jobs) {
    Status ok = args.livelink() || args.to_stdout()
                    ? cli::CheckNamedFormatOutput(j.output, args.format, *export_options)
                    : cli::CheckMotionOutput(j.output, *export_options);
    if (!ok) return cli::ReportError(ok.error());
  }
  std::string db_path = args.database;
  if (db_path.empty()) {
    Result<std::string> found = database::FindDefaultDatabase();
    if (!found) return cli::ReportError(found.error());
    db_path = *found;
  }
  // No output may be an input or another output (before the database is even opened).
  std::vector<FileUse> files = {{db_path, "the database", false}};
  if (!args.export_args.target_rig.empty()) {
    files.push_back({args.export_args.target_rig, "the target rig (--target-rig)", false});
  }
  for (const Job& j : *jobs) files.push_back({j.audio, "the audio input", false});
  if (!args.cues.empty()) files.push_back({args.cues, "the cues (--cues)", false});
  for (const Job& j : *jobs) {
    files.push_back({j.output, "the motion output", true});
    if (!j.explain.empty()) files.push_back({j.explain, "the --explain output", true});
  }
  if (int refused = cli::CheckFiles(files)) return refused;
  // The cue file's syntax and fields before any work; its times are checked against each
  // input's length when that is synthesised.
  std::optional<synthesis::CueList> cues;
  if (!args.cues.empty()) {
    Result<synthesis::CueList> read = synthesis::ReadCuesFile(args.cues);
    if (!read) return cli::ReportError(read.error());
    cues = std::move(*read);
  }
  Result<database::Database> db = database::Database::Open(db_path);
  if (!db) return cli::ReportError(db.error());
  if (int refused = cli::CheckDirection(*db, args.direction)) return refused;
  const bool batch = jobs->size() > 1;
  if (batch) {
    std::set<fs::path> folders;
    for (const Job& j : *jobs) {
      folders.insert(fs::path(j.output).parent_path());
      if (!j.explain.empty()) folders.insert(fs::path(j.explain).parent_path());
    }
    for (const fs::path& f : folders) {
      std::error_code ec;
      if (!f.empty()) fs::create_directories(f, ec);
      if (ec) return cli::ReportError(MakeError(ErrorCode::kIo, f.string(), "", ec.message()));
    }
  }
  // Unwritable outputs are refused before any work (an hours-long recording would otherwise
  // be analysed first).
  for (const Job& j : *jobs) {
    for (const std::string* path : {&j.output, &j.explain}) {
      if (path->empty()) continue;
      if (Status ok = CheckWritable(*path); !ok) return cli::ReportError(ok.error());
    }
  }

  synthesis::SynthesisParams params;
  params.output = args.params;
  params.direction = args.direction;
  params.output.translation = !args.export_args.no_translation;
  if (Status valid = params.Validate(); !valid) return cli::ReportError(valid.error());

  // Stage 1's index and the coupling model depend on the database only: built once here
  // rather than once per input. The jobs share them read-only.
  synthesis::SynthesisOptions options;
  if (cues) options.cues = &*cues;
  std::optional<synthesis::PhraseIndex> index;
  std::optional<synthesis::CouplingModel> coupling;
  if (!jobs->empty()) {
    index = synthesis::PhraseIndex::Build(*db);
    options.index = &*index;
    if (params.match.coupling_weight > 0.0) {
      coupling = synthesis::CouplingModel::Fit(*db);
      options.coupling = &*coupling;
    }
  }

  // A pipe or device is read once into a temporary file (before the jobs, so that variants of
  // one piped input share it); errors name the argument.
  std::map<std::string, Result<ReadableInput>> inputs;
  for (const Job& j : *jobs) {
    if (inputs.count(j.audio) == 0) inputs.emplace(j.audio, cli::OpenAudioArgument(j.audio));
  }

  std::vector<std::optional<Error>> errors(jobs->size());
  std::vector<std::vector<std::string>> warnings(jobs->size());
  std::vector<std::string> summaries(jobs->size());
  const bool terminal = isatty(STDERR_FILENO) != 0 && !args.quiet && batch;
  size_t done = 0;
  ParallelFor(
      jobs->size(), args.jobs,
      [&](size_t i) {
        const Job& job = (*jobs)[i];
        synthesis::SynthesisParams p = params;
        p.output.seed = job.seed;
        const Result<ReadableInput>& audio = inputs.at(job.audio);
        if (!audio) {
          errors[i] = audio.error();
          return;
        }
        synthesis::SynthesisOptions o = options;
        if (args.livelink() || args.to_stdout()) {
          o.output_format = motion::ParseOutputFormat(args.format).value();  // Checked above.
        }
        if (args.raw_rate && job.audio == "-") {
          o.file.decode.raw = audio::RawPcm{.encoding = args.sample_format == "f32le"
                                                            ? audio::RawPcm::Encoding::kF32le
                                                            : audio::RawPcm::Encoding::kS16le,
                                            .sample_rate = *args.raw_rate,
                                            .channels = 1};
        }
        o.parts.keep_explanation = !job.explain.empty();
        Result<synthesis::Explanation> r =
            synthesis::SynthesizeToFile(audio->path(), *db, p, job.output, *export_options, o);
        if (!r) {
          errors[i] = audio->Attribute(r.error());
          return;
        }
        Status written = Status::Ok();
        if (!job.explain.empty()) {
          written = WriteFileAtomic(job.explain, synthesis::ExplanationToJson(*r));
          if (!written) {
            std::error_code ec;
            fs::remove(job.output, ec);  // No motion without the explanation asked for.
          }
        }
        if (!written) {
          errors[i] = written.error();
          return;
        }
        warnings[i] = r->warnings;
        summaries[i] = Summary(job.audio, *r, job.output);
      },
      [&](size_t i) {
        ++done;
        if (terminal) {
          std::fprintf(stderr, "\r\033[K[%zu/%zu] %s", done, jobs->size(),
                       (*jobs)[i].audio.c_str());
          if (done == jobs->size()) std::fputs("\r\033[K", stderr);
          std::fflush(stderr);
        }
      });
  size_t failed = 0;
  const bool summarise = !args.quiet && !args.to_stdout();
  for (size_t i = 0; i < jobs->size(); ++i) {
    for (const std::string& w : warnings[i]) cli::ReportWarning((*jobs)[i].audio + ": " + w);
    if (errors[i]) {
      ++failed;
      cli::ReportError(*errors[i]);
    } else if (summarise) {
      std::cout << summaries[i] << "\n";
    }
  }
  if (!args.quiet && batch) {
    std::cout << "wrote " << jobs->size() - failed << " of " << jobs->size() << " motion files"
              << (failed ? " (" + std::to_string(failed) + " failed)" : "") << "\n";
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace

HM_REGISTER_COMMAND(synth, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<SynthArgs>();
  auto* sub = app.add_subcommand("synth", "Synthesise head motion for speech recordings");
  sub->add_option("audio", args->inputs,
                  "Speech recordings or folders of them; - reads standard input (any format "
                  "libsndfile reads, or raw PCM with --rate)")
      ->required();
  sub->add_option("-o,--output", args->output,
                  "Motion file to write (.bvh, .csv, .json, .gltf, .glb; default STEM.bvh in the "
                  "current folder); - writes standard output in --format (default bvh); a "
                  "folder with several inputs or variants. An existing file is replaced "
                  "atomically, a read-only one never");
  sub->add_option("--db", args->database, "Motion database (default: the built-in one)");
  sub->add_option("--fps", args->params.fps, "Output frame rate")
      ->check(headmotion::cli::Number(1, 1000))
      ->capture_default_str();
  sub->add_option("--seed", args->params.seed,
                  "0: the best path; other values: other plausible motion")
      ->check(headmotion::cli::Unsigned64())
      ->capture_default_str();
  sub->add_option("--variants", args->variants, "Write this many variants (seeds S, S+1, ...)")
      ->check(headmotion::cli::WholeNumber(1, 1000))
      ->capture_default_str();
  sub->add_option("--intensity", args->params.intensity, "Scale the motion around the neutral pose")
      ->check(headmotion::cli::Number(0, 10))
      ->capture_default_str();
  sub->add_flag("--still", args->params.still, "Write a still head");
  headmotion::cli::AddDirectionOptions(sub, &args->direction);
  sub->add_option("--cues", args->cues,
                  "Nod, shake, tilt, still and look_at cues at times of the audio: a JSON or CSV "
                  "file of time_s, kind, strength, duration_s (docs/formats/cues.md)");
  headmotion::cli::AddExportOptions(sub, &args->export_args);
  sub->add_option("--explain", args->explain,
                  "Write the chosen path with every cost term (JSON; a folder in batch mode)");
  sub->add_option("--format", args->format,
                  "Output format in batch mode and for -o -: bvh, csv, json, gltf, glb (not to "
                  "standard output); livelink-csv (Epic's Live Link Face CSV for Unreal's "
                  "MetaHuman tools, written as .csv) in any mode")
      ->capture_default_str();
  sub->add_option("--rate", args->raw_rate,
                  "Standard input (-) is headerless mono PCM at this sample rate (Hz)")
      ->check(headmotion::cli::WholeNumber(1000, 384000));
  sub->add_option("--sample-format", args->sample_format,
                  "Encoding of raw PCM on standard input: s16le or f32le")
      ->check(CLI::IsMember({"s16le", "f32le"}))
      ->capture_default_str()
      ->each([args](const std::string&) { args->sample_format_given = true; });
  sub->add_option("-j,--jobs", args->jobs,
                  "Threads (0 = one per core): inputs in parallel, and a single input's pitch "
                  "analysis across them; the output is the same for every value")
      ->check(headmotion::cli::WholeNumber(0, 4096));
  sub->add_flag("-q,--quiet", args->quiet,
                "No progress and no summary lines (one per file written: frames, duration, "
                "output)");
  return [args] { return Run(*args); };
});
