// `headmotion db build MANIFEST [-o DB] [--no-mirror] [--exclude ID...] [--jobs N]`
// `headmotion db build --videos DIR [-o DB] ...` (every video in DIR; unusable ones left out)
// `headmotion db info [DB] [--json]`
// Builds a motion database from a corpus manifest; describes one (the default without DB).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_args.h"
#include "command.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/corpus/manifest.h"
#include "headmotion/database/build.h"
#include "headmotion/database/database.h"
#include "headmotion/database/summary.h"

namespace {

using namespace headmotion;

struct DbArgs {
  CLI::App* build = nullptr;
  CLI::App* info = nullptr;
  std::string manifest;
  std::string videos;
  std::string output = "motion.hmdb";
  std::vector<std::string> exclude;
  bool no_mirror = false;
  bool quiet = false;
  int jobs = 0;
  std::string database;
  bool json = false;
};

int RunBuild(const DbArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const bool from_videos = !args.videos.empty();
  if (from_videos == !args.manifest.empty()) {
    std::cerr << "headmotion: error: db build takes a MANIFEST or --videos DIR (one of them)\n";
    return 2;
  }
  cli::SetSubject(from_videos ? args.videos : args.manifest);
  Result<corpus::Manifest> manifest = from_videos ? corpus::ManifestFromVideoFolder(args.videos)
                                                  : corpus::ReadManifest(args.manifest);
  if (!manifest) return cli::ReportError(manifest.error());
  std::vector<FileUse> files;
  if (!from_videos) files.push_back({args.manifest, "the manifest", false});
  for (const corpus::Take& t : manifest->takes) {
    files.push_back({t.audio_path, "the audio of take " + t.id, false});
    files.push_back({t.motion_path, "the motion of take " + t.id, false});
  }
  files.push_back({args.output, "the database output (-o)", true});
  if (int refused = cli::CheckFiles(files)) return refused;
  if (Status ok = CheckWritable(args.output); !ok) return cli::ReportError(ok.error());
  database::BuildParams params;
  params.mirror = !args.no_mirror;
  database::BuildOptions options;
  options.jobs = args.jobs;
  options.exclude = args.exclude;
  const bool terminal = isatty(STDERR_FILENO) != 0 && !args.quiet;
  if (terminal) {
    options.progress = [](const database::BuildProgress& p) {
      std::fprintf(stderr, "\r\033[K[%zu/%zu] analysed %s", p.done, p.total, p.take_id.c_str());
      if (p.done == p.total) std::fputs("\r\033[K", stderr);
      std::fflush(stderr);
    };
  }
  options.output = args.output;
  options.skip_unusable_takes = from_videos;
  if (terminal && from_videos) {
    std::fprintf(stderr, "%zu videos in %s: tracking faces...\n", manifest->takes.size(),
                 args.videos.c_str());
  }
  Result<database::BuildResult> built = database::BuildDatabase(*manifest, params, options);
  if (!built) return cli::ReportError(built.error());
  for (const std::string& why : built->skipped) {
    std::cerr << "headmotion: left out " << why << "\n";
  }
  if (!args.quiet) {
    for (const std::string& note : built->notes) std::cerr << "headmotion: note: " << note << "\n";
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!args.quiet) {
    const database::Database& db = built->database;
    std::cout << "built " << args.output << ": " << db.take_count() << " takes, "
              << db.phrase_count() << " phrases, " << db.segment_count() << " segments in "
              << FormatDouble(seconds, 3) << " s\n";
  }
  return 0;
}

int RunInfo(const DbArgs& args) {
  std::string path = args.database;
  if (path.empty()) {
    Result<std::string> found = database::FindDefaultDatabase();
    if (!found) return cli::ReportError(found.error());
    path = *found;
  }
  Result<database::Database> db = database::Database::Open(path);
  if (!db) return cli::ReportError(db.error());
  const database::DatabaseSummary summary = database::Summarize(*db);
  std::cout << (args.json ? database::SummaryToJson(*db, summary)
                          : database::FormatSummary(*db, summary));
  return 0;
}

}  // namespace

HM_REGISTER_COMMAND(db, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<DbArgs>();
  auto* db = app.add_subcommand("db", "Build or describe a motion database");
  db->require_subcommand(1);
  args->build = db->add_subcommand("build", "Build a motion database from a corpus manifest");
  args->build->add_option("manifest", args->manifest, "Corpus manifest (JSON)");
  args->build->add_option("--videos", args->videos,
                          "Build from every video in this folder (one speaker; the sound from "
                          "the video or a same-named audio file beside it); videos without a "
                          "face or without sound are reported and left out");
  args->build->add_option("-o,--output", args->output, "Database file to write")
      ->capture_default_str();
  args->build->add_option("--exclude", args->exclude, "Leave out these take ids");
  args->build->add_flag("--no-mirror", args->no_mirror, "Do not add mirrored copies of the takes");
  args->build
      ->add_option("-j,--jobs", args->jobs,
                   "Analysis threads (0 = one per core): takes in parallel, and a "
                   "single take's pitch analysis across them")
      ->check(headmotion::cli::WholeNumber(0, 4096));
  args->build->add_flag("-q,--quiet", args->quiet, "No progress and no summary line");
  args->info = db->add_subcommand("info", "Describe a motion database");
  args->info->add_option("database", args->database,
                         "Database file (default: the built-in database)");
  args->info->add_flag("--json", args->json, "Print the summary as JSON");
  return [args] { return args->build->parsed() ? RunBuild(*args) : RunInfo(*args); };
});
