// The normal distribution's density and cumulative function, and the mean of a clamped
// Gaussian, which turns moments into the expected value of a clamped cosine.
#pragma once

#include <cmath>
#include <numbers>

namespace aplod {

// Standard normal density phi(x) and cumulative Phi(x) = (1 + erf(x / sqrt 2)) / 2
// (through erfc, which keeps the left tail accurate). Far in the tails, where exp and erfc
// round to zero, zero without calling them: their underflow's error path (errno) cost 1.3%
// of a shaded frame.
inline double normalPdf(double x) {
  const double y = -0.5 * x * x;
  return y < -746 ? 0.0 : std::exp(y) / std::sqrt(2 * std::numbers::pi);  // exp(-746) is 0
}
inline double normalCdf(double x) {
  const double y = -x / std::numbers::sqrt2;
  return y > 27.3 ? 0.0 : 0.5 * std::erfc(y);  // erfc(27.3) is 0
}

// E[max(X, 0)] for X ~ N(mean, sigma^2):
//   E = integral_0^inf x phi((x - m)/s) / s dx = m Phi(m / s) + s phi(m / s),
// (substitute x = m + s z and split into m Phi and the integral of s z phi(z) from -m/s,
// which is s phi(m/s)). For sigma -> 0 this tends to max(mean, 0).
// With P(X > 0) = Phi(mean / sigma) beside it, from the same Phi (where sigma -> 0, the step).
struct ClampedGaussian {
  double mean = 0;    // E[max(X, 0)]
  double facing = 0;  // P(X > 0)
};
inline ClampedGaussian clampedGaussian(double mean, double sigma) {
  if (!(sigma > 1e-12 * (1 + std::abs(mean)))) return mean > 0 ? ClampedGaussian{mean, 1} : ClampedGaussian{0, 0};
  const double z = mean / sigma, phi = normalCdf(z);
  return {mean * phi + sigma * normalPdf(z), phi};
}
inline double clampedGaussianMean(double mean, double sigma) { return clampedGaussian(mean, sigma).mean; }

// E[X | X > 0] for X ~ N(mean, sigma^2): E[max(X, 0)] / Phi(mean / sigma) = mean + sigma
// phi(z) / Phi(z) with z = mean / sigma (the inverse Mills ratio); far in the left tail
// (z < -30, where Phi underflows) its asymptote sigma / |z| (1 - 2 / z^2). For sigma -> 0,
// max(mean, 0).
inline double positiveGaussianMean(double mean, double sigma) {
  if (!(sigma > 1e-12 * (1 + std::abs(mean)))) return mean > 0 ? mean : 0;
  const double z = mean / sigma;
  if (z < -30) return sigma / -z * (1 - 2 / (z * z));
  return mean + sigma * normalPdf(z) / normalCdf(z);
}

}  // namespace aplod
