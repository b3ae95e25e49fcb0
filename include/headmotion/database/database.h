// headmotion database: the motion database of Chuang & Bregler's section 3.2.1, immutable.
//
// A database holds takes (speech recordings paired with head motion; every take also as a
// mirrored copy that shares the audio), each on one frame timeline shared by audio and motion:
// frame i of a take lies at the centre of pitch frame i (120 Hz by default). Per frame: the
// head pose (rotation, translation), whether the motion has a sample there, the cleaned F0 and
// the intensity. The takes' prosody is cut into phrases and segments (prosody/segmentation.h);
// per phrase the stage-1 features (raw and normalised across the database), per segment the
// stage-2 pitch contour (resampled to the database's contour length), its frame range and the
// head motion's boundary poses and velocities.
//
// The database is always backed by one archive image (archive/archive.h), whether it was just
// built (build.h) or opened from a file, so both take the same validation path and a saved
// file is exactly the image in memory. Opening maps the file and validates every checksum and
// every structural rule (docs/formats/database.md); the accessors then never fail.
//
//   Result<Database> db = Database::Open("default.hmdb");
//   for (size_t s = 0; s < db->segment_count(); ++s) {
//     SegmentRecord seg = db->segment(s);
//     const TakeInfo& take = db->take(seg.take);
//     std::span<const float> contour = db->contour(s);
//     Pose start = db->pose(seg.take, seg.begin);
//   }
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/archive/archive.h"
#include "headmotion/core/result.h"
#include "headmotion/database/gestures.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/prosody/analysis.h"
#include "headmotion/prosody/features.h"
#include "headmotion/prosody/segmentation.h"

namespace headmotion::database {

// File identity: 8-byte magic and the format versions this build reads and writes.
inline constexpr std::string_view kMagic{"HMDB\r\n\x1a\n", 8};
// Version 4 labels each segment's gesture (nod, shake, tilt; gestures.h); version 3 files are
// read with none. Version 3 records each take's style tags; version 2 files are read with none
// (their takes keep the speaker as their one style). Version 2 records pitch.speaker_range; version
// 1 files were built without it (Praat's single pass) and are read so.
inline constexpr uint32_t kFormatVersion = 4;
inline constexpr uint32_t kMinFormatVersion = 1;
// The usual file extension.
inline constexpr const char* kExtension = ".hmdb";

// How a database is built; recorded in the file so that new audio is analysed exactly as the
// database was (synthesis reads them back).
struct BuildParams {
  // Pitch tracking. Its time step is the frame interval of every take's timeline.
  pitch::PitchParams pitch;
  // Cleaning, segments and phrases.
  prosody::SegmentationParams segmentation;
  // Add every take's motion mirrored across the sagittal plane as a separate take sharing the
  // audio (the paper's doubling of the database).
  bool mirror = true;
  // Gaps in the captured motion up to this long are bridged by slerp before sampling (s);
  // longer gaps stay gaps, and segments touching them are marked unusable.
  double max_motion_gap_s = 0.25;
  // Boundary velocities are finite differences over this many frames inside the segment
  // (a one-sided difference: the joined motion uses only the segment's own frames).
  int velocity_frames = 4;

  // How speech is analysed for this database: its takes when built, new speech when matched.
  prosody::SpeechParams speech() const { return {pitch, segmentation}; }
  Status Validate() const;
};

// Flags of a segment (bit mask).
enum SegmentFlag : uint8_t {
  // Every frame of the segment has a motion sample: the segment can be used in synthesis.
  kMotionComplete = 1 << 0,
};

struct Pose {
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();  // Canonical head frame.
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();         // Metres.

  bool operator==(const Pose& o) const {
    return rotation.coeffs() == o.rotation.coeffs() && translation == o.translation;
  }
};

// Motion at one end of a segment.
struct Boundary {
  Pose pose;
  // Angular velocity (rad/s) in the canonical frame: q(t + dt) = exp(w dt / 2) q(t).
  Eigen::Vector3f angular_velocity = Eigen::Vector3f::Zero();
  Eigen::Vector3f linear_velocity = Eigen::Vector3f::Zero();  // m/s.
};

// One take as listed in the database.
struct TakeInfo {
  std::string id;         // Unique; a mirrored copy is "<source_id>~mirror".
  std::string source_id;  // The manifest take it was built from.
  std::string speaker;
  // The manifest's style tags (corpus::Take::style), in its order; a mirrored copy shares them.
  std::vector<std::string> styles;
  bool mirrored = false;
  bool has_translation = false;  // False: the capture had no head position (zeros stored).
  std::string audio;             // Audio file, as resolved when the database was built.
  std::string motion;            // Motion file, likewise.
  std::string motion_format;
  std::string license;
  std::string source;
  std::string capture;
  double audio_duration_s = 0.0;
  double first_frame_time_s = 0.0;  // Centre of frame 0 on the audio (s).
  double frame_step_s = 0.0;        // Frame interval (s): the database's pitch time step.
  // Ranges in the database's arrays.
  int64_t frame_begin = 0;
  int64_t frame_count = 0;
  int64_t first_phrase = 0;
  int64_t phrase_count = 0;
  int64_t first_segment = 0;
  int64_t segment_count = 0;
  int64_t motion_frames = 0;  // Frames with a motion sample.
  Pose neutral;               // Mean pose over the frames with a sample.

  bool operator==(const TakeInfo&) const = default;
};

struct PhraseRecord {
  int64_t take = 0;
  int64_t first_segment = 0;  // Database-wide segment index.
  int64_t segment_count = 0;
  int64_t begin = 0;  // Frames of the take's timeline; end is one past the last.
  int64_t end = 0;
};

struct SegmentRecord {
  int64_t take = 0;
  int64_t phrase = 0;      // Database-wide phrase index.
  int64_t begin = 0;       // Frames of the take's timeline (see prosody::Segment).
  int64_t voiced_end = 0;  //
  int64_t end = 0;         //
  uint8_t flags = 0;       // SegmentFlag bits.

  int64_t length() const { return end - begin; }
  int64_t voiced_length() const { return voiced_end - begin; }
  int64_t tail_length() const { return end - voiced_end; }
  bool usable() const { return (flags & kMotionComplete) != 0; }
};

// What the database was built from and with (the file's "build" section).
struct BuildInfo {
  BuildParams params;
  double frame_rate_hz = 0.0;  // 1 / params.pitch.time_step_s.
  int contour_length = 0;      // Points per segment contour: the mean pitch-segment length.
  prosody::FeatureNormalizer normalizer;
  std::string manifest;       // The manifest it was built from.
  std::string manifest_name;  // Its "name", if any.
  std::string tool_version;   // headmotion version that built it.
};

class Database {
 public:
  // Opens and validates a database file; errors name the file and the section or record.
  static Result<Database> Open(const std::string& path, const archive::OpenOptions& options = {});
  // Validates an archive image as a database (used by Open and by the builder).
  static Result<Database> FromArchive(archive::Archive archive);

  const std::string& path() const { return archive_.path(); }
  const archive::Archive& archive() const { return archive_; }
  const BuildInfo& build() const { return build_; }
  double frame_rate_hz() const { return build_.frame_rate_hz; }
  int contour_length() const { return build_.contour_length; }

  size_t take_count() const { return takes_.size(); }
  const TakeInfo& take(size_t i) const { return takes_[i]; }
  const std::vector<TakeInfo>& takes() const { return takes_; }
  size_t frame_count() const { return frame_valid_.size(); }
  size_t phrase_count() const { return phrase_take_.size(); }
  size_t segment_count() const { return segment_flags_.size(); }

  PhraseRecord phrase(size_t i) const;
  SegmentRecord segment(size_t i) const;
  // Stage-1 features of a phrase: as measured, and normalised with build().normalizer.
  prosody::PhraseFeatures phrase_features(size_t i) const;
  prosody::PhraseFeatures normalized_phrase_features(size_t i) const;
  // Stage-2 contour of a segment: contour_length() points (see prosody::SegmentFeatures).
  std::span<const float> contour(size_t segment) const;
  Boundary start_boundary(size_t segment) const;
  Boundary end_boundary(size_t segment) const;
  // The nod, shake or tilt the builder found in a usable segment's recorded motion (its peak
  // in frames from the segment's begin); kind kNone for the others and in files before
  // format 4 (has_gestures() false).
  Gesture gesture(size_t segment) const;
  bool has_gestures() const { return !segment_gesture_.empty(); }

  // Frames of a take's timeline: 0 <= frame < take(t).frame_count.
  Pose pose(size_t take, int64_t frame) const;
  bool has_motion(size_t take, int64_t frame) const;
  double f0_hz(size_t take, int64_t frame) const;  // Cleaned F0; 0 when unvoiced.
  double intensity_db(size_t take, int64_t frame) const;
  double time_s(size_t take, int64_t frame) const;  // Frame centre on the take's audio.
  // Take index by id; -1 when absent.
  int64_t FindTake(std::string_view id) const;

  // Writes the database file atomically (the archive image, byte for byte).
  Status Save(const std::string& path) const;

 private:
  explicit Database(archive::Archive archive) : archive_(std::move(archive)) {}
  // Validates the archive and keeps views into it, in the steps below, in order.
  struct Sections;
  Status Load();
  Status ReadSections(Sections& sections) const;  // Every section, typed.
  Status LoadBuild(const Sections& sections);     // Build parameters and normaliser.
  Status LoadTakes(const Sections& sections);     // The takes and the array lengths.
  Status CheckTakeFrames(const Sections& sections);
  Status CheckPhrases() const;
  Status CheckSegments() const;
  size_t frame_index(size_t take, int64_t frame) const {
    return static_cast<size_t>(takes_[take].frame_begin + frame);
  }

  archive::Archive archive_;
  BuildInfo build_;
  std::vector<TakeInfo> takes_;
  // Views into the archive (see docs/formats/database.md for the sections).
  std::span<const float> frame_rotation_;     // 4 per frame: w, x, y, z.
  std::span<const float> frame_translation_;  // 3 per frame: x, y, z (m).
  std::span<const uint8_t> frame_valid_;
  std::span<const float> frame_f0_;
  std::span<const float> frame_intensity_;
  std::span<const int64_t> phrase_take_;
  std::span<const int64_t> phrase_range_;  // 4 per phrase: first segment, count, begin, end.
  std::span<const double> phrase_features_;
  std::span<const int64_t> segment_range_;  // 5 per segment: take, phrase, begin, voiced, end.
  std::span<const uint8_t> segment_flags_;
  std::span<const float> segment_contour_;
  std::span<const float> segment_boundary_;       // 26 per segment: start then end boundary.
  std::span<const uint8_t> segment_gesture_;      // GestureKind; empty before format 4.
  std::span<const float> segment_gesture_shape_;  // 2 per segment: peak, amplitude.
};

// The styles of a take: its speaker, then its style tags (each once).
std::vector<std::string> StylesOf(const TakeInfo& take);
// Whether `tag` is one of StylesOf(take).
bool HasStyle(const TakeInfo& take, std::string_view tag);
// Every style of the database's takes, sorted, each once.
std::vector<std::string> DatabaseStyles(const Database& db);

// Field count of a Boundary in the segment_boundary section: rotation (4), translation (3),
// angular velocity (3), linear velocity (3).
inline constexpr size_t kBoundaryFloats = 13;

// Where `headmotion synth` finds the built-in database, first match wins:
//   1. the environment variable HEADMOTION_DB, when set and not empty;
//   2. default.hmdb beside the running executable (the build tree);
//   3. <executable folder>/../share/headmotion/default.hmdb (an installed tree).
// Fails with a message that lists the places tried and how to build or select a database.
Result<std::string> FindDefaultDatabase();

// The same for a program whose headmotion code is not in the executable (a shared library
// loaded by an engine, a Python extension module): after HEADMOTION_DB, the two places above
// are tried beside each of `binaries` in order (default.hmdb in its folder, then
// ../share/headmotion/default.hmdb from it), then beside the running executable.
Result<std::string> FindDefaultDatabase(const std::vector<std::string>& binaries);

}  // namespace headmotion::database
