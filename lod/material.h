// The base material every fine hit is shaded with: glTF 2.0 metallic-roughness
// (DESIGN 4.3). It comes from the command line (--base-color, --roughness, --metallic),
// from a JSON file with the same keys (--material FILE.json), or from the defaults here.
#pragma once

#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "lod/result.h"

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

// A material as the user gave it: every field optional, so that command-line flags can
// override a file, and a file can override what the mesh itself carries (an OBJ's Kd).
struct MaterialOverrides {
  std::optional<glm::vec3> base_color;
  std::optional<float> roughness;
  std::optional<float> metallic;

  void applyTo(Material& material) const;
  // Fields set here replace those of `base`.
  MaterialOverrides over(const MaterialOverrides& base) const;
};

// Reads {"base_color": [r, g, b], "roughness": r, "metallic": m}; every key optional,
// unknown keys and out-of-range values are errors naming the file and the key.
Result<MaterialOverrides> readMaterialFile(const std::string& path);
// Checks ranges; `what` names the source in the message ("--roughness", "mat.json: roughness").
Result<void> validateMaterial(const MaterialOverrides& material, const std::string& what);
std::string toJson(const Material& material);

}  // namespace aplod
