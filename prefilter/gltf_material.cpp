#include "prefilter/gltf_material.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

#include "prefilter/brdf.h"
#include "prefilter/horizon.h"

namespace aplod {

namespace {

// A symmetric 2x2 matrix's eigenvalues (the smaller clamped to 0) and its larger one's
// eigenvector angle, in (-pi/2, pi/2].
struct Eigen2 {
  double largest, smallest, angle;
};
Eigen2 eigen2(const glm::dmat2& m) {
  const double a = m[0][0], b = 0.5 * (m[1][0] + m[0][1]), d = m[1][1];
  const double mean = 0.5 * (a + d), radius = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  double angle = radius > 0 ? 0.5 * std::atan2(2 * b, a - d) : 0.0;
  if (angle <= -std::numbers::pi / 2) angle += std::numbers::pi;
  return {std::max(mean + radius, 0.0), std::max(mean - radius, 0.0), angle};
}

double clampRoughness(double r) { return std::clamp(r, static_cast<double>(Material::kMinRoughness), 1.0); }

// three.js's D_GGX_Anisotropic and V_GGX_SmithCorrelated_Anisotropic (alpha_t along t).
double anisotropicSpecular(const GltfTexel& texel, glm::dvec3 l, glm::dvec3 v, double n_dot_l, double n_dot_v) {
  const double alpha = texel.roughness * texel.roughness;
  const double s = std::clamp(texel.anisotropy, 0.0, 1.0);
  const double at = std::max(alpha + (1 - alpha) * s * s, alpha), ab = alpha;
  const glm::dvec3 h = halfVector(l, v), t = texel.anisotropy_t, b = texel.anisotropy_b;
  const double n_dot_h = std::clamp(glm::dot(texel.normal, h), 0.0, 1.0);
  const double a2 = at * ab;
  const glm::dvec3 q(ab * glm::dot(t, h), at * glm::dot(b, h), a2 * n_dot_h);
  const double q2 = glm::dot(q, q);
  const double d = q2 > 0 ? a2 * (a2 / q2) * (a2 / q2) / std::numbers::pi : 0;
  const double gv = n_dot_l * glm::length(glm::dvec3(at * glm::dot(t, v), ab * glm::dot(b, v), n_dot_v));
  const double gl = n_dot_v * glm::length(glm::dvec3(at * glm::dot(t, l), ab * glm::dot(b, l), n_dot_l));
  return d * 0.5 / std::max(gv + gl, 1e-6);
}

}  // namespace

double isotropicAlpha2(const glm::dmat2& a2, IsotropicFit fit) {
  const Eigen2 e = eigen2(a2);
  switch (fit) {
    case IsotropicFit::Mean:
      return 0.5 * (e.largest + e.smallest);
    case IsotropicFit::GeometricMean:
      return std::sqrt(e.largest * e.smallest);
    case IsotropicFit::Largest:
      return e.largest;
  }
  return 0.5 * (e.largest + e.smallest);
}

AnisotropicRoughness anisotropicRoughness(const glm::dmat2& a2) {
  const Eigen2 e = eigen2(a2);
  AnisotropicRoughness out;
  out.roughness = clampRoughness(std::pow(e.smallest, 0.25));
  const double alpha_b = out.roughness * out.roughness;
  const double alpha_t = std::clamp(std::sqrt(e.largest), alpha_b, 1.0);
  out.strength = alpha_b < 1 ? std::sqrt((alpha_t - alpha_b) / (1 - alpha_b)) : 0.0;
  out.angle = e.angle;
  return out;
}

GltfTexel gltfTexel(const Footprint& texel, const Material& material, const CoarsePoint& coarse, IsotropicFit fit,
                    GltfLobe shape) {
  GltfTexel out;
  const WidenedLobe lobe = widenedLobe(texel, material, coarse);
  out.normal = lobe.ggx.m;
  if (shape == GltfLobe::Anisotropic) {
    const AnisotropicRoughness a = anisotropicRoughness(lobe.ggx.a2);
    out.roughness = a.roughness;
    out.anisotropic = true;
    out.anisotropy = a.strength;
    out.anisotropy_t = std::cos(a.angle) * lobe.ggx.t + std::sin(a.angle) * lobe.ggx.b;
    out.anisotropy_b = glm::cross(out.normal, out.anisotropy_t);
  } else {
    out.roughness = clampRoughness(std::sqrt(std::sqrt(isotropicAlpha2(lobe.ggx.a2, fit))));
  }
  const bool covered = texel.coverage >= kMinCoverage;
  out.base_color = covered && texel.maps.has(MapKind::Color) ? texel.color : coarse.color;
  out.occlusion = covered && texel.maps.has(MapKind::Horizon) ? ambientVisibility(texel.horizon) : 1.0;
  if (hasMaterialMoments(texel)) out.metallic = texelMaterial(texel, material).metallic;
  return out;
}

double gltfLobeError(const AnisotropicGgx& lobe, const GltfTexel& texel, int rings) {
  const Frame frame = frameAbout(lobe.m, lobe.t);
  std::vector<glm::dvec3> dirs;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < 2 * rings; ++j) {
      const double z = (i + 0.5) / rings, r = std::sqrt(1 - z * z), phi = (j + 0.5) * std::numbers::pi / rings;
      dirs.push_back(frame.toWorld({r * std::cos(phi), r * std::sin(phi), z}));
    }
  Material metal;  // F = 1 and no diffuse: the lobe alone
  metal.metallic = 1;
  GltfTexel white = texel;
  white.base_color = glm::dvec3(1.0);
  white.metallic.reset();
  double diff2 = 0, ref2 = 0;
  for (const glm::dvec3& l : dirs)
    for (const glm::dvec3& v : dirs) {
      const double a = lobe.D(halfVector(l, v)) * lobe.visibility(l, v) * std::max(glm::dot(lobe.m, l), 0.0);
      const double b = shadeGltf(white, metal, l, v).x;
      diff2 += (a - b) * (a - b);
      ref2 += a * a;
    }
  return ref2 > 0 ? std::sqrt(diff2 / ref2) : 0.0;
}

glm::dvec3 shadeGltf(const GltfTexel& texel, const Material& base, glm::dvec3 l, glm::dvec3 v) {
  Material material = base;
  if (texel.metallic) material.metallic = static_cast<float>(*texel.metallic);
  if (!texel.anisotropic)
    return shadeBaseMaterial(texel.normal, l, v, texel.base_color, material, texel.roughness * texel.roughness);
  const double n_dot_l = std::min(glm::dot(texel.normal, l), 1.0);
  if (!(n_dot_l > 0)) return glm::dvec3(0.0);
  const double n_dot_v = std::clamp(glm::dot(texel.normal, v), 0.0, 1.0);
  const BrdfWeights w = brdfWeights(l, v, texel.base_color, material);
  return (w.diffuse + w.specular * anisotropicSpecular(texel, l, v, n_dot_l, n_dot_v)) * n_dot_l;
}

}  // namespace aplod
