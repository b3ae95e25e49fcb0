// headmotion pitch: the fundamental frequency (F0) contour of speech, after Boersma (1993),
// "Accurate short-term analysis of the fundamental frequency and the harmonics-to-noise ratio
// of a sampled sound" — the method behind Praat's "To Pitch (ac)".
//
// Two steps, each usable on its own:
//   1. AnalyzeFrames: per frame, a Hanning-windowed autocorrelation divided by the window's own
//      autocorrelation; its local maxima, refined by sinc interpolation, are the voiced
//      candidates (strength r(tau) minus an octave cost); an unvoiced candidate's strength comes
//      from the voicing and silence thresholds.
//   2. FindPath (path_finder.h): a Viterbi path through the candidates that pays for
//      voiced/unvoiced switches and octave jumps, scaled by the time step as Praat does.
//
// TrackPitch runs them over the range the user gives, or first finds the speaker's own range
// within it (PitchParams::speaker_range).
//
//   pitch::PitchParams params;                   // Praat's defaults, 120 frames per second
//   params.floor_hz = 60; params.ceiling_hz = 500;
//   Result<pitch::PitchTrack> track = pitch::TrackPitch(signal, params);
//   for (const pitch::PitchFrame& f : track->frames) use(f.time_s, f.f0_hz);   // 0 = unvoiced
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/core/result.h"

namespace headmotion::pitch {

// Every default is Praat's "To Pitch (ac)" default except the time step, which matches the
// 120 Hz motion frame rate of the head-motion database, and the speaker range, a second pass
// Praat does not make (speaker_range = false gives Praat's analysis).
struct PitchParams {
  double time_step_s = 1.0 / 120.0;    // Frame interval (s).
  double floor_hz = 75.0;              // Lowest F0 considered; sets the window: 3 periods of it.
  double ceiling_hz = 600.0;           // Highest F0 considered; must be below the Nyquist rate.
  int max_candidates = 15;             // Candidates per frame, the unvoiced one included.
  double silence_threshold = 0.03;     // Frames whose peak is below this share of the global
                                       // peak are probably silent.
  double voicing_threshold = 0.45;     // Autocorrelation strength a frame needs to count voiced.
  double octave_cost = 0.01;           // Per octave, favours higher candidates (against
                                       // undetected subharmonics).
  double octave_jump_cost = 0.35;      // Per octave of F0 change between consecutive frames.
  double voiced_unvoiced_cost = 0.14;  // For each voicing switch between consecutive frames.
  double periods_per_window = 3.0;     // Window length in periods of the floor.
  int interpolation_depth = 70;        // Sinc interpolation half-width (samples) at the peaks.
  // Search the speaker's own range (De Looze & Hirst 2008): a first pass over [floor_hz,
  // ceiling_hz] finds the quartiles Q1 and Q3 of the voiced F0, and the final pass searches
  // [max(floor_hz, 0.75 Q1), min(ceiling_hz, 1.5 Q3)] with a window of periods_per_window
  // periods of that floor, on the frame grid of floor_hz. A range wide enough for any voice
  // lets candidates an octave below or above this one compete and, through its long window,
  // blurs voicing onsets and offsets. The first pass reads at most 60 s, spread over the
  // recording, and the range stays as given when it finds less than 0.25 s voiced. false:
  // Praat's single pass.
  bool speaker_range = true;

  // Checks every field's range; the error names the field. A database stores these and is
  // checked with it on load.
  Status Validate() const;
  // The same, and that the ceiling lies below the Nyquist frequency of `sample_rate`.
  Status Validate(double sample_rate) const;
  double window_s() const { return periods_per_window / floor_hz; }
};

// A candidate: frequency 0 marks the unvoiced candidate.
struct Candidate {
  float frequency_hz = 0.0f;
  float strength = 0.0f;  // Normalised autocorrelation at the lag (voiced) or the unvoiced
                          // strength; raw, before the octave cost.
};

// The short-term analysis of one frame.
struct FrameAnalysis {
  double time_s = 0.0;        // Frame centre.
  float local_peak = 0.0f;    // Peak |x - local mean| over the window, share of global peak.
  float intensity_db = 0.0f;  // Window-weighted mean power, dB re 2e-5 (full scale = 1 Pa).
  float periodicity = 0.0f;   // Strength of the strongest voiced candidate (0 when none, or
                              // when the frame is too quiet to be voiced on any path).
  std::vector<Candidate> candidates;  // [0] is always the unvoiced candidate.
};

struct FrameGrid {
  int64_t count = 0;
  double first_time_s = 0.0;  // Centre of frame 0.
  double step_s = 0.0;
  double time_s(int64_t i) const { return first_time_s + static_cast<double>(i) * step_s; }
};

// Frames as Praat places them: as many whole windows as fit, centred on the signal.
FrameGrid MakeFrameGrid(double duration_s, double window_s, double step_s);

struct PitchFrame {
  double time_s = 0.0;    // Frame centre.
  double f0_hz = 0.0;     // 0 for unvoiced frames.
  double strength = 0.0;  // Strength of the chosen candidate when voiced; when unvoiced,
                          // the strongest voiced candidate's (how periodic the frame was).
  double intensity_db = 0.0;
};

struct PitchTrack {
  FrameGrid grid;
  std::vector<PitchFrame> frames;
  PitchParams params;
  double search_floor_hz = 0.0;    // The range the final pass searched: params' own, or the
  double search_ceiling_hz = 0.0;  // speaker's within it (PitchParams::speaker_range).
  double sample_rate = 0.0;
  double duration_s = 0.0;
  // Filled only when TrackOptions::keep_candidates is set (for diagnostics).
  std::vector<FrameAnalysis> analysis;

  int64_t voiced_count() const;
};

struct TrackOptions {
  bool keep_candidates = false;
  // Threads analysing the frames (core/parallel.h: 0 = one per core, or within a ParallelFor
  // item that item's share). The track is the same, bit for bit, for every value.
  int jobs = 0;
};

// Step 1 for every frame, over params' range as given (one pass, whatever speaker_range says),
// on `jobs` threads as TrackOptions::jobs. Fails if the signal is shorter than one window or
// the parameters do not fit the sample rate.
Result<std::vector<FrameAnalysis>> AnalyzeFrames(const audio::Signal& signal,
                                                 const PitchParams& params, FrameGrid* grid,
                                                 int jobs = 0);

// Both steps. An all-silent signal gives an all-unvoiced track (not an error).
Result<PitchTrack> TrackPitch(const audio::Signal& signal, const PitchParams& params,
                              const TrackOptions& options = {});

// How TrackPitchFile reads a file.
struct FileTrackOptions {
  // Files up to this long (s) are decoded whole and tracked by TrackPitch. Longer ones are
  // read as a stream, twice or with speaker_range three times (the first reading finds the
  // length, mean and peak the analysis needs, the second the speaker's range) and tracked in
  // pieces, so that memory holds the samples of one piece, not of the
  // file: about 4 bytes per sample of piece_s + 2 overlap_s at the file's rate, plus the
  // 32-byte pitch frames (13.8 MB per hour at 120 frames per second).
  double whole_below_s = 600.0;
  // Frames of each piece (s), and the context searched on both sides of it: the best path
  // through a piece plus its context agrees with the path through the whole file wherever the
  // candidates settle within overlap_s, so the pieces join without a trace.
  double piece_s = 60.0;
  double overlap_s = 2.0;
  audio::DecodeOptions decode;
  // Threads analysing the frames, as TrackOptions::jobs (PitchFileStream: at each Next).
  int jobs = 0;
};

// Both steps on a file of any length; errors name the file.
Result<PitchTrack> TrackPitchFile(const std::string& path, const PitchParams& params,
                                  const FileTrackOptions& options = {});

// A file's pitch frames piece by piece, for callers that use them as they come (the streamed
// reading of TrackPitchFile, whatever the file's length): Open reads the file once for its
// length, mean and peak, and with speaker_range once more for the first pass; each Next appends the
// frames of the next piece of FileTrackOptions::piece_s, each the same as in the whole file's track
// (see TrackPitchFile). Memory holds one piece's samples and frames. Errors name the file.
class PitchFileStream {
 public:
  static Result<PitchFileStream> Open(const std::string& path, const PitchParams& params,
                                      const FileTrackOptions& options = {});
  PitchFileStream(PitchFileStream&&) noexcept;
  PitchFileStream& operator=(PitchFileStream&&) noexcept;
  ~PitchFileStream();

  const FrameGrid& grid() const;  // Every frame of the file.
  const PitchParams& params() const;
  double search_floor_hz() const;  // As in PitchTrack.
  double search_ceiling_hz() const;
  double sample_rate() const;
  double duration_s() const;
  int64_t next_frame() const;  // Grid index of the first frame the next call gives.

  // Appends the next piece's frames to `out`; false (nothing appended) after the last.
  Result<bool> Next(std::vector<PitchFrame>& out);

 private:
  struct State;
  explicit PitchFileStream(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace headmotion::pitch
