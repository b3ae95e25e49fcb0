// C3D -> HeadTrack: rigid head pose from head-band markers (Arun 1987), in the canonical head
// frame of head_track.h. See docs/formats/c3d.md for the conventions.
#include "headmotion/motion/import.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/c3d/c3d.h"
#include "headmotion/motion/rigid_fit.h"

namespace headmotion::motion {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct HeadMarker {
  std::string label;
  int64_t index = 0;
  int side = 0;  // +1 left, -1 right, 0 unknown.
  int face = 0;  // +1 front, -1 back, 0 unknown.
};

constexpr std::array<const char*, 4> kPlugInGaitHead = {"LFHD", "RFHD", "LBHD", "RBHD"};
// Frames whose reference-shape residual exceeds this multiple of the median and
// kOutlierFloorMm are left out of the mean shape: a swapped or ghost marker is centimetres
// off, while head-band wobble stays within a few millimetres and is part of the mean.
constexpr double kOutlierFactor = 5.0;
constexpr double kOutlierFloorMm = 10.0;

void Classify(HeadMarker& m) {
  std::string base = ToLower(StripC3dSubject(m.label));
  if (base == "lfhd") m.side = 1, m.face = 1;
  if (base == "rfhd") m.side = -1, m.face = 1;
  if (base == "lbhd") m.side = 1, m.face = -1;
  if (base == "rbhd") m.side = -1, m.face = -1;
}

Error MarkerError(const std::string& path, const std::string& marker, const Error& e) {
  return MakeError(e.code, path, "marker " + marker, e.message);
}

std::string Join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : separator) + s;
  return out;
}

int64_t MissingCount(const C3dFile& f, int64_t index) {
  int64_t n = 0;
  for (int64_t k = 0; k < f.frame_count; ++k) n += f.point(k, index).valid() ? 0 : 1;
  return n;
}

// The markers to fit: options.markers when given, else the Plug-in Gait head markers found.
Result<std::vector<HeadMarker>> SelectMarkers(const C3dFile& f, const std::string& path,
                                              const ImportOptions& options,
                                              std::vector<std::string>& notes) {
  std::vector<HeadMarker> markers;
  if (!options.markers.empty()) {
    if (options.markers.size() < 3) {
      return MakeError(ErrorCode::kInvalidArgument, path, "markers",
                       "a rigid head fit needs at least 3 markers, " +
                           std::to_string(options.markers.size()) + " given");
    }
    for (const std::string& name : options.markers) {
      if (Trim(name).empty()) {
        return MakeError(ErrorCode::kInvalidArgument, path, "markers", "empty marker name");
      }
      Result<int64_t> index = FindC3dLabel(f.labels, name);
      if (!index) return MarkerError(path, name, index.error());
      for (const HeadMarker& m : markers) {
        if (m.index == *index) {
          return MakeError(ErrorCode::kInvalidArgument, path, "marker " + name,
                           "names the same point as " + m.label);
        }
      }
      HeadMarker m{f.labels[static_cast<size_t>(*index)], *index};
      Classify(m);
      if (MissingCount(f, *index) == f.frame_count) {
        return MakeError(ErrorCode::kData, path, "marker " + name, "has no sample in the file");
      }
      markers.push_back(m);
    }
    return markers;
  }
  for (const char* name : kPlugInGaitHead) {
    Result<int64_t> index = FindC3dLabel(f.labels, name);
    if (!index) {
      if (index.error().code == ErrorCode::kNotFound) continue;
      return MarkerError(path, name, index.error());
    }
    HeadMarker m{f.labels[static_cast<size_t>(*index)], *index};
    Classify(m);
    if (MissingCount(f, *index) == f.frame_count) {
      notes.push_back("head marker " + m.label + " has no sample and is not used");
      continue;
    }
    markers.push_back(m);
  }
  if (markers.size() < 3) {
    return MakeError(ErrorCode::kNotFound, path, "markers",
                     "no head markers found: expected at least 3 of the Plug-in Gait markers "
                     "LFHD RFHD LBHD RBHD (with or without a subject prefix); name 3 or more "
                     "markers explicitly to use another set");
  }
  return markers;
}

// Millimetres per POINT:UNITS unit.
double MillimetresPerUnit(const std::string& units, std::vector<std::string>& notes) {
  std::string u = ToLower(units);
  if (u == "mm") return 1.0;
  if (u == "cm") return 10.0;
  if (u == "m") return 1000.0;
  if (u == "in") return 25.4;
  notes.push_back("POINT:UNITS \"" + units + "\" is not a length unit; millimetres assumed");
  return 1.0;
}

// The signed lab axis (0 x, 1 y, 2 z) named by POINT:Y_SCREEN ("+Z", "-Y", ...).
std::optional<Vector3d> ScreenUp(const C3dFile& f) {
  const C3dParameter* p = f.Find("POINT", "Y_SCREEN");
  if (p == nullptr) return std::nullopt;
  std::vector<std::string> s = p->Strings();
  if (s.empty() || s[0].size() != 2) return std::nullopt;
  double sign = s[0][0] == '-' ? -1.0 : s[0][0] == '+' ? 1.0 : 0.0;
  size_t axis = std::string_view("XYZxyz").find(s[0][1]);
  if (sign == 0.0 || axis == std::string_view::npos) return std::nullopt;
  Vector3d v = Vector3d::Zero();
  v[static_cast<Eigen::Index>(axis % 3)] = sign;
  return v;
}

std::string AxisName(const Vector3d& axis) {
  int i = 0;
  axis.cwiseAbs().maxCoeff(&i);
  return std::string(axis[i] < 0 ? "-" : "+") + "XYZ"[i];
}

// Lab -> canonical world: the lab's up axis becomes +Y and the next lab axis in cyclic order
// (X after Z, Y after X, Z after Y) becomes +Z, so a Z-up lab's +X is the zero-yaw direction.
Matrix3d LabToWorld(const Vector3d& up) {
  int i = 0;
  up.cwiseAbs().maxCoeff(&i);
  Vector3d next = Vector3d::Zero();
  next[(i + 1) % 3] = 1.0;
  Matrix3d w;
  w.row(1) = up.transpose();
  w.row(2) = next.transpose();
  w.row(0) = up.cross(next).transpose();
  return w;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct MarkerFrames {
  int64_t frames = 0;
  size_t markers = 0;
  std::vector<Vector3d> positions;  // frames x markers, millimetres.
  std::vector<double> present;      // frames x markers, 1 or 0.
  std::span<const Vector3d> at(int64_t k) const {
    return {positions.data() + static_cast<size_t>(k) * markers, markers};
  }
  std::span<const double> weights(int64_t k) const {
    return {present.data() + static_cast<size_t>(k) * markers, markers};
  }
  int count(int64_t k) const {
    int n = 0;
    for (double w : weights(k)) n += w > 0.0 ? 1 : 0;
    return n;
  }
};

struct ReferenceShape {
  std::vector<Vector3d> points;  // Centred, millimetres.
  int64_t frames_used = 0;
  int64_t frames_rejected = 0;
};

// Generalised Procrustes mean over the complete frames: align every frame to the current
// shape, average the aligned markers, repeat until the shape settles; then drop frames that
// fit far worse than the median and average again.
Result<ReferenceShape> BuildReferenceShape(const MarkerFrames& data,
                                           const std::vector<int64_t>& complete) {
  std::vector<Vector3d> shape(data.at(complete[0]).begin(), data.at(complete[0]).end());
  auto centre = [](std::vector<Vector3d>& pts) {
    Vector3d mean = Vector3d::Zero();
    for (const Vector3d& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    for (Vector3d& p : pts) p -= mean;
  };
  centre(shape);
  std::vector<uint8_t> use(complete.size(), 1);
  ReferenceShape result;
  for (int round = 0; round < 4; ++round) {
    for (int iteration = 0; iteration < 100; ++iteration) {
      std::vector<Vector3d> sum(shape.size(), Vector3d::Zero());
      int64_t used = 0;
      for (size_t c = 0; c < complete.size(); ++c) {
        if (!use[c]) continue;
        Result<RigidFit> fit = FitRigid(shape, data.at(complete[c]));
        if (!fit) return fit.error();
        const RigidTransform& t = fit->transform;
        for (size_t i = 0; i < shape.size(); ++i) {
          sum[i] += t.rotation.transpose() * (data.at(complete[c])[i] - t.translation);
        }
        ++used;
      }
      for (Vector3d& p : sum) p /= static_cast<double>(used);
      centre(sum);
      // Keep the mean in the orientation of the previous estimate so the iteration settles.
      Result<RigidFit> back = FitRigid(sum, shape);
      if (!back) return back.error();
      double change = 0.0;
      for (size_t i = 0; i < shape.size(); ++i) {
        Vector3d p = back->transform.rotation * sum[i];
        change = std::max(change, (p - shape[i]).norm());
        shape[i] = p;
      }
      result.frames_used = used;
      if (change < 1e-7) break;
    }
    std::vector<double> residuals(complete.size(), 0.0);
    for (size_t c = 0; c < complete.size(); ++c) {
      Result<RigidFit> fit = FitRigid(shape, data.at(complete[c]));
      if (!fit) return fit.error();
      residuals[c] = fit->rms;
    }
    double limit = std::max(kOutlierFactor * Median(residuals), kOutlierFloorMm);
    bool changed = false;
    int64_t rejected = 0;
    for (size_t c = 0; c < complete.size(); ++c) {
      uint8_t keep = residuals[c] <= limit ? 1 : 0;
      changed = changed || keep != use[c];
      use[c] = keep;
      rejected += keep ? 0 : 1;
    }
    result.frames_rejected = rejected;
    if (!changed || rejected == static_cast<int64_t>(complete.size())) break;
  }
  result.points = std::move(shape);
  return result;
}

// Columns: the head's left (+X), up (+Y) and face (+Z) directions in shape coordinates, from
// the Plug-in Gait roles (Plug-in Gait keeps the front direction and orthogonalises the left).
std::optional<Matrix3d> AnatomicalFrame(const std::vector<HeadMarker>& markers,
                                        const std::vector<Vector3d>& shape) {
  Vector3d front = Vector3d::Zero(), back = Vector3d::Zero();
  Vector3d left = Vector3d::Zero(), right = Vector3d::Zero();
  int nf = 0, nb = 0, nl = 0, nr = 0;
  for (size_t i = 0; i < markers.size(); ++i) {
    if (markers[i].face > 0) front += shape[i], ++nf;
    if (markers[i].face < 0) back += shape[i], ++nb;
    if (markers[i].side > 0) left += shape[i], ++nl;
    if (markers[i].side < 0) right += shape[i], ++nr;
  }
  if (nf == 0 || nb == 0 || nl == 0 || nr == 0) return std::nullopt;
  Vector3d f = front / nf - back / nb;
  Vector3d l = left / nl - right / nr;
  Vector3d up = f.cross(l);
  if (f.norm() < 1e-6 || l.norm() < 1e-6 || up.norm() < 1e-6 * f.norm() * l.norm()) {
    return std::nullopt;
  }
  Matrix3d a;
  a.col(2) = f.normalized();
  a.col(1) = up.normalized();
  a.col(0) = a.col(1).cross(a.col(2));
  return a;
}

std::string Describe(const C3dFile& f) {
  return std::string("C3D ") + C3dProcessorName(f.processor) + " processor, " +
         (f.float_storage ? "float" : "integer") + " storage (POINT:SCALE " +
         FormatDouble(f.point_scale) + "), " + FormatDouble(f.point_rate) + " Hz, frames " +
         std::to_string(f.first_frame) + "-" + std::to_string(f.first_frame + f.frame_count - 1) +
         ", units " + f.point_units;
}

// The track's frame rate: the option, else POINT:RATE, which must be a plausible rate.
Result<double> ChooseRate(const C3dFile& f, const std::string& path, const ImportOptions& options,
                          std::vector<std::string>& notes) {
  if (options.fps) {
    notes.push_back("frame rate " + FormatDouble(*options.fps) + " Hz given; the file states " +
                    FormatDouble(f.point_rate) + " Hz");
    return *options.fps;
  }
  if (std::string why = FrameRateProblem(f.point_rate); !why.empty()) {
    return MakeError(ErrorCode::kData, path, "POINT:RATE", why + "; give the rate with --fps");
  }
  return f.point_rate;
}

// The selected markers' positions (millimetres) and presence per frame, and the frames where
// every one of them is present. Notes the markers that are missing in some frames.
MarkerFrames GatherMarkers(const C3dFile& f, const std::vector<HeadMarker>& markers,
                           std::vector<int64_t>* complete, std::vector<std::string>& notes) {
  MarkerFrames data;
  data.frames = f.frame_count;
  data.markers = markers.size();
  const size_t samples = static_cast<size_t>(f.frame_count) * markers.size();
  data.positions.assign(samples, Vector3d::Zero());
  data.present.assign(samples, 0.0);
  double mm = MillimetresPerUnit(f.point_units, notes);
  for (int64_t k = 0; k < f.frame_count; ++k) {
    for (size_t i = 0; i < markers.size(); ++i) {
      const C3dPoint& p = f.point(k, markers[i].index);
      size_t at = static_cast<size_t>(k) * markers.size() + i;
      data.positions[at] = Vector3d(p.x, p.y, p.z) * mm;
      data.present[at] = p.valid() ? 1.0 : 0.0;
    }
    if (data.count(k) == static_cast<int>(markers.size())) complete->push_back(k);
  }
  for (const HeadMarker& m : markers) {
    int64_t missing = MissingCount(f, m.index);
    if (missing > 0) {
      notes.push_back("marker " + m.label + " is missing in " + std::to_string(missing) + " of " +
                      std::to_string(f.frame_count) + " frames");
    }
  }
  return data;
}

// The rigid fit of the reference shape to every frame with at least three markers; frames
// without a fit stay invalid in `track` (valid and residual_mm are filled here).
std::vector<RigidTransform> FitFrames(const MarkerFrames& data, const ReferenceShape& shape,
                                      HeadTrack& track, std::vector<std::string>& notes) {
  std::vector<RigidTransform> fits(static_cast<size_t>(data.frames));
  int64_t failed = 0;
  for (int64_t k = 0; k < data.frames; ++k) {
    if (data.count(k) < 3) continue;
    Result<RigidFit> fit = FitRigid(shape.points, data.at(k), data.weights(k));
    if (!fit) {
      ++failed;
      continue;
    }
    fits[static_cast<size_t>(k)] = fit->transform;
    track.valid[static_cast<size_t>(k)] = 1;
    track.residual_mm[static_cast<size_t>(k)] = static_cast<float>(fit->rms);
  }
  if (failed > 0) {
    notes.push_back(std::to_string(failed) +
                    " frames whose present markers are collinear are gaps");
  }
  return fits;
}

// How a fitted marker pose becomes a canonical head pose: head orientation = world * fit *
// head_in_shape.
struct HeadAxes {
  Matrix3d world;          // Lab coordinates -> canonical (+Y up).
  Matrix3d head_in_shape;  // Canonical head axes in reference-shape coordinates.
};

// The lab's up axis (the head markers' mean vertical when clear, else POINT:Y_SCREEN, else
// +Z) and the head's axes: from the Plug-in Gait marker roles, else the first fitted frame.
HeadAxes FindHeadAxes(const C3dFile& f, const std::vector<HeadMarker>& markers,
                      const ReferenceShape& shape, const std::vector<RigidTransform>& fits,
                      const std::vector<uint8_t>& valid, std::vector<std::string>& notes) {
  const size_t n = fits.size();
  std::optional<Matrix3d> anatomical = AnatomicalFrame(markers, shape.points);
  std::optional<Vector3d> screen_up = ScreenUp(f);
  Vector3d up = screen_up.value_or(Vector3d::UnitZ());
  std::string up_source = screen_up ? "POINT:Y_SCREEN" : "the C3D default (no POINT:Y_SCREEN)";
  if (anatomical) {
    Vector3d mean_up = Vector3d::Zero();
    for (size_t k = 0; k < n; ++k) {
      if (valid[k]) mean_up += fits[k].rotation * anatomical->col(1);
    }
    int axis = 0;
    double largest = mean_up.cwiseAbs().maxCoeff(&axis);
    // Accept the head's own vertical only when it is clearly closest to one lab axis.
    if (largest > 0.8 * mean_up.norm()) {
      Vector3d detected = Vector3d::Zero();
      detected[axis] = mean_up[axis] > 0 ? 1.0 : -1.0;
      if (screen_up && !screen_up->isApprox(detected)) {
        notes.push_back("POINT:Y_SCREEN says " + AxisName(*screen_up) +
                        " is up but the head markers say " + AxisName(detected) +
                        "; the head markers are followed");
      }
      up = detected;
      up_source = "the head markers' mean vertical";
    }
  }
  HeadAxes axes;
  axes.world = LabToWorld(up);
  if (anatomical) {
    axes.head_in_shape = *anatomical;
    notes.push_back(
        "head frame from the Plug-in Gait markers: face = front minus back markers, "
        "left = left minus right markers");
  } else {
    // Without named roles the head frame is the lab-aligned pose of the first fitted frame.
    size_t first = 0;
    while (first < n && !valid[first]) ++first;
    Matrix3d r0 = first < n ? fits[first].rotation : Matrix3d::Identity();
    axes.head_in_shape = r0.transpose() * axes.world.transpose();
    notes.push_back("markers without Plug-in Gait roles: orientation is relative to frame " +
                    std::to_string(first));
  }
  Vector3d zero_yaw = axes.world.row(2).transpose();
  notes.push_back("lab up axis " + AxisName(up) + " (from " + up_source +
                  ") is +Y; yaw 0 faces lab " + AxisName(zero_yaw));
  return axes;
}

// HeadTrackFromC3d on options already validated.
Result<HeadTrack> HeadTrackFromChecked(const C3dFile& f, const std::string& path,
                                       const ImportOptions& options) {
  std::vector<std::string> notes;
  notes.push_back(Describe(f));
  for (const std::string& n : f.notes) notes.push_back(n);
  Result<std::vector<HeadMarker>> selected = SelectMarkers(f, path, options, notes);
  if (!selected) return selected.error();
  const std::vector<HeadMarker>& markers = *selected;
  Result<double> fps = ChooseRate(f, path, options, notes);
  if (!fps) return fps.error();
  if (f.frame_count == 0) return MakeError(ErrorCode::kData, path, "", "the file has no frames");

  std::vector<int64_t> complete;
  const MarkerFrames data = GatherMarkers(f, markers, &complete, notes);
  if (complete.empty()) {
    return MakeError(ErrorCode::kData, path, "markers",
                     "no frame has all " + std::to_string(markers.size()) +
                         " head markers, so the head shape cannot be measured");
  }
  Result<ReferenceShape> shape = BuildReferenceShape(data, complete);
  if (!shape) return MakeError(shape.error().code, path, "markers", shape.error().message);
  notes.push_back("reference shape: mean of " + std::to_string(shape->frames_used) + " of " +
                  std::to_string(complete.size()) + " complete frames" +
                  (shape->frames_rejected > 0
                       ? " (" + std::to_string(shape->frames_rejected) + " outliers left out)"
                       : ""));

  HeadTrack track;
  track.fps = *fps;
  track.info.source_file = path;
  track.info.format = "c3d";
  track.info.reference = "world";
  std::vector<std::string> labels;
  for (const HeadMarker& m : markers) labels.push_back(m.label);
  track.info.head = Join(labels, " ");
  const size_t n = static_cast<size_t>(f.frame_count);
  track.rotations.assign(n, Eigen::Quaterniond::Identity());
  track.translations_m.assign(n, Vector3d::Zero());
  track.valid.assign(n, 0);
  track.residual_mm.assign(n, 0.0f);
  const std::vector<RigidTransform> fits = FitFrames(data, *shape, track, notes);
  const HeadAxes axes = FindHeadAxes(f, markers, *shape, fits, track.valid, notes);
  for (size_t k = 0; k < n; ++k) {
    if (!track.valid[k]) continue;
    Matrix3d q = axes.world * fits[k].rotation * axes.head_in_shape;
    track.rotations[k] = Eigen::Quaterniond(q).normalized();
    track.translations_m[k] = axes.world * fits[k].translation * 1e-3;
  }
  std::vector<Gap> gaps = track.Gaps();
  if (!gaps.empty()) {
    int64_t frames = 0;
    for (const Gap& g : gaps) frames += g.frame_count;
    notes.push_back(std::to_string(frames) + " frames with fewer than 3 head markers are gaps (" +
                    std::to_string(gaps.size()) + " runs)");
  }
  track.info.notes = std::move(notes);
  HM_RETURN_IF_ERROR(Validate(track));
  return track;
}

}  // namespace

Result<HeadTrack> ImportC3d(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<C3dFile> file = ReadC3d(path);
  if (!file) return file.error();
  return HeadTrackFromChecked(*file, path, options);
}

Result<HeadTrack> HeadTrackFromC3d(const C3dFile& f, const std::string& path,
                                   const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  return HeadTrackFromChecked(f, path, options);
}

Result<InspectReport> InspectC3d(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<C3dFile> file = ReadC3d(path);
  if (!file) return file.error();
  const C3dFile& f = *file;
  InspectReport report;
  report.format = "c3d";
  report.frames = f.frame_count;
  report.fps = f.point_rate;
  report.items = f.labels;
  report.notes.push_back(Describe(f));
  for (const std::string& n : f.notes) report.notes.push_back(n);
  std::vector<std::string> notes;
  Result<std::vector<HeadMarker>> markers = SelectMarkers(f, path, options, notes);
  for (const std::string& n : notes) report.notes.push_back(n);
  if (!markers) {
    report.notes.push_back(markers.error().message);
    return report;
  }
  for (const HeadMarker& m : *markers) {
    report.head_items.push_back(m.label);
    report.notes.push_back("head marker " + m.label + ": " +
                           std::to_string(MissingCount(f, m.index)) + " missing samples");
  }
  for (int64_t k = 0; k < f.frame_count; ++k) {
    int present = 0;
    for (const HeadMarker& m : *markers) present += f.point(k, m.index).valid() ? 1 : 0;
    report.gap_frames += present < 3 ? 1 : 0;
  }
  return report;
}

}  // namespace headmotion::motion
