// The MP4 files the render tests write, read back through the real ffmpeg tools.
#pragma once

#include <filesystem>
#include <map>
#include <string>

namespace headmotion::testing {

// True when `ffmpeg` runs; tests that encode or probe video skip otherwise.
bool HaveFfmpeg();

// ffprobe's stream and format fields of `file` as "stream.0.codec_type" -> "video",
// "stream.0.nb_frames" -> "90", "format.duration" -> "3.000000" and so on: per stream
// codec_type, codec_name, nb_frames, duration, width, height and pix_fmt (those that apply),
// and the container's duration. Empty when ffprobe cannot read the file, so that every
// expectation on a field fails.
std::map<std::string, std::string> Ffprobe(const std::filesystem::path& file);

}  // namespace headmotion::testing
