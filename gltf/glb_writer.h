// A glTF 2.0 binary file (GLB) being assembled: the JSON document and one binary buffer,
// with helpers for the bufferViews and accessors a mesh and its PNG textures need.
// Container layout per the glTF 2.0 specification, section 4.4: a 12-byte header, a JSON
// chunk padded with spaces and a BIN chunk padded with zeros, each to 4 bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>

namespace aplod {

// glTF's enumerations (specification 5.1.1, 5.11, 5.26).
inline constexpr int kGlFloat = 5126, kGlUnsignedShort = 5123, kGlUnsignedInt = 5125, kGlUnsignedByte = 5121;
inline constexpr int kGlArrayBuffer = 34962, kGlElementArrayBuffer = 34963;
inline constexpr int kGlLinear = 9729, kGlLinearMipmapLinear = 9987, kGlClampToEdge = 33071;

class GlbWriter {
 public:
  explicit GlbWriter(const std::string& generator);

  nlohmann::json& document() { return json_; }
  // Appends `bytes` to the buffer, 4-byte aligned, as a new bufferView; its index.
  int addView(const void* data, size_t bytes, std::optional<int> target);
  // Accessors over a new view of their own; POSITION gets its min and max as glTF requires.
  int addVec3(const std::vector<glm::vec3>& values, bool with_bounds);
  int addVec4(const std::vector<glm::vec4>& values);
  int addVec2(const std::vector<glm::vec2>& values);
  // Triangle indices, as unsigned short where every index fits below 65535 (65535 itself
  // is the primitive restart value, which glTF forbids), else unsigned int.
  int addIndices(const std::vector<uint32_t>& indices, size_t vertex_count);
  // A PNG image stored in a bufferView, and a texture of it with the trilinear, clamped
  // sampler every texture shares; the texture's index.
  int addPngTexture(const std::string& png, const std::string& name);
  // Lists `name` in extensionsUsed (once).
  void useExtension(const std::string& name);
  // The JSON and the buffer as GLB bytes (the buffer's byteLength filled in).
  std::string serialize() const;

 private:
  int addAccessor(int view, int component_type, size_t count, const char* type);
  // `count` elements of `components` floats in a view of their own.
  int addFloats(const float* values, size_t count, int components, const char* type);
  nlohmann::json json_;
  std::string bin_;
  int sampler_ = -1;
};

}  // namespace aplod
