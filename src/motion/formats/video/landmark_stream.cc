// The face tracker's text output (facemesh/track.mjs) parsed into landmark frames.
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/video/video.h"

namespace headmotion::motion {
namespace {

// Frames and faces are bounded so that hostile input cannot ask for unbounded memory: a day of
// video at 120 fps.
constexpr int64_t kMaxLandmarkFrames = int64_t{120} * 60 * 60 * 24;

bool ParseFloat(std::string_view token, float& value) {
  if (token == "nan") {
    value = std::numeric_limits<float>::quiet_NaN();
    return true;
  }
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end && std::isfinite(value);
}

}  // namespace

Status LandmarkStreamParser::Feed(std::string_view bytes) {
  pending_.append(bytes);
  size_t start = 0;
  for (;;) {
    const size_t end = pending_.find('\n', start);
    if (end == std::string::npos) break;
    HM_RETURN_IF_ERROR(Line(std::string_view(pending_).substr(start, end - start)));
    start = end + 1;
  }
  pending_.erase(0, start);
  if (pending_.size() > size_t{1} << 20) {
    return MakeError(ErrorCode::kFormat, source_, "line " + std::to_string(line_number_ + 1),
                     "line longer than 1 MiB");
  }
  return Status::Ok();
}

Status LandmarkStreamParser::Line(std::string_view line) {
  ++line_number_;
  const std::string where = "line " + std::to_string(line_number_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (faces_expected_ == 0) {
    std::vector<std::string_view> fields = Split(line, ' ');
    if (fields.size() != 3 || fields[0] != "frame") {
      return MakeError(ErrorCode::kFormat, source_, where, "expected 'frame INDEX FACES'");
    }
    std::optional<long long> index = ParseInt(fields[1]);
    std::optional<long long> faces = ParseInt(fields[2]);
    if (!index || *index != static_cast<long long>(frames_.size())) {
      return MakeError(ErrorCode::kFormat, source_, where,
                       "frame index '" + std::string(fields[1]) + "', expected " +
                           std::to_string(frames_.size()));
    }
    if (!faces || *faces < 0 || *faces > max_faces_) {
      return MakeError(ErrorCode::kFormat, source_, where,
                       "face count '" + std::string(fields[2]) + "' not in [0, " +
                           std::to_string(max_faces_) + "]");
    }
    if (static_cast<int64_t>(frames_.size()) >= kMaxLandmarkFrames) {
      return MakeError(ErrorCode::kFormat, source_, where, "too many frames");
    }
    frames_.emplace_back();
    frames_.back().faces.reserve(static_cast<size_t>(*faces));
    faces_expected_ = static_cast<int>(*faces);
    return Status::Ok();
  }
  FaceLandmarks face;
  size_t count = 0;
  size_t pos = 0;
  while (pos <= line.size()) {
    size_t next = line.find(' ', pos);
    if (next == std::string_view::npos) next = line.size();
    std::string_view token = line.substr(pos, next - pos);
    if (count >= face.size()) {
      return MakeError(ErrorCode::kFormat, source_, where,
                       "more than " + std::to_string(face.size()) + " landmark coordinates");
    }
    if (!ParseFloat(token, face[count])) {
      return MakeError(ErrorCode::kFormat, source_, where,
                       "coordinate " + std::to_string(count + 1) + " '" +
                           EscapeForTerminal(token.substr(0, 32)) + "' is not a number");
    }
    ++count;
    pos = next + 1;
  }
  if (count != face.size()) {
    return MakeError(
        ErrorCode::kFormat, source_, where,
        std::to_string(count) + " landmark coordinates, expected " + std::to_string(face.size()));
  }
  frames_.back().faces.push_back(face);
  --faces_expected_;
  return Status::Ok();
}

Result<std::vector<LandmarkFrame>> LandmarkStreamParser::Finish() {
  if (!pending_.empty()) HM_RETURN_IF_ERROR(Line(pending_));
  pending_.clear();
  if (faces_expected_ > 0) {
    return MakeError(ErrorCode::kFormat, source_, "line " + std::to_string(line_number_ + 1),
                     "output ends inside frame " + std::to_string(frames_.size() - 1));
  }
  return std::move(frames_);
}

Result<std::vector<LandmarkFrame>> ParseLandmarkStream(std::string_view text,
                                                       const std::string& source) {
  LandmarkStreamParser parser(source);
  HM_RETURN_IF_ERROR(parser.Feed(text));
  return parser.Finish();
}

}  // namespace headmotion::motion
