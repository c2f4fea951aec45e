// Where the base material (prefilter/material.h) comes from: the command line
// (--base-color, --roughness, --metallic), a JSON file with the same keys (--material
// FILE.json), what the mesh file says (an OBJ's Kd), or the defaults.
#pragma once

#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "prefilter/material.h"
#include "util/result.h"

namespace aplod {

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
// The same from the file's text (`path` names it in errors).
Result<MaterialOverrides> parseMaterialJson(const std::string& text, const std::string& path);
// Checks ranges; `what` names the source in the message ("--roughness", "mat.json: roughness").
Result<void> validateMaterial(const MaterialOverrides& material, const std::string& what);
std::string toJson(const Material& material);

}  // namespace aplod
