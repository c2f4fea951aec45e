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
  const double v_dot_h = std::max(glm::dot(v, halfVector(l, v)), 0.0);
  const double metal = std::clamp(static_cast<double>(material.metallic), 0.0, 1.0);
  const glm::dvec3 f_dielectric = schlickFresnel(glm::dvec3(0.04), v_dot_h);
  const glm::dvec3 f_metal = schlickFresnel(albedo, v_dot_h);
  BrdfWeights w;
  w.diffuse = (1 - metal) * (glm::dvec3(1.0) - f_dielectric) * albedo / std::numbers::pi;
  w.specular = (1 - metal) * f_dielectric + metal * f_metal;
  return w;
}

glm::dvec3 shadeBaseMaterial(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material) {
  return shadeBaseMaterial(n, l, v, albedo, material, materialAlpha(material));
}

glm::dvec3 shadeBaseMaterial(glm::dvec3 n, glm::dvec3 l, glm::dvec3 v, glm::dvec3 albedo, const Material& material,
                             double alpha) {
  const double n_dot_l = glm::dot(n, l);
  if (!(n_dot_l > 0)) return glm::dvec3(0.0);
  const double n_dot_v = std::clamp(glm::dot(n, v), 0.0, 1.0);
  const glm::dvec3 h = halfVector(l, v);
  const BrdfWeights w = brdfWeights(l, v, albedo, material);
  const double specular = ggxD(glm::dot(n, h), alpha) * ggxVisibility(std::min(n_dot_l, 1.0), n_dot_v, alpha);
  return (w.diffuse + w.specular * specular) * std::min(n_dot_l, 1.0);
}

}  // namespace aplod
