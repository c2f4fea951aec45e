#include "prefilter/brdf.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "prefilter/ggx.h"

namespace aplod {

glm::dvec3 halfVector(glm::dvec3 l, glm::dvec3 v) {
  const glm::dvec3 sum = l + v;
  const double len = glm::length(sum);
  return len > 1e-12 ? sum / len : glm::dvec3(0.0);
}

double materialAlpha(const Material& material) {
  const double r =
      std::clamp(static_cast<double>(material.roughness), static_cast<double>(Material::kMinRoughness), 1.0);
  return r * r;
}

BrdfWeights brdfWeights(glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material) {
  const double metal = std::clamp(static_cast<double>(material.metallic), 0.0, 1.0);
  return mixedBrdfWeights(l, v, albedo, metal, metal * albedo);
}

BrdfWeights mixedBrdfWeights(glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, double metallic,
                             glm::dvec3 metallic_albedo) {
  const double v_dot_h = std::max(glm::dot(v, halfVector(l, v)), 0.0);
  const glm::dvec3 f_dielectric = schlickFresnel(glm::dvec3(0.04), v_dot_h);
  const glm::dvec3 s = schlickFresnel(glm::dvec3(0.0), v_dot_h);  // (1 - v.h)^5
  BrdfWeights w;
  w.diffuse = (glm::dvec3(1.0) - f_dielectric) * glm::max(albedo - metallic_albedo, 0.0) / std::numbers::pi;
  // metallic F_m = m s + m k (1 - s), summed over the footprint.
  w.specular = (1 - metallic) * f_dielectric + metallic * s + metallic_albedo * (glm::dvec3(1.0) - s);
  w.transmitted = 1 - f_dielectric.x;
  return w;
}

glm::dvec3 whiteDiffuseWeight(const BrdfWeights& w, const Material& material) {
  const double metal = std::clamp(static_cast<double>(material.metallic), 0.0, 1.0);
  // mixedBrdfWeights' diffuse with albedo 1 and metallic albedo metal (brdfWeights'): the
  // same in every channel, metal <= 1.
  return glm::dvec3(w.transmitted * (1 - metal) / std::numbers::pi);
}

glm::dvec3 shadeWeights(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, const BrdfWeights& w, double alpha) {
  const double n_dot_l = glm::dot(n, l);
  if (!(n_dot_l > 0)) return glm::dvec3(0.0);
  const double n_dot_v = std::clamp(glm::dot(n, v), 0.0, 1.0);
  const glm::dvec3 h = halfVector(l, v);
  const double specular = ggxD(glm::dot(n, h), alpha) * ggxVisibility(std::min(n_dot_l, 1.0), n_dot_v, alpha);
  return (w.diffuse + w.specular * specular) * std::min(n_dot_l, 1.0);
}

glm::dvec3 shadeBaseMaterial(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material) {
  return shadeBaseMaterial(n, l, v, albedo, material, materialAlpha(material));
}

glm::dvec3 shadeBaseMaterial(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material,
                             double alpha) {
  if (!(glm::dot(n, l) > 0)) return glm::dvec3(0.0);
  return shadeWeights(n, l, v, brdfWeights(l, v, albedo, material), alpha);
}

}  // namespace aplod
