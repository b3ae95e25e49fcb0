// Synthesis against databases of 1x, 10x, 100x and 1000x the shared corpus: the takes are
// analysed once and replicated with varied motion (each copy turned by its own small constant
// rotation, its amplitude scaled by 0.8 - 1.2 and its position shifted), written to a file and
// opened mapped, as `headmotion synth` does. Prints per size: the file size, build and open
// time, synthesis time per minute of audio (analysis, then matching + search + joining) and
// the resident memory after synthesis.
//
//   build/release/bench/synthesis_scale [--factors 1,10,100,1000] [--audio WAV] [--dir DIR]
//
// The audio defaults to the LibriVox clips of Debian's pocketsphinx-testdata, concatenated to
// at least 60 s.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/core/parallel.h"
#include "headmotion/core/random.h"
#include "headmotion/core/text.h"
#include "headmotion/corpus/manifest.h"
#include "headmotion/database/build.h"
#include "headmotion/synthesis/synthesize.h"
#include "synthesis/rotation.h"

namespace {

using namespace headmotion;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Resident set size now (MiB), from /proc/self/status.
double ResidentMiB() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

database::AnalyzedTake Vary(const database::AnalyzedTake& take, int copy) {
  database::AnalyzedTake out = take;
  out.info.id = take.info.id + "#" + std::to_string(copy);
  SplitMix64 rng(static_cast<uint64_t>(copy) * 7919 + 17);
  const Eigen::Quaterniond turn = motion::FromYawPitchRoll(
      {(rng.Uniform() - 0.5) * 0.2, (rng.Uniform() - 0.5) * 0.14, (rng.Uniform() - 0.5) * 0.1});
  const double scale = 0.8 + 0.4 * rng.Uniform();
  const Eigen::Vector3d shift((rng.Uniform() - 0.5) * 0.02, (rng.Uniform() - 0.5) * 0.02, 0.0);
  for (size_t i = 0; i < out.motion.rotations.size(); ++i) {
    const Eigen::Quaterniond q = out.motion.rotations[i];
    out.motion.rotations[i] = turn * synthesis::ExpRotation(scale * synthesis::LogRotation(q));
    if (out.motion.has_translation()) out.motion.translations_m[i] += shift;
  }
  return out;
}

// The input, decoded once: `path`, or the LibriVox clips concatenated to at least 60 s.
Status DecodeInput(const std::string& path, audio::Signal* input) {
  std::vector<std::string> sources;
  if (!path.empty()) {
    sources.push_back(path);
  } else {
    for (const auto& e :
         std::filesystem::directory_iterator("/usr/share/pocketsphinx/test/data/librivox")) {
      if (e.path().extension() == ".wav") sources.push_back(e.path().string());
    }
    std::sort(sources.begin(), sources.end());
  }
  do {
    for (const std::string& s : sources) {
      Result<audio::Signal> sig = audio::DecodeMono(s);
      if (!sig) return sig.error();
      input->sample_rate = sig->sample_rate;
      input->samples.insert(input->samples.end(), sig->samples.begin(), sig->samples.end());
    }
  } while (path.empty() && input->duration_s() < 60.0);
  return Status::Ok();
}

// Opens the database, analyses and synthesises the input; prints takes, segments, open time,
// analysis and synthesis seconds per minute of audio, and the resident memory.
int Measure(const std::string& path, const audio::Signal& input) {
  const double minutes = input.duration_s() / 60.0;
  const Clock::time_point open_start = Clock::now();
  Result<database::Database> db = database::Database::Open(path);
  const double open_ms = 1000.0 * Since(open_start);
  if (!db) {
    std::cerr << db.error().ToString() << "\n";
    return 1;
  }
  const Clock::time_point analysis_start = Clock::now();
  Result<synthesis::InputAnalysis> in = synthesis::AnalyzeInput(input, *db);
  const double analysis_s = Since(analysis_start);
  if (!in) {
    std::cerr << in.error().ToString() << "\n";
    return 1;
  }
  in->duration_s = input.duration_s();
  const Clock::time_point synth_start = Clock::now();
  Result<synthesis::SynthesisResult> r = synthesis::Synthesize(*in, *db, {});
  const double synth_s = Since(synth_start);
  if (!r) {
    std::cerr << r.error().ToString() << "\n";
    return 1;
  }
  std::printf("%7zu %10zu %8.1f %12.3f %12.3f %9.0f\n", db->take_count(), db->segment_count(),
              open_ms, analysis_s / minutes, synth_s / minutes, ResidentMiB());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> factors = {1, 10, 100, 1000};
  std::string audio_path;
  std::string dir = std::filesystem::temp_directory_path().string();
  std::string measure;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--factors") {
      factors.clear();
      for (std::string_view f : Split(argv[i + 1], ','))
        factors.push_back(std::stoi(std::string(f)));
    } else if (flag == "--audio") {
      audio_path = argv[i + 1];
    } else if (flag == "--dir") {
      dir = argv[i + 1];
    } else if (flag == "--measure") {
      measure = argv[i + 1];
    }
  }
  audio::Signal input;
  if (Status decoded = DecodeInput(audio_path, &input); !decoded) {
    std::cerr << decoded.error().ToString() << "\n";
    return 1;
  }
  if (!measure.empty()) return Measure(measure, input);
  Result<corpus::Manifest> manifest =
      corpus::ReadManifest(std::string(HEADMOTION_SHARED_DIR) + "/corpus/manifest.json");
  if (!manifest) {
    std::cerr << manifest.error().ToString() << "\n";
    return 1;
  }
  const database::BuildParams params;
  const std::vector<const corpus::Take*> primary = manifest->PrimaryTakes();
  std::vector<std::optional<Result<database::AnalyzedTake>>> analyzed(primary.size());
  ParallelFor(primary.size(), 0, [&](size_t i) {
    analyzed[i] = database::AnalyzeTake(*manifest, *primary[i], params);
  });
  std::vector<database::AnalyzedTake> base;
  for (auto& a : analyzed) {
    if (!*a) {
      std::cerr << a->error().ToString() << "\n";
      return 1;
    }
    base.push_back(std::move(**a));
  }
  analyzed.clear();

  std::printf("input: %.1f s of speech; corpus: %zu takes\n", input.duration_s(), base.size());
  std::printf("%7s %9s %8s %7s %10s %8s %12s %12s %9s\n", "factor", "file MiB", "build s", "takes",
              "segments", "open ms", "analysis s/m", "synth s/m", "RSS MiB");
  for (int factor : factors) {
    const std::string path = dir + "/headmotion_scale_" + std::to_string(factor) + ".hmdb";
    const Clock::time_point build_start = Clock::now();
    {
      std::vector<database::AnalyzedTake> copies;
      copies.reserve(base.size() * static_cast<size_t>(std::max(0, factor - 1)));
      for (int c = 1; c < factor; ++c) {
        for (const database::AnalyzedTake& t : base) copies.push_back(Vary(t, c));
      }
      std::vector<const database::AnalyzedTake*> takes;
      for (const database::AnalyzedTake& t : base) takes.push_back(&t);
      for (const database::AnalyzedTake& t : copies) takes.push_back(&t);
      Result<database::Database> built =
          database::AssembleDatabaseFile(takes, params, {"scale", ""}, path);
      if (!built) {
        std::cerr << built.error().ToString() << "\n";
        return 1;
      }
    }
    const double build_s = Since(build_start);
    // Opening and synthesis run in a fresh process, so that its memory is theirs alone.
    std::string command = std::string(argv[0]) + " --measure " + path;
    if (!audio_path.empty()) command += " --audio " + audio_path;
    FILE* child = popen(command.c_str(), "r");
    char line[512] = {};
    const bool got = child != nullptr && std::fgets(line, sizeof line, child) != nullptr;
    if (child != nullptr) pclose(child);
    if (!got) {
      std::cerr << "measurement failed for " << path << "\n";
      return 1;
    }
    std::printf("%7d %9.1f %8.1f %s", factor,
                static_cast<double>(std::filesystem::file_size(path)) / (1024.0 * 1024.0), build_s,
                line);
    std::fflush(stdout);
    std::filesystem::remove(path);
  }
  return 0;
}
