#include "embed.h"

#include <dlfcn.h>

#include <cmath>
#include <filesystem>

#include "headmotion/audio/decode.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/file_safety.h"
#include "headmotion/core/text.h"
#include "headmotion/corpus/manifest.h"
#include "headmotion/database/build.h"
#include "headmotion/database/summary.h"
#include "headmotion/motion/rotation.h"
#include "headmotion/pitch/pitch_io.h"
#include "headmotion/synthesis/cues.h"
#include "headmotion/synthesis/osc_cues.h"
#include "headmotion/synthesis/synthesize.h"

namespace headmotion::bindings {
namespace {

DatabasePtr Load(database::Database db, std::string file) {
  auto loaded =
      std::make_shared<LoadedDatabase>(LoadedDatabase{.db = std::move(db),
                                                      .index = synthesis::PhraseIndex{},
                                                      .coupling = synthesis::CouplingModel{},
                                                      .file = std::move(file)});
  loaded->index = synthesis::PhraseIndex::Build(loaded->db);
  loaded->coupling = synthesis::CouplingModel::Fit(loaded->db);
  return loaded;
}

// An object inside the binary this code was linked into: the C library or the extension module.
const char kAnchor = 0;

// The file that binary was loaded from.
std::string ThisBinary() {
  Dl_info info{};
  if (dladdr(&kAnchor, &info) == 0 || info.dli_fname == nullptr) return "";
  return info.dli_fname;
}

std::string TakeIds(const corpus::Manifest& manifest) {
  std::string ids;
  for (const corpus::Take& t : manifest.takes) ids += (ids.empty() ? "" : ", ") + t.id;
  return ids;
}

}  // namespace

Result<DatabasePtr> OpenDatabase(const std::string& path) {
  Result<database::Database> db = database::Database::Open(path);
  if (!db) return db.error();
  return Load(std::move(*db), path);
}

Result<std::string> DefaultDatabasePath() {
  const std::string binary = ThisBinary();
  if (binary.empty()) return database::FindDefaultDatabase();
  return database::FindDefaultDatabase({binary});
}

Result<DatabasePtr> OpenDefaultDatabase() {
  Result<std::string> path = DefaultDatabasePath();
  if (!path) return path.error();
  return OpenDatabase(*path);
}

Result<DatabasePtr> BuildDatabase(const BuildRequest& request, std::vector<std::string>* notes) {
  Result<corpus::Manifest> manifest = corpus::ReadManifest(request.manifest);
  if (!manifest) return manifest.error();
  if (request.jobs < 0) {
    return MakeError(ErrorCode::kInvalidArgument, "jobs must be 0 (one per core) or more");
  }
  database::BuildParams params;
  params.mirror = request.mirror;
  database::BuildOptions options;
  options.jobs = request.jobs;
  options.exclude = request.exclude;
  options.output = request.output;
  if (!request.output.empty()) {
    // As `db build` checks them: no input is overwritten, the output is writable.
    std::vector<FileUse> files = {{request.manifest, "the manifest", false}};
    for (const corpus::Take& t : manifest->takes) {
      files.push_back({t.audio_path, "the audio of take " + t.id, false});
      files.push_back({t.motion_path, "the motion of take " + t.id, false});
    }
    files.push_back({request.output, "the database output", true});
    HM_RETURN_IF_ERROR(CheckDistinctFiles(files));
    HM_RETURN_IF_ERROR(CheckWritable(request.output));
  }
  Result<database::BuildResult> built = database::BuildDatabase(*manifest, params, options);
  if (!built) return built.error();
  if (notes != nullptr) *notes = std::move(built->notes);
  return Load(std::move(built->database), request.output);
}

std::string DatabaseInfoJson(const LoadedDatabase& db) {
  return database::SummaryToJson(db.db, database::Summarize(db.db));
}

Result<synthesis::SynthesisParams> MakeSynthesisParams(const SynthesisSettings& settings) {
  synthesis::SynthesisParams params;
  params.output = settings.output;
  HM_RETURN_IF_ERROR(params.Validate());
  for (const auto& [name, value] : settings.tunables) {
    HM_RETURN_IF_ERROR(synthesis::SetSynthesisParam(params, name, value));
  }
  return params;
}

void YawPitchRollDegrees(const Eigen::Quaterniond& rotation, double out[3]) {
  motion::YawPitchRoll a{NAN, NAN, NAN};
  if (rotation.coeffs().allFinite() && rotation.norm() > 0.0) a = motion::ToYawPitchRoll(rotation);
  out[0] = a.yaw * motion::kDegreesPerRadian;
  out[1] = a.pitch * motion::kDegreesPerRadian;
  out[2] = a.roll * motion::kDegreesPerRadian;
}

PoseArrays ToPoseArrays(const motion::HeadTrack& track) {
  PoseArrays a;
  const auto n = static_cast<size_t>(track.size());
  a.times_s.reserve(n);
  a.quaternions_wxyz.reserve(4 * n);
  a.euler_deg.reserve(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond& q = track.rotations[i];
    a.times_s.push_back(track.time_s(static_cast<int64_t>(i)));
    for (double v : {q.w(), q.x(), q.y(), q.z()}) a.quaternions_wxyz.push_back(v);
    double angles[3];
    YawPitchRollDegrees(q, angles);
    a.euler_deg.insert(a.euler_deg.end(), angles, angles + 3);
  }
  if (track.has_translation()) {
    a.translation_m.reserve(3 * n);
    for (const Eigen::Vector3d& t : track.translations_m) {
      for (int k = 0; k < 3; ++k) a.translation_m.push_back(t[k]);
    }
  }
  a.valid = track.valid;
  return a;
}

Result<motion::HeadTrack> TrackFromArrays(size_t frames, double fps, double start_time_s,
                                          const double* quaternions_wxyz,
                                          const double* translation_m, const uint8_t* valid) {
  if (frames == 0)
    return MakeError(ErrorCode::kInvalidArgument, "a motion needs at least one frame");
  if (quaternions_wxyz == nullptr) {
    return MakeError(ErrorCode::kInvalidArgument, "no quaternions given");
  }
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "fps must be a positive number of frames per second, not " + FormatDouble(fps, 6));
  }
  if (!std::isfinite(start_time_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "start_time_s must be a finite time");
  }
  motion::HeadTrack track;
  track.fps = fps;
  track.start_time_s = start_time_s;
  track.rotations.reserve(frames);
  for (size_t i = 0; i < frames; ++i) {
    const double* q = quaternions_wxyz + 4 * i;
    track.rotations.emplace_back(q[0], q[1], q[2], q[3]);
  }
  if (translation_m != nullptr) {
    track.translations_m.reserve(frames);
    for (size_t i = 0; i < frames; ++i) {
      const double* t = translation_m + 3 * i;
      track.translations_m.emplace_back(t[0], t[1], t[2]);
    }
  }
  if (valid != nullptr) {
    track.valid.assign(valid, valid + frames);
    for (uint8_t& v : track.valid) v = v != 0 ? 1 : 0;
  }
  HM_RETURN_IF_ERROR(motion::Validate(track));
  return track;
}

Motion MakeMotion(motion::HeadTrack track, std::vector<std::string> warnings,
                  std::string explanation_json) {
  Motion m;
  m.arrays = ToPoseArrays(track);
  m.track = std::move(track);
  m.warnings = std::move(warnings);
  m.explanation_json = std::move(explanation_json);
  return m;
}

namespace {

Motion FromSynthesis(synthesis::SynthesisResult result) {
  synthesis::AddNeckOffset(result.motion, motion::ExportOptions{});
  std::vector<std::string> warnings = result.explanation.warnings;
  std::string explanation = synthesis::ExplanationToJson(result.explanation);
  return MakeMotion(std::move(result.motion), std::move(warnings), std::move(explanation));
}

}  // namespace

Result<Motion> SynthesizeFile(const LoadedDatabase& db, const std::string& audio_path,
                              const synthesis::SynthesisParams& params) {
  synthesis::SynthesisOptions options;
  options.index = &db.index;
  options.coupling = &db.coupling;
  Result<synthesis::SynthesisResult> r =
      synthesis::SynthesizeFile(audio_path, db.db, params, options);
  if (!r) return r.error();
  return FromSynthesis(std::move(*r));
}

Result<Motion> SynthesizeSamples(const LoadedDatabase& db, std::span<const float> interleaved,
                                 int channels, double sample_rate,
                                 const synthesis::SynthesisParams& params) {
  HM_RETURN_IF_ERROR(params.Validate());
  Result<audio::Signal> signal = audio::SignalFromSamples(interleaved, channels, sample_rate);
  if (!signal) return signal.error();
  synthesis::SynthesisOptions options;
  options.index = &db.index;
  options.coupling = &db.coupling;
  Result<synthesis::SynthesisResult> r =
      synthesis::SynthesizeSignal(*signal, db.db, params, options);
  if (!r) return r.error();
  return FromSynthesis(std::move(*r));
}

Result<pitch::PitchTrack> TrackPitchFile(const std::string& audio_path,
                                         const pitch::PitchParams& params) {
  HM_RETURN_IF_ERROR(params.Validate());
  Result<pitch::PitchTrack> track = pitch::TrackPitchFile(audio_path, params);
  if (!track) return track.error().InFile(audio_path);
  return track;
}

Result<pitch::PitchTrack> TrackPitchSamples(std::span<const float> interleaved, int channels,
                                            double sample_rate, const pitch::PitchParams& params) {
  HM_RETURN_IF_ERROR(params.Validate());
  Result<audio::Signal> signal = audio::SignalFromSamples(interleaved, channels, sample_rate);
  if (!signal) return signal.error();
  return pitch::TrackPitch(*signal, params);
}

Result<pitch::PitchFormat> PitchFormatFor(const std::string& path, const std::string& name) {
  if (!name.empty()) return pitch::ParsePitchFormat(ToLower(name));
  const std::string extension = ToLower(std::filesystem::path(path).extension().string());
  if (extension == ".csv") return pitch::PitchFormat::kCsv;
  if (extension == ".json") return pitch::PitchFormat::kJson;
  if (extension == ".pitchtier") return pitch::PitchFormat::kPitchTier;
  return MakeError(ErrorCode::kInvalidArgument, path, "",
                   "no pitch format for the extension '" + extension +
                       "' (supported: .csv, .json, .PitchTier), or name the format");
}

Result<Motion> ImportMotion(const std::string& path, const motion::ImportOptions& options,
                            const std::string& take) {
  if (!take.empty()) {
    Result<corpus::Manifest> manifest = corpus::ReadManifest(path);
    if (!manifest) return manifest.error();
    const corpus::Take* found = manifest->Find(take);
    if (found == nullptr) {
      return MakeError(ErrorCode::kNotFound, path, "",
                       "no take '" + take + "' (takes: " + TakeIds(*manifest) + ")");
    }
    Result<motion::HeadTrack> track = corpus::ImportTakeMotion(*manifest, *found);
    if (!track) return track.error();
    std::vector<std::string> notes = track->info.notes;
    return MakeMotion(std::move(*track), std::move(notes));
  }
  if (EndsWith(ToLower(path), ".json")) {
    if (Result<corpus::Manifest> manifest = corpus::ReadManifest(path)) {
      return MakeError(
          ErrorCode::kInvalidArgument, path, "",
          "is a corpus manifest: name the take to import (takes: " + TakeIds(*manifest) + ")");
    }
  }
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(path, options);
  if (!track) return track.error();
  std::vector<std::string> notes = track->info.notes;
  return MakeMotion(std::move(*track), std::move(notes));
}

Result<motion::OutputFormat> OutputFormatFor(const std::string& path, const std::string& name) {
  if (name.empty()) return motion::OutputFormatFromPath(path);
  const std::string lower = ToLower(name);
  for (motion::OutputFormat f :
       {motion::OutputFormat::kCsv, motion::OutputFormat::kBvh, motion::OutputFormat::kJson,
        motion::OutputFormat::kGltf, motion::OutputFormat::kGlb}) {
    if (lower == motion::OutputFormatName(f)) return f;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "unknown motion format '" + name + "' (expected csv, bvh, json, gltf or glb)");
}

Result<motion::ExportOptions> MakeExportOptions(const ExportSettings& settings) {
  motion::ExportOptions options = settings.options;
  options.neck_offset_m = motion::ExportOptions{}.neck_offset_m;
  Result<motion::RotationOrder> order = motion::ParseRotationOrder(settings.rotation_order);
  if (!order) return order.error();
  options.rotation_order = *order;
  HM_RETURN_IF_ERROR(motion::ValidateExportOptions(options));
  return options;
}

Result<std::unique_ptr<Stream>> Stream::Create(DatabasePtr db, double sample_rate,
                                               const synthesis::SynthesisParams& params,
                                               const synthesis::LiveParams& live, bool keep) {
  HM_ASSERT(db != nullptr);
  HM_RETURN_IF_ERROR(params.Validate());
  HM_RETURN_IF_ERROR(live.Validate());
  if (!(sample_rate > 0.0) || !std::isfinite(sample_rate)) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "the sample rate must be a positive number of Hz, not " + FormatDouble(sample_rate, 6));
  }
  Result<synthesis::StreamSynthesizer> synth =
      synthesis::StreamSynthesizer::Create(db->db, sample_rate, params, live);
  if (!synth) return synth.error();
  return std::unique_ptr<Stream>(new Stream(std::move(db), std::move(*synth), params, keep));
}

Status Stream::PushCue(std::string_view cue_json) {
  if (finished_) return MakeError(ErrorCode::kInvalidArgument, "the stream has finished");
  Result<synthesis::Cue> cue = synthesis::ParseCueLine(cue_json, 1, "cue");
  if (!cue) return cue.error();
  cue->where.clear();
  return synth_.PushCue(*cue);
}

Result<int> Stream::PushOscCues(std::string_view packet) {
  if (finished_) return MakeError(ErrorCode::kInvalidArgument, "the stream has finished");
  Result<std::vector<synthesis::Cue>> cues = synthesis::ParseOscCues(
      packet, static_cast<double>(samples_) / synth_.sample_rate(), "OSC packet");
  if (!cues) return cues.error();
  int pushed = 0;
  for (const synthesis::Cue& c : *cues) {
    HM_RETURN_IF_ERROR(synth_.PushCue(c));
    ++pushed;
  }
  return pushed;
}

Status Stream::Push(std::span<const float> interleaved, int channels) {
  if (finished_) return MakeError(ErrorCode::kInvalidArgument, "the stream has finished");
  if (channels < 1 || channels > 256) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "unsupported channel count " + std::to_string(channels) + " (1 to 256)");
  }
  if (interleaved.size() % static_cast<size_t>(channels) != 0) {
    return MakeError(ErrorCode::kInvalidArgument, std::to_string(interleaved.size()) +
                                                      " samples are not a whole number of " +
                                                      std::to_string(channels) + "-channel frames");
  }
  mono_.resize(interleaved.size() / static_cast<size_t>(channels));
  audio::MixToMono(interleaved, channels, mono_);
  for (size_t i = 0; i < mono_.size(); ++i) {
    if (!std::isfinite(mono_[i])) {
      const int64_t index = samples_ + static_cast<int64_t>(i);
      return MakeError(
          ErrorCode::kData,
          "sample " + std::to_string(index) + " (at " +
              FormatDouble(static_cast<double>(index) / synth_.sample_rate(), 6) +
              " s) is not a finite number (NaN or infinity); the chunk was not pushed");
    }
  }
  HM_RETURN_IF_ERROR(synth_.Push(mono_));
  samples_ += static_cast<int64_t>(mono_.size());
  return Status::Ok();
}

Status Stream::Finish() {
  if (finished_) return Status::Ok();
  if (samples_ == 0) {
    return MakeError(ErrorCode::kData, "the stream holds no audio: push samples before finishing");
  }
  HM_RETURN_IF_ERROR(synth_.Finish());
  finished_ = true;
  return Status::Ok();
}

void Stream::Pull(std::vector<synthesis::StreamPose>& out) {
  fresh_.clear();
  synth_.Pull(fresh_);
  if (params_.output.translation) {
    const double neck = motion::ExportOptions{}.neck_offset_m;
    for (synthesis::StreamPose& p : fresh_) p.translation_m.y() += neck;
  }
  if (keep_) kept_.insert(kept_.end(), fresh_.begin(), fresh_.end());
  out.insert(out.end(), fresh_.begin(), fresh_.end());
}

Result<Motion> Stream::Track() const {
  if (!keep_) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the stream keeps no track: create it with keep set to have one");
  }
  if (kept_.empty()) {
    return MakeError(ErrorCode::kData, "no pose has been pulled from the stream yet");
  }
  // As `headmotion live -o` makes it (PosesToTrack, then AddNeckOffset, which Pull applied).
  return MakeMotion(synthesis::PosesToTrack(kept_, params_.output.fps, params_.output.translation));
}

}  // namespace headmotion::bindings
