#include "headmotion/corpus/manifest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "headmotion/motion/formats/npz/npy.h"
#include "support/test_support.h"

namespace headmotion::corpus {
namespace {

using headmotion::testing::HaveShared;
using headmotion::testing::ReadFile;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;

constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::string ManifestText(const std::string& takes) {
  return R"({"format": "headmotion-corpus", "version": 1, "takes": [)" + takes + "]}";
}

const char* const kTake = R"({"id": "a", "speaker": "s", "audio": "a.wav", "motion": "a.npz",
  "motion_format": "smplx-npz"})";

TEST(ManifestTest, ParsesEveryField) {
  std::string text = ManifestText(R"(
    {"id": "t1", "speaker": "alice", "capture": "optical", "audio": "audio/t1.wav",
     "motion": "motion/t1.bvh", "motion_format": "bvh",
     "options": {"fps": 120, "reference": "Spine3", "head": "Head", "frame_time": 0.0083,
                 "markers": ["LFHD", "RFHD"], "min_confidence": 0.5},
     "audio_offset_s": -0.125, "license": "CC0", "source": "here", "frames": 10,
     "audio_s": 1.5, "style": ["calm", "zeggs:Relaxed"]},
    {"id": "t2", "speaker": "alice", "audio": "/abs/t2.wav", "motion": "t2.mat",
     "motion_format": "3dmm-mat", "duplicate_of": "t1",
     "options": {"variable": "pose", "angle_columns": [3, 6], "translation_columns": [0, 3]},
     "style": "angry"}
  )");
  Result<Manifest> m = ParseManifest(text, "/data/corpus/manifest.json");
  ASSERT_TRUE(m) << m.error().ToString();
  EXPECT_EQ(m->folder, "/data/corpus");
  ASSERT_EQ(m->takes.size(), 2u);
  const Take& t1 = m->takes[0];
  EXPECT_EQ(t1.id, "t1");
  EXPECT_EQ(t1.speaker, "alice");
  EXPECT_EQ(t1.capture, "optical");
  EXPECT_EQ(t1.audio_path, "/data/corpus/audio/t1.wav");
  EXPECT_EQ(t1.motion_path, "/data/corpus/motion/t1.bvh");
  EXPECT_EQ(t1.motion_format, motion::MotionFormat::kBvh);
  EXPECT_EQ(t1.options.format, motion::MotionFormat::kBvh);
  EXPECT_EQ(*t1.options.fps, 120.0);
  EXPECT_EQ(t1.options.reference, "Spine3");
  EXPECT_EQ(t1.options.head, "Head");
  EXPECT_DOUBLE_EQ(*t1.options.frame_time_s, 0.0083);
  EXPECT_EQ(t1.options.markers, (std::vector<std::string>{"LFHD", "RFHD"}));
  EXPECT_EQ(t1.options.min_confidence, 0.5);
  EXPECT_EQ(t1.audio_offset_s, -0.125);
  EXPECT_EQ(t1.license, "CC0");
  EXPECT_EQ(t1.source, "here");
  EXPECT_EQ(*t1.frames, 10);
  EXPECT_EQ(*t1.audio_s, 1.5);
  EXPECT_EQ(t1.style, (std::vector<std::string>{"calm", "zeggs:Relaxed"}));
  const Take& t2 = m->takes[1];
  EXPECT_EQ(t2.audio_path, "/abs/t2.wav");
  EXPECT_EQ(t2.duplicate_of, "t1");
  EXPECT_EQ(t2.options.mat_variable, "pose");
  EXPECT_EQ(t2.options.angle_columns_begin, 3);
  EXPECT_EQ(t2.options.translation_columns_begin, 0);
  EXPECT_FALSE(t2.frames);
  EXPECT_EQ(t2.style, (std::vector<std::string>{"angry"}));
  EXPECT_EQ(t2.FieldPath("motion"), "takes[1].motion");
  EXPECT_EQ(m->Find("t2"), &m->takes[1]);
  EXPECT_EQ(m->Find("t3"), nullptr);
  ASSERT_EQ(m->PrimaryTakes().size(), 1u);
  EXPECT_EQ(m->PrimaryTakes()[0]->id, "t1");
  // Relative manifest paths resolve against their own folder.
  Result<Manifest> rel = ParseManifest(ManifestText(kTake), "manifest.json");
  ASSERT_TRUE(rel);
  EXPECT_EQ(rel->takes[0].audio_path, "a.wav");
}

// One case per way a manifest can be wrong, each naming the field.
TEST(ManifestTest, InvalidManifestsFailWithFieldPaths) {
  auto take = [](const std::string& fields) {
    return ManifestText(R"({"id": "a", "speaker": "s", "audio": "a.wav", "motion": "a.npz", )" +
                        fields + "}");
  };
  struct Case {
    std::string name;
    std::string text;
    std::string location;
    std::string message;
    ErrorCode code = ErrorCode::kFormat;
  };
  std::vector<Case> cases = {
      {"not json", "{\"format\": \"headmotion-corpus\",\n  \"version\": 1,,}", "line 2, column 16",
       "JSON syntax error"},
      {"truncated", ManifestText(kTake).substr(0, 40), "line 1, column 41", "JSON syntax error"},
      {"number beyond double range", "{\"format\": \"headmotion-corpus\",\n \"version\": 2e999}",
       "line 2, column 13", "number overflow"},
      {"nested too deep", std::string(70, '[') + std::string(70, ']'), "line 1, column 65",
       "nests deeper than 64"},
      {"array", "[]", "", "top level"},
      {"duplicate key",
       R"({"format": "headmotion-corpus", "format": "x", "version": 1, "takes": []})",
       "line 1, column 33", "key 'format' appears twice"},
      {"no format", R"({"version": 1, "takes": []})", "format", "missing"},
      {"other format", R"({"format": "bvh-list", "version": 1, "takes": []})", "format",
       "not a headmotion corpus manifest"},
      {"newer version", R"({"format": "headmotion-corpus", "version": 2, "takes": []})", "version",
       "newer than this reader", ErrorCode::kUnsupported},
      {"version zero", R"({"format": "headmotion-corpus", "version": 0, "takes": []})", "version",
       "start at 1"},
      {"version string", R"({"format": "headmotion-corpus", "version": "1", "takes": []})",
       "version", "expected an integer, found a string"},
      {"unknown top field", R"({"format": "headmotion-corpus", "version": 1, "takes": [], "x": 1})",
       "x", "unknown field"},
      {"no takes", R"({"format": "headmotion-corpus", "version": 1})", "takes", "missing"},
      {"takes object", R"({"format": "headmotion-corpus", "version": 1, "takes": {}})", "takes",
       "expected an array, found an object"},
      {"take not object", ManifestText("3"), "takes[0]", "expected an object, found a number"},
      {"style number", take(R"("motion_format": "bvh", "style": 3)"), "takes[0].style",
       "expected a string or an array of strings, found a number"},
      {"style empty", take(R"("motion_format": "bvh", "style": ["calm", " "])"),
       "takes[0].style[1]", "must not be empty"},
      {"style comma", take(R"("motion_format": "bvh", "style": "calm,busy")"), "takes[0].style",
       "style tags use letters"},
      {"style twice", take(R"("motion_format": "bvh", "style": ["calm", "calm"])"),
       "takes[0].style[1]", "given twice"},
      {"missing id", ManifestText(R"({"speaker": "s", "audio": "a", "motion": "m",
         "motion_format": "bvh"})"),
       "takes[0].id", "required field is missing"},
      {"missing motion_format", take(R"("capture": "x")"), "takes[0].motion_format",
       "required field is missing"},
      {"id number", ManifestText(R"({"id": 7, "speaker": "s", "audio": "a", "motion": "m",
         "motion_format": "bvh"})"),
       "takes[0].id", "expected a string, found a number"},
      {"id characters", ManifestText(R"({"id": "a b", "speaker": "s", "audio": "a", "motion": "m",
         "motion_format": "bvh"})"),
       "takes[0].id", "letters, digits"},
      {"empty audio", ManifestText(R"({"id": "a", "speaker": "s", "audio": " ", "motion": "m",
         "motion_format": "bvh"})"),
       "takes[0].audio", "must not be empty"},
      {"unknown format", take(R"("motion_format": "bvh2")"), "takes[0].motion_format",
       "unknown motion format 'bvh2'"},
      {"unknown take field", take(R"("motion_format": "bvh", "mood": "happy")"), "takes[0].mood",
       "unknown field"},
      {"options not object", take(R"("motion_format": "bvh", "options": [])"), "takes[0].options",
       "expected an object"},
      {"unknown option", take(R"("motion_format": "bvh", "options": {"refrence": "Spine"})"),
       "takes[0].options.refrence", "unknown option"},
      {"negative fps", take(R"("motion_format": "bvh", "options": {"fps": -30})"),
       "takes[0].options.fps", "must be positive"},
      {"fps string", take(R"("motion_format": "bvh", "options": {"fps": "30"})"),
       "takes[0].options.fps", "expected a number, found a string"},
      {"angle columns",
       take(R"("motion_format": "3dmm-mat", "options": {"angle_columns": [224, 226]})"),
       "takes[0].options.angle_columns", "[begin, begin + 3]"},
      {"angle column type",
       take(R"("motion_format": "3dmm-mat", "options": {"angle_columns": [1.5, 4]})"),
       "takes[0].options.angle_columns[0]", "expected an integer"},
      {"markers", take(R"("motion_format": "c3d", "options": {"markers": ["LFHD", 3]})"),
       "takes[0].options.markers[1]", "expected a string"},
      {"min_confidence",
       take(R"("motion_format": "openface-csv", "options": {"min_confidence": 2})"),
       "takes[0].options.min_confidence", "[0, 1]"},
      {"frames zero", take(R"("motion_format": "bvh", "frames": 0)"), "takes[0].frames",
       "must be positive"},
      {"offset string", take(R"("motion_format": "bvh", "audio_offset_s": "0.1")"),
       "takes[0].audio_offset_s", "expected a number"},
      {"duplicate id", ManifestText(std::string(kTake) + "," + kTake), "takes[1].id",
       "already used by takes[0]"},
      {"duplicate_of unknown", take(R"("motion_format": "bvh", "duplicate_of": "zz")"),
       "takes[0].duplicate_of", "'zz', which is not a take id"},
      {"duplicate_of self", take(R"("motion_format": "bvh", "duplicate_of": "a")"),
       "takes[0].duplicate_of", "cannot duplicate itself"},
  };
  for (const Case& c : cases) {
    Result<Manifest> m = ParseManifest(c.text, "m.json");
    ASSERT_FALSE(m) << c.name;
    EXPECT_EQ(m.error().file, "m.json") << c.name;
    EXPECT_EQ(m.error().code, c.code) << c.name;
    EXPECT_EQ(m.error().location, c.location) << c.name << ": " << m.error().ToString();
    EXPECT_NE(m.error().message.find(c.message), std::string::npos)
        << c.name << ": " << m.error().ToString();
  }
}

TEST(ManifestTest, TruncatedAndCorruptTextNeverCrashes) {
  std::string text = ManifestText(std::string(kTake) + R"(, {"id": "b", "speaker": "s",
    "audio": "b.wav", "motion": "b.mat", "motion_format": "3dmm-mat", "duplicate_of": "a",
    "options": {"fps": 30, "angle_columns": [224, 227], "markers": ["X"]}})");
  ASSERT_TRUE(ParseManifest(text, "m.json"));
  for (size_t n = 0; n < text.size(); ++n) {
    Result<Manifest> m = ParseManifest(std::string_view(text).substr(0, n), "m.json");
    ASSERT_FALSE(m) << n;
    EXPECT_FALSE(m.error().message.empty());
  }
  for (size_t i = 0; i < text.size(); ++i) {
    for (char c : {'"', '}', ']', ',', '0', 'x', '\0'}) {
      std::string bad = text;
      bad[i] = c;
      Result<Manifest> m = ParseManifest(bad, "m.json");
      if (m) {
        for (const Take& t : m->takes) EXPECT_FALSE(t.id.empty());
      }
    }
  }
}

// A take on disk: the synthetic SMPL-X archive with an audio offset and a frame count.
TEST(ManifestTest, ImportTakeMotionAppliesOffsetAndChecksFrames) {
  auto dir = TempDir();
  std::vector<float> poses(3 * 165, 0.0f);
  poses[2 * 165 + 12 * 3] = 0.2f;  // neck nods in frame 2
  Result<std::string> npz =
      motion::EncodeNpz({{"poses.npy", motion::EncodeNpyFloat32({3, 165}, poses)},
                         {"mocap_frame_rate.npy", motion::EncodeNpyInt32({}, {30})}});
  ASSERT_TRUE(npz);
  WriteFile(dir / "take.npz", *npz);
  WriteFile(dir / "take.wav", "RIFF");
  std::string text = ManifestText(R"(
    {"id": "a", "speaker": "s", "audio": "take.wav", "motion": "take.npz",
     "motion_format": "smplx-npz", "audio_offset_s": 0.25, "frames": 3},
    {"id": "b", "speaker": "s", "audio": "take.wav", "motion": "take.npz",
     "motion_format": "smplx-npz", "frames": 4, "options": {"fps": 60}},
    {"id": "c", "speaker": "s", "audio": "none.wav", "motion": "take.npz",
     "motion_format": "smplx-npz"})");
  WriteFile(dir / "manifest.json", text);
  const std::string path = (dir / "manifest.json").string();
  Result<Manifest> m = ReadManifest(path);
  ASSERT_TRUE(m) << m.error().ToString();

  Result<motion::HeadTrack> a = ImportTakeMotion(*m, m->takes[0]);
  ASSERT_TRUE(a) << a.error().ToString();
  EXPECT_EQ(a->start_time_s, 0.25);  // frame 0 plays 0.25 s into the audio
  EXPECT_DOUBLE_EQ(a->time_s(3), 0.35);
  EXPECT_NEAR(motion::ToYawPitchRoll(a->rotations[2]).pitch, 0.2, 1e-6);

  Result<motion::HeadTrack> b = ImportTakeMotion(*m, m->takes[1]);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().file, path);
  EXPECT_EQ(b.error().location, "takes[1].frames");
  EXPECT_NE(b.error().message.find("expects 4 frames"), std::string::npos);

  Status files = CheckTakeFiles(*m);
  ASSERT_FALSE(files.ok());
  EXPECT_EQ(files.error().location, "takes[2].audio");

  Result<Manifest> missing = ReadManifest((dir / "none.json").string());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

struct AxisStats {
  double mean[3] = {0, 0, 0};
  double std[3] = {0, 0, 0};
};

AxisStats Stats(const motion::HeadTrack& t) {
  AxisStats s;
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  int n = 0;
  for (int64_t i = 0; i < t.size(); ++i) {
    if (!t.is_valid(i)) continue;
    motion::YawPitchRoll a = motion::ToYawPitchRoll(t.rotations[static_cast<size_t>(i)]);
    double v[3] = {a.yaw * kDeg, a.pitch * kDeg, a.roll * kDeg};
    for (int k = 0; k < 3; ++k) {
      sum[k] += v[k];
      sq[k] += v[k] * v[k];
    }
    ++n;
  }
  for (int k = 0; k < 3; ++k) {
    s.mean[k] = sum[k] / n;
    s.std[k] = std::sqrt(std::max(0.0, sq[k] / n - s.mean[k] * s.mean[k]));
  }
  return s;
}

// The shared corpus: every take whose importer is available imports with natural head motion.
TEST(ManifestTest, ImportsTheSharedCorpus) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  const std::string path = SharedPath("corpus/manifest.json");
  Result<Manifest> m = ReadManifest(path);
  ASSERT_TRUE(m) << m.error().ToString();
  ASSERT_EQ(m->takes.size(), 10u);
  EXPECT_TRUE(CheckTakeFiles(*m).ok());
  const Take* bvh = m->Find("beat-scott-0-1-1-bvh");
  ASSERT_NE(bvh, nullptr);
  EXPECT_EQ(bvh->duplicate_of, "beat2-scott-0-1-1");
  EXPECT_NEAR(*bvh->options.frame_time_s, 1.0 / 15.0, 1e-12);
  EXPECT_EQ(m->PrimaryTakes().size(), 9u);

  int imported = 0;
  for (const Take& take : m->takes) {
    Result<motion::HeadTrack> t = ImportTakeMotion(*m, take);
    ASSERT_TRUE(t) << take.id << ": " << t.error().ToString();
    ++imported;
    AxisStats s = Stats(*t);
    std::printf(
        "%-32s frames %5lld fps %5.1f duration %7.3f s audio %7.3f s | yaw %6.2f+-%5.2f "
        "pitch %6.2f+-%5.2f roll %6.2f+-%5.2f deg\n",
        take.id.c_str(), static_cast<long long>(t->size()), t->fps, t->duration_s(),
        take.audio_s.value_or(0.0), s.mean[0], s.std[0], s.mean[1], s.std[1], s.mean[2], s.std[2]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(s.std[k], 0.5) << take.id << " axis " << k;
      EXPECT_LT(s.std[k], 20.0) << take.id << " axis " << k;
    }
    if (take.audio_s) {
      EXPECT_NEAR(t->duration_s(), *take.audio_s, 0.1) << take.id;
    }
    EXPECT_EQ(t->start_time_s, take.audio_offset_s);
  }
  // Every take: beat2, the BEAT BVH twin, ZEGGS and the 7 StyleTalk clips.
  EXPECT_EQ(imported, 10);
}

}  // namespace
}  // namespace headmotion::corpus
