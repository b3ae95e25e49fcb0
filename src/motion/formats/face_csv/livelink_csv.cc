// Live Link Face CSV output: the head's yaw, pitch and roll in the columns Epic's app writes,
// every blendshape and eye angle 0, so that Unreal's MetaHuman tools import the head motion.
#include <cmath>
#include <cstdio>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/face_csv/face_csv.h"
#include "motion/export_internal.h"

namespace headmotion::motion {

const std::array<const char*, 52> kArkitBlendshapes = {
    "EyeBlinkLeft",
    "EyeLookDownLeft",
    "EyeLookInLeft",
    "EyeLookOutLeft",
    "EyeLookUpLeft",
    "EyeSquintLeft",
    "EyeWideLeft",
    "EyeBlinkRight",
    "EyeLookDownRight",
    "EyeLookInRight",
    "EyeLookOutRight",
    "EyeLookUpRight",
    "EyeSquintRight",
    "EyeWideRight",
    "JawForward",
    "JawRight",
    "JawLeft",
    "JawOpen",
    "MouthClose",
    "MouthFunnel",
    "MouthPucker",
    "MouthRight",
    "MouthLeft",
    "MouthSmileLeft",
    "MouthSmileRight",
    "MouthFrownLeft",
    "MouthFrownRight",
    "MouthDimpleLeft",
    "MouthDimpleRight",
    "MouthStretchLeft",
    "MouthStretchRight",
    "MouthRollLower",
    "MouthRollUpper",
    "MouthShrugLower",
    "MouthShrugUpper",
    "MouthPressLeft",
    "MouthPressRight",
    "MouthLowerDownLeft",
    "MouthLowerDownRight",
    "MouthUpperUpLeft",
    "MouthUpperUpRight",
    "BrowDownLeft",
    "BrowDownRight",
    "BrowInnerUp",
    "BrowOuterUpLeft",
    "BrowOuterUpRight",
    "CheekPuff",
    "CheekSquintLeft",
    "CheekSquintRight",
    "NoseSneerLeft",
    "NoseSneerRight",
    "TongueOut",
};

namespace {

constexpr const char* kLiveLinkAngles[] = {"HeadYaw",     "HeadPitch",     "HeadRoll",
                                           "LeftEyeYaw",  "LeftEyePitch",  "LeftEyeRoll",
                                           "RightEyeYaw", "RightEyePitch", "RightEyeRoll"};
constexpr int kLiveLinkCurveCount = 61;  // 52 blendshapes and 9 angles.

// "HH:MM:SS:FF.fff" of `seconds` at `rate` timecode frames per second, the fraction of a frame
// rounded to thousandths.
std::string LiveLinkTimecode(double seconds, int rate) {
  const auto millis = static_cast<int64_t>(std::llround(seconds * rate * 1000.0));
  const int64_t frames = millis / 1000, whole_seconds = frames / rate;
  char text[48];
  std::snprintf(text, sizeof text, "%02lld:%02lld:%02lld:%02lld.%03lld",
                static_cast<long long>(whole_seconds / 3600 % 100),
                static_cast<long long>(whole_seconds / 60 % 60),
                static_cast<long long>(whole_seconds % 60), static_cast<long long>(frames % rate),
                static_cast<long long>(millis % 1000));
  return text;
}

}  // namespace

int LiveLinkTimecodeRate(double fps) {
  for (int rate : {24, 25}) {
    if (std::abs(fps - rate) < 1e-9 || std::abs(fps - 2 * rate) < 1e-9) return rate;
  }
  return 30;
}

Result<std::string> FormatLiveLinkCsv(const HeadTrack& track, bool header) {
  HM_RETURN_IF_ERROR(internal::CheckExportable(track, "Live Link Face CSV", false));
  if (track.start_time_s < 0.0 || track.time_s(track.size() - 1) >= 100.0 * 3600.0) {
    return MakeError(ErrorCode::kData, "", "start_time_s",
                     "Live Link Face timecodes cover 0 to 100 hours; the track lies outside");
  }
  const int rate = LiveLinkTimecodeRate(track.fps);
  std::string out;
  if (header) {
    out = "Timecode,BlendShapeCount";
    for (const char* name : kArkitBlendshapes) out += std::string(",") + name;
    for (const char* name : kLiveLinkAngles) out += std::string(",") + name;
    out += "\n";
  }
  std::string zeros;
  for (size_t k = 0; k < kArkitBlendshapes.size(); ++k) zeros += ",0";
  for (int64_t i = 0; i < track.size(); ++i) {
    if (!track.is_valid(i)) continue;  // The app skips frames it did not track.
    const YawPitchRoll a = ToYawPitchRoll(track.rotations[i]);
    // The inverse of the reader's mapping (ArkitHeadRotation): yaw and roll change sign.
    out += LiveLinkTimecode(track.time_s(i), rate) + "," + std::to_string(kLiveLinkCurveCount) +
           zeros + "," + FormatDouble(-a.yaw + 0.0) + "," + FormatDouble(a.pitch + 0.0) + "," +
           FormatDouble(-a.roll + 0.0) + ",0,0,0,0,0,0\n";
  }
  return out;
}

}  // namespace headmotion::motion
