// headmotion synthesis, coupling: how the database's heads moved with their speech, as a
// linear model fitted over every take, used in stage 2 to prefer the segments whose recorded
// motion moves the way the new speech predicts (docs/synthesis.md, "Coupling").
//
// Per frame, the speech is described by five columns: log F0 (linear through unvoiced
// stretches), intensity (dB), their time derivatives and voicing, each box-smoothed over
// kSmoothS (0.5 s) and standardised over the take (the speaker's level removed). The
// motion by four: the angular velocity's three components and the angular speed, smoothed the
// same way and standardised over the take. A ridge regression over all takes' frames maps the
// first to the second. The database's mirrored copies cancel what prosody cannot tell (the
// side a head turns to); what remains is mostly the nod with loudness and voicing and the
// speed with rising loudness, the relations the recorded motion shows in every take.
//
//   CouplingModel model = CouplingModel::Fit(db);
//   std::vector<float> want = model.Predict(segmentation, intensity_db);  // per input segment
//   double cos = model.Agreement(std::span(want).subspan(s * CouplingModel::kDescriptor,
//                                                        CouplingModel::kDescriptor),
//                                model.Recorded(db_segment));            // -1 .. 1
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "headmotion/database/database.h"
#include "headmotion/prosody/segmentation.h"

namespace headmotion::synthesis {

// The per-frame speech columns of a stretch on one frame grid (step_s), smoothed and
// standardised: frames x 5, row-major. f0_hz: the cleaned contour (0 = unvoiced).
std::vector<double> CouplingSpeechColumns(std::span<const double> f0_hz,
                                          std::span<const double> intensity_db, double step_s,
                                          double smooth_s);

class CouplingModel {
 public:
  static constexpr int kSpeech = 5;   // Speech columns.
  static constexpr int kMotion = 4;   // Motion columns: angular velocity x, y, z, speed.
  static constexpr int kSpeedColumn = 3;
  static constexpr int kWindows = 4;  // A segment is described by its motion in 4 windows.
  static constexpr int kDescriptor = kWindows * kMotion;
  static constexpr double kSmoothS = 0.5;  // Box filter of both sides (s).

  // Fits the model on every take with motion; an empty model (fitted() false) when the
  // database holds too few frames with motion.
  static CouplingModel Fit(const database::Database& db, double smooth_s = kSmoothS);

  bool fitted() const { return fitted_; }
  double smooth_s() const { return smooth_s_; }
  // The recorded motion of database segment `segment` (standardised): kDescriptor values.
  std::span<const float> Recorded(int64_t segment) const;
  // The predicted motion of each input segment, kDescriptor values each; the speech is
  // standardised over the whole input, as a take's over the take.
  std::vector<float> Predict(const prosody::Segmentation& segmentation,
                             std::span<const double> intensity_db) const;
  // Predicted motion per frame (frames x kMotion) from standardised speech columns.
  std::vector<double> PredictFrames(std::span<const double> speech_columns) const;
  // Means of per-frame motion columns (frames x kMotion) in kWindows equal windows of
  // [begin, end): kDescriptor values.
  static void Describe(std::span<const double> columns, int64_t begin, int64_t end, float* out);

  // The cosine between a predicted and a recorded descriptor (or kMotion values), over the
  // motion columns the model predicts (used()).
  double Agreement(std::span<const float> predicted, std::span<const float> recorded) const;
  // Whether motion column m is predicted: its prediction's RMS over the database's frames is
  // at least kUsedShare of the largest column's. With the mirrored takes the side a head turns
  // or tilts to is not, so the cosine leaves those columns out rather than preferring the
  // segments that move little along them.
  static constexpr double kUsedShare = 0.1;
  bool used(int m) const { return used_[static_cast<size_t>(m)]; }

 private:
  bool fitted_ = false;
  double smooth_s_ = kSmoothS;
  std::array<bool, kMotion> used_{};
  // Per motion column its intercept and its kSpeech weights: kMotion x (kSpeech + 1).
  std::vector<double> weights_;
  std::vector<float> recorded_;  // segment_count x kDescriptor.
};

}  // namespace headmotion::synthesis
