// Pitch accuracy against laryngograph reference F0 on FDA-UE (../shared/pitch/fda_ue), with
// the standard scores: VDE (voicing decision error, share of all frames), GPE (gross pitch
// error: share of frames voiced in both that are off by more than 20 %), FPE (standard
// deviation in cents of the other errors). Reference frame i lies at t = i * 0.015 s; the
// tracker's nearest frame is compared. Range 60-500 Hz as in the published peer figures.
//
//   pitch_accuracy [--praat] [--per-file] [--time-step S] [--stream LAG] [DIR]
//
// Scores the tracker as it runs by default (with the speaker range, PitchParams::speaker_range)
// and in Praat's single pass. --per-file prints the default's per-file scores. --time-step sets
// the tracker's frame interval (default 1/120 s, the motion frame rate). --stream LAG also
// scores the streamed tracker (pitch/stream.h) with that lag, both ways.
// --praat also runs Praat's "To Pitch (ac)" (same range, 5 ms step, standard settings) as a
// peer in the same run and prints both rows.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/pitch/stream.h"
#include "headmotion/pitch/tracker.h"
#include "pitch_common.h"

namespace {

struct Score {
  double frames = 0, voicing_errors = 0, both = 0, gross = 0;
  double fine_sum = 0, fine_sum2 = 0;
  double fine = 0;
  void Add(const Score& o) {
    frames += o.frames;
    voicing_errors += o.voicing_errors;
    both += o.both;
    gross += o.gross;
    fine_sum += o.fine_sum;
    fine_sum2 += o.fine_sum2;
    fine += o.fine;
  }
  double vde() const { return 100.0 * voicing_errors / std::max(frames, 1.0); }
  double gpe() const { return 100.0 * gross / std::max(both, 1.0); }
  double fpe() const {
    if (fine < 2) return 0;
    double m = fine_sum / fine;
    return std::sqrt(std::max(0.0, fine_sum2 / fine - m * m));
  }
};

// `times`/`f0` of a track; the value at t is that of the nearest frame (unvoiced outside).
Score ScoreTrack(const std::vector<double>& ref, const std::vector<double>& times,
                 const std::vector<double>& f0) {
  Score s;
  for (size_t i = 0; i < ref.size(); ++i) {
    double t = static_cast<double>(i) * 0.015;
    double est = 0.0;
    if (!times.empty()) {
      double step = times.size() > 1 ? times[1] - times[0] : 1.0;
      double k = std::round((t - times[0]) / step);
      if (k >= 0 && k < static_cast<double>(times.size())) est = f0[static_cast<size_t>(k)];
    }
    bool rv = ref[i] > 0, ev = est > 0;
    ++s.frames;
    if (rv != ev) ++s.voicing_errors;
    if (rv && ev) {
      ++s.both;
      if (std::abs(est / ref[i] - 1.0) > 0.2) {
        ++s.gross;
      } else {
        double cents = 1200.0 * std::log2(est / ref[i]);
        s.fine_sum += cents;
        s.fine_sum2 += cents * cents;
        ++s.fine;
      }
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace headmotion;
  bool with_praat = false, per_file = false;
  int stream_lag = -1;
  double time_step = headmotion::pitch::PitchParams{}.time_step_s;
  std::string dir = std::string(HEADMOTION_SHARED_DIR) + "/pitch/fda_ue";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--praat") {
      with_praat = true;
    } else if (a == "--per-file") {
      per_file = true;
    } else if (a == "--time-step" && i + 1 < argc) {
      time_step = std::atof(argv[++i]);
    } else if (a == "--stream" && i + 1 < argc) {
      stream_lag = std::atoi(argv[++i]);
    } else {
      dir = a;
    }
  }
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".wav") names.push_back(e.path().stem().string());
  }
  if (names.empty()) {
    std::fprintf(stderr, "no FDA-UE recordings in %s\n", dir.c_str());
    return 1;
  }
  std::sort(names.begin(), names.end());
  pitch::PitchParams params;
  params.floor_hz = 60.0;
  params.ceiling_hz = 500.0;
  params.time_step_s = time_step;
  pitch::PitchParams single = params;
  single.speaker_range = false;
  Score ours_total, single_total, praat_total, stream_total, stream_single_total;
  for (const std::string& name : names) {
    std::vector<double> ref;
    std::ifstream in(dir + "/" + name + ".f0ref");
    for (double v; in >> v;) ref.push_back(v);
    auto score = [&](const pitch::PitchParams& p) -> std::optional<Score> {
      auto track = bench::TrackFile(dir + "/" + name + ".wav", p);
      if (!track) return std::nullopt;
      std::vector<double> times, f0;
      for (const auto& f : track->frames) {
        times.push_back(f.time_s);
        f0.push_back(f.f0_hz);
      }
      return ScoreTrack(ref, times, f0);
    };
    // The streamed tracker (pitch/stream.h), pushed 10 ms at a time on its own grid.
    auto score_stream = [&](const pitch::PitchParams& p) -> std::optional<Score> {
      auto signal = audio::DecodeMono(dir + "/" + name + ".wav");
      if (!signal) return std::nullopt;
      pitch::StreamParams sp;
      sp.lag_frames = stream_lag;
      pitch::PitchStream stream(signal->sample_rate, p, sp);
      std::vector<pitch::PitchFrame> frames;
      const std::span<const float> x(signal->samples);
      for (size_t i = 0; i < x.size(); i += 160) {
        if (!stream.Push(x.subspan(i, std::min<size_t>(160, x.size() - i)), frames)) {
          return std::nullopt;
        }
      }
      if (!stream.Finish(frames)) return std::nullopt;
      std::vector<double> times, f0;
      for (const auto& f : frames) {
        times.push_back(f.time_s);
        f0.push_back(f.f0_hz);
      }
      return ScoreTrack(ref, times, f0);
    };
    std::optional<Score> ours = score(params), one = score(single);
    if (!ours || !one) return 1;
    if (stream_lag >= 0) {
      std::optional<Score> streamed = score_stream(params), streamed_one = score_stream(single);
      if (!streamed || !streamed_one) return 1;
      stream_total.Add(*streamed);
      stream_single_total.Add(*streamed_one);
    }
    const Score& s = *ours;
    ours_total.Add(s);
    single_total.Add(*one);
    if (per_file) {
      std::printf("%-8s VDE %6.2f %%  GPE %6.2f %%  FPE %6.1f c\n", name.c_str(), s.vde(), s.gpe(),
                  s.fpe());
    }
    if (with_praat) {
      std::vector<bench::PeerFrame> peer;
      std::string tmp = (std::filesystem::temp_directory_path() / "hm-fda-praat.csv").string();
      if (!bench::RunPraat(dir + "/" + name + ".wav", tmp, 0.005, 60.0, 500.0, &peer)) {
        std::fprintf(stderr, "praat failed (is the praat package installed?)\n");
        return 1;
      }
      std::vector<double> pt, pf;
      for (const auto& p : peer) {
        pt.push_back(p.time_s);
        pf.push_back(p.f0_hz);
      }
      praat_total.Add(ScoreTrack(ref, pt, pf));
    }
  }
  std::printf("%zu files, %.0f reference frames, range 60-500 Hz\n", names.size(),
              ours_total.frames);
  const std::string step = headmotion::FormatDouble(1000.0 * time_step, 4) + " ms";
  const std::string ours_label = "headmotion (" + step + ")";
  const std::string single_label = "headmotion single pass (" + step + ")";
  std::printf("%-34s VDE %6.2f %%  GPE %6.2f %%  FPE %6.1f cents\n", ours_label.c_str(),
              ours_total.vde(), ours_total.gpe(), ours_total.fpe());
  std::printf("%-34s VDE %6.2f %%  GPE %6.2f %%  FPE %6.1f cents\n", single_label.c_str(),
              single_total.vde(), single_total.gpe(), single_total.fpe());
  if (stream_lag >= 0) {
    const std::string lag = " (lag " + std::to_string(stream_lag) + ")";
    std::printf("%-34s VDE %6.2f %%  GPE %6.2f %%  FPE %6.1f cents\n",
                ("stream, online range" + lag).c_str(), stream_total.vde(), stream_total.gpe(),
                stream_total.fpe());
    std::printf("%-34s VDE %6.2f %%  GPE %6.2f %%  FPE %6.1f cents\n",
                ("stream, range given" + lag).c_str(), stream_single_total.vde(),
                stream_single_total.gpe(), stream_single_total.fpe());
  }
  if (with_praat) {
    std::printf("%-34s VDE %6.2f %%  GPE %6.2f %%  FPE %6.1f cents\n", "praat ac (5 ms, peer)",
                praat_total.vde(), praat_total.gpe(), praat_total.fpe());
  }
  std::printf("required: VDE <= 5.00 %%, GPE <= 1.00 %%\n");
  return 0;
}
