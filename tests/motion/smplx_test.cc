#include "headmotion/motion/formats/npz/smplx.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::HaveShared;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;

using headmotion::testing::kDegreesPerRadian;

// Axis-angle vectors per joint for every frame (unlisted joints stay at rest).
using FramePose = std::map<int, Eigen::Vector3d>;

std::vector<float> PosesArray(const std::vector<FramePose>& frames, int joints = 55) {
  std::vector<float> poses(frames.size() * static_cast<size_t>(joints) * 3, 0.0f);
  for (size_t f = 0; f < frames.size(); ++f) {
    for (const auto& [joint, aa] : frames[f]) {
      for (int k = 0; k < 3; ++k) {
        poses[(f * static_cast<size_t>(joints) + static_cast<size_t>(joint)) * 3 +
              static_cast<size_t>(k)] = static_cast<float>(aa[k]);
      }
    }
  }
  return poses;
}

std::string TakeNpz(const std::vector<FramePose>& frames, bool with_fps = true,
                    bool with_trans = true) {
  auto n = static_cast<int64_t>(frames.size());
  std::vector<NpzEntry> entries = {{"poses.npy", EncodeNpyFloat32({n, 165}, PosesArray(frames))}};
  if (with_trans) {
    std::vector<double> trans;
    for (int64_t f = 0; f < n; ++f) {
      trans.insert(trans.end(), {0.01 * static_cast<double>(f), 1.0, -0.5});
    }
    entries.push_back({"trans.npy", EncodeNpyFloat64({n, 3}, trans)});
  }
  if (with_fps) entries.push_back({"mocap_frame_rate.npy", EncodeNpyInt32({}, {30})});
  Result<std::string> npz = EncodeNpz(entries);
  EXPECT_TRUE(npz);
  return *npz;
}

NpzArchive Archive(const std::string& bytes) {
  Result<NpzArchive> a = NpzArchive::FromBuffer(bytes, "take.npz");
  EXPECT_TRUE(a) << a.error().ToString();
  return std::move(*a);
}

Eigen::Quaterniond Aa(const Eigen::Vector3d& v) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(v.norm(), v.normalized()));
}

TEST(SmplxTest, ChainsTheLocalRotationsBelowTheReference) {
  const Eigen::Vector3d pelvis(0.0, 0.4, 0.0), spine1(0.05, 0.0, 0.0), spine2(0.0, 0.0, 0.03),
      spine3(0.02, 0.01, 0.0), neck(0.15, 0.05, -0.02), head(0.05, -0.1, 0.04);
  FramePose pose = {{0, pelvis}, {3, spine1}, {6, spine2}, {9, spine3}, {12, neck}, {15, head}};
  NpzArchive npz = Archive(TakeNpz({pose, pose}));

  struct Case {
    std::string reference;
    Eigen::Quaterniond expected;
  };
  std::vector<Case> cases = {
      {"", Aa(neck) * Aa(head)},
      {"spine3", Aa(neck) * Aa(head)},
      {"spine2", Aa(spine3) * Aa(neck) * Aa(head)},
      {"spine1", Aa(spine2) * Aa(spine3) * Aa(neck) * Aa(head)},
      {"pelvis", Aa(spine1) * Aa(spine2) * Aa(spine3) * Aa(neck) * Aa(head)},
      {"world", Aa(pelvis) * Aa(spine1) * Aa(spine2) * Aa(spine3) * Aa(neck) * Aa(head)},
      {"neck", Aa(head)},
  };
  for (const Case& c : cases) {
    ImportOptions options;
    options.reference = c.reference;
    Result<HeadTrack> t = ImportSmplxNpz(npz, options);
    ASSERT_TRUE(t) << c.reference << ": " << t.error().ToString();
    EXPECT_TRUE(t->rotations[1].isApprox(c.expected, 1e-6) ||
                t->rotations[1].isApprox(Eigen::Quaterniond(-c.expected.coeffs()), 1e-6))
        << c.reference;
    EXPECT_TRUE(Validate(*t).ok());
  }
  ImportOptions neck_only;
  neck_only.head = "neck";
  Result<HeadTrack> t = ImportSmplxNpz(npz, neck_only);
  ASSERT_TRUE(t);
  EXPECT_TRUE(t->rotations[0].isApprox(Aa(neck), 1e-6));
  EXPECT_EQ(t->info.head, "neck");
}

// The SMPL-X body frame is the canonical head frame: a rotation about +X of the neck nods
// down, about +Y turns toward the subject's left, about +Z tilts toward the subject's right.
TEST(SmplxTest, AxesMapOntoTheCanonicalFrame) {
  NpzArchive npz =
      Archive(TakeNpz({{{12, {0.2, 0, 0}}}, {{12, {0, 0.3, 0}}}, {{15, {0, 0, 0.1}}}}));
  Result<HeadTrack> t = ImportSmplxNpz(npz, ImportOptions{});
  ASSERT_TRUE(t);
  YawPitchRoll a = ToYawPitchRoll(t->rotations[0]);
  EXPECT_NEAR(a.pitch, 0.2, 1e-6);
  EXPECT_NEAR(a.yaw, 0.0, 1e-6);
  YawPitchRoll b = ToYawPitchRoll(t->rotations[1]);
  EXPECT_NEAR(b.yaw, 0.3, 1e-6);
  YawPitchRoll c = ToYawPitchRoll(t->rotations[2]);
  EXPECT_NEAR(c.roll, 0.1, 1e-6);
  EXPECT_LT((t->rotations[0] * Eigen::Vector3d::UnitZ()).y(), 0.0);  // face looks down
}

TEST(SmplxTest, FrameRateAndTranslationFollowTheOptions) {
  NpzArchive npz = Archive(TakeNpz({{}, {}, {}}));
  Result<HeadTrack> t = ImportSmplxNpz(npz, ImportOptions{});
  ASSERT_TRUE(t);
  EXPECT_EQ(t->fps, 30.0);
  EXPECT_EQ(t->info.format, "smplx-npz");
  EXPECT_EQ(t->info.reference, "spine3");
  EXPECT_FALSE(t->has_translation());  // relative orientation: no translation

  ImportOptions world;
  world.reference = "world";
  world.fps = 60;
  t = ImportSmplxNpz(npz, world);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->fps, 60.0);
  ASSERT_TRUE(t->has_translation());
  EXPECT_NEAR(t->translations_m[2].x(), 0.02, 1e-12);
  EXPECT_NEAR(t->translations_m[2].y(), 1.0, 1e-12);
  EXPECT_NE(t->info.notes.front().find("pelvis"), std::string::npos);

  // AMASS names the rate `mocap_framerate`.
  Result<std::string> amass =
      EncodeNpz({{"poses.npy", EncodeNpyFloat32({1, 156}, std::vector<float>(156, 0.0f))},
                 {"mocap_framerate.npy", EncodeNpyFloat64({}, {120.0})}});
  ASSERT_TRUE(amass);
  t = ImportSmplxNpz(Archive(*amass), ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->fps, 120.0);
  EXPECT_NE(t->info.notes.back().find("52 joints"), std::string::npos);
}

TEST(SmplxTest, NonFiniteFramesBecomeGaps) {
  NpzArchive npz = Archive(TakeNpz({{}, {{12, {std::nan(""), 0, 0}}}, {{15, {0.1, 0, 0}}}}));
  Result<HeadTrack> t = ImportSmplxNpz(npz, ImportOptions{});
  ASSERT_TRUE(t);
  ASSERT_EQ(t->valid.size(), 3u);
  EXPECT_EQ(t->valid[1], 0);
  EXPECT_EQ(t->Gaps().size(), 1u);
  EXPECT_TRUE(Validate(*t).ok());
}

TEST(SmplxTest, InvalidInputsFailWithLocatedMessages) {
  auto npz_of = [](std::vector<NpzEntry> entries) {
    Result<std::string> b = EncodeNpz(entries);
    EXPECT_TRUE(b);
    return *b;
  };
  const std::string fps = EncodeNpyInt32({}, {30});
  struct Case {
    std::string name;
    std::string npz;
    ImportOptions options;
    std::string location;
    std::string message;
  };
  ImportOptions world;
  world.reference = "world";
  ImportOptions hand;
  hand.reference = "left_wrist";
  ImportOptions head_ref;
  head_ref.reference = "head";
  ImportOptions jaw;
  jaw.head = "jaw";
  ImportOptions neck_head;
  neck_head.head = "neck";
  neck_head.reference = "neck";
  std::string good = TakeNpz({{}});
  std::vector<Case> cases = {
      {"no poses",
       npz_of({{"betas.npy", EncodeNpyFloat32({3}, {1, 2, 3})}}),
       {},
       "entry poses.npy",
       "no 'poses' array"},
      {"integer poses",
       npz_of({{"poses.npy", EncodeNpyInt32({1, 48}, std::vector<int32_t>(48))},
               {"mocap_frame_rate.npy", fps}}),
       {},
       "entry poses.npy",
       "must be floating point"},
      {"1-D poses",
       npz_of({{"poses.npy", EncodeNpyFloat32({165}, std::vector<float>(165))}}),
       {},
       "entry poses.npy",
       "shape (frames, 3 * joints), found (165,)"},
      {"too few joints",
       npz_of({{"poses.npy", EncodeNpyFloat32({2, 30}, std::vector<float>(60))}}),
       {},
       "entry poses.npy",
       "10 joints"},
      {"no frames",
       npz_of({{"poses.npy", EncodeNpyFloat32({0, 165}, {})}}),
       {},
       "entry poses.npy",
       "no frames"},
      {"no frame rate",
       TakeNpz({{}}, /*with_fps=*/false),
       {},
       "entry mocap_frame_rate.npy",
       "no frame rate"},
      {"bad frame rate",
       npz_of({{"poses.npy", EncodeNpyFloat32({1, 165}, std::vector<float>(165))},
               {"mocap_frame_rate.npy", EncodeNpyFloat64({}, {-30})}}),
       {},
       "entry mocap_frame_rate.npy",
       "needs a positive, finite frame rate"},
      {"trans shape",
       npz_of({{"poses.npy", EncodeNpyFloat32({2, 165}, std::vector<float>(330))},
               {"trans.npy", EncodeNpyFloat64({3, 3}, std::vector<double>(9))},
               {"mocap_frame_rate.npy", fps}}),
       world, "entry trans.npy", "shape (2, 3)"},
      {"truncated poses",
       npz_of({{"poses.npy", EncodeNpyFloat32({2, 165}, std::vector<float>(300))},
               {"mocap_frame_rate.npy", fps}}),
       {},
       "entry poses.npy, byte 1328",
       "needs 1320 data bytes, 1200 present"},
      {"reference not in the chain", good, hand, "option reference", "not 'left_wrist'"},
      {"reference below the head", good, head_ref, "option reference", "ancestor of head"},
      {"unknown head", good, jaw, "option head", "'head' or 'neck'"},
      {"reference equals head", good, neck_head, "option reference", "ancestor of neck"},
  };
  for (const Case& c : cases) {
    Result<NpzArchive> archive = NpzArchive::FromBuffer(c.npz, "bad.npz");
    ASSERT_TRUE(archive) << c.name;
    Result<HeadTrack> t = ImportSmplxNpz(*archive, c.options);
    ASSERT_FALSE(t) << c.name;
    EXPECT_EQ(t.error().file, "bad.npz") << c.name;
    EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
  }
}

TEST(SmplxTest, TruncatedAndCorruptTakesNeverCrash) {
  std::string npz = TakeNpz({{{12, {0.1, 0.2, 0.3}}}, {}});
  for (size_t n = 0; n < npz.size(); n += 7) {
    Result<NpzArchive> a = NpzArchive::FromBuffer(npz.substr(0, n), "t.npz");
    if (a) {
      EXPECT_FALSE(ImportSmplxNpz(*a, ImportOptions{})) << n;
    }
  }
  for (size_t i = 0; i < npz.size(); i += 3) {
    std::string bad = npz;
    bad[i] = static_cast<char>(~bad[i]);
    Result<NpzArchive> a = NpzArchive::FromBuffer(bad, "c.npz");
    if (!a) continue;
    Result<HeadTrack> t = ImportSmplxNpz(*a, ImportOptions{});
    if (t) {
      EXPECT_TRUE(Validate(*t).ok());
    } else {
      EXPECT_FALSE(t.error().location.empty()) << t.error().ToString();
    }
    (void)InspectSmplxNpz(*a, ImportOptions{});
  }
}

TEST(SmplxTest, FileEntryPointsReadFromDisk) {
  auto path = TempDir() / "take.npz";
  WriteFile(path, TakeNpz({{}, {{15, {0.1, 0, 0}}}}));
  Result<HeadTrack> t = ImportSmplxNpz(path.string(), ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->size(), 2);
  EXPECT_EQ(t->info.source_file, path.string());
  Result<InspectReport> r = InspectSmplxNpz(path.string(), ImportOptions{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->frames, 2);
  EXPECT_EQ(r->items.size(), 55u);
  EXPECT_EQ(r->items[15], "head");
  EXPECT_EQ(r->head_items, (std::vector<std::string>{"neck", "head"}));
  Result<HeadTrack> missing = ImportSmplxNpz("/nonexistent.npz", ImportOptions{});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

struct AxisStats {
  double mean[3] = {0, 0, 0};
  double std[3] = {0, 0, 0};
};

AxisStats SmplxAxisStats(const HeadTrack& t) {
  AxisStats s;
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  int n = 0;
  for (int64_t i = 0; i < t.size(); ++i) {
    if (!t.is_valid(i)) continue;
    YawPitchRoll a = ToYawPitchRoll(t.rotations[static_cast<size_t>(i)]);
    double v[3] = {a.yaw * kDegreesPerRadian, a.pitch * kDegreesPerRadian,
                   a.roll * kDegreesPerRadian};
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

TEST(SmplxTest, ImportsTheBeat2Take) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  const std::string path = SharedPath("corpus/beat2/2_scott_0_1_1.npz");
  Result<HeadTrack> t = ImportSmplxNpz(path, ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->size(), 1906);
  EXPECT_EQ(t->fps, 30.0);
  EXPECT_NEAR(t->duration_s(), 63.53, 0.01);
  EXPECT_TRUE(t->valid.empty());
  EXPECT_TRUE(Validate(*t).ok());
  AxisStats s = SmplxAxisStats(*t);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(s.std[k], 0.5) << k;
    EXPECT_LT(s.std[k], 20.0) << k;
    EXPECT_LT(std::abs(s.mean[k]), 20.0) << k;
  }
  // In the world frame (Y up) the head stays near upright and the pelvis near 1 m high.
  ImportOptions world;
  world.reference = "world";
  Result<HeadTrack> w = ImportSmplxNpz(path, world);
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->has_translation());
  AxisStats ws = SmplxAxisStats(*w);
  EXPECT_LT(std::abs(ws.mean[1]), 30.0);
  EXPECT_LT(std::abs(ws.mean[2]), 15.0);
  for (const Eigen::Vector3d& p : w->translations_m) {
    EXPECT_GT(p.y(), 0.8);
    EXPECT_LT(p.y(), 1.6);
  }
  Result<InspectReport> r = InspectSmplxNpz(path, ImportOptions{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->frames, 1906);
  EXPECT_EQ(r->fps, 30.0);
  EXPECT_NE(r->notes.front().find("poses.npy <f4(1906, 165)"), std::string::npos)
      << r->notes.front();
  EXPECT_NE(r->notes.front().find("'neutral'"), std::string::npos) << r->notes.front();
}

}  // namespace
}  // namespace headmotion::motion
