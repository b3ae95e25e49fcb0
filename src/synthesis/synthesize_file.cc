// The file entries of synthesis: whole or in parts, in memory or written as they come.
#include <memory>
#include <utility>

#include "headmotion/synthesis/synthesize.h"

namespace headmotion::synthesis {

namespace {

// Whether `audio_path` is synthesised in parts. A file that cannot be probed is not: the
// whole path then reports the error as the pitch tracker gives it.
bool InParts(const std::string& audio_path, const SynthesisOptions& options) {
  Result<audio::AudioInfo> info = audio::Probe(audio_path, options.file.decode);
  return info && info->duration_s() > options.file.whole_below_s;
}

// The parts joined into one track.
class GatheringSink : public TrackSink {
 public:
  Status Begin(int64_t frames, double fps) override {
    track_.fps = fps;
    track_.rotations.reserve(static_cast<size_t>(frames));
    return Status::Ok();
  }
  Status Append(const motion::HeadTrack& part) override {
    if (track_.rotations.empty()) {
      track_.start_time_s = part.start_time_s;
      track_.info = part.info;
    }
    track_.rotations.insert(track_.rotations.end(), part.rotations.begin(), part.rotations.end());
    track_.translations_m.insert(track_.translations_m.end(), part.translations_m.begin(),
                                 part.translations_m.end());
    return Status::Ok();
  }
  motion::HeadTrack Take() { return std::move(track_); }

 private:
  motion::HeadTrack track_;
};

// The parts, placed on the neck and written as they come.
class WriterSink : public TrackSink {
 public:
  WriterSink(const std::string& path, motion::OutputFormat format,
             const motion::ExportOptions& options, bool translation)
      : path_(path), format_(format), options_(options), translation_(translation) {}
  Status Begin(int64_t frames, double fps) override {
    Result<std::unique_ptr<motion::HeadTrackWriter>> w =
        motion::HeadTrackWriter::Open(path_, format_, options_, frames, fps, translation_);
    if (!w) return w.error();
    writer_ = std::move(*w);
    return Status::Ok();
  }
  Status Append(const motion::HeadTrack& part) override {
    motion::HeadTrack placed = part;
    AddNeckOffset(placed, options_);
    return writer_->Append(placed);
  }
  Status Commit() { return writer_ ? writer_->Commit() : Status::Ok(); }

 private:
  std::string path_;
  motion::OutputFormat format_;
  motion::ExportOptions options_;
  bool translation_;
  std::unique_ptr<motion::HeadTrackWriter> writer_;
};

// A file up to options.file.whole_below_s, in one piece.
Result<SynthesisResult> SynthesizeWhole(const std::string& audio_path, const database::Database& db,
                                        const SynthesisParams& params,
                                        const SynthesisOptions& options) {
  Result<InputAnalysis> input = AnalyzeInputFile(audio_path, db, options.file);
  if (!input) return input.error().InFile(audio_path);
  Result<SynthesisResult> r = Synthesize(*input, db, params, options);
  if (!r) return r.error().InFile(audio_path);
  return r;
}

}  // namespace

void AddNeckOffset(motion::HeadTrack& track, const motion::ExportOptions& options) {
  for (Eigen::Vector3d& t : track.translations_m) t.y() += options.neck_offset_m;
}

Result<SynthesisResult> SynthesizeFile(const std::string& audio_path, const database::Database& db,
                                       const SynthesisParams& params,
                                       const SynthesisOptions& options) {
  HM_RETURN_IF_ERROR(params.Validate());
  if (!InParts(audio_path, options)) return SynthesizeWhole(audio_path, db, params, options);
  GatheringSink sink;
  Result<Explanation> ex =
      SynthesizeFileInParts(audio_path, db, params, options.parts, sink, options);
  if (!ex) return ex.error();
  return SynthesisResult{.motion = sink.Take(), .explanation = std::move(*ex)};
}

Result<Explanation> SynthesizeToFile(const std::string& audio_path, const database::Database& db,
                                     const SynthesisParams& params, const std::string& output_path,
                                     const motion::ExportOptions& export_options,
                                     const SynthesisOptions& options) {
  HM_RETURN_IF_ERROR(params.Validate());
  Result<motion::OutputFormat> format = options.output_format
                                            ? Result<motion::OutputFormat>(*options.output_format)
                                            : motion::OutputFormatFromPath(output_path);
  if (!format) return format.error();
  HM_RETURN_IF_ERROR(motion::ValidateExportOptions(export_options));
  if (!InParts(audio_path, options)) {
    Result<SynthesisResult> r = SynthesizeWhole(audio_path, db, params, options);
    if (!r) return r.error();
    AddNeckOffset(r->motion, export_options);
    HM_RETURN_IF_ERROR(motion::WriteHeadTrack(r->motion, output_path, *format, export_options));
    return std::move(r->explanation);
  }
  WriterSink sink(output_path, *format, export_options, params.output.translation);
  Result<Explanation> ex =
      SynthesizeFileInParts(audio_path, db, params, options.parts, sink, options);
  if (!ex) return ex.error();
  HM_RETURN_IF_ERROR(sink.Commit());
  return ex;
}

}  // namespace headmotion::synthesis
