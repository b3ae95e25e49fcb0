// Fixtures shared by the synthesis tests: a two-take synthetic database and the analysis of one
// of its takes as input speech, whose exact match is therefore in the database.
#pragma once

#include <algorithm>
#include <cmath>

#include "headmotion/core/result.h"
#include "headmotion/database/build.h"
#include "headmotion/synthesis/synthesize.h"
#include "support/synthetic_database.h"

namespace headmotion::synthesis {

using testing::SyntheticTake;

inline const database::Database& SyntheticDb() {
  static const database::Database* db = [] {
    static const database::AnalyzedTake a = SyntheticTake("alpha", 20.0, 0);
    static const database::AnalyzedTake b = SyntheticTake("beta", 16.0, 1);
    Result<database::Database> r = database::AssembleDatabase({&a, &b}, {}, {"synthetic", ""});
    HM_ASSERT(r.ok());
    return new database::Database(std::move(*r));
  }();
  return *db;
}

// Input: the synthetic take "alpha" itself (a speech whose exact match is in the database).
inline InputAnalysis SelfInput(double seconds = 20.0, int variant = 0) {
  database::AnalyzedTake t = SyntheticTake("input", seconds, variant);
  Result<InputAnalysis> in = AnalyzeInputPitch(std::move(t.pitch), SyntheticDb());
  HM_ASSERT(in.ok());
  in->duration_s = seconds;
  return std::move(*in);
}

inline double AngleOf(const Eigen::Quaterniond& q) {
  return 2.0 * std::acos(std::min(1.0, std::abs(q.normalized().w())));
}

}  // namespace headmotion::synthesis
