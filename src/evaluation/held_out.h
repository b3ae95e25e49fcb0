// What every evaluation of held-out takes starts from (evaluate.cc, styles.cc): the manifests
// read, the held-out takes chosen, every take analysed once, and per held-out take the
// database takes that may be used with it.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "headmotion/corpus/manifest.h"
#include "headmotion/database/build.h"
#include "headmotion/evaluation/baselines.h"
#include "headmotion/evaluation/evaluate.h"

namespace headmotion::evaluation::internal {

struct TakeRef {
  const corpus::Manifest* manifest = nullptr;
  const corpus::Take* take = nullptr;
};

struct HeldOutCorpus {
  std::unique_ptr<corpus::Manifest> manifest;     // Of the held-out takes.
  std::unique_ptr<corpus::Manifest> db_manifest;  // Of the database takes (may be `manifest`).
  std::vector<TakeRef> refs;  // The database manifest's primary takes, then extra held-out ones.
  size_t db_count = 0;        // refs[0, db_count) are database takes.
  std::vector<const corpus::Take*> held;
  std::vector<size_t> held_ref;                  // refs index of each held-out take.
  std::vector<database::AnalyzedTake> analysed;  // Per ref.

  const database::AnalyzedTake& HeldAnalysis(size_t h) const { return analysed[held_ref[h]]; }
  // The database takes that may be used with held-out take h (never it or its twins).
  std::vector<const database::AnalyzedTake*> TrainingFor(size_t h) const;
};

// Reads the manifests, picks the held-out takes (request.holdout, request.leave_one_out) and
// analyses every take once, in parallel (params.jobs); progress stage "analyse".
Result<HeldOutCorpus> PrepareHeldOut(const EvalRequest& request, const EvalParams& params,
                                     const std::function<void(const EvalProgress&)>& progress);

// True when `candidate` (a database take) must stay out of a database that evaluates `held`.
bool Related(const corpus::Take& held, const corpus::Take& candidate);
// A track sampled on an evaluation timeline of `frames` frames at `fps` from `start_s`.
Result<AngleSeries> EvalAngles(const motion::HeadTrack& track, double start_s, double fps,
                               int64_t frames);
// Frames of a take's evaluation timeline at `fps`.
int64_t TimelineFrames(const database::AnalyzedTake& take, double fps);
// Creates a report folder (and its parents) when needed; fails naming it.
Status CreateReportFolder(const std::string& dir);

}  // namespace headmotion::evaluation::internal
