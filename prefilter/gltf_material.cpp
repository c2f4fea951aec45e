#include "prefilter/gltf_material.h"

#include <algorithm>
#include <cmath>

#include "prefilter/brdf.h"
#include "prefilter/horizon.h"

namespace aplod {

double isotropicAlpha2(const glm::dmat2& a2, IsotropicFit fit) {
  const double a = a2[0][0], b = 0.5 * (a2[1][0] + a2[0][1]), d = a2[1][1];
  const double mean = 0.5 * (a + d), radius = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  const double largest = mean + radius, smallest = std::max(mean - radius, 0.0);
  switch (fit) {
    case IsotropicFit::Mean:
      return std::max(mean, 0.0);
    case IsotropicFit::GeometricMean:
      return std::sqrt(std::max(largest, 0.0) * smallest);
    case IsotropicFit::Largest:
      return std::max(largest, 0.0);
  }
  return std::max(mean, 0.0);
}

GltfTexel gltfTexel(const Footprint& texel, const Material& material, const CoarsePoint& coarse, IsotropicFit fit) {
  GltfTexel out;
  const WidenedLobe lobe = widenedLobe(texel, material, coarse);
  out.normal = lobe.ggx.m;
  const double alpha = std::sqrt(isotropicAlpha2(lobe.ggx.a2, fit));
  out.roughness = std::clamp(std::sqrt(alpha), static_cast<double>(Material::kMinRoughness), 1.0);
  const bool covered = texel.coverage >= kMinCoverage;
  out.base_color = covered && texel.maps.has(MapKind::Color) ? texel.color : coarse.color;
  out.occlusion = covered && texel.maps.has(MapKind::Horizon) ? ambientVisibility(texel.horizon) : 1.0;
  return out;
}

glm::dvec3 shadeGltf(const GltfTexel& texel, const Material& material, glm::dvec3 l, glm::dvec3 v) {
  return shadeBaseMaterial(texel.normal, l, v, texel.base_color, material, texel.roughness * texel.roughness);
}

}  // namespace aplod
