#include "headmotion/render/ball_head.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "render/overlay.h"

namespace headmotion::render {
namespace {

using Eigen::Vector3d;

struct Color {
  double r, g, b;
};

struct Surface {
  Color albedo;
  double specular;   // Highlight strength.
  double shininess;  // Blinn exponent.
};

struct Ellipsoid {
  Vector3d center;  // Head-local for head parts, world for the torso (metres).
  Vector3d radii;
  Surface surface;
};

constexpr double kSkullRadius = 0.09;
const Vector3d kSkullCenter(0.0, 0.10, 0.0);
constexpr Surface kSkin{{0.92, 0.74, 0.60}, 0.18, 20.0};
constexpr Surface kNeckSkin{{0.84, 0.66, 0.54}, 0.08, 10.0};

// The parts that rotate with the head. The index + 1 is the part's id (0 = background).
constexpr int kHeadParts = 8;
const std::array<Ellipsoid, kHeadParts>& HeadParts() {
  static const std::array<Ellipsoid, kHeadParts> parts = {{
      {kSkullCenter, Vector3d::Constant(kSkullRadius), kSkin},
      // Hair: a slightly larger sphere shifted up and back shows as a cap on the top and back,
      // whose hairline makes pitch and roll readable from the front.
      {Vector3d(0.0, 0.115, -0.014), Vector3d(0.093, 0.090, 0.092), {{0.30, 0.20, 0.14}, 0.12, 12}},
      // Nose: its tip at z = 0.127.
      {Vector3d(0.0, 0.095, 0.095), Vector3d(0.016, 0.022, 0.032), {{0.90, 0.56, 0.46}, 0.25, 24}},
      // Eyes: left (+X) and right.
      {Vector3d(0.033, 0.122, 0.079), Vector3d::Constant(0.013), {{0.07, 0.07, 0.09}, 0.9, 60}},
      {Vector3d(-0.033, 0.122, 0.079), Vector3d::Constant(0.013), {{0.07, 0.07, 0.09}, 0.9, 60}},
      // Mouth.
      {Vector3d(0.0, 0.058, 0.078), Vector3d(0.028, 0.007, 0.012), {{0.62, 0.22, 0.24}, 0.2, 20}},
      // Ears: left (+X) and right.
      {Vector3d(0.090, 0.105, -0.005),
       Vector3d(0.014, 0.030, 0.020),
       {{0.86, 0.64, 0.52}, 0.1, 10}},
      {Vector3d(-0.090, 0.105, -0.005),
       Vector3d(0.014, 0.030, 0.020),
       {{0.86, 0.64, 0.52}, 0.1, 10}},
  }};
  return parts;
}
constexpr int kNeckId = kHeadParts + 1;   // The neck's side.
constexpr int kNeckCapId = kNeckId + 1;   // The sphere closing its top (inside the skull).
constexpr int kTorsoId = kNeckCapId + 1;  // Only in the background.
static_assert(kNeckId == static_cast<int>(BallHeadPart::kNeck) &&
              kTorsoId == static_cast<int>(BallHeadPart::kTorso));

// Shoulders: fixed in the world (drawn once into the background), the body the head moves
// against. The neck joins them to the head: a capsule from a fixed point inside the torso to
// the pivot, which moves (and tilts) with the translation and never rotates with the head.
const Ellipsoid kTorso{
    Vector3d(0.0, -0.165, -0.03), Vector3d(0.20, 0.10, 0.10), {{0.33, 0.42, 0.56}, 0.08, 8.0}};
const Vector3d kNeckBase(0.0, -0.10, -0.01);
const Vector3d kNeckTopLocal(0.0, 0.0, -0.01);
constexpr double kNeckRadius = 0.045;

const Vector3d kLight = Vector3d(-0.45, 0.55, 0.70).normalized();  // Upper left, from the front.
const Vector3d kFill = Vector3d(0.60, -0.10, 0.45).normalized();
// The highlight's half vector for a viewer along +Z (the view direction varies by a few degrees
// across the head at 1.2 m, too little to see in the highlight).
const Vector3d kHalf = (kLight + Vector3d::UnitZ()).normalized();
constexpr double kAmbient = 0.30;
constexpr double kDiffuse = 0.72;
constexpr double kFillDiffuse = 0.18;

constexpr Color kBackgroundTop{0.94, 0.95, 0.97};
constexpr Color kBackgroundBottom{0.83, 0.85, 0.89};
constexpr Rgb8 kReferenceInk{60, 90, 160};

uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5); }

struct Hit {
  double s = std::numeric_limits<double>::infinity();  // Ray parameter (units of |d|).
  int id = 0;                                          // 0: background.
};

// An ellipsoid prepared for one pose: rays in the space where it is the unit sphere.
struct PreparedEllipsoid {
  // Ray direction in that space for continuous pixel coordinates (x, y): d00 + x dx + y dy.
  Vector3d d00, dx, dy;
  Vector3d o;                            // The camera in that space.
  double c = 0;                          // o.o - 1 (> 0: the camera is outside).
  double highlight_floor = 0;            // n.h below which the highlight is invisible (< 1/256).
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // Screen bounds (inclusive pixels), clipped.

  bool Intersect(double x, double y, double* s) const {
    const Vector3d d = d00 + x * dx + y * dy;
    const double a = d.squaredNorm();
    const double b = o.dot(d);
    const double disc = b * b - a * c;
    if (disc < 0.0) return false;
    *s = (-b - std::sqrt(disc)) / a;
    return *s > 0.0;
  }

  // Pixels of row y (ray through its centres) that may meet the ellipsoid: the disc of the
  // ray-sphere quadratic is itself quadratic in x, so its roots bound the row exactly.
  void RowSpan(int y, int* lo, int* hi) const {
    *lo = x0;
    *hi = x1;
    if (y < y0 || y > y1) {
      *hi = *lo - 1;
      return;
    }
    const Vector3d a_vec = d00 + (y + 0.5) * dy;
    const double p = o.dot(a_vec), q = o.dot(dx);
    const double a2 = q * q - c * dx.squaredNorm();
    const double b2 = p * q - c * a_vec.dot(dx);
    const double c2 = p * p - c * a_vec.squaredNorm();
    if (!(a2 < 0.0)) return;  // Unbounded along the row: keep the box.
    const double disc = b2 * b2 - a2 * c2;
    if (disc < 0.0) {
      *hi = *lo - 1;
      return;
    }
    const double r = std::sqrt(disc);
    const double xa = (-b2 + r) / a2, xb = (-b2 - r) / a2;  // a2 < 0: xa <= xb.
    *lo = std::max(x0, static_cast<int>(std::floor(xa - 0.5)) - 1);
    *hi = std::min(x1, static_cast<int>(std::ceil(xb - 0.5)) + 1);
  }
};

// The camera and the scene for one pose; traces and shades rays through pixel coordinates.
class Tracer {
 public:
  Tracer(int width, int height, double metres_per_px, const BallHeadOptions& options)
      : width_(width), height_(height), options_(options) {
    const double dist = options.camera_distance_m;
    eye_ = Vector3d(0.0, options.view_center_y_m, dist);
    d00_ = Vector3d(-0.5 * width * metres_per_px, 0.5 * height * metres_per_px, -dist);
    ddx_ = Vector3d(metres_per_px, 0, 0);
    ddy_ = Vector3d(0, -metres_per_px, 0);
    mpp_ = metres_per_px;
    torso_ = Prepare(kTorso, Eigen::Matrix3d::Identity(), Vector3d::Zero());
  }

  // The head in `pose` (translation already scaled).
  void SetHead(const Eigen::Matrix3d& rot, const Vector3d& t) {
    rot_ = rot;
    inv_ = rot.transpose();
    t_ = t;
    for (int k = 0; k < kHeadParts; ++k) head_[k] = Prepare(HeadParts()[k], rot, t);
    neck_top_ = rot * kNeckTopLocal + t;
    const Vector3d axis = neck_top_ - kNeckBase;
    neck_length_ = axis.norm();
    neck_axis_ = axis / neck_length_;
    const Vector3d delta = eye_ - kNeckBase;
    neck_delta_perp_ = delta - delta.dot(neck_axis_) * neck_axis_;
    neck_delta_along_ = delta.dot(neck_axis_);
    Bounds(kNeckBase.cwiseMin(neck_top_).array() - kNeckRadius,
           kNeckBase.cwiseMax(neck_top_).array() + kNeckRadius, &nx0_, &ny0_, &nx1_, &ny1_);
  }

  // Union of the screen bounds of what SetHead placed; false when nothing is on screen.
  bool HeadBounds(int* x0, int* y0, int* x1, int* y1) const {
    *x0 = nx0_, *y0 = ny0_, *x1 = nx1_, *y1 = ny1_;
    for (const PreparedEllipsoid& p : head_) {
      if (p.x1 < p.x0) continue;
      *x0 = std::min(*x0, p.x0);
      *y0 = std::min(*y0, p.y0);
      *x1 = std::max(*x1, p.x1);
      *y1 = std::max(*y1, p.y1);
    }
    return *x1 >= *x0 && *y1 >= *y0;
  }
  const PreparedEllipsoid& torso() const { return torso_; }
  const PreparedEllipsoid& head_part(int k) const { return head_[k]; }

  // The nearest head part or neck at (x, y); `spans` (one [lo, hi] per head part for the
  // current row) skips parts the row cannot meet, null tests each part's box instead. A hit
  // behind the torso (already in the background) counts as background.
  Hit TraceHead(double x, double y, const std::array<std::array<int, 2>, kHeadParts>* spans) const {
    Hit hit;
    double s;
    const int px = static_cast<int>(x), py = static_cast<int>(y);
    for (int k = 0; k < kHeadParts; ++k) {
      const PreparedEllipsoid& p = head_[k];
      if (spans != nullptr) {
        if (px < (*spans)[k][0] || px > (*spans)[k][1]) continue;
      } else if (px < p.x0 || px > p.x1 || py < p.y0 || py > p.y1) {
        continue;
      }
      if (p.Intersect(x, y, &s) && s < hit.s) hit = {s, k + 1};
    }
    if (px >= nx0_ && px <= nx1_ && py >= ny0_ && py <= ny1_) {
      const Vector3d d = Ray(x, y);
      // The capsule's side: the ray against the infinite cylinder, kept between its ends.
      const double along = d.dot(neck_axis_);
      const Vector3d d_perp = d - along * neck_axis_;
      const double a = d_perp.squaredNorm();
      const double b = neck_delta_perp_.dot(d_perp);
      const double c = neck_delta_perp_.squaredNorm() - kNeckRadius * kNeckRadius;
      const double disc = b * b - a * c;
      if (a > 0.0 && disc >= 0.0) {
        s = (-b - std::sqrt(disc)) / a;
        const double h = neck_delta_along_ + s * along;
        if (s > 0.0 && s < hit.s && h >= 0.0 && h <= neck_length_) hit = {s, kNeckId};
      }
      const Vector3d o = eye_ - neck_top_;
      const double sa = d.squaredNorm(), sb = o.dot(d);
      const double sd = sb * sb - sa * (o.squaredNorm() - kNeckRadius * kNeckRadius);
      if (sd >= 0.0) {
        s = (-sb - std::sqrt(sd)) / sa;
        if (s > 0.0 && s < hit.s) hit = {s, kNeckCapId};
      }
    }
    if (hit.id != 0 && px >= torso_.x0 && px <= torso_.x1 && py >= torso_.y0 && py <= torso_.y1 &&
        torso_.Intersect(x, y, &s) && s < hit.s) {
      hit = Hit{};
    }
    return hit;
  }

  Hit TraceTorso(double x, double y) const {
    double s;
    if (torso_.Intersect(x, y, &s)) return {s, kTorsoId};
    return {};
  }

  // Lambert from a key and a fill light, ambient, a Blinn highlight, a slight darkening toward
  // the silhouette so that the balls read as round.
  Color Shade(double x, double y, const Hit& hit) const {
    const Vector3d p = eye_ + hit.s * Ray(x, y);
    Vector3d n;
    const Surface* surface;
    double highlight_floor;
    if (hit.id == kNeckId) {
      const Vector3d q = p - kNeckBase;
      n = (q - q.dot(neck_axis_) * neck_axis_).normalized();
      surface = &kNeckSkin;
      highlight_floor = 0.5;
    } else if (hit.id == kNeckCapId) {
      n = (p - neck_top_).normalized();
      surface = &kNeckSkin;
      highlight_floor = 0.5;
    } else if (hit.id == kTorsoId) {
      n = (p - kTorso.center).cwiseQuotient(kTorso.radii.cwiseProduct(kTorso.radii)).normalized();
      surface = &kTorso.surface;
      highlight_floor = torso_.highlight_floor;
    } else {
      const Ellipsoid& part = HeadParts()[hit.id - 1];
      const Vector3d local = inv_ * (p - t_);
      n = (rot_ * (local - part.center).cwiseQuotient(part.radii.cwiseProduct(part.radii)))
              .normalized();
      surface = &part.surface;
      highlight_floor = head_[hit.id - 1].highlight_floor;
    }
    const double lambert = std::max(0.0, n.dot(kLight));
    const double light = kAmbient + kDiffuse * lambert + kFillDiffuse * std::max(0.0, n.dot(kFill));
    const double nh = n.dot(kHalf);
    // Schlick's rational approximation of nh^shininess: no pow per pixel.
    const double m = surface->shininess;
    const double highlight =
        lambert > 0.0 && nh > highlight_floor ? surface->specular * nh / (m - m * nh + nh) : 0.0;
    const double k = light * (0.85 + 0.15 * std::max(0.0, n.z()));
    return {surface->albedo.r * k + highlight, surface->albedo.g * k + highlight,
            surface->albedo.b * k + highlight};
  }

 private:
  Vector3d Ray(double x, double y) const { return d00_ + x * ddx_ + y * ddy_; }

  PreparedEllipsoid Prepare(const Ellipsoid& e, const Eigen::Matrix3d& rot, const Vector3d& t) {
    PreparedEllipsoid p;
    const Eigen::Matrix3d inv = rot.transpose();
    const Vector3d inv_r = e.radii.cwiseInverse();
    p.o = (inv * (eye_ - t) - e.center).cwiseProduct(inv_r);
    p.c = p.o.squaredNorm() - 1.0;
    p.d00 = (inv * d00_).cwiseProduct(inv_r);
    p.dx = (inv * ddx_).cwiseProduct(inv_r);
    p.dy = (inv * ddy_).cwiseProduct(inv_r);
    // Schlick's t / (m - m t + t) < 1/256 below t = m / (255 + m).
    p.highlight_floor = e.surface.shininess / (255.0 + e.surface.shininess);
    const Vector3d center = rot * e.center + t;
    const double radius = e.radii.maxCoeff();
    Bounds(center.array() - radius, center.array() + radius, &p.x0, &p.y0, &p.x1, &p.y1);
    if (p.c <= 0.0) p.x1 = p.x0 - 1;  // The camera is inside: not drawn.
    return p;
  }

  // Screen bounds of a world-space box: its 8 corners projected (conservative for a box in
  // front of the camera), or the whole panel when the box reaches the camera.
  void Bounds(const Vector3d& lo, const Vector3d& hi, int* x0, int* y0, int* x1, int* y1) const {
    const double dist = options_.camera_distance_m;
    double minx = 1e30, miny = 1e30, maxx = -1e30, maxy = -1e30;
    for (int c = 0; c < 8; ++c) {
      const Vector3d p((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                       (c & 4) ? hi.z() : lo.z());
      if (p.z() > dist - 0.05) {
        minx = miny = -1e30;
        maxx = maxy = 1e30;
        break;
      }
      const double k = dist / (dist - p.z());
      const double sx = 0.5 * width_ + p.x() * k / mpp_;
      const double sy = 0.5 * height_ - (p.y() - eye_.y()) * k / mpp_;
      minx = std::min(minx, sx);
      maxx = std::max(maxx, sx);
      miny = std::min(miny, sy);
      maxy = std::max(maxy, sy);
    }
    if (maxx < 0 || maxy < 0 || minx > width_ || miny > height_) {
      *x0 = *y0 = 0;
      *x1 = *y1 = -1;
      return;
    }
    *x0 = static_cast<int>(std::clamp(std::floor(minx) - 1, 0.0, width_ - 1.0));
    *y0 = static_cast<int>(std::clamp(std::floor(miny) - 1, 0.0, height_ - 1.0));
    *x1 = static_cast<int>(std::clamp(std::ceil(maxx) + 1, 0.0, width_ - 1.0));
    *y1 = static_cast<int>(std::clamp(std::ceil(maxy) + 1, 0.0, height_ - 1.0));
  }

  int width_, height_;
  BallHeadOptions options_;
  double mpp_ = 0;
  Vector3d eye_, d00_, ddx_, ddy_;
  PreparedEllipsoid torso_;
  Eigen::Matrix3d rot_, inv_;
  Vector3d t_;
  std::array<PreparedEllipsoid, kHeadParts> head_;
  Vector3d neck_top_, neck_axis_, neck_delta_perp_;
  double neck_length_ = 0, neck_delta_along_ = 0;
  int nx0_ = 0, ny0_ = 0, nx1_ = -1, ny1_ = -1;
};

void Put(uint8_t* out, const Color& c) {
  out[0] = ToByte(c.r);
  out[1] = ToByte(c.g);
  out[2] = ToByte(c.b);
}

// Resamples the pixels of the box whose id differs from a neighbour's with 2x2 rays; misses
// take the colour of `under` (the image below the traced objects).
template <typename TraceFn>
void Antialias(const std::vector<uint8_t>& ids, int bx, int by, int bw, int bh,
               const Tracer& tracer, const TraceFn& trace, const Image& under, int ux, int uy,
               Image* out, int ox, int oy) {
  std::vector<uint8_t> edge(ids.size(), 0);
  for (int y = 0; y < bh; ++y) {
    for (int x = 0; x < bw; ++x) {
      const size_t i = static_cast<size_t>(y) * bw + x;
      if (x + 1 < bw && ids[i] != ids[i + 1]) edge[i] = edge[i + 1] = 1;
      if (y + 1 < bh && ids[i] != ids[i + bw]) edge[i] = edge[i + bw] = 1;
    }
  }
  static constexpr double kOffsets[4][2] = {{0.25, 0.25}, {0.75, 0.25}, {0.25, 0.75}, {0.75, 0.75}};
  for (int y = 0; y < bh; ++y) {
    for (int x = 0; x < bw; ++x) {
      if (!edge[static_cast<size_t>(y) * bw + x]) continue;
      const int px = bx + x, py = by + y;
      const uint8_t* bg = under.pixel(ux + px, uy + py);
      double r = 0, g = 0, b = 0;
      for (const auto& o : kOffsets) {
        const Hit hit = trace(px + o[0], py + o[1]);
        if (hit.id == 0) {
          r += bg[0] / 255.0;
          g += bg[1] / 255.0;
          b += bg[2] / 255.0;
          continue;
        }
        const Color c = tracer.Shade(px + o[0], py + o[1], hit);
        r += std::clamp(c.r, 0.0, 1.0);
        g += std::clamp(c.g, 0.0, 1.0);
        b += std::clamp(c.b, 0.0, 1.0);
      }
      Put(out->pixel(ox + px, oy + py), {r / 4, g / 4, b / 4});
    }
  }
}

}  // namespace

Image::Image(int w, int h)
    : width(w), height(h), rgb(static_cast<size_t>(w) * static_cast<size_t>(h) * 3, 0) {}

Vector3d NoseTipLocal() {
  const Ellipsoid& nose = HeadParts()[2];
  return nose.center + Vector3d(0, 0, nose.radii.z());
}
Vector3d SkullCenterLocal() { return kSkullCenter; }
double SkullRadius() { return kSkullRadius; }

BallHeadRenderer::BallHeadRenderer(int width, int height, const BallHeadOptions& options)
    : width_(width), height_(height), options_(options) {
  HM_ASSERT(width >= 16 && height >= 16);
  HM_ASSERT(options.view_height_m > 0 && options.camera_distance_m > 0.3);
  metres_per_px_ = options_.view_height_m / std::min(width_, height_);
  DrawBackground();
}

Eigen::Vector2d BallHeadRenderer::Project(const Vector3d& w) const {
  const double d = options_.camera_distance_m;
  const double k = d / (d - w.z());
  const double yc = options_.view_center_y_m;
  return {0.5 * width_ + w.x() * k / metres_per_px_,
          0.5 * height_ - (w.y() - yc) * k / metres_per_px_};
}

void BallHeadRenderer::DrawBackground() {
  background_ = Image(width_, height_);
  background_parts_.assign(static_cast<size_t>(width_) * height_, BallHeadPart::kBackground);
  for (int y = 0; y < height_; ++y) {
    const double f = (y + 0.5) / height_;
    const uint8_t rgb[3] = {
        ToByte(kBackgroundTop.r + f * (kBackgroundBottom.r - kBackgroundTop.r)),
        ToByte(kBackgroundTop.g + f * (kBackgroundBottom.g - kBackgroundTop.g)),
        ToByte(kBackgroundTop.b + f * (kBackgroundBottom.b - kBackgroundTop.b))};
    for (int x = 0; x < width_; ++x) std::copy(rgb, rgb + 3, background_.pixel(x, y));
  }
  const Eigen::Vector2d origin = Project(kSkullCenter);
  if (options_.draw_reference) {
    // 5 cm grid in the plane z = 0 through the rest skull centre, whose two lines are stronger.
    const double step_px = 0.05 / metres_per_px_;
    Mask grid = DrawMask(0, 0, width_, height_, [&](cairo_t* cr) {
      Cairo().cairo_set_line_width(cr, 1.0);
      for (int k = -400; k <= 400; ++k) {
        const double x = std::round(origin.x() + k * step_px) + 0.5;
        const double y = std::round(origin.y() + k * step_px) + 0.5;
        if (x > 0 && x < width_) {
          Cairo().cairo_move_to(cr, x, 0);
          Cairo().cairo_line_to(cr, x, height_);
        }
        if (y > 0 && y < height_) {
          Cairo().cairo_move_to(cr, 0, y);
          Cairo().cairo_line_to(cr, width_, y);
        }
      }
      Cairo().cairo_stroke(cr);
    });
    Blend(grid, kReferenceInk, 0.10, &background_);
    Mask axes = DrawMask(0, 0, width_, height_, [&](cairo_t* cr) {
      Cairo().cairo_set_line_width(cr, 1.0);
      Cairo().cairo_move_to(cr, std::round(origin.x()) + 0.5, 0);
      Cairo().cairo_line_to(cr, std::round(origin.x()) + 0.5, height_);
      Cairo().cairo_move_to(cr, 0, std::round(origin.y()) + 0.5);
      Cairo().cairo_line_to(cr, width_, std::round(origin.y()) + 0.5);
      Cairo().cairo_stroke(cr);
    });
    Blend(axes, kReferenceInk, 0.22, &background_);
  }

  // The torso, traced once.
  Tracer tracer(width_, height_, metres_per_px_, options_);
  const PreparedEllipsoid& torso = tracer.torso();
  if (torso.x1 >= torso.x0 && torso.y1 >= torso.y0) {
    const Image under = background_;
    const int bw = torso.x1 - torso.x0 + 1, bh = torso.y1 - torso.y0 + 1;
    std::vector<uint8_t> ids(static_cast<size_t>(bw) * bh, 0);
    for (int y = torso.y0; y <= torso.y1; ++y) {
      for (int x = torso.x0; x <= torso.x1; ++x) {
        const Hit hit = tracer.TraceTorso(x + 0.5, y + 0.5);
        if (hit.id == 0) continue;
        ids[static_cast<size_t>(y - torso.y0) * bw + (x - torso.x0)] = 1;
        background_parts_[static_cast<size_t>(y) * width_ + x] = BallHeadPart::kTorso;
        Put(background_.pixel(x, y), tracer.Shade(x + 0.5, y + 0.5, hit));
      }
    }
    if (options_.antialias) {
      Antialias(
          ids, torso.x0, torso.y0, bw, bh, tracer,
          [&](double x, double y) { return tracer.TraceTorso(x, y); }, under, 0, 0, &background_, 0,
          0);
    }
  }

  if (options_.draw_reference) {
    // The skull's outline at rest (its silhouette radius under perspective), dashed.
    const double d = options_.camera_distance_m;
    const double ring_m = kSkullRadius / std::sqrt(1.0 - (kSkullRadius / d) * (kSkullRadius / d));
    const double ring_px = ring_m / metres_per_px_;
    Mask ring = DrawMask(0, 0, width_, height_, [&](cairo_t* cr) {
      Cairo().cairo_set_line_width(cr, 1.6);
      const double dash[] = {6.0, 4.0};
      Cairo().cairo_set_dash(cr, dash, 2, 0);
      Cairo().cairo_arc(cr, origin.x(), origin.y(), ring_px + 1.5, 0, 2 * M_PI);
      Cairo().cairo_stroke(cr);
    });
    Blend(ring, kReferenceInk, 0.55, &background_);
  }
}

void BallHeadRenderer::Render(const HeadPose& pose, Image* image, int x0, int y0,
                              std::vector<BallHeadPart>* parts) const {
  HM_ASSERT(image != nullptr && x0 >= 0 && y0 >= 0 && x0 + width_ <= image->width &&
            y0 + height_ <= image->height);
  for (int y = 0; y < height_; ++y) {
    std::copy_n(background_.pixel(0, y), static_cast<size_t>(width_) * 3, image->pixel(x0, y0 + y));
  }
  if (parts != nullptr) *parts = background_parts_;
  if (!pose.valid) return;

  Tracer tracer(width_, height_, metres_per_px_, options_);
  tracer.SetHead(pose.rotation.normalized().toRotationMatrix(),
                 pose.translation_m * options_.translation_gain);
  int ux0, uy0, ux1, uy1;
  if (!tracer.HeadBounds(&ux0, &uy0, &ux1, &uy1)) return;

  const int bw = ux1 - ux0 + 1, bh = uy1 - uy0 + 1;
  std::vector<uint8_t> ids(static_cast<size_t>(bw) * static_cast<size_t>(bh), 0);
  std::array<std::array<int, 2>, kHeadParts> spans;
  for (int y = uy0; y <= uy1; ++y) {
    for (int k = 0; k < kHeadParts; ++k) tracer.head_part(k).RowSpan(y, &spans[k][0], &spans[k][1]);
    uint8_t* row = image->pixel(x0 + ux0, y0 + y);
    for (int x = ux0; x <= ux1; ++x, row += 3) {
      const Hit hit = tracer.TraceHead(x + 0.5, y + 0.5, &spans);
      if (hit.id == 0) continue;
      ids[static_cast<size_t>(y - uy0) * bw + (x - ux0)] = static_cast<uint8_t>(hit.id);
      Put(row, tracer.Shade(x + 0.5, y + 0.5, hit));
      if (parts != nullptr) {
        (*parts)[static_cast<size_t>(y) * width_ + x] =
            static_cast<BallHeadPart>(hit.id == kNeckCapId ? kNeckId : hit.id);
      }
    }
  }
  if (options_.antialias) {
    Antialias(
        ids, ux0, uy0, bw, bh, tracer,
        [&](double x, double y) { return tracer.TraceHead(x, y, nullptr); }, background_, 0, 0,
        image, x0, y0);
  }
}

}  // namespace headmotion::render
