// The base material of every fine surface point: glTF 2.0 metallic-roughness.
#pragma once

#include <glm/vec3.hpp>

namespace aplod {

struct Material {
  // Linear RGB albedo in [0, 1], used where the mesh has neither vertex colours nor a texture.
  glm::vec3 base_color{0.8f, 0.8f, 0.8f};
  // GGX perceptual roughness in [kMinRoughness, 1]; the GGX alpha is roughness^2.
  float roughness = 0.3f;
  // Metalness in [0, 1]: 0 is a dielectric (F0 = 0.04), 1 a metal (F0 = base colour).
  float metallic = 0.0f;

  static constexpr float kMinRoughness = 0.01f;
};

}  // namespace aplod
