// Face Mesh landmarks to a head track: the subject's face over time, its neutral shape in its
// own axes, one rigid fit per frame, resampling onto the video's rate (video.h).
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/video/video.h"
#include "headmotion/motion/rigid_fit.h"

namespace headmotion::motion {
namespace {

// Face Mesh indices (the canonical face model's numbering). Subject's right / left pairs: the
// first of each pair lies on the subject's right, which the camera sees on the image's left.
// The forehead just above the brows is left out: the brows pull its skin up as they rise (on
// the StyleTalk clips, seen from the eye corners, temples and nose bridge, 9 rose by 0.60 of the
// brows' rise, 69 by 0.46, 104 by 0.43, 108 by 0.37, 151 by 0.32; the upper forehead 10, 109,
// 67, 103 by 0.25-0.29 and the forehead side 54 by 0.18), and that leaked into pitch.
constexpr int kSymmetricPairs[][2] = {
    {33, 263},   // outer eye corners
    {133, 362},  // inner eye corners
    {127, 356},  // temples at eye level
    {162, 389},  // upper temples
    {21, 251},   // temples above
    {54, 284},   // forehead sides
    {103, 332},  // upper forehead sides
    {67, 297},   // forehead
    {109, 338},  // upper forehead
    {71, 301},   // temples at brow level
    {139, 368},  // outer orbit
};
// The midline: forehead top and nose bridge (the nose tip and below move with the mouth and the
// upper lip, the brows and the forehead just above them with expression).
constexpr int kMidline[] = {10, 8, 168, 6, 197, 195};
// The face's "up" for its axes: forehead top and chin of the neutral mesh (median shape, so the
// jaw's motion does not enter the fit, only the axes).
constexpr int kForeheadTop = 10;
constexpr int kChin = 152;
constexpr int kRightEyeOuter = 33;
constexpr int kLeftEyeOuter = 263;

std::vector<int> MakeStableLandmarks() {
  std::vector<int> indices;
  for (const auto& pair : kSymmetricPairs) {
    indices.push_back(pair[0]);
    indices.push_back(pair[1]);
  }
  for (int i : kMidline) indices.push_back(i);
  return indices;
}

using Points = std::vector<Eigen::Vector3d>;

// Landmark k of a face in image-aligned metric-free units: pixels, +X right (the subject's
// left), +Y up, +Z toward the camera (Face Mesh's z is smaller toward the camera, in units of
// the image width).
Eigen::Vector3d ToCamera(const FaceLandmarks& face, int k, double width, double height) {
  return {face[3 * k] * width, -face[3 * k + 1] * height, -face[3 * k + 2] * width};
}

bool Finite(const Eigen::Vector3d& p) { return p.allFinite(); }

// Centroid and RMS radius of the present points.
struct Normalised {
  Points points;  // (p - centre) / scale
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double scale = 0.0;
  std::vector<double> weights;  // 0 for a missing point
};

Normalised Normalise(const Points& raw) {
  Normalised n;
  n.weights.assign(raw.size(), 0.0);
  int count = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    if (!Finite(raw[i])) continue;
    n.centre += raw[i];
    n.weights[i] = 1.0;
    ++count;
  }
  n.points.assign(raw.size(), Eigen::Vector3d::Zero());
  if (count == 0) return n;
  n.centre /= count;
  double sum = 0.0;
  for (size_t i = 0; i < raw.size(); ++i) {
    if (n.weights[i] > 0) sum += (raw[i] - n.centre).squaredNorm();
  }
  n.scale = std::sqrt(sum / count);
  if (!(n.scale > 0)) return n;
  for (size_t i = 0; i < raw.size(); ++i) {
    if (n.weights[i] > 0) n.points[i] = (raw[i] - n.centre) / n.scale;
  }
  return n;
}

double Median(std::vector<double>& values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  double m = values[mid];
  if (values.size() % 2 == 0) {
    m = 0.5 *
        (m + *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return m;
}

// Per-point, per-coordinate median of aligned point sets.
Points MedianShape(const std::vector<Points>& sets, size_t point_count) {
  Points shape(point_count, Eigen::Vector3d::Zero());
  std::vector<double> values;
  for (size_t p = 0; p < point_count; ++p) {
    for (int c = 0; c < 3; ++c) {
      values.clear();
      for (const Points& set : sets) {
        if (Finite(set[p])) values.push_back(set[p][c]);
      }
      shape[p][c] = values.empty() ? 0.0 : Median(values);
    }
  }
  return shape;
}

// Recentred to the centroid, scaled to RMS radius 1.
void Standardise(Points& shape) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : shape) centre += p;
  centre /= static_cast<double>(shape.size());
  double sum = 0.0;
  for (auto& p : shape) {
    p -= centre;
    sum += p.squaredNorm();
  }
  const double scale = std::sqrt(sum / static_cast<double>(shape.size()));
  for (auto& p : shape) p /= scale;
}

// Links faces across frames; returns the face index of the subject per frame (-1: none).
std::vector<int> TrackSubject(const std::vector<LandmarkFrame>& frames, double width, double height,
                              double link_distance, VideoFitReport& report) {
  struct FaceTrack {
    Eigen::Vector2d centre;
    double size = 0.0;
    int64_t last_frame = 0;
    double area = 0.0;  // Sum over frames of size^2: covers the most face over the clip.
  };
  std::vector<FaceTrack> tracks;
  // Track of each face of each frame.
  std::vector<std::vector<int>> member(frames.size());
  const int64_t max_absence = 30;  // Frames a face may vanish and still be the same face.
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto& faces = frames[f].faces;
    report.max_faces = std::max(report.max_faces, static_cast<int>(faces.size()));
    if (faces.size() > 1) ++report.frames_many_faces;
    std::vector<Eigen::Vector2d> centres(faces.size());
    std::vector<double> sizes(faces.size());
    for (size_t k = 0; k < faces.size(); ++k) {
      Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
      for (int i = 0; i < kFaceMeshLandmarks; ++i) {
        const Eigen::Vector2d p(faces[k][3 * i] * width, faces[k][3 * i + 1] * height);
        if (!p.allFinite()) continue;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      centres[k] = 0.5 * (lo + hi);
      sizes[k] = std::max(0.0, std::sqrt(std::max(0.0, (hi - lo).prod())));
    }
    member[f].assign(faces.size(), -1);
    std::vector<bool> taken(tracks.size(), false);
    // Greedy by size: the largest face picks its nearest live track first.
    std::vector<size_t> order(faces.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return sizes[a] > sizes[b]; });
    for (size_t k : order) {
      int best = -1;
      double best_distance = std::numeric_limits<double>::infinity();
      for (size_t t = 0; t < tracks.size(); ++t) {
        if (taken[t] || static_cast<int64_t>(f) - tracks[t].last_frame > max_absence) continue;
        const double d = (tracks[t].centre - centres[k]).norm();
        if (d < link_distance * std::max(tracks[t].size, sizes[k]) && d < best_distance) {
          best = static_cast<int>(t);
          best_distance = d;
        }
      }
      if (best < 0) {
        tracks.push_back({centres[k], sizes[k], static_cast<int64_t>(f), 0.0});
        taken.push_back(false);
        best = static_cast<int>(tracks.size() - 1);
      }
      taken[best] = true;
      FaceTrack& track = tracks[best];
      track.centre = centres[k];
      track.size = sizes[k];
      track.last_frame = static_cast<int64_t>(f);
      track.area += sizes[k] * sizes[k];
      member[f][k] = best;
    }
  }
  report.face_tracks = static_cast<int>(tracks.size());
  int subject = -1;
  for (size_t t = 0; t < tracks.size(); ++t) {
    if (subject < 0 || tracks[t].area > tracks[subject].area) subject = static_cast<int>(t);
  }
  std::vector<int> chosen(frames.size(), -1);
  for (size_t f = 0; f < frames.size(); ++f) {
    for (size_t k = 0; k < member[f].size(); ++k) {
      if (member[f][k] == subject) chosen[f] = static_cast<int>(k);
    }
  }
  return chosen;
}

// A zero-phase [1 2 1] / 4 filter over each frame whose two neighbours are valid: it removes
// part of the frame-to-frame jitter of both the landmarks and the fit without delaying the
// motion (a symmetric kernel has no lag); a straight-line motion passes unchanged.
void SmoothWithoutLag(HeadTrack& track) {
  const int64_t n = track.size();
  if (n < 3) return;
  const std::vector<Eigen::Quaterniond> rotations = track.rotations;
  const std::vector<Eigen::Vector3d> translations = track.translations_m;
  for (int64_t i = 1; i + 1 < n; ++i) {
    if (!track.is_valid(i - 1) || !track.is_valid(i) || !track.is_valid(i + 1)) continue;
    Eigen::Vector4d sum = 2.0 * rotations[i].coeffs();
    for (int64_t j : {i - 1, i + 1}) {
      // The same hemisphere as the centre frame: q and -q are one rotation.
      const double sign = rotations[j].coeffs().dot(rotations[i].coeffs()) < 0 ? -1.0 : 1.0;
      sum += sign * rotations[j].coeffs();
    }
    track.rotations[i].coeffs() = sum.normalized();
    if (track.rotations[i].w() < 0) track.rotations[i].coeffs() *= -1.0;
    track.translations_m[i] =
        0.25 * (translations[i - 1] + 2.0 * translations[i] + translations[i + 1]);
  }
}

// Refines a rigid fit of `shape` (in the face's own axes) to `points` into target ~ R diag(scale)
// shape + t, a scale of the shape along each of those axes fitted too (Gauss-Newton on the
// rotation, the three scales and the translation, from the rigid fit). Face Mesh stretches the
// stable points with expression (the forehead moves down and the eye corners and nose bridge
// up as the mouth opens), and the shape's points differ in depth with their height, so a rigid
// fit turns that stretch into pitch; a stretch along the face's axes goes into the scales
// instead. Keeps the rigid fit if the refinement does not lower the residual.
RigidTransform FitAxisScales(const Points& shape, const Points& points,
                             const std::vector<double>& weights, const RigidFit& rigid) {
  Eigen::Matrix3d rotation = rigid.transform.rotation;
  Eigen::Vector3d translation = rigid.transform.translation;
  Eigen::Vector3d scales = Eigen::Vector3d::Ones();
  auto cost = [&](const Eigen::Matrix3d& r, const Eigen::Vector3d& s, const Eigen::Vector3d& t) {
    double sum = 0.0;
    for (size_t i = 0; i < shape.size(); ++i) {
      if (weights[i] > 0)
        sum += weights[i] * (r * shape[i].cwiseProduct(s) + t - points[i]).squaredNorm();
    }
    return sum;
  };
  double current = cost(rotation, scales, translation);
  const double rigid_cost = current;
  for (int iteration = 0; iteration < 20; ++iteration) {
    // Unknowns: a rotation w applied after R (R <- exp([w]) R), the scales' change, t's change.
    Eigen::Matrix<double, 9, 9> normal = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> rhs = Eigen::Matrix<double, 9, 1>::Zero();
    for (size_t i = 0; i < shape.size(); ++i) {
      if (!(weights[i] > 0)) continue;
      const Eigen::Vector3d q = rotation * shape[i].cwiseProduct(scales);
      const Eigen::Vector3d error = q + translation - points[i];
      Eigen::Matrix<double, 3, 9> jacobian;
      jacobian.block<3, 3>(0, 0) << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;
      for (int c = 0; c < 3; ++c) jacobian.col(3 + c) = rotation.col(c) * shape[i][c];
      jacobian.block<3, 3>(0, 6).setIdentity();
      normal += weights[i] * jacobian.transpose() * jacobian;
      rhs -= weights[i] * jacobian.transpose() * error;
    }
    // A shape that leaves a turn and the scales apart only barely (points near one plane) is
    // left to the rigid fit: the smallest curvature of the fit is then near zero, where a face's
    // stable points give about 0.15 of the largest (the StyleTalk clips: 0.14-0.16).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> solver(normal);
    if (solver.info() != Eigen::Success) break;
    const Eigen::Matrix<double, 9, 1> values = solver.eigenvalues();
    if (!(values.minCoeff() > 0.01 * values.maxCoeff())) break;
    const Eigen::Matrix<double, 9, 1> step =
        solver.eigenvectors() *
        (solver.eigenvectors().transpose() * rhs).cwiseQuotient(values).eval();
    if (!step.allFinite()) break;
    const Eigen::Vector3d w = step.head<3>();
    const Eigen::Matrix3d turn =
        w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                     : Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d next_rotation = turn * rotation;
    const Eigen::Vector3d next_scales = (scales + step.segment<3>(3)).cwiseMax(0.5).cwiseMin(2.0);
    const Eigen::Vector3d next_translation = translation + step.tail<3>();
    const double next = cost(next_rotation, next_scales, next_translation);
    if (!(next <= current)) break;
    rotation = next_rotation;
    scales = next_scales;
    translation = next_translation;
    const bool settled = current - next <= 1e-14 * std::max(1.0, rigid_cost);
    current = next;
    if (settled) break;
  }
  RigidTransform out;
  out.rotation = rotation;
  out.translation = translation;
  return out;
}

}  // namespace

const std::vector<int>& StableFaceLandmarks() {
  static const std::vector<int> indices = MakeStableLandmarks();
  return indices;
}

Result<HeadTrack> FitLandmarkTrack(const std::vector<LandmarkFrame>& frames,
                                   const std::vector<double>& times_s, double fps,
                                   const VideoFitOptions& options, VideoFitReport* report_out) {
  VideoFitReport report;
  report.frames = static_cast<int64_t>(frames.size());
  report.stable_landmarks = StableFaceLandmarks();
  if (times_s.size() != frames.size()) {
    return MakeError(ErrorCode::kInternal, std::to_string(frames.size()) + " landmark frames but " +
                                               std::to_string(times_s.size()) + " frame times");
  }
  if (!(fps > 0) || !std::isfinite(fps)) {
    return MakeError(ErrorCode::kInvalidArgument, "video frame rate " + FormatDouble(fps));
  }
  if (options.image_width <= 0 || options.image_height <= 0) {
    return MakeError(ErrorCode::kInvalidArgument, "image size unknown");
  }
  for (size_t i = 1; i < times_s.size(); ++i) {
    if (!(times_s[i] > times_s[i - 1])) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "frame times not increasing at frame " + std::to_string(i));
    }
  }
  const double width = options.image_width;
  const double height = options.image_height;
  const std::vector<int>& stable = StableFaceLandmarks();
  const size_t n_stable = stable.size();

  std::vector<int> subject = TrackSubject(frames, width, height, options.link_distance, report);
  std::vector<Normalised> seen(frames.size());
  std::vector<size_t> with_face;
  for (size_t f = 0; f < frames.size(); ++f) {
    if (subject[f] < 0) continue;
    const FaceLandmarks& face = frames[f].faces[static_cast<size_t>(subject[f])];
    Points raw(n_stable);
    for (size_t i = 0; i < n_stable; ++i) raw[i] = ToCamera(face, stable[i], width, height);
    seen[f] = Normalise(raw);
    if (seen[f].scale > 0) with_face.push_back(f);
  }
  report.frames_with_face = static_cast<int64_t>(with_face.size());
  if (with_face.empty()) {
    if (report_out) *report_out = report;
    return MakeError(ErrorCode::kNotFound,
                     "no face found in " + std::to_string(frames.size()) + " frames");
  }

  // The neutral shape from at most 2000 frames spread over the clip.
  std::vector<size_t> sample;
  const size_t stride = std::max<size_t>(1, with_face.size() / 2000);
  for (size_t k = 0; k < with_face.size(); k += stride) sample.push_back(with_face[k]);
  std::vector<Points> aligned(sample.size());
  for (size_t k = 0; k < sample.size(); ++k) aligned[k] = seen[sample[k]].points;
  Points shape = MedianShape(aligned, n_stable);
  Standardise(shape);
  std::vector<Eigen::Matrix3d> sample_rotation(sample.size(), Eigen::Matrix3d::Identity());
  for (int iteration = 0; iteration < std::max(1, options.shape_iterations); ++iteration) {
    std::vector<double> residuals;
    std::vector<double> rms(sample.size(), std::numeric_limits<double>::infinity());
    for (size_t k = 0; k < sample.size(); ++k) {
      const Normalised& n = seen[sample[k]];
      Result<RigidFit> fit = FitRigid(shape, n.points, n.weights);
      if (!fit) continue;
      rms[k] = fit->rms;
      residuals.push_back(fit->rms);
      sample_rotation[k] = fit->transform.rotation;
      for (size_t i = 0; i < n_stable; ++i) {
        aligned[k][i] = n.weights[i] > 0
                            ? Eigen::Vector3d(fit->transform.rotation.transpose() *
                                              (n.points[i] - fit->transform.translation))
                            : Eigen::Vector3d::Constant(std::nan(""));
      }
    }
    if (residuals.empty()) break;
    // Frames far off the shape (a failed mesh, an occlusion) do not shape it.
    const double limit = 3.0 * Median(residuals);
    std::vector<Points> kept;
    for (size_t k = 0; k < sample.size(); ++k) {
      if (rms[k] <= limit) kept.push_back(aligned[k]);
    }
    shape = MedianShape(kept, n_stable);
    Standardise(shape);
  }

  // The face's own axes, from the neutral shape: X across the symmetric pairs (toward the
  // subject's left), Y up the forehead-chin line of the whole neutral mesh, Z = X x Y.
  auto index_of = [&](int landmark) {
    return static_cast<size_t>(std::find(stable.begin(), stable.end(), landmark) - stable.begin());
  };
  Eigen::Vector3d x_axis = Eigen::Vector3d::Zero();
  for (const auto& pair : kSymmetricPairs)
    x_axis += shape[index_of(pair[1])] - shape[index_of(pair[0])];
  x_axis.normalize();
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  {
    // The chin is not a stable point; its median position relative to the fitted head is.
    std::vector<Points> chin_top;
    for (size_t k = 0; k < sample.size(); ++k) {
      const size_t f = sample[k];
      const FaceLandmarks& face = frames[f].faces[static_cast<size_t>(subject[f])];
      const Normalised& n = seen[f];
      Points two = {ToCamera(face, kChin, width, height),
                    ToCamera(face, kForeheadTop, width, height)};
      for (auto& p : two) p = sample_rotation[k].transpose() * ((p - n.centre) / n.scale);
      chin_top.push_back(two);
    }
    Points median = MedianShape(chin_top, 2);
    up = median[1] - median[0];
  }
  Eigen::Vector3d y_axis = (up - up.dot(x_axis) * x_axis).normalized();
  if (!y_axis.allFinite()) y_axis = Eigen::Vector3d::UnitY();
  Eigen::Matrix3d axes;  // Columns: the face's axes in the shape's coordinates.
  axes.col(0) = x_axis;
  axes.col(1) = y_axis;
  axes.col(2) = x_axis.cross(y_axis);
  Points face_shape(n_stable);
  for (size_t i = 0; i < n_stable; ++i) face_shape[i] = axes.transpose() * shape[i];
  const double eye_units =
      (face_shape[index_of(kLeftEyeOuter)] - face_shape[index_of(kRightEyeOuter)]).norm();
  const double metres_per_unit = options.eye_corner_distance_m / eye_units;

  // One fit per frame.
  std::vector<Eigen::Quaterniond> rotation(frames.size(), Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> position(frames.size(), Eigen::Vector3d::Zero());
  std::vector<double> residual(frames.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<uint8_t> ok(frames.size(), 0);
  std::vector<double> scales;
  for (size_t f : with_face) scales.push_back(seen[f].scale);
  const double reference_scale = Median(scales);
  std::vector<double> residuals;
  for (size_t f : with_face) {
    const Normalised& n = seen[f];
    Result<RigidFit> fit = FitRigid(face_shape, n.points, n.weights);
    if (!fit) continue;
    // The residual (and so the frame's confidence) stays the rigid fit's: how far the face is
    // from its neutral shape.
    if (options.fit_axis_scales) {
      fit->transform = FitAxisScales(face_shape, n.points, n.weights, *fit);
    }
    Eigen::Quaterniond q(fit->transform.rotation);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    rotation[f] = q;
    // Metres per pixel at this frame's depth: the face's own size says it.
    const double metres_per_pixel = metres_per_unit / n.scale;
    const Eigen::Vector3d centre = n.centre + n.scale * fit->transform.translation;
    position[f] = Eigen::Vector3d((centre.x() - 0.5 * width) * metres_per_pixel,
                                  (centre.y() + 0.5 * height) * metres_per_pixel,
                                  options.nominal_distance_m * (1.0 - reference_scale / n.scale));
    residual[f] = fit->rms * metres_per_unit * 1000.0;
    residuals.push_back(residual[f]);
    ok[f] = 1;
  }
  if (residuals.empty()) {
    if (report_out) *report_out = report;
    return MakeError(ErrorCode::kNotFound,
                     "no face found in " + std::to_string(frames.size()) + " frames");
  }
  const double median_residual = Median(residuals);
  report.median_residual_mm = median_residual;
  double confidence_sum = 0.0;
  for (size_t f : with_face) {
    if (!ok[f]) {
      ++report.failed_fits;
      continue;
    }
    const double ratio = median_residual > 0 ? residual[f] / median_residual : 1.0;
    if (ratio > options.max_residual_ratio) {
      ok[f] = 0;
      ++report.failed_fits;
      continue;
    }
    // 1 at or below the median residual, falling to 0 at the failure limit.
    confidence_sum += std::clamp(
        1.0 - (ratio - 1.0) / std::max(1e-9, options.max_residual_ratio - 1.0), 0.0, 1.0);
  }
  report.mean_confidence = confidence_sum / static_cast<double>(with_face.size());

  // Onto a uniform grid at `fps` from the first frame's time.
  const double t0 = times_s.front();
  const int64_t count = static_cast<int64_t>(std::llround((times_s.back() - t0) * fps)) + 1;
  HeadTrack track;
  track.fps = fps;
  track.start_time_s = t0;
  track.rotations.assign(static_cast<size_t>(count), Eigen::Quaterniond::Identity());
  track.translations_m.assign(static_cast<size_t>(count), Eigen::Vector3d::Zero());
  track.valid.assign(static_cast<size_t>(count), 0);
  track.residual_mm.assign(static_cast<size_t>(count), 0.0f);
  const double tolerance = 0.25 / fps;  // A frame this near a grid time is that grid frame.
  const double max_span = 2.5 / fps;    // Interpolate only between frames this close.
  size_t i = 0;
  for (int64_t k = 0; k < count; ++k) {
    const double t = t0 + static_cast<double>(k) / fps;
    while (i + 1 < times_s.size() && times_s[i + 1] <= t + tolerance) ++i;
    if (std::abs(times_s[i] - t) <= tolerance) {
      if (!ok[i]) continue;
      track.rotations[k] = rotation[i];
      track.translations_m[k] = position[i];
      track.residual_mm[k] = static_cast<float>(residual[i]);
      track.valid[k] = 1;
      continue;
    }
    if (i + 1 >= times_s.size() || !ok[i] || !ok[i + 1] || times_s[i + 1] - times_s[i] > max_span) {
      continue;
    }
    const double u = (t - times_s[i]) / (times_s[i + 1] - times_s[i]);
    track.rotations[k] = rotation[i].slerp(u, rotation[i + 1]).normalized();
    track.translations_m[k] = (1.0 - u) * position[i] + u * position[i + 1];
    track.residual_mm[k] = static_cast<float>((1.0 - u) * residual[i] + u * residual[i + 1]);
    track.valid[k] = 1;
  }
  if (options.smooth) SmoothWithoutLag(track);
  if (report_out) *report_out = report;
  return track;
}

}  // namespace headmotion::motion
