#include "mesh/material_file.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "util/json_number.h"

namespace aplod {

void MaterialOverrides::applyTo(Material& material) const {
  if (base_color) material.base_color = *base_color;
  if (roughness) material.roughness = *roughness;
  if (metallic) material.metallic = *metallic;
}

MaterialOverrides MaterialOverrides::over(const MaterialOverrides& base) const {
  MaterialOverrides merged = base;
  if (base_color) merged.base_color = base_color;
  if (roughness) merged.roughness = roughness;
  if (metallic) merged.metallic = metallic;
  return merged;
}

namespace {

bool inRange(float x, float lo, float hi) { return std::isfinite(x) && x >= lo && x <= hi; }

std::string join(const std::string& what, const char* key) { return what.empty() ? key : what + ": " + key; }

}  // namespace

Result<void> validateMaterial(const MaterialOverrides& material, const std::string& what) {
  if (material.base_color) {
    const glm::vec3 c = *material.base_color;
    if (!inRange(c.x, 0, 1) || !inRange(c.y, 0, 1) || !inRange(c.z, 0, 1))
      return Error{join(what, "base_color") + " must have three components in [0, 1]"};
  }
  if (material.roughness && !inRange(*material.roughness, Material::kMinRoughness, 1))
    return Error{join(what, "roughness") + " must be in [0.01, 1]"};
  if (material.metallic && !inRange(*material.metallic, 0, 1))
    return Error{join(what, "metallic") + " must be in [0, 1]"};
  return {};
}

Result<MaterialOverrides> readMaterialFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fileError(path, "cannot open material file");
  std::stringstream text;
  text << in.rdbuf();
  return parseMaterialJson(text.str(), path);
}

Result<MaterialOverrides> parseMaterialJson(const std::string& text, const std::string& path) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return fileError(path, "not valid JSON");
  if (!doc.is_object()) return fileError(path, "expected a JSON object with keys base_color, roughness, metallic");

  MaterialOverrides material;
  for (const auto& [key, value] : doc.items()) {
    if (key == "base_color") {
      if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() ||
          !value[2].is_number())
        return fileError(path, "base_color must be an array of three numbers");
      const auto r = jsonNumber<float>(value[0]), g = jsonNumber<float>(value[1]), b = jsonNumber<float>(value[2]);
      if (!r || !g || !b) return fileError(path, "base_color must have three components in [0, 1]");
      material.base_color = glm::vec3(*r, *g, *b);
    } else if (key == "roughness" || key == "metallic") {
      if (!value.is_number()) return fileError(path, key + " must be a number");
      const auto x = jsonNumber<float>(value);
      if (!x) return fileError(path, key + (key == "roughness" ? " must be in [0.01, 1]" : " must be in [0, 1]"));
      (key == "roughness" ? material.roughness : material.metallic) = *x;
    } else {
      return fileError(path, "unknown key '" + key + "' (expected base_color, roughness, metallic)");
    }
  }
  if (auto valid = validateMaterial(material, path); !valid) return valid.error();
  return material;
}

std::string toJson(const Material& material) {
  nlohmann::json doc;
  doc["base_color"] = {material.base_color.x, material.base_color.y, material.base_color.z};
  doc["roughness"] = material.roughness;
  doc["metallic"] = material.metallic;
  return doc.dump();
}

}  // namespace aplod
