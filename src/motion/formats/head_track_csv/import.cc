// ImportHeadTrackCsv / InspectHeadTrackCsv: the head-track CSV entries of the importer table
// in import.h.
#include "headmotion/motion/import.h"

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "motion/formats/finished_track.h"

namespace headmotion::motion {

Result<HeadTrack> ImportHeadTrackCsv(const std::string& path, const ImportOptions& options) {
  Result<std::optional<double>> fps =
      internal::FinishedTrackRate(options, path, "a head-track CSV", false);
  if (!fps) return fps.error();
  HeadTrackCsvReadOptions read;
  read.fps = *fps;
  return ReadHeadTrackCsv(path, read);
}

Result<InspectReport> InspectHeadTrackCsv(const std::string& path, const ImportOptions& options) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  InspectReport report;
  report.format = "head-track-csv";
  std::string_view header(*text);
  if (header.substr(0, 3) == "\xEF\xBB\xBF") header.remove_prefix(3);
  header = Trim(SplitLines(header).front());
  for (std::string_view column : Split(header, ',')) {
    report.items.emplace_back(Trim(column));
    if (report.items.back().size() == 2 && report.items.back()[0] == 'q') {
      report.head_items.push_back(report.items.back());
    }
  }
  internal::FillFromTrack(ImportHeadTrackCsv(path, options), &report);
  return report;
}

}  // namespace headmotion::motion
