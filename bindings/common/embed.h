// headmotion bindings: the C++ layer the C API (bindings/c) and the Python module
// (bindings/python) share, so that both do what the CLI does for the same input, through the
// same library calls, and give the same poses bit for bit.
//
//   Result<DatabasePtr> db = OpenDefaultDatabase();          // or OpenDatabase(path)
//   Result<synthesis::SynthesisParams> params = MakeSynthesisParams(settings);
//   Result<Motion> m = SynthesizeFile(**db, "speech.wav", *params);   // `synth speech.wav`
//   m->arrays.quaternions_wxyz;                              // 4 per frame
//   HM_RETURN_IF_ERROR(WriteMotion(m->track, "speech.bvh", std::nullopt, ExportOptions{}));
//
// Translations are what the CLI's files hold: the head's position relative to its parent
// joint, i.e. the synthesised offset from the neutral position plus the neck's rest offset
// (synthesis::AddNeckOffset with the default ExportOptions, 0.10 m along +Y); an imported
// track's as its file gives it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"
#include "headmotion/motion/export.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/motion/import.h"
#include "headmotion/pitch/pitch_io.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/synthesis/matching.h"
#include "headmotion/synthesis/params.h"
#include "headmotion/synthesis/stream.h"

namespace headmotion::bindings {

// A database, its stage-1 index and its coupling model, built once and shared read-only by
// every synthesis and stream that uses it, from any thread (the CLI builds both once per run
// likewise).
struct LoadedDatabase {
  database::Database db;
  synthesis::PhraseIndex index;
  synthesis::CouplingModel coupling;
  std::string file;  // The file it was opened from or written to; empty when only in memory.
};
using DatabasePtr = std::shared_ptr<const LoadedDatabase>;

Result<DatabasePtr> OpenDatabase(const std::string& path);
// Where the built-in database is: HEADMOTION_DB, else beside the binary that holds this code
// (the C library, the Python extension module) or under its ../share/headmotion, else beside
// the executable (database::FindDefaultDatabase).
Result<std::string> DefaultDatabasePath();
Result<DatabasePtr> OpenDefaultDatabase();

// `headmotion db build MANIFEST [-o OUTPUT] [--exclude ID...] [--no-mirror] [--jobs N]`.
struct BuildRequest {
  std::string manifest;
  std::string output;  // Empty: built in memory.
  std::vector<std::string> exclude;
  bool mirror = true;
  int jobs = 0;  // 0 = one per core.
};
Result<DatabasePtr> BuildDatabase(const BuildRequest& request, std::vector<std::string>* notes);

// A database's summary as `headmotion db info DB --json` prints it.
std::string DatabaseInfoJson(const LoadedDatabase& db);

// The synthesis parameters of `headmotion synth` (--fps, --seed, --intensity, --still,
// --no-translation) and any tunable parameter by name (`eval --synthesis-param NAME=VALUE`,
// synthesis::SetSynthesisParam), validated; errors name the field.
struct SynthesisSettings {
  synthesis::OutputParams output;
  std::vector<std::pair<std::string, double>> tunables;
};
Result<synthesis::SynthesisParams> MakeSynthesisParams(const SynthesisSettings& settings);

// A track as flat arrays, frame after frame (the form both bindings hand out).
struct PoseArrays {
  std::vector<double> times_s;           // N: start_time_s + i / fps.
  std::vector<double> quaternions_wxyz;  // 4 N.
  std::vector<double> euler_deg;         // 3 N: yaw, pitch, roll (head_track.h); NaN when the
                                         // frame's rotation is not a rotation (a gap).
  std::vector<double> translation_m;     // 3 N, or empty without translation.
  std::vector<uint8_t> valid;            // N, or empty when every frame is valid.
};
PoseArrays ToPoseArrays(const motion::HeadTrack& track);
// Yaw, pitch and roll in degrees as the head-track CSV writes them.
void YawPitchRollDegrees(const Eigen::Quaterniond& rotation, double out[3]);

// The inverse of ToPoseArrays for a caller's arrays: `frames` quaternions (w, x, y, z), and
// optionally translations (x, y, z, m) and a validity mask (0 = gap); checked by
// motion::Validate (unit quaternions, finite values).
Result<motion::HeadTrack> TrackFromArrays(size_t frames, double fps, double start_time_s,
                                          const double* quaternions_wxyz,
                                          const double* translation_m, const uint8_t* valid);

// Head motion with what a caller may want beside the poses.
struct Motion {
  motion::HeadTrack track;
  PoseArrays arrays;                  // Of `track`.
  std::vector<std::string> warnings;  // Synthesis warnings, import notes.
  std::string explanation_json;       // Synthesis only (`synth --explain`); empty otherwise.
};
Motion MakeMotion(motion::HeadTrack track, std::vector<std::string> warnings = {},
                  std::string explanation_json = {});

// What `headmotion synth AUDIO -o OUT` writes to OUT, in memory: synthesis::SynthesizeFile
// with the database's index, the translation placed on the neck. Errors name the file.
Result<Motion> SynthesizeFile(const LoadedDatabase& db, const std::string& audio_path,
                              const synthesis::SynthesisParams& params);
// The same for samples the caller holds (`channels` interleaved, mixed to mono as a decoded
// file is, audio::SignalFromSamples; then synthesis::SynthesizeSignal): a file's decoded
// samples give the file's motion. The whole signal is analysed at once, however long.
Result<Motion> SynthesizeSamples(const LoadedDatabase& db, std::span<const float> interleaved,
                                 int channels, double sample_rate,
                                 const synthesis::SynthesisParams& params);

// `headmotion pitch AUDIO` with `params` (Praat's defaults, the speaker's range unless
// speaker_range is false), for a file or for samples (mixed as SynthesizeSamples mixes them).
Result<pitch::PitchTrack> TrackPitchFile(const std::string& audio_path,
                                         const pitch::PitchParams& params);
Result<pitch::PitchTrack> TrackPitchSamples(std::span<const float> interleaved, int channels,
                                            double sample_rate, const pitch::PitchParams& params);
// Pitch file formats by name or, for an empty name, by the extension of `path`: csv, json,
// pitchtier (.PitchTier).
Result<pitch::PitchFormat> PitchFormatFor(const std::string& path, const std::string& name);

// `headmotion import PATH`, or with `take` a take of the corpus manifest at PATH
// (`import MANIFEST --take ID`, with the manifest's import options). A manifest without a
// take is refused, naming its takes, as the CLI refuses it. The track's notes are the warnings.
Result<Motion> ImportMotion(const std::string& path, const motion::ImportOptions& options,
                            const std::string& take);

// Output formats by name ("csv", "bvh", "json", "gltf", "glb"), or by the extension of `path`
// when `name` is empty (motion::OutputFormatFromPath).
Result<motion::OutputFormat> OutputFormatFor(const std::string& path, const std::string& name);
// The export options of the CLI (--no-translation, --joint, --parent, --rotation-order) and the
// rest of motion::ExportOptions but the neck offset (translations already carry it), checked.
struct ExportSettings {
  motion::ExportOptions options;
  std::string rotation_order = "YXZ";
};
Result<motion::ExportOptions> MakeExportOptions(const ExportSettings& settings);

// The streaming synthesiser (synthesis::StreamSynthesizer) as `headmotion live` drives it:
// samples pushed in any chunks (interleaved channels mixed as a decoded file is), the poses that
// became final pulled with their translation placed on the neck; with `keep`, every pose is kept
// for Track, which gives the track `headmotion live AUDIO -o OUT` writes. A chunk holding a
// sample that is not finite is refused whole and the stream goes on. One thread at a time.
class Stream {
 public:
  static Result<std::unique_ptr<Stream>> Create(DatabasePtr db, double sample_rate,
                                                const synthesis::SynthesisParams& params,
                                                const synthesis::LiveParams& live, bool keep);
  Status Push(std::span<const float> interleaved, int channels);
  Status Finish();
  // One cue as a JSON object (docs/formats/cues.md, the JSON lines of `live --cues`), pushed
  // into the synthesiser (StreamSynthesizer::PushCue). A bad object, an overlapping cue or a
  // gesture the database holds none of fail with nothing pushed; the stream goes on.
  Status PushCue(std::string_view cue_json);
  // The cues of one OSC packet (synthesis/osc_cues.h, `live --cues osc://...`), those
  // without a time for the audio pushed so far; returns how many were pushed. A bad packet
  // pushes none; a cue the synthesiser refuses fails with those before it pushed.
  Result<int> PushOscCues(std::string_view packet);
  // Appends the poses that became final since the last call, in frame order.
  void Pull(std::vector<synthesis::StreamPose>& out);
  // Every pose pulled so far as a track; fails unless created with `keep`.
  Result<Motion> Track() const;

  bool finished() const { return finished_; }
  double fps() const { return params_.output.fps; }
  bool translation() const { return params_.output.translation; }
  const synthesis::StreamSynthesizer& synthesizer() const { return synth_; }

 private:
  Stream(DatabasePtr db, synthesis::StreamSynthesizer synth,
         const synthesis::SynthesisParams& params, bool keep)
      : db_(std::move(db)), synth_(std::move(synth)), params_(params), keep_(keep) {}

  DatabasePtr db_;  // Outlives synth_, which refers to it.
  synthesis::StreamSynthesizer synth_;
  synthesis::SynthesisParams params_;
  bool keep_ = false;
  bool finished_ = false;
  int64_t samples_ = 0;  // Frames pushed, for the time of a refused sample.
  std::vector<float> mono_;
  std::vector<synthesis::StreamPose> fresh_;
  std::vector<synthesis::StreamPose> kept_;
};

}  // namespace headmotion::bindings
