// headmotion live: the bytes each protocol sends for one pose (the senders of sender.h put them
// on the wire; docs/live.md gives every layout).
//
//   std::vector<char> packet = live::EncodeVmc(pose, /*unix_time_s=*/0.0);
//   std::string line = live::PoseJson(pose) + "\n";
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/live/pose.h"

namespace headmotion::live {

// The JSON object of one pose (no newline): time_s, quaternion_wxyz, yaw_deg, pitch_deg,
// roll_deg, translation_m.
std::string PoseJson(const Pose& pose);

// VMC: one OSC bundle (time tag "immediately") holding /VMC/Ext/Root/Pos (identity root),
// /VMC/Ext/Bone/Pos "Head" with the Unity-frame pose, /VMC/Ext/OK 1 and /VMC/Ext/T (seconds).
std::vector<char> EncodeVmc(const Pose& pose);

// Generic OSC: one message per non-empty address. The position carries Unity x y z (metres),
// the rotation Unity Euler degrees x y z, the quaternion Unity x y z w.
struct OscAddresses {
  std::string position = "/tracking/trackers/head/position";
  std::string rotation = "/tracking/trackers/head/rotation";
  std::string quaternion;  // Off unless given.
};
std::vector<std::vector<char>> EncodeOsc(const Pose& pose, const OscAddresses& addresses);

// opentrack: six little-endian IEEE doubles, x y z (cm), yaw pitch roll (degrees).
std::vector<char> EncodeOpenTrack(const Pose& pose);

// Live Link Face (packet version 6), big-endian: version byte, device id and subject name
// (each an int32 byte count then UTF-8), frame number (int32), sub-frame (float32), frame rate
// numerator and denominator (int32), blend shape count (byte, 61) and 61 float32: the 52 ARKit
// blend shapes (zero), HeadYaw, HeadPitch, HeadRoll (radians), then both eyes (zero).
struct LiveLinkOptions {
  std::string subject = "headmotion";
  std::string device = "headmotion";
  int fps = 60;  // The frame rate the frame number counts in.
};
inline constexpr int kLiveLinkHeadYawIndex = 52;
inline constexpr int kLiveLinkValueCount = 61;
std::vector<char> EncodeLiveLink(const Pose& pose, const LiveLinkOptions& options);

}  // namespace headmotion::live
