#include "track_input.h"

#include "headmotion/motion/head_track_csv.h"
#include "headmotion/motion/import.h"

namespace headmotion::cli {

Result<motion::HeadTrack> ReadMotionFile(const std::string& path) {
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(path, {});
  // ImportHeadTrack reads capture formats and names an imported head-track CSV as such; that
  // file is what the drawing commands read most.
  if (!track && track.error().code == ErrorCode::kUnsupported &&
      track.error().message.find("head-track CSV") != std::string::npos) {
    track = motion::ReadHeadTrackCsv(path);
  }
  if (track && track->info.source_file.empty()) track->info.source_file = path;
  return track;
}

}  // namespace headmotion::cli
