#include "gen/surfaces.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "util/random.h"

namespace aplod {

namespace {

using std::numbers::pi;

uint64_t hashLattice(int64_t x, int64_t y, uint64_t seed) {
  SplitMix64 h{seed ^ (static_cast<uint64_t>(x) * kSplitMixGamma) ^ (static_cast<uint64_t>(y) * 0xC2B2AE3D27D4EB4Full)};
  h.next();
  return h.next();
}

struct Builder {
  Mesh mesh;

  uint32_t add(glm::dvec3 p, glm::dvec3 n, glm::dvec3 c) {
    mesh.positions.emplace_back(p);
    mesh.normals.emplace_back(glm::normalize(n));
    mesh.colors.emplace_back(c);
    return static_cast<uint32_t>(mesh.positions.size() - 1);
  }
  void tri(uint32_t a, uint32_t b, uint32_t c) { mesh.triangles.emplace_back(a, b, c); }
  void quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {  // a b c d counter-clockwise
    tri(a, b, c);
    tri(a, c, d);
  }
  // A grid of (nx + 1)(ny + 1) vertices made by vertex(i, j), counter-clockwise seen from
  // the side where i runs along the first and j along the second tangent.
  template <class VertexFn>
  void grid(int nx, int ny, VertexFn vertex) {
    const uint32_t base = static_cast<uint32_t>(mesh.positions.size());
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) vertex(i, j);
    auto at = [&](int i, int j) { return base + static_cast<uint32_t>(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  }
};

const glm::dvec3 kGrey(surface::kGreyAlbedo);
const glm::dvec3 kUp(0, 0, 1);

// plane: flat, uniformly coloured. Exists to test the case where no map is needed: every
// map-selection figure must be zero and every variant must equal V0.
// Statistics: n = +z everywhere, E[n] = (0, 0, 1), Sigma = 0, albedo 0.8.
Mesh plane(const GenOptions& o) {
  Builder b;
  const int n = o.resolution;
  b.grid(n, n, [&](int i, int j) {
    b.add({-0.5 + double(i) / n, -0.5 + double(j) / n, 0.0}, kUp, kGrey);
    if (i == n) reportProgress(o.progress, double(j + 1) / (n + 1));
  });
  return std::move(b.mesh);
}

// v-grooves: 512 parallel "∧" grooves with ridges along y, facets at exactly 45 degrees,
// valleys at z = -h/2 and ridges at z = +h/2 with h = half the period (1/1024), constant
// albedo 0.8. The grooves are piecewise planar, so a mesh keeps them exactly with 4
// triangles per groove: 512 of them take 2,048, more than the coarsest LOD of a default
// chain has (it stops before a level of under 500), so the chain flattens them, which is
// the mesoscale relief the horizon map is for. Cells are 1/(2 s 512) across x (s segments
// per facet, at least 1) and 1/N along y. Exists to test masking, shadowing and the
// hotspot: with the light in the xz-plane more than 45 degrees from +z a fraction of every
// facet is in shadow, and the retro-reflection direction sees no shadow at all (V(l, l) = 1).
// Statistics (exact, any resolution): every normal is (+-1, 0, 1)/sqrt(2), each on half
// of the area (projected or not); E[n] = (0, 0, 1/sqrt 2), E[n_x^2] = E[n_z^2] = 1/2,
// E[n_y^2] = 0; surface area sqrt(2) times the projected area.
Mesh vGrooves(const GenOptions& o) {
  Builder b;
  const int grooves = static_cast<int>(surface::kGroovePeriods);
  const int s = std::max(1, o.resolution / (2 * grooves));  // segments per facet
  const int ny = o.resolution;
  const double h = 0.5 / surface::kGroovePeriods;
  const double xs = 2.0 * grooves * s;  // lattice steps across x
  for (int g = 0; g < grooves; ++g) {
    for (int facet = 0; facet < 2; ++facet) {
      const glm::dvec3 normal = glm::dvec3(facet == 0 ? -1.0 : 1.0, 0.0, 1.0) / std::sqrt(2.0);
      b.grid(s, ny, [&](int i, int j) {
        const int x_step = (2 * g + facet) * s + i;
        const int m = x_step % (2 * s);  // steps past the last valley
        const double z = (m <= s ? m : 2 * s - m) * h / s - 0.5 * h;
        b.add({-0.5 + x_step / xs, -0.5 + double(j) / ny, z}, normal, kGrey);
      });
    }
    reportProgress(o.progress, double(g + 1) / grooves);
  }
  return std::move(b.mesh);
}

// brushed: 64 parallel micro-cylinders along y, each a circular arc spanning normals from
// -45 to +45 degrees in the xz-plane (radius R = period / (2 sin 45)), meeting the next in
// a 90-degree valley; constant albedo 0.8; mean height 0. Exists to test an anisotropic
// normal distribution: all the spread is along x, none along y.
// Statistics of the continuous surface (closed forms; beta = pi/4):
//   per projected area (what the bake samples): E[n_x] = E[n_y] = 0, E[n_x^2] = sin^2(beta)/3
//   = 1/6, E[n_y^2] = 0, E[n_z] = (beta + sin beta cos beta) / (2 sin beta) = 0.90891;
//   per surface area: the normal angle is uniform on [-45, 45] degrees, E[n_x^2] = 1/2 - 1/pi.
Mesh brushed(const GenOptions& o) {
  Builder b;
  const int cylinders = static_cast<int>(surface::kCylinders);
  const double beta = surface::kCylinderHalfAngle, period = 1.0 / surface::kCylinders;
  const double radius = period / (2.0 * std::sin(beta));
  const double mean = radius * (beta / (2.0 * std::sin(beta)) - std::cos(beta) / 2.0);
  const int s = std::max(4, 2 * o.resolution / cylinders);  // segments per arc: 8 at resolution 256
  const int ny = o.resolution;
  for (int c = 0; c < cylinders; ++c) {
    const double centre = -0.5 + (c + 0.5) * period;
    b.grid(s, ny, [&](int i, int j) {
      const double theta = -beta + 2.0 * beta * i / s;
      const double y = -0.5 + double(j) / ny;
      // The arc's ends sit on the shared lattice so that neighbours meet bit for bit.
      const double x = i == 0   ? -0.5 + c * period
                       : i == s ? -0.5 + (c + 1) * period
                                : centre + radius * std::sin(theta);
      const double z = (i == 0 || i == s) ? -mean : radius * (std::cos(theta) - std::cos(beta)) - mean;
      b.add({x, y, z}, {std::sin(theta), 0.0, std::cos(theta)}, kGrey);
    });
    reportProgress(o.progress, double(c + 1) / cylinders);
  }
  return std::move(b.mesh);
}

// two-tone-bumps: 16 x 16 dark hemispherical caps (albedo 0.1) on a bright flat ground
// (albedo 0.9) at z = 0, one per cell, centres jittered by up to 8% of a cell (seeded).
// Exists to test colour/normal correlation (survey S8.1.2): the dark parts are exactly the
// tilted ones, so E[k (n.l)] differs from E[k] E[n.l].
// Statistics (exact by construction): the caps' polygonal feet cover exactly half of the
// projected area (the radius is chosen for the polygon, not the circle: r = s /
// sqrt(M sin(2 pi / M)), M corners, s the cell size), so E[k] = 0.5 (0.1 + 0.9) = 0.5.
// For the continuous hemisphere, per projected area, E[n_z] = 1/2 + 1/2 * 2/3 = 5/6,
// E[k n_z] = 0.45 + 0.05 * 2/3 = 0.48333 against E[k] E[n_z] = 0.41667; the caps' surface
// area is twice their feet, so the dark albedo covers 2/3 of the surface area.
// The bumps of twoToneBumps, cell by cell: each a dark hemisphere on a ring of bright ground
// that meets the cell's border on the shared lattice.
struct TwoToneCells {
  explicit TwoToneCells(int resolution) {
    // K lattice steps per cell side (even, so that side midpoints are lattice points);
    // M = 4K corners around each foot; J rings of ground between foot and cell border.
    K = std::max(2, 2 * static_cast<int>(std::lround(resolution / (4.0 * cells))));
    M = 4 * K, J = std::max(1, K / 4), rows = K;
    radius = s / std::sqrt(M * std::sin(2.0 * pi / M));
    lattice = cells * K;
    ring_prev.resize(M), ring_next.resize(M), cap_prev.resize(M), cap_next.resize(M);
  }

  // Border corner i walks the cell's perimeter counter-clockwise from the middle of its
  // right side, one lattice step at a time; foot corner i is at angle 2 pi i / M.
  glm::ivec2 borderStep(int cx, int cy, int i) const {
    const int half = K / 2;
    int lx, ly;
    if (i < half)
      lx = K, ly = half + i;
    else if (i < half + K)
      lx = K - (i - half), ly = K;
    else if (i < half + 2 * K)
      lx = 0, ly = K - (i - half - K);
    else if (i < half + 3 * K)
      lx = i - half - 2 * K, ly = 0;
    else
      lx = K, ly = i - half - 3 * K;
    return glm::ivec2(cx * K + lx, cy * K + ly);
  }

  uint32_t borderVertex(int cx, int cy, int i) {
    const glm::ivec2 step = borderStep(cx, cy, i);
    const int64_t key = int64_t(step.y) * (lattice + 1) + step.x;
    auto [it, inserted] = border.try_emplace(key, 0);
    if (inserted)
      it->second = b.add({-0.5 + double(step.x) / lattice, -0.5 + double(step.y) / lattice, 0.0}, kUp, bright);
    return it->second;
  }

  glm::dvec2 foot(glm::dvec2 centre, int i) const {
    const double a = 2.0 * pi * i / M;
    return glm::dvec2(centre.x + radius * std::cos(a), centre.y + radius * std::sin(a));
  }

  // Ground: rings from the foot (t = 0) out to the cell border (t = 1).
  void ground(int cx, int cy, glm::dvec2 centre) {
    for (int i = 0; i < M; ++i) ring_prev[i] = b.add({foot(centre, i), 0.0}, kUp, bright);
    for (int j = 1; j <= J; ++j) {
      const double t = double(j) / J;
      for (int i = 0; i < M; ++i) {
        if (j == J) {
          ring_next[i] = borderVertex(cx, cy, i);
          continue;
        }
        const glm::ivec2 step = borderStep(cx, cy, i);
        const glm::dvec2 edge(-0.5 + double(step.x) / lattice, -0.5 + double(step.y) / lattice);
        ring_next[i] = b.add({(1.0 - t) * foot(centre, i) + t * edge, 0.0}, kUp, bright);
      }
      for (int i = 0; i < M; ++i) b.quad(ring_prev[i], ring_next[i], ring_next[(i + 1) % M], ring_prev[(i + 1) % M]);
      std::swap(ring_prev, ring_next);
    }
  }

  // Cap: latitude rows from the foot (horizontal normals) to the pole.
  void cap(glm::dvec2 centre) {
    for (int row = 0; row < rows; ++row) {
      const double phi = 0.5 * pi * row / rows;
      for (int i = 0; i < M; ++i) {
        const double a = 2.0 * pi * i / M;
        const glm::dvec3 n(std::cos(phi) * std::cos(a), std::cos(phi) * std::sin(a), std::sin(phi));
        const glm::dvec3 p = row == 0 ? glm::dvec3(foot(centre, i), 0.0) : glm::dvec3(centre, 0.0) + radius * n;
        cap_next[i] = b.add(p, n, dark);
      }
      if (row > 0)
        for (int i = 0; i < M; ++i) b.quad(cap_prev[i], cap_prev[(i + 1) % M], cap_next[(i + 1) % M], cap_next[i]);
      std::swap(cap_prev, cap_next);
    }
    const uint32_t pole = b.add({centre, radius}, kUp, dark);
    for (int i = 0; i < M; ++i) b.tri(cap_prev[i], cap_prev[(i + 1) % M], pole);
  }

  static constexpr int cells = surface::kBumpCells;
  static constexpr double s = 1.0 / cells;
  const glm::dvec3 dark{surface::kDarkAlbedo}, bright{surface::kBrightAlbedo};
  Builder b;
  int K = 2, M = 8, J = 1, rows = 2, lattice = 0;
  double radius = 0;
  std::unordered_map<int64_t, uint32_t> border;  // ground vertices on cell borders, shared
  std::vector<uint32_t> ring_prev, ring_next, cap_prev, cap_next;
};

Mesh twoToneBumps(const GenOptions& o) {
  TwoToneCells t(o.resolution);
  const double s = TwoToneCells::s;
  SplitMix64 rng{o.seed};
  for (int cy = 0; cy < TwoToneCells::cells; ++cy) {
    for (int cx = 0; cx < TwoToneCells::cells; ++cx) {
      const glm::dvec2 centre(-0.5 + (cx + 0.5) * s + surface::kBumpJitter * s * rng.symmetric(),
                              -0.5 + (cy + 0.5) * s + surface::kBumpJitter * s * rng.symmetric());
      t.ground(cx, cy, centre);
      t.cap(centre);
    }
    reportProgress(o.progress, double(cy + 1) / TwoToneCells::cells);
  }
  return std::move(t.b.mesh);
}

// Gradient noise (Perlin 2002, quintic fade) on the integer lattice, seeded per lattice
// point; values in about [-0.7, 0.7].
double gradientNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double u = x - fx, v = y - fy;
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  auto corner = [&](int dx, int dy) {
    const double angle = 2.0 * pi * static_cast<double>(hashLattice(ix + dx, iy + dy, seed) >> 11) * 0x1.0p-53;
    return std::cos(angle) * (u - dx) + std::sin(angle) * (v - dy);
  };
  const double a = fade(u), c = fade(v);
  const double bottom = corner(0, 0) + a * (corner(1, 0) - corner(0, 0));
  const double top = corner(0, 1) + a * (corner(1, 1) - corner(0, 1));
  return bottom + c * (top - bottom);
}

// Fractal Brownian motion: 4 octaves of gradient noise from 4 to 32 periods per unit (the
// finest has 8 grid steps per period at resolution 256),
// amplitude halving per octave, each octave shifted by a seeded offset.
double fbm(double x, double y, uint64_t seed) {
  double sum = 0, amplitude = 1, frequency = 4;
  SplitMix64 offsets{seed};
  for (int octave = 0; octave < 4; ++octave) {
    const double ox = 1000.0 * offsets.uniform(), oy = 1000.0 * offsets.uniform();
    sum += amplitude * gradientNoise(frequency * x + ox, frequency * y + oy, seed + octave);
    amplitude *= 0.5;
    frequency *= 2;
  }
  return sum;
}

// terrain: a fractal height field z = 0.1 (fbm - mean) / (max - min), green on the upper
// half of the heights and brown on the lower half, with a smooth band of 10% of the relief
// between them. Exists to test colour/visibility correlation (survey S8.1.3): the valleys,
// which see less of the sky, are brown, so a visibility-blind colour average is too green.
// Statistics (exact by construction, any seed): mean height 0 and peak-to-peak 0.1 over a
// fixed 257 x 257 reference lattice (so that every resolution samples the same surface);
// the green/brown split sits at the reference median height, so half of the (projected)
// area is on each side of it to within the sampling. Vertex normals are those of the
// height field as sampled (central differences over one grid step).
Mesh terrain(const GenOptions& o) {
  const uint64_t seed = o.seed;
  constexpr int kReference = 256;
  std::vector<double> reference;
  reference.resize((kReference + 1) * (kReference + 1));
  tbb::parallel_for(0, kReference + 1, [&](int j) {
    for (int i = 0; i <= kReference; ++i)
      reference[size_t(j) * (kReference + 1) + i] =
          fbm(-0.5 + double(i) / kReference, -0.5 + double(j) / kReference, seed);
  });
  double lo = reference[0], hi = reference[0], sum = 0;
  for (double z : reference) lo = std::min(lo, z), hi = std::max(hi, z), sum += z;
  const double mean = sum / reference.size(), scale = surface::kTerrainRelief / (hi - lo);
  std::nth_element(reference.begin(), reference.begin() + reference.size() / 2, reference.end());
  const double median = (reference[reference.size() / 2] - mean) * scale;
  const double band = 0.1 * surface::kTerrainRelief;
  const glm::dvec3 green(0.12, 0.30, 0.06), brown(0.28, 0.17, 0.08);

  // Heights on the grid plus a one-step border (for the normals), rows in parallel.
  const int n = o.resolution, side = n + 3;
  std::vector<double> z(size_t(side) * side);
  tbb::parallel_for(0, side, [&](int j) {
    for (int i = 0; i < side; ++i)
      z[size_t(j) * side + i] = (fbm(-0.5 + double(i - 1) / n, -0.5 + double(j - 1) / n, seed) - mean) * scale;
  });
  auto at = [&](int i, int j) { return z[size_t(j + 1) * side + (i + 1)]; };
  Builder b;
  b.grid(n, n, [&](int i, int j) {
    // Central differences over one grid step: the normal of the surface as tessellated
    // (at low resolutions the continuous surface's own normal would show detail that the
    // geometry does not have).
    const double dzdx = (at(i + 1, j) - at(i - 1, j)) * n / 2, dzdy = (at(i, j + 1) - at(i, j - 1)) * n / 2;
    const double t = std::clamp((at(i, j) - median + band) / (2 * band), 0.0, 1.0);
    const double w = t * t * (3 - 2 * t);
    b.add({-0.5 + double(i) / n, -0.5 + double(j) / n, at(i, j)}, {-dzdx, -dzdy, 1.0}, (1 - w) * brown + w * green);
    if (i == n) reportProgress(o.progress, double(j + 1) / (n + 1));
  });
  return std::move(b.mesh);
}

// bumpy-sphere: r(p) = 1 + a sum_i sin(24 q_i + phase_i), q = R p, for unit p, with a
// seeded rotation R and phases; a is solved for so that the steepest flank is exactly 30
// degrees (over 200k evaluation points); constant albedo 0.8. Exists to test a normal
// distribution spread by fine bumps on top of the coarse curvature of the sphere: about 15
// bump periods around every great circle. Tessellated as an equi-angular cube sphere with
// resolution / 2 cells along each cube edge (12 (resolution / 2)^2 triangles), closed and
// of genus 0. Normals are analytic: n ~ p - grad_s(r) / r.
// Statistics (exact by construction, any seed): steepest flank 30 degrees; the bump
// field's mean over the sphere is a (sin phase) 4 pi sin(24) / 24 per axis, so the mean
// radius is 1 to within 0.2 a (a is about 0.013). Measured for seed 1 at resolution 256
// (gen_surfaces_test.cpp): RMS slope 18.1 degrees over the vertices.
Mesh bumpySphere(const GenOptions& o) {
  SplitMix64 rng{o.seed};
  // A uniformly random rotation (Shoemake 1992) and three phases.
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const glm::dquat rotation(std::sqrt(u1) * std::cos(2 * pi * u3), std::sqrt(1 - u1) * std::sin(2 * pi * u2),
                            std::sqrt(1 - u1) * std::cos(2 * pi * u2), std::sqrt(u1) * std::sin(2 * pi * u3));
  const glm::dvec3 phase(2 * pi * rng.uniform(), 2 * pi * rng.uniform(), 2 * pi * rng.uniform());
  const double k = surface::kSphereWaveNumber;

  // Height h1 and tangential gradient g1 of the unit-amplitude bump field at unit p.
  auto field = [&](glm::dvec3 p, double& h1, glm::dvec3& g1) {
    const glm::dvec3 q = rotation * p;
    h1 = std::sin(k * q.x + phase.x) + std::sin(k * q.y + phase.y) + std::sin(k * q.z + phase.z);
    const glm::dvec3 grad_q =
        k * glm::dvec3(std::cos(k * q.x + phase.x), std::cos(k * q.y + phase.y), std::cos(k * q.z + phase.z));
    const glm::dvec3 grad = glm::conjugate(rotation) * grad_q;
    g1 = grad - glm::dot(grad, p) * p;
  };

  // Solve max_p atan(a |g1| / (1 + a h1)) = 30 degrees for a by bisection (monotone in a).
  constexpr int kSlopeSamples = 200000;
  std::vector<glm::dvec2> samples(kSlopeSamples);  // (|g1|, h1)
  const double golden = pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kSlopeSamples; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / kSlopeSamples, rho = std::sqrt(1 - z * z);
    const glm::dvec3 p(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
    double h1;
    glm::dvec3 g1;
    field(p, h1, g1);
    samples[i] = {glm::length(g1), h1};
  }
  const double target = std::tan(surface::kSphereMaxSlopeDeg * pi / 180.0);
  double lo = 0, hi = 0.3;
  for (int it = 0; it < 60; ++it) {
    const double a = 0.5 * (lo + hi);
    double steepest = 0;
    for (const glm::dvec2& s : samples) steepest = std::max(steepest, a * s.x / (1 + a * s.y));
    (steepest < target ? lo : hi) = a;
  }
  const double amplitude = 0.5 * (lo + hi);

  // Equi-angular cube sphere: every lattice point of the cube's surface once.
  const int n = std::max(8, o.resolution / 2);
  auto coord = [&](int c) { return c == 0 ? -1.0 : c == n ? 1.0 : std::tan(0.25 * pi * (2.0 * c / n - 1.0)); };
  Builder b;
  std::unordered_map<int64_t, uint32_t> index;
  auto vertex = [&](int ix, int iy, int iz) {
    const int64_t key = (int64_t(ix) * (n + 1) + iy) * (n + 1) + iz;
    auto [it, inserted] = index.try_emplace(key, 0);
    if (inserted) {
      const glm::dvec3 p = glm::normalize(glm::dvec3(coord(ix), coord(iy), coord(iz)));
      double h1;
      glm::dvec3 g1;
      field(p, h1, g1);
      const double r = 1 + amplitude * h1;
      it->second = b.add(r * p, p - amplitude * g1 / r, kGrey);
    }
    return it->second;
  };
  // Face (axis, side): the two other axes in an order that makes the outward side
  // counter-clockwise.
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          auto at = [&](int a, int c) {
            int ijk[3];
            ijk[axis] = side ? n : 0;
            ijk[ua] = side ? a : c;
            ijk[va] = side ? c : a;
            return vertex(ijk[0], ijk[1], ijk[2]);
          };
          b.quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
      }
      reportProgress(o.progress, (2.0 * axis + side + 1) / 6.0);
    }
  }
  return std::move(b.mesh);
}

}  // namespace

const std::vector<SurfaceInfo>& surfaceKinds() {
  static const std::vector<SurfaceInfo> kinds = {
      {SurfaceKind::BumpySphere, "bumpy-sphere",
       "fine bumps (up to 30 deg) on a unit sphere: normal spread plus coarse curvature", true, true},
      {SurfaceKind::VGrooves, "v-grooves", "45-degree grooves along y: masking, shadowing and the hotspot", false,
       false},
      {SurfaceKind::TwoToneBumps, "two-tone-bumps",
       "dark hemispherical bumps on bright ground, half the area each: colour/normal correlation", false, true},
      {SurfaceKind::Terrain, "terrain",
       "fractal height field, green tops and brown valleys: colour/visibility correlation", false, true},
      {SurfaceKind::Brushed, "brushed", "parallel micro-cylinders along y: an anisotropic normal distribution", false,
       false},
      {SurfaceKind::Plane, "plane", "flat and uniformly coloured: the case where no map is needed", false, false},
  };
  return kinds;
}

std::optional<SurfaceKind> parseSurfaceKind(std::string_view name) {
  for (const SurfaceInfo& info : surfaceKinds())
    if (info.name == name) return info.kind;
  return std::nullopt;
}

const SurfaceInfo& surfaceInfo(SurfaceKind kind) {
  for (const SurfaceInfo& info : surfaceKinds())
    if (info.kind == kind) return info;
  return surfaceKinds().front();
}

Mesh generateSurface(SurfaceKind kind, const GenOptions& options) {
  GenOptions o = options;
  o.resolution = std::clamp(o.resolution, kMinResolution, kMaxResolution);
  Mesh mesh;
  switch (kind) {
    case SurfaceKind::BumpySphere:
      mesh = bumpySphere(o);
      break;
    case SurfaceKind::VGrooves:
      mesh = vGrooves(o);
      break;
    case SurfaceKind::TwoToneBumps:
      mesh = twoToneBumps(o);
      break;
    case SurfaceKind::Terrain:
      mesh = terrain(o);
      break;
    case SurfaceKind::Brushed:
      mesh = brushed(o);
      break;
    case SurfaceKind::Plane:
      mesh = plane(o);
      break;
  }
  mesh.source = std::string(surfaceInfo(kind).name);
  reportProgress(o.progress, 1.0);
  return mesh;
}

}  // namespace aplod
