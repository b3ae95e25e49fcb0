// headmotion corpus: the manifest that pairs speech recordings with captured head motion.
//
// A corpus is a folder with a `manifest.json` (format "headmotion-corpus", version 1) listing
// takes: audio file, motion file and its format, per-format import options, the audio offset,
// speaker, capture method, licence and source. Paths are relative to the manifest's folder.
// Reading validates the whole file and reports the first problem by field path, e.g.
// "corpus/manifest.json: takes[3].motion_format: unknown motion format 'bvh2'":
//
//   Result<Manifest> manifest = ReadManifest("corpus/manifest.json");
//   for (const Take* take : manifest->PrimaryTakes()) {          // duplicates left out
//     Result<motion::HeadTrack> track = ImportTakeMotion(*manifest, *take);
//     ...                                                         // + take->audio_path
//   }
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/motion/import.h"

namespace headmotion::corpus {

inline constexpr const char* kManifestFormat = "headmotion-corpus";
inline constexpr int kManifestVersion = 1;

// One take. Required in the file: id, speaker, audio, motion, motion_format; the rest is
// optional.
struct Take {
  size_t index = 0;     // Position in `takes`, for messages ("takes[3]").
  std::string id;       // Unique within the manifest.
  std::string speaker;  // Takes of one speaker share it.
  // Style tags ("style": a string or an array of strings): a delivery, an emotion, a manner
  // (ZEGGS's style names, "calm", ...). Each is non-empty, unique within the take, of letters,
  // digits, '-', '_', '.' and ':' (no ',' or space: synth --style lists them with commas).
  // The speaker is a style of every take too (database::StylesOf); it need not be repeated.
  std::vector<std::string> style;
  std::string capture;             // Free text: how the motion was captured.
  std::string audio;               // As written in the manifest (relative to its folder).
  std::string motion;              // As written.
  std::string audio_path;          // Resolved against the manifest's folder.
  std::string motion_path;         // Resolved against the manifest's folder.
  std::string motion_format_name;  // "bvh", "smplx-npz", ...
  motion::MotionFormat motion_format = motion::MotionFormat::kAuto;
  // From "options": fps, reference, head, frame_time (s), variable, angle_columns [b, b + 3],
  // translation_columns [b, b + 3], markers [names], min_confidence. `format` is set to
  // motion_format.
  motion::ImportOptions options;
  // Time of motion frame 0 on the audio timeline, seconds: positive when the motion starts
  // after the audio does. Added to the imported track's start_time_s.
  double audio_offset_s = 0.0;
  std::string duplicate_of;  // Id of the take this one re-encodes (never use both).
  std::string license;
  std::string source;
  std::optional<int64_t> frames;  // Expected motion frame count, checked on import.
  std::optional<double> audio_s;  // Audio duration in seconds, informative.

  std::string FieldPath(std::string_view field = {}) const;  // "takes[3].motion_format"
};

struct Manifest {
  std::string path;    // The manifest file.
  std::string folder;  // Its folder: the base of every relative path.
  int version = kManifestVersion;
  std::string name;         // Optional.
  std::string description;  // Optional.
  std::vector<Take> takes;

  const Take* Find(std::string_view id) const;
  // The takes that are not marked duplicate_of another.
  std::vector<const Take*> PrimaryTakes() const;
};

// Parses and validates manifest text; `path` names it in errors and gives the base folder.
Result<Manifest> ParseManifest(std::string_view json_text, const std::string& path);
Result<Manifest> ReadManifest(const std::string& path);

// A manifest for every video in a folder (`headmotion db build --videos DIR`): files whose
// content or extension says video (motion::LooksLikeVideo), in name order, each a take with
// id = the file's stem, speaker = the folder's name, motion = the video (format "video") and
// audio = a file beside it with the same stem and an audio extension (.wav, .flac, .ogg, .mp3,
// .opus) if there is one, else the video itself (its sound track, extracted by ffmpeg).
// Fails when the folder cannot be read or holds no video.
Result<Manifest> ManifestFromVideoFolder(const std::string& folder);

// Fails on the first take whose audio or motion file does not exist.
Status CheckTakeFiles(const Manifest& manifest);

// Imports the take's motion with the matching importer and its options, applies
// audio_offset_s to start_time_s, checks `frames` when given, and validates the track.
Result<motion::HeadTrack> ImportTakeMotion(const Manifest& manifest, const Take& take);

}  // namespace headmotion::corpus
