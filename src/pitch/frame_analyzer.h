// The short-term analysis of tracker.cc one frame at a time, for trackers that see the samples
// as they come (pitch/stream.h): the same numbers as AnalyzeFrames gives for a frame whose
// samples and global peak are the same.
#pragma once

#include <cstdint>
#include <memory>

#include "headmotion/pitch/tracker.h"

namespace headmotion::pitch::internal {

class FrameAnalyzer {
 public:
  // Analyses over params' range as given (one pass); params must be valid for fs.
  FrameAnalyzer(const PitchParams& params, double fs);
  ~FrameAnalyzer();
  FrameAnalyzer(const FrameAnalyzer&) = delete;
  FrameAnalyzer& operator=(const FrameAnalyzer&) = delete;

  int window_samples() const;  // n: the window's length in samples.
  int extra() const;           // Samples read beyond each end of the window (local mean).
  // First sample of the window of the frame centred at t (s).
  int64_t WindowStart(double t) const;

  // The frame centred at t whose window starts at x; x[-extra(), n + extra()) must be
  // readable (zeros outside the signal). Reuses out.candidates' capacity.
  void Analyze(const float* x, double t, double global_peak, FrameAnalysis& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double fs_;
};

// The peak of |x - mean| from the extremes lo and hi: max(hi - mean, mean - lo).
double SignalPeak(double mean, float lo, float hi);
// The global peak TrackPitch measures on x[0, n): SignalPeak of its mean and extremes.
double WholeSignalPeak(const float* x, int64_t n);

}  // namespace headmotion::pitch::internal
