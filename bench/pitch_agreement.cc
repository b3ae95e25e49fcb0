// Agreement of headmotion's pitch tracker with Praat's "To Pitch (ac)" itself, frame by frame,
// same parameters and time step (1/120 s by default), on the given recordings (by default the
// LibriVox clips of Debian's pocketsphinx-testdata).
//
//   pitch_agreement [--floor HZ] [--ceiling HZ] [--single-pass] [FILE.wav ...]
//
// By default the tracker searches the speaker's range (PitchParams::speaker_range);
// --single-pass compares Praat's own single pass.
// Prints per file and in total: the share of frames whose voicing decision agrees, and among
// frames voiced in both, the share whose F0 lies within 5 % of Praat's.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/pitch/tracker.h"
#include "pitch_common.h"

int main(int argc, char** argv) {
  using namespace headmotion;
  pitch::PitchParams params;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--floor" && i + 1 < argc) {
      params.floor_hz = std::atof(argv[++i]);
    } else if (a == "--ceiling" && i + 1 < argc) {
      params.ceiling_hz = std::atof(argv[++i]);
    } else if (a == "--single-pass") {
      params.speaker_range = false;
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    const char* dir = "/usr/share/pocketsphinx/test/data/librivox";
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() == ".wav") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
  }
  if (files.empty()) {
    std::fprintf(stderr, "no recordings (install pocketsphinx-testdata)\n");
    return 1;
  }
  double frames = 0, agree = 0, both = 0, within = 0, time_mismatch = 0;
  std::printf("%-60s %8s %9s %9s\n", "file", "frames", "voicing%", "f0<5%");
  for (const std::string& f : files) {
    auto track = bench::TrackFile(f, params);
    if (!track) return 1;
    std::vector<bench::PeerFrame> peer;
    std::string tmp = (std::filesystem::temp_directory_path() / "headmotion-praat.csv").string();
    if (!bench::RunPraat(f, tmp, params.time_step_s, params.floor_hz, params.ceiling_hz, &peer)) {
      std::fprintf(stderr, "praat failed on %s (is the praat package installed?)\n", f.c_str());
      return 1;
    }
    double fa = 0, fagree = 0, fboth = 0, fwithin = 0;
    size_t n = std::min(peer.size(), track->frames.size());
    if (peer.size() != track->frames.size()) {
      std::fprintf(stderr, "%s: frame counts differ (praat %zu, headmotion %zu)\n", f.c_str(),
                   peer.size(), track->frames.size());
    }
    for (size_t k = 0; k < n; ++k) {
      const auto& ours = track->frames[k];
      if (std::abs(ours.time_s - peer[k].time_s) > 1e-6) ++time_mismatch;
      bool pv = peer[k].f0_hz > 0, ov = ours.f0_hz > 0;
      ++fa;
      if (pv == ov) ++fagree;
      if (pv && ov) {
        ++fboth;
        if (std::abs(ours.f0_hz / peer[k].f0_hz - 1.0) <= 0.05) ++fwithin;
      }
    }
    std::printf("%-60s %8.0f %9.2f %9.2f\n", std::filesystem::path(f).filename().c_str(), fa,
                100.0 * fagree / fa, fboth ? 100.0 * fwithin / fboth : 100.0);
    frames += fa;
    agree += fagree;
    both += fboth;
    within += fwithin;
  }
  std::printf("%-60s %8.0f %9.2f %9.2f\n", "TOTAL", frames, 100.0 * agree / frames,
              both ? 100.0 * within / both : 100.0);
  std::printf("frame times differing from Praat's by > 1 us: %.0f\n", time_mismatch);
  std::printf("required: voicing >= 97 %%, f0 within 5 %% >= 98 %%\n");
  return 0;
}
