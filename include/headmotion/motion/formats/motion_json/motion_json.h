// headmotion motion: the motion JSON file, a versioned JSON form of a HeadTrack for tools and
// scripts (docs/formats/motion-json.md has the shape).
//
//   Result<std::string> text = FormatMotionJson(track, ExportOptions{});
//   Result<HeadTrack> again = ReadMotionJson("take.json");
//
// The file names its format ("format": "headmotion-motion") and version ("version": 1);
// readers refuse other formats and newer versions with a message naming them. Quaternions
// (w, x, y, z, canonical head frame of head_track.h) are the authority; the Euler angles are
// for people and are used only when the quaternions are absent.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "headmotion/core/result.h"
#include "headmotion/motion/export_options.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion {

inline constexpr const char* kMotionJsonFormat = "headmotion-motion";
inline constexpr int kMotionJsonVersion = 1;

// The JSON text (one frame per line). Uses options.translation, joint_name, parent_name,
// animation_name and rotation_order. Fails on a track that does not Validate.
Result<std::string> FormatMotionJson(const HeadTrack& track, const ExportOptions& options = {});

struct MotionJsonReadOptions {
  // Replaces the file's "fps" (frames per second).
  std::optional<double> fps;
};

// Errors name the field ("field quaternions_wxyz[3][0]") or, for JSON syntax, the line and
// column.
Result<HeadTrack> ParseMotionJson(std::string_view text, const std::string& file_name = "",
                                  const MotionJsonReadOptions& options = {});
Result<HeadTrack> ReadMotionJson(const std::string& path,
                                 const MotionJsonReadOptions& options = {});

}  // namespace headmotion::motion
