// Short-term autocorrelation of one windowed frame, r(tau) = sum_i x(i) x(i + tau) for the
// lags the candidate search reads (Boersma 1993, eq. 8 before the division by the window's
// autocorrelation).
//
// Two routes give the same numbers: a direct sum over the lags wanted, vectorised for the
// processor it runs on (AVX-512, AVX2 + FMA or the x86-64 baseline, chosen at run time), and
// the FFT route (power spectrum of the zero-padded frame, transformed back) through kissfft.
// The pitch search needs only the lags up to one longest period plus the interpolation depth,
// so for the usual windows (640 samples at 16 kHz and 75 Hz) the direct sum does a fraction
// of the FFT's work; for long windows (low floors at high rates) the FFT is cheaper. The
// choice is made per frame size from measured costs (bench/autocorrelation_bench).
#pragma once

#include <memory>
#include <string_view>
#include <vector>

namespace headmotion::pitch::internal {

// The instruction sets of the direct sum; kBaseline runs on every x86-64 (and elsewhere).
enum class Kernel { kBaseline, kAvx2, kAvx512 };
std::string_view KernelName(Kernel kernel);
// The kernels this processor runs, kBaseline first.
std::vector<Kernel> SupportedKernels();
Kernel BestKernel();

// Samples before the frame's start and past its end that the direct sum reads; they must be
// zero.
constexpr int kDirectPadding = 48;

// r[tau] for tau = 0 and tau in [first, lags) of x[0, n), each the same number whatever
// `first`; x[-kDirectPadding, 0) and x[n, n + kDirectPadding) must be readable and zero.
// Writes r[0] and r[first, lags) only.
void DirectAutocorrelation(Kernel kernel, const float* x, int n, int lags, float* r, int first = 0);
// r[tau] for tau in [from, to) only (1 <= from <= to), the same numbers; writes nothing else.
void DirectLags(Kernel kernel, const float* x, int n, int from, int to, float* r);

// The windowed sinc sum that interpolates r between lags (Boersma 1993, eq. 22):
//   sum over m < count of r[m] * (-1)^m * s / (offset - m) * (0.5 + 0.5 (ca cos_m[m] +
//   sa sin_m[m])),
// with r[m] the autocorrelation at lag lo + m, offset = x - lo, s = (-1)^lo sin(pi x) / pi and
// (ca, sa) the cosine and sine of the window's angle at m = 0 (cos_m, sin_m: the angle's
// steps). Every term is independent, so the sum is vectorised like the correlation.
double WindowedSincSum(Kernel kernel, const float* r, int count, double offset, double s, double ca,
                       double sa, const double* cos_m, const double* sin_m);

enum class Route { kDirect, kFft };

// Autocorrelates frames of `n` samples at lag 0 and lags [first, lags), lags <= n, reusing its
// buffers and FFT plans (no allocation per frame). The direct route computes only those (a
// search whose shortest period is long reads no short lags); the FFT route gives all.
class FrameAutocorrelator {
 public:
  explicit FrameAutocorrelator(int n, int lags, int first = 0);
  FrameAutocorrelator(int n, int lags, Route route, Kernel kernel, int first = 0);
  ~FrameAutocorrelator();
  FrameAutocorrelator(const FrameAutocorrelator&) = delete;
  FrameAutocorrelator& operator=(const FrameAutocorrelator&) = delete;

  // The frame to fill: n samples (whatever is past them is kept zero here).
  float* frame() { return frame_; }
  // Autocorrelates frame()[0, n); returns r[0, lags), of which r[0] and r[first, lags) are
  // the frame's (the rest stale).
  const float* Compute() { return Compute(first_, lags_); }
  // The same for r[0] and r[from, to) only (first <= from <= to <= lags) when the route is
  // direct; the FFT route computes every lag (has_every_lag()).
  const float* Compute(int from, int to);
  // Adds r[from, to) of the same frame (first <= from <= to <= lags), for a caller that finds
  // out which lags it needs from the ones it has; nothing to do on the FFT route.
  void More(int from, int to);
  bool has_every_lag() const { return route_ == Route::kFft; }

  Route route() const { return route_; }
  int n() const { return n_; }
  int lags() const { return lags_; }

 private:
  struct Fft;
  int n_, lags_, first_;
  Route route_;
  Kernel kernel_;
  std::vector<float> storage_, r_;  // storage_ holds the frame and its zero padding.
  float* frame_ = nullptr;          // Aligned to 64 bytes inside storage_.
  std::unique_ptr<Fft> fft_;
};

// The route that costs less for frames of n samples at `lags` lags with `kernel`.
Route CheaperRoute(int n, int lags, Kernel kernel);

}  // namespace headmotion::pitch::internal
