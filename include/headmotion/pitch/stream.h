// headmotion pitch, streamed: the F0 contour of speech that is still arriving (a microphone,
// a network stream), frame by frame, with a fixed delay. The same analysis as TrackPitch
// (tracker.h); what TrackPitch takes from the whole signal is taken from what has been heard:
//
//   - Frames are analysed as soon as their window is complete.
//   - The Viterbi path is decided with a fixed lag (FixedLagPath): when frame n arrives, the
//     best path ending at n fixes frame n - lag for good. The forward pass is incremental and
//     memory holds lag + 1 frames.
//   - The global peak of the voicing and silence thresholds is the running peak of
//     |x - running mean| over the samples heard up to the end of the frame's window, and for
//     the frames of a short warm-up over all of it (StreamParams::peak_warmup_s);
//     StreamParams::peak_hint can give a known level instead.
//   - The speaker's range (PitchParams::speaker_range) is estimated online: a first pass over
//     [floor_hz, ceiling_hz] runs beside the final one, its voiced F0 fills a histogram, and
//     every StreamParams::range_update_s the final pass takes De Looze & Hirst's range from
//     the histogram's quartiles. Without speaker_range the range is the one given.
//
// Frames do not depend on how the samples are cut into chunks, and a frame once returned never
// changes.
//
//   pitch::PitchStream stream(16000.0, pitch::PitchParams{}, pitch::StreamParams{});
//   std::vector<pitch::PitchFrame> frames;
//   while (have_audio) {
//     frames.clear();
//     if (Status s = stream.Push(chunk, frames); !s) fail(s.error());
//     for (const pitch::PitchFrame& f : frames) use(f.time_s, f.f0_hz);
//   }
//   frames.clear();
//   stream.Finish(frames);   // The last `lag` frames.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/pitch/path_finder.h"
#include "headmotion/pitch/tracker.h"

namespace headmotion::pitch {

// How PitchStream makes the whole-signal parts of the analysis causal. Defaults are chosen from
// bench/pitch_stream_agreement and bench/pitch_accuracy --stream (docs/pitch.md, "Streaming").
struct StreamParams {
  // Frames between a frame's analysis and its decision. Frame k is returned once frame
  // k + lag has been analysed: the delay is lag * time_step_s plus half the window. 5 is the
  // smallest lag whose frames agree with the whole-file track on 99 % of frames (voicing, and
  // F0 within 1 %); 10 removes a quarter of the gross errors left, for 42 ms more.
  int lag_frames = 5;
  // Centre of frame 0 (s); frame k lies at first_frame_s + k * time_step_s. Negative: half the
  // window of floor_hz, the earliest frame whose window fits. A caller who knows the length of
  // the recording can pass MakeFrameGrid(...).first_time_s to get Praat's grid exactly.
  double first_frame_s = -1.0;
  // The level (peak of |x - mean|, full scale 1) the silence threshold refers to. 0: the
  // running peak of what has been heard. A positive value is used as given (a calibrated
  // input, or the peak of a known recording), so that frames do not depend on the past.
  double peak_hint = 0.0;
  // The running peak is at least this (full scale 1). 0: no floor.
  double peak_floor = 0.0;
  // Frames of the first peak_warmup_s are analysed only once that much has been heard, with the
  // peak of it, so that the first frames are not measured against the noise before the first
  // word. Those frames come late (up to peak_warmup_s plus the usual delay, in one burst); the
  // delay of every later frame is unchanged. The samples of the warm-up are held meanwhile.
  double peak_warmup_s = 0.5;
  // PitchParams::speaker_range online: voiced time the first pass needs before the range
  // narrows (a range from less is often too narrow for what follows), and how often (s of
  // audio) the range is re-estimated from all F0 heard.
  double range_min_voiced_s = 1.0;
  double range_update_s = 0.25;

  Status Validate() const;
};

// The Viterbi path through a stream of candidate frames, decided with a fixed lag: after frame
// n is pushed, frame n - lag takes the candidate that the best path ending at n passes through
// (ties to the lowest index, as Backtrack). With lag >= the number of frames, the path equals
// Backtrack(RunForward(lattice)). Memory: lag + 1 frames of width nodes.
class FixedLagPath {
 public:
  // width: nodes per frame; costs as in PathLattice (already scaled by the time step).
  FixedLagPath(int width, int lag, float octave_jump_cost, float voiced_unvoiced_cost);

  // Adds a frame: width frequencies (0 unvoiced, -1 unused) and local scores. Returns the
  // candidate chosen for frame frames() - 1 - lag, or -1 while fewer than lag + 1 frames came.
  int Push(const float* frequency_hz, const float* local_score);
  // The choices of the frames not yet decided, in order; the path then starts anew.
  void Finish(std::vector<int>& chosen);

  // The frequency of node `node` of frame k, one of the last lag + 1 frames pushed.
  float Frequency(int64_t k, int node) const;
  int64_t frames() const { return frames_; }  // Pushed since the start or the last Finish.
  int lag() const { return lag_; }
  size_t memory_bytes() const;

 private:
  int Trace(int64_t from, int64_t to) const;
  int width_, lag_;
  PathLattice costs_;  // Only the two costs: TransitionCost reads them.
  int64_t frames_ = 0;
  std::vector<float> frequency_;  // (lag + 1) x width, ring by frame.
  std::vector<double> score_, next_score_;
  std::vector<int> back_;  // (lag + 1) x width, ring by frame.
};

class PitchStream {
 public:
  // sample_rate of the samples to come. Invalid parameters are reported by status() and by
  // every Push.
  PitchStream(double sample_rate, const PitchParams& params, const StreamParams& stream = {});
  ~PitchStream();
  PitchStream(PitchStream&&) noexcept;
  PitchStream& operator=(PitchStream&&) noexcept;

  // Ok, or why the stream stopped (invalid parameters, a sample that is not finite).
  const Status& status() const;

  // Adds samples (any number) and appends the frames that became final to `out`. A sample
  // that is not finite stops the stream with an error naming its index and time.
  Status Push(std::span<const float> samples, std::vector<PitchFrame>& out);
  // Ends the stream: appends every frame not yet returned whose window fits in the samples
  // pushed. Further Pushes fail.
  Status Finish(std::vector<PitchFrame>& out);

  int64_t samples_pushed() const;
  int64_t frames_returned() const;
  // The range the final pass searches now (PitchParams::speaker_range: narrowed online).
  double search_floor_hz() const;
  double search_ceiling_hz() const;
  // Frames between analysis and decision, and the algorithmic delay of a frame: the time from
  // the frame's centre to the last sample needed before it is returned (lag and half window).
  int lag_frames() const;
  double latency_s() const;
  // Bytes held by the buffers that could grow with the stream (samples, path, frames, range
  // histogram); flat in steady state.
  size_t memory_bytes() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace headmotion::pitch
