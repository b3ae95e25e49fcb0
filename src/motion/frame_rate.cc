// Plausible frame rates and the messages that name them.
#include "headmotion/motion/frame_rate.h"

#include <cmath>

#include "headmotion/core/text.h"

namespace headmotion::motion {
namespace {

std::string Number(double value) { return FormatDouble(value, 6); }

std::string PlausibleRates() {
  return Number(kMinFrameRate) + " to " + Number(kMaxFrameRate) + " fps";
}

}  // namespace

std::string FrameRateProblem(double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    return "needs a positive, finite frame rate (plausible: " + PlausibleRates() + "), found " +
           Number(fps);
  }
  if (fps < kMinFrameRate || fps > kMaxFrameRate) {
    return Number(fps) + " fps is outside the plausible frame rates " + PlausibleRates();
  }
  return "";
}

std::string FrameTimeProblem(double seconds) {
  const std::string plausible = Number(1.0 / kMaxFrameRate) + " to " + Number(1.0 / kMinFrameRate) +
                                " s (" + PlausibleRates() + ")";
  if (!(seconds > 0.0) || !std::isfinite(seconds)) {
    return "needs a positive, finite frame time (plausible: " + plausible + "), found " +
           Number(seconds);
  }
  // Compared as a duration, so that the limits themselves pass despite rounding of 1 / x.
  if (seconds < 1.0 / kMaxFrameRate || seconds > 1.0 / kMinFrameRate) {
    return Number(seconds) + " s is outside the plausible frame times " + plausible;
  }
  return "";
}

Status CheckFrameRate(double fps, ErrorCode code, const std::string& file,
                      const std::string& location) {
  std::string why = FrameRateProblem(fps);
  if (why.empty()) return Status::Ok();
  return MakeError(code, file, location, why);
}

}  // namespace headmotion::motion
