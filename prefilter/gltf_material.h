// What a stock glTF 2.0 metallic-roughness material can hold of a filtered footprint: one
// unit normal, one isotropic GGX roughness, an albedo and an ambient occlusion per texel.
// The glTF export writes these into 8-bit textures and the sweep's `gltf` variant (V6)
// shades with them as an engine does, with the base material's BRDF (prefilter/brdf.h).
//
// Based on: Olano, Baker. LEAN mapping. 2010 (the widened lobe it reduces);
//           Khronos. glTF 2.0 specification, section 3.9 (materials). 2021.
#pragma once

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

struct GltfTexel {
  glm::dvec3 normal{0, 0, 1};  // unit, world frame: the axis m of V3's lobe
  double roughness = 1;        // glTF's perceptual roughness, sqrt(alpha), in [kMinRoughness, 1]
  glm::dvec3 base_color{0.8};  // linear: E[k], or the coarse colour without a colour map
  double occlusion = 1;        // ambientVisibility of the horizon moments, 1 without them
};

// A footprint as a glTF material texel: V3's lobe (widenedLobe) reduced by `fit`.
GltfTexel gltfTexel(const Footprint& texel, const Material& material, const CoarsePoint& coarse,
                    IsotropicFit fit = kDefaultIsotropicFit);

// The glTF BRDF (prefilter/brdf.h's base material with alpha = roughness^2) on a texel,
// for a directional light of unit irradiance from l seen from v. Occlusion is left out:
// glTF applies it to indirect light only, and the sweep lights with one directional light.
glm::dvec3 shadeGltf(const GltfTexel& texel, const Material& material, glm::dvec3 l, glm::dvec3 v);

}  // namespace aplod
