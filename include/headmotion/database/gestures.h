// headmotion database, gestures: nods, shakes and tilts found in recorded head motion. The
// builder labels every database segment with the clearest gesture of its recorded motion
// (the segment_gesture sections, docs/formats/database.md); the synthesis prefers labelled
// segments where a cue asks for a gesture, checks its output with the same detector, and
// makes a gesture from the labelled recordings where none fits (synthesis/cues.h).
//
// Motion is given as rotation vectors around the take's neutral pose, one per frame, in the
// canonical head frame (motion/head_track.h): x is the pitch axis (positive nods the face
// down), y the yaw axis, z the roll axis.
//
//   std::vector<Eigen::Vector3d> phi = ...;              // a segment's frames re neutral
//   Gesture g = LabelGesture(phi, 1.0 / 120.0);          // the clearest one, or kNone
//   Gesture nod = FindGesture(GestureKind::kNod, phi, 1.0 / 120.0, 0, phi.size());
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string_view>

namespace headmotion::database {

enum class GestureKind : uint8_t {
  kNone = 0,
  kNod = 1,    // A downward-then-up pitch excursion.
  kShake = 2,  // A yaw oscillation: at least two reversals.
  kTilt = 3,   // A roll excursion to one side and back.
};
inline constexpr uint8_t kGestureKindCount = 4;
std::string_view GestureName(GestureKind kind);  // "none", "nod", "shake", "tilt".
// The rotation-vector component a gesture moves: 0 (pitch) for a nod, 1 (yaw) for a shake,
// 2 (roll) for a tilt.
int GestureAxis(GestureKind kind);

// What makes a gesture. The thresholds are about the size of the smallest gestures an
// observer calls a nod or a shake in the corpus takes; the windows are the time a swing may
// take.
struct GestureParams {
  // Nod: the pitch rises (face down) by at least nod_min_rad within nod_half_s before its
  // peak and falls back by as much within nod_half_s after it.
  double nod_min_rad = 0.035;  // 2 degrees.
  double nod_half_s = 0.35;
  // Shake: three yaw turning points within shake_span_s, each swing between them at least
  // shake_min_rad.
  double shake_min_rad = 0.035;
  double shake_span_s = 1.0;
  // Tilt: the roll leaves its level by at least tilt_min_rad, to either side, and comes back,
  // each within tilt_half_s.
  double tilt_min_rad = 0.035;
  double tilt_half_s = 0.5;
  // The motion is smoothed with a Gaussian of this sigma (s) before the search, so that
  // capture jitter makes no turning points.
  double smooth_s = 0.025;
};

struct Gesture {
  GestureKind kind = GestureKind::kNone;
  int64_t peak = 0;            // Frame of the peak (a nod's lowest face point, a shake's
                               // middle turning point), from the start of the motion given.
  double amplitude_rad = 0.0;  // The smaller of the swings into and out of the peak.
  // Amplitude over the kind's threshold: > 1 for a gesture; what LabelGesture compares.
  double clarity = 0.0;
};

// The largest gesture of `kind` in `phi` (frame interval `step_s`) whose peak lies in frames
// [peak_from, peak_to) (clipped to the motion); kind kNone when there is none above the
// threshold.
Gesture FindGesture(GestureKind kind, std::span<const Eigen::Vector3d> phi, double step_s,
                    int64_t peak_from, int64_t peak_to, const GestureParams& params = {});

// The clearest nod, shake or tilt of `phi` (ties: nod, then shake, then tilt); kNone when the
// motion holds none.
Gesture LabelGesture(std::span<const Eigen::Vector3d> phi, double step_s,
                     const GestureParams& params = {});

}  // namespace headmotion::database
