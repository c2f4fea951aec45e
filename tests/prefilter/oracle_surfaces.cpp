#include "tests/prefilter/oracle_surfaces.h"

#include <cmath>
#include <numbers>
#include <random>

#include <glm/geometric.hpp>

#include "prefilter/brdf.h"

namespace aplod::test {

using std::numbers::pi;

double horizonAt(const HeightField& s, glm::dvec2 xy, double phi) {
  const glm::dvec2 d(std::cos(phi), std::sin(phi));
  const double z0 = s.height(xy.x, xy.y);
  double best = -pi / 2;
  // Geometric steps from 1e-5 of the radius: fine near the point, where the local slope
  // decides, and 400 steps out to the radius.
  constexpr int kSteps = 400;
  const double first = 1e-5 * s.search_radius, ratio = std::pow(1e5, 1.0 / (kSteps - 1));
  double t = first;
  for (int i = 0; i < kSteps; ++i, t *= ratio) {
    const double z = s.height(xy.x + t * d.x, xy.y + t * d.y);
    if (std::isfinite(z)) best = std::max(best, std::atan2(z - z0, t));
  }
  return best;
}

OracleCase makeCase(std::string name, HeightField surface, Material material, int s, int azimuths, uint32_t seed) {
  OracleCase c{std::move(name), material, std::move(surface), {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int j = 0; j < s; ++j)
    for (int i = 0; i < s; ++i) {
      OracleSample sample;
      sample.xy = c.surface.patch * glm::dvec2((i + u(rng)) / s, (j + u(rng)) / s);
      sample.n = c.surface.normal(sample.xy.x, sample.xy.y);
      sample.k = c.surface.albedo(sample.xy.x, sample.xy.y);
      for (int a = 0; a < azimuths; ++a)
        sample.horizon.push_back(horizonAt(c.surface, sample.xy, 2 * pi * a / azimuths));
      c.samples.push_back(std::move(sample));
    }
  return c;
}

Footprint footprintOf(const OracleCase& c, const MapSet& maps) {
  MomentAccumulator acc(static_cast<int>(c.samples.front().horizon.size()));
  for (const OracleSample& s : c.samples) acc.addCovered(s.n, s.k, s.horizon.data());
  return normalizeMoments(acc.result(), maps);
}

std::vector<glm::dvec3> footprintReferences(const OracleCase& c, const std::vector<glm::dvec3>& dirs) {
  const glm::dvec3 g(0, 0, 1);
  const size_t nd = dirs.size();
  // Visibility of every direction from every sample, once.
  std::vector<char> visible(c.samples.size() * nd);
  for (size_t s = 0; s < c.samples.size(); ++s)
    for (size_t d = 0; d < nd; ++d) {
      const glm::dvec3 w = dirs[d];
      visible[s * nd + d] =
          std::asin(std::clamp(w.z, -1.0, 1.0)) > horizonAt(c.surface, c.samples[s].xy, std::atan2(w.y, w.x));
    }
  std::vector<glm::dvec3> result(nd * nd, glm::dvec3(0.0));
  for (size_t vi = 0; vi < nd; ++vi) {
    const glm::dvec3 v = dirs[vi];
    double den = 0;
    std::vector<glm::dvec3> num(nd, glm::dvec3(0.0));
    for (size_t s = 0; s < c.samples.size(); ++s) {
      const OracleSample& sample = c.samples[s];
      if (!visible[s * nd + vi]) continue;
      const double jacobian = std::max(glm::dot(sample.n, v), 0.0) / glm::dot(sample.n, g);
      den += jacobian;
      for (size_t li = 0; li < nd; ++li)
        if (visible[s * nd + li]) num[li] += shadeBaseMaterial(sample.n, dirs[li], v, sample.k, c.material) * jacobian;
    }
    for (size_t li = 0; li < nd; ++li) result[li * nd + vi] = den > 0 ? num[li] / den : glm::dvec3(0.0);
  }
  return result;
}

namespace {

Material glossy(double roughness) {
  Material m;
  m.roughness = static_cast<float>(roughness);
  m.base_color = glm::vec3(0.5f);
  return m;
}

glm::dvec3 grey(double, double) { return glm::dvec3(0.5); }

// Normal of z = h(x, y) from its gradient.
glm::dvec3 fromGradient(double hx, double hy) { return glm::normalize(glm::dvec3(-hx, -hy, 1)); }

}  // namespace

OracleCase flatCase(double roughness) {
  HeightField s{[](double, double) { return 0.0; }, [](double, double) { return glm::dvec3(0, 0, 1); }, grey, 1, 1};
  return makeCase("flat", s, glossy(roughness), 8);
}

// z = A sin(2 pi x) sin(2 pi y) (or A sin(2 pi x) alone), one period per patch, A set so that
// the steepest slope is slope_deg.
OracleCase sineCase(const std::string& name, double slope_deg, double roughness, bool anisotropic) {
  const double k = 2 * pi, a = std::tan(slope_deg * pi / 180) / k;
  HeightField s;
  if (anisotropic) {
    s.height = [=](double x, double) { return a * std::sin(k * x); };
    s.normal = [=](double x, double) { return fromGradient(a * k * std::cos(k * x), 0); };
  } else {
    s.height = [=](double x, double y) { return a * std::sin(k * x) * std::sin(k * y); };
    s.normal = [=](double x, double y) {
      return fromGradient(a * k * std::cos(k * x) * std::sin(k * y), a * k * std::sin(k * x) * std::cos(k * y));
    };
  }
  s.albedo = grey;
  return makeCase(name, s, glossy(roughness));
}

OracleCase bumpsCase(const std::string& name, double rms_slope_deg, int periods, double roughness, uint32_t seed) {
  // Wave vectors on the integer lattice (times 2 pi periods) keep the patch periodic.
  const int lattice[8][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}, {2, 1}, {1, 2}, {-2, 1}, {-1, 2}};
  struct Wave {
    glm::dvec2 k;
    double a, phase;
  };
  std::vector<Wave> waves;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 2 * pi);
  // Each wave a / |k| contributes slope variance a^2 / 2; equal shares give the RMS slope.
  const double a = std::tan(rms_slope_deg * pi / 180) / std::sqrt(8 / 2.0);
  for (const auto& q : lattice) {
    const glm::dvec2 k = 2 * pi * periods * glm::dvec2(q[0], q[1]);
    waves.push_back({k, a / glm::length(k), u(rng)});
  }
  HeightField s;
  s.height = [=](double x, double y) {
    double z = 0;
    for (const Wave& w : waves) z += w.a * std::sin(glm::dot(w.k, glm::dvec2(x, y)) + w.phase);
    return z;
  };
  s.normal = [=](double x, double y) {
    glm::dvec2 grad(0.0);
    for (const Wave& w : waves) grad += w.a * std::cos(glm::dot(w.k, glm::dvec2(x, y)) + w.phase) * w.k;
    return fromGradient(grad.x, grad.y);
  };
  s.albedo = grey;
  return makeCase(name, s, glossy(roughness));
}

// "∧" grooves along y, facets at 45 degrees, two periods per patch.
OracleCase vGrooveCase(double roughness) {
  HeightField s;
  s.height = [](double x, double) {
    const double f = x * 2 - std::floor(x * 2);
    return 0.25 * (1 - 2 * std::abs(f - 0.5));
  };
  s.normal = [](double x, double) {
    const double f = x * 2 - std::floor(x * 2);
    return glm::normalize(glm::dvec3(f < 0.5 ? -1 : 1, 0, 1));
  };
  s.albedo = grey;
  return makeCase("v-grooves", s, glossy(roughness));
}

// Micro-cylinder arcs along y spanning normals of +-45 degrees, four per patch.
OracleCase cylindersCase(double roughness) {
  const double period = 0.25, beta = pi / 4, radius = period / (2 * std::sin(beta));
  HeightField s;
  auto local = [=](double x) { return x / period - std::floor(x / period) - 0.5; };  // in [-0.5, 0.5)
  s.height = [=](double x, double) {
    const double u = local(x) * period;
    return std::sqrt(radius * radius - u * u) - radius * std::cos(beta);
  };
  s.normal = [=](double x, double) {
    const double u = local(x) * period;
    return glm::normalize(glm::dvec3(u, 0, std::sqrt(radius * radius - u * u)));
  };
  s.albedo = grey;
  return makeCase("cylinders", s, glossy(roughness));
}

// A spherical cap under one texel: the coarse plane is tangent at its top, normals spread
// over a cone of half_angle: the curvature a flat coarse texel cannot show.
OracleCase sphereCapCase(double half_angle_deg, double roughness) {
  const double half = half_angle_deg * pi / 180, radius = 0.5 / std::sin(half);  // the cap spans [-0.5, 0.5]
  HeightField s;
  s.height = [=](double x, double y) {
    const double u = x - 0.5, w = y - 0.5, r2 = u * u + w * w;
    return r2 <= radius * radius ? std::sqrt(radius * radius - r2) - radius : std::nan("");
  };
  s.normal = [=](double x, double y) {
    const double u = x - 0.5, w = y - 0.5;
    return glm::normalize(glm::dvec3(u, w, std::sqrt(std::max(radius * radius - u * u - w * w, 0.0))));
  };
  s.albedo = grey;
  s.search_radius = 1.5;
  // Only the part inside the cap's disk is surface.
  OracleCase c = makeCase("sphere-cap", s, glossy(roughness));
  std::erase_if(c.samples, [&](const OracleSample& o) { return glm::length(o.xy - glm::dvec2(0.5)) > 0.5; });
  return c;
}

// Dark spherical caps (albedo 0.1) on bright ground (0.9), half the area each, one cap
// per quarter of the patch; the caps rise at 60 degrees at their rim (a hemisphere's
// vertical rim would make the parallax Jacobian 1 / (n.g) unbounded there).
OracleCase twoToneBumpsCase(double roughness) {
  const double cell = 0.5, foot = cell / std::sqrt(2 * pi);  // pi foot^2 = cell^2 / 2
  const double radius = foot / std::sin(pi / 3), drop = radius * std::cos(pi / 3);
  auto local = [=](double x, double y) {
    return glm::dvec2(x / cell - std::floor(x / cell) - 0.5, y / cell - std::floor(y / cell) - 0.5) * cell;
  };
  HeightField s;
  s.height = [=](double x, double y) {
    const glm::dvec2 p = local(x, y);
    const double r2 = glm::dot(p, p);
    return r2 < foot * foot ? std::sqrt(radius * radius - r2) - drop : 0.0;
  };
  s.normal = [=](double x, double y) {
    const glm::dvec2 p = local(x, y);
    const double r2 = glm::dot(p, p);
    return r2 < foot * foot ? glm::normalize(glm::dvec3(p, std::sqrt(radius * radius - r2))) : glm::dvec3(0, 0, 1);
  };
  s.albedo = [=](double x, double y) {
    const glm::dvec2 p = local(x, y);
    return glm::dvec3(glm::dot(p, p) < foot * foot ? 0.1 : 0.9);
  };
  return makeCase("two-tone-bumps", s, glossy(roughness));
}

std::vector<glm::dvec3> oracleDirections() {
  std::vector<glm::dvec3> dirs;
  for (double elevation : {90.0, 60.0, 30.0, 15.0, 5.0})
    for (double azimuth : {0.0, 70.0, 180.0, 250.0}) {
      if (elevation == 90.0 && azimuth > 0) continue;
      const double e = elevation * pi / 180, a = azimuth * pi / 180;
      dirs.emplace_back(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    }
  return dirs;
}

}  // namespace aplod::test
