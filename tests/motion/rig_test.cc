// Target rigs (rig.h): reading BVH and glTF skeletons, the retargeting of a rotation onto bones
// with rest orientations, and the .bvh / .gltf / .glb files written on a rig.
#include "headmotion/motion/rig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "headmotion/motion/export.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::HaveShared;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;

RigJoint Bone(const std::string& name, int parent) {
  RigJoint joint;
  joint.name = name;
  joint.parent = parent;
  return joint;
}

Eigen::Quaterniond RandomTurn(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d axis(u(rng), u(rng), u(rng));
  if (axis.norm() < 1e-3) axis = Eigen::Vector3d::UnitY();
  return Eigen::Quaterniond(Eigen::AngleAxisd(max_angle * u(rng), axis.normalized()));
}

// root -> spine -> neck -> head -> head_end, every bone with a rest rotation (the rolled and
// tilted bones of real characters), the root turned and scaled as Mixamo's armatures are.
Rig MakeRetargetRig(std::mt19937& rng) {
  Rig rig;
  rig.format = RigFormat::kGltf;
  rig.file_name = "made.glb";
  const char* names[] = {"Armature", "Spine", "Neck", "Head", "HeadTop_End"};
  for (int i = 0; i < 5; ++i) {
    RigJoint j;
    j.name = names[i];
    j.parent = i - 1;
    j.rest_rotation = RandomTurn(rng, 3.0);
    j.rest_translation = Eigen::Vector3d(0.0, i == 0 ? 1.0 : 0.1, 0.02 * i);
    if (i == 0) j.rest_scale = Eigen::Vector3d::Constant(0.01);
    rig.joints.push_back(j);
  }
  rig.roots = {0};
  return rig;
}

// World orientation of every joint with the given local rotations.
Eigen::Quaterniond WorldWithLocals(const Rig& rig, int joint,
                                   const std::vector<Eigen::Quaterniond>& local) {
  Eigen::Quaterniond world = Eigen::Quaterniond::Identity();
  for (int j = joint; j >= 0; j = rig.joints[static_cast<size_t>(j)].parent) {
    world = local[static_cast<size_t>(j)] * world;
  }
  return world;
}

TEST(Retarget, TheHeadsWorldTurnIsTheRotationForAnyRestPoseAndNeckShare) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Rig rig = MakeRetargetRig(rng);
    RetargetOptions options;
    options.neck_share = trial % 5 * 0.25;
    Result<RetargetSetup> setup = ResolveRetarget(rig, options);
    ASSERT_TRUE(setup.ok()) << setup.error().ToString();
    EXPECT_EQ(setup->head, 3);  // "Head", not "HeadTop_End".
    EXPECT_EQ(setup->neck, 2);
    const Eigen::Quaterniond r = RandomTurn(rng, 1.2);
    const RigPose pose = RetargetPose(*setup, rig, r);
    std::vector<Eigen::Quaterniond> local;
    for (const RigJoint& j : rig.joints) local.push_back(j.rest_rotation);
    local[2] = pose.neck_local;
    local[3] = pose.head_local;
    const Eigen::Quaterniond head_turn =
        WorldWithLocals(rig, 3, local) * rig.RestWorldRotation(3).conjugate();
    const Eigen::Quaterniond neck_turn =
        WorldWithLocals(rig, 2, local) * rig.RestWorldRotation(2).conjugate();
    EXPECT_LT(head_turn.angularDistance(r), 1e-9) << "trial " << trial;
    EXPECT_LT(neck_turn.angularDistance(PartialRotation(r, options.neck_share)), 1e-9)
        << "trial " << trial;
  }
}

TEST(Retarget, TheCharactersFacingMapsTheCanonicalAxes) {
  // A Z-up character facing -Y (Blender's convention): canonical +Y (up) is the rig's +Z and
  // canonical +Z (the face) the rig's -Y, so a yaw turns about the rig's Z axis.
  Rig rig;
  rig.joints = {Bone("neck", -1), Bone("head", 0)};
  Eigen::Matrix3d canonical_from_rig;
  canonical_from_rig << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  rig.canonical_from_rig = Eigen::Quaterniond(canonical_from_rig);
  Result<RetargetSetup> setup = ResolveRetarget(rig, {});
  ASSERT_TRUE(setup.ok());
  const RigPose pose = RetargetPose(*setup, rig, FromYawPitchRoll({0.5, 0.0, 0.0}));
  EXPECT_LT(pose.head_local.angularDistance(
                Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()))),
            1e-12);
}

TEST(Retarget, PartialRotationScalesTheAngleTheShortWay) {
  const Eigen::Quaterniond r(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::Quaterniond flipped = r;
  flipped.coeffs() = -flipped.coeffs();
  for (const Eigen::Quaterniond& q : {r, flipped}) {
    EXPECT_NEAR(PartialRotation(q, 0.25).angularDistance(Eigen::Quaterniond::Identity()), 0.2,
                1e-12);
    EXPECT_LT(PartialRotation(q, 1.0).angularDistance(r), 1e-12);
    EXPECT_LT(PartialRotation(q, 0.0).angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  }
}

// One case per refusal, each naming what is wrong.
TEST(Retarget, RefusesWhatItCannotRetarget) {
  std::mt19937 rng(3);
  Rig rig = MakeRetargetRig(rng);
  auto message = [&](const RetargetOptions& options) {
    Result<RetargetSetup> setup = ResolveRetarget(rig, options);
    return setup.ok() ? std::string("ok") : setup.error().ToString();
  };
  RetargetOptions options;
  options.head = "Skull";
  EXPECT_NE(message(options).find("no bone 'Skull' (--joint)"), std::string::npos)
      << message(options);
  EXPECT_NE(message(options).find("HeadTop_End"), std::string::npos);  // Lists the bones.
  options = {};
  options.neck = "HeadTop_End";
  EXPECT_NE(message(options).find("is not an ancestor of the head bone 'Head'"), std::string::npos)
      << message(options);
  options = {};
  options.neck_share = 1.5;
  EXPECT_NE(message(options).find("within 0..1"), std::string::npos);
  options = {};
  rig.joints[1].rest_scale = Eigen::Vector3d(1.0, 2.0, 1.0);
  EXPECT_NE(message(options).find("'Spine' has a non-uniform or negative scale"), std::string::npos)
      << message(options);
  rig.joints[1].rest_scale = Eigen::Vector3d::Ones();
  for (RigJoint& j : rig.joints) j.name = "bone" + std::to_string(&j - rig.joints.data());
  EXPECT_NE(message({}).find("no head bone found by name"), std::string::npos);
}

TEST(Retarget, FindsTheHeadOfCommonRigsByName) {
  for (const auto& [names, head] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"mixamorig:Hips", "mixamorig:Neck", "mixamorig:Head", "mixamorig:HeadTop_End"},
            "mixamorig:Head"},
           {{"J_Bip_C_Hips", "J_Bip_C_Neck", "J_Bip_C_Head", "J_Adj_L_FaceEye"}, "J_Bip_C_Head"},
           {{"pelvis", "neck_01", "neck_02", "head", "FACIAL_C_FacialRoot"}, "head"},
           {{"Hips", "Neck", "Head", "HeadTop_End"}, "Head"}}) {
    Rig rig;
    for (size_t i = 0; i < names.size(); ++i) {
      rig.joints.push_back(Bone(names[i], static_cast<int>(i) - 1));
    }
    Result<RetargetSetup> setup = ResolveRetarget(rig, {});
    ASSERT_TRUE(setup.ok()) << setup.error().ToString();
    EXPECT_EQ(rig.joints[static_cast<size_t>(setup->head)].name, head);
    EXPECT_EQ(setup->neck, setup->head - 1);
  }
}

HeadTrack MakeRigTrack(int frames) {
  HeadTrack t;
  t.fps = 30.0;
  t.start_time_s = 0.25;
  for (int i = 0; i < frames; ++i) {
    const double s = i / 30.0;
    t.rotations.push_back(FromYawPitchRoll(
        {0.8 * std::sin(1.7 * s), 0.4 * std::sin(2.9 * s + 0.3), 0.2 * std::sin(1.1 * s)}));
    t.translations_m.emplace_back(0.01 * std::sin(s), 0.1, 0.0);
  }
  return t;
}

// glTF out, glTF in: the written nodes keep the rig's rest pose and the animation's local
// rotations are RetargetPose's.
TEST(RigExport, GltfKeepsTheRestPoseAndAnimatesHeadAndNeck) {
  std::mt19937 rng(11);
  const Rig rig = MakeRetargetRig(rng);
  const HeadTrack track = MakeRigTrack(40);
  ExportOptions options;
  options.target_rig = std::make_shared<const Rig>(rig);
  options.retarget.neck_share = 0.5;
  for (OutputFormat format : {OutputFormat::kGltf, OutputFormat::kGlb}) {
    Result<std::string> bytes = FormatHeadTrack(track, format, options);
    ASSERT_TRUE(bytes.ok()) << bytes.error().ToString();
    Result<Rig> again = ParseGltfRig(*bytes, "again.glb");
    ASSERT_TRUE(again.ok()) << again.error().ToString();
    ASSERT_EQ(again->joints.size(), rig.joints.size());
    for (size_t i = 0; i < rig.joints.size(); ++i) {
      EXPECT_EQ(again->joints[i].name, rig.joints[i].name);
      EXPECT_EQ(again->joints[i].parent, rig.joints[i].parent);
      EXPECT_LT(again->joints[i].rest_rotation.angularDistance(rig.joints[i].rest_rotation), 1e-6);
      EXPECT_LT((again->joints[i].rest_scale - rig.joints[i].rest_scale).norm(), 1e-9);
    }
    Result<RetargetSetup> setup = ResolveRetarget(rig, options.retarget);
    ASSERT_TRUE(setup.ok());
    for (const char* node : {"Head", "Neck"}) {
      GltfReadOptions read;
      read.node = node;
      Result<HeadTrack> local = ParseGltfHeadTrack(*bytes, "again.glb", read);
      ASSERT_TRUE(local.ok()) << local.error().ToString();
      ASSERT_EQ(local->size(), track.size());
      EXPECT_DOUBLE_EQ(local->start_time_s, track.start_time_s);
      for (int64_t i = 0; i < track.size(); ++i) {
        const RigPose pose = RetargetPose(*setup, rig, track.rotations[i]);
        const Eigen::Quaterniond& expected =
            std::string(node) == "Head" ? pose.head_local : pose.neck_local;
        EXPECT_LT(local->rotations[i].angularDistance(expected), 1e-6) << node << " " << i;
      }
    }
  }
}

TEST(RigExport, RefusesFormatsTheRigIsNotWrittenIn) {
  std::mt19937 rng(5);
  ExportOptions options;
  options.target_rig = std::make_shared<const Rig>(MakeRetargetRig(rng));
  for (OutputFormat format : {OutputFormat::kCsv, OutputFormat::kJson, OutputFormat::kBvh}) {
    Result<std::string> bytes = FormatHeadTrack(MakeRigTrack(3), format, options);
    ASSERT_FALSE(bytes.ok());
    EXPECT_NE(bytes.error().message.find("glTF target rig is written as .gltf or .glb"),
              std::string::npos)
        << bytes.error().ToString();
  }
}

// A real capture skeleton (BEAT, 75 joints, centimetres) as the target: the written BVH keeps
// the skeleton, and reading its head back relative to the world gives the track again, since
// every other joint stays at rest; the BVH written in parts is the same file.
TEST(RigExport, BvhOnARealCaptureSkeletonReadsBackAsTheTrack) {
  if (!HaveShared()) GTEST_SKIP() << "../shared not present";
  Result<Rig> rig = ReadRig(SharedPath("corpus/beat/2_scott_0_1_1.bvh"));
  ASSERT_TRUE(rig.ok()) << rig.error().ToString();
  EXPECT_EQ(rig->format, RigFormat::kBvh);
  const HeadTrack track = MakeRigTrack(90);
  const std::filesystem::path dir = TempDir();
  for (double share : {0.0, 0.35}) {
    ExportOptions options;
    options.target_rig = std::make_shared<const Rig>(*rig);
    options.retarget.neck_share = share;
    const std::string whole = (dir / "whole.bvh").string();
    ASSERT_TRUE(WriteHeadTrack(track, whole, options).ok());
    Result<BvhFile> bvh = ReadBvh(whole);
    ASSERT_TRUE(bvh.ok()) << bvh.error().ToString();
    EXPECT_EQ(bvh->joints.size(), rig->bvh->joints.size());
    EXPECT_EQ(bvh->frames(), track.size());
    ImportOptions import;
    import.reference = "world";
    Result<HeadTrack> back = ImportHeadTrack(whole, import);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ASSERT_EQ(back->size(), track.size());
    double worst = 0.0;
    for (int64_t i = 0; i < track.size(); ++i) {
      worst = std::max(worst, back->rotations[i].angularDistance(track.rotations[i]));
    }
    EXPECT_LT(worst, 1e-6) << "share " << share;

    Result<std::unique_ptr<HeadTrackWriter>> writer = HeadTrackWriter::Open(
        (dir / "parts.bvh").string(), OutputFormat::kBvh, options, track.size(), track.fps, true);
    ASSERT_TRUE(writer.ok()) << writer.error().ToString();
    for (int64_t at = 0; at < track.size(); at += 25) {
      HeadTrack part = track;
      const int64_t end = std::min<int64_t>(at + 25, track.size());
      part.rotations.assign(track.rotations.begin() + at, track.rotations.begin() + end);
      part.translations_m.assign(track.translations_m.begin() + at,
                                 track.translations_m.begin() + end);
      ASSERT_TRUE((*writer)->Append(part).ok());
    }
    ASSERT_TRUE((*writer)->Commit().ok());
    EXPECT_EQ(headmotion::testing::ReadFile(dir / "parts.bvh"),
              headmotion::testing::ReadFile(whole));
  }
}

TEST(RigExport, BvhRigNeedsThreeRotationChannelsOnTheHead) {
  Result<BvhFile> bvh = ParseBvh(
      "HIERARCHY\nROOT neck\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
      " JOINT head\n {\n  OFFSET 0 10 0\n  CHANNELS 1 Yrotation\n  End Site\n  {\n   OFFSET 0 5 0\n"
      "  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0\n",
      "two.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.error().ToString();
  Result<Rig> rig = RigFromBvh(*bvh);
  ASSERT_TRUE(rig.ok()) << rig.error().ToString();
  ExportOptions options;
  options.target_rig = std::make_shared<const Rig>(*rig);
  Result<std::string> bytes = FormatHeadTrack(MakeRigTrack(2), OutputFormat::kBvh, options);
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.error().ToString(),
            "two.bvh: line 6: joint head needs three rotation channels about X, Y and Z to carry "
            "the head motion (it has 'Y')");
}

TEST(RigRead, GltfNodesWithMatricesAndBadTransformsAreLocated) {
  const std::string prefix = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)";
  Result<Rig> rig = ParseGltfRig(
      prefix +
          R"("nodes":[{"name":"neck","children":[1],"matrix":[0,0,-2,0, 0,2,0,0, 2,0,0,0, 1,2,3,1]},{"name":"head"}]})",
      "m.gltf");
  ASSERT_TRUE(rig.ok()) << rig.error().ToString();
  EXPECT_LT((rig->joints[0].rest_scale - Eigen::Vector3d::Constant(2.0)).norm(), 1e-12);
  EXPECT_LT((rig->joints[0].rest_translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT(rig->joints[0].rest_rotation.angularDistance(
                Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))),
            1e-12);
  EXPECT_EQ(rig->joints[1].parent, 0);
  EXPECT_EQ(rig->roots, std::vector<int>{0});
  Result<Rig> sheared = ParseGltfRig(
      prefix + R"("nodes":[{"name":"neck","matrix":[1,0,0,0, 1,1,0,0, 0,0,1,0, 0,0,0,1]}]})",
      "s.gltf");
  ASSERT_FALSE(sheared.ok());
  EXPECT_EQ(sheared.error().location, "nodes[0].matrix");
  Result<Rig> unit =
      ParseGltfRig(prefix + R"("nodes":[{"name":"neck","rotation":[0,0,0,2]}]})", "u.gltf");
  ASSERT_FALSE(unit.ok());
  EXPECT_EQ(unit.error().ToString(), "u.gltf: nodes[0].rotation: is not a unit quaternion");
}

TEST(RigRead, ReadRigRefusesOtherFiles) {
  Result<Rig> rig = ReadRig("character.fbx");
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.error().ToString(),
            "character.fbx: a target rig is a .bvh, .gltf or .glb file (not '.fbx')");
}

}  // namespace
}  // namespace headmotion::motion
