// headmotion motion: SMPL-X body-model takes (.npz, e.g. BEAT2) as head tracks.
//
// A take stores per-frame local joint rotations as axis-angle vectors, `poses` (N, 3 * J),
// in the SMPL-X kinematic tree. The head orientation is the product of the local rotations
// from below the reference joint down to the head joint:
//
//   ImportOptions options;           // reference "" = spine3, head "" = head
//   Result<HeadTrack> t = ImportSmplxNpz("2_scott_0_1_1.npz", options);
//
// ImportSmplxNpz (import.h) reads a file; the functions here take the archive from memory.
#pragma once

#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/formats/npz/npy.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/motion/import.h"

namespace headmotion::motion {

// SMPL-X joint names in `poses` column order (joint j occupies columns 3j .. 3j+2).
const std::vector<std::string>& SmplxJointNames();

// The chain from the root to the head, as joint indices: pelvis 0, spine1 3, spine2 6,
// spine3 9, neck 12, head 15.
const std::vector<int>& SmplxHeadChain();

Result<HeadTrack> ImportSmplxNpz(const NpzArchive& archive, const ImportOptions& options);
Result<InspectReport> InspectSmplxNpz(const NpzArchive& archive, const ImportOptions& options);

}  // namespace headmotion::motion
