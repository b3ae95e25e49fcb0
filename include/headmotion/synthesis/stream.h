// headmotion synthesis, streamed: head motion for speech that is still arriving (a
// microphone, a text-to-speech stream), with a fixed latency. The same database and
// SynthesisParams as Synthesize; every stage works on what has been heard:
//
//   1. Pitch: pitch::PitchStream (frames decided with a fixed lag, the speaker's range
//      estimated online), at the audio's own rate as a file is tracked.
//   2. Cleaning and segmentation: the steps of prosody::CleanTrack on a sliding window, the
//      plausible range estimated from the voiced F0 heard so far (or fixed by the database's
//      segmentation floor_hz / ceiling_hz); a frame's cleaned value is final when the
//      lookahead after it has been heard. Onsets, segments and phrases follow with the
//      database's own segmentation parameters.
//   3. Matching, as each segment starts: stage 1 from the features of the speech heard in the
//      last LiveParams::context_s, stage 2 from the contour seen within the lookahead (its
//      prefix against the database segments' recorded contours), and the path extended by the
//      node with the least alpha S + beta G + repeat penalty + variant noise (the segment-level
//      path decided with lag 0).
//   4. Joining, causal: the chosen recording plays at its own rate from the onset and goes on
//      past the segment's end into what followed it in the take (a lead-out) until the next
//      onset; each start is offset to continue the motion's pose and velocity, the pose
//      offset fading over JoinParams::drift_time_s, the velocity offset over 2.5 times that;
//      long pauses fade into idle sway.
//   5. Seam smoothing: the motion goes out with a short delay (part of the lookahead), so
//      that each join is smoothed with frames on both sides of it, as the batch synthesis
//      smooths its seams.
//
// A pose once pulled never changes, and the poses do not depend on how the audio was cut into
// chunks (only on the samples, the parameters and the seed). docs/live.md gives the latency
// and quality figures.
//
//   Result<StreamSynthesizer> live = StreamSynthesizer::Create(db, 16000.0, params, {});
//   std::vector<StreamPose> poses;
//   while (have_audio) {
//     if (Status s = live->Push(chunk); !s) fail(s.error());
//     poses.clear();
//     live->Pull(poses);                  // the poses that became final
//     for (const StreamPose& p : poses) send(p);
//   }
//   live->Finish();
//   poses.clear();
//   live->Pull(poses);                    // the rest, up to the end of the audio
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/pitch/stream.h"
#include "headmotion/synthesis/params.h"
#include "headmotion/synthesis/synthesize.h"

namespace headmotion::synthesis {

// What only a stream needs; the rest is SynthesisParams.
struct LiveParams {
  // How much audio the synthesiser may wait for before a pose becomes final (s): a pose at
  // time t is final once the pitch frames up to t + lookahead_s are decided. The algorithmic
  // latency is lookahead_s plus the pitch stream's delay (PitchStream::latency_s: its lag and
  // half its window). The first 0.05 s of it go to the pitch (cleaning, and the contour
  // matched at an onset), up to the next 1/15 s to the seam smoothing's delay, the rest to the
  // pitch again. The default (14 frames at 120 Hz) is chosen from the leave-one-out
  // evaluation and bench/live_latency (docs/streaming.md, "Latency" and "Quality").
  double lookahead_s = 0.12;
  // Stage 1 compares the features of the speech heard within this window (s of phrase time,
  // pauses between phrases left out) with the database's phrases.
  double context_s = 4.0;
  // How the pitch is streamed (lag, warm-up, online range).
  pitch::StreamParams pitch = {};

  Status Validate() const;
};

// One output frame: frame k lies at k / params.output.fps on the audio's timeline.
struct StreamPose {
  int64_t frame = 0;
  double time_s = 0.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // Canonical head frame.
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();       // Offset from neutral (m).
};

// Counts for a report or a log.
struct StreamStats {
  int64_t samples = 0;   // Pushed.
  int64_t frames = 0;    // Pitch frames analysed (120 Hz).
  int64_t segments = 0;  // Onsets detected.
  int64_t phrases = 0;
  int64_t poses = 0;  // Pulled.
};

class StreamSynthesizer {
 public:
  // Fails on invalid parameters, a sample rate that does not suit the database's pitch
  // parameters (its Nyquist frequency below the ceiling), or a database without motion.
  // `db` must outlive the synthesiser.
  static Result<StreamSynthesizer> Create(const database::Database& db, double sample_rate,
                                          const SynthesisParams& params,
                                          const LiveParams& live = {});
  ~StreamSynthesizer();
  StreamSynthesizer(StreamSynthesizer&&) noexcept;
  StreamSynthesizer& operator=(StreamSynthesizer&&) noexcept;

  // Adds samples (full scale 1, any number). A sample that is not finite stops the stream
  // with an error naming its time; so does a Push after Finish.
  Status Push(std::span<const float> samples);
  // Ends the stream: every remaining pose up to the end of the audio becomes final
  // (round(duration * fps) frames in all, as Synthesize gives).
  Status Finish();
  // Adds a cue (cues.h; its time on the audio's timeline). It shapes the frames that are not
  // final yet: one whose span begins before the last final frame is delayed to start with
  // the next, so a cue for the time just heard takes effect within the lookahead. Fails,
  // naming the cue, on one that overlaps an earlier cue or asks for a gesture the database
  // holds none of; the stream goes on.
  Status PushCue(const Cue& cue);
  // Appends the poses that became final since the last call, in frame order.
  void Pull(std::vector<StreamPose>& out);
  // From now on, every segment chosen is appended to `log` (nullptr: none, the default; a
  // log grows with the stream). A choice's end_s is set when the next segment starts or the
  // recording stops playing.
  void LogChoices(std::vector<SegmentChoice>* log);

  double sample_rate() const;
  // The lookahead in effect (LiveParams::lookahead_s rounded to whole pitch frames) and the
  // algorithmic latency: lookahead plus the pitch stream's delay.
  double lookahead_s() const;
  double latency_s() const;
  StreamStats stats() const;
  // Bytes held by buffers that could grow with the stream; flat in steady state.
  size_t memory_bytes() const;

 private:
  struct State;
  explicit StreamSynthesizer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// The poses of a whole stream as a head track (the form Synthesize returns), e.g. for an
// export at the end of a live session. Poses must be consecutive frames from 0.
motion::HeadTrack PosesToTrack(const std::vector<StreamPose>& poses, double fps, bool translation);

}  // namespace headmotion::synthesis
