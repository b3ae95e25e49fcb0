// Pieces of the BVH reader shared between its source files; not part of the public API.
#pragma once

#include <string>

#include "headmotion/motion/formats/bvh/bvh.h"

namespace headmotion::motion::internal {

// States a "Frames:" count that disagrees with the rows present; with `advise`, also how to
// import anyway (the probable true frame time when the rows look evenly subsampled).
std::string DescribeBvhFrameCountMismatch(const BvhFile& file, bool advise);

}  // namespace headmotion::motion::internal
