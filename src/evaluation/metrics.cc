#include "headmotion/evaluation/metrics.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "headmotion/core/random.h"

namespace headmotion::evaluation {
namespace {

// Symmetric inverse square root of a covariance matrix (eigenvalues floored).
Eigen::MatrixXd InverseSqrt(const Eigen::MatrixXd& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(c);
  Eigen::VectorXd values = solver.eigenvalues().cwiseMax(1e-12).cwiseSqrt().cwiseInverse();
  return solver.eigenvectors() * values.asDiagonal() * solver.eigenvectors().transpose();
}

// Standardised columns of m whose std exceeds a small floor.
Eigen::MatrixXd Standardize(const Eigen::MatrixXd& m) {
  const Eigen::Index n = m.rows();
  std::vector<Eigen::Index> keep;
  Eigen::MatrixXd out(n, m.cols());
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const double mean = m.col(j).mean();
    Eigen::VectorXd c = m.col(j).array() - mean;
    const double sd = std::sqrt(c.squaredNorm() / static_cast<double>(n));
    const double scale = std::max(1.0, m.col(j).cwiseAbs().maxCoeff());
    if (!(sd > 1e-9 * scale) || !std::isfinite(sd)) continue;
    out.col(static_cast<Eigen::Index>(keep.size())) = c / sd;
    keep.push_back(j);
  }
  return out.leftCols(static_cast<Eigen::Index>(keep.size()));
}

}  // namespace

double HellingerDistance(const std::vector<double>& p, const std::vector<double>& q) {
  if (p.empty() || p.size() != q.size()) return kNaN;
  const double sp = std::accumulate(p.begin(), p.end(), 0.0);
  const double sq = std::accumulate(q.begin(), q.end(), 0.0);
  if (!(sp > 0.0) || !(sq > 0.0)) return kNaN;
  double bc = 0.0;
  for (size_t i = 0; i < p.size(); ++i) bc += std::sqrt(std::max(0.0, p[i] / sp * q[i] / sq));
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

std::vector<double> Histogram(const std::vector<double>& values, double lo, double hi, int bins) {
  std::vector<double> counts(static_cast<size_t>(std::max(1, bins)), 0.0);
  const double width = (hi - lo) / static_cast<double>(counts.size());
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    double pos = width > 0.0 ? (v - lo) / width : 0.0;
    pos = std::clamp(pos, 0.0, static_cast<double>(counts.size()) - 0.5);
    counts[static_cast<size_t>(pos)] += 1.0;
  }
  return counts;
}

double Percentile(std::vector<double> values, double p) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, values.size() - 1);
  const double u = pos - static_cast<double>(i);
  return (1.0 - u) * values[i] + u * values[j];
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double StdDev(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  const double m = Mean(values);
  double s = 0.0;
  for (double v : values) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(values.size()));
}

double SampleStd(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  if (values.size() == 1) return 0.0;
  const double m = Mean(values);
  double s = 0.0;
  for (double v : values) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(values.size() - 1));
}

double SampleHellinger(const std::vector<double>& reference, const std::vector<double>& other,
                       const HistogramParams& params) {
  if (reference.empty() || other.empty()) return kNaN;
  auto abs_of = [](const std::vector<double>& v) {
    std::vector<double> a(v.size());
    std::transform(v.begin(), v.end(), a.begin(), [](double x) { return std::abs(x); });
    return a;
  };
  double limit = Percentile(abs_of(reference), params.range_percentile);
  if (!(limit > 0.0)) limit = Percentile(abs_of(other), params.range_percentile);
  if (!(limit > 0.0)) return 0.0;  // Both constant at zero: the same distribution.
  return HellingerDistance(Histogram(reference, -limit, limit, params.bins),
                           Histogram(other, -limit, limit, params.bins));
}

double FirstCanonicalCorrelation(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, double ridge) {
  if (x.rows() != y.rows() || x.rows() < 3) return 0.0;
  const Eigen::MatrixXd xs = Standardize(x);
  const Eigen::MatrixXd ys = Standardize(y);
  if (xs.cols() == 0 || ys.cols() == 0) return 0.0;
  const double n = static_cast<double>(x.rows());
  Eigen::MatrixXd cxx = xs.transpose() * xs / n;
  Eigen::MatrixXd cyy = ys.transpose() * ys / n;
  const Eigen::MatrixXd cxy = xs.transpose() * ys / n;
  cxx.diagonal().array() += ridge;
  cyy.diagonal().array() += ridge;
  const Eigen::MatrixXd m = InverseSqrt(cxx) * cxy * InverseSqrt(cyy);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const double r = svd.singularValues().size() > 0 ? svd.singularValues()(0) : 0.0;
  return std::clamp(r, 0.0, 1.0);
}

std::vector<double> SpeedPeaks(const std::vector<double>& speed, double fps,
                               const PeakParams& params) {
  std::vector<double> peaks;
  if (speed.size() < 3 || !(fps > 0.0)) return peaks;
  const std::vector<double> s = GaussianSmooth(speed, params.smooth_sigma_s * fps);
  const double p90 = Percentile(s, 90.0);
  const double floor = std::max(params.min_absolute_height, params.min_relative_height * p90);
  struct Peak {
    size_t i;
    double v;
  };
  std::vector<Peak> found;
  for (size_t i = 1; i + 1 < s.size(); ++i) {
    if (s[i] > s[i - 1] && s[i] >= s[i + 1] && s[i] > floor) found.push_back({i, s[i]});
  }
  // Highest first; a peak within min_spacing of a kept one is dropped.
  std::sort(found.begin(), found.end(),
            [](const Peak& a, const Peak& b) { return a.v != b.v ? a.v > b.v : a.i < b.i; });
  const double spacing = params.min_spacing_s * fps;
  std::vector<size_t> kept;
  for (const Peak& p : found) {
    bool near = false;
    for (size_t k : kept) {
      if (std::abs(static_cast<double>(k) - static_cast<double>(p.i)) < spacing) near = true;
    }
    if (!near) kept.push_back(p.i);
  }
  std::sort(kept.begin(), kept.end());
  for (size_t k : kept) peaks.push_back(static_cast<double>(k) / fps);
  return peaks;
}

double BeatConsistency(const std::vector<double>& motion_beats,
                       const std::vector<double>& speech_beats, double sigma_s) {
  if (motion_beats.empty() || speech_beats.empty() || !(sigma_s > 0.0)) return 0.0;
  std::vector<double> speech = speech_beats;
  std::sort(speech.begin(), speech.end());
  double sum = 0.0;
  for (double t : motion_beats) {
    auto it = std::lower_bound(speech.begin(), speech.end(), t);
    double d = std::numeric_limits<double>::infinity();
    if (it != speech.end()) d = std::min(d, *it - t);
    if (it != speech.begin()) d = std::min(d, t - *(it - 1));
    sum += std::exp(-d * d / (2.0 * sigma_s * sigma_s));
  }
  return sum / static_cast<double>(motion_beats.size());
}

double CouplingGain(double system, double chance, double real) {
  if (!std::isfinite(system) || !std::isfinite(chance) || !std::isfinite(real)) return kNaN;
  if (std::abs(real - chance) < 1e-9) return kNaN;
  return (system - chance) / (real - chance);
}

std::vector<double> BoxSmooth(const std::vector<double>& x, int window) {
  const auto n = static_cast<int64_t>(x.size());
  const int64_t half = std::max(0, window / 2);
  std::vector<double> prefix(x.size() + 1, 0.0);
  for (size_t i = 0; i < x.size(); ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> out(x.size());
  for (int64_t i = 0; i < n; ++i) {
    const int64_t a = std::max<int64_t>(0, i - half);
    const int64_t b = std::min<int64_t>(n, i + half + 1);
    out[static_cast<size_t>(i)] =
        (prefix[static_cast<size_t>(b)] - prefix[static_cast<size_t>(a)]) /
        static_cast<double>(b - a);
  }
  return out;
}

std::vector<double> GaussianSmooth(const std::vector<double>& x, double sigma) {
  if (!(sigma > 0.0) || x.empty()) return x;
  const auto half = static_cast<int64_t>(std::ceil(3.0 * sigma));
  std::vector<double> kernel(static_cast<size_t>(2 * half + 1));
  for (int64_t k = -half; k <= half; ++k) {
    const auto kd = static_cast<double>(k);
    kernel[static_cast<size_t>(k + half)] = std::exp(-kd * kd / (2.0 * sigma * sigma));
  }
  const auto n = static_cast<int64_t>(x.size());
  std::vector<double> out(x.size());
  for (int64_t i = 0; i < n; ++i) {
    double sum = 0.0;
    double weight = 0.0;
    for (int64_t k = std::max<int64_t>(-half, -i); k <= std::min<int64_t>(half, n - 1 - i); ++k) {
      const double w = kernel[static_cast<size_t>(k + half)];
      sum += w * x[static_cast<size_t>(i + k)];
      weight += w;
    }
    out[static_cast<size_t>(i)] = sum / weight;
  }
  return out;
}

std::vector<double> Derivative(const std::vector<double>& x, double fps) {
  const size_t n = x.size();
  if (n < 2) return {};
  std::vector<double> d(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i == 0 ? 0 : i - 1;
    const size_t b = i + 1 == n ? i : i + 1;
    d[i] = (x[b] - x[a]) * fps / static_cast<double>(b - a);
  }
  return d;
}

HoldStats HoldStatsOf(const std::vector<double>& speed, const std::vector<uint8_t>& ok,
                      double threshold, double fps) {
  HoldStats out;
  const size_t n = std::min(speed.size(), ok.size());
  size_t marked = 0, held = 0, runs = 0;
  bool in_run = false;
  for (size_t i = 0; i < n; ++i) {
    const bool holds = ok[i] != 0 && speed[i] < threshold;
    if (ok[i] != 0) ++marked;
    if (holds) {
      ++held;
      if (!in_run) ++runs;
    }
    in_run = holds;
  }
  if (marked > 0) out.share = static_cast<double>(held) / static_cast<double>(marked);
  if (runs > 0 && fps > 0.0) {
    out.mean_s = static_cast<double>(held) / static_cast<double>(runs) / fps;
  }
  return out;
}

double LowFrequencyShare(const std::vector<std::vector<double>>& axes, double fps,
                         double cutoff_hz) {
  double total = 0.0, low = 0.0;
  for (const std::vector<double>& x : axes) {
    const size_t n = x.size();
    if (n < 2) return kNaN;
    const double mean = Mean(x);
    for (double v : x) total += (v - mean) * (v - mean);
    // Bins k = 1 .. below the cutoff and below Nyquist; each stands for itself and n - k.
    for (size_t k = 1; 2 * k < n; ++k) {
      if (static_cast<double>(k) * fps / static_cast<double>(n) >= cutoff_hz) break;
      // The bin's phasor exp(-i w t) advanced by one rotation per sample, not a cosine and a
      // sine per sample (the drift over a take's samples is far below the metric's digits).
      const double w = 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(n);
      const double step_re = std::cos(w), step_im = -std::sin(w);
      double re = 0.0, im = 0.0, p_re = 1.0, p_im = 0.0;
      for (size_t i = 0; i < n; ++i) {
        re += (x[i] - mean) * p_re;
        im += (x[i] - mean) * p_im;
        const double next_re = p_re * step_re - p_im * step_im;
        p_im = p_re * step_im + p_im * step_re;
        p_re = next_re;
      }
      low += 2.0 * (re * re + im * im) / static_cast<double>(n);
    }
  }
  return total > 0.0 ? low / total : kNaN;
}

Interval BootstrapInterval(size_t count,
                           const std::function<double(const std::vector<size_t>&)>& statistic,
                           int draws, uint64_t seed) {
  if (count < 2 || draws < 1) return {};
  SplitMix64 rng(seed);
  std::vector<double> values;
  std::vector<size_t> pick(count);
  for (int d = 0; d < draws; ++d) {
    for (size_t& i : pick) i = static_cast<size_t>(rng.Below(count));
    const double v = statistic(pick);
    if (std::isfinite(v)) values.push_back(v);
  }
  if (values.empty()) return {};
  return {Percentile(values, 2.5), Percentile(values, 97.5)};
}

}  // namespace headmotion::evaluation
