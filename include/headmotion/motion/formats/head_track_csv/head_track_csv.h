// headmotion motion: the head-track CSV, the project's plain-text exchange file for a
// HeadTrack (written by `headmotion import`, read back by later stages and by tools).
//
//   HM_RETURN_IF_ERROR(WriteHeadTrackCsv(track, "take.csv"));
//   Result<HeadTrack> again = ReadHeadTrackCsv("take.csv");
//
// Columns (one header row, then one row per frame):
//   time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg   always; canonical head frame (head_track.h)
//   tx_m,ty_m,tz_m                                   when the track has translation (metres)
//   residual_mm                                      when the track has fit residuals
//   valid                                            when the track has a validity mask (0/1)
// Numbers are written in the shortest form that reads back to the same double. Frames
// without a sample (valid = 0) may hold "nan". The quaternion is the authority; the angles
// are for people and plots (the reader uses them only when the quaternion columns are absent).
#pragma once

#include <optional>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion {

// Writes atomically; "-" writes to standard output. Fails on a track that does not Validate.
Status WriteHeadTrackCsv(const HeadTrack& track, const std::string& path);

// The CSV text WriteHeadTrackCsv writes.
Result<std::string> FormatHeadTrackCsv(const HeadTrack& track);

struct HeadTrackCsvReadOptions {
  // Frame rate (frames per second). Empty: derived from the time_s column, which must then
  // be evenly spaced and hold at least two frames.
  std::optional<double> fps;
};

// Reads columns by name (any order, extra columns ignored). Errors name the line and column.
Result<HeadTrack> ReadHeadTrackCsv(const std::string& path,
                                   const HeadTrackCsvReadOptions& options = {});
Result<HeadTrack> ParseHeadTrackCsv(std::string_view text, const std::string& file_name = "",
                                    const HeadTrackCsvReadOptions& options = {});

}  // namespace headmotion::motion
