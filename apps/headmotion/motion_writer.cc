#include "motion_writer.h"

#include <algorithm>
#include <filesystem>

#include "headmotion/motion/head_track_csv.h"

namespace headmotion::cli {

namespace {
std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

Status CheckMotionOutput(const std::string& path) {
  if (Extension(path) == ".csv") return Status::Ok();
  return MakeError(ErrorCode::kInvalidArgument, path, "",
                   "unsupported output format '" + Extension(path) + "' (supported: .csv)");
}

Status WriteMotion(const motion::HeadTrack& track, const std::string& path, bool translation) {
  HM_RETURN_IF_ERROR(CheckMotionOutput(path));
  motion::HeadTrack t = track;
  if (!translation) t.translations_m.clear();
  return motion::WriteHeadTrackCsv(t, path);
}

}  // namespace headmotion::cli
