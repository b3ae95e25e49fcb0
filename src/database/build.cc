#include "headmotion/database/build.h"

#include <cmath>
#include <filesystem>
#include <set>

#include "database/sections.h"
#include "headmotion/audio/decode.h"
#include "headmotion/core/parallel.h"
#include "headmotion/core/text.h"
#include "headmotion/prosody/features.h"

#ifndef HEADMOTION_VERSION
#define HEADMOTION_VERSION "unknown"
#endif

namespace headmotion::database {

namespace {

std::string Seconds(double s) { return FormatDouble(s, 3) + " s"; }

// Mean pose over the frames with a sample: quaternions sign-aligned to the first and
// normalised (adequate for the small spread of head orientations), translations averaged.
Pose NeutralPose(const motion::HeadTrack& track) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  std::optional<Eigen::Quaterniond> first;
  int64_t n = 0;
  for (int64_t i = 0; i < track.size(); ++i) {
    if (!track.is_valid(i)) continue;
    Eigen::Quaterniond q = track.rotations[static_cast<size_t>(i)];
    if (!first) first = q;
    if (q.dot(*first) < 0.0) q.coeffs() = -q.coeffs();
    sum += Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    if (track.has_translation()) translation += track.translations_m[static_cast<size_t>(i)];
    ++n;
  }
  Pose pose;
  if (n == 0 || sum.norm() == 0.0) return pose;
  sum.normalize();
  pose.rotation = Eigen::Quaternionf(static_cast<float>(sum[0]), static_cast<float>(sum[1]),
                                     static_cast<float>(sum[2]), static_cast<float>(sum[3]));
  pose.translation = (translation / static_cast<double>(n)).cast<float>();
  return pose;
}

// Angular velocity (rad/s) taking q0 to q1 in `dt` seconds: q1 = exp(w dt / 2) q0.
Eigen::Vector3d AngularVelocity(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1,
                                double dt) {
  Eigen::Quaterniond d = q1 * q0.conjugate();
  if (d.w() < 0.0) d.coeffs() = -d.coeffs();
  const Eigen::AngleAxisd aa(d.normalized());
  return aa.axis() * (aa.angle() / dt);
}

// Pose and velocity at frame `at` of the take, the velocity from the frames `from` -> `to`.
void PutBoundary(const motion::HeadTrack& m, int64_t at, int64_t from, int64_t to, double step_s,
                 std::vector<float>& out) {
  const auto k = static_cast<size_t>(at);
  const Eigen::Quaterniond& q = m.rotations[k];
  const Eigen::Vector3d t = m.has_translation() ? m.translations_m[k] : Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  if (to > from) {
    const double dt = static_cast<double>(to - from) * step_s;
    const auto a = static_cast<size_t>(from), b = static_cast<size_t>(to);
    w = AngularVelocity(m.rotations[a], m.rotations[b], dt);
    if (m.has_translation()) v = (m.translations_m[b] - m.translations_m[a]) / dt;
  }
  for (double x : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z(), w.x(), w.y(), w.z(), v.x(),
                   v.y(), v.z()}) {
    out.push_back(static_cast<float>(x));
  }
}

TakeInfo InfoOf(const corpus::Take& take) {
  TakeInfo info;
  info.id = take.id;
  info.source_id = take.id;
  info.speaker = take.speaker;
  info.styles = take.style;
  info.audio = take.audio_path;
  info.motion = take.motion_path;
  info.motion_format = take.motion_format_name;
  info.license = take.license;
  info.source = take.source;
  info.capture = take.capture;
  return info;
}

}  // namespace

Result<AnalyzedTake> AnalyzeRecording(const std::string& audio_path, const motion::HeadTrack& track,
                                      TakeInfo info, const BuildParams& params) {
  HM_RETURN_IF_ERROR(params.Validate());
  Result<prosody::SpeechAnalysis> speech = prosody::AnalyzeSpeechFile(audio_path, params.speech());
  if (!speech) return speech.error();
  HM_RETURN_IF_ERROR(motion::Validate(track));

  AnalyzedTake out{.info = std::move(info),
                   .pitch = std::move(speech->pitch),
                   .segmentation = std::move(speech->segmentation),
                   .motion = {},
                   .notes = {}};
  out.info.audio_duration_s = out.pitch.duration_s;
  out.info.first_frame_time_s = out.pitch.grid.first_time_s;
  out.info.frame_step_s = out.pitch.grid.step_s;
  out.info.has_translation = track.has_translation();

  motion::HeadTrack filled = track;
  if (filled.valid.empty()) filled.valid.assign(filled.rotations.size(), 1);
  const motion::GapReport gaps = motion::FillGaps(filled, params.max_motion_gap_s);
  int64_t long_gap_frames = 0;
  for (const motion::Gap& g : gaps.remaining) long_gap_frames += g.frame_count;
  if (long_gap_frames > 0) {
    out.notes.push_back(std::to_string(gaps.remaining.size()) + " motion gap(s) longer than " +
                        Seconds(params.max_motion_gap_s) + " (" +
                        Seconds(static_cast<double>(long_gap_frames) / filled.fps) + ") left out");
  }
  Result<motion::HeadTrack> sampled = motion::SampleTimeline(
      filled, out.pitch.grid.first_time_s, 1.0 / out.pitch.grid.step_s, out.pitch.grid.count);
  if (!sampled) return sampled.error().InFile(track.info.source_file);
  out.motion = std::move(*sampled);
  int64_t with_motion = 0;
  for (uint8_t v : out.motion.valid) with_motion += v;
  out.info.motion_frames = with_motion;
  if (with_motion == 0) {
    return MakeError(ErrorCode::kData, track.info.source_file, "",
                     "the motion does not overlap the audio " + audio_path +
                         " (check the take's audio_offset_s)");
  }
  const double covered =
      static_cast<double>(with_motion) / static_cast<double>(out.pitch.grid.count);
  if (covered < 0.99) {
    out.notes.push_back("motion covers " + FormatDouble(100.0 * covered, 3) + " % of the audio");
  }
  return out;
}

Result<AnalyzedTake> AnalyzeTake(const corpus::Manifest& manifest, const corpus::Take& take,
                                 const BuildParams& params) {
  if (take.motion_format == motion::MotionFormat::kVideo) {
    // The sound is checked before the (slow) face tracking: a silent video fails at once.
    Result<audio::AudioInfo> sound = audio::Probe(take.audio_path);
    if (!sound) return sound.error();
  }
  Result<motion::HeadTrack> track = corpus::ImportTakeMotion(manifest, take);
  if (!track) return track.error();
  Result<AnalyzedTake> analyzed = AnalyzeRecording(take.audio_path, *track, InfoOf(take), params);
  if (!analyzed) return analyzed.error();
  for (const std::string& note : track->info.notes) analyzed->notes.push_back(note);
  return analyzed;
}

namespace {

// Adds a section and releases the vector: large databases are not held twice.
template <typename T>
Status AddAndRelease(archive::ArchiveWriter& writer, const char* name, std::vector<T>& values) {
  Status s = writer.Add(name, std::span<const T>(values));
  std::vector<T>().swap(values);
  return s;
}

// The database-wide parts: the contour length and the phrase-feature normaliser over every
// take; fails on takes analysed with other parameters, duplicate ids, or no voiced speech.
Result<BuildInfo> DatabaseWide(const std::vector<const AnalyzedTake*>& inputs,
                               const BuildParams& params, const BuildSource& source) {
  std::vector<const prosody::Segmentation*> segmentations;
  std::vector<prosody::PhraseFeatures> all_features;
  std::set<std::string> ids;
  for (const AnalyzedTake* t : inputs) {
    if (std::abs(t->pitch.grid.step_s - params.pitch.time_step_s) > 1e-12 ||
        t->motion.size() != t->pitch.grid.count) {
      return MakeError(ErrorCode::kInvalidArgument, t->info.audio, "",
                       "take analysed with other parameters");
    }
    for (const std::string& id : {t->info.id, t->info.id + "~mirror"}) {
      if (!ids.insert(id).second) {
        return MakeError(ErrorCode::kInvalidArgument, "duplicate take id '" + id + "'");
      }
    }
    segmentations.push_back(&t->segmentation);
    for (const prosody::PhraseFeatures& f : prosody::AllPhraseFeatures(t->segmentation)) {
      all_features.push_back(f);
    }
  }
  if (all_features.empty()) {
    return MakeError(ErrorCode::kData, "no voiced speech in any take: the database would be empty");
  }
  BuildInfo build;
  build.params = params;
  build.frame_rate_hz = 1.0 / params.pitch.time_step_s;
  build.contour_length =
      std::max(1, static_cast<int>(std::lround(prosody::MeanVoicedFrames(segmentations))));
  Result<prosody::FeatureNormalizer> normalizer = prosody::FeatureNormalizer::Fit(all_features);
  if (!normalizer) return normalizer.error();
  build.normalizer = *normalizer;
  build.manifest = source.manifest;
  build.manifest_name = source.manifest_name;
  build.tool_version = HEADMOTION_VERSION;
  return build;
}

// The database's arrays, filled take by take (see sections.h for their layout).
struct Arrays {
  std::vector<TakeInfo> takes;
  std::vector<int64_t> take_ranges;
  std::vector<double> take_times;
  std::vector<float> take_neutral, rotation, translation, f0, intensity, contour, boundary;
  std::vector<uint8_t> valid, segment_flags, gesture;
  std::vector<float> gesture_shape;
  std::vector<int64_t> phrase_take, phrase_range, segment_range;
  std::vector<double> phrase_features;
  int64_t frame_sum = 0, phrase_sum = 0, segment_sum = 0;
};

// Appends the frames of take `a` with motion `m` (its own or mirrored).
void AddFrames(const AnalyzedTake& a, const motion::HeadTrack& m, Arrays& out) {
  const prosody::Segmentation& seg = a.segmentation;
  for (int64_t i = 0; i < a.pitch.grid.count; ++i) {
    const auto k = static_cast<size_t>(i);
    const bool has = m.valid[k] != 0;
    const Eigen::Quaterniond q = has ? m.rotations[k] : Eigen::Quaterniond::Identity();
    const Eigen::Vector3d t =
        has && m.has_translation() ? m.translations_m[k] : Eigen::Vector3d::Zero();
    for (double v : {q.w(), q.x(), q.y(), q.z()}) out.rotation.push_back(static_cast<float>(v));
    for (double v : {t.x(), t.y(), t.z()}) out.translation.push_back(static_cast<float>(v));
    out.valid.push_back(has ? 1 : 0);
    out.f0.push_back(static_cast<float>(seg.pitch().f0_hz(i)));
    out.intensity.push_back(static_cast<float>(a.pitch.frames[k].intensity_db));
  }
}

// Appends the gesture label of a segment: the clearest nod, shake or tilt of its recorded
// motion relative to the take's neutral pose (none for a segment with gaps).
void AddGesture(const motion::HeadTrack& m, const Pose& neutral, const prosody::Segment& sg,
                bool complete, double step_s, Arrays& out) {
  Gesture g;
  if (complete) {
    const Eigen::Quaterniond n = neutral.rotation.cast<double>().conjugate();
    std::vector<Eigen::Vector3d> phi;
    phi.reserve(static_cast<size_t>(sg.length()));
    for (int64_t i = sg.begin; i < sg.end; ++i) {
      Eigen::Quaterniond d = m.rotations[static_cast<size_t>(i)] * n;
      if (d.w() < 0.0) d.coeffs() = -d.coeffs();
      const Eigen::AngleAxisd aa(d.normalized());
      phi.push_back(aa.axis() * aa.angle());
    }
    g = LabelGesture(phi, step_s);
  }
  out.gesture.push_back(static_cast<uint8_t>(g.kind));
  out.gesture_shape.push_back(static_cast<float>(g.peak));
  out.gesture_shape.push_back(static_cast<float>(g.amplitude_rad));
}

// Appends the phrases and segments of take `a` (index `take_index`) with motion `m`.
void AddPhrases(const AnalyzedTake& a, const motion::HeadTrack& m, int64_t take_index,
                const Pose& neutral, const BuildInfo& build, Arrays& out) {
  const prosody::Segmentation& seg = a.segmentation;
  const std::vector<prosody::PhraseFeatures> features = prosody::AllPhraseFeatures(seg);
  for (size_t p = 0; p < seg.phrases().size(); ++p) {
    const prosody::Phrase& ph = seg.phrases()[p];
    out.phrase_take.push_back(take_index);
    for (int64_t v : {out.segment_sum + ph.first_segment, ph.segment_count, ph.begin, ph.end}) {
      out.phrase_range.push_back(v);
    }
    for (double v : features[p].values) out.phrase_features.push_back(v);
    for (int64_t s = ph.first_segment; s < ph.first_segment + ph.segment_count; ++s) {
      const prosody::Segment& sg = seg.segments()[static_cast<size_t>(s)];
      for (int64_t v : {take_index, out.phrase_sum + static_cast<int64_t>(p), sg.begin,
                        sg.voiced_end, sg.end}) {
        out.segment_range.push_back(v);
      }
      bool complete = true;
      for (int64_t i = sg.begin; i < sg.end && complete; ++i) {
        complete = m.valid[static_cast<size_t>(i)] != 0;
      }
      out.segment_flags.push_back(complete ? kMotionComplete : 0);
      AddGesture(m, neutral, sg, complete, a.pitch.grid.step_s, out);
      const prosody::SegmentFeatures sf =
          prosody::SegmentFeaturesOf(seg, static_cast<size_t>(s), build.contour_length);
      for (double v : sf.contour) out.contour.push_back(static_cast<float>(v));
      const int64_t w = std::min<int64_t>(build.params.velocity_frames, sg.length() - 1);
      PutBoundary(m, sg.begin, sg.begin, sg.begin + w, a.pitch.grid.step_s, out.boundary);
      PutBoundary(m, sg.end - 1, sg.end - 1 - w, sg.end - 1, a.pitch.grid.step_s, out.boundary);
    }
  }
}

// Appends take `a` with motion `m` (mirrored: the copy "<id>~mirror").
void AddTake(const AnalyzedTake& a, const motion::HeadTrack& m, bool mirrored,
             const BuildInfo& build, Arrays& out) {
  TakeInfo info = a.info;
  info.mirrored = mirrored;
  if (mirrored) info.id = a.info.id + "~mirror";
  const prosody::Segmentation& seg = a.segmentation;
  info.frame_begin = out.frame_sum;
  info.frame_count = a.pitch.grid.count;
  info.first_phrase = out.phrase_sum;
  info.phrase_count = static_cast<int64_t>(seg.phrases().size());
  info.first_segment = out.segment_sum;
  info.segment_count = static_cast<int64_t>(seg.segments().size());
  info.neutral = NeutralPose(m);
  const auto take_index = static_cast<int64_t>(out.takes.size());
  for (int64_t v : {info.frame_begin, info.frame_count, info.first_phrase, info.phrase_count,
                    info.first_segment, info.segment_count, info.motion_frames}) {
    out.take_ranges.push_back(v);
  }
  out.take_times.push_back(info.first_frame_time_s);
  out.take_times.push_back(info.audio_duration_s);
  for (float v : {info.neutral.rotation.w(), info.neutral.rotation.x(), info.neutral.rotation.y(),
                  info.neutral.rotation.z(), info.neutral.translation.x(),
                  info.neutral.translation.y(), info.neutral.translation.z()}) {
    out.take_neutral.push_back(v);
  }
  AddFrames(a, m, out);
  AddPhrases(a, m, take_index, info.neutral, build, out);
  out.frame_sum += info.frame_count;
  out.phrase_sum += info.phrase_count;
  out.segment_sum += info.segment_count;
  out.takes.push_back(std::move(info));
}

// The archive of the build section and the arrays (released as they are added).
Result<archive::ArchiveWriter> WriteSections(const BuildInfo& build, Arrays& a) {
  std::vector<double> normalizer_values(build.normalizer.mean.begin(), build.normalizer.mean.end());
  normalizer_values.insert(normalizer_values.end(), build.normalizer.scale.begin(),
                           build.normalizer.scale.end());
  archive::ArchiveWriter writer(kMagic, kFormatVersion);
  HM_RETURN_IF_ERROR(writer.AddText(kBuildSection, BuildInfoToJson(build)));
  HM_RETURN_IF_ERROR(writer.AddText(kTakesSection, TakesToJson(a.takes)));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kTakeRanges, a.take_ranges));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kTakeTimes, a.take_times));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kTakeNeutral, a.take_neutral));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kNormalizer, normalizer_values));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kFrameRotation, a.rotation));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kFrameTranslation, a.translation));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kFrameValid, a.valid));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kFrameF0, a.f0));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kFrameIntensity, a.intensity));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kPhraseTake, a.phrase_take));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kPhraseRange, a.phrase_range));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kPhraseFeatures, a.phrase_features));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kSegmentRange, a.segment_range));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kSegmentFlags, a.segment_flags));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kSegmentContour, a.contour));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kSegmentBoundary, a.boundary));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kSegmentGesture, a.gesture));
  HM_RETURN_IF_ERROR(AddAndRelease(writer, kSegmentGestureShape, a.gesture_shape));
  return writer;
}

// Everything of AssembleDatabase but the last step: the archive, ready to encode or write.
Result<archive::ArchiveWriter> AssembleWriter(const std::vector<const AnalyzedTake*>& inputs,
                                              const BuildParams& params,
                                              const BuildSource& source) {
  HM_RETURN_IF_ERROR(params.Validate());
  if (inputs.empty()) return MakeError(ErrorCode::kData, "no takes to build a database from");
  Result<BuildInfo> build = DatabaseWide(inputs, params, source);
  if (!build) return build.error();
  Arrays arrays;
  for (const AnalyzedTake* t : inputs) {
    AddTake(*t, t->motion, false, *build, arrays);
    if (params.mirror) AddTake(*t, motion::Mirror(t->motion), true, *build, arrays);
  }
  bool any_usable = false;
  for (uint8_t f : arrays.segment_flags) any_usable = any_usable || (f & kMotionComplete) != 0;
  if (!any_usable) {
    return MakeError(ErrorCode::kData, "no segment has complete head motion");
  }
  return WriteSections(*build, arrays);
}

}  // namespace

Result<Database> AssembleDatabase(const std::vector<const AnalyzedTake*>& takes,
                                  const BuildParams& params, const BuildSource& source) {
  Result<archive::ArchiveWriter> writer = AssembleWriter(takes, params, source);
  if (!writer) return writer.error();
  const std::string image = writer->Encode();
  Result<archive::Archive> a = archive::Archive::FromBytes(
      image, ArchiveFormatOf(),
      "<database built from " + (source.manifest.empty() ? "memory" : source.manifest) + ">");
  if (!a) return a.error();
  return Database::FromArchive(std::move(*a));
}

Result<Database> AssembleDatabaseFile(const std::vector<const AnalyzedTake*>& takes,
                                      const BuildParams& params, const BuildSource& source,
                                      const std::string& path) {
  Result<archive::ArchiveWriter> writer = AssembleWriter(takes, params, source);
  if (!writer) return writer.error();
  HM_RETURN_IF_ERROR(writer->Write(path));
  return Database::Open(path);
}

Result<BuildResult> BuildDatabase(const corpus::Manifest& manifest, const BuildParams& params,
                                  const BuildOptions& options) {
  HM_RETURN_IF_ERROR(params.Validate());
  std::vector<std::string> notes;
  const std::set<std::string> excluded(options.exclude.begin(), options.exclude.end());
  std::vector<const corpus::Take*> selected;
  for (const corpus::Take& take : manifest.takes) {
    const bool out = excluded.count(take.id) > 0 ||
                     (!take.duplicate_of.empty() && excluded.count(take.duplicate_of) > 0);
    if (out) continue;
    if (!take.duplicate_of.empty()) {
      notes.push_back(take.id + ": skipped, a duplicate of " + take.duplicate_of);
      continue;
    }
    selected.push_back(&take);
  }
  for (const std::string& id : options.exclude) {
    if (manifest.Find(id) == nullptr) {
      return MakeError(ErrorCode::kNotFound, manifest.path, "",
                       "no take '" + id + "' to leave out");
    }
  }
  if (selected.empty()) {
    return MakeError(ErrorCode::kData, manifest.path, "", "no takes left to build from");
  }
  std::vector<std::optional<Result<AnalyzedTake>>> analyzed(selected.size());
  size_t done = 0;
  ParallelFor(
      selected.size(), options.jobs,
      [&](size_t i) { analyzed[i] = AnalyzeTake(manifest, *selected[i], params); },
      [&](size_t i) {
        ++done;
        if (options.progress) options.progress({done, selected.size(), selected[i]->id});
      });
  std::vector<const AnalyzedTake*> takes;
  std::vector<std::string> skipped;
  for (size_t i = 0; i < selected.size(); ++i) {
    const Result<AnalyzedTake>& a = *analyzed[i];
    if (!a && options.skip_unusable_takes) {
      skipped.push_back(selected[i]->id + ": " + a.error().ToString());
      continue;
    }
    if (!a) return a.error();
    takes.push_back(&*a);
    for (const std::string& note : a->notes) notes.push_back(selected[i]->id + ": " + note);
  }
  if (takes.empty()) {
    return MakeError(ErrorCode::kData, manifest.path, "",
                     "no usable takes (" + std::to_string(skipped.size()) + " left out)");
  }
  std::error_code ec;
  const std::filesystem::path where = std::filesystem::weakly_canonical(manifest.path, ec);
  const BuildSource source{ec ? manifest.path : where.string(), manifest.name};
  Result<Database> db = options.output.empty()
                            ? AssembleDatabase(takes, params, source)
                            : AssembleDatabaseFile(takes, params, source, options.output);
  if (!db) return db.error();
  return BuildResult{std::move(*db), std::move(notes), std::move(skipped)};
}

}  // namespace headmotion::database
