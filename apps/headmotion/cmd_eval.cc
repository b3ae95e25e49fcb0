// `headmotion eval MANIFEST [--holdout ID...] [--leave-one-out] [--db-manifest M] [--seeds N]
//                  [--write-motion DIR] [--jobs N] [--styles] -o REPORT_DIR`
// Scores headmotion and the baselines against the recorded motion of held-out takes and
// writes REPORT_DIR/report.json, report.md and figures (docs/evaluation.md). With --styles it
// measures instead whether synth --style SPEAKER moves like that speaker: REPORT_DIR/styles.json
// and styles.md with the confusion table.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "cli_args.h"
#include "command.h"
#include "headmotion/core/text.h"
#include "headmotion/evaluation/evaluate.h"
#include "headmotion/evaluation/styles.h"

namespace {

using namespace headmotion;

struct EvalArgs {
  evaluation::EvalRequest request;
  std::string output;
  int seeds = 3;
  int jobs = 0;
  std::vector<std::string> synthesis_params;
  double live_lookahead_s = synthesis::LiveParams{}.lookahead_s;
  bool quiet = false;
  bool styles = false;
};

// The report folder is checked before the (long) evaluation runs.
// The report folder, and the folders above it that it needs, made for this run. Unless the
// report is written (Keep), they are removed again as the run ends, each if it is still
// empty: a run that fails leaves no folder behind.
class ReportFolder {
 public:
  ReportFolder() = default;
  ReportFolder(const ReportFolder&) = delete;
  ReportFolder& operator=(const ReportFolder&) = delete;
  ~ReportFolder() {
    for (const std::filesystem::path& dir : made_) {
      std::error_code ec;
      std::filesystem::remove(dir, ec);  // Only an empty folder: rmdir.
    }
  }

  Status Make(const std::string& dir) {
    std::error_code ec;
    for (std::filesystem::path p = std::filesystem::absolute(dir, ec); !ec && !p.empty();
         p = p.parent_path()) {
      if (std::filesystem::exists(p, ec) || p == p.parent_path()) break;
      made_.push_back(p);  // Deepest first, the order to remove them in.
    }
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir)) {
      return MakeError(ErrorCode::kIo, dir, "",
                       "cannot create the report folder: " + (ec ? ec.message() : "not a folder"));
    }
    if (access(dir.c_str(), W_OK) != 0) {
      return MakeError(ErrorCode::kIo, dir, "", "the report folder is not writable");
    }
    return Status::Ok();
  }

  void Keep() { made_.clear(); }

 private:
  std::vector<std::filesystem::path> made_;
};

int RunStyles(const EvalArgs& args, const evaluation::EvalParams& params,
              const std::function<void(const evaluation::EvalProgress&)>& progress,
              ReportFolder& folder) {
  Result<evaluation::StyleReport> report =
      evaluation::RunStyleEvaluation(args.request, params, {}, progress);
  if (!report) return cli::ReportError(report.error());
  Status written = evaluation::WriteStyleReport(*report, args.output);
  if (!written) return cli::ReportError(written.error());
  folder.Keep();
  if (!args.quiet) {
    std::cout << "styles: " << report->runs.size() << " syntheses, "
              << FormatDouble(100.0 * report->accuracy, 3)
              << " % assigned to the requested speaker: "
              << (std::filesystem::path(args.output) / "styles.md").string() << "\n";
  }
  return 0;
}

int Run(const EvalArgs& args) {
  namespace fs = std::filesystem;
  std::vector<FileUse> files = {{args.request.manifest, "the manifest", false}};
  if (!args.request.db_manifest.empty()) {
    files.push_back({args.request.db_manifest, "the --db-manifest", false});
  }
  const std::vector<const char*> outputs =
      args.styles ? std::vector<const char*>{"styles.json", "styles.md"}
                  : std::vector<const char*>{"report.json", "report.md"};
  for (const char* name : outputs) {
    files.push_back({(fs::path(args.output) / name).string(), "the report", true});
  }
  if (int refused = cli::CheckFiles(files)) return refused;
  evaluation::EvalParams params;
  params.seeds = args.seeds;
  params.jobs = args.jobs;
  params.live.lookahead_s = args.live_lookahead_s;
  if (Status valid = params.live.Validate(); !valid) {
    return cli::ReportError(valid.error().InFile("--live-lookahead"));
  }
  for (const std::string& assignment : args.synthesis_params) {
    Status set = evaluation::SetSynthesisParam(&params.synthesis, assignment);
    if (!set) return cli::ReportError(set.error());
  }
  // The report folder only once the arguments hold, and removed again if the run fails.
  ReportFolder folder;
  Status ready = folder.Make(args.output);
  if (!ready) return cli::ReportError(ready.error());
  const bool terminal = isatty(STDERR_FILENO) != 0 && !args.quiet;
  std::function<void(const evaluation::EvalProgress&)> progress;
  if (terminal) {
    progress = [](const evaluation::EvalProgress& p) {
      std::fprintf(stderr, "\r\033[K[%s %zu/%zu] %s", p.stage.c_str(), p.done, p.total,
                   p.take_id.c_str());
      if (p.done == p.total) std::fputs("\r\033[K", stderr);
      std::fflush(stderr);
    };
  }
  if (args.styles) return RunStyles(args, params, progress, folder);
  Result<evaluation::EvalReport> report = evaluation::RunEvaluation(args.request, params, progress);
  if (!report) return cli::ReportError(report.error());
  Status written = evaluation::WriteReport(*report, args.output);
  if (!written) return cli::ReportError(written.error());
  folder.Keep();
  if (!args.quiet) {
    std::cout << "evaluated " << report->takes.size() << " held-out take(s) in "
              << FormatDouble(report->runtime_s, 3)
              << " s: " << (std::filesystem::path(args.output) / "report.md").string() << "\n";
  }
  return 0;
}

}  // namespace

HM_REGISTER_COMMAND(eval, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<EvalArgs>();
  auto* sub = app.add_subcommand(
      "eval", "Score headmotion and baselines against held-out recorded head motion");
  sub->add_option("MANIFEST", args->request.manifest, "Corpus manifest of the held-out takes")
      ->required();
  sub->add_option("--holdout", args->request.holdout, "Take ids to hold out (one run each)");
  sub->add_flag("--leave-one-out", args->request.leave_one_out,
                "Hold out every primary take in turn");
  sub->add_option("--db-manifest", args->request.db_manifest,
                  "Build the databases from this manifest's takes (default: MANIFEST)");
  sub->add_option("--seeds", args->seeds,
                  "Seeds per random system and headmotion variant; with --styles, syntheses per "
                  "style (seed 0 and variants)")
      ->check(headmotion::cli::WholeNumber(1, 100))
      ->capture_default_str();
  sub->add_option("--write-motion", args->request.write_motion_dir,
                  "Write every system's motion as head-track CSV to DIR/<take>/<system>.csv");
  sub->add_option("--synthesis-param", args->synthesis_params,
                  "Override a synthesis default, NAME=VALUE (e.g. match.phrases=0); repeatable");
  sub->add_option("--live-lookahead", args->live_lookahead_s,
                  "Lookahead of the system headmotion-live (s)")
      ->check(cli::Number(0.0, 2.0));
  sub->add_option("-j,--jobs", args->jobs, "Threads over held-out takes (0 = one per core)")
      ->check(headmotion::cli::WholeNumber(0, 4096));
  sub->add_option("-o,--output", args->output, "Report folder")->required();
  sub->add_flag("--styles", args->styles,
                "Measure instead whether synth --style SPEAKER moves like that speaker "
                "(REPORT_DIR/styles.json, styles.md)");
  sub->add_flag("-q,--quiet", args->quiet, "No progress and no summary line");
  return [args] { return Run(*args); };
});
