#include "headmotion/synthesis/style.h"

#include <string>

namespace headmotion::synthesis {

std::vector<int64_t> TakeSelection::StyledTakes() const {
  std::vector<int64_t> out;
  for (size_t t = 0; t < styled.size(); ++t) {
    if (styled[t] != 0) out.push_back(static_cast<int64_t>(t));
  }
  return out;
}

Result<TakeSelection> SelectTakes(const database::Database& db, const StyleParams& params) {
  TakeSelection selection;
  selection.weight = params.weight;
  if (params.tags.empty()) return selection;
  selection.styled.assign(db.take_count(), 0);
  for (const std::string& tag : params.tags) {
    bool found = false;
    for (size_t t = 0; t < db.take_count(); ++t) {
      if (!database::HasStyle(db.take(t), tag)) continue;
      selection.styled[t] = 1;
      found = true;
    }
    if (!found) {
      std::string list;
      for (const std::string& s : database::DatabaseStyles(db)) {
        list += (list.empty() ? "" : ", ") + s;
      }
      return MakeError(ErrorCode::kInvalidArgument, db.path(), "--style",
                       "no take has the style '" + tag + "'; the database's styles: " + list);
    }
  }
  bool usable = false;
  for (size_t s = 0; s < db.segment_count() && !usable; ++s) {
    const database::SegmentRecord seg = db.segment(s);
    usable = seg.usable() && selection.styled[static_cast<size_t>(seg.take)] != 0;
  }
  if (!usable) {
    return MakeError(ErrorCode::kData, db.path(), "--style",
                     "the takes with the requested styles have no segment with complete motion");
  }
  return selection;
}

}  // namespace headmotion::synthesis
