#include "track_input.h"

#include "headmotion/motion/import.h"

namespace headmotion::cli {

Result<motion::HeadTrack> ReadMotionFile(const std::string& path) {
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(path, {});
  if (track && track->info.source_file.empty()) track->info.source_file = path;
  return track;
}

}  // namespace headmotion::cli
