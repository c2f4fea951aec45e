// Reading a GLB back in the tests, independently of gltf/glb_writer: the container
// (glTF 2.0 specification 4.4), accessors of floats and indices, embedded images, and the
// checks of MSFT_lod that Khronos' validator does not make; and a KTX2 file's header and
// levels (KTX 2.0 specification, section 3), independently of gltf/ktx2_writer.
#pragma once

#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace aplod::test {

struct Glb {
  nlohmann::json json;
  std::string bin;
  std::string error;  // empty when the container parsed
};

inline uint32_t readU32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

inline Glb parseGlb(const std::string& bytes) {
  Glb g;
  if (bytes.size() < 20 || readU32(bytes, 0) != 0x46546C67 || readU32(bytes, 4) != 2) return {{}, {}, "no GLB header"};
  if (readU32(bytes, 8) != bytes.size()) return {{}, {}, "header length is not the file's"};
  const uint32_t json_length = readU32(bytes, 12);
  if (readU32(bytes, 16) != 0x4E4F534A || json_length % 4 || 20 + json_length > bytes.size())
    return {{}, {}, "bad JSON chunk"};
  g.json = nlohmann::json::parse(bytes.substr(20, json_length));
  const size_t at = 20 + json_length;
  if (at < bytes.size()) {
    const uint32_t bin_length = readU32(bytes, at);
    if (readU32(bytes, at + 4) != 0x004E4942 || bin_length % 4 || at + 8 + bin_length != bytes.size())
      return {{}, {}, "bad BIN chunk"};
    g.bin = bytes.substr(at + 8, bin_length);
  }
  return g;
}

// The accessor's components as floats (FLOAT) or indices (UNSIGNED_SHORT / INT), tightly packed.
inline std::vector<double> accessorValues(const Glb& g, int accessor) {
  const nlohmann::json& a = g.json["accessors"][accessor];
  const nlohmann::json& view = g.json["bufferViews"][a["bufferView"].get<int>()];
  const size_t offset = view.value("byteOffset", 0) + a.value("byteOffset", 0);
  const std::string type = a["type"];
  const size_t components = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : 4;
  const size_t count = a["count"].get<size_t>() * components;
  const int ct = a["componentType"];
  std::vector<double> out(count);
  for (size_t i = 0; i < count; ++i) {
    if (ct == 5126) {
      float f;
      std::memcpy(&f, g.bin.data() + offset + 4 * i, 4);
      out[i] = f;
    } else if (ct == 5123) {
      uint16_t u;
      std::memcpy(&u, g.bin.data() + offset + 2 * i, 2);
      out[i] = u;
    } else {
      uint32_t u;
      std::memcpy(&u, g.bin.data() + offset + 4 * i, 4);
      out[i] = u;
    }
  }
  return out;
}

inline std::string imageBytes(const Glb& g, int texture) {
  const int image = g.json["textures"][texture]["source"];
  const nlohmann::json& view = g.json["bufferViews"][g.json["images"][image]["bufferView"].get<int>()];
  return g.bin.substr(view.value("byteOffset", 0), view["byteLength"].get<size_t>());
}

// MSFT_lod as aplod writes it, which Khronos' validator passes over: the ids in range, not
// repeated and not the node itself, those nodes outside the scene, one coverage value per
// level (ids + 1), never increasing, the last 0. (Two levels share a value where both are
// exact, switch size 1e9: the finer one is then never drawn, as aplod would not draw it.)
inline void expectValidMsftLod(const Glb& g, size_t levels) {
  const nlohmann::json& nodes = g.json["nodes"];
  const nlohmann::json& scene = g.json["scenes"][g.json.value("scene", 0)]["nodes"];
  ASSERT_EQ(scene.size(), 1u);
  const int root = scene[0];
  const nlohmann::json& lod = nodes[root]["extensions"]["MSFT_lod"];
  const std::vector<int> ids = lod["ids"];
  ASSERT_EQ(ids.size() + 1, levels);
  std::set<int> seen;
  for (const int id : ids) {
    EXPECT_GE(id, 0);
    EXPECT_LT(id, static_cast<int>(nodes.size()));
    EXPECT_NE(id, root);
    EXPECT_TRUE(seen.insert(id).second) << "id " << id << " repeated";
    for (const int s : scene) EXPECT_NE(s, id) << "LOD node " << id << " is in the scene";
  }
  const std::vector<double> coverage = nodes[root]["extras"]["MSFT_screencoverage"];
  ASSERT_EQ(coverage.size(), levels);
  for (size_t i = 1; i < coverage.size(); ++i) EXPECT_LE(coverage[i], coverage[i - 1]) << "coverage " << i;
  EXPECT_EQ(coverage.back(), 0.0);
  const std::vector<std::string> used = g.json["extensionsUsed"];
  EXPECT_NE(std::find(used.begin(), used.end(), "MSFT_lod"), used.end());
}

struct Ktx2 {
  uint32_t vk_format = 0, width = 0, height = 0, levels = 0, supercompression = 0, transfer = 0;
  std::vector<std::string> level_data;  // level 0 first
  std::string error;                    // empty when it parsed
};

inline uint64_t readU64(const std::string& s, size_t at) { return readU32(s, at) | uint64_t(readU32(s, at + 4)) << 32; }

inline Ktx2 ktx2Error(std::string message) {
  Ktx2 k;
  k.error = std::move(message);
  return k;
}

inline Ktx2 parseKtx2(const std::string& bytes) {
  Ktx2 k;
  static const char kId[12] = {'\xAB', 'K', 'T', 'X', ' ', '2', '0', '\xBB', '\r', '\n', '\x1A', '\n'};
  if (bytes.size() < 80 || bytes.compare(0, 12, std::string(kId, 12)) != 0) return ktx2Error("no KTX2 identifier");
  k.vk_format = readU32(bytes, 12), k.width = readU32(bytes, 20), k.height = readU32(bytes, 24);
  k.levels = readU32(bytes, 40), k.supercompression = readU32(bytes, 44);
  const uint32_t dfd = readU32(bytes, 48);
  if (dfd + 16 > bytes.size()) return ktx2Error("the data format descriptor is outside the file");
  k.transfer = static_cast<unsigned char>(bytes[dfd + 4 + 10]);  // after the total size and 8 block bytes
  size_t previous_end = bytes.size();                            // levels are stored smallest first
  for (uint32_t l = 0; l < k.levels; ++l) {
    const uint64_t offset = readU64(bytes, 80 + 24 * l), length = readU64(bytes, 88 + 24 * l);
    if (offset % 4 || offset + length > bytes.size()) return ktx2Error("level " + std::to_string(l) + " out of place");
    if (l > 0 && offset + length > previous_end) return ktx2Error("levels not stored smallest first");
    previous_end = offset;
    k.level_data.push_back(bytes.substr(offset, length));
  }
  return k;
}

}  // namespace aplod::test
