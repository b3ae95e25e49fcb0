#include "headmotion/database/database.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "database/sections.h"
#include "headmotion/core/atomic_file.h"

namespace headmotion::database {

using nlohmann::json;

namespace {

// `status` with its field named within `group` ("field floor_hz" -> "field pitch.floor_hz").
Status InGroup(const char* group, Status status) {
  if (status) return status;
  Error e = status.error();
  const std::string_view prefix = "field ";
  std::string_view field = e.location;
  if (field.substr(0, prefix.size()) == prefix) field.remove_prefix(prefix.size());
  e.location = "field " + std::string(group) + "." + std::string(field);
  return e;
}

}  // namespace

Status BuildParams::Validate() const {
  HM_RETURN_IF_ERROR(InGroup("pitch", pitch.Validate()));
  HM_RETURN_IF_ERROR(InGroup("segmentation", segmentation.Validate()));
  if (!(max_motion_gap_s >= 0.0) || !std::isfinite(max_motion_gap_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "", "field max_motion_gap_s",
                     "motion gap limit must be >= 0 s");
  }
  if (velocity_frames < 1 || velocity_frames > 120) {
    return MakeError(ErrorCode::kInvalidArgument, "", "field velocity_frames",
                     "velocity frames must lie in [1, 120]");
  }
  return Status::Ok();
}

namespace {

// Every failure of Load names the file and the section or record.
class Checker {
 public:
  explicit Checker(const std::string& path) : path_(path) {}
  Error Fail(const std::string& where, const std::string& what) const {
    return MakeError(ErrorCode::kCorrupt, path_, where, what);
  }

 private:
  std::string path_;
};

bool Finite(std::span<const float> v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

bool UnitQuaternion(const float* q) {
  double n = 0.0;
  for (int k = 0; k < 4; ++k) n += static_cast<double>(q[k]) * q[k];
  return std::isfinite(n) && std::abs(std::sqrt(n) - 1.0) < 1e-4;
}

Pose PoseAt(const float* rotation, const float* translation) {
  Pose p;
  p.rotation = Eigen::Quaternionf(rotation[0], rotation[1], rotation[2], rotation[3]);
  p.translation = Eigen::Vector3f(translation[0], translation[1], translation[2]);
  return p;
}

Boundary BoundaryAt(const float* f) {
  Boundary b;
  b.pose = PoseAt(f, f + 4);
  b.angular_velocity = Eigen::Vector3f(f[7], f[8], f[9]);
  b.linear_velocity = Eigen::Vector3f(f[10], f[11], f[12]);
  return b;
}

}  // namespace

Result<Database> Database::Open(const std::string& path, const archive::OpenOptions& options) {
  Result<archive::Archive> a = archive::Archive::Open(path, ArchiveFormatOf(), options);
  if (!a) return a.error();
  return FromArchive(std::move(*a));
}

Result<Database> Database::FromArchive(archive::Archive archive) {
  Database db(std::move(archive));
  HM_RETURN_IF_ERROR(db.Load());
  return db;
}

// Every section of the file, typed (views into the archive).
struct Database::Sections {
  std::string_view build, takes;
  std::span<const int64_t> take_ranges;
  std::span<const double> take_times;
  std::span<const float> take_neutral;
  std::span<const double> normalizer;
  std::span<const float> rotation, translation;
  std::span<const uint8_t> valid;
  std::span<const float> f0, intensity;
  std::span<const int64_t> phrase_take, phrase_range;
  std::span<const double> phrase_features;
  std::span<const int64_t> segment_range;
  std::span<const uint8_t> segment_flags;
  std::span<const float> segment_contour, segment_boundary;
  std::span<const uint8_t> segment_gesture;  // Format 4 on.
  std::span<const float> segment_gesture_shape;
};

namespace {

// Reads the section `name` of element type T into `out`, remembering the first failure.
template <typename T>
void GetSection(const archive::Archive& a, const char* name, std::span<const T>& out,
                Status& status) {
  if (!status) return;
  auto got = a.Get<T>(name);
  if (!got) {
    status = got.error();
    return;
  }
  out = *got;
}

}  // namespace

Status Database::Load() {
  Sections s;
  HM_RETURN_IF_ERROR(ReadSections(s));
  HM_RETURN_IF_ERROR(LoadBuild(s));
  HM_RETURN_IF_ERROR(LoadTakes(s));
  HM_RETURN_IF_ERROR(CheckTakeFrames(s));
  HM_RETURN_IF_ERROR(CheckPhrases());
  return CheckSegments();
}

// Sections and their types.
Status Database::ReadSections(Sections& s) const {
  const archive::Archive& a = archive_;
  Result<std::string_view> build_text = a.Text(kBuildSection);
  if (!build_text) return build_text.error();
  Result<std::string_view> takes_text = a.Text(kTakesSection);
  if (!takes_text) return takes_text.error();
  s.build = *build_text;
  s.takes = *takes_text;
  Status status = Status::Ok();
  GetSection(a, kTakeRanges, s.take_ranges, status);
  GetSection(a, kTakeTimes, s.take_times, status);
  GetSection(a, kTakeNeutral, s.take_neutral, status);
  GetSection(a, kNormalizer, s.normalizer, status);
  GetSection(a, kFrameRotation, s.rotation, status);
  GetSection(a, kFrameTranslation, s.translation, status);
  GetSection(a, kFrameValid, s.valid, status);
  GetSection(a, kFrameF0, s.f0, status);
  GetSection(a, kFrameIntensity, s.intensity, status);
  GetSection(a, kPhraseTake, s.phrase_take, status);
  GetSection(a, kPhraseRange, s.phrase_range, status);
  GetSection(a, kPhraseFeatures, s.phrase_features, status);
  GetSection(a, kSegmentRange, s.segment_range, status);
  GetSection(a, kSegmentFlags, s.segment_flags, status);
  GetSection(a, kSegmentContour, s.segment_contour, status);
  GetSection(a, kSegmentBoundary, s.segment_boundary, status);
  if (a.format_version() >= 4) {
    GetSection(a, kSegmentGesture, s.segment_gesture, status);
    GetSection(a, kSegmentGestureShape, s.segment_gesture_shape, status);
  }
  return status;
}

// Build parameters (every one range-checked, ParseBuildInfo) and the feature normaliser.
Status Database::LoadBuild(const Sections& s) {
  const Checker check(archive_.path());
  Result<BuildInfo> build = ParseBuildInfo(s.build, archive_.path(), archive_.format_version());
  if (!build) return build.error();
  build_ = std::move(*build);
  if (s.normalizer.size() != 2 * prosody::kPhraseFeatureCount) {
    return check.Fail(kNormalizer, "holds " + std::to_string(s.normalizer.size()) +
                                       " values, expected " +
                                       std::to_string(2 * prosody::kPhraseFeatureCount));
  }
  for (size_t k = 0; k < prosody::kPhraseFeatureCount; ++k) {
    build_.normalizer.mean[k] = s.normalizer[k];
    build_.normalizer.scale[k] = s.normalizer[prosody::kPhraseFeatureCount + k];
  }
  if (Status v = build_.normalizer.Validate(); !v) {
    return check.Fail(kNormalizer, v.error().message);
  }
  return Status::Ok();
}

// The take list and the array lengths it implies; keeps the views.
Status Database::LoadTakes(const Sections& s) {
  const Checker check(archive_.path());
  Result<std::vector<TakeInfo>> takes =
      ParseTakes(s.takes, archive_.path(), archive_.format_version());
  if (!takes) return takes.error();
  takes_ = std::move(*takes);
  const size_t take_count = takes_.size();
  if (take_count == 0) return check.Fail(kTakesSection, "the database has no takes");
  if (s.take_ranges.size() != kTakeRangeFields * take_count ||
      s.take_times.size() != kTakeTimeFields * take_count ||
      s.take_neutral.size() != 7 * take_count) {
    return check.Fail(kTakeRanges, "take arrays do not match the " + std::to_string(take_count) +
                                       " takes listed");
  }
  const size_t frames = s.valid.size();
  if (s.rotation.size() != 4 * frames || s.translation.size() != 3 * frames ||
      s.f0.size() != frames || s.intensity.size() != frames) {
    return check.Fail(kFrameRotation, "frame arrays differ in length");
  }
  const size_t phrases = s.phrase_take.size();
  if (s.phrase_range.size() != 4 * phrases ||
      s.phrase_features.size() != prosody::kPhraseFeatureCount * phrases) {
    return check.Fail(kPhraseRange, "phrase arrays differ in length");
  }
  const size_t segments = s.segment_flags.size();
  const auto contour_length = static_cast<size_t>(build_.contour_length);
  if (s.segment_range.size() != 5 * segments ||
      s.segment_contour.size() != contour_length * segments ||
      s.segment_boundary.size() != 2 * kBoundaryFloats * segments) {
    return check.Fail(kSegmentRange, "segment arrays differ in length");
  }
  if (archive_.format_version() >= 4 &&
      (s.segment_gesture.size() != segments || s.segment_gesture_shape.size() != 2 * segments)) {
    return check.Fail(kSegmentGesture, "gesture arrays do not match the segments");
  }
  frame_rotation_ = s.rotation;
  frame_translation_ = s.translation;
  frame_valid_ = s.valid;
  frame_f0_ = s.f0;
  frame_intensity_ = s.intensity;
  phrase_take_ = s.phrase_take;
  phrase_range_ = s.phrase_range;
  phrase_features_ = s.phrase_features;
  segment_range_ = s.segment_range;
  segment_flags_ = s.segment_flags;
  segment_contour_ = s.segment_contour;
  segment_boundary_ = s.segment_boundary;
  segment_gesture_ = s.segment_gesture;
  segment_gesture_shape_ = s.segment_gesture_shape;
  return Status::Ok();
}

// Per take: contiguous ranges, times, neutral pose, frames.
Status Database::CheckTakeFrames(const Sections& s) {
  const Checker check(archive_.path());
  const size_t frames = frame_valid_.size(), phrases = phrase_take_.size(),
               segments = segment_flags_.size();
  std::set<std::string, std::less<>> ids;
  int64_t frame_sum = 0, phrase_sum = 0, segment_sum = 0;
  for (size_t t = 0; t < takes_.size(); ++t) {
    TakeInfo& take = takes_[t];
    const std::string where = "take " + std::to_string(t) + " ('" + take.id + "')";
    if (!ids.insert(take.id).second) return check.Fail(where, "duplicate take id");
    const int64_t* r = s.take_ranges.data() + kTakeRangeFields * t;
    take.frame_begin = r[0];
    take.frame_count = r[1];
    take.first_phrase = r[2];
    take.phrase_count = r[3];
    take.first_segment = r[4];
    take.segment_count = r[5];
    take.motion_frames = r[6];
    if (take.frame_begin != frame_sum || take.frame_count < 1 ||
        take.frame_count > static_cast<int64_t>(frames) - frame_sum) {
      return check.Fail(where, "frame range out of order or out of bounds");
    }
    if (take.first_phrase != phrase_sum || take.phrase_count < 0 ||
        take.phrase_count > static_cast<int64_t>(phrases) - phrase_sum) {
      return check.Fail(where, "phrase range out of order or out of bounds");
    }
    if (take.first_segment != segment_sum || take.segment_count < 0 ||
        take.segment_count > static_cast<int64_t>(segments) - segment_sum) {
      return check.Fail(where, "segment range out of order or out of bounds");
    }
    frame_sum += take.frame_count;
    phrase_sum += take.phrase_count;
    segment_sum += take.segment_count;
    const double* times = s.take_times.data() + kTakeTimeFields * t;
    take.first_frame_time_s = times[0];
    take.audio_duration_s = times[1];
    take.frame_step_s = build_.params.pitch.time_step_s;
    if (!std::isfinite(times[0]) || !std::isfinite(times[1]) || times[1] < 0.0) {
      return check.Fail(where, "frame times are not finite");
    }
    const float* neutral = s.take_neutral.data() + 7 * t;
    if (!Finite({neutral, 7}) || !UnitQuaternion(neutral)) {
      return check.Fail(where, "neutral pose is not a finite unit rotation");
    }
    take.neutral = PoseAt(neutral, neutral + 4);
    int64_t with_motion = 0;
    for (int64_t i = take.frame_begin; i < take.frame_begin + take.frame_count; ++i) {
      const auto k = static_cast<size_t>(i);
      if (frame_valid_[k] > 1)
        return check.Fail(where, "frame " + std::to_string(i) + ": bad flag");
      if (!std::isfinite(frame_f0_[k]) || frame_f0_[k] < 0.0F ||
          !std::isfinite(frame_intensity_[k])) {
        return check.Fail(where, "frame " + std::to_string(i) + ": F0 or intensity not finite");
      }
      if (frame_valid_[k] == 0) continue;
      ++with_motion;
      if (!UnitQuaternion(&frame_rotation_[4 * k]) ||
          !Finite(frame_translation_.subspan(3 * k, 3))) {
        return check.Fail(where,
                          "frame " + std::to_string(i) + ": pose not a finite unit rotation");
      }
    }
    if (with_motion != take.motion_frames) {
      return check.Fail(where, "motion frame count differs from the frame flags");
    }
  }
  if (frame_sum != static_cast<int64_t>(frames) || phrase_sum != static_cast<int64_t>(phrases) ||
      segment_sum != static_cast<int64_t>(segments)) {
    return check.Fail(kTakeRanges, "takes do not cover every frame, phrase and segment");
  }
  return Status::Ok();
}

// Phrases: owned by their take, covering its segments in order.
Status Database::CheckPhrases() const {
  const Checker check(archive_.path());
  for (size_t t = 0; t < takes_.size(); ++t) {
    const TakeInfo& take = takes_[t];
    int64_t next_segment = take.first_segment;
    for (int64_t p = take.first_phrase; p < take.first_phrase + take.phrase_count; ++p) {
      const auto pk = static_cast<size_t>(p);
      const std::string where = "phrase " + std::to_string(p);
      const PhraseRecord rec = phrase(pk);
      if (rec.take != static_cast<int64_t>(t)) return check.Fail(where, "wrong take");
      if (rec.first_segment != next_segment || rec.segment_count < 1 ||
          rec.first_segment + rec.segment_count > take.first_segment + take.segment_count) {
        return check.Fail(where, "segments out of order or outside its take");
      }
      next_segment += rec.segment_count;
      const SegmentRecord first = segment(static_cast<size_t>(rec.first_segment));
      const SegmentRecord last =
          segment(static_cast<size_t>(rec.first_segment + rec.segment_count - 1));
      if (rec.begin != first.begin || rec.end != last.end) {
        return check.Fail(where, "frame range differs from its segments'");
      }
      for (size_t k = 0; k < prosody::kPhraseFeatureCount; ++k) {
        if (!std::isfinite(phrase_features_[prosody::kPhraseFeatureCount * pk + k])) {
          return check.Fail(where, "feature not finite");
        }
      }
    }
    if (next_segment != take.first_segment + take.segment_count) {
      return check.Fail("take " + std::to_string(t), "phrases do not cover its segments");
    }
  }
  return Status::Ok();
}

// Segments: inside their take, ordered, finite contour and boundaries.
Status Database::CheckSegments() const {
  const Checker check(archive_.path());
  for (size_t t = 0; t < takes_.size(); ++t) {
    const TakeInfo& take = takes_[t];
    int64_t previous_end = 0;
    for (int64_t p = take.first_phrase; p < take.first_phrase + take.phrase_count; ++p) {
      const PhraseRecord ph = phrase(static_cast<size_t>(p));
      for (int64_t s = ph.first_segment; s < ph.first_segment + ph.segment_count; ++s) {
        const auto sk = static_cast<size_t>(s);
        const std::string where = "segment " + std::to_string(s);
        const SegmentRecord seg = segment(sk);
        if (seg.take != static_cast<int64_t>(t) || seg.phrase != p) {
          return check.Fail(where, "wrong take or phrase");
        }
        if (seg.begin < previous_end || seg.begin >= seg.voiced_end || seg.voiced_end > seg.end ||
            seg.end > take.frame_count) {
          return check.Fail(where, "frame range out of order or outside its take");
        }
        previous_end = seg.end;
        if ((seg.flags & ~kMotionComplete) != 0) return check.Fail(where, "unknown flags");
        if (seg.usable()) {
          for (int64_t i = seg.begin; i < seg.end; ++i) {
            if (!has_motion(t, i)) return check.Fail(where, "marked complete over a motion gap");
          }
        }
        if (!Finite(contour(sk))) return check.Fail(where, "contour not finite");
        std::span<const float> b =
            segment_boundary_.subspan(2 * kBoundaryFloats * sk, 2 * kBoundaryFloats);
        if (!Finite(b) || !UnitQuaternion(b.data()) ||
            !UnitQuaternion(b.data() + kBoundaryFloats)) {
          return check.Fail(where, "boundary not finite");
        }
        if (has_gestures()) {
          const float peak = segment_gesture_shape_[2 * sk];
          const float amplitude = segment_gesture_shape_[2 * sk + 1];
          if (segment_gesture_[sk] >= kGestureKindCount || !std::isfinite(peak) ||
              !std::isfinite(amplitude) || amplitude < 0.0F || peak < 0.0F ||
              peak >= static_cast<float>(seg.length()) ||
              (segment_gesture_[sk] != 0 && !seg.usable())) {
            return check.Fail(where, "gesture label out of range");
          }
        }
      }
    }
  }
  return Status::Ok();
}

PhraseRecord Database::phrase(size_t i) const {
  const int64_t* r = phrase_range_.data() + 4 * i;
  return {phrase_take_[i], r[0], r[1], r[2], r[3]};
}

SegmentRecord Database::segment(size_t i) const {
  const int64_t* r = segment_range_.data() + 5 * i;
  return {r[0], r[1], r[2], r[3], r[4], segment_flags_[i]};
}

prosody::PhraseFeatures Database::phrase_features(size_t i) const {
  prosody::PhraseFeatures f;
  for (size_t k = 0; k < prosody::kPhraseFeatureCount; ++k) {
    f.values[k] = phrase_features_[prosody::kPhraseFeatureCount * i + k];
  }
  return f;
}

prosody::PhraseFeatures Database::normalized_phrase_features(size_t i) const {
  return build_.normalizer.Apply(phrase_features(i));
}

std::span<const float> Database::contour(size_t segment) const {
  const auto n = static_cast<size_t>(build_.contour_length);
  return segment_contour_.subspan(n * segment, n);
}

Gesture Database::gesture(size_t segment) const {
  Gesture g;
  if (!has_gestures()) return g;
  g.kind = static_cast<GestureKind>(segment_gesture_[segment]);
  if (g.kind == GestureKind::kNone) return g;
  g.peak = std::llround(segment_gesture_shape_[2 * segment]);
  g.amplitude_rad = segment_gesture_shape_[2 * segment + 1];
  return g;
}

Boundary Database::start_boundary(size_t segment) const {
  return BoundaryAt(segment_boundary_.data() + 2 * kBoundaryFloats * segment);
}

Boundary Database::end_boundary(size_t segment) const {
  return BoundaryAt(segment_boundary_.data() + 2 * kBoundaryFloats * segment + kBoundaryFloats);
}

Pose Database::pose(size_t take, int64_t frame) const {
  const size_t k = frame_index(take, frame);
  return PoseAt(&frame_rotation_[4 * k], &frame_translation_[3 * k]);
}

bool Database::has_motion(size_t take, int64_t frame) const {
  return frame_valid_[frame_index(take, frame)] != 0;
}

double Database::f0_hz(size_t take, int64_t frame) const {
  return frame_f0_[frame_index(take, frame)];
}

double Database::intensity_db(size_t take, int64_t frame) const {
  return frame_intensity_[frame_index(take, frame)];
}

double Database::time_s(size_t take, int64_t frame) const {
  return takes_[take].first_frame_time_s +
         static_cast<double>(frame) * build_.params.pitch.time_step_s;
}

int64_t Database::FindTake(std::string_view id) const {
  for (size_t t = 0; t < takes_.size(); ++t) {
    if (takes_[t].id == id) return static_cast<int64_t>(t);
  }
  return -1;
}

std::vector<std::string> StylesOf(const TakeInfo& take) {
  std::vector<std::string> out = {take.speaker};
  for (const std::string& tag : take.styles) {
    if (std::find(out.begin(), out.end(), tag) == out.end()) out.push_back(tag);
  }
  return out;
}

bool HasStyle(const TakeInfo& take, std::string_view tag) {
  return take.speaker == tag ||
         std::find(take.styles.begin(), take.styles.end(), tag) != take.styles.end();
}

std::vector<std::string> DatabaseStyles(const Database& db) {
  std::set<std::string> all;
  for (const TakeInfo& t : db.takes()) {
    for (std::string& tag : StylesOf(t)) all.insert(std::move(tag));
  }
  return {all.begin(), all.end()};
}

Status Database::Save(const std::string& path) const {
  std::span<const std::byte> image = archive_.image();
  return WriteFileAtomic(
      path, std::string_view(reinterpret_cast<const char*>(image.data()), image.size()),
      /*binary=*/true);
}

Result<std::string> FindDefaultDatabase() { return FindDefaultDatabase({}); }

Result<std::string> FindDefaultDatabase(const std::vector<std::string>& binaries) {
  if (const char* env = std::getenv("HEADMOTION_DB"); env != nullptr && *env != '\0') {
    if (std::filesystem::is_regular_file(env)) return std::string(env);
    return MakeError(ErrorCode::kNotFound, env, "",
                     "HEADMOTION_DB names a database that does not exist");
  }
  std::vector<std::filesystem::path> anchors(binaries.begin(), binaries.end());
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) anchors.push_back(exe);
  std::vector<std::string> tried;
  for (const std::filesystem::path& binary : anchors) {
    const std::filesystem::path dir = binary.parent_path();
    for (const std::filesystem::path& candidate :
         {dir / "default.hmdb", dir / ".." / "share" / "headmotion" / "default.hmdb"}) {
      const std::string name = candidate.lexically_normal().string();
      if (std::find(tried.begin(), tried.end(), name) != tried.end()) continue;
      if (std::filesystem::is_regular_file(candidate, ec)) return name;
      tried.push_back(name);
    }
  }
  std::string list;
  for (const std::string& t : tried) list += (list.empty() ? "" : ", ") + t;
  return MakeError(ErrorCode::kNotFound,
                   "no default database found (looked for " + list +
                       "); build one with 'headmotion db build MANIFEST -o DB' and pass --db DB "
                       "or set HEADMOTION_DB");
}

}  // namespace headmotion::database
