#include "headmotion/database/gestures.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace headmotion::database {

namespace {

// One component of `phi`, Gaussian-smoothed (edges held), `sign` applied.
std::vector<double> Channel(std::span<const Eigen::Vector3d> phi, int axis, double sign,
                            double sigma_frames) {
  const auto n = static_cast<int64_t>(phi.size());
  std::vector<double> out(phi.size());
  if (!(sigma_frames > 0.5)) {
    for (int64_t i = 0; i < n; ++i)
      out[static_cast<size_t>(i)] = sign * phi[static_cast<size_t>(i)][axis];
    return out;
  }
  const auto radius = static_cast<int64_t>(std::ceil(3.0 * sigma_frames));
  std::vector<double> w(static_cast<size_t>(2 * radius + 1));
  for (int64_t k = -radius; k <= radius; ++k) {
    const double u = static_cast<double>(k) / sigma_frames;
    w[static_cast<size_t>(k + radius)] = std::exp(-0.5 * u * u);
  }
  for (int64_t i = 0; i < n; ++i) {
    double sum = 0.0, weight = 0.0;
    for (int64_t k = -radius; k <= radius; ++k) {
      const int64_t j = std::clamp<int64_t>(i + k, 0, n - 1);
      sum += w[static_cast<size_t>(k + radius)] * phi[static_cast<size_t>(j)][axis];
      weight += w[static_cast<size_t>(k + radius)];
    }
    out[static_cast<size_t>(i)] = sign * sum / weight;
  }
  return out;
}

bool LocalMax(const std::vector<double>& c, int64_t i) {
  const auto n = static_cast<int64_t>(c.size());
  return i > 0 && i + 1 < n && c[static_cast<size_t>(i)] >= c[static_cast<size_t>(i - 1)] &&
         c[static_cast<size_t>(i)] > c[static_cast<size_t>(i + 1)];
}

// The largest excursion up to a peak in [from, to) and back, each swing within `half` frames.
Gesture Excursion(const std::vector<double>& c, int64_t half, int64_t from, int64_t to,
                  GestureKind kind, double threshold) {
  const auto n = static_cast<int64_t>(c.size());
  Gesture best;
  for (int64_t i = std::max<int64_t>(1, from); i < std::min(to, n - 1); ++i) {
    if (!LocalMax(c, i)) continue;
    const auto lo = static_cast<size_t>(std::max<int64_t>(0, i - half));
    const auto hi = static_cast<size_t>(std::min(n - 1, i + half));
    const auto at = static_cast<size_t>(i);
    const double before = *std::min_element(c.begin() + static_cast<std::ptrdiff_t>(lo),
                                            c.begin() + static_cast<std::ptrdiff_t>(at) + 1);
    const double after = *std::min_element(c.begin() + static_cast<std::ptrdiff_t>(at),
                                           c.begin() + static_cast<std::ptrdiff_t>(hi) + 1);
    const double amplitude = std::min(c[at] - before, c[at] - after);
    if (amplitude > best.amplitude_rad) {
      best.amplitude_rad = amplitude;
      best.peak = i;
    }
  }
  best.clarity = best.amplitude_rad / threshold;
  if (best.amplitude_rad >= threshold) best.kind = kind;
  return best;
}

// The largest oscillation: a turning point A, the opposite one B within `half` frames after
// it, the swing into A and the swing out of B each within `half` frames; the peak midway.
Gesture Oscillation(const std::vector<double>& c, int64_t half, int64_t from, int64_t to,
                    double threshold) {
  const auto n = static_cast<int64_t>(c.size());
  Gesture best;
  for (int sign : {1, -1}) {
    auto v = [&](int64_t i) { return sign * c[static_cast<size_t>(i)]; };
    for (int64_t a = 1; a + 1 < n; ++a) {
      if (!(v(a) >= v(a - 1) && v(a) > v(a + 1))) continue;  // A: a maximum of v.
      int64_t b = a + 1;
      for (int64_t j = a + 1; j <= std::min(n - 1, a + half); ++j) {
        if (v(j) < v(b)) b = j;
      }
      if (b + 1 >= n || !(v(b) <= v(b - 1) && v(b) < v(b + 1))) continue;  // B: a minimum.
      const int64_t peak = (a + b) / 2;
      if (peak < from || peak >= to) continue;
      double pre = v(a), post = v(b);
      for (int64_t j = std::max<int64_t>(0, a - half); j < a; ++j) pre = std::min(pre, v(j));
      for (int64_t j = b + 1; j <= std::min(n - 1, b + half); ++j) post = std::max(post, v(j));
      const double amplitude = std::min({v(a) - pre, v(a) - v(b), post - v(b)});
      if (amplitude > best.amplitude_rad) {
        best.amplitude_rad = amplitude;
        best.peak = peak;
      }
    }
  }
  best.clarity = best.amplitude_rad / threshold;
  if (best.amplitude_rad >= threshold) best.kind = GestureKind::kShake;
  return best;
}

int64_t Frames(double seconds, double step_s) {
  return std::max<int64_t>(1, std::llround(seconds / step_s));
}

}  // namespace

std::string_view GestureName(GestureKind kind) {
  switch (kind) {
    case GestureKind::kNod:
      return "nod";
    case GestureKind::kShake:
      return "shake";
    case GestureKind::kTilt:
      return "tilt";
    case GestureKind::kNone:
      break;
  }
  return "none";
}

int GestureAxis(GestureKind kind) {
  switch (kind) {
    case GestureKind::kShake:
      return 1;
    case GestureKind::kTilt:
      return 2;
    default:
      return 0;
  }
}

Gesture FindGesture(GestureKind kind, std::span<const Eigen::Vector3d> phi, double step_s,
                    int64_t peak_from, int64_t peak_to, const GestureParams& params) {
  if (phi.size() < 3 || kind == GestureKind::kNone || !(step_s > 0.0)) return {};
  const double sigma = params.smooth_s / step_s;
  const int axis = GestureAxis(kind);
  switch (kind) {
    case GestureKind::kNod:
      return Excursion(Channel(phi, axis, 1.0, sigma), Frames(params.nod_half_s, step_s), peak_from,
                       peak_to, kind, params.nod_min_rad);
    case GestureKind::kShake:
      return Oscillation(Channel(phi, axis, 1.0, sigma), Frames(0.5 * params.shake_span_s, step_s),
                         peak_from, peak_to, params.shake_min_rad);
    case GestureKind::kTilt: {
      const int64_t half = Frames(params.tilt_half_s, step_s);
      const Gesture right = Excursion(Channel(phi, axis, 1.0, sigma), half, peak_from, peak_to,
                                      kind, params.tilt_min_rad);
      const Gesture left = Excursion(Channel(phi, axis, -1.0, sigma), half, peak_from, peak_to,
                                     kind, params.tilt_min_rad);
      return left.amplitude_rad > right.amplitude_rad ? left : right;
    }
    case GestureKind::kNone:
      break;
  }
  return {};
}

Gesture LabelGesture(std::span<const Eigen::Vector3d> phi, double step_s,
                     const GestureParams& params) {
  Gesture best;
  const auto n = static_cast<int64_t>(phi.size());
  for (GestureKind kind : {GestureKind::kNod, GestureKind::kShake, GestureKind::kTilt}) {
    const Gesture g = FindGesture(kind, phi, step_s, 0, n, params);
    if (g.kind != GestureKind::kNone && g.clarity > best.clarity) best = g;
  }
  return best;
}

}  // namespace headmotion::database
