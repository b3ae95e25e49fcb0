#include <cmath>
#include <string>

#include "headmotion/pitch/tracker.h"

namespace headmotion::pitch {

namespace {

Error Invalid(const std::string& field, const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, "", "field " + field, message);
}

bool FinitePositive(double v) { return std::isfinite(v) && v > 0.0; }
bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

Status PitchParams::Validate() const {
  if (!FinitePositive(time_step_s) || time_step_s > 1.0) {
    return Invalid("time_step_s", "time step must lie in (0, 1] s");
  }
  if (!FinitePositive(floor_hz)) return Invalid("floor_hz", "pitch floor must be positive");
  if (!FinitePositive(ceiling_hz) || ceiling_hz <= floor_hz) {
    return Invalid("ceiling_hz", "pitch ceiling must be above the floor");
  }
  if (max_candidates < 2 || max_candidates > 100) {
    return Invalid("max_candidates", "the number of candidates must lie in [2, 100]");
  }
  if (!(silence_threshold >= 0.0 && silence_threshold <= 1.0)) {
    return Invalid("silence_threshold", "thresholds must lie in [0, 1]");
  }
  if (!(voicing_threshold >= 0.0 && voicing_threshold <= 1.0)) {
    return Invalid("voicing_threshold", "thresholds must lie in [0, 1]");
  }
  if (!FiniteNonNegative(octave_cost)) return Invalid("octave_cost", "costs must be >= 0");
  if (!FiniteNonNegative(octave_jump_cost)) {
    return Invalid("octave_jump_cost", "costs must be >= 0");
  }
  if (!FiniteNonNegative(voiced_unvoiced_cost)) {
    return Invalid("voiced_unvoiced_cost", "costs must be >= 0");
  }
  if (!(periods_per_window >= 1.0 && periods_per_window <= 20.0)) {
    return Invalid("periods_per_window", "periods per window must lie in [1, 20]");
  }
  if (interpolation_depth < 1 || interpolation_depth > 1000) {
    return Invalid("interpolation_depth", "interpolation depth must lie in [1, 1000]");
  }
  return Status::Ok();
}

}  // namespace headmotion::pitch
