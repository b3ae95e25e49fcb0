#include "headmotion/synthesis/level.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace headmotion::synthesis {

LevelModel FitLevelModel(const database::Database& db) {
  LevelModel model;
  if (!db.has_levels()) return model;
  std::vector<double> x, y, read;
  for (const database::TakeInfo& t : db.takes()) {
    if (t.mirrored || t.level.amplitude_rad <= 0.0) continue;
    x.push_back(t.level.f0_spread_st);
    y.push_back(std::log(t.level.amplitude_rad));
    read.push_back(std::log(t.level.amplitude_rad * t.level.gain));
  }
  if (x.size() < 3) return model;
  const auto n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0, mr = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
    mr += read[i] / n;
  }
  double sxx = 0.0, sxy = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 1e-9)) return model;
  model.fitted = true;
  model.common_rad = std::exp(mr);
  model.mean_spread_st = mx;
  model.slope = sxy / sxx;
  model.intercept = my;
  model.min_rad = std::exp(*std::min_element(y.begin(), y.end()));
  model.max_rad = std::exp(*std::max_element(y.begin(), y.end()));
  return model;
}

double LevelScale(const LevelModel& model, const prosody::F0Moments& moments,
                  const LevelParams& params, double frame_step_s) {
  if (!model.fitted) return 1.0;
  const double prior = params.prior_voiced_s / frame_step_s;
  const double n = moments.count;
  const double spread = n + prior > 0.0
                            ? (n * moments.spread() + prior * model.mean_spread_st) / (n + prior)
                            : model.mean_spread_st;
  const double predicted = std::exp(model.intercept + params.effort_weight * model.slope *
                                                          (spread - model.mean_spread_st));
  return std::clamp(predicted, model.min_rad, model.max_rad) / model.common_rad;
}

}  // namespace headmotion::synthesis
