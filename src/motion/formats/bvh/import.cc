// ImportBvh / InspectBvh: the BVH entries of the importer table in import.h.
#include "headmotion/motion/import.h"

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/bvh/bvh.h"
#include "motion/formats/bvh/internal.h"

namespace headmotion::motion {
namespace {

Result<BvhHeadOptions> HeadOptionsFrom(const ImportOptions& options) {
  BvhHeadOptions head;
  head.head = options.head;
  head.reference = options.reference;
  if (!options.markers.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "head markers apply to C3D captures; a BVH file takes a head joint");
  }
  if (options.frame_time_s) {
    head.frame_time_s = options.frame_time_s;
  } else if (options.fps) {
    head.frame_time_s = 1.0 / *options.fps;
  }
  return head;
}

}  // namespace

Result<HeadTrack> ImportBvh(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<BvhHeadOptions> head = HeadOptionsFrom(options);
  if (!head) return head.error();
  Result<BvhFile> bvh = ReadBvh(path);
  if (!bvh) return bvh.error();
  Result<HeadTrack> track = BvhToHeadTrack(*bvh, *head);
  if (!track) return track.error().InFile(path);
  return track;
}

Result<InspectReport> InspectBvh(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<BvhHeadOptions> head = HeadOptionsFrom(options);
  if (!head) return head.error();
  Result<BvhFile> bvh = ReadBvh(path);
  if (!bvh) return bvh.error();
  InspectReport report;
  report.format = "bvh";
  report.frames = bvh->frames();
  double frame_time = head->frame_time_s ? *head->frame_time_s : bvh->frame_time_s;
  report.fps = frame_time > 0.0 ? 1.0 / frame_time : 0.0;
  for (const BvhJoint& j : bvh->joints) {
    if (j.end_site) continue;
    report.items.push_back(j.name);
    if (ToLower(j.name).find("head") != std::string::npos) report.head_items.push_back(j.name);
  }
  if (bvh->frame_count_mismatch()) {
    report.notes.push_back(head->frame_time_s
                               ? internal::DescribeBvhFrameCountMismatch(*bvh, false) +
                                     "; using the frame time given, " +
                                     FormatDouble(frame_time, 7) + " s"
                               : internal::DescribeBvhFrameCountMismatch(*bvh, true));
  }
  for (const std::string& note : bvh->notes) {
    // The mismatch has its fuller explanation above.
    if (!bvh->frame_count_mismatch() || note.rfind("header says Frames:", 0) != 0) {
      report.notes.push_back(note);
    }
  }
  Result<BvhHeadSetup> setup = ResolveBvhHead(*bvh, *head);
  if (!setup) {
    report.notes.push_back("head joint not resolved: " + setup.error().message);
    return report;
  }
  report.notes.push_back("head joint " + bvh->joints[setup->head].name +
                         ", orientation relative to " +
                         (setup->reference >= 0 ? "joint " + bvh->joints[setup->reference].name
                                                : std::string("the world")));
  report.notes.push_back("facing: " + setup->facing);
  report.notes.push_back("units: " + setup->units);
  for (const std::string& w : setup->warnings) report.notes.push_back(w);
  return report;
}

}  // namespace headmotion::motion
