#include "gltf/glb_writer.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include <glm/common.hpp>

#include "util/check.h"

namespace aplod {

namespace {

void appendU32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

}  // namespace

GlbWriter::GlbWriter(const std::string& generator) { json_["asset"] = {{"version", "2.0"}, {"generator", generator}}; }

int GlbWriter::addView(const void* data, size_t bytes, std::optional<int> target) {
  while (bin_.size() % 4) bin_.push_back('\0');
  nlohmann::json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
  if (target) view["target"] = *target;
  bin_.append(static_cast<const char*>(data), bytes);
  json_["bufferViews"].push_back(view);
  return static_cast<int>(json_["bufferViews"].size()) - 1;
}

int GlbWriter::addAccessor(int view, int component_type, size_t count, const char* type) {
  json_["accessors"].push_back(
      {{"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}});
  return static_cast<int>(json_["accessors"].size()) - 1;
}

int GlbWriter::addFloats(const float* values, size_t count, int components, const char* type) {
  CHECK_GT(count, 0u);
  const size_t bytes = count * components * sizeof(float);
  return addAccessor(addView(values, bytes, kGlArrayBuffer), kGlFloat, count, type);
}

int GlbWriter::addVec3(const std::vector<glm::vec3>& values, bool with_bounds) {
  const int accessor = addFloats(&values.data()->x, values.size(), 3, "VEC3");
  if (with_bounds) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::vec3& v : values) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
    json_["accessors"][accessor]["min"] = {lo.x, lo.y, lo.z};
    json_["accessors"][accessor]["max"] = {hi.x, hi.y, hi.z};
  }
  return accessor;
}

int GlbWriter::addVec4(const std::vector<glm::vec4>& values) {
  return addFloats(&values.data()->x, values.size(), 4, "VEC4");
}

int GlbWriter::addVec2(const std::vector<glm::vec2>& values) {
  return addFloats(&values.data()->x, values.size(), 2, "VEC2");
}

int GlbWriter::addIndices(const std::vector<uint32_t>& indices, size_t vertex_count) {
  CHECK(!indices.empty());
  if (vertex_count < 65535) {
    std::vector<uint16_t> shorts(indices.begin(), indices.end());
    return addAccessor(addView(shorts.data(), shorts.size() * 2, kGlElementArrayBuffer), kGlUnsignedShort,
                       shorts.size(), "SCALAR");
  }
  return addAccessor(addView(indices.data(), indices.size() * 4, kGlElementArrayBuffer), kGlUnsignedInt, indices.size(),
                     "SCALAR");
}

int GlbWriter::addPngTexture(const std::string& png, const std::string& name) {
  if (sampler_ < 0) {
    json_["samplers"].push_back({{"magFilter", kGlLinear},
                                 {"minFilter", kGlLinearMipmapLinear},
                                 {"wrapS", kGlClampToEdge},
                                 {"wrapT", kGlClampToEdge}});
    sampler_ = static_cast<int>(json_["samplers"].size()) - 1;
  }
  const int view = addView(png.data(), png.size(), std::nullopt);
  json_["images"].push_back({{"bufferView", view}, {"mimeType", "image/png"}, {"name", name}});
  const int image = static_cast<int>(json_["images"].size()) - 1;
  json_["textures"].push_back({{"sampler", sampler_}, {"source", image}, {"name", name}});
  return static_cast<int>(json_["textures"].size()) - 1;
}

void GlbWriter::useExtension(const std::string& name) {
  nlohmann::json& used = json_["extensionsUsed"];
  for (const auto& e : used)
    if (e == name) return;
  used.push_back(name);
}

std::string GlbWriter::serialize() const {
  nlohmann::json doc = json_;
  std::string bin = bin_;
  while (bin.size() % 4) bin.push_back('\0');
  if (!bin.empty()) doc["buffers"] = nlohmann::json::array({{{"byteLength", bin_.size()}}});
  std::string text = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  while (text.size() % 4) text.push_back(' ');
  std::string out;
  const size_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
  CHECK_LT(total, static_cast<size_t>(std::numeric_limits<uint32_t>::max()));
  out.reserve(total);
  appendU32(out, 0x46546C67);  // "glTF"
  appendU32(out, 2);
  appendU32(out, static_cast<uint32_t>(total));
  appendU32(out, static_cast<uint32_t>(text.size()));
  appendU32(out, 0x4E4F534A);  // "JSON"
  out += text;
  if (!bin.empty()) {
    appendU32(out, static_cast<uint32_t>(bin.size()));
    appendU32(out, 0x004E4942);  // "BIN\0"
    out += bin;
  }
  return out;
}

}  // namespace aplod
