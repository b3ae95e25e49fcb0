// headmotion motion: head motion from a video of a face.
//
// The importer runs three programs, none linked: ffprobe (streams, size, the presentation time
// of every frame), ffmpeg (frames decoded to raw RGBA) piped into facemesh/track.mjs (node:
// MediaPipe Face Mesh in Debian's headless Chromium through playwright-core), which writes 468
// 3-D landmarks per face per frame. The rest happens here, on plain data:
//
//   1. faces are linked into tracks over time (nearest centre within a face's size); the track
//      covering the most face area over the clip is the subject (several faces are reported);
//   2. the subject's stable landmarks (forehead, temples, nose bridge, eye corners; never jaw,
//      lips or brows) are scaled to one size, and the subject's own neutral shape is estimated
//      from the clip by iterated rigid alignment to the per-point median;
//   3. the neutral shape is turned into the face's own axes (X from the subject's right to left
//      across symmetric pairs, Y up the face's midline), so that a strong roll cannot leak yaw
//      into pitch;
//   4. each frame is a rigid fit (FitRigid) of that shape to the frame's landmarks: rotation,
//      translation (image motion scaled by the face's size) and the RMS residual; frames without
//      the face or whose residual is far above the clip's median are gaps;
//   5. the frame times of the container are resampled onto the video's average rate (a
//      variable-rate clip becomes a constant-rate track; a constant-rate clip is unchanged),
//      then smoothed by a symmetric 3-tap filter (no lag).
//
//   Result<HeadTrack> track = ImportVideo("talk.mp4", options);   // import.h
//
// ParseLandmarkStream and FitLandmarkTrack are the two halves that need no browser; the tests and
// the fuzzer use them directly.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion {

inline constexpr int kFaceMeshLandmarks = 468;

// One face of one frame: landmark k at (x[3k], x[3k+1], x[3k+2]) in Face Mesh's normalised
// image coordinates (x right and y down in [0, 1] of width and height, z in units of width).
using FaceLandmarks = std::array<float, 3 * kFaceMeshLandmarks>;

struct LandmarkFrame {
  std::vector<FaceLandmarks> faces;
};

// Incremental parser of track.mjs's output: per frame a line "frame INDEX FACES", then FACES
// lines of 1404 numbers ("nan" allowed for a missing coordinate). Frames must come in order
// from 0. Errors name `source` and the line.
class LandmarkStreamParser {
 public:
  explicit LandmarkStreamParser(std::string source, int max_faces = 8)
      : source_(std::move(source)), max_faces_(max_faces) {}
  Status Feed(std::string_view bytes);
  // Fails when the text stops inside a frame.
  Result<std::vector<LandmarkFrame>> Finish();

 private:
  Status Line(std::string_view line);
  std::string source_;
  int max_faces_;
  std::string pending_;
  int64_t line_number_ = 0;
  int faces_expected_ = 0;  // Face lines still due for the current frame.
  std::vector<LandmarkFrame> frames_;
};

Result<std::vector<LandmarkFrame>> ParseLandmarkStream(std::string_view text,
                                                       const std::string& source);

struct VideoFitOptions {
  int image_width = 0;  // Pixels; landmarks are scaled by these to undo the aspect ratio.
  int image_height = 0;
  // Distance between the outer eye corners used to turn image units into metres (adult mean
  // about 9 cm): sets the scale of the translation and of residual_mm.
  double eye_corner_distance_m = 0.09;
  // Camera distance assumed for depth from the face's apparent size (tz), metres.
  double nominal_distance_m = 0.6;
  // A frame whose residual exceeds this many times the clip's median residual is a failed fit.
  double max_residual_ratio = 4.0;
  // Faces whose centres are nearer than this fraction of the face's size link across frames.
  double link_distance = 0.5;
  // Iterations of the neutral-shape estimate (align to the median, take the median again).
  int shape_iterations = 4;
  // Each frame's fit also scales the neutral shape along the face's three axes, so that Face
  // Mesh's stretching of the stable points with expression does not turn into rotation (on the
  // StyleTalk clips Obama_clip2's pitch correlation with the 3DMM rose from 0.881 to 0.891 and
  // its RMS difference fell from 1.64 to 1.58 degrees, the other clips within 0.005; false: the
  // rigid fit alone). The residual stays the rigid fit's.
  bool fit_axis_scales = true;
  // A zero-phase [1 2 1] / 4 smoothing of the rotation and translation on the output grid
  // (frames with both neighbours valid): no lag, less frame-to-frame jitter; on the StyleTalk
  // clips it raised every axis's correlation of 1-frame changes by 0.01-0.15 and of 5-frame
  // changes by up to 0.02.
  bool smooth = true;
};

// What FitLandmarkTrack found, for the notes and `inspect`.
struct VideoFitReport {
  int64_t frames = 0;
  int64_t frames_with_face = 0;   // The subject seen.
  int64_t frames_many_faces = 0;  // Frames with more than one face.
  int max_faces = 0;
  int face_tracks = 0;      // Faces linked over time.
  int64_t failed_fits = 0;  // Residual too large (or a degenerate fit).
  double median_residual_mm = 0.0;
  double mean_confidence = 0.0;       // Over the frames with the subject, in [0, 1].
  std::vector<int> stable_landmarks;  // The Face Mesh indices fitted.
};

// Landmarks at the given presentation times (seconds, increasing) to a head track at `fps`
// starting at the first frame's time. Fails with kNotFound ("no face found in N frames") when
// no frame holds a face.
Result<HeadTrack> FitLandmarkTrack(const std::vector<LandmarkFrame>& frames,
                                   const std::vector<double>& times_s, double fps,
                                   const VideoFitOptions& options, VideoFitReport* report);

// The stable landmarks fitted (Face Mesh indices), and the symmetric pairs and midline points
// that fix the face's axes.
const std::vector<int>& StableFaceLandmarks();

// What ffprobe says about a video file.
struct VideoProbe {
  // The frame as displayed: a display rotation of 90 or 270 degrees (a phone held upright)
  // swaps the stored width and height. The importer decodes the frames so rotated.
  int width = 0;
  int height = 0;
  int rotation_deg = 0;  // The display matrix's rotation (0, 90, 180 or 270).

  double fps = 0.0;  // The average frame rate (avg_frame_rate), else r_frame_rate.
  std::string codec;
  std::string container;
  bool has_audio = false;
  std::vector<double> frame_times_s;  // Presentation time of each frame, increasing.
  std::vector<std::string> notes;     // Damage ffprobe reported, reordered timestamps.
};

Result<VideoProbe> ProbeVideo(const std::string& path);

// True when the file's first bytes are those of a container ffmpeg reads for video (MP4/MOV
// "ftyp"/"moov", Matroska/WebM EBML, AVI RIFF, MPEG-TS/PS, FLV, Ogg); used by format detection.
bool LooksLikeVideo(std::string_view first_bytes, std::string_view extension);

}  // namespace headmotion::motion
