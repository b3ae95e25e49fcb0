// headmotion synthesis, styles: which of a database's takes the motion may come from, and what
// a candidate from another take pays (StyleParams; synth --style, --style-weight).
//
//   Result<TakeSelection> styled = SelectTakes(db, params.style);   // unknown tags fail
//   PhraseIndex index = PhraseIndex::Build(db, &*styled);          // stage 1 on those takes
//   double extra = styled->CostOf(take);                           // stage 2, per candidate
#pragma once

#include <cstdint>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::synthesis {

struct TakeSelection {
  // Per database take: 1 when it has one of the requested styles. Empty: no style requested,
  // every take is as good as any other.
  std::vector<uint8_t> styled;
  double weight = 0.0;  // StyleParams::weight.

  bool active() const { return !styled.empty(); }
  // Only the styled takes may be used (a style without --style-weight).
  bool restricts() const { return active() && weight == 0.0; }
  bool allows(int64_t take) const {
    return !restricts() || styled[static_cast<size_t>(take)] != 0;
  }
  // The extra segment cost of a candidate from `take` (0 for a styled take, or no style).
  double CostOf(int64_t take) const {
    return active() && styled[static_cast<size_t>(take)] == 0 ? weight : 0.0;
  }
  // The styled takes' indices; empty when no style is requested.
  std::vector<int64_t> StyledTakes() const;
};

// The takes with any of params.tags. Fails on a tag no take has, listing the database's styles,
// and when the styled takes hold no segment with complete motion.
Result<TakeSelection> SelectTakes(const database::Database& db, const StyleParams& params);

}  // namespace headmotion::synthesis
