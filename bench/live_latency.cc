// Latency, CPU and memory of the streaming synthesiser (synthesis/stream.h), as a live
// microphone would drive it: 10 ms chunks pushed at real-time pace.
//
//   build/release/bench/live_latency [--db FILE] [--audio WAV] [--lookahead S ...]
//                                    [--hours H] [--fast]
//
// For every lookahead (default 0.05, 0.1, 0.12, 0.2, 0.4 s) the clip is pushed at its real speed
// (each chunk when its last sample would have been recorded). A pose's latency is the wall
// time from the push of the chunk holding the sample at the pose's time to the pose's Pull,
// so it includes the chunk (10 ms), the algorithmic latency and the computation. Printed:
// p50 / p95 / max latency, the algorithmic latency, and CPU as a percentage of one core
// (process CPU time over wall time while following the speech).
// --hours H then streams H hours (speech and silence alternating, as fast as possible) and
// prints the synthesiser's memory_bytes() and the process's peak RSS each simulated hour.
// --fast skips the pacing (latency then measures computation only).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/database/database.h"
#include "headmotion/synthesis/stream.h"

namespace {

using namespace headmotion;
using Clock = std::chrono::steady_clock;

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

long PeakRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "live_latency: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string db_path = HEADMOTION_DEFAULT_DB_FILE;
  std::string audio_path = std::string(HEADMOTION_SHARED_DIR) + "/corpus/styletalk/Obama_clip1.wav";
  std::vector<double> lookaheads;
  double hours = 0.0;
  bool fast = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--db" && i + 1 < argc) {
      db_path = argv[++i];
    } else if (a == "--audio" && i + 1 < argc) {
      audio_path = argv[++i];
    } else if (a == "--lookahead" && i + 1 < argc) {
      lookaheads.push_back(std::atof(argv[++i]));
    } else if (a == "--hours" && i + 1 < argc) {
      hours = std::atof(argv[++i]);
    } else if (a == "--fast") {
      fast = true;
    } else {
      return Fail("unknown argument '" + a + "'");
    }
  }
  if (lookaheads.empty()) lookaheads = {0.05, 0.1, 0.12, 0.2, 0.4};
  Result<database::Database> db = database::Database::Open(db_path);
  if (!db) return Fail(db.error().ToString());
  Result<audio::Signal> speech = audio::DecodeMono(audio_path);
  if (!speech) return Fail(speech.error().ToString());
  const double rate = speech->sample_rate;
  const auto chunk = static_cast<size_t>(rate / 100.0);
  std::printf("audio %s (%.1f s, %.0f Hz), chunks of %zu samples, %s\n", audio_path.c_str(),
              speech->duration_s(), rate, chunk, fast ? "unpaced" : "real-time pace");
  std::printf("%-10s %-12s %-9s %-9s %-9s %-8s\n", "lookahead", "algorithmic", "p50", "p95", "max",
              "cpu");
  for (double lookahead : lookaheads) {
    synthesis::LiveParams live;
    live.lookahead_s = lookahead;
    Result<synthesis::StreamSynthesizer> s =
        synthesis::StreamSynthesizer::Create(*db, rate, synthesis::SynthesisParams{}, live);
    if (!s) return Fail(s.error().ToString());
    std::vector<Clock::time_point> pushed;  // Per chunk: when it was pushed.
    std::vector<double> latency;
    std::vector<synthesis::StreamPose> poses;
    const Clock::time_point start = Clock::now();
    const double cpu0 = CpuSeconds();
    for (size_t at = 0; at + chunk <= speech->samples.size(); at += chunk) {
      const size_t index = at / chunk;
      if (!fast) {
        std::this_thread::sleep_until(
            start + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(static_cast<double>(index + 1) / 100.0)));
      }
      pushed.push_back(Clock::now());
      Status st = s->Push(std::span<const float>(speech->samples.data() + at, chunk));
      if (!st) return Fail(st.error().ToString());
      poses.clear();
      s->Pull(poses);
      const Clock::time_point now = Clock::now();
      for (const synthesis::StreamPose& p : poses) {
        const auto holding = static_cast<size_t>(p.time_s * 100.0);
        if (holding >= pushed.size()) continue;
        latency.push_back(std::chrono::duration<double>(now - pushed[holding]).count() + 0.01);
      }
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const double cpu = CpuSeconds() - cpu0;
    std::printf("%-10.3f %-12.3f %-9.3f %-9.3f %-9.3f %.2f %%\n", s->lookahead_s(), s->latency_s(),
                Percentile(latency, 50), Percentile(latency, 95), Percentile(latency, 100),
                100.0 * cpu / wall);
  }
  if (hours > 0.0) {
    Result<synthesis::StreamSynthesizer> s =
        synthesis::StreamSynthesizer::Create(*db, rate, synthesis::SynthesisParams{}, {});
    if (!s) return Fail(s.error().ToString());
    const std::vector<float> silence(static_cast<size_t>(10.0 * rate), 0.0f);
    std::vector<synthesis::StreamPose> poses;
    double streamed = 0.0, next_report = 0.0;
    const double cpu0 = CpuSeconds();
    std::printf("hour  memory_bytes  peak_rss_kb  cpu_ms_per_audio_s\n");
    while (streamed < hours * 3600.0) {
      for (const std::vector<float>* part : {&std::as_const(speech->samples), &silence}) {
        for (size_t at = 0; at < part->size(); at += chunk) {
          const size_t n = std::min(chunk, part->size() - at);
          Status st = s->Push(std::span<const float>(part->data() + at, n));
          if (!st) return Fail(st.error().ToString());
          poses.clear();
          s->Pull(poses);
        }
        streamed += static_cast<double>(part->size()) / rate;
      }
      if (streamed >= next_report) {
        std::printf("%-5.2f %-13zu %-12ld %.2f\n", streamed / 3600.0, s->memory_bytes(),
                    PeakRssKb(), 1000.0 * (CpuSeconds() - cpu0) / streamed);
        std::fflush(stdout);
        next_report += 1800.0;
      }
    }
  }
  return 0;
}
