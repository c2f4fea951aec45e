// What a texel stores (DESIGN 4.2): linear moments of the fine surface under it, every
// channel a plain average of per-sample values, premultiplied by coverage, so that MIP
// reduction and bilinear, trilinear or anisotropic filtering are exact on them (S2.3, S7.1.1).
// Derived quantities (normalized normals, variances) are computed after filtering.
//
// Based on: Olano, North. Normal distribution mapping. 1997 (3D Gaussian of normals, S17).
//           Tan et al. Multiresolution reflectance filtering. 2005 (horizon moments, S26).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "prefilter/material.h"

namespace aplod {

inline constexpr int kDefaultHorizonAzimuths = 8;

// The maps an asset may hold; coverage is channel 0 of each.
enum class MapKind { NormalMoments, Color, ColorNormal, Horizon, Material };
inline constexpr size_t kMapKindCount = 5;
inline constexpr std::array<MapKind, kMapKindCount> kMapKinds = {
    MapKind::NormalMoments, MapKind::Color, MapKind::ColorNormal, MapKind::Horizon, MapKind::Material};

std::string_view mapName(MapKind kind);  // "normal_moments", "color", "color_normal", "horizon", "material"
std::optional<MapKind> parseMapName(std::string_view name);
// Channel names in file order:
//   normal_moments: coverage n.x n.y n.z nn.xx nn.yy nn.zz nn.xy nn.xz nn.yz      (10)
//   color:          coverage k.r k.g k.b                                         (4)
//   color_normal:   coverage kn.r.x kn.r.y kn.r.z kn.g.x ... kn.b.z               (10)
//   horizon:        coverage h0.mean h0.sq h1.mean h1.sq ...                     (1 + 2 N)
//   material:       coverage a2 a4 a6 m mk.r mk.g mk.b                           (8)
// where n is the unit world-frame shading normal, k the linear albedo, and h_i.mean,
// h_i.sq the horizon elevation (radians, above the coarse tangent plane) in azimuth
// 2 pi i / N (measured from the coarse tangent t towards b) and its square; a2 the base
// material's GGX alpha^2 (roughness^4), a4 and a6 its square and cube, m its metalness
// and mk the metalness times the albedo: where materials vary under a texel, the base lobe
// is the two-node Gauss rule of those moments of alpha^2 (baseLobes), and f is linear in
// (1 - m) k, m and m k (DESIGN 4).
std::vector<std::string> channelNames(MapKind kind, int azimuths = kDefaultHorizonAzimuths);
int channelCount(MapKind kind, int azimuths = kDefaultHorizonAzimuths);

// Which maps a texel (or asset) has.
struct MapSet {
  std::array<bool, kMapKindCount> present = {true, true, true, true, true};
  bool has(MapKind kind) const { return present[static_cast<size_t>(kind)]; }
  void set(MapKind kind, bool on) { present[static_cast<size_t>(kind)] = on; }
  static MapSet none() { return MapSet{{false, false, false, false, false}}; }
};

// Symmetric 3x3 as its six distinct entries.
struct Sym3 {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
  static Sym3 outer(glm::dvec3 a) { return {a.x * a.x, a.y * a.y, a.z * a.z, a.x * a.y, a.x * a.z, a.y * a.z}; }
  glm::dmat3 matrix() const { return glm::dmat3(xx, xy, xz, xy, yy, yz, xz, yz, zz); }
  Sym3& operator+=(const Sym3& o);
  Sym3& operator*=(double s);
};

// Premultiplied moments of one texel or filtered footprint: coverage c and c E[.] of each
// quantity over the covered part. Every operation here is linear.
struct TexelMoments {
  double coverage = 0;
  glm::dvec3 n{0.0};            // c E[n]
  Sym3 nn;                      // c E[n n^T]
  glm::dvec3 k{0.0};            // c E[k]
  glm::dmat3 kn{0.0};           // column j: c E[k_j n]
  std::vector<double> horizon;  // per azimuth i: [2i] = c E[theta_i], [2i + 1] = c E[theta_i^2]
  double a2 = 0;                // c E[alpha^2]
  double a4 = 0;                // c E[alpha^4]
  double a6 = 0;                // c E[alpha^6]
  double m = 0;                 // c E[metallic]
  glm::dvec3 mk{0.0};           // c E[metallic k]

  explicit TexelMoments(int azimuths = kDefaultHorizonAzimuths) : horizon(2 * static_cast<size_t>(azimuths), 0.0) {}
  int azimuths() const { return static_cast<int>(horizon.size() / 2); }

  TexelMoments& operator+=(const TexelMoments& o);  // both must have the same azimuth count
  TexelMoments& operator*=(double s);

  // The map's channels, in channelNames() order, as floats (out holds channelCount()).
  void writeChannels(MapKind kind, float* out) const;
  // Sets this map's part (and the coverage) from its channels.
  void readChannels(MapKind kind, const float* in);
};

// The 2x2 box reduction of a MIP level: the mean of four texels.
TexelMoments mipReduce(const TexelMoments& a, const TexelMoments& b, const TexelMoments& c, const TexelMoments& d);

// Sums samples in double for one texel. Every sample of the texel's sampling pattern is
// either covered (a fine-surface point was found) or not (outside the chart, or a miss).
class MomentAccumulator {
 public:
  explicit MomentAccumulator(int azimuths = kDefaultHorizonAzimuths) : sum_(azimuths) {}
  // n: unit normal; k: linear albedo; horizon: `azimuths` elevation angles, or null when
  // this sample's horizon was not traced (the horizon moments then come from the samples
  // whose horizons were); alpha2, metallic: the base material's GGX alpha^2 and metalness.
  void addCovered(glm::dvec3 n, glm::dvec3 k, const double* horizon, double alpha2 = 0, double metallic = 0);
  void addUncovered() { ++samples_; }
  size_t samples() const { return samples_; }
  size_t covered() const { return covered_; }
  // Sums divided by the number of samples: premultiplied moments, coverage covered/samples;
  // the horizon moments are the mean over the traced samples times the coverage.
  TexelMoments result() const;
  // The same into `out` (its storage reused), and a fresh start of the sums.
  void resultInto(TexelMoments& out) const;
  void reset();

 private:
  TexelMoments sum_;
  size_t samples_ = 0, covered_ = 0, traced_ = 0;
};

// Moments divided by the coverage: what shading uses.
struct Footprint {
  double coverage = 0;              // 0: nothing under this footprint (shade the coarse surface)
  MapSet maps = MapSet::none();     // which of the fields below carry data
  glm::dvec3 mean_normal{0, 0, 1};  // E[n], |E[n]| <= 1
  glm::dmat3 second_moment{1.0};    // E[n n^T]
  glm::dvec3 color{0.0};            // E[k]
  glm::dmat3 color_normal{0.0};     // column j: E[k_j n]
  std::vector<glm::dvec2> horizon;  // per azimuth: (E[theta], E[theta^2])
  double alpha2 = 0;                // E[alpha^2]
  double alpha4 = 0;                // E[alpha^4]
  double alpha6 = 0;                // E[alpha^6]
  double metallic = 0;              // E[m]
  glm::dvec3 metallic_albedo{0.0};  // E[m k]
};

// Coverages below kMinCoverage carry no usable data (their moments are rounding noise).
inline constexpr double kMinCoverage = 1e-6;
Footprint normalizeMoments(const TexelMoments& moments, const MapSet& maps);

// The base material a footprint shades with: `base`, or where it holds the material map,
// the GGX alpha sqrt(E[alpha^2]) (roughness E[alpha^2]^(1/4)) and metalness E[m]. The
// lobe's alpha^2 is then E[alpha^2] + 2 S: the slope covariance of a mixture of GGX lobes
// is the mean of theirs (Beckmann's alpha^2 being twice the slope variance), exactly as
// the slope covariance S of the normals enters (LEAN). The albedo and Fresnel use E[m k]
// too (mixedBrdfWeights).
Material texelMaterial(const Footprint& texel, const Material& base);
// Whether a footprint holds material moments: the map, and a positive E[alpha^2] (every
// baked sample has alpha^2 >= kMinRoughness^4 > 0; a footprint made without them has 0).
bool hasMaterialMoments(const Footprint& texel);

// The base material's GGX lobes under a footprint: the base's alpha^2 alone, or with
// material moments the two-node Gauss quadrature of the distribution of x = alpha^2 from
// E[x], E[x^2] and E[x^3] (the nodes are the roots of x^2 + c1 x + c0, orthogonal to 1 and
// x under it; one node where its variance is below 1e-6 of E[x]^2). Exact for any two
// materials in any shares (the nodes and weights are theirs); for more, the rule that
// holds four moments, its nodes always within the materials' range. No single lobe holds
// a narrow and a wide one at once: the best single GGX misses an equal mixture of
// roughness 0.1 and 0.6 by 99% RMS over the oracle's directions
// (tests/prefilter/material_moments_test.cpp).
struct BaseLobes {
  int count = 1;
  double alpha2[2] = {0, 0};
  double weight[2] = {1, 0};
};
BaseLobes baseLobes(const Footprint& texel, const Material& base);

}  // namespace aplod
