#include "motion_writer.h"

#include "headmotion/motion/export.h"

namespace headmotion::cli {

Status CheckMotionOutput(const std::string& path) {
  Result<motion::OutputFormat> format = motion::OutputFormatFromPath(path);
  return format ? Status::Ok() : Status(format.error());
}

Status WriteMotion(const motion::HeadTrack& track, const std::string& path, bool translation) {
  motion::ExportOptions options;
  options.translation = translation;
  return motion::WriteHeadTrack(track, path, options);
}

}  // namespace headmotion::cli
