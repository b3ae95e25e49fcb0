// The video importer: ffprobe for the streams and frame times, ffmpeg decoding frames into the
// face tracker (facemesh/track.mjs in node + headless Chromium), the landmarks fitted here.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "headmotion/core/child_process.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/video/video.h"
#include "headmotion/motion/import.h"

#ifndef HEADMOTION_FACEMESH_DIR
#define HEADMOTION_FACEMESH_DIR ""
#endif

namespace headmotion::motion {
namespace {

// Frames are decoded at most this large on their long side: Face Mesh crops the face to 192 x
// 192 pixels, so more only costs time in the copy to the browser.
constexpr int kMaxTrackedSide = 960;
constexpr int kMaxFaces = 4;

Result<std::string> RequireProgram(const std::string& name, const char* package) {
  Result<std::string> found = FindProgram(name);
  if (!found) {
    return MakeError(ErrorCode::kNotFound, name + " not found; install Debian's " + package +
                                               " package (apt-get install " + package + ")");
  }
  return found;
}

std::optional<double> ParseRate(const std::string& text) {
  std::vector<std::string_view> parts = Split(text, '/');
  if (parts.size() == 1) return ParseDouble(parts[0]);
  if (parts.size() != 2) return std::nullopt;
  std::optional<double> num = ParseDouble(parts[0]);
  std::optional<double> den = ParseDouble(parts[1]);
  if (!num || !den || !(*den > 0) || !(*num > 0)) return std::nullopt;
  return *num / *den;
}

// The face tracker's folder: HEADMOTION_FACEMESH_DIR; else, for an installed program, the
// folder `cmake --install` puts beside it (<prefix>/share/headmotion/facemesh for
// <prefix>/bin/headmotion); else the source tree's.
std::string FacemeshDir() {
  const char* env = std::getenv("HEADMOTION_FACEMESH_DIR");
  if (env && *env) return env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed =
        exe.parent_path().parent_path() / "share" / "headmotion" / "facemesh";
    if (std::filesystem::exists(installed / "track.mjs", ec)) return installed.string();
  }
  return HEADMOTION_FACEMESH_DIR;
}

// The size frames are decoded at: the video's, halved until the long side fits; even.
std::pair<int, int> TrackedSize(int width, int height) {
  double scale = 1.0;
  while (std::max(width, height) * scale > kMaxTrackedSide) scale *= 0.5;
  auto even = [](double v) { return std::max(16, 2 * static_cast<int>(std::lround(v / 2.0))); };
  if (scale == 1.0) return {width, height};
  return {even(width * scale), even(height * scale)};
}

}  // namespace

bool LooksLikeVideo(std::string_view b, std::string_view extension) {
  auto at = [&](size_t offset, std::string_view tag) {
    return b.size() >= offset + tag.size() && b.substr(offset, tag.size()) == tag;
  };
  if (at(4, "ftyp") || at(4, "moov") || at(4, "mdat") || at(4, "wide") || at(4, "free")) {
    return true;  // ISO base media (MP4, MOV, 3GP); an audio-only .m4a fails in ProbeVideo.
  }
  if (at(0, "\x1A\x45\xDF\xA3")) return true;                         // Matroska, WebM
  if (at(0, "RIFF") && at(8, "AVI ")) return true;                    // AVI
  if (at(0, "FLV")) return true;                                      // Flash video
  if (at(0, std::string_view("\x00\x00\x01\xBA", 4))) return true;    // MPEG program stream
  if (b.size() > 188 && b[0] == 0x47 && b[188] == 0x47) return true;  // MPEG transport stream
  return extension == ".ogv" || extension == ".mp4" || extension == ".mov" || extension == ".mkv" ||
         extension == ".webm" || extension == ".avi" || extension == ".m4v";
}

Result<VideoProbe> ProbeVideo(const std::string& path) {
  Result<std::string> ffprobe = RequireProgram("ffprobe", "ffmpeg");
  if (!ffprobe) return ffprobe.error();
  Result<CapturedRun> streams =
      RunCapture({*ffprobe,
                  {"-v", "error", "-of", "json", "-show_entries",
                   "stream=index,codec_type,codec_name,width,height,avg_frame_rate,r_frame_rate:"
                   "stream_side_data=rotation:format=format_name",
                   "--", path}},
                 size_t{1} << 22);
  if (!streams) return streams.error().InFile(path);
  nlohmann::json doc = nlohmann::json::parse(streams->output, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    std::string why = streams->outcome.LastErrorLine();
    return MakeError(ErrorCode::kUnsupported, path, "",
                     "ffprobe cannot read it" + (why.empty() ? "" : ": " + why));
  }
  VideoProbe probe;
  if (doc.contains("format") && doc["format"].contains("format_name") &&
      doc["format"]["format_name"].is_string()) {
    probe.container = doc["format"]["format_name"].get<std::string>();
  }
  bool found = false;
  for (const auto& stream : doc.value("streams", nlohmann::json::array())) {
    const std::string type = stream.value("codec_type", "");
    if (type == "audio") probe.has_audio = true;
    if (type != "video" || found) continue;
    const std::string codec = stream.value("codec_name", "");
    if (codec == "mjpeg" || codec == "png") {
      // An album cover in an audio file is a one-frame "video" stream.
      if (ParseRate(stream.value("avg_frame_rate", "0/0")).value_or(0.0) <= 0.0) continue;
    }
    found = true;
    probe.codec = codec;
    probe.width = stream.value("width", 0);
    probe.height = stream.value("height", 0);
    // A display matrix (phones record upright video as landscape frames with one): ffmpeg
    // applies it when it decodes, so the frames come out as displayed.
    for (const auto& side : stream.value("side_data_list", nlohmann::json::array())) {
      if (side.is_object() && side.contains("rotation") && side["rotation"].is_number()) {
        const long turn = std::lround(side["rotation"].get<double>() / 90.0);
        probe.rotation_deg = static_cast<int>(((turn % 4) + 4) % 4) * 90;
      }
    }
    if (probe.rotation_deg % 180 != 0) std::swap(probe.width, probe.height);
    if (probe.rotation_deg != 0) {
      probe.notes.push_back("display rotation " + std::to_string(probe.rotation_deg) +
                            " degrees: frames decoded as displayed");
    }
    std::optional<double> rate = ParseRate(stream.value("avg_frame_rate", "0/0"));
    if (!rate || !(*rate > 0)) rate = ParseRate(stream.value("r_frame_rate", "0/0"));
    probe.fps = rate.value_or(0.0);
  }
  if (!found) {
    std::string why = streams->outcome.LastErrorLine();
    return MakeError(ErrorCode::kUnsupported, path, "",
                     why.empty() ? "no video stream" : "no video stream (ffprobe: " + why + ")");
  }
  if (probe.width < 16 || probe.height < 16 || probe.width > 16384 || probe.height > 16384) {
    return MakeError(ErrorCode::kUnsupported, path, "",
                     "video frame size " + std::to_string(probe.width) + "x" +
                         std::to_string(probe.height) + " not supported");
  }
  if (!(probe.fps > 0.5 && probe.fps <= 1000.0)) {
    return MakeError(ErrorCode::kUnsupported, path, "",
                     "video frame rate " + FormatDouble(probe.fps) + " not supported");
  }
  // Presentation times of the video packets (no decoding): sorted, they are the frames' times.
  Result<CapturedRun> packets =
      RunCapture({*ffprobe,
                  {"-v", "error", "-select_streams", "v:0", "-of", "csv=p=0", "-show_entries",
                   "packet=pts_time,dts_time", "--", path}},
                 size_t{1} << 28);
  if (!packets) return packets.error().InFile(path);
  for (std::string_view line : SplitLines(packets->output)) {
    std::vector<std::string_view> fields = Split(line, ',');
    if (fields.empty()) continue;
    std::optional<double> t = ParseDouble(Trim(fields[0]));
    if (!t && fields.size() > 1) t = ParseDouble(Trim(fields[1]));
    if (t) probe.frame_times_s.push_back(*t);
  }
  std::sort(probe.frame_times_s.begin(), probe.frame_times_s.end());
  probe.frame_times_s.erase(std::unique(probe.frame_times_s.begin(), probe.frame_times_s.end()),
                            probe.frame_times_s.end());
  std::string damage = packets->outcome.LastErrorLine();
  if (!damage.empty()) probe.notes.push_back("ffprobe: " + damage);
  return probe;
}

Result<HeadTrack> ImportVideo(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  if (!options.reference.empty() || !options.head.empty() || !options.markers.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, path, "options",
                     "reference, head and markers do not apply to a video");
  }
  Result<VideoProbe> probe = ProbeVideo(path);
  if (!probe) return probe.error();
  Result<std::string> ffmpeg = RequireProgram("ffmpeg", "ffmpeg");
  if (!ffmpeg) return ffmpeg.error();
  Result<std::string> node = RequireProgram("node", "nodejs");
  if (!node) return node.error();
  const std::string dir = FacemeshDir();
  const std::string script = dir + "/track.mjs";
  struct stat st {};
  if (dir.empty() || stat(script.c_str(), &st) != 0) {
    return MakeError(ErrorCode::kNotFound, path, "",
                     "the face tracker " +
                         (dir.empty() ? std::string("facemesh/track.mjs") : script) +
                         " is missing; set HEADMOTION_FACEMESH_DIR to the source tree's facemesh "
                         "folder");
  }
  const auto [width, height] = TrackedSize(probe->width, probe->height);
  std::vector<ChildCommand> pipeline = {
      {*ffmpeg,
       {"-nostdin", "-v", "error", "-i", path, "-map", "0:v:0", "-fps_mode", "passthrough", "-vf",
        "scale=" + std::to_string(width) + ":" + std::to_string(height), "-f", "rawvideo",
        "-pix_fmt", "rgba", "-"}},
      {*node,
       {script, "--width", std::to_string(width), "--height", std::to_string(height), "--max-faces",
        std::to_string(kMaxFaces)}},
  };
  if (const char* chromium = std::getenv("CHROMIUM"); chromium && *chromium) {
    pipeline[1].args.push_back("--chromium");
    pipeline[1].args.push_back(chromium);
  }
  LandmarkStreamParser parser(script + " output", kMaxFaces);
  Result<std::vector<ChildOutcome>> ran =
      RunPipeline(pipeline, [&](std::string_view bytes) { return parser.Feed(bytes); });
  if (!ran) return ran.error().InFile(path);
  const ChildOutcome& decoder = (*ran)[0];
  const ChildOutcome& tracker = (*ran)[1];
  if (tracker.exit_code != 0) {
    std::string why = tracker.LastErrorLine();
    if (why.empty()) why = "exit code " + std::to_string(tracker.exit_code);
    // Exit code 3: a prerequisite is missing; the line names what to install.
    return MakeError(tracker.exit_code == 3 ? ErrorCode::kNotFound : ErrorCode::kIo, path, "",
                     "face tracker: " + why);
  }
  Result<std::vector<LandmarkFrame>> frames = parser.Finish();
  if (!frames) return frames.error();

  std::vector<std::string> notes = probe->notes;
  const std::string damage = decoder.LastErrorLine();
  if (frames->empty()) {
    return MakeError(ErrorCode::kFormat, path, "",
                     "no frame could be decoded" + (damage.empty() ? "" : ": " + damage));
  }
  if (decoder.exit_code != 0 || !damage.empty()) {
    notes.push_back("damaged video: decoding stopped or failed after frame " +
                    std::to_string(frames->size()) + " (ffmpeg: " +
                    (damage.empty() ? "exit code " + std::to_string(decoder.exit_code) : damage) +
                    "); the frames before the damage are imported");
  }
  // Frame times: the container's, when there are as many as decoded frames; else the nominal.
  std::vector<double> times = probe->frame_times_s;
  if (times.size() < frames->size()) {
    if (!times.empty()) {
      notes.push_back(std::to_string(frames->size()) + " frames decoded but " +
                      std::to_string(times.size()) + " timestamps: frame times from the rate");
    }
    times.clear();
    for (size_t i = 0; i < frames->size(); ++i)
      times.push_back(static_cast<double>(i) / probe->fps);
  } else {
    times.resize(frames->size());
  }
  const double fps = RequestedFrameRate(options).value_or(probe->fps);
  VideoFitOptions fit_options;
  fit_options.image_width = width;
  fit_options.image_height = height;
  VideoFitReport report;
  Result<HeadTrack> track = FitLandmarkTrack(*frames, times, fps, fit_options, &report);
  if (!track) return track.error().InFile(path);
  track->info.format = MotionFormatName(MotionFormat::kVideo);
  track->info.reference = "camera";
  track->info.head = "face mesh (" + std::to_string(report.stable_landmarks.size()) +
                     " stable landmarks: forehead, temples, nose bridge, eye corners)";
  track->info.notes = notes;
  track->info.notes.push_back(
      "face in " + std::to_string(report.frames_with_face) + " of " +
      std::to_string(report.frames) + " frames; median fit residual " +
      FormatDouble(report.median_residual_mm, 3) + " mm; mean confidence " +
      FormatDouble(report.mean_confidence, 3) +
      (report.failed_fits ? "; " + std::to_string(report.failed_fits) + " failed fits" : ""));
  if (report.max_faces > 1) {
    track->info.notes.push_back("several faces: up to " + std::to_string(report.max_faces) +
                                " in a frame (" + std::to_string(report.frames_many_faces) +
                                " frames, " + std::to_string(report.face_tracks) +
                                " faces over time); tracked the largest consistent one");
  }
  if (width != probe->width || height != probe->height) {
    track->info.notes.push_back("frames tracked at " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  const double first = times.front();
  const double last = times.back();
  if (static_cast<double>(times.size()) < (last - first) * fps * 0.98 + 1.0 - 1e-6 ||
      static_cast<double>(times.size()) > (last - first) * fps * 1.02 + 1.0 + 1e-6) {
    track->info.notes.push_back("variable frame rate: " + std::to_string(times.size()) +
                                " frames resampled to " + FormatDouble(fps, 6) + " fps");
  }
  return track;
}

Result<InspectReport> InspectVideo(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<VideoProbe> probe = ProbeVideo(path);
  if (!probe) return probe.error();
  InspectReport report;
  report.format = MotionFormatName(MotionFormat::kVideo);
  report.fps = probe->fps;
  report.frames = static_cast<int64_t>(probe->frame_times_s.size());
  report.items.push_back("video " + probe->codec + " " + std::to_string(probe->width) + "x" +
                         std::to_string(probe->height) + " " + FormatDouble(probe->fps, 6) +
                         " fps (" + probe->container + ")");
  report.head_items.push_back(report.items.back());
  report.items.push_back(probe->has_audio ? "audio" : "no audio stream");
  report.notes = probe->notes;
  return report;
}

}  // namespace headmotion::motion
