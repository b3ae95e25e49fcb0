// The database file's sections (docs/formats/database.md) and the text sections' JSON.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "headmotion/archive/archive.h"
#include "headmotion/core/result.h"
#include "headmotion/database/database.h"

namespace headmotion::database {

inline constexpr const char* kBuildSection = "build";               // text: JSON BuildInfo
inline constexpr const char* kTakesSection = "takes";               // text: JSON array of takes
inline constexpr const char* kTakeRanges = "take_ranges";           // i64 x kTakeRangeFields
inline constexpr const char* kTakeTimes = "take_times";             // f64 x kTakeTimeFields
inline constexpr const char* kTakeNeutral = "take_neutral";         // f32 x 7: w x y z tx ty tz
inline constexpr const char* kNormalizer = "normalizer";            // f64: means, then scales
inline constexpr const char* kFrameRotation = "frame_rotation";     // f32 x 4: w x y z
inline constexpr const char* kFrameTranslation = "frame_position";  // f32 x 3 (m)
inline constexpr const char* kFrameValid = "frame_valid";           // u8: 1 = motion sample
inline constexpr const char* kFrameF0 = "frame_f0";                 // f32: cleaned F0 (Hz)
inline constexpr const char* kFrameIntensity = "frame_intensity";   // f32 (dB)
inline constexpr const char* kPhraseTake = "phrase_take";           // i64
inline constexpr const char* kPhraseRange = "phrase_range";  // i64 x 4: first seg, count, b, e
inline constexpr const char* kPhraseFeatures = "phrase_features";  // f64 x kPhraseFeatureCount
inline constexpr const char* kSegmentRange = "segment_range";      // i64 x 5: take, phrase, b, v, e
inline constexpr const char* kSegmentFlags = "segment_flags";      // u8: SegmentFlag bits
inline constexpr const char* kSegmentContour = "segment_contour";  // f32 x contour_length
inline constexpr const char* kSegmentBoundary = "segment_boundary";  // f32 x 2 kBoundaryFloats
// From format 4 on: the gesture of each segment's recorded motion (gestures.h).
inline constexpr const char* kSegmentGesture = "segment_gesture";  // u8: GestureKind
// f32 x 2: peak frame from the segment's begin, amplitude (rad).
inline constexpr const char* kSegmentGestureShape = "gesture_shape";

// take_ranges: frame_begin, frame_count, first_phrase, phrase_count, first_segment,
// segment_count, motion_frames.
inline constexpr size_t kTakeRangeFields = 7;
// take_times: first_frame_time_s, audio_duration_s.
inline constexpr size_t kTakeTimeFields = 2;

archive::ArchiveFormat ArchiveFormatOf();

std::string BuildInfoToJson(const BuildInfo& info);
// Parses and validates the build section (the normaliser is stored separately) of a file of
// format `version`.
Result<BuildInfo> ParseBuildInfo(std::string_view text, const std::string& path, uint32_t version);

// The string fields and flags of every take (the numbers live in the take arrays).
std::string TakesToJson(const std::vector<TakeInfo>& takes);
// `version`: the file's format (style tags from version 3 on).
Result<std::vector<TakeInfo>> ParseTakes(std::string_view text, const std::string& path,
                                         uint32_t version);

}  // namespace headmotion::database
