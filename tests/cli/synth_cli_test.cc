// The `headmotion synth` contract (the main job), through the built binary and the built-in
// default database.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headmotion/archive/archive.h"
#include "headmotion/database/database.h"
#include "headmotion/motion/import.h"
#include "support/test_audio.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::RunCli;
using testing::TempDir;

const char* const kLibriVox = testing::kLibriVoxClip;

class SynthCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(HEADMOTION_DEFAULT_DB_FILE)) GTEST_SKIP() << "default database not built";
    if (!fs::exists(kLibriVox)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
    dir_ = TempDir();
  }
  double AudioSeconds(const std::string& path) {
    SF_INFO info{};
    SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
    EXPECT_NE(f, nullptr);
    sf_close(f);
    return static_cast<double>(info.frames) / info.samplerate;
  }
  fs::path dir_;
};

TEST_F(SynthCliTest, WritesEveryFormatCoveringTheAudio) {
  const double audio_s = AudioSeconds(kLibriVox);
  for (const char* ext : {"bvh", "csv", "json", "gltf", "glb"}) {
    const std::string out = (dir_ / (std::string("out.") + ext)).string();
    testing::CommandResult r = RunCli({"synth", kLibriVox, "-o", out});
    ASSERT_EQ(r.exit_code, 0) << ext << ": " << r.err;
    Result<motion::HeadTrack> back = motion::ImportHeadTrack(out, {});
    ASSERT_TRUE(back.ok()) << ext << ": " << back.error().ToString();
    EXPECT_NEAR(back->fps, 30.0, 1e-9) << ext;
    EXPECT_NEAR(back->duration_s(), audio_s, 1.0 / 30.0) << ext;
    double max_angle = 0.0;
    for (const auto& q : back->rotations) {
      ASSERT_NEAR(q.norm(), 1.0, 1e-6);
      max_angle = std::max(max_angle, 2.0 * std::acos(std::min(1.0, std::abs(q.w()))));
    }
    EXPECT_GT(max_angle, 0.01) << ext;  // It moves,
    EXPECT_LT(max_angle, 0.8) << ext;   // within a head's range.
  }
  const std::string csv = ReadFile(dir_ / "out.csv");
  EXPECT_EQ(csv.rfind("time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg", 0), 0u);
}

TEST_F(SynthCliTest, SameSeedSameBytesOtherSeedOtherMotion) {
  auto run = [&](const std::string& name, const std::string& seed) {
    const std::string out = (dir_ / name).string();
    testing::CommandResult r = RunCli({"synth", kLibriVox, "-o", out, "--seed", seed});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return ReadFile(out);
  };
  const std::string a = run("a.bvh", "3"), b = run("b.bvh", "3"), c = run("c.bvh", "4");
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // --variants K: K files in the output folder, the first being seed S.
  const fs::path variants = dir_ / "variants";
  testing::CommandResult r =
      RunCli({"synth", kLibriVox, "-o", variants.string(), "--seed", "3", "--variants", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string stem = fs::path(kLibriVox).stem().string();
  for (int k = 1; k <= 3; ++k) {
    EXPECT_TRUE(fs::exists(variants / (stem + "-" + std::to_string(k) + ".bvh"))) << k;
  }
  EXPECT_EQ(ReadFile(variants / (stem + "-1.bvh")), a);
}

TEST_F(SynthCliTest, StillIntensityAndNoTranslation) {
  const std::string still = (dir_ / "still.csv").string();
  ASSERT_EQ(RunCli({"synth", kLibriVox, "-o", still, "--still"}).exit_code, 0);
  Result<motion::HeadTrack> s = motion::ImportHeadTrack(still, {});
  ASSERT_TRUE(s.ok());
  for (const auto& q : s->rotations) ASSERT_EQ(q.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  const std::string one = (dir_ / "one.csv").string(), two = (dir_ / "two.csv").string();
  ASSERT_EQ(RunCli({"synth", kLibriVox, "-o", one}).exit_code, 0);
  ASSERT_EQ(
      RunCli({"synth", kLibriVox, "-o", two, "--intensity", "2", "--no-translation"}).exit_code, 0);
  Result<motion::HeadTrack> a = motion::ImportHeadTrack(one, {});
  Result<motion::HeadTrack> b = motion::ImportHeadTrack(two, {});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_FALSE(b->has_translation());
  ASSERT_EQ(a->size(), b->size());
  for (int64_t i = 0; i < a->size(); i += 7) {
    const Eigen::AngleAxisd x(a->rotations[i]), y(b->rotations[i]);
    EXPECT_NEAR(y.angle(), std::min(2.0 * x.angle(), 2.0 * M_PI - 2.0 * x.angle()), 1e-6);
  }
}

TEST_F(SynthCliTest, ExplainNamesTheDatabaseSegmentsAndCosts) {
  const std::string out = (dir_ / "e.bvh").string(), explain = (dir_ / "e.json").string();
  testing::CommandResult r = RunCli({"synth", kLibriVox, "-o", out, "--explain", explain});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json doc = nlohmann::json::parse(ReadFile(explain));
  EXPECT_EQ(doc["format"], "headmotion-explanation");
  ASSERT_GT(doc["segments"].size(), 5u);
  for (const auto& s : doc["segments"]) {
    EXPECT_FALSE(s["database"]["take"].get<std::string>().empty());
    EXPECT_LT(s["database"]["begin_s"].get<double>(), s["database"]["end_s"].get<double>());
    EXPECT_TRUE(s["segment_cost"].contains("pdist"));
    EXPECT_TRUE(s["transition_cost"].contains("consecutive"));
  }
  EXPECT_NE(doc["database"].get<std::string>().find("default.hmdb"), std::string::npos);
}

// Over ten minutes of speech is synthesised and written in parts.
TEST_F(SynthCliTest, LongRecordingsAreWrittenInParts) {
  SF_INFO info{};
  SNDFILE* in = sf_open(kLibriVox, SFM_READ, &info);
  ASSERT_NE(in, nullptr);
  std::vector<float> clip(static_cast<size_t>(info.frames * info.channels));
  ASSERT_EQ(sf_readf_float(in, clip.data(), info.frames), info.frames);
  sf_close(in);
  std::vector<float> speech;
  while (speech.size() < static_cast<size_t>(610 * info.samplerate * info.channels)) {
    speech.insert(speech.end(), clip.begin(), clip.end());
  }
  const std::string wav = (dir_ / "long.wav").string();
  ASSERT_TRUE(testing::WriteAudio(wav, speech, info.samplerate, info.channels,
                                  SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  const double audio_s = AudioSeconds(wav);
  for (const char* ext : {"bvh", "csv"}) {
    const std::string out = (dir_ / (std::string("long.") + ext)).string();
    const std::string explain = (dir_ / (std::string("long-") + ext + ".json")).string();
    testing::CommandResult r = RunCli({"synth", wav, "-o", out, "--explain", explain});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Result<motion::HeadTrack> back = motion::ImportHeadTrack(out, {});
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_NEAR(back->duration_s(), audio_s, 1.0 / 30.0) << ext;
    nlohmann::json doc = nlohmann::json::parse(ReadFile(explain));
    // Parts of about 300 s (synthesis::PartParams), cut in pauses without a jump.
    ASSERT_GE(doc["part_cuts_s"].size(), 1u) << ext;
    double previous = 0.0;
    for (const auto& c : doc["part_cuts_s"]) {
      const double cut = c.get<double>();
      EXPECT_NEAR(cut - previous, 300.0, 30.0) << ext;
      previous = cut;
      const auto at = static_cast<size_t>(std::ceil(cut * 30.0));
      EXPECT_LT(back->rotations[at].angularDistance(back->rotations[at - 1]), 0.02) << ext;
    }
    EXPECT_GT(doc["segments"].size(), 500u);
  }
}

TEST_F(SynthCliTest, BatchSkipsABadFileAndKeepsTheOthers) {
  const fs::path in = dir_ / "in";
  fs::create_directories(in);
  fs::copy_file(kLibriVox, in / "a.wav");
  fs::copy_file(kLibriVox, in / "b.wav");
  testing::WriteFile(in / "broken.wav", "RIFF this is not a wave file");
  const fs::path out = dir_ / "out";
  testing::CommandResult r = RunCli({"synth", in.string(), "-o", out.string(), "--format", "glb",
                                     "--explain", (dir_ / "why").string(), "-j", "2"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(fs::exists(out / "a.glb"));
  EXPECT_TRUE(fs::exists(out / "b.glb"));
  EXPECT_TRUE(fs::exists(dir_ / "why" / "a.explain.json"));
  EXPECT_FALSE(fs::exists(out / "broken.glb"));
  EXPECT_NE(r.err.find("broken.wav"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.out.find("wrote 2 of 3"), std::string::npos) << r.out;
}

TEST_F(SynthCliTest, SeveralInputsInParallelGiveTheBytesOfEachAlone) {
  // The inputs of one run share the database and its stage-1 index across the jobs; every file
  // must come out exactly as when its input is synthesised on its own.
  const std::vector<std::string> inputs = {
      kLibriVox,
      "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0880.wav",
      "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0890.wav"};
  for (const std::string& in : inputs) {
    if (!fs::exists(in)) GTEST_SKIP() << in << " not installed";
  }
  const fs::path batch = dir_ / "batch", why = dir_ / "why";
  std::vector<std::string> args = {"synth"};
  args.insert(args.end(), inputs.begin(), inputs.end());
  args.insert(args.end(), {"-o", batch.string(), "--explain", why.string(), "--seed", "2", "-j",
                           "2", "--quiet"});
  testing::CommandResult r = RunCli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& in : inputs) {
    const std::string stem = fs::path(in).stem().string();
    const std::string out = (dir_ / (stem + ".bvh")).string();
    const std::string explain = (dir_ / (stem + ".json")).string();
    testing::CommandResult one =
        RunCli({"synth", in, "-o", out, "--explain", explain, "--seed", "2"});
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const std::string alone = ReadFile(out);
    EXPECT_FALSE(alone.empty()) << stem;
    EXPECT_EQ(ReadFile(batch / (stem + ".bvh")), alone) << stem;
    EXPECT_EQ(ReadFile(why / (stem + ".explain.json")), ReadFile(explain)) << stem;
  }
}

TEST_F(SynthCliTest, OneInputGivesTheSameBytesOnAnyNumberOfThreads) {
  // A single input's pitch analysis runs on every thread --jobs allows; the motion and the
  // explanation must not depend on how many.
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  const std::string audio = testing::SharedPath("corpus/beat2/2_scott_0_1_1.wav");
  std::string motion, explain;
  for (const char* jobs : {"1", "2", "3"}) {
    const std::string out = (dir_ / (std::string("threads-") + jobs + ".bvh")).string();
    const std::string why = (dir_ / (std::string("threads-") + jobs + ".json")).string();
    testing::CommandResult r = RunCli({"synth", audio, "-o", out, "--explain", why, "-j", jobs});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    if (motion.empty()) {
      motion = ReadFile(out);
      explain = ReadFile(why);
      EXPECT_FALSE(motion.empty());
    } else {
      EXPECT_EQ(ReadFile(out), motion) << "-j " << jobs;
      EXPECT_EQ(ReadFile(why), explain) << "-j " << jobs;
    }
  }
}

TEST_F(SynthCliTest, SilenceAndShortAudio) {
  // Silence: idle motion of the right length, with a warning.
  const std::string silence = (dir_ / "silence.wav").string();
  ASSERT_TRUE(testing::WriteAudio(silence, std::vector<float>(16000 * 3, 0.0F), 16000, 1,
                                  SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  const std::string out = (dir_ / "silence.csv").string();
  testing::CommandResult r = RunCli({"synth", silence, "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no voiced speech"), std::string::npos) << r.err;
  Result<motion::HeadTrack> t = motion::ImportHeadTrack(out, {});
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR(t->duration_s(), 3.0, 1.0 / 30.0);
  // 10 ms: too short to analyse: one line, no file.
  const std::string tiny = (dir_ / "tiny.wav").string();
  ASSERT_TRUE(testing::WriteAudio(tiny, std::vector<float>(160, 0.1F), 16000, 1,
                                  SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  testing::CommandResult s = RunCli({"synth", tiny, "-o", (dir_ / "tiny.bvh").string()});
  EXPECT_NE(s.exit_code, 0);
  EXPECT_NE(s.err.find("tiny.wav"), std::string::npos) << s.err;
  EXPECT_EQ(std::count(s.err.begin(), s.err.end(), '\n'), 1) << s.err;
  EXPECT_FALSE(fs::exists(dir_ / "tiny.bvh"));
}

TEST_F(SynthCliTest, BadOutputsAndDatabasesGiveOneLineAndNoFile) {
  struct Case {
    std::vector<std::string> args;
    const char* expected;
  };
  const std::string newer = (dir_ / "newer.hmdb").string();
  archive::ArchiveWriter w(database::kMagic, database::kFormatVersion + 1);
  ASSERT_TRUE(w.AddText("build", "{}").ok());
  ASSERT_TRUE(w.Write(newer).ok());
  testing::WriteFile(dir_ / "junk.hmdb", "not a database");
  const std::vector<Case> cases = {
      {{"synth", kLibriVox, "-o", (dir_ / "x.mp3").string()}, ".mp3"},
      {{"synth", kLibriVox, "-o", (dir_ / "no" / "such" / "x.bvh").string()}, "x.bvh"},
      {{"synth", kLibriVox, "-o", (dir_ / "x.bvh").string(), "--db", newer}, "version"},
      {{"synth", kLibriVox, "-o", (dir_ / "x.bvh").string(), "--db", (dir_ / "junk.hmdb").string()},
       "junk.hmdb"},
      {{"synth", (dir_ / "missing.wav").string(), "-o", (dir_ / "x.bvh").string()}, "missing.wav"},
      {{"synth", kLibriVox, "-o", (dir_ / "x.bvh").string(), "--fps", "0"}, "fps"},
      {{"synth", kLibriVox, "-o", (dir_ / "x.bvh").string(), "--intensity", "-1"}, "intensity"},
  };
  for (const Case& c : cases) {
    testing::CommandResult r = RunCli(c.args);
    EXPECT_NE(r.exit_code, 0) << c.expected;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.bvh"));
  EXPECT_FALSE(fs::exists(dir_ / "x.mp3"));
}

// Pipes: audio from standard input ("-": a file in any format libsndfile reads, or raw PCM
// with --rate and --sample-format), motion to standard output ("-o -" in --format), the same
// bytes as from and to files.
TEST_F(SynthCliTest, StandardInputAndOutputGiveTheBytesOfFiles) {
  // One set of 16-bit samples, as a WAV file and as headerless little-endian PCM.
  SF_INFO info{};
  SNDFILE* in = sf_open(kLibriVox, SFM_READ, &info);
  ASSERT_NE(in, nullptr);
  std::vector<int16_t> pcm(static_cast<size_t>(info.frames * info.channels));
  ASSERT_EQ(sf_readf_short(in, pcm.data(), info.frames), info.frames);
  sf_close(in);
  std::vector<int16_t> mono(static_cast<size_t>(info.frames));
  for (size_t i = 0; i < mono.size(); ++i) mono[i] = pcm[i * static_cast<size_t>(info.channels)];
  const std::string wav = (dir_ / "speech.wav").string();
  SF_INFO out_info{};
  out_info.samplerate = info.samplerate;
  out_info.channels = 1;
  out_info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* out = sf_open(wav.c_str(), SFM_WRITE, &out_info);
  ASSERT_NE(out, nullptr);
  ASSERT_EQ(sf_writef_short(out, mono.data(), info.frames), info.frames);
  sf_close(out);
  const fs::path raw = dir_ / "speech.s16le";
  testing::WriteFile(
      raw, std::string(reinterpret_cast<const char*>(mono.data()), mono.size() * sizeof(int16_t)));
  const std::string rate = std::to_string(info.samplerate);

  const std::string reference = (dir_ / "reference.csv").string();
  testing::CommandResult r = RunCli({"synth", wav, "-o", reference});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // One summary line per file written; none with --quiet.
  EXPECT_NE(r.out.find(" -> " + reference + ": "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" frames, "), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_TRUE(RunCli({"synth", wav, "-o", reference, "-q"}).out.empty());

  // The WAV through a pipe, the motion to standard output: no summary line mixed in.
  r = testing::RunCliWithInput({"synth", "-", "-o", "-", "--format", "csv"}, wav);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, ReadFile(reference));
  // Raw PCM from standard input into a file.
  const std::string from_raw = (dir_ / "raw.csv").string();
  r = testing::RunCliWithInput({"synth", "-", "--rate", rate, "-o", from_raw}, raw.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadFile(from_raw), ReadFile(reference));
  // BVH to standard output as it is written to a file.
  const std::string bvh = (dir_ / "reference.bvh").string();
  ASSERT_EQ(RunCli({"synth", wav, "-o", bvh}).exit_code, 0);
  r = testing::RunCliWithInput(
      {"synth", "-", "--rate", rate, "--sample-format", "s16le", "-o", "-"}, raw.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, ReadFile(bvh));
  // Variants of standard input are called stdin-<k>.
  r = testing::RunCliWithInput(
      {"synth", "-", "--rate", rate, "--variants", "2", "-o", (dir_ / "variants").string()},
      raw.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "variants" / "stdin-1.bvh"));
  EXPECT_TRUE(fs::exists(dir_ / "variants" / "stdin-2.bvh"));

  // What cannot work is refused with one line before any output.
  testing::WriteFile(dir_ / "odd.s16le", std::string(1001, '\0'));
  struct Case {
    std::vector<std::string> args;
    std::string input;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {{"synth", "-"}, wav, "name the output with -o"},
      {{"synth", wav, "--rate", "16000", "-o", (dir_ / "x.bvh").string()},
       wav,
       "raw PCM on standard input"},
      {{"synth", "-", "-o", "-", "--format", "glb"}, wav, "binary .glb"},
      {{"synth", wav, wav, "-o", "-"}, wav, "one input"},
      {{"synth", "-", "--rate", "16000", "-o", (dir_ / "x.bvh").string()},
       (dir_ / "odd.s16le").string(),
       "not a whole number of 2-byte frames"},
      {{"synth", "-", "--sample-format", "u8", "-o", (dir_ / "x.bvh").string()}, wav, "u8"},
  };
  for (const Case& c : cases) {
    r = testing::RunCliWithInput(c.args, c.input);
    EXPECT_NE(r.exit_code, 0) << c.expected;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.expected << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << c.expected << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.bvh"));
}

// --format livelink-csv: Live Link Face's CSV, whatever the extension, read back by the ARKit
// importer as the motion `synth` writes as a head-track CSV; in batch mode named STEM.csv.
TEST_F(SynthCliTest, LiveLinkCsvCarriesTheSynthesisedHeadRotation) {
  const fs::path dir = dir_;
  const std::string reference = (dir / "speech.csv").string();
  ASSERT_EQ(RunCli({"synth", kLibriVox, "-o", reference}).exit_code, 0);
  const std::string livelink = (dir / "speech.txt").string();
  testing::CommandResult r =
      RunCli({"synth", kLibriVox, "--format", "livelink-csv", "-o", livelink});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadFile(livelink).rfind("Timecode,BlendShapeCount,EyeBlinkLeft,", 0), 0u);
  motion::ImportOptions arkit;
  arkit.format = motion::MotionFormat::kArkitCsv;
  Result<motion::HeadTrack> back = motion::ImportHeadTrack(livelink, arkit);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  Result<motion::HeadTrack> expected = motion::ImportHeadTrack(reference, motion::ImportOptions{});
  ASSERT_TRUE(expected.ok());
  ASSERT_EQ(back->size(), expected->size());
  EXPECT_DOUBLE_EQ(back->fps, 30.0);
  for (int64_t i = 0; i < back->size(); ++i) {
    EXPECT_LT(back->rotations[i].angularDistance(expected->rotations[i]), 1e-7) << i;
  }
  const fs::path batch = dir / "batch";
  r = RunCli({"synth", kLibriVox, "--variants", "2", "--format", "livelink-csv", "-o",
              batch.string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string stem = fs::path(kLibriVox).stem().string();
  EXPECT_EQ(ReadFile(batch / (stem + "-1.csv")).rfind("Timecode,", 0), 0u);
  EXPECT_TRUE(fs::exists(batch / (stem + "-2.csv")));
}

}  // namespace
}  // namespace headmotion
