// What a stock glTF 2.0 metallic-roughness material can hold of a filtered footprint: one
// unit normal, one isotropic GGX roughness, an albedo and an ambient occlusion per texel,
// and with KHR_materials_anisotropy a direction and strength that widen the lobe along one
// axis.
// The glTF export writes these into 8-bit textures and the sweep's `gltf` variant (V6)
// shades with them as an engine does, with the base material's BRDF (prefilter/brdf.h).
//
// Based on: Olano, Baker. LEAN mapping. 2010 (the widened lobe it reduces);
//           Khronos. glTF 2.0 specification, section 3.9 (materials). 2021.
//           Khronos. KHR_materials_anisotropy. 2023.
#pragma once

#include <optional>

#include <glm/mat2x2.hpp>
#include <glm/vec3.hpp>

#include "prefilter/material.h"
#include "prefilter/texel_moments.h"
#include "prefilter/variants.h"

namespace aplod {

// An isotropic GGX standing in for an anisotropic one with the 2x2 "alpha^2" matrix A
// (prefilter/ggx.h), by A's eigenvalues a1 >= a2:
//   Mean           alpha^2 = (a1 + a2) / 2    the same total slope variance
//   GeometricMean  alpha^2 = sqrt(a1 a2)      the same peak D(m) = 1 / (pi sqrt(det A))
//   Largest        alpha^2 = a1               no direction narrower than it was
// The default is the one tests/prefilter/gltf_material_test.cpp measures closest to the
// anisotropic lobe's reflected radiance over all light and view directions: summed relative
// RMS difference 2.56 (geometric mean), 2.92 (mean), 4.68 (largest) over 12 lobes of
// anisotropy 1 to 10, where the best isotropic alpha^2 of a scan per lobe gets 2.45.
enum class IsotropicFit { Mean, GeometricMean, Largest };
inline constexpr IsotropicFit kDefaultIsotropicFit = IsotropicFit::GeometricMean;
double isotropicAlpha2(const glm::dmat2& a2, IsotropicFit fit = kDefaultIsotropicFit);

// KHR_materials_anisotropy's lobe for the "alpha^2" matrix A: GGX with alpha_b = sqrt(a2)
// across the widest axis and alpha_t = mix(alpha_b, 1, strength^2) = sqrt(a1) along it
// (alpha_t clamped to 1, the most the extension holds), a1 >= a2 A's eigenvalues; `angle`
// is the widest axis's angle from the first axis of A's frame towards the second, in
// (-pi/2, pi/2]. The roughness is clamped to [kMinRoughness, 1] first, as everywhere.
struct AnisotropicRoughness {
  double roughness = 1;  // perceptual, sqrt(alpha_b)
  double strength = 0;   // in [0, 1]
  double angle = 0;
};
AnisotropicRoughness anisotropicRoughness(const glm::dmat2& a2);

struct GltfTexel {
  glm::dvec3 normal{0, 0, 1};      // unit, world frame: the axis m of V3's lobe
  double roughness = 1;            // glTF's perceptual roughness, sqrt(alpha), in [kMinRoughness, 1]
  glm::dvec3 base_color{0.8};      // linear: E[k], or the coarse colour without a colour map
  double occlusion = 1;            // ambientVisibility of the horizon moments, 1 without them
  std::optional<double> metallic;  // E[m] with material moments (shadeGltf's metalness); none: the material's
  // KHR_materials_anisotropy, where the material has it: GGX with alpha_t = mix(alpha, 1,
  // anisotropy^2) along anisotropy_t and alpha_b = alpha = roughness^2 along anisotropy_b,
  // the two directions as the engine builds them (three.js: T = t x + b y and B = b x - t y
  // from the texture's direction (x, y) in the interpolated vertex frame, not made
  // orthogonal to the mapped normal).
  bool anisotropic = false;
  double anisotropy = 0;  // strength in [0, 1]
  glm::dvec3 anisotropy_t{1, 0, 0}, anisotropy_b{0, 1, 0};
};

// The lobe a glTF material holds: one isotropic roughness (by an IsotropicFit), or with
// KHR_materials_anisotropy the anisotropic one.
enum class GltfLobe { Isotropic, Anisotropic };

// A footprint as a glTF material texel: V3's lobe (widenedLobe) reduced by `fit`, or with
// `lobe` Anisotropic by anisotropicRoughness (then anisotropy_t is the widest axis in the
// plane of the normal and anisotropy_b = normal x anisotropy_t).
GltfTexel gltfTexel(const Footprint& texel, const Material& material, const CoarsePoint& coarse,
                    IsotropicFit fit = kDefaultIsotropicFit, GltfLobe lobe = GltfLobe::Isotropic);

// How far a texel's specular lobe is from V3's lobe `lobe`: the relative RMS difference of
// D Vis (n.l) over every pair of light and view directions from a set spread evenly over
// the hemisphere about lobe.m (midpoints of `rings` bands in cos theta and 2 `rings`
// sectors in phi: equal solid angles), with F = 1. The measure the isotropic fit was chosen
// by (tests/prefilter/gltf_material_test.cpp), and what the export's anisotropy Auto reads.
double gltfLobeError(const AnisotropicGgx& lobe, const GltfTexel& texel, int rings = 6);

// The glTF BRDF (prefilter/brdf.h's base material with alpha = roughness^2) on a texel,
// for a directional light of unit irradiance from l seen from v; an anisotropic texel
// takes KHR_materials_anisotropy's D and height-correlated Smith visibility, written as
// three.js writes them (Filament's form). Occlusion is left out: glTF applies it to
// indirect light only, and the sweep lights with one directional light.
glm::dvec3 shadeGltf(const GltfTexel& texel, const Material& material, glm::dvec3 l, glm::dvec3 v);

}  // namespace aplod
