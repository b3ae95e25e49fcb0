// headmotion synthesis, cues: a nod, a shake, a tilt, a still head or a change of gaze at
// given times of the audio (synth --cues FILE; StreamSynthesizer::PushCue). The schema is
// docs/formats/cues.md. A cue list is read and checked (ParseCues, then CheckCues against the
// audio's length), prepared on a database (PrepareCues: the gestures the database recorded),
// and then acts at three places of the synthesis:
//   - the path search: around a nod, shake or tilt, a candidate whose recorded segment does not
//     hold that gesture where the cue falls pays CueParams::weight * strength (CueNodeCost);
//   - the joined motion: where the motion still holds no such gesture at the cue, one made from
//     the database's recorded ones is blended in (CueShaper, with CheckRecordedGestures);
//   - look_at turns the mean orientation toward a target, still fades to the rest pose
//     (CueShaper, frame by frame, so that a stream shapes each frame as it becomes final).
//
//   Result<CueList> cues = ReadCuesFile("cues.json");          // syntax, fields, kinds
//   HM_RETURN_IF_ERROR(CheckCues(*cues, audio_duration_s));    // times, overlaps
//   Result<PreparedCues> prepared = PrepareCues(db, *cues, {});
//   CueShaper shaper(*prepared);
//   for (frame t) shaper.Shape(t, phi, position);             // in time order
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"
#include "headmotion/database/gestures.h"

namespace headmotion::synthesis {

enum class CueKind { kNod, kShake, kTilt, kStill, kLookAt };
std::string_view CueKindName(CueKind kind);  // "nod", "shake", "tilt", "still", "look_at".
// The gesture a nod, shake or tilt asks for; kNone for still and look_at.
database::GestureKind GestureOf(CueKind kind);

// One cue. Validity (ParseCues, CheckCues): time_s finite and within the audio; strength in
// [0, 3] for a gesture, [0, 1] for still and look_at; duration_s in [0, 10], and > 0 for
// still; yaw_deg and pitch_deg within [-60, 60] for look_at (and only there).
struct Cue {
  double time_s = 0.0;
  CueKind kind = CueKind::kNod;
  // Gestures: 1 is the database's typical recorded gesture of the kind, 2 twice as large.
  // still: how close to the rest pose (1 = at rest). look_at: how far toward the target.
  double strength = 1.0;
  // Gestures: the gesture's length, centred on time_s (0 = CueParams' default of the kind).
  // still: the time the head rests from time_s. look_at: the time the turn takes from time_s
  // (0 = CueParams::look_at_move_s).
  double duration_s = 0.0;
  // look_at: the target (canonical yaw and pitch, motion/head_track.h), held until the next.
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
  // Where the cue was read: "line 3" (CSV, JSON lines) or "/cues/2" (a JSON pointer); named
  // in errors.
  std::string where;
};

struct CueList {
  std::string source;     // The file (or stream) the cues came from; named in errors.
  std::vector<Cue> cues;  // In time order.
};

// Cue parameters: what the search pays and what the gestures look like.
struct CueParams {
  // Segment cost a stage-2 candidate pays, per unit of strength, when the input segment holds a
  // nod, shake or tilt cue and its recorded segment has no gesture of that kind whose peak,
  // laid on the input segment, falls within tolerance_s of the cue (a weight of 1 is about a
  // semitone of RMS contour difference).
  double weight = 3.0;
  double tolerance_s = 0.15;
  // Gesture lengths when a cue gives none (s).
  double nod_s = 0.6;
  double shake_s = 1.0;
  double tilt_s = 1.0;
  double look_at_move_s = 0.6;
  // still: the fade into and out of the rest pose, at most a third of the hold (s).
  double still_fade_s = 0.3;
  // A gesture in the joined motion counts as there (no blend) when its amplitude reaches this
  // fraction of the one asked for.
  double present_fraction = 0.6;
  database::GestureParams gesture = {};

  Status Validate() const;
};

// Reads a cue file: JSON (an array of cue objects, or an object whose "cues" member is one)
// when its first non-blank character is '[' or '{', CSV with a header line otherwise. Unknown
// fields or columns, a missing time_s or kind, an unknown kind, a value out of range, yaw/pitch
// on a cue that is not look_at or missing on one that is: one error naming the file and the
// line (CSV) or the JSON pointer. The cues are sorted by time.
Result<CueList> ParseCues(std::string_view text, const std::string& source);
Result<CueList> ReadCuesFile(const std::string& path);
// One cue from a parsed JSON object (JSON files, JSON lines); `where` names it in errors.
Result<Cue> CueFromJson(const nlohmann::json& object, const std::string& where,
                        const std::string& source);
// One JSON line of a stream (`headmotion live --cues`): one cue object; `line` counts from 1.
Result<Cue> ParseCueLine(std::string_view text, int64_t line, const std::string& source);

// The interval a cue occupies (s): a gesture's [time - d/2, time + d/2], still's
// [time, time + d]; look_at's turn [time, time + d].
struct CueSpan {
  double begin_s = 0.0;
  double end_s = 0.0;
};
CueSpan SpanOf(const Cue& cue, const CueParams& params = {});

// Fails, naming the cue, when a time lies outside [0, duration_s] or two cues overlap (two of
// nod, shake, tilt and still; or two look_at turns), naming both.
Status CheckCues(const CueList& cues, double duration_s, const CueParams& params = {});

// A gesture made from the database's recorded ones: the labelled segment of median amplitude,
// its main axis detrended and tapered around the peak, at unit amplitude.
struct GestureShape {
  std::vector<double> values;  // Frames at the database's frame interval; peak at the middle.
  double step_s = 0.0;
  double typical_rad = 0.0;  // The median amplitude of the database's gestures of the kind.
  int64_t recorded = 0;      // How many labelled segments the database holds.
  int64_t source_segment = -1;
};

struct PreparedCues {
  CueList list;
  CueParams params;
  // Per gesture kind (indexed by database::GestureKind).
  GestureShape shapes[database::kGestureKindCount];
  // Per cue: true when the joined motion already holds its gesture (CheckRecordedGestures);
  // then no shape is blended in.
  std::vector<uint8_t> recorded;
  bool empty() const { return list.cues.empty(); }
};

// Fails on invalid parameters, and when the cues ask for a gesture the database holds no
// labelled segment of (a database built before format 4 holds none: rebuild it).
Result<PreparedCues> PrepareCues(const database::Database& db, CueList cues,
                                 const CueParams& params = {});
// The shapes of every gesture kind the database records (what a stream needs before it
// knows its cues); fails only on invalid parameters.
Result<PreparedCues> PrepareCueShapes(const database::Database& db, const CueParams& params = {});

// The extra segment cost of database segment `segment` as the candidate of the input segment
// [begin_s, end_s): weight * strength for every nod, shake or tilt cue within the input
// segment that the recorded segment's gesture (laid on the input segment) does not meet.
double CueNodeCost(const PreparedCues& cues, const database::Database& db, int64_t segment,
                   double begin_s, double end_s);

// Whether the span of a nod, shake or tilt cue overlaps [begin_s, end_s): there the cue, not
// the coupling model, says how the head moves.
bool HasGestureCue(const PreparedCues& cues, double begin_s, double end_s);

// Marks in cues.recorded the gesture cues that the joined motion `phi` (rotation vectors
// around the neutral pose, frame 0 at first_time_s, frame interval step_s) already holds: a
// gesture of the kind whose peak is within tolerance_s of the cue and whose amplitude reaches
// present_fraction of the one asked for.
void CheckRecordedGestures(const std::vector<Eigen::Vector3d>& phi, double first_time_s,
                           double step_s, PreparedCues& cues);

// Shapes motion frame by frame, in time order, by the cues: gestures blended in (the motion's
// own low frequencies kept, its gesture-axis detail faded under the shape), still fading to
// the rest pose, look_at turning the mean orientation (what rides on it is kept). Cues may be
// added while shaping (a stream); a cue whose time has passed acts from the next frame.
class CueShaper {
 public:
  explicit CueShaper(const PreparedCues* cues);
  // The shaped frame at time t (s); t must not decrease from call to call.
  void Shape(double t, Eigen::Vector3d& phi, Eigen::Vector3d& position);
  // A cue that arrives during shaping (checked by the caller against the cues before it).
  // A gesture whose span has begun plays from the next frame on, its peak delayed as much.
  void Add(Cue cue);
  const std::vector<Cue>& cues() const { return cues_; }

 private:
  struct Active {
    Cue cue;
    double begin_s = 0.0, end_s = 0.0;
    bool recorded = false;
    bool started = false;
    Eigen::Vector3d base = Eigen::Vector3d::Zero();  // Slow follower of the motion.
  };
  const PreparedCues* prepared_;
  std::vector<Cue> cues_;
  std::vector<Active> gestures_;  // Nod, shake, tilt, still: pending or playing.
  std::vector<Cue> looks_;        // look_at, in time order.
  double last_t_ = -1e300;
  Eigen::Vector3d look_from_ = Eigen::Vector3d::Zero();
  size_t look_next_ = 0;
  double look_begin_s_ = 0.0, look_end_s_ = 0.0;
  Eigen::Vector3d look_target_ = Eigen::Vector3d::Zero(), look_now_ = Eigen::Vector3d::Zero();
};

// The cues of a stream (StreamSynthesizer::PushCue): checked as they arrive against those
// before them, shaping each frame as it becomes final. Prepares the database's gesture shapes
// with the first cue; holds nothing and shapes nothing without one.
class CueStream {
 public:
  CueStream();
  ~CueStream();
  CueStream(CueStream&&) noexcept;
  CueStream& operator=(CueStream&&) noexcept;
  // Adds a cue (its time on the stream's audio, s). Fails, naming the cue, on a time before 0,
  // a cue that overlaps an earlier one (CheckCues), or a gesture the database holds none of.
  // `final_s`: the time up to which frames are final; a cue whose span begins before it acts
  // from the next frame (CueShaper::Add).
  Status Push(const database::Database& db, Cue cue, double final_s);
  void Shape(double t, Eigen::Vector3d& phi, Eigen::Vector3d& position) {
    if (shaper_) shaper_->Shape(t, phi, position);
  }
  size_t count() const { return shaper_ ? shaper_->cues().size() : 0; }

 private:
  std::unique_ptr<PreparedCues> prepared_;
  std::unique_ptr<CueShaper> shaper_;
};

// The shaped curve of a whole synthesis: CheckRecordedGestures, then every frame shaped.
void ApplyCues(PreparedCues& cues, double first_time_s, double step_s,
               std::vector<Eigen::Vector3d>& phi, std::vector<Eigen::Vector3d>& position);

}  // namespace headmotion::synthesis
