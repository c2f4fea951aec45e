#include "prefilter/horizon.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "prefilter/gaussian.h"

namespace aplod {

using std::numbers::pi;

glm::dvec2 elevationAzimuth(const Frame& coarse, glm::dvec3 w) {
  const glm::dvec3 local = coarse.toLocal(w);
  const double elevation = std::asin(std::clamp(local.z, -1.0, 1.0));
  double azimuth = std::atan2(local.y, local.x);
  if (azimuth < 0) azimuth += 2 * pi;
  return {elevation, azimuth};
}

glm::dvec2 horizonGaussian(const std::vector<glm::dvec2>& moments, double phi) {
  const int n = static_cast<int>(moments.size());
  if (n == 0) return {-pi / 2, 0};
  const double u = phi / (2 * pi) * n;
  const double floor_u = std::floor(u);
  const double f = u - floor_u;
  const int i0 = ((static_cast<int>(floor_u) % n) + n) % n, i1 = (i0 + 1) % n;
  const glm::dvec2 m = (1 - f) * moments[i0] + f * moments[i1];
  // By Jensen the interpolated second moment is at least the squared mean, up to rounding.
  return {m.x, std::sqrt(std::max(m.y - m.x * m.x, 0.0))};
}

double visibleFraction(const std::vector<glm::dvec2>& moments, const Frame& coarse, glm::dvec3 w) {
  if (moments.empty()) return 1;
  const glm::dvec2 ea = elevationAzimuth(coarse, w);
  const glm::dvec2 g = horizonGaussian(moments, ea.y);
  const double d = ea.x - g.x;
  if (!(g.y > 1e-9)) return d > 0 ? 1.0 : d < 0 ? 0.0 : 0.5;
  return normalCdf(d / g.y);
}

double bidirectionalVisibility(double v_l, double v_v, double l_dot_v) {
  v_l = std::clamp(v_l, 0.0, 1.0);
  v_v = std::clamp(v_v, 1e-9, 1.0);  // the V_v -> 0 limit, also at 0
  const double a = std::clamp(0.5 * (1 + l_dot_v), 0.0, 1.0);
  const double both = a * std::min(v_l, v_v) + (1 - a) * std::max(v_l + v_v - 1, 0.0);
  return std::clamp(both / v_v, 0.0, 1.0);
}

double ambientVisibility(const std::vector<glm::dvec2>& moments) {
  if (moments.empty()) return 1;
  double sum = 0;
  for (const glm::dvec2& moment : moments) {
    const double mu = moment.x, sigma = std::sqrt(std::max(moment.y - mu * mu, 0.0));
    if (!(sigma > 1e-9)) {
      const double c = std::cos(std::clamp(mu, 0.0, pi / 2));
      sum += c * c;
      continue;
    }
    double slice = 0.5 * (normalCdf((pi / 2 - mu) / sigma) + normalCdf(-mu / sigma));
    const double z0 = std::max(-mu / sigma, -6.0), z1 = std::min((pi / 2 - mu) / sigma, 6.0);
    if (z1 > z0) {
      constexpr int kIntervals = 32;  // even, for Simpson
      const double h = (z1 - z0) / kIntervals;
      double integral = 0;
      for (int i = 0; i <= kIntervals; ++i) {
        const double z = z0 + h * i;
        const double weight = i == 0 || i == kIntervals ? 1 : (i % 2 ? 4 : 2);
        integral += weight * std::cos(2 * (mu + sigma * z)) * normalPdf(z);
      }
      slice += 0.5 * integral * h / 3;
    }
    sum += std::clamp(slice, 0.0, 1.0);
  }
  return sum / static_cast<double>(moments.size());
}

}  // namespace aplod
