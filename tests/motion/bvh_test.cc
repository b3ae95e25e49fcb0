#include "headmotion/motion/formats/bvh/bvh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::HaveShared;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;

using headmotion::testing::kPi;
using headmotion::testing::kRadiansPerDegree;

// Root with mixed 6-channel order, a 3-channel chain, an End Site, CRLF and tabs.
const char* kSmall =
    "HIERARCHY\r\n"
    "ROOT Hips\r\n"
    "{\r\n"
    "\tOFFSET 0.0 90.0 0.0\r\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\r\n"
    "\tJOINT Spine3\r\n"
    "\t{\r\n"
    "\t\tOFFSET   0 40   0\r\n"
    "\t\tCHANNELS 3 Xrotation Yrotation Zrotation\r\n"
    "\t\tJOINT Head\r\n"
    "\t\t{\r\n"
    "\t\t\tOFFSET 0 20 0\r\n"
    "\t\t\tCHANNELS 3 Yrotation Xrotation Zrotation\r\n"
    "\t\t\tEnd Site\r\n"
    "\t\t\t{\r\n"
    "\t\t\t\tOFFSET 0 10 0\r\n"
    "\t\t\t}\r\n"
    "\t\t}\r\n"
    "\t\tJOINT LeftShoulder\r\n"
    "\t\t{\r\n"
    "\t\t\tOFFSET 15 30 0\r\n"
    "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
    "\t\t}\r\n"
    "\t\tJOINT RightShoulder\r\n"
    "\t\t{\r\n"
    "\t\t\tOFFSET -15 30 0\r\n"
    "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
    "\t\t}\r\n"
    "\t}\r\n"
    "}\r\n"
    "MOTION\r\n"
    "Frames: 2\r\n"
    "Frame Time: 0.0333333\r\n"
    "1 90 2 0 0 0  0 0 0  0 0 0  0 0 0  0 0 0\r\n"
    "1.5\t91  2.5 10 20 30 1 2 3 4 5 6 7 8 9 10 11 12  \r\n";

BvhFile MustParse(const std::string& text) {
  Result<BvhFile> bvh = ParseBvh(text, "test.bvh");
  EXPECT_TRUE(bvh.ok()) << (bvh.ok() ? "" : bvh.error().ToString());
  return bvh.ok() ? *bvh : BvhFile{};
}

TEST(BvhParseTest, ReadsHierarchyChannelOrdersEndSiteAndCrlf) {
  BvhFile bvh = MustParse(kSmall);
  ASSERT_EQ(bvh.joints.size(), 6u);
  EXPECT_EQ(bvh.joints[0].name, "Hips");
  EXPECT_EQ(bvh.joints[0].parent, -1);
  EXPECT_EQ(bvh.joints[0].offset, Eigen::Vector3d(0, 90, 0));
  ASSERT_EQ(bvh.joints[0].channels.size(), 6u);
  EXPECT_EQ(bvh.joints[0].channels[3], BvhChannel::kZrotation);
  EXPECT_EQ(bvh.joints[0].channels[5], BvhChannel::kXrotation);
  EXPECT_EQ(bvh.joints[1].name, "Spine3");
  EXPECT_EQ(bvh.joints[1].first_channel, 6);
  EXPECT_EQ(bvh.joints[2].name, "Head");
  EXPECT_EQ(bvh.joints[2].parent, 1);
  EXPECT_EQ(bvh.joints[2].channels[0], BvhChannel::kYrotation);
  EXPECT_TRUE(bvh.joints[3].end_site);
  EXPECT_EQ(bvh.joints[3].parent, 2);
  EXPECT_TRUE(bvh.joints[3].channels.empty());
  EXPECT_EQ(bvh.joints[4].name, "LeftShoulder");
  EXPECT_EQ(bvh.joints[4].parent, 1);
  EXPECT_EQ(bvh.joints[4].first_channel, 12);
  EXPECT_EQ(bvh.joints[5].name, "RightShoulder");
  EXPECT_EQ(bvh.joints[5].first_channel, 15);
  EXPECT_EQ(bvh.channel_count, 18);
  EXPECT_EQ(bvh.frames(), 2);
  EXPECT_FALSE(bvh.frame_count_mismatch());
  EXPECT_DOUBLE_EQ(bvh.frame_time_s, 0.0333333);
  EXPECT_DOUBLE_EQ(bvh.frame(1)[0], 1.5);
  EXPECT_DOUBLE_EQ(bvh.frame(1)[1], 91.0);
  EXPECT_DOUBLE_EQ(bvh.frame(1)[17], 12.0);
  EXPECT_TRUE(bvh.notes.empty());
  EXPECT_TRUE(CheckBvhFile(bvh).ok());
}

TEST(BvhParseTest, AcceptsAThreeChannelRootAndSeparatedColons) {
  BvhFile bvh = MustParse(
      "HIERARCHY ROOT Head { OFFSET 0 0 0 CHANNELS 3 Zrotation Xrotation Yrotation }\n"
      "MOTION\nFrames : 1\nFrame Time : 0.01\n5 6 7\n\n\n");
  ASSERT_EQ(bvh.joints.size(), 1u);
  EXPECT_EQ(bvh.frames(), 1);
  EXPECT_DOUBLE_EQ(bvh.frame(0)[2], 7.0);
}

// Builds a chain Root -> A -> End Site, with the given channel lists.
std::string Chain(const std::string& root_channels, const std::string& a_channels,
                  const std::string& row) {
  return "HIERARCHY\nROOT Root\n{\nOFFSET 0 0 0\nCHANNELS " + root_channels +
         "\nJOINT A\n{\nOFFSET 1 0 0\nCHANNELS " + a_channels +
         "\nEnd Site\n{\nOFFSET 1 0 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n" + row + "\n";
}

TEST(BvhKinematicsTest, RotationChannelsApplyInFileOrder) {
  // Rx(90) * Rz(90) maps (1,0,0) to (0,0,1); Rz(90) * Rx(90) maps it to (0,1,0).
  BvhFile xz = MustParse(Chain("2 Xrotation Zrotation", "1 Xrotation", "90 90 0"));
  BvhFile zx = MustParse(Chain("2 Zrotation Xrotation", "1 Xrotation", "90 90 0"));
  BvhPose pose;
  BvhForwardKinematics(xz, 0, &pose);
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(pose.position[2].isApprox(Eigen::Vector3d(0, 0, 2), 1e-12));
  BvhForwardKinematics(zx, 0, &pose);
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_TRUE(pose.position[2].isApprox(Eigen::Vector3d(0, 2, 0), 1e-12));
}

TEST(BvhKinematicsTest, ChildRotationsComposeDownTheChain) {
  // Root Zrotation 90 turns (1,0,0) into (0,1,0); A's Zrotation 90 turns the next bone
  // further, into (-1,0,0): End Site at (0,1,0) + (-1,0,0).
  BvhFile bvh = MustParse(Chain("1 Zrotation", "1 Zrotation", "90 90"));
  BvhPose pose;
  BvhForwardKinematics(bvh, 0, &pose);
  EXPECT_TRUE(pose.position[2].isApprox(Eigen::Vector3d(-1, 1, 0), 1e-12));
  Eigen::Matrix3d expected;
  expected << -1, 0, 0, 0, -1, 0, 0, 0, 1;  // Rz(180), written out.
  EXPECT_TRUE(pose.rotation[1].toRotationMatrix().isApprox(expected, 1e-12));
}

TEST(BvhKinematicsTest, PositionChannelsReplaceTheOffsetInAnyOrder) {
  BvhFile bvh = MustParse(
      "HIERARCHY\nROOT R\n{\nOFFSET 100 100 100\n"
      "CHANNELS 6 Zrotation Zposition Xposition Yrotation Yposition Xrotation\n"
      "End Site\n{\nOFFSET 0 0 1\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n"
      "0 3 1 90 2 0\n");
  BvhPose pose;
  BvhForwardKinematics(bvh, 0, &pose);
  EXPECT_TRUE(pose.position[0].isApprox(Eigen::Vector3d(1, 2, 3), 1e-12));
  // Ry(90) maps (0,0,1) to (1,0,0).
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(2, 2, 3), 1e-12));
  BvhForwardKinematics(bvh, -1, &pose);  // Rest pose keeps the offsets.
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(100, 100, 101), 1e-12));
}

// Hips -> Spine -> Spine1 -> Spine2 -> Spine3 -> Neck -> Neck1 -> Head, Y up, facing +Z,
// left shoulder on +X. Each joint has "Zrotation Xrotation Yrotation" (ZEGGS-like orders vary).
struct CaptureRig {
  BvhFile bvh;
  int column(const std::string& joint, BvhChannel c) const {
    for (const BvhJoint& j : bvh.joints) {
      if (j.name != joint) continue;
      for (size_t k = 0; k < j.channels.size(); ++k) {
        if (j.channels[k] == c) return j.first_channel + static_cast<int>(k);
      }
    }
    ADD_FAILURE() << joint;
    return 0;
  }
};

CaptureRig MakeRig(double height_units, int frames) {
  CaptureRig rig;
  BvhFile& b = rig.bvh;
  auto add = [&](const std::string& name, int parent, Eigen::Vector3d offset,
                 std::vector<BvhChannel> channels) {
    BvhJoint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset * height_units / 170.0;
    j.channels = std::move(channels);
    j.first_channel = b.channel_count;
    b.channel_count += static_cast<int>(j.channels.size());
    j.end_site = name.empty();
    b.joints.push_back(j);
    return static_cast<int>(b.joints.size()) - 1;
  };
  using C = BvhChannel;
  std::vector<C> rot = {C::kZrotation, C::kXrotation, C::kYrotation};
  int hips = add(
      "Hips", -1, {0, 95, 0},
      {C::kXposition, C::kYposition, C::kZposition, C::kYrotation, C::kXrotation, C::kZrotation});
  int parent = hips;
  for (const char* name : {"Spine", "Spine1", "Spine2", "Spine3"}) {
    parent = add(name, parent, {0, 10, 0}, rot);
  }
  int spine3 = parent;
  int neck = add("Neck", spine3, {0, 12, 1}, rot);
  int neck1 = add("Neck1", neck, {0, 4, 0}, rot);
  int head = add("Head", neck1, {0, 4, 0}, rot);
  add("", head, {0, 12, 0}, {});
  int ls = add("LeftShoulder", spine3, {4, 10, 0}, rot);
  add("LeftArm", ls, {15, 0, 0}, rot);
  int rs = add("RightShoulder", spine3, {-4, 10, 0}, rot);
  add("RightArm", rs, {-15, 0, 0}, rot);
  add("LeftUpLeg", hips, {9, -5, 0}, rot);
  add("RightUpLeg", hips, {-9, -5, 0}, rot);
  add("LeftFoot", hips, {9, -90, 0}, rot);
  b.frame_time_s = 1.0 / 30.0;
  b.values.assign(static_cast<size_t>(frames * b.channel_count), 0.0);
  b.declared_frames = frames;
  return rig;
}

void Set(CaptureRig& rig, int frame, const std::string& joint, BvhChannel c, double value) {
  rig.bvh.values[static_cast<size_t>(frame * rig.bvh.channel_count + rig.column(joint, c))] = value;
}

YawPitchRoll Degrees(const Eigen::Quaterniond& q) {
  YawPitchRoll a = ToYawPitchRoll(q);
  return {a.yaw / kRadiansPerDegree, a.pitch / kRadiansPerDegree, a.roll / kRadiansPerDegree};
}

TEST(BvhHeadTest, DefaultsPickHeadAndNearestSpineAndTheStandardFacing) {
  CaptureRig rig = MakeRig(170, 1);
  Result<BvhHeadSetup> setup = ResolveBvhHead(rig.bvh, {});
  ASSERT_TRUE(setup.ok()) << setup.error().ToString();
  EXPECT_EQ(rig.bvh.joints[setup->head].name, "Head");
  EXPECT_EQ(rig.bvh.joints[setup->reference].name, "Spine3");
  EXPECT_TRUE(setup->canonical_from_file.isApprox(Eigen::Matrix3d::Identity(), 1e-12))
      << setup->canonical_from_file;
  EXPECT_DOUBLE_EQ(setup->metres_per_unit, 0.01);
  EXPECT_TRUE(setup->warnings.empty());
  rig = MakeRig(1.7, 1);
  setup = ResolveBvhHead(rig.bvh, {});
  ASSERT_TRUE(setup.ok());
  EXPECT_DOUBLE_EQ(setup->metres_per_unit, 1.0);
}

TEST(BvhHeadTest, OrientationIsRelativeToTheReferenceJoint) {
  CaptureRig rig = MakeRig(170, 1);
  using C = BvhChannel;
  Set(rig, 0, "Spine3", C::kYrotation, 20);  // The torso turns...
  Set(rig, 0, "Neck", C::kXrotation, 6);     // ...the neck and head nod 6 + 4 degrees.
  Set(rig, 0, "Head", C::kXrotation, 4);
  Set(rig, 0, "Hips", C::kZrotation, 7);  // Below the reference: must not matter.
  BvhHeadOptions options;
  Result<HeadTrack> track = BvhToHeadTrack(rig.bvh, options);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  YawPitchRoll a = Degrees(track->rotations[0]);
  EXPECT_NEAR(a.yaw, 0.0, 1e-9);
  EXPECT_NEAR(a.pitch, 10.0, 1e-9);
  EXPECT_NEAR(a.roll, 0.0, 1e-9);
  EXPECT_EQ(track->info.reference, "Spine3");

  // Relative to the world: Rz(7) * Ry(20) * Rx(10), hand-composed from axis rotations.
  options.reference = "world";
  track = BvhToHeadTrack(rig.bvh, options);
  ASSERT_TRUE(track.ok());
  Eigen::Matrix3d expected = (Eigen::AngleAxisd(7 * kRadiansPerDegree, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(20 * kRadiansPerDegree, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(10 * kRadiansPerDegree, Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
  EXPECT_TRUE(track->rotations[0].toRotationMatrix().isApprox(expected, 1e-12));
  EXPECT_EQ(track->info.reference, "world");

  // Relative to Spine2 (below the turn): the yaw of 20 degrees appears, then the nod.
  options.reference = "spine2";
  track = BvhToHeadTrack(rig.bvh, options);
  ASSERT_TRUE(track.ok());
  a = Degrees(track->rotations[0]);
  EXPECT_NEAR(a.yaw, 20.0, 1e-9);
  EXPECT_NEAR(a.pitch, 10.0, 1e-9);
  EXPECT_NEAR(a.roll, 0.0, 1e-9);
}

TEST(BvhHeadTest, TranslationIsHeadPositionInTheReferenceFrameInMetres) {
  CaptureRig rig = MakeRig(170, 1);
  Set(rig, 0, "Spine3", BvhChannel::kXrotation, 30);
  Result<HeadTrack> track = BvhToHeadTrack(rig.bvh, {});
  ASSERT_TRUE(track.ok());
  ASSERT_TRUE(track->has_translation());
  // Spine3 -> Neck (0,12,1) -> Neck1 (0,4,0) -> Head (0,4,0): (0, 20, 1) cm.
  EXPECT_TRUE(track->translations_m[0].isApprox(Eigen::Vector3d(0, 0.20, 0.01), 1e-12))
      << track->translations_m[0].transpose();
  BvhHeadOptions no_translation;
  no_translation.translation = false;
  track = BvhToHeadTrack(rig.bvh, no_translation);
  ASSERT_TRUE(track.ok());
  EXPECT_FALSE(track->has_translation());
}

// A Z-up skeleton whose subject's left is -Y: the face then looks along -X.
BvhFile ZUpSkeleton() {
  return MustParse(
      "HIERARCHY\nROOT pelvis\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT chest\n{\nOFFSET 0 0 50\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT head\n{\nOFFSET 0 0 25\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "End Site\n{\nOFFSET 0 0 10\n}\n}\n"
      "JOINT shoulder_l\n{\nOFFSET 0 -18 20\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\n"
      "JOINT shoulder_r\n{\nOFFSET 0 18 20\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\n}\n"
      "JOINT LHip\n{\nOFFSET 0 -10 -5\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "End Site\n{\nOFFSET 0 0 -90\n}\n}\n"
      "JOINT RHip\n{\nOFFSET 0 10 -5\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\n}\n"
      "MOTION\nFrames: 4\nFrame Time: 0.04\n"
      // Head rotations only: about file Z (up), file Y (right), file X (back).
      "0 0 0 0 0 0 0 0 30 0 0 0 0 0 0 0 0 0 0 0 0\n"
      "0 0 0 0 0 0 0 -15 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
      "0 0 0 0 0 0 -12 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
      "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
}

TEST(BvhHeadTest, FacingFromLeftRightPairsMapsIntoTheCanonicalFrame) {
  BvhFile bvh = ZUpSkeleton();
  Result<BvhHeadSetup> setup = ResolveBvhHead(bvh, {});
  ASSERT_TRUE(setup.ok()) << setup.error().ToString();
  EXPECT_EQ(bvh.joints[setup->head].name, "head");
  EXPECT_EQ(bvh.joints[setup->reference].name, "chest");
  // Rows: canonical X (subject's left) = file -Y, canonical Y (up) = file +Z, canonical Z
  // (face) = file -X.
  Eigen::Matrix3d expected;
  expected << 0, -1, 0, 0, 0, 1, -1, 0, 0;
  EXPECT_TRUE(setup->canonical_from_file.isApprox(expected, 1e-12)) << setup->canonical_from_file;
  EXPECT_NE(setup->facing.find("left -Y"), std::string::npos) << setup->facing;

  Result<HeadTrack> track = BvhToHeadTrack(bvh, {});
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  // +30 about the up axis turns the face toward the subject's left: positive yaw.
  YawPitchRoll a = Degrees(track->rotations[0]);
  EXPECT_NEAR(a.yaw, 30, 1e-9);
  EXPECT_NEAR(a.pitch, 0, 1e-9);
  EXPECT_NEAR(a.roll, 0, 1e-9);
  Eigen::Vector3d face = track->rotations[0] * Eigen::Vector3d::UnitZ();
  EXPECT_GT(face.x(), 0.4);
  // -15 about file +Y is +15 about the subject's left axis: the face nods down.
  a = Degrees(track->rotations[1]);
  EXPECT_NEAR(a.pitch, 15, 1e-9);
  EXPECT_NEAR(a.yaw, 0, 1e-9);
  face = track->rotations[1] * Eigen::Vector3d::UnitZ();
  EXPECT_LT(face.y(), -0.2);
  // -12 about file +X is +12 about the face axis: positive roll.
  a = Degrees(track->rotations[2]);
  EXPECT_NEAR(a.roll, 12, 1e-9);
  EXPECT_NEAR(a.pitch, 0, 1e-9);
  // The head sits 25 cm above the chest: canonical +Y.
  EXPECT_TRUE(track->translations_m[3].isApprox(Eigen::Vector3d(0, 0.25, 0), 1e-12))
      << track->translations_m[3].transpose();
}

TEST(BvhHeadTest, WithoutSidedNamesTheUsualFacingIsAssumedAndSaid) {
  BvhFile bvh = MustParse(Chain("3 Zrotation Xrotation Yrotation", "0", "0 0 0"));
  BvhHeadOptions options;
  options.head = "a";
  Result<BvhHeadSetup> setup = ResolveBvhHead(bvh, options);
  ASSERT_TRUE(setup.ok()) << setup.error().ToString();
  EXPECT_FALSE(setup->warnings.empty());
  // Up is Root -> A = +X here, so the assumed left falls on the next axis (+Z).
  EXPECT_TRUE(setup->canonical_from_file.row(1).isApprox(Eigen::RowVector3d(1, 0, 0)));
  EXPECT_NEAR(setup->canonical_from_file.determinant(), 1.0, 1e-12);
}

TEST(BvhHeadTest, ChoosesHeadAndReferenceByName) {
  CaptureRig rig = MakeRig(170, 1);
  BvhHeadOptions options;
  options.head = "NECK1";
  options.reference = "hips";
  Result<BvhHeadSetup> setup = ResolveBvhHead(rig.bvh, options);
  ASSERT_TRUE(setup.ok());
  EXPECT_EQ(rig.bvh.joints[setup->head].name, "Neck1");
  EXPECT_EQ(rig.bvh.joints[setup->reference].name, "Hips");

  options.head = "Nose";
  setup = ResolveBvhHead(rig.bvh, options);
  ASSERT_FALSE(setup.ok());
  EXPECT_EQ(setup.error().code, ErrorCode::kNotFound);
  EXPECT_NE(setup.error().message.find("Nose"), std::string::npos);
  EXPECT_NE(setup.error().message.find("Neck1"), std::string::npos);  // Lists the joints.

  options.head = "Head";
  options.reference = "Head";
  EXPECT_FALSE(ResolveBvhHead(rig.bvh, options).ok());

  // Shortest name containing "head" when no joint is called Head.
  BvhFile bvh = MustParse(
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT Chest\n{\nOFFSET 0 50 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT mixamorig_Head\n{\nOFFSET 0 20 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT mixamorig_HeadTop_End\n{\nOFFSET 0 20 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "}\n}\n}\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n");
  setup = ResolveBvhHead(bvh, {});
  ASSERT_TRUE(setup.ok());
  EXPECT_EQ(bvh.joints[setup->head].name, "mixamorig_Head");
  EXPECT_EQ(bvh.joints[setup->reference].name, "Chest");
  // No frames: the import says so.
  Result<HeadTrack> track = BvhToHeadTrack(bvh, {});
  ASSERT_FALSE(track.ok());
  EXPECT_NE(track.error().message.find("no frames"), std::string::npos);

  BvhFile headless = MustParse(Chain("1 Xrotation", "1 Xrotation", "0 0"));
  Result<BvhHeadSetup> none = ResolveBvhHead(headless, {});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("--head"), std::string::npos);
}

TEST(BvhHeadTest, FrameCountMismatchNeedsAFrameTimeAndSuggestsIt) {
  std::string text =
      "HIERARCHY\nROOT Head\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "End Site\n{\nOFFSET 0 10 0\n}\n}\nMOTION\nFrames: 40\nFrame Time: 0.008333\n";
  for (int i = 0; i < 10; ++i) text += "1 2 3\n";
  BvhFile bvh = MustParse(text);
  EXPECT_TRUE(bvh.frame_count_mismatch());
  EXPECT_EQ(bvh.declared_frames, 40);
  EXPECT_EQ(bvh.frames(), 10);
  ASSERT_EQ(bvh.notes.size(), 1u);
  EXPECT_NE(bvh.notes[0].find("Frames: 40"), std::string::npos);

  Result<HeadTrack> track = BvhToHeadTrack(bvh, {});
  ASSERT_FALSE(track.ok());
  EXPECT_EQ(track.error().code, ErrorCode::kData);
  EXPECT_EQ(track.error().location, "line 12");
  const std::string& m = track.error().message;
  EXPECT_NE(m.find("subsampled by 4"), std::string::npos) << m;
  EXPECT_NE(m.find("--frame-time 0.0333333"), std::string::npos) << m;  // 120 fps / 4.

  BvhHeadOptions options;
  options.frame_time_s = 1.0 / 30.0;
  track = BvhToHeadTrack(bvh, options);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  EXPECT_DOUBLE_EQ(track->fps, 30.0);
  EXPECT_EQ(track->size(), 10);
  ASSERT_FALSE(track->info.notes.empty());
  EXPECT_NE(track->info.notes[0].find("using the frame time given"), std::string::npos);

  options.frame_time_s = 0.0;
  EXPECT_FALSE(BvhToHeadTrack(bvh, options).ok());
}

BvhFile RandomFile(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-180.0, 180.0);
  BvhFile b;
  b.frame_time_s = 1.0 / 120.0;
  std::vector<BvhChannel> all = {BvhChannel::kXposition, BvhChannel::kYposition,
                                 BvhChannel::kZposition, BvhChannel::kXrotation,
                                 BvhChannel::kYrotation, BvhChannel::kZrotation};
  std::vector<int> open_joints;
  for (int i = 0; i < 12; ++i) {
    BvhJoint j;
    j.parent = open_joints.empty() ? -1 : open_joints[rng() % open_joints.size()];
    j.end_site = i > 0 && rng() % 4 == 0;
    if (!j.end_site) {
      j.name = "J" + std::to_string(i);
      std::shuffle(all.begin(), all.end(), rng);
      size_t count = i == 0 ? 6 : 3;
      if (i == 0) {
        j.channels = all;
      } else {
        for (BvhChannel c : all) {
          if (IsBvhRotation(c) && j.channels.size() < count) j.channels.push_back(c);
        }
      }
      j.first_channel = b.channel_count;
      b.channel_count += static_cast<int>(j.channels.size());
    }
    j.offset = Eigen::Vector3d(u(rng), u(rng), u(rng)) / 10.0;
    b.joints.push_back(j);
    if (!j.end_site) open_joints.push_back(i);
  }
  int frames = 5;
  for (int k = 0; k < frames * b.channel_count; ++k) b.values.push_back(u(rng));
  b.declared_frames = frames;
  return b;
}

// Depth-first order is required; RandomFile appends children to any open joint, so reorder.
BvhFile DepthFirst(const BvhFile& in) {
  BvhFile out = in;
  out.joints.clear();
  out.values.clear();
  out.channel_count = 0;
  std::vector<int> new_index(in.joints.size(), -1);
  std::vector<int> order;
  std::vector<int> stack;
  for (int i = static_cast<int>(in.joints.size()) - 1; i >= 0; --i) {
    if (in.joints[i].parent < 0) stack.push_back(i);
  }
  while (!stack.empty()) {
    int j = stack.back();
    stack.pop_back();
    order.push_back(j);
    for (int c = static_cast<int>(in.joints.size()) - 1; c >= 0; --c) {
      if (in.joints[c].parent == j) stack.push_back(c);
    }
  }
  for (int j : order) {
    BvhJoint joint = in.joints[j];
    new_index[j] = static_cast<int>(out.joints.size());
    joint.parent = joint.parent < 0 ? -1 : new_index[joint.parent];
    joint.first_channel = out.channel_count;
    out.channel_count += static_cast<int>(joint.channels.size());
    out.joints.push_back(joint);
  }
  for (int64_t f = 0; f < in.frames(); ++f) {
    for (int j : order) {
      const BvhJoint& joint = in.joints[j];
      for (size_t c = 0; c < joint.channels.size(); ++c) {
        out.values.push_back(in.frame(f)[joint.first_channel + static_cast<int>(c)]);
      }
    }
  }
  return out;
}

void ExpectSameWithin(const BvhFile& a, const BvhFile& b, double tolerance) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t i = 0; i < a.joints.size(); ++i) {
    EXPECT_EQ(a.joints[i].name, b.joints[i].name);
    EXPECT_EQ(a.joints[i].parent, b.joints[i].parent);
    EXPECT_EQ(a.joints[i].end_site, b.joints[i].end_site);
    EXPECT_EQ(a.joints[i].channels, b.joints[i].channels);
    EXPECT_EQ(a.joints[i].first_channel, b.joints[i].first_channel);
    EXPECT_LE((a.joints[i].offset - b.joints[i].offset).cwiseAbs().maxCoeff(), tolerance);
  }
  ASSERT_EQ(a.values.size(), b.values.size());
  for (size_t k = 0; k < a.values.size(); ++k) EXPECT_NEAR(a.values[k], b.values[k], tolerance);
  EXPECT_DOUBLE_EQ(a.frame_time_s, b.frame_time_s);
  EXPECT_EQ(a.frames(), b.frames());
}

TEST(BvhWriteTest, RoundTripsHierarchyAndValuesWithinPrintPrecision) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    BvhFile original = DepthFirst(RandomFile(rng));
    ASSERT_TRUE(CheckBvhFile(original).ok()) << CheckBvhFile(original).error().ToString();
    Result<std::string> text = FormatBvh(original);
    ASSERT_TRUE(text.ok());
    BvhFile again = MustParse(*text);
    ExpectSameWithin(original, again, 0.5e-6 + 1e-12);
    EXPECT_FALSE(again.frame_count_mismatch());
    // Formatting the re-read file reproduces the text exactly.
    Result<std::string> text2 = FormatBvh(again);
    ASSERT_TRUE(text2.ok());
    EXPECT_EQ(*text, *text2);
  }
  BvhWriteOptions precise;
  precise.decimals = 12;
  BvhFile original = DepthFirst(RandomFile(rng));
  Result<std::string> text = FormatBvh(original, precise);
  ASSERT_TRUE(text.ok());
  ExpectSameWithin(original, MustParse(*text), 0.5e-12 + 1e-13);
}

TEST(BvhWriteTest, WritesAtomicallyAndReadsBack) {
  auto dir = TempDir();
  BvhFile small = MustParse(kSmall);
  std::string path = (dir / "out.bvh").string();
  ASSERT_TRUE(WriteBvh(small, path).ok());
  Result<BvhFile> back = ReadBvh(path);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ExpectSameWithin(small, *back, 1e-9);
  // A file that breaks the invariants is refused and the existing output stays.
  BvhFile broken = small;
  broken.joints[2].parent = 4;
  Status status = WriteBvh(broken, path);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().file, path);
  EXPECT_TRUE(ReadBvh(path).ok());
  EXPECT_FALSE(WriteBvh(small, (dir / "missing" / "out.bvh").string()).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
}

TEST(BvhWriteTest, CheckRejectsInconsistentFiles) {
  BvhFile good = MustParse(kSmall);
  auto expect_bad = [&](auto mutate, const char* what) {
    BvhFile b = good;
    mutate(b);
    EXPECT_FALSE(CheckBvhFile(b).ok()) << what;
    EXPECT_FALSE(FormatBvh(b).ok()) << what;
  };
  expect_bad([](BvhFile& b) { b.joints.clear(); }, "no joints");
  expect_bad([](BvhFile& b) { b.joints[1].parent = 3; }, "parent after child");
  expect_bad([](BvhFile& b) { b.joints[4].parent = 3; }, "End Site parent");
  expect_bad([](BvhFile& b) { b.joints[3].channels = {BvhChannel::kXrotation}; },
             "End Site channels");
  expect_bad([](BvhFile& b) { b.joints[1].name = "two\nlines"; }, "name");
  expect_bad([](BvhFile& b) { b.joints[1].name.clear(); }, "empty name");
  expect_bad([](BvhFile& b) { b.joints[2].first_channel = 8; }, "columns");
  expect_bad([](BvhFile& b) { b.channel_count = 17; }, "channel count");
  expect_bad([](BvhFile& b) { b.values.pop_back(); }, "partial row");
  expect_bad([](BvhFile& b) { b.values[3] = NAN; }, "nan");
  expect_bad([](BvhFile& b) { b.joints[2].channels.push_back(BvhChannel::kYrotation); }, "repeat");
  expect_bad([](BvhFile& b) { b.frame_time_s = -1; }, "frame time");
}

struct BvhBadCase {
  const char* name;
  std::string text;
  const char* location;
  const char* message;  // A substring of the message.
};

std::string Header(const std::string& body) { return "HIERARCHY\nROOT Hips\n{\n" + body; }
const std::string kTail = "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3\n";
const std::string kGoodRoot = "OFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";

TEST(BvhParseTest, EveryInvalidInputGivesALocatedError) {
  const std::vector<BvhBadCase> cases = {
      {"empty", "", "line 1, column 1", "file is empty"},
      {"not bvh", "ROOT Hips\n", "line 1, column 1",
       "not a BVH file (it does not start with HIERARCHY)"},
      {"missing channels", Header("OFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation\n}\n") + kTail,
       "line 6, column 1", "lists only 2 channel(s)"},
      {"channel count", Header("OFFSET 0 0 0\nCHANNELS 7 Xrotation\n}\n") + kTail,
       "line 5, column 10", "channel count from 0 to 6"},
      {"unknown channel", Header("OFFSET 0 0 0\nCHANNELS 1 Wrotation\n}\n") + kTail,
       "line 5, column 12", "expected a channel name"},
      {"repeated channel", Header("OFFSET 0 0 0\nCHANNELS 2 Xrotation Xrotation\n}\n") + kTail,
       "line 5, column 22", "repeats"},
      {"bad offset", Header("OFFSET 0 abc 0\n"), "line 4, column 10", "OFFSET value 2 of 3"},
      {"short offset", Header("OFFSET 0 0\nCHANNELS 0\n}\n"), "line 5, column 1",
       "OFFSET value 3 of 3"},
      {"non-numeric value",
       Header(kGoodRoot + "}\n") + "MOTION\nFrames: 1\nFrame Time: 0.1\n1 x2 3\n",
       "line 10, column 3", "'x2' is not a finite number"},
      {"nan value", Header(kGoodRoot + "}\n") + "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 nan\n",
       "line 10, column 5", "Hips Zrotation"},
      {"too few values", Header(kGoodRoot + "}\n") + "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2\n",
       "line 10, column 4", "has 2 values, expected 3"},
      {"too many values",
       Header(kGoodRoot + "}\n") + "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 4\n",
       "line 10, column 7", "more than 3 values"},
      {"unknown keyword", Header("OFSET 0 0 0\n"), "line 4, column 1", "unknown keyword 'OFSET'"},
      {"unknown top-level keyword", Header(kGoodRoot + "}\nJOINT X\n"), "line 7, column 1",
       "expected ROOT or MOTION"},
      {"unbalanced close", Header(kGoodRoot + "}\n}\n") + kTail, "line 7, column 1",
       "unbalanced '}'"},
      {"unbalanced open", Header(kGoodRoot + "{\n"), "line 6, column 1", "unbalanced '{'"},
      {"missing close before MOTION", Header(kGoodRoot) + kTail, "line 6, column 1", "missing '}'"},
      {"truncated inside joint", Header(kGoodRoot + "JOINT A\n{\nOFFSET 0 1 0\n"),
       "line 9, column 1", "file ends inside joint 'A'"},
      {"truncated in offset", Header("OFFSET 0 1"), "line 4, column 11", "file ends"},
      {"truncated before MOTION", Header(kGoodRoot + "}\n"), "line 7, column 1",
       "before the MOTION section"},
      {"truncated in motion header", Header(kGoodRoot + "}\n") + "MOTION\nFrames: 1\n",
       "line 9, column 1", "Frame Time:"},
      {"negative frames", Header(kGoodRoot + "}\n") + "MOTION\nFrames: -1\nFrame Time: 0.1\n",
       "line 8, column 9", "frame count >= 0"},
      {"missing Frames", Header(kGoodRoot + "}\n") + "MOTION\nFrame Time: 0.1\n",
       "line 8, column 1", "expected 'Frames:'"},
      {"bad frame time", Header(kGoodRoot + "}\n") + "MOTION\nFrames: 1\nFrame Time: fast\n",
       "line 9, column 13", "Frame Time: needs a duration"},
      {"no name", "HIERARCHY\nROOT\n{\n", "line 2, column 5", "ROOT has no name"},
      {"missing brace", "HIERARCHY\nROOT Hips\nOFFSET 0 0 0\n", "line 3, column 1", "expected '{'"},
      {"no offset", Header("CHANNELS 0\n}\n") + kTail, "line 5, column 1", "has no OFFSET"},
      {"no channels", Header("OFFSET 0 0 0\n}\n") + kTail, "line 5, column 1", "has no CHANNELS"},
      {"child before channels", Header("OFFSET 0 0 0\nJOINT A\n"), "line 5, column 1",
       "needs OFFSET and CHANNELS"},
      {"end site channels",
       Header(kGoodRoot + "End Site\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n}\n") + kTail,
       "line 9, column 1", "End Site has no CHANNELS"},
      {"end site child", Header(kGoodRoot + "End Site\n{\nOFFSET 0 0 0\nJOINT X\n"),
       "line 9, column 1", "End Site cannot have children"},
      {"End without Site", Header(kGoodRoot + "End Effector\n{\n"), "line 6, column 5",
       "expected 'Site'"},
      {"second offset", Header("OFFSET 0 0 0\nOFFSET 0 0 0\n"), "line 5, column 1",
       "second OFFSET"},
      {"no root", "HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 0.1\n", "line 2, column 1",
       "declares no ROOT"},
      {"nested ROOT", Header(kGoodRoot + "ROOT B\n"), "line 6, column 1", "missing '}'"},
  };
  for (const BvhBadCase& c : cases) {
    Result<BvhFile> bvh = ParseBvh(c.text, "bad.bvh");
    ASSERT_FALSE(bvh.ok()) << c.name;
    EXPECT_EQ(bvh.error().code, ErrorCode::kFormat) << c.name;
    EXPECT_EQ(bvh.error().file, "bad.bvh") << c.name;
    EXPECT_EQ(bvh.error().location, c.location) << c.name << ": " << bvh.error().ToString();
    EXPECT_NE(bvh.error().message.find(c.message), std::string::npos)
        << c.name << ": " << bvh.error().ToString();
  }
}

TEST(BvhParseTest, EveryPrefixParsesOrFailsWithALocation) {
  std::string text = kSmall;
  for (size_t n = 0; n <= text.size(); ++n) {
    Result<BvhFile> bvh = ParseBvh(std::string_view(text).substr(0, n), "prefix.bvh");
    if (bvh.ok()) {
      // Only cuts inside the frame table can parse; they lose rows, which the count shows.
      EXPECT_GE(n, text.find("0.0333333")) << n;
      EXPECT_LE(bvh->frames(), 2) << n;
      EXPECT_EQ(bvh->frame_count_mismatch(), bvh->frames() != 2) << n;
    } else {
      EXPECT_FALSE(bvh.error().location.empty()) << n;
      EXPECT_EQ(bvh.error().file, "prefix.bvh");
    }
  }
}

TEST(BvhParseTest, CorruptBytesNeverCrash) {
  const std::string text = kSmall;
  const char replacements[] = {'\0', '{', '}', 'x', '\n', ' ', '-', '9', '\xff'};
  int parsed = 0, failed = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    for (char r : replacements) {
      std::string corrupt = text;
      corrupt[i] = r;
      Result<BvhFile> bvh = ParseBvh(corrupt, "corrupt.bvh");
      if (!bvh.ok()) {
        EXPECT_FALSE(bvh.error().location.empty());
        ++failed;
        continue;
      }
      ++parsed;
      ASSERT_TRUE(CheckBvhFile(*bvh).ok()) << i;
      BvhHeadOptions options;
      options.frame_time_s = 0.04;
      Result<HeadTrack> track = BvhToHeadTrack(*bvh, options);
      if (track.ok()) {
        EXPECT_TRUE(Validate(*track).ok());
      }
    }
  }
  EXPECT_GT(parsed, 0);
  EXPECT_GT(failed, 0);
}

TEST(BvhParseTest, DeepNestingNeitherRecursesNorFails) {
  const int depth = 20000;
  std::string text = "HIERARCHY\n";
  for (int i = 0; i < depth; ++i) {
    text += (i == 0 ? "ROOT j" : "JOINT j") + std::to_string(i) +
            "\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n";
  }
  for (int i = 0; i < depth; ++i) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 0.1\n";
  for (int i = 0; i < depth; ++i) text += "1 ";
  text += "\n";
  BvhFile bvh = MustParse(text);
  EXPECT_EQ(bvh.joints.size(), static_cast<size_t>(depth));
  BvhHeadOptions options;
  options.head = "j" + std::to_string(depth - 1);
  Result<HeadTrack> track = BvhToHeadTrack(bvh, options);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
}

TEST(BvhParseTest, HugeDeclaredFrameCountDoesNotAllocate) {
  BvhFile bvh = MustParse(Header(kGoodRoot + "}\n") +
                          "MOTION\nFrames: 9000000000000000000\nFrame Time: 0.1\n1 2 3\n");
  EXPECT_EQ(bvh.frames(), 1);
  EXPECT_TRUE(bvh.frame_count_mismatch());
}

TEST(BvhParseTest, MissingFileAndDirectoryAreNamed) {
  Result<BvhFile> bvh = ReadBvh("/nonexistent/take.bvh");
  ASSERT_FALSE(bvh.ok());
  EXPECT_EQ(bvh.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(bvh.error().file, "/nonexistent/take.bvh");
  bvh = ReadBvh(TempDir().string());
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().message.find("directory"), std::string::npos);
}

// --- The real captures in ../shared/corpus ---

struct AngleStats {
  YawPitchRoll mean, sd;
};

AngleStats Stats(const HeadTrack& track) {
  double s[3] = {0, 0, 0}, s2[3] = {0, 0, 0};
  for (const Eigen::Quaterniond& q : track.rotations) {
    YawPitchRoll a = Degrees(q);
    double v[3] = {a.yaw, a.pitch, a.roll};
    for (int k = 0; k < 3; ++k) {
      s[k] += v[k];
      s2[k] += v[k] * v[k];
    }
  }
  auto n = static_cast<double>(track.size());
  AngleStats out;
  double* mean[3] = {&out.mean.yaw, &out.mean.pitch, &out.mean.roll};
  double* sd[3] = {&out.sd.yaw, &out.sd.pitch, &out.sd.roll};
  for (int k = 0; k < 3; ++k) {
    *mean[k] = s[k] / n;
    *sd[k] = std::sqrt(std::max(0.0, s2[k] / n - *mean[k] * *mean[k]));
  }
  return out;
}

void ExpectPlausible(const HeadTrack& track, const std::string& name) {
  AngleStats st = Stats(track);
  for (double sd : {st.sd.yaw, st.sd.pitch, st.sd.roll}) {
    EXPECT_GT(sd, 0.5) << name;
    EXPECT_LT(sd, 20.0) << name;
  }
  EXPECT_LT(std::abs(st.mean.yaw), 20.0) << name;
  EXPECT_LT(std::abs(st.mean.roll), 20.0) << name;
  // No half-turn flips anywhere; the head stays within a human range of its torso.
  for (const Eigen::Quaterniond& q : track.rotations) {
    YawPitchRoll a = Degrees(q);
    ASSERT_LT(std::abs(a.yaw), 90.0) << name;
    ASSERT_LT(std::abs(a.pitch), 60.0) << name;
    ASSERT_LT(std::abs(a.roll), 60.0) << name;
  }
  // Spine3 to head: a neck length, mostly upward.
  for (const Eigen::Vector3d& t : track.translations_m) {
    ASSERT_GT(t.y(), 0.12) << name;
    ASSERT_LT(t.norm(), 0.4) << name;
  }
  std::printf("%s: yaw std %.2f, pitch std %.2f, roll std %.2f, mean pitch %.2f degrees\n",
              name.c_str(), st.sd.yaw, st.sd.pitch, st.sd.roll, st.mean.pitch);
}

TEST(BvhRealTest, BeatHeaderMismatchIsReportedAndTheOverrideImports) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  const std::string path = SharedPath("corpus/beat/2_scott_0_1_1.bvh");
  Result<BvhFile> bvh = ReadBvh(path);
  ASSERT_TRUE(bvh.ok()) << bvh.error().ToString();
  size_t joints = 0;
  for (const BvhJoint& j : bvh->joints) joints += j.end_site ? 0 : 1;
  EXPECT_EQ(joints, 75u);
  EXPECT_EQ(bvh->declared_frames, 7669);
  EXPECT_EQ(bvh->frames(), 957);
  EXPECT_DOUBLE_EQ(bvh->frame_time_s, 0.008333);
  EXPECT_TRUE(bvh->frame_count_mismatch());

  ImportOptions options;
  Result<HeadTrack> track = ImportBvh(path, options);
  ASSERT_FALSE(track.ok());
  EXPECT_EQ(track.error().file, path);
  EXPECT_EQ(track.error().location, "line 430");
  for (const char* part :
       {"Frames: 7669", "957 frame rows", "subsampled by 8", "15 fps", "--frame-time 0.0666667"}) {
    EXPECT_NE(track.error().message.find(part), std::string::npos) << part;
  }

  // The manifest's options for this take.
  options.reference = "Spine3";
  options.head = "Head";
  options.frame_time_s = 0.06666666666666667;
  auto start = std::chrono::steady_clock::now();
  track = ImportHeadTrack(path, options);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  std::printf("BEAT import: %.3f s\n", seconds);
  EXPECT_EQ(track->size(), 957);
  EXPECT_NEAR(track->fps, 15.0, 1e-9);
  EXPECT_NEAR(track->duration_s(), 63.8, 1e-9);
  EXPECT_EQ(track->info.format, "bvh");
  EXPECT_EQ(track->info.head, "Head");
  EXPECT_EQ(track->info.reference, "Spine3");
  ASSERT_FALSE(track->info.notes.empty());
  EXPECT_NE(track->info.notes[0].find("7669"), std::string::npos);
  ExpectPlausible(*track, "BEAT");
  EXPECT_LT(std::abs(Stats(*track).mean.pitch), 5.0);

  // The head joint itself hardly moves: the motion comes through Neck/Neck1 by kinematics.
  int head = *FindBvhJoint(*bvh, "Head");
  // (Only the first frame holds a small Head rotation; every later one is exactly zero.)
  int moving_frames = 0;
  for (int64_t f = 0; f < bvh->frames(); ++f) {
    double angle = Eigen::AngleAxisd(BvhLocalRotation(*bvh, head, f)).angle() / kRadiansPerDegree;
    moving_frames += angle > 0.1 ? 1 : 0;
  }
  EXPECT_LE(moving_frames, 1);
  EXPECT_GT(Stats(*track).sd.yaw, 2.0);
}

TEST(BvhRealTest, ZeggsImportsAt30FpsWithPlausibleAngles) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  const std::string path = SharedPath("corpus/zeggs/067_Speech_2_x_1_0.bvh");
  ImportOptions options;
  auto start = std::chrono::steady_clock::now();
  Result<HeadTrack> track = ImportHeadTrack(path, options);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  std::printf("ZEGGS import: %.3f s\n", seconds);
  EXPECT_EQ(track->size(), 2065);
  EXPECT_NEAR(track->fps, 30.0, 1e-9);
  EXPECT_NEAR(track->duration_s(), 68.8333, 1e-3);
  EXPECT_EQ(track->info.reference, "Spine3");  // The default reference.
  EXPECT_TRUE(track->info.notes.empty());
  ExpectPlausible(*track, "ZEGGS");
  // This actress carries her upper spine forward and the head up against it (about -16
  // degrees); relative to the world the mean pitch is smaller.
  EXPECT_LT(std::abs(Stats(*track).mean.pitch), 25.0);
  options.reference = "world";
  Result<HeadTrack> world = ImportHeadTrack(path, options);
  ASSERT_TRUE(world.ok());
  EXPECT_LT(std::abs(Stats(*world).mean.pitch), 15.0);

  Result<BvhFile> bvh = ReadBvh(path);
  ASSERT_TRUE(bvh.ok());
  Result<BvhHeadSetup> setup = ResolveBvhHead(*bvh, {});
  ASSERT_TRUE(setup.ok());
  EXPECT_TRUE(setup->canonical_from_file.isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_DOUBLE_EQ(setup->metres_per_unit, 0.01);
  EXPECT_EQ(bvh->joints[0].channels[3], BvhChannel::kZrotation);
}

TEST(BvhRealTest, RealFilesSurviveAWriteReadRoundTrip) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  Result<BvhFile> bvh = ReadBvh(SharedPath("corpus/zeggs/067_Speech_2_x_1_0.bvh"));
  ASSERT_TRUE(bvh.ok());
  Result<std::string> text = FormatBvh(*bvh);
  ASSERT_TRUE(text.ok());
  Result<BvhFile> again = ParseBvh(*text);
  ASSERT_TRUE(again.ok());
  ExpectSameWithin(*bvh, *again, 0.5e-6 + 1e-9);
}

TEST(BvhRealTest, InspectListsJointsHeadCandidatesAndTheMismatch) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  Result<InspectReport> report =
      InspectMotionFile(SharedPath("corpus/beat/2_scott_0_1_1.bvh"), ImportOptions{});
  ASSERT_TRUE(report.ok()) << report.error().ToString();
  EXPECT_EQ(report->format, "bvh");
  EXPECT_EQ(report->frames, 957);
  EXPECT_NEAR(report->fps, 1.0 / 0.008333, 1e-9);
  EXPECT_EQ(report->items.size(), 75u);
  EXPECT_NE(std::find(report->head_items.begin(), report->head_items.end(), "Head"),
            report->head_items.end());
  EXPECT_EQ(std::find(report->head_items.begin(), report->head_items.end(), "Neck"),
            report->head_items.end());
  ASSERT_TRUE(report->has_angles);
  EXPECT_EQ(report->gap_frames, 0);
  EXPECT_GT(report->std_angles.yaw, 0.5 * kRadiansPerDegree);
  EXPECT_LT(report->min_angles.pitch, report->max_angles.pitch);
  int mismatch_notes = 0;
  for (const std::string& note : report->notes) {
    mismatch_notes += note.find("Frames: 7669") != std::string::npos;
  }
  EXPECT_EQ(mismatch_notes, 1);
}

}  // namespace
}  // namespace headmotion::motion
