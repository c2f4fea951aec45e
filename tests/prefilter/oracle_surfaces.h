// Sample sets drawn from surfaces with known geometry, for the oracle tests of the
// shading variants: every sample carries what the bake will record (normal, colour,
// horizon angles at the stored azimuths), and the surface can answer the exact horizon
// in any azimuth, so that the footprint average of the base material (S4) can be computed
// by brute force over the very samples whose moments the variants shade.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "prefilter/material.h"
#include "prefilter/texel_moments.h"
#include "prefilter/variants.h"

namespace aplod::test {

// A height field z = height(x, y) over the coarse plane z = 0 (g = +z, t = +x, b = +y).
struct HeightField {
  std::function<double(double, double)> height;
  std::function<glm::dvec3(double, double)> normal;  // unit, analytic
  std::function<glm::dvec3(double, double)> albedo;  // linear
  double patch = 1;                                  // samples cover [0, patch]^2
  double search_radius = 1;                          // horizon search radius (bounded, DESIGN 4.3)
};

struct OracleSample {
  glm::dvec2 xy{0.0};
  glm::dvec3 n{0.0}, k{0.0};
  std::vector<double> horizon;  // at azimuths 2 pi i / N
};

struct OracleCase {
  std::string name;
  Material material;
  HeightField surface;
  std::vector<OracleSample> samples;
};

// Horizon elevation at (x, y) in azimuth phi: the highest elevation of the surface seen
// within the search radius, by marching (with the first step tiny, so that the local
// tangent plane is part of it).
double horizonAt(const HeightField& s, glm::dvec2 xy, double phi);

// s x s stratified, jittered (seeded) samples of the patch with horizons at N azimuths.
OracleCase makeCase(std::string name, HeightField surface, Material material, int s = 40,
                    int azimuths = kDefaultHorizonAzimuths, uint32_t seed = 1);

// The moments a bake would store for the samples: one texel covering them all.
Footprint footprintOf(const OracleCase& c, const MapSet& maps = MapSet{});

// The pre-filtering equation (S4) over the samples, with exact per-sample visibility:
//   sum_j f_j(l, v) (n_j.l)+ V_j(l) V_j(v) J_j / sum_j V_j(v) J_j,  J_j = (n_j.v)+ / (n_j.g),
// for every pair of the directions: result[i * dirs.size() + j] is for l = dirs[i], v = dirs[j].
std::vector<glm::dvec3> footprintReferences(const OracleCase& c, const std::vector<glm::dvec3>& dirs);

// The test surfaces.
OracleCase flatCase(double roughness);
OracleCase sineCase(const std::string& name, double slope_deg, double roughness, bool anisotropic);
// A sum of eight sinusoids in as many directions (random phases, seeded), with `periods`
// periods of the longest across the patch and an RMS slope of rms_slope_deg: bumps whose
// slopes are close to Gaussian, unlike a single product of sines.
OracleCase bumpsCase(const std::string& name, double rms_slope_deg, int periods, double roughness, uint32_t seed = 7);
OracleCase vGrooveCase(double roughness);
OracleCase cylindersCase(double roughness);
OracleCase sphereCapCase(double half_angle_deg, double roughness);
OracleCase twoToneBumpsCase(double roughness);

// The light and view directions of the comparisons: elevations from 90 down to 5 degrees
// at several azimuths (g = +z), so that grazing angles and the retro-reflection (l = v) are in.
std::vector<glm::dvec3> oracleDirections();

}  // namespace aplod::test
