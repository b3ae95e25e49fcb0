// Agreement of the streamed pitch tracker (pitch/stream.h) with the whole-file tracker, frame by
// frame, as a function of the lag, on real speech: the LibriVox clips of Debian's
// pocketsphinx-testdata, the corpus recordings and the FDA-UE utterances of ../shared.
//
//   pitch_stream_agreement [--lags 5,10,...] [--chunk N] [--warmup S] [--range-min-voiced S]
//                          [--range-update S] [--verbose] [FILE.wav ...]
//
// Each recording is tracked whole (TrackPitch) and pushed through a PitchStream in chunks of N
// samples (160 by default) on the whole-file frame grid (StreamParams::first_frame_s). Four
// settings are compared, each with the whole-file tracker run with the same PitchParams:
//   given        speaker_range = false (Praat's single pass); the stream's running peak
//   online       speaker_range = true (two passes whole, the range estimated online streamed)
//   ...+hint     the recording's own peak as StreamParams::peak_hint (what the running peak
//                costs)
// --verbose prints every recording's figures.
// Prints, per setting and lag, the share of frames whose voicing agrees and, of the frames
// voiced in both, the share whose F0 lies within 1 % of the whole-file track's; the target is
// 99 % for both.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/core/text.h"
#include "headmotion/pitch/stream.h"
#include "headmotion/pitch/tracker.h"
#include "pitch/frame_analyzer.h"

namespace {

using namespace headmotion;

struct Tally {
  double frames = 0, agree = 0, both = 0, within = 0;
  void Add(const Tally& t) {
    frames += t.frames;
    agree += t.agree;
    both += t.both;
    within += t.within;
  }
  double voicing() const { return frames ? 100.0 * agree / frames : 100.0; }
  double f0() const { return both ? 100.0 * within / both : 100.0; }
};

std::vector<std::string> WavsIn(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec)) {
    if (e.path().extension() == ".wav") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Frames of the stream for `signal` on the whole-file grid.
std::vector<pitch::PitchFrame> Stream(const audio::Signal& signal, const pitch::PitchParams& p,
                                      pitch::StreamParams sp, size_t chunk) {
  std::vector<pitch::PitchFrame> frames;
  pitch::PitchStream stream(signal.sample_rate, p, sp);
  for (size_t i = 0; i < signal.samples.size(); i += chunk) {
    const size_t n = std::min(chunk, signal.samples.size() - i);
    if (Status s = stream.Push(std::span(signal.samples).subspan(i, n), frames); !s) {
      std::fprintf(stderr, "%s\n", s.error().ToString().c_str());
      std::exit(1);
    }
  }
  if (Status s = stream.Finish(frames); !s) std::exit(1);
  return frames;
}

Tally Compare(const std::vector<pitch::PitchFrame>& whole,
              const std::vector<pitch::PitchFrame>& streamed) {
  Tally t;
  if (whole.size() != streamed.size()) {
    std::fprintf(stderr, "frame counts differ: whole %zu, stream %zu\n", whole.size(),
                 streamed.size());
  }
  for (size_t k = 0; k < std::min(whole.size(), streamed.size()); ++k) {
    const bool wv = whole[k].f0_hz > 0, sv = streamed[k].f0_hz > 0;
    ++t.frames;
    if (wv == sv) ++t.agree;
    if (wv && sv) {
      ++t.both;
      if (std::abs(streamed[k].f0_hz / whole[k].f0_hz - 1.0) <= 0.01) ++t.within;
    }
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> lags = {5, 10, 15, 20, 30, 45, 60};
  size_t chunk = 160;
  bool verbose = false;
  double warmup_s = pitch::StreamParams{}.peak_warmup_s;
  double range_min_voiced_s = pitch::StreamParams{}.range_min_voiced_s;
  double range_update_s = pitch::StreamParams{}.range_update_s;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--lags" && i + 1 < argc) {
      lags.clear();
      for (std::string_view part : Split(argv[++i], ',')) {
        lags.push_back(std::atoi(std::string(part).c_str()));
      }
    } else if (a == "--warmup" && i + 1 < argc) {
      warmup_s = std::atof(argv[++i]);
    } else if (a == "--range-min-voiced" && i + 1 < argc) {
      range_min_voiced_s = std::atof(argv[++i]);
    } else if (a == "--range-update" && i + 1 < argc) {
      range_update_s = std::atof(argv[++i]);
    } else if (a == "--verbose") {
      verbose = true;
    } else if (a == "--chunk" && i + 1 < argc) {
      chunk = static_cast<size_t>(std::max(1, std::atoi(argv[++i])));
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    for (const std::string& dir : {std::string("/usr/share/pocketsphinx/test/data/librivox"),
                                   std::string(HEADMOTION_SHARED_DIR) + "/corpus",
                                   std::string(HEADMOTION_SHARED_DIR) + "/pitch"}) {
      for (std::string& f : WavsIn(dir)) files.push_back(std::move(f));
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "no recordings (install pocketsphinx-testdata, or give files)\n");
    return 1;
  }
  const char* names[] = {"given", "given+hint", "online", "online+hint"};
  constexpr int kSettings = 4;
  // totals[setting][lag]
  std::vector<std::vector<Tally>> totals(kSettings, std::vector<Tally>(lags.size()));
  double seconds = 0.0;
  for (const std::string& f : files) {
    Result<audio::Signal> signal = audio::DecodeMono(f);
    if (!signal) {
      std::fprintf(stderr, "%s\n", signal.error().ToString().c_str());
      return 1;
    }
    seconds += signal->duration_s();
    for (int setting = 0; setting < kSettings; ++setting) {
      pitch::PitchParams p;
      p.speaker_range = setting >= 2;
      Result<pitch::PitchTrack> whole = pitch::TrackPitch(*signal, p);
      if (!whole) {
        std::fprintf(stderr, "%s\n", whole.error().ToString().c_str());
        return 1;
      }
      for (size_t li = 0; li < lags.size(); ++li) {
        pitch::StreamParams sp;
        sp.lag_frames = lags[li];
        sp.first_frame_s = whole->grid.first_time_s;
        sp.peak_warmup_s = warmup_s;
        sp.range_min_voiced_s = range_min_voiced_s;
        sp.range_update_s = range_update_s;
        if (setting % 2 == 1) {
          sp.peak_hint = pitch::internal::WholeSignalPeak(
              signal->samples.data(), static_cast<int64_t>(signal->samples.size()));
        }
        const Tally t = Compare(whole->frames, Stream(*signal, p, sp, chunk));
        if (verbose) {
          std::printf("%-40s %-12s %3d %6.0f %7.2f %7.2f\n",
                      std::filesystem::path(f).filename().c_str(), names[setting], lags[li],
                      t.frames, t.voicing(), t.f0());
        }
        totals[setting][li].Add(t);
      }
    }
  }
  const pitch::PitchParams defaults;
  std::printf(
      "%zu recordings, %.1f s, chunks of %zu samples, peak warm-up %.2f s, range after %.2f s "
      "voiced, updated every %.2f s\n",
      files.size(), seconds, chunk, warmup_s, range_min_voiced_s, range_update_s);
  std::printf("%-12s %5s %9s %9s %9s %9s\n", "setting", "lag", "delay_ms", "frames", "voicing%",
              "f0<1%");
  for (int setting = 0; setting < kSettings; ++setting) {
    for (size_t li = 0; li < lags.size(); ++li) {
      const Tally& t = totals[setting][li];
      const double delay_ms =
          1000.0 * (lags[li] * defaults.time_step_s + 0.5 * defaults.window_s());
      std::printf("%-12s %5d %9.1f %9.0f %9.2f %9.2f\n", names[setting], lags[li], delay_ms,
                  t.frames, t.voicing(), t.f0());
    }
  }
  std::printf("target: voicing >= 99 %%, f0 within 1 %% >= 99 %%\n");
  return 0;
}
