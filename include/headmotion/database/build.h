// headmotion database builder: from a corpus manifest (or analysed takes) to a Database.
//
// Building has two steps, so that an evaluation can analyse every take once and assemble many
// databases from subsets of them:
//   1. AnalyzeTake, per take (independent, run in parallel): decode the audio, track its
//      pitch, clean and segment it, import the motion, bridge short gaps, sample the motion at
//      the pitch frames' centres (the shared timeline) and mirror it.
//   2. AssembleDatabase: the database-wide parts, the contour length (the mean pitch-segment
//      length over all takes), the phrase-feature normaliser, the segment contours and
//      boundaries, and the archive image.
//
//   BuildOptions options;
//   options.progress = [](const BuildProgress& p) { Show(p.done, p.total, p.take_id); };
//   Result<BuildResult> built = BuildDatabase(*manifest, BuildParams{}, options);
//   HM_RETURN_IF_ERROR(built->database.Save("corpus.hmdb"));
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "headmotion/corpus/manifest.h"
#include "headmotion/database/database.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/prosody/segmentation.h"

namespace headmotion::database {

// One take after step 1: everything on the take's frame timeline.
struct AnalyzedTake {
  TakeInfo info;  // Identity and files; the ranges are filled in by AssembleDatabase.
  pitch::PitchTrack pitch;
  prosody::Segmentation segmentation;
  motion::HeadTrack motion;        // Sampled at the pitch frames (same count); valid mask set.
  std::vector<std::string> notes;  // Things a user should know (gaps, motion shorter, ...).
};

// Step 1 for one take of a manifest. Errors name the take's audio or motion file.
Result<AnalyzedTake> AnalyzeTake(const corpus::Manifest& manifest, const corpus::Take& take,
                                 const BuildParams& params);

// Step 1 for audio and an already imported track (e.g. from a program, not a manifest).
Result<AnalyzedTake> AnalyzeRecording(const std::string& audio_path, const motion::HeadTrack& track,
                                      TakeInfo info, const BuildParams& params);

// Where a database came from, recorded in its build section.
struct BuildSource {
  std::string manifest;
  std::string manifest_name;
};

// Step 2. `takes` in database order; with params.mirror each take is followed by its mirrored
// copy. Fails without any segment with complete motion, or on duplicate take ids.
Result<Database> AssembleDatabase(const std::vector<const AnalyzedTake*>& takes,
                                  const BuildParams& params, const BuildSource& source);

// The same, writing the file (atomically) as it is encoded and opening it mapped: for large
// databases, which are then never held in memory whole.
Result<Database> AssembleDatabaseFile(const std::vector<const AnalyzedTake*>& takes,
                                      const BuildParams& params, const BuildSource& source,
                                      const std::string& path);

struct BuildProgress {
  size_t done = 0;      // Takes analysed so far.
  size_t total = 0;     // Takes to analyse.
  std::string take_id;  // The take just finished.
};

struct BuildOptions {
  // Analysis threads; 0 = one per core. The result does not depend on it.
  int jobs = 0;
  // Takes to leave out (by id), e.g. a held-out take. A take whose duplicate_of names a
  // left-out take is left out too.
  std::vector<std::string> exclude;
  // Called after each take is analysed, from the calling thread.
  std::function<void(const BuildProgress&)> progress;
  // When set, the database is written to this file (atomically) and opened from it, mapped
  // (AssembleDatabaseFile); otherwise it is built in memory.
  std::string output;
  // Takes whose analysis fails (a video without a face or without sound, an unreadable file)
  // are left out with a note, and the others built, instead of failing the build.
  bool skip_unusable_takes = false;
};

struct BuildResult {
  Database database;
  std::vector<std::string> notes;  // Skipped duplicates and per-take notes, in take order.
  // With skip_unusable_takes: "ID: why" for each take left out.
  std::vector<std::string> skipped;
};

// Steps 1 and 2 for every primary take of a manifest (takes with duplicate_of are skipped
// with a note). Fails on the first take that cannot be read, naming its file.
Result<BuildResult> BuildDatabase(const corpus::Manifest& manifest, const BuildParams& params,
                                  const BuildOptions& options = {});

}  // namespace headmotion::database
