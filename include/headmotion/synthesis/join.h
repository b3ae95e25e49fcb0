// headmotion synthesis, joining (Chuang & Bregler's "Final Joining"): the chosen database
// segments are resampled to the input segments' lengths, each started where the previous one
// ended, the offset pulled back toward the recorded pose (no drift), the seams smoothed, and
// pauses filled with low-amplitude sway. All on the input's frame timeline (120 Hz), in
// rotation vectors around the neutral pose (phi: q = exp(phi) * neutral) and position offsets
// from the neutral position; ToOutput turns the curve into a head track at the output rate.
//
//   MotionCurve curve = IdleMotion(db, frames, first_time_s, params.join, seed);
//   std::vector<int64_t> seams;
//   PlacePhrase(db, placements, params.join, next_phrase_begin, curve, &seams);
//   SmoothSeams(seams, params.join, curve);
//   motion::HeadTrack track = ToOutput(curve, duration_s, params.output);
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "headmotion/core/random.h"
#include "headmotion/database/database.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::synthesis {

struct MotionCurve {
  double first_time_s = 0.0;              // Time of frame 0 on the audio.
  double step_s = 0.0;                    // Frame interval.
  std::vector<Eigen::Vector3d> phi;       // Rotation vector (rad) around the neutral pose.
  std::vector<Eigen::Vector3d> position;  // Offset from the neutral position (m).
  int64_t size() const { return static_cast<int64_t>(phi.size()); }
};

// Recorded motion laid onto input frames [begin, end): take frames [source_begin,
// source_end) resampled to end - begin frames. Either a chosen database segment, or the
// recorded motion just before or after one (segment = -1): what the speaker did before
// starting and after ending a phrase, laid into the pause around an input phrase.
struct Placement {
  int64_t begin = 0;
  int64_t end = 0;
  int64_t segment = -1;  // Database segment; -1 for a lead-in or lead-out.
  int64_t take = 0;
  int64_t source_begin = 0;
  int64_t source_end = 0;
};

// The placement of database segment `segment` onto [begin, end).
Placement SegmentPlacement(const database::Database& db, int64_t segment, int64_t begin,
                           int64_t end);

// Take frames [source_begin, source_end) (at least one) resampled to `length` >= 1 frames
// (slerp; first and last frame kept), relative to the take's neutral pose.
MotionCurve RecordedMotion(const database::Database& db, int64_t take, int64_t source_begin,
                           int64_t source_end, int64_t length);
// The same for a database segment's frames.
MotionCurve SegmentMotion(const database::Database& db, int64_t segment, int64_t length);

// How many frames of recorded motion (at most `limit`) lie just before take frame `frame`
// (direction -1) or from it on (+1) without a gap: the room for a lead-in or lead-out.
int64_t RecordedRun(const database::Database& db, int64_t take, int64_t frame, int direction,
                    int64_t limit);

// Idle sway frame by frame, for as long as asked (memory: one piece): pieces of recorded
// database motion of idle_piece_s, low-passed (Gaussian, idle_sigma_s), scaled by
// idle_amplitude and joined end to start. Deterministic for a seed; zeros when the database
// has no stretch of motion to sway with or idle_amplitude is 0. `takes`: the takes to cut
// pieces from (Direction::StyledTakes); empty for every take. `rate`: the pieces play at this
// many times their recorded speed (DirectionParams::activity; the low pass then acts on the
// played motion's time scale).
class IdleSway {
 public:
  IdleSway(const database::Database& db, const JoinParams& params, uint64_t seed,
           std::vector<int64_t> takes = {}, double rate = 1.0);
  void Next(Eigen::Vector3d& phi, Eigen::Vector3d& position);
  size_t memory_bytes() const;

 private:
  bool NextPiece();
  const database::Database* db_;
  JoinParams params_;
  std::vector<int64_t> takes_;
  double rate_ = 1.0;
  double position_ = 0.0;  // Fractional index into the piece when rate_ != 1.
  SplitMix64 rng_;
  double step_;
  int64_t piece_;
  bool exhausted_;
  bool started_ = false;
  std::vector<Eigen::Vector3d> phi_, pos_;  // The piece, low-passed, with its padding.
  int64_t offset_ = 0, index_ = 0, length_ = 0;
  double fade_ = 1.0;
  Eigen::Vector3d d_phi_ = Eigen::Vector3d::Zero(), d_pos_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_phi_ = Eigen::Vector3d::Zero(), last_pos_ = Eigen::Vector3d::Zero();
};

// `frames` of IdleSway.
MotionCurve IdleMotion(const database::Database& db, int64_t frames, double first_time_s,
                       const JoinParams& params, uint64_t seed,
                       const std::vector<int64_t>& takes = {}, double rate = 1.0);

// Lays a phrase's placements (contiguous, in order) onto `curve`, which holds the motion
// before them (idle or earlier phrases): each starts one frame of its own motion after the
// previous frame, its offset decaying over drift_time_s (a placement that continues the
// previous one's recording needs no offset beyond what is left of it); after the phrase the
// curve fades back into what it held over idle_blend_s, but not past `fade_limit` (the next
// phrase's first frame). Appends to `seams` the first frame of every placement that does not
// continue its predecessor's recording, and the phrase end.
void PlacePhrase(const database::Database& db, const std::vector<Placement>& placements,
                 const JoinParams& params, int64_t fade_limit, MotionCurve& curve,
                 std::vector<int64_t>* seams);

// Blends a smoothed copy in around every seam (see JoinParams::seam_smooth_s).
void SmoothSeams(const std::vector<int64_t>& seams, const JoinParams& params, MotionCurve& curve);

// The head track at params.fps covering [0, duration_s): round(duration_s * fps) frames (at
// least one), frame k at k / fps, interpolated from the curve (held at its ends); intensity
// scales phi and the position; `still` gives identity rotations and zero translation;
// without `translation` the track has none.
motion::HeadTrack ToOutput(const MotionCurve& curve, double duration_s, const OutputParams& params);
// Output frames [first, first + count) of the same timeline (frame k at k / fps), for a
// track written in parts; start_time_s is first / fps.
motion::HeadTrack ToOutputFrames(const MotionCurve& curve, int64_t first, int64_t count,
                                 const OutputParams& params);

}  // namespace headmotion::synthesis
