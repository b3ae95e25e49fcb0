#include "headmotion/live/encode.h"

#include <oscpack/osc/OscOutboundPacketStream.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

namespace headmotion::live {
namespace {

// Big enough for every packet below (the VMC bundle is about 200 bytes).
constexpr size_t kOscBufferBytes = 1024;

std::vector<char> Finish(const osc::OutboundPacketStream& stream) {
  return std::vector<char>(stream.Data(), stream.Data() + stream.Size());
}

void AppendBigEndian32(std::vector<char>& out, uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>((value >> shift) & 0xffu));
}

void AppendString(std::vector<char>& out, const std::string& text) {
  AppendBigEndian32(out, static_cast<uint32_t>(text.size()));
  out.insert(out.end(), text.begin(), text.end());
}

void AppendFloat(std::vector<char>& out, double value) {
  AppendBigEndian32(out, std::bit_cast<uint32_t>(static_cast<float>(value)));
}

}  // namespace

std::string PoseJson(const Pose& pose) {
  const EulerDegrees e = ToEulerDegrees(pose);
  const Eigen::Quaterniond q = pose.rotation.normalized();
  // In the documented order; + 0.0 turns a negative zero into zero.
  nlohmann::ordered_json j = {
      {"time_s", pose.time_s},
      {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
      {"yaw_deg", e.yaw + 0.0},
      {"pitch_deg", e.pitch + 0.0},
      {"roll_deg", e.roll + 0.0},
      {"translation_m", {pose.translation_m.x(), pose.translation_m.y(), pose.translation_m.z()}},
  };
  if (pose.bone_count > 0) {
    nlohmann::ordered_json bones = nlohmann::ordered_json::object();
    for (int b = 0; b < pose.bone_count; ++b) {
      const Eigen::Quaterniond& l = pose.bones[static_cast<size_t>(b)].local;
      bones[std::string(pose.bones[static_cast<size_t>(b)].name)] = {l.w(), l.x(), l.y(), l.z()};
    }
    j["bones"] = std::move(bones);
  }
  return j.dump();
}

std::vector<char> EncodeVmc(const Pose& pose) {
  const UnityPose u = ToUnity(pose);
  char buffer[kOscBufferBytes];
  osc::OutboundPacketStream stream(buffer, sizeof(buffer));
  stream << osc::BeginBundleImmediate;
  stream << osc::BeginMessage("/VMC/Ext/Root/Pos") << "root" << 0.0f << 0.0f << 0.0f << 0.0f << 0.0f
         << 0.0f << 1.0f << osc::EndMessage;
  stream << osc::BeginMessage("/VMC/Ext/Bone/Pos") << "Head" << static_cast<float>(u.position_m.x())
         << static_cast<float>(u.position_m.y()) << static_cast<float>(u.position_m.z())
         << static_cast<float>(u.qx) << static_cast<float>(u.qy) << static_cast<float>(u.qz)
         << static_cast<float>(u.qw) << osc::EndMessage;
  stream << osc::BeginMessage("/VMC/Ext/OK") << static_cast<osc::int32>(1) << osc::EndMessage;
  stream << osc::BeginMessage("/VMC/Ext/T") << static_cast<float>(pose.time_s) << osc::EndMessage;
  stream << osc::EndBundle;
  return Finish(stream);
}

std::vector<std::vector<char>> EncodeOsc(const Pose& pose, const OscAddresses& addresses) {
  const UnityPose u = ToUnity(pose);
  std::vector<std::vector<char>> packets;
  auto message = [&](const std::string& address, std::initializer_list<double> values) {
    if (address.empty()) return;
    char buffer[kOscBufferBytes];
    osc::OutboundPacketStream stream(buffer, sizeof(buffer));
    stream << osc::BeginMessage(address.c_str());
    for (double v : values) stream << static_cast<float>(v);
    stream << osc::EndMessage;
    packets.push_back(Finish(stream));
  };
  message(addresses.position, {u.position_m.x(), u.position_m.y(), u.position_m.z()});
  message(addresses.rotation, {u.euler_deg.x(), u.euler_deg.y(), u.euler_deg.z()});
  message(addresses.quaternion, {u.qx, u.qy, u.qz, u.qw});
  return packets;
}

std::vector<char> EncodeOpenTrack(const Pose& pose) {
  const OpenTrackPose ot = ToOpenTrack(pose);
  const double values[6] = {ot.x_cm, ot.y_cm, ot.z_cm, ot.yaw_deg, ot.pitch_deg, ot.roll_deg};
  std::vector<char> out;
  for (double v : values) {
    const uint64_t bits = std::bit_cast<uint64_t>(v);
    for (int shift = 0; shift < 64; shift += 8)
      out.push_back(static_cast<char>((bits >> shift) & 0xffu));
  }
  return out;
}

std::vector<char> EncodeLiveLink(const Pose& pose, const LiveLinkOptions& options) {
  std::vector<char> out;
  out.push_back(6);  // Packet version.
  AppendString(out, options.device);
  AppendString(out, options.subject);
  const double frames = pose.time_s * options.fps;
  const double whole = std::floor(frames);
  AppendBigEndian32(out, static_cast<uint32_t>(static_cast<int32_t>(whole)));
  AppendFloat(out, frames - whole);
  AppendBigEndian32(out, static_cast<uint32_t>(options.fps));
  AppendBigEndian32(out, 1u);
  out.push_back(static_cast<char>(kLiveLinkValueCount));
  const LiveLinkHead head = ToLiveLink(pose);
  for (int i = 0; i < kLiveLinkValueCount; ++i) {
    double value = 0.0;
    if (i == kLiveLinkHeadYawIndex) value = head.yaw_rad;
    if (i == kLiveLinkHeadYawIndex + 1) value = head.pitch_rad;
    if (i == kLiveLinkHeadYawIndex + 2) value = head.roll_rad;
    AppendFloat(out, value);
  }
  return out;
}

}  // namespace headmotion::live
