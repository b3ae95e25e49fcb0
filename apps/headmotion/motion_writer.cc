#include "motion_writer.h"

namespace headmotion::cli {

Status CheckMotionOutput(const std::string& path) {
  Result<motion::OutputFormat> format = motion::OutputFormatFromPath(path);
  return format ? Status::Ok() : Status(format.error());
}

Status WriteMotion(const motion::HeadTrack& track, const std::string& path,
                   const motion::ExportOptions& options) {
  return motion::WriteHeadTrack(track, path, options);
}

}  // namespace headmotion::cli
