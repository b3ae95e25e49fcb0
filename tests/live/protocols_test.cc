// Conformance of every UDP protocol and JSON lines: single-axis poses (yaw left only, pitch
// down only, roll only) are sent over loopback, decoded by the test's own decoders and checked
// in the receiver's convention.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "headmotion/live/sender.h"
#include "live/receivers.h"

namespace headmotion::live {
namespace {

using testing::UdpReceiver;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kAngle = 20.0;  // degrees

enum class Axis { kYawLeft, kPitchDown, kRollRight };
const Axis kAxes[] = {Axis::kYawLeft, Axis::kPitchDown, Axis::kRollRight};

// A pose turned by kAngle about one canonical axis: yaw > 0 turns the face to the subject's
// left, pitch > 0 nods it down, roll > 0 tilts the top of the head to the subject's right.
Pose SingleAxis(Axis axis) {
  motion::YawPitchRoll ypr;
  if (axis == Axis::kYawLeft) ypr.yaw = kAngle * kDeg;
  if (axis == Axis::kPitchDown) ypr.pitch = kAngle * kDeg;
  if (axis == Axis::kRollRight) ypr.roll = kAngle * kDeg;
  Pose pose;
  pose.time_s = 1.25;
  pose.rotation = motion::FromYawPitchRoll(ypr);
  pose.translation_m = {0.01, 0.02, 0.03};  // 1 cm to the subject's left, 2 up, 3 forward.
  return pose;
}

std::vector<uint8_t> SendOne(const std::string& url, const Pose& pose, UdpReceiver& receiver) {
  Result<SenderSet> set = SenderSet::Open({url}, SenderOptions{});
  EXPECT_TRUE(set) << (set ? "" : set.error().ToString());
  if (!set) return {};
  set->Send(pose);
  std::vector<SenderStats> stats = set->Close();
  EXPECT_EQ(stats.at(0).sent, 1);
  EXPECT_EQ(stats.at(0).dropped, 0);
  auto datagram = receiver.Receive(2000);
  EXPECT_TRUE(datagram.has_value()) << url;
  return datagram.value_or(std::vector<uint8_t>{});
}

std::string Loopback(const char* scheme, const UdpReceiver& r, const std::string& query = "") {
  return std::string(scheme) + "://127.0.0.1:" + std::to_string(r.port()) + query;
}

// Unity (left-handed, +X the avatar's right, +Y up, +Z the avatar's forward): where the face's
// forward and up vectors point after a rotation given as a Unity quaternion. Unity applies its
// quaternions with the usual formula on its own coordinates.
struct UnityView {
  Eigen::Vector3d forward, up;
};
UnityView ViewFromUnityQuaternion(double x, double y, double z, double w) {
  const Eigen::Quaterniond q(w, x, y, z);
  return {q * Eigen::Vector3d::UnitZ(), q * Eigen::Vector3d::UnitY()};
}
// Unity's Euler angles (degrees): Z first, then X, then Y, about the fixed axes.
UnityView ViewFromUnityEuler(double x, double y, double z) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(y * kDeg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(x * kDeg, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(z * kDeg, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  return {r * Eigen::Vector3d::UnitZ(), r * Eigen::Vector3d::UnitY()};
}

// What an avatar in Unity shows for each single-axis motion.
void ExpectUnityView(const UnityView& v, Axis axis) {
  const double s = std::sin(kAngle * kDeg);
  if (axis == Axis::kYawLeft) {  // The face turns to the avatar's left: -X.
    EXPECT_NEAR(v.forward.x(), -s, 1e-5);
    EXPECT_NEAR(v.forward.y(), 0.0, 1e-5);
    EXPECT_NEAR(v.up.y(), 1.0, 1e-5);
  } else if (axis == Axis::kPitchDown) {  // The face looks down.
    EXPECT_NEAR(v.forward.y(), -s, 1e-5);
    EXPECT_NEAR(v.forward.x(), 0.0, 1e-5);
  } else {  // The top of the head tilts to the avatar's right: +X.
    EXPECT_NEAR(v.up.x(), s, 1e-5);
    EXPECT_NEAR(v.forward.z(), 1.0, 1e-5);
  }
}

TEST(VmcSender, BundleWithHeadBoneInUnityFrame) {
  for (Axis axis : kAxes) {
    UdpReceiver receiver;
    const std::vector<uint8_t> bytes = SendOne(Loopback("vmc", receiver), SingleAxis(axis), receiver);
    std::optional<testing::OscPacket> packet = testing::ParseOsc(bytes);
    ASSERT_TRUE(packet);
    EXPECT_TRUE(packet->bundle);
    EXPECT_EQ(packet->time_tag, 1u);  // "Immediately".
    const testing::OscMessage* head = packet->Find("/VMC/Ext/Bone/Pos");
    ASSERT_NE(head, nullptr);
    ASSERT_EQ(head->args.size(), 8u);
    EXPECT_EQ(head->s(0), "Head");
    // Translation: 1 cm to the subject's left is Unity -X.
    EXPECT_NEAR(head->f(1), -0.01, 1e-6);
    EXPECT_NEAR(head->f(2), 0.02, 1e-6);
    EXPECT_NEAR(head->f(3), 0.03, 1e-6);
    ExpectUnityView(ViewFromUnityQuaternion(head->f(4), head->f(5), head->f(6), head->f(7)), axis);
    const testing::OscMessage* root = packet->Find("/VMC/Ext/Root/Pos");
    ASSERT_NE(root, nullptr);
    EXPECT_EQ(root->s(0), "root");
    EXPECT_FLOAT_EQ(root->f(7), 1.0f);
    const testing::OscMessage* ok = packet->Find("/VMC/Ext/OK");
    ASSERT_NE(ok, nullptr);
    EXPECT_EQ(std::get<int32_t>(ok->args.at(0)), 1);
    const testing::OscMessage* t = packet->Find("/VMC/Ext/T");
    ASSERT_NE(t, nullptr);
    EXPECT_FLOAT_EQ(t->f(0), 1.25f);
  }
}

TEST(OscSender, VrchatTrackerAddressesEulerInUnityConvention) {
  for (Axis axis : kAxes) {
    UdpReceiver receiver;
    Result<SenderSet> set = SenderSet::Open(
        {Loopback("osc", receiver, "?quaternion=/head/q")}, SenderOptions{});
    ASSERT_TRUE(set);
    set->Send(SingleAxis(axis));
    set->Close();
    const auto datagrams = receiver.ReceiveAll(2000, 200, 10);
    ASSERT_EQ(datagrams.size(), 3u);
    std::optional<testing::OscPacket> position = testing::ParseOsc(datagrams[0]);
    std::optional<testing::OscPacket> rotation = testing::ParseOsc(datagrams[1]);
    std::optional<testing::OscPacket> quaternion = testing::ParseOsc(datagrams[2]);
    ASSERT_TRUE(position && rotation && quaternion);
    EXPECT_FALSE(position->bundle);
    const testing::OscMessage& p = position->messages.at(0);
    const testing::OscMessage& r = rotation->messages.at(0);
    const testing::OscMessage& q = quaternion->messages.at(0);
    EXPECT_EQ(p.address, "/tracking/trackers/head/position");
    EXPECT_EQ(r.address, "/tracking/trackers/head/rotation");
    EXPECT_EQ(q.address, "/head/q");
    EXPECT_NEAR(p.f(0), -0.01, 1e-6);
    ExpectUnityView(ViewFromUnityEuler(r.f(0), r.f(1), r.f(2)), axis);
    ExpectUnityView(ViewFromUnityQuaternion(q.f(0), q.f(1), q.f(2), q.f(3)), axis);
    // In words: Unity's Y angle is negative for a turn to the left, X positive for a nod down.
    if (axis == Axis::kYawLeft) {
      EXPECT_NEAR(r.f(1), -kAngle, 1e-4);
    }
    if (axis == Axis::kPitchDown) {
      EXPECT_NEAR(r.f(0), kAngle, 1e-4);
    }
  }
}

TEST(OscSender, AddressesCanBeReplacedOrTurnedOff) {
  UdpReceiver receiver;
  Result<SenderSet> set = SenderSet::Open(
      {Loopback("osc", receiver, "?position=&rotation=/avatar/head")}, SenderOptions{});
  ASSERT_TRUE(set);
  set->Send(SingleAxis(Axis::kYawLeft));
  set->Close();
  const auto datagrams = receiver.ReceiveAll(2000, 200, 10);
  ASSERT_EQ(datagrams.size(), 1u);
  EXPECT_EQ(testing::ParseOsc(datagrams[0])->messages.at(0).address, "/avatar/head");
}

// opentrack: yaw > 0 turns right, pitch > 0 looks down, roll > 0 tilts the right ear down;
// x to the user's right, centimetres.
TEST(OpenTrackSender, SixLittleEndianDoubles) {
  for (Axis axis : kAxes) {
    UdpReceiver receiver;
    const std::vector<uint8_t> bytes =
        SendOne(Loopback("opentrack", receiver), SingleAxis(axis), receiver);
    std::optional<testing::OpenTrackValues> v = testing::ParseOpenTrack(bytes);
    ASSERT_TRUE(v);
    EXPECT_NEAR(v->x, -1.0, 1e-9);
    EXPECT_NEAR(v->y, 2.0, 1e-9);
    EXPECT_NEAR(v->z, 3.0, 1e-9);
    EXPECT_NEAR(v->yaw, axis == Axis::kYawLeft ? -kAngle : 0.0, 1e-9);
    EXPECT_NEAR(v->pitch, axis == Axis::kPitchDown ? kAngle : 0.0, 1e-9);
    EXPECT_NEAR(v->roll, axis == Axis::kRollRight ? kAngle : 0.0, 1e-9);
  }
}

// Live Link Face: HeadYaw > 0 turns the face to the subject's right, HeadPitch > 0 nods down,
// HeadRoll > 0 tilts the head's top to the subject's left (docs/formats/arkit-csv.md), radians.
TEST(LiveLinkSender, FacePacketHeadSlots) {
  for (Axis axis : kAxes) {
    UdpReceiver receiver;
    const std::vector<uint8_t> bytes = SendOne(
        Loopback("livelink", receiver, "?subject=MetaHuman&device=rig-1&fps=30"), SingleAxis(axis),
        receiver);
    std::optional<testing::LiveLinkFrame> f = testing::ParseLiveLink(bytes);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->version, 6);
    EXPECT_EQ(f->device, "rig-1");
    EXPECT_EQ(f->subject, "MetaHuman");
    EXPECT_EQ(f->rate_numerator, 30);
    EXPECT_EQ(f->rate_denominator, 1);
    EXPECT_EQ(f->frame, 37);  // 1.25 s at 30 fps = frame 37.5.
    EXPECT_NEAR(f->sub_frame, 0.5, 1e-6);
    ASSERT_EQ(f->values.size(), 61u);
    for (int i = 0; i < 52; ++i) EXPECT_EQ(f->values[i], 0.0f);
    const double a = kAngle * kDeg;
    EXPECT_NEAR(f->values[52], axis == Axis::kYawLeft ? -a : 0.0, 1e-6);    // HeadYaw
    EXPECT_NEAR(f->values[53], axis == Axis::kPitchDown ? a : 0.0, 1e-6);   // HeadPitch
    EXPECT_NEAR(f->values[54], axis == Axis::kRollRight ? -a : 0.0, 1e-6);  // HeadRoll
  }
}

TEST(JsonlSender, OneObjectPerPose) {
  for (Axis axis : kAxes) {
    std::ostringstream out;
    SenderOptions options;
    options.out = &out;
    Result<SenderSet> set = SenderSet::Open({"jsonl:-"}, options);
    ASSERT_TRUE(set);
    set->Send(SingleAxis(axis));
    set->Send(SingleAxis(axis));
    EXPECT_EQ(set->Close().at(0).sent, 2);
    std::istringstream lines(out.str());
    std::string line;
    int count = 0;
    while (std::getline(lines, line)) {
      ++count;
      const nlohmann::json j = nlohmann::json::parse(line);
      EXPECT_DOUBLE_EQ(j.at("time_s").get<double>(), 1.25);
      EXPECT_NEAR(j.at("yaw_deg").get<double>(), axis == Axis::kYawLeft ? kAngle : 0.0, 1e-9);
      EXPECT_NEAR(j.at("pitch_deg").get<double>(), axis == Axis::kPitchDown ? kAngle : 0.0, 1e-9);
      EXPECT_NEAR(j.at("roll_deg").get<double>(), axis == Axis::kRollRight ? kAngle : 0.0, 1e-9);
      const auto q = j.at("quaternion_wxyz");
      EXPECT_NEAR(q[0].get<double>(), std::cos(kAngle * kDeg / 2), 1e-12);
      EXPECT_DOUBLE_EQ(j.at("translation_m")[0].get<double>(), 0.01);
    }
    EXPECT_EQ(count, 2);
  }
}

TEST(UdpSender, AbsentReceiverCostsNothing) {
  int port = 0;
  {
    UdpReceiver gone;
    port = gone.port();
  }  // Closed: the port now answers with ICMP port unreachable.
  Result<SenderSet> set =
      SenderSet::Open({"opentrack://127.0.0.1:" + std::to_string(port)}, SenderOptions{});
  ASSERT_TRUE(set);
  for (int i = 0; i < 200; ++i) set->Send(SingleAxis(Axis::kYawLeft));
  const SenderStats stats = set->Close().at(0);
  EXPECT_EQ(stats.sent + stats.dropped, 200);
  EXPECT_EQ(stats.error, "");
}

}  // namespace
}  // namespace headmotion::live
