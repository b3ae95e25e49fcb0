// headmotion render: a shaded ball head that makes head motion visible (the paper's Figure 4).
//
// The render stage turns head tracks into pictures: this ball head (one pose -> pixels), the
// side-by-side frame layout (frame_layout.h), MP4 video through an ffmpeg subprocess (video.h)
// and the rotation curves figure (motion_plot.h).
//
// The scene, in metres, in the canonical head frame of motion/head_track.h (+Y up, the face
// looks along +Z, +X is the subject's left):
//   - the rotation pivot (the top of the neck) is the origin;
//   - a skin-coloured skull (sphere, radius 9 cm) centred 10 cm above the pivot, a hair cap on
//     its top and back, a nose (ellipsoid) protruding along +Z, two dark eyes, a mouth and two
//     ears on +-X: all rotate with the head, R = Ry(yaw) Rx(pitch) Rz(roll) about the pivot,
//     and move with the translation;
//   - a neck (vertical cylinder below the pivot) that moves with the translation but never
//     rotates, so that the head's rotation reads against it;
//   - in the background, fixed: a 5 cm grid in the plane z = 0 and a dashed ring with a cross
//     marking the skull's outline and centre at rest, against which translation reads.
// Camera: perspective, on the +Z axis 1.2 m in front of the face at the height of the view's
// centre, looking along -Z at the face. Image axes: +X (the subject's left) is the viewer's
// right, +Y is up; +Z (toward the camera) makes the head larger. So a positive yaw turns the
// nose toward the image's right, a positive pitch (nodding down) moves it down, a positive roll
// (top toward the subject's right) tilts the head's top toward the image's left.
//
//   render::BallHeadRenderer renderer(640, 480, {});        // caches the background
//   render::Image image(640, 480);
//   render::HeadPose pose{track.rotations[i], track.translations_m[i] - rest, true};
//   renderer.Render(pose, &image, 0, 0);
//
// Rendering is analytic ray casting on the CPU (one ray per pixel inside the head's screen
// bounds, ray-ellipsoid and ray-cylinder intersections, Lambert shading with a specular
// highlight), with 2x2 supersampling only at silhouette and part edges.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::render {

// Packed 8-bit RGB, rows top to bottom without padding (ffmpeg's rawvideo "rgb24").
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3 bytes.

  Image() = default;
  Image(int w, int h);  // Black.
  uint8_t* pixel(int x, int y) { return rgb.data() + (static_cast<size_t>(y) * width + x) * 3; }
  const uint8_t* pixel(int x, int y) const {
    return rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
  }
};

// The image as PNG bytes, and written atomically to `path`.
Result<std::string> EncodePng(const Image& image);
Status WritePng(const Image& image, const std::string& path);

// One frame of one track, ready to draw.
struct HeadPose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // Canonical head frame.
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();       // Displacement from rest (metres).
  bool valid = true;  // False: no sample (a gap, or past the track's end); the head is omitted.
};

struct BallHeadOptions {
  // Height of the scene shown at the head's depth (metres); for a panel taller than wide, its
  // width. 0.44 m shows the head at about 40% of the panel's height with room for 10 cm moves.
  double view_height_m = 0.44;
  // Height of the view's centre above the pivot (metres): the skull is centred slightly above.
  double view_center_y_m = 0.06;
  // Camera distance from the plane z = 0 (metres); translation along z changes the head's size.
  double camera_distance_m = 1.2;
  // Multiplies the translation before drawing (1 = true scale; the skull radius is 9 cm).
  double translation_gain = 1.0;
  // 2x2 supersampling of pixels on an edge between parts or against the background.
  bool antialias = true;
  // The background grid (5 cm) and the rest outline.
  bool draw_reference = true;
};

// What a pixel shows (BallHeadRenderer::Render's optional map).
enum class BallHeadPart : uint8_t {
  kBackground = 0,
  kSkull = 1,
  kHair = 2,
  kNose = 3,
  kLeftEye = 4,  // The subject's left (+X): on the image's right in the front view.
  kRightEye = 5,
  kMouth = 6,
  kLeftEar = 7,
  kRightEar = 8,
  kNeck = 9,
  kTorso = 11,
};

// Draws the ball head into panels of one size. Construction renders the panel's background
// once; Render copies it and ray casts the head over it.
class BallHeadRenderer {
 public:
  // width, height: the panel's size in pixels (at least 16 x 16).
  BallHeadRenderer(int width, int height, const BallHeadOptions& options);

  int width() const { return width_; }
  int height() const { return height_; }
  const Image& background() const { return background_; }

  // Draws `pose` into the panel of `image` whose top-left corner is (x0, y0); the panel must lie
  // inside the image. An invalid pose draws the background only. When `parts` is given it
  // receives the part seen through each pixel's centre (width x height, rows top to bottom).
  void Render(const HeadPose& pose, Image* image, int x0, int y0,
              std::vector<BallHeadPart>* parts = nullptr) const;

  // Where a point of the scene (metres, world frame) lands in the panel (pixels, y down).
  Eigen::Vector2d Project(const Eigen::Vector3d& world_m) const;

 private:
  void DrawBackground();

  int width_ = 0;
  int height_ = 0;
  BallHeadOptions options_;
  double metres_per_px_ = 0.0;
  Image background_;
  std::vector<BallHeadPart> background_parts_;
};

// Head-local positions of the parts (metres), for tests and overlays.
Eigen::Vector3d NoseTipLocal();
Eigen::Vector3d SkullCenterLocal();
double SkullRadius();

}  // namespace headmotion::render
