// Small glTF 2.0 files written byte by byte, for the input tests and the asset's: one
// triangle with every attribute, its buffer, and a 2 x 1 BMP texture.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

#include <glm/vec3.hpp>

namespace aplod::test {

// Little-endian bytes of a value.
template <typename T>
inline void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

// One triangle: positions, normals, UVs, RGBA8 colours (normalized) and uint16 indices.
inline std::string triangleBuffer(uint16_t last_index = 2) {
  std::string b;
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(b, v);  // 0: positions
  for (int i = 0; i < 3; ++i)
    for (float v : {0.f, 0.f, 1.f}) put(b, v);                                   // 36: normals
  for (float v : {0.f, 0.f, 1.f, 0.f, 0.f, 1.f}) put(b, v);                      // 72: UVs
  for (uint8_t v : {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255}) put(b, v);  // 96: colours
  for (uint16_t v : {uint16_t(0), uint16_t(1), last_index}) put(b, v);           // 108: indices
  b.append(2, '\0');
  return b;
}

// A 2 x 1 24-bit BMP (which TinyGLTF's stb_image decodes): left texel `a`, right `b` (sRGB).
inline std::string bmp(glm::ivec3 a, glm::ivec3 b) {
  std::string out = "BM";
  const uint32_t row = 8;  // 2 texels of 3 bytes, padded to 4
  put(out, uint32_t(54 + row));
  put(out, uint32_t(0));
  put(out, uint32_t(54));
  put(out, uint32_t(40));
  put(out, int32_t(2));
  put(out, int32_t(1));
  put(out, uint16_t(1));
  put(out, uint16_t(24));
  for (int i = 0; i < 6; ++i) put(out, uint32_t(0));
  for (glm::ivec3 c : {a, b})
    for (int k : {2, 1, 0}) put(out, uint8_t(c[k]));  // BGR
  out.append(2, '\0');
  return out;
}

// The glTF of the triangle under node 0 (translation 1, 2, 3) and its child node 1
// (scale -1, 1, 1: a mirror), with `extra` members spliced into the material's
// pbrMetallicRoughness and `top` into the root object.
inline std::string triangleGltf(const std::string& pbr_extra = "", const std::string& top = "",
                                const std::string& mode = "", int position_count = 3) {
  return R"({"asset":{"version":"2.0"},)" + top + R"(
 "scene":0,"scenes":[{"nodes":[0]}],
 "nodes":[{"translation":[1,2,3],"children":[1]},{"scale":[-1,1,1],"mesh":0}],
 "meshes":[{"name":"tri","primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2,"COLOR_0":3},)" +
         mode + R"("indices":4,"material":0}]}],
 "materials":[{"name":"m","pbrMetallicRoughness":{"baseColorFactor":[0.5,1,1,1],"metallicFactor":0.25,"roughnessFactor":0.6)" +
         pbr_extra + R"(}}],
 "buffers":[{"uri":"t.bin","byteLength":116}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":108},{"buffer":0,"byteOffset":108,"byteLength":6}],
 "accessors":[
  {"bufferView":0,"byteOffset":0,"componentType":5126,"count":)" +
         std::to_string(position_count) + R"(,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
  {"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC3"},
  {"bufferView":0,"byteOffset":72,"componentType":5126,"count":3,"type":"VEC2"},
  {"bufferView":0,"byteOffset":96,"componentType":5121,"normalized":true,"count":3,"type":"VEC4"},
  {"bufferView":1,"byteOffset":0,"componentType":5123,"count":3,"type":"SCALAR"}]})";
}

inline const std::string kTexture =
    R"(,"baseColorTexture":{"index":0,"extensions":{"KHR_texture_transform":{"offset":[0.5,0],"scale":[0.5,1]}}})";
inline const std::string kTextureTop =
    R"("textures":[{"source":0}],"images":[{"uri":"t.bmp"}],"extensionsUsed":["KHR_texture_transform","KHR_materials_clearcoat"],)";

}  // namespace aplod::test
