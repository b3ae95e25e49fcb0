// headmotion evaluation, metrics: the numbers that compare a head-motion system with the
// recorded motion of a held-out take (definitions and citations: docs/evaluation.md).
//   Kinematic realism: HellingerDistance of shared-bin histograms (SampleHellinger).
//   Speech-motion coupling: FirstCanonicalCorrelation (Hotelling 1936) between prosody and
//     motion features; BeatConsistency (the beat-alignment score of Li et al. 2021 and Liu
//     et al. 2022) between pitch-accent onsets and motion-speed peaks; CouplingGain.
//   Seams: Percentile of jerk magnitudes.
//
//   double h = SampleHellinger(real_velocity, system_velocity, {});
//   double r = FirstCanonicalCorrelation(prosody_matrix, motion_matrix);
//   double b = BeatConsistency(SpeedPeaks(speed, 30.0, {}), onsets_s, 0.3);
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace headmotion::evaluation {

// The value of a metric that cannot be computed (too few samples, a zero denominator).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Hellinger distance sqrt(1 - sum_i sqrt(p_i q_i)) of two histograms, each normalised to sum
// 1 first: 0 for identical, 1 for disjoint distributions. NaN when either is empty or all
// zero, or the sizes differ.
double HellingerDistance(const std::vector<double>& p, const std::vector<double>& q);

struct HistogramParams {
  int bins = 41;
  // Both samples share bins over [-L, L] with L = this percentile of |x| over the reference
  // (first) sample, so that a few outliers do not flatten the histogram; values beyond the
  // range go to the outer bins.
  double range_percentile = 99.0;
};

// Hellinger distance between the histograms of `reference` and `other` on shared bins. A
// constant reference (L = 0) uses L = the other's percentile, or gives 0 when both are zero.
double SampleHellinger(const std::vector<double>& reference, const std::vector<double>& other,
                       const HistogramParams& params);

// Counts of `values` in `bins` equal bins over [lo, hi] (outside values clamp to the ends).
std::vector<double> Histogram(const std::vector<double>& values, double lo, double hi, int bins);

// The p-th percentile (0 - 100) by linear interpolation between order statistics; NaN when
// empty.
double Percentile(std::vector<double> values, double p);

double Mean(const std::vector<double>& values);       // NaN when empty.
double StdDev(const std::vector<double>& values);     // Population std; NaN when empty.
double SampleStd(const std::vector<double>& values);  // n - 1 denominator; 0 for one value.

// The first canonical correlation between the columns of x (n x p) and y (n x q), rows paired:
// the largest correlation between a linear combination of x's columns and one of y's.
// Columns are standardised and a ridge of `ridge` added to each covariance diagonal (the
// features are strongly collinear, e.g. a signal and its derivative); columns with (near)
// zero variance are dropped. 0 when x or y has no column left or n < 3.
double FirstCanonicalCorrelation(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                                 double ridge = 1e-3);

struct PeakParams {
  double smooth_sigma_s = 0.05;  // Gaussian smoothing of the speed before the search.
  double min_spacing_s = 0.25;   // Of two peaks closer than this, only the higher counts.
  // A peak must exceed this share of the series' 90th percentile (so a still head or
  // numerical noise gives no peaks).
  double min_relative_height = 0.25;
  double min_absolute_height = 1e-6;  // Units of the series.
};

// Times (s, frame 0 at 0) of local maxima of a series sampled at `fps`.
std::vector<double> SpeedPeaks(const std::vector<double>& speed, double fps,
                               const PeakParams& params);

// Mean over `motion_beats` of exp(-d^2 / (2 sigma^2)), d the distance to the nearest
// `speech_beats` time (s). 0 when either list is empty.
double BeatConsistency(const std::vector<double>& motion_beats,
                       const std::vector<double>& speech_beats, double sigma_s);

// (system - chance) / (real - chance): 0 no better than chance, 1 as coupled as the recorded
// motion. NaN when |real - chance| < 1e-9 or any input is not finite.
double CouplingGain(double system, double chance, double real);

// Centred moving average over `window` samples (odd; shrinks at the ends).
std::vector<double> BoxSmooth(const std::vector<double>& x, int window);
// Gaussian smoothing with sigma in samples (truncated at 3 sigma, renormalised at the ends).
std::vector<double> GaussianSmooth(const std::vector<double>& x, double sigma);
// Central difference times fps (one-sided at the ends); empty for fewer than 2 samples.
std::vector<double> Derivative(const std::vector<double>& x, double fps);

// Hold: the share of the frames marked in `ok` whose `speed` is below `threshold`, and the
// mean length (s) of the runs of such frames (a run ends at a faster or an unmarked frame).
// share NaN without a marked frame; mean_s NaN without a run.
struct HoldStats {
  double share = kNaN;
  double mean_s = kNaN;
};
HoldStats HoldStatsOf(const std::vector<double>& speed, const std::vector<uint8_t>& ok,
                      double threshold, double fps);

// The share of the energy of the mean-removed series in `axes` (each sampled at `fps`, all of
// one length) that lies below `cutoff_hz`, from their discrete Fourier transforms (bins
// 1 .. below the cutoff, counted with their mirror bins). NaN when the energy is 0 or the
// series are shorter than 2 samples.
double LowFrequencyShare(const std::vector<std::vector<double>>& axes, double fps,
                         double cutoff_hz);

// 95 % percentile bootstrap interval of `statistic` over resamples (with replacement, of
// the same size) of `count` items: `statistic` gets the resampled indices. `draws`
// resamples from a fixed seed, so the interval is reproducible. {NaN, NaN} for count < 2.
struct Interval {
  double low = kNaN;
  double high = kNaN;
};
Interval BootstrapInterval(size_t count,
                           const std::function<double(const std::vector<size_t>&)>& statistic,
                           int draws, uint64_t seed);

}  // namespace headmotion::evaluation
