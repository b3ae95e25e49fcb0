// headmotion synthesis, motion level: how far the output moves. The database's takes are
// scaled to a common amplitude when it is built (database::TakeLevel::gain), each take's own
// amplitude and F0 spread kept; over the takes, the logarithm of the amplitude is fitted as a
// line of the F0 spread (ordinary least squares), and an input is given the amplitude the line
// predicts for its own F0 spread, as a scale of the common level (docs/synthesis.md, "Level").
//
//   const LevelModel model = FitLevelModel(db);
//   const double scale = LevelScale(model, prosody::MeasuredF0Moments(seg), params.level);
#pragma once

#include "headmotion/database/database.h"
#include "headmotion/prosody/features.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::synthesis {

struct LevelModel {
  bool fitted = false;          // At least three source takes with motion and varied spreads.
  double common_rad = 0.0;      // Geometric mean amplitude of the motion as the synthesis reads it.
  double mean_spread_st = 0.0;  // Mean F0 spread of the takes.
  double slope = 0.0;           // d ln(amplitude) / d spread (1/semitone).
  double intercept = 0.0;       // ln(amplitude) at the mean spread.
  double min_rad = 0.0;         // The takes' own amplitudes: the prediction stays within them.
  double max_rad = 0.0;
};

// Over the database's source takes (mirrored copies share their source's level). Not fitted
// for databases without levels (format 4 and older).
LevelModel FitLevelModel(const database::Database& db);

// The output scale for speech with the F0 moments `moments`: the predicted amplitude over the
// common one (see LevelParams); 1 when the model is not fitted.
double LevelScale(const LevelModel& model, const prosody::F0Moments& moments,
                  const LevelParams& params, double frame_step_s);

}  // namespace headmotion::synthesis
