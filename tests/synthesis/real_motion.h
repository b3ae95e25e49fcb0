// The database's own recorded motion as a yardstick for synthesised motion.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "headmotion/database/database.h"

namespace headmotion::synthesis {

// Per-frame angle change (rad) of the database's real motion at 120 Hz, sorted, and the
// largest change of that change (an acceleration bound).
inline std::vector<double> RealSteps(const database::Database& db, double* max_accel) {
  std::vector<double> steps;
  *max_accel = 0.0;
  for (size_t t = 0; t < db.take_count(); ++t) {
    double previous = -1.0;
    for (int64_t i = 1; i < db.take(t).frame_count; ++i) {
      if (!db.has_motion(t, i) || !db.has_motion(t, i - 1)) {
        previous = -1.0;
        continue;
      }
      const double step = db.pose(t, i).rotation.cast<double>().angularDistance(
          db.pose(t, i - 1).rotation.cast<double>());
      if (previous >= 0.0) *max_accel = std::max(*max_accel, std::abs(step - previous));
      previous = step;
      steps.push_back(step);
    }
  }
  std::sort(steps.begin(), steps.end());
  return steps;
}

}  // namespace headmotion::synthesis
