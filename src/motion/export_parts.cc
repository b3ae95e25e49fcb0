// HeadTrackWriter: a head track written part by part (export.h).
#include <cmath>
#include <optional>
#include <string>

#include "headmotion/core/atomic_file.h"
#include "headmotion/motion/export.h"
#include "headmotion/motion/formats/face_csv/face_csv.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/frame_rate.h"

namespace headmotion::motion {

struct HeadTrackWriter::State {
  std::string path;
  OutputFormat format = OutputFormat::kCsv;
  ExportOptions options;
  int64_t frames = 0;
  double fps = 0.0;
  bool translation = false;
  int64_t written = 0;
  bool streamed = false;  // CSV and BVH; the other formats gather into `gathered`.
  AtomicFile file;
  HeadTrack gathered;
  std::optional<RetargetSetup> rig;  // With options.target_rig.
};

HeadTrackWriter::HeadTrackWriter() : state_(std::make_unique<State>()) {}
HeadTrackWriter::~HeadTrackWriter() = default;

Result<std::unique_ptr<HeadTrackWriter>> HeadTrackWriter::Open(const std::string& path,
                                                               OutputFormat format,
                                                               const ExportOptions& options,
                                                               int64_t frames, double fps,
                                                               bool translation) {
  HM_RETURN_IF_ERROR(ValidateExportOptions(options));
  if (frames < 1) {
    return MakeError(ErrorCode::kInvalidArgument, path, "", "a track needs at least one frame");
  }
  HM_RETURN_IF_ERROR(CheckFrameRate(fps, ErrorCode::kInvalidArgument, path, "fps"));
  if (path == "-" && !IsTextFormat(format)) {
    return MakeError(ErrorCode::kInvalidArgument, path, "",
                     std::string("the binary .") + OutputFormatName(format) +
                         " format is not written to standard output; give a file name");
  }
  std::optional<RetargetSetup> rig;
  if (options.target_rig) {
    Result<RetargetSetup> setup = CheckRigOutput(options, format);
    if (!setup) return setup.error();
    rig = *setup;
  }
  std::unique_ptr<HeadTrackWriter> w(new HeadTrackWriter());
  State& s = *w->state_;
  s.path = path;
  s.format = format;
  s.options = options;
  s.frames = frames;
  s.fps = fps;
  s.translation = translation && options.translation;
  s.rig = rig;
  s.streamed = format == OutputFormat::kCsv || format == OutputFormat::kBvh ||
               format == OutputFormat::kLiveLinkCsv;
  // Opened now so that an unwritable path fails before any work.
  HM_RETURN_IF_ERROR(s.file.Open(path, /*binary=*/!IsTextFormat(format)));
  s.gathered.fps = fps;
  s.gathered.info.format = "headmotion";
  return w;
}

Status HeadTrackWriter::Append(const HeadTrack& part) {
  State& s = *state_;
  auto fail = [&](const std::string& why) {
    return MakeError(ErrorCode::kInvalidArgument, s.path, "", why);
  };
  if (std::abs(part.fps - s.fps) > 1e-9 * s.fps) return fail("a part's rate differs");
  if (s.written + part.size() > s.frames) return fail("more frames than declared");
  if (part.size() == 0) return Status::Ok();
  HeadTrack own;
  const HeadTrack* track = &part;
  if (!s.translation && part.has_translation()) {
    own = part;
    own.translations_m.clear();
    track = &own;
  } else if (s.translation && !part.has_translation()) {
    return fail("a part without the declared translation");
  }
  if (!s.streamed) {
    if (s.written == 0) {
      s.gathered.start_time_s = track->start_time_s;
      s.gathered.info = track->info;
    }
    s.gathered.rotations.insert(s.gathered.rotations.end(), track->rotations.begin(),
                                track->rotations.end());
    s.gathered.translations_m.insert(s.gathered.translations_m.end(), track->translations_m.begin(),
                                     track->translations_m.end());
    s.written += track->size();
    return Status::Ok();
  }
  std::string text;
  if (s.format == OutputFormat::kLiveLinkCsv) {
    Result<std::string> csv = FormatLiveLinkCsv(*track, /*header=*/s.written == 0);
    if (!csv) return csv.error().InFile(s.path);
    text = std::move(*csv);
  } else if (s.format == OutputFormat::kCsv) {
    Result<std::string> csv = FormatHeadTrackCsv(*track);
    if (!csv) return csv.error().InFile(s.path);
    text = std::move(*csv);
    if (s.written > 0) text.erase(0, text.find('\n') + 1);  // The header once.
  } else {
    // Euler angles are unwrapped within a part; a head never turns near 180 degrees, where
    // parts would differ from the whole.
    Result<BvhFile> bvh = s.rig ? RigMotionToBvh(*track, *s.options.target_rig, *s.rig, s.options)
                                : HeadTrackToBvh(*track, s.options);
    if (!bvh) return bvh.error().InFile(s.path);
    BvhWriteOptions write;
    write.decimals = s.options.bvh_decimals;
    if (s.written == 0) {
      Result<std::string> header = FormatBvhHeader(*bvh, s.frames, write);
      if (!header) return header.error().InFile(s.path);
      text = std::move(*header);
    }
    Result<std::string> rows = FormatBvhFrames(*bvh, write);
    if (!rows) return rows.error().InFile(s.path);
    text += *rows;
  }
  s.file.stream() << text;
  if (!s.file.stream()) {
    return MakeError(ErrorCode::kIo, s.path, "", "write failed (disk full?)");
  }
  s.written += track->size();
  return Status::Ok();
}

Status HeadTrackWriter::Commit() {
  State& s = *state_;
  if (s.written != s.frames) {
    return MakeError(
        ErrorCode::kInternal, s.path, "",
        std::to_string(s.written) + " frames written, " + std::to_string(s.frames) + " declared");
  }
  if (!s.streamed) {
    Result<std::string> bytes = FormatHeadTrack(s.gathered, s.format, s.options);
    if (!bytes) return bytes.error().InFile(s.path);
    s.file.stream() << *bytes;
  }
  return s.file.Commit();
}

}  // namespace headmotion::motion
