// The base material, glTF 2.0 metallic-roughness, evaluated at one surface point: what
// the reference renderer computes at every fine hit, and what every shading variant
// reduces to on a flat patch.
//
//   f = (1 - metallic) [(1 - F_d) k / pi + F_d D V] + metallic F_m D V
//   F_d = 0.04 + 0.96 (1 - v.h)^5 (dielectric),  F_m = k + (1 - k) (1 - v.h)^5 (metal)
//
// with D and V the GGX distribution and height-correlated Smith visibility for alpha =
// roughness^2 (prefilter/ggx.h), k the albedo and h = normalize(l + v).
#pragma once

#include <glm/vec3.hpp>

#include "prefilter/material.h"

namespace aplod {

// The parts of f that do not depend on the normal: for every normal n,
//   f(n) (n.l)+ = diffuse (n.l)+ + specular D(h; n) V(n) (n.l)+.
struct BrdfWeights {
  glm::dvec3 diffuse;      // (1 - metallic) (1 - F_d) k / pi
  glm::dvec3 specular;     // (1 - metallic) F_d + metallic F_m
  double transmitted = 1;  // 1 - F_d, the same in every channel: what the diffuse weights share
};

// h = normalize(l + v), or the "no half vector" limit (v.h = 0) when l = -v.
glm::dvec3 halfVector(glm::dvec3 l, glm::dvec3 v);
BrdfWeights brdfWeights(glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material);
// The same averaged over a footprint whose metalness varies: f is linear in (1 - m) k, m
// and m k, so with albedo E[k], metallic E[m] and metallic_albedo E[m k] (m k where m is
// one value) the weights are exactly the footprint's mean:
//   diffuse = (1 - F_d) (E[k] - E[m k]) / pi,
//   specular = (1 - E[m]) F_d + E[m] s + E[m k] (1 - s),  s = (1 - v.h)^5.
BrdfWeights mixedBrdfWeights(glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, double metallic,
                             glm::dvec3 metallic_albedo);
// brdfWeights(l, v, 1, material).diffuse, from weights `w` found for the same l and v and any
// albedo (their Fresnel is the same): without a second Fresnel.
glm::dvec3 whiteDiffuseWeight(const BrdfWeights& w, const Material& material);
// f(l, v) max(n.l, 0) from the weights, with GGX alpha `alpha` (shadeBaseMaterial's body).
glm::dvec3 shadeWeights(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, const BrdfWeights& w, double alpha);

// Reflected radiance per channel, f(l, v) max(n.l, 0), for a directional light of unit
// irradiance from l seen from v, with the unit normal n and the linear albedo k. Zero
// when n.l <= 0; n.v is clamped to [0, 1] (a shading normal may turn away from a visible
// point). Reciprocal in l and v.
glm::dvec3 shadeBaseMaterial(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material);
// The same with another GGX alpha than the material's (a widened lobe, V2).
glm::dvec3 shadeBaseMaterial(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material,
                             double alpha);

// GGX alpha of a material: roughness^2, with roughness clamped to [kMinRoughness, 1].
double materialAlpha(const Material& material);

}  // namespace aplod
