// glTF 2.0 input (.gltf with its buffers and images, .glb), read with TinyGLTF: every
// triangle primitive of the default scene under its nodes' transforms, in glTF's +Y-up
// frame (loadMesh turns it to aplod's +Z up, the inverse of the export's turn, so that an
// export reads back in place).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include <tiny_gltf.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "mesh/io/readers.h"
#include "mesh/mesh.h"
#include "mesh/texture.h"
#include "prefilter/color.h"
#include "util/format.h"
#include "util/image_io.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

// Extensions read (or harmless to ignore: MSFT_lod's coarser levels are not the full mesh),
// and those whose data cannot be read without them.
const std::set<std::string> kReadExtensions = {"KHR_texture_transform", "KHR_mesh_quantization", "MSFT_lod"};
const std::map<std::string, std::string> kRefusedExtensions = {
    {"KHR_draco_mesh_compression", "Draco-compressed meshes"},
    {"EXT_meshopt_compression", "meshoptimizer-compressed buffers"}};

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

int componentBytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

class GltfReader {
 public:
  GltfReader(const std::string& path, const tinygltf::Model& model) : path_(path), model_(model) {}

  Result<RawMesh> read() {
    for (const std::string& e : model_.extensionsUsed) {
      if (auto refused = kRefusedExtensions.find(e); refused != kRefusedExtensions.end())
        return fileError(path_, refused->second + " (" + e + ") are not supported: decompress the file first");
      if (!kReadExtensions.count(e)) mesh_.warnings.push_back("extension '" + e + "' is not supported; ignored");
      if (e == "MSFT_lod") mesh_.warnings.push_back("MSFT_lod: only the finest level of each node is read");
    }
    // The default scene, else the first; without scenes, every node no other node names.
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      const int scene = model_.defaultScene >= 0 && model_.defaultScene < static_cast<int>(model_.scenes.size())
                            ? model_.defaultScene
                            : 0;
      roots = model_.scenes[static_cast<size_t>(scene)].nodes;
    } else {
      std::set<int> children;
      for (const tinygltf::Node& n : model_.nodes) children.insert(n.children.begin(), n.children.end());
      for (int i = 0; i < static_cast<int>(model_.nodes.size()); ++i)
        if (!children.count(i)) roots.push_back(i);
    }
    std::vector<char> on_path(model_.nodes.size(), 0);
    for (int root : roots)
      if (auto ok = visit(root, glm::dmat4(1.0), on_path, 0); !ok) return ok.error();
    if (auto ok = finish(); !ok) return ok.error();
    return std::move(mesh_);
  }

 private:
  Result<void> visit(int index, const glm::dmat4& parent, std::vector<char>& on_path, int depth) {
    if (index < 0 || index >= static_cast<int>(model_.nodes.size()))
      return fileError(path_, "node " + std::to_string(index) + " does not exist");
    if (on_path[static_cast<size_t>(index)] || depth > 1000)
      return fileError(path_, "node " + std::to_string(index) + " is its own ancestor (the node graph has a cycle)");
    const tinygltf::Node& node = model_.nodes[static_cast<size_t>(index)];
    glm::dmat4 local(1.0);
    if (node.matrix.size() == 16) {
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) local[c][r] = node.matrix[static_cast<size_t>(4 * c + r)];
    } else {
      glm::dmat4 t(1.0), r(1.0), s(1.0);
      if (node.translation.size() == 3)
        t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
      if (node.rotation.size() == 4)
        r = glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
      if (node.scale.size() == 3)
        s = glm::scale(glm::dmat4(1.0), glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
      local = t * r * s;
    }
    const glm::dmat4 world = parent * local;
    if (node.skin >= 0) skinned_ = true;
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model_.meshes.size()))
        return fileError(path_, "node " + std::to_string(index) + " names mesh " + std::to_string(node.mesh) +
                                    ", which does not exist");
      const tinygltf::Mesh& m = model_.meshes[static_cast<size_t>(node.mesh)];
      for (size_t p = 0; p < m.primitives.size(); ++p)
        if (auto ok = addPrimitive(m, p, world); !ok) return ok.error();
    }
    on_path[static_cast<size_t>(index)] = 1;
    for (int child : node.children)
      if (auto ok = visit(child, world, on_path, depth + 1); !ok) return ok.error();
    on_path[static_cast<size_t>(index)] = 0;
    return {};
  }

  // Accessor `index` as `width`-component doubles (normalized integers to [0, 1] or
  // [-1, 1]), every element checked against its buffer.
  Result<std::vector<double>> readAccessor(int index, int width, const std::string& what) {
    if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
      return fileError(path_, what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[static_cast<size_t>(index)];
    if (a.sparse.isSparse) return fileError(path_, what + ": sparse accessors are not supported");
    const int components = componentCount(a.type), bytes = componentBytes(a.componentType);
    if (components != width || bytes == 0)
      return fileError(path_, what + ": accessor " + std::to_string(index) + " has the wrong type");
    std::vector<double> out(a.count * static_cast<size_t>(width), 0.0);
    if (a.bufferView < 0) return out;  // all zeros, as the specification says
    if (a.bufferView >= static_cast<int>(model_.bufferViews.size()))
      return fileError(path_, what + ": buffer view " + std::to_string(a.bufferView) + " does not exist");
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(a.bufferView)];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
      return fileError(path_, what + ": buffer " + std::to_string(view.buffer) + " does not exist");
    const std::vector<unsigned char>& data = model_.buffers[static_cast<size_t>(view.buffer)].data;
    const size_t element = static_cast<size_t>(components * bytes);
    const size_t stride = view.byteStride > 0 ? view.byteStride : element;
    const size_t start = view.byteOffset + a.byteOffset;
    if (a.count > 0 && (start + stride * (a.count - 1) + element > view.byteOffset + view.byteLength ||
                        view.byteOffset + view.byteLength > data.size()))
      return fileError(path_, what + ": accessor " + std::to_string(index) + " reaches past its buffer");
    for (size_t i = 0; i < a.count; ++i)
      for (int c = 0; c < components; ++c) {
        const unsigned char* p = data.data() + start + i * stride + static_cast<size_t>(c * bytes);
        double v = 0;
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, p, 4);
            v = f;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t u;
            std::memcpy(&u, p, 4);
            v = u;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t u;
            std::memcpy(&u, p, 2);
            v = a.normalized ? u / 65535.0 : u;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t s;
            std::memcpy(&s, p, 2);
            v = a.normalized ? std::max(s / 32767.0, -1.0) : s;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            v = a.normalized ? *p / 255.0 : *p;
            break;
          case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const int8_t s = static_cast<int8_t>(*p);
            v = a.normalized ? std::max(s / 127.0, -1.0) : s;
            break;
          }
        }
        out[i * static_cast<size_t>(width) + static_cast<size_t>(c)] = v;
      }
    return out;
  }

  // The UV set a primitive's base colour reads, with KHR_texture_transform applied.
  struct UvChoice {
    int set = 0;
    glm::dmat3 transform{1.0};
  };
  UvChoice baseColorUvs(int material) const {
    if (material < 0 || material >= static_cast<int>(model_.materials.size())) return {};
    const tinygltf::TextureInfo& info =
        model_.materials[static_cast<size_t>(material)].pbrMetallicRoughness.baseColorTexture;
    return uvChoice(info.texCoord, info.extensions);
  }
  // The UV set and transform of a texture reference.
  static UvChoice uvChoice(int tex_coord, const tinygltf::ExtensionMap& extensions) {
    UvChoice c;
    c.set = tex_coord;
    auto it = extensions.find("KHR_texture_transform");
    if (it == extensions.end()) return c;
    const tinygltf::Value& t = it->second;
    auto number = [&](const tinygltf::Value& v, double fallback) {
      return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
    };
    auto pair = [&](const char* key, glm::dvec2 fallback) {
      if (!t.Has(key)) return fallback;
      const tinygltf::Value& v = t.Get(key);
      if (!v.IsArray() || v.ArrayLen() != 2) return fallback;
      return glm::dvec2(number(v.Get(0), fallback.x), number(v.Get(1), fallback.y));
    };
    const glm::dvec2 offset = pair("offset", {0, 0}), scale = pair("scale", {1, 1});
    const double rotation = t.Has("rotation") ? number(t.Get("rotation"), 0.0) : 0.0;
    if (t.Has("texCoord")) c.set = static_cast<int>(number(t.Get("texCoord"), c.set));
    // The extension's matrix, column-major: translation * rotation * scale.
    const double cs = std::cos(rotation), sn = std::sin(rotation);
    const glm::dmat3 translate(1, 0, 0, 0, 1, 0, offset.x, offset.y, 1);
    const glm::dmat3 rotate(cs, -sn, 0, sn, cs, 0, 0, 0, 1);
    const glm::dmat3 scaling(scale.x, 0, 0, 0, scale.y, 0, 0, 0, 1);
    c.transform = translate * rotate * scaling;
    return c;
  }

  Result<void> addPrimitive(const tinygltf::Mesh& m, size_t p, const glm::dmat4& world) {
    const tinygltf::Primitive& prim = m.primitives[p];
    const std::string what = "mesh '" + (m.name.empty() ? std::to_string(&m - model_.meshes.data()) : m.name) +
                             "' primitive " + std::to_string(p);
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN && prim.mode != -1) {
      ++skipped_primitives_;
      return {};
    }
    if (!prim.targets.empty()) morphed_ = true;
    auto attribute = [&](const char* name) {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    if (attribute("POSITION") < 0) return fileError(path_, what + " has no POSITION");
    auto positions = readAccessor(attribute("POSITION"), 3, what + " POSITION");
    if (!positions) return positions.error();
    const size_t count = positions.value().size() / 3;
    const size_t base = mesh_.positions.size();
    if (base + count > kMaxElements) return fileError(path_, "too many vertices");
    const glm::dmat3 normal_matrix = glm::inverseTranspose(glm::dmat3(world));
    for (size_t i = 0; i < count; ++i) {
      const double* v = &positions.value()[3 * i];
      const glm::dvec3 w = glm::dvec3(world * glm::dvec4(v[0], v[1], v[2], 1.0));
      mesh_.positions.push_back(glm::vec3(w));  // as the file has them: loadMesh turns +Y up
    }
    // Every attribute of a primitive has POSITION's count (glTF 2.0, 3.7.2.1); a shorter
    // one would be read past its end.
    auto sameCount = [&](const std::vector<double>& values, int width, const char* name) -> Result<void> {
      if (values.size() == count * static_cast<size_t>(width)) return {};
      return fileError(path_, what + " " + name + " has " + std::to_string(values.size() / std::max(1, width)) +
                                  " elements, POSITION " + std::to_string(count));
    };
    // Vertex attributes every primitive must have for the mesh to keep them.
    Prim info;
    info.first_vertex = base, info.material = prim.material;
    if (attribute("NORMAL") >= 0) {
      auto normals = readAccessor(attribute("NORMAL"), 3, what + " NORMAL");
      if (!normals) return normals.error();
      if (auto ok = sameCount(normals.value(), 3, "NORMAL"); !ok) return ok.error();
      for (size_t i = 0; i < count; ++i) {
        const double* n = &normals.value()[3 * i];
        const glm::dvec3 w = normal_matrix * glm::dvec3(n[0], n[1], n[2]);
        const double len = glm::length(w);
        info.normals.push_back(glm::vec3(len > 0 ? w / len : w));
      }
    }
    if (attribute("COLOR_0") >= 0) {
      const int index = attribute("COLOR_0");
      const int width = index < static_cast<int>(model_.accessors.size()) &&
                                model_.accessors[static_cast<size_t>(index)].type == TINYGLTF_TYPE_VEC4
                            ? 4
                            : 3;
      auto colors = readAccessor(index, width, what + " COLOR_0");
      if (!colors) return colors.error();
      if (auto ok = sameCount(colors.value(), width, "COLOR_0"); !ok) return ok.error();
      for (size_t i = 0; i < count; ++i) {  // glTF's vertex colours are linear
        const double* c = &colors.value()[static_cast<size_t>(width) * i];
        info.colors.push_back(glm::clamp(glm::vec3(c[0], c[1], c[2]), 0.0f, 1.0f));
      }
    }
    const UvChoice uvs = baseColorUvs(prim.material);
    const std::string set = "TEXCOORD_" + std::to_string(uvs.set);
    if (attribute(set.c_str()) >= 0) {
      auto read = readAccessor(attribute(set.c_str()), 2, what + " " + set);
      if (!read) return read.error();
      if (auto ok = sameCount(read.value(), 2, set.c_str()); !ok) return ok.error();
      for (size_t i = 0; i < count; ++i) {
        const glm::dvec3 t = uvs.transform * glm::dvec3(read.value()[2 * i], read.value()[2 * i + 1], 1.0);
        info.uvs.emplace_back(static_cast<float>(t.x), static_cast<float>(1.0 - t.y));  // glTF's v runs down
      }
    }
    // The triangles: the indices, or the vertices in order.
    std::vector<uint32_t> order;
    if (prim.indices >= 0) {
      auto indices = readAccessor(prim.indices, 1, what + " indices");
      if (!indices) return indices.error();
      for (double i : indices.value()) {
        if (!(i >= 0 && i < static_cast<double>(count)))
          return fileError(path_, what + ": index " + numberText(i) + " is out of range (" + std::to_string(count) +
                                      " vertices)");  // (as a double: a float index may be beyond any integer)
        order.push_back(static_cast<uint32_t>(i));
      }
    } else {
      for (size_t i = 0; i < count; ++i) order.push_back(static_cast<uint32_t>(i));
    }
    const bool mirrored = glm::determinant(glm::dmat3(world)) < 0;
    auto triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (mirrored) std::swap(b, c);
      info.triangles.push_back({a, b, c});
    };
    if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 2; i < order.size(); ++i)
        i % 2 ? triangle(order[i - 1], order[i - 2], order[i]) : triangle(order[i - 2], order[i - 1], order[i]);
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t i = 2; i < order.size(); ++i) triangle(order[0], order[i - 1], order[i]);
    } else {
      if (order.size() % 3 != 0)
        return fileError(path_, what + ": " + std::to_string(order.size()) + " indices, not a multiple of 3");
      for (size_t i = 0; i + 2 < order.size(); i += 3) triangle(order[i], order[i + 1], order[i + 2]);
    }
    prims_.push_back(std::move(info));
    return {};
  }

  // The polygons and the attributes every primitive has; each primitive's material, with
  // its base colour factor and texture.
  Result<void> finish() {
    bool normals = true, colors = true, uvs = true;
    for (const Prim& p : prims_) {
      normals = normals && !p.normals.empty();
      colors = colors && !p.colors.empty();
      uvs = uvs && !p.uvs.empty();
    }
    auto partial = [&](bool all, const char* name, auto member) {
      if (all) return;
      size_t with = 0;
      for (const Prim& p : prims_) with += !(p.*member).empty();
      if (with > 0)
        mesh_.warnings.push_back(std::string(name) + " on " + std::to_string(with) + " of " +
                                 std::to_string(prims_.size()) +
                                 " primitives ignored (every primitive must have them)");
    };
    partial(normals, "NORMAL", &Prim::normals);
    partial(colors, "COLOR_0", &Prim::colors);
    partial(uvs, "texture coordinates", &Prim::uvs);
    if (prims_.empty())
      return fileError(path_, skipped_primitives_ > 0 ? "only point or line primitives (" +
                                                            std::to_string(skipped_primitives_) + "), no triangles"
                                                      : "the scene holds no triangle mesh");
    std::map<int, uint32_t> material_ids;  // glTF material (-1: none) -> RawMesh material
    for (const Prim& p : prims_) {
      auto [it, added] = material_ids.try_emplace(p.material, static_cast<uint32_t>(mesh_.materials.size()));
      if (added) {
        auto material = readMaterial(p.material);
        if (!material) return material.error();
        mesh_.materials.push_back(std::move(material).value());
      }
      if (normals) mesh_.normals.insert(mesh_.normals.end(), p.normals.begin(), p.normals.end());
      if (colors) mesh_.colors.insert(mesh_.colors.end(), p.colors.begin(), p.colors.end());
      for (const glm::uvec3& t : p.triangles) {
        const uint32_t corners[3] = {static_cast<uint32_t>(p.first_vertex + t.x),
                                     static_cast<uint32_t>(p.first_vertex + t.y),
                                     static_cast<uint32_t>(p.first_vertex + t.z)};
        mesh_.addPolygon(corners, 3);
        mesh_.face_materials.push_back(it->second);
        if (uvs)
          for (uint32_t k : {t.x, t.y, t.z}) mesh_.corner_uvs.push_back(p.uvs[k]);
      }
    }
    if (mesh_.materials.size() == 1) mesh_.face_materials.clear();
    if (skipped_primitives_ > 0)
      mesh_.warnings.push_back(std::to_string(skipped_primitives_) + " point or line primitive(s) ignored");
    if (skinned_ || morphed_) mesh_.warnings.push_back("skins and morph targets are ignored: the mesh is read at rest");
    return {};
  }

  // glTF material `index` (-1: the default material, which has no fields).
  Result<RawMaterial> readMaterial(int index) {
    RawMaterial raw;
    if (index < 0 || index >= static_cast<int>(model_.materials.size())) return raw;
    const tinygltf::Material& material = model_.materials[static_cast<size_t>(index)];
    raw.name = material.name.empty() ? "material " + std::to_string(index) : material.name;
    const std::string name = material.name.empty() ? raw.name : "'" + material.name + "'";
    const tinygltf::PbrMetallicRoughness& pbr = material.pbrMetallicRoughness;
    glm::vec3 factor(1.0f);
    if (pbr.baseColorFactor.size() >= 3)
      factor =
          glm::clamp(glm::vec3(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]), 0.0f, 1.0f);
    raw.diffuse = factor;
    raw.roughness = static_cast<float>(std::clamp(pbr.roughnessFactor, 0.0, 1.0));
    raw.metallic = static_cast<float>(std::clamp(pbr.metallicFactor, 0.0, 1.0));
    if (pbr.metallicRoughnessTexture.index >= 0) {
      const tinygltf::TextureInfo& info = pbr.metallicRoughnessTexture;
      if (readsBaseColorUvs(info.texCoord, info.extensions, index, name + ": the metallic-roughness texture")) {
        auto decoded = decodeImage(info.index, name + ": the metallic-roughness texture");  // linear, as glTF says
        if (!decoded) return decoded.error();
        raw.metallic_roughness = std::move(decoded).value();
      }
    }
    if (material.alphaMode == "BLEND" || material.alphaMode == "MASK")
      mesh_.warnings.push_back(name + ": alphaMode " + material.alphaMode + " ignored: transparency is not supported");
    if (material.normalTexture.index >= 0) {
      const tinygltf::NormalTextureInfo& info = material.normalTexture;
      if (readsBaseColorUvs(info.texCoord, info.extensions, index, name + ": the normal texture")) {
        const int source = info.index >= 0 && info.index < static_cast<int>(model_.textures.size())
                               ? model_.textures[static_cast<size_t>(info.index)].source
                               : -1;
        std::shared_ptr<Texture>& normals = normal_textures_[source];  // materials may share an image
        if (!normals) {
          auto decoded = decodeImage(info.index, name + ": the normal texture");
          if (!decoded) return decoded.error();
          if (auto ok = decodeNormalTexels(decoded.value()->texels, false, decoded.value()->path); !ok)
            return ok.error();
          normals = std::move(decoded).value();
        }
        raw.normal_texture = normals;
        raw.normal_scale = static_cast<float>(info.scale);
        if (!(raw.normal_scale > 0 && raw.normal_scale <= 100))
          return fileError(path_, name + ": normalTexture.scale must be in (0, 100]");
      }
    }
    const int texture = pbr.baseColorTexture.index;
    if (texture < 0) return raw;
    auto decoded = decodeImage(texture, name + ": the base colour texture");
    if (!decoded) return decoded.error();
    for (glm::vec3& c : decoded.value()->texels) c = srgbToLinear(c) * factor;  // sRGB-encoded, tinted by the factor
    raw.texture = std::move(decoded).value();
    return raw;
  }

  // Whether a texture of material `material` reads the UV set (and transform) the base
  // colour does, the one aplod reads; else a warning names it (`what`) as ignored.
  bool readsBaseColorUvs(int tex_coord, const tinygltf::ExtensionMap& extensions, int material,
                         const std::string& what) {
    const UvChoice mine = uvChoice(tex_coord, extensions), base = baseColorUvs(material);
    if (mine.set == base.set && mine.transform == base.transform) return true;
    mesh_.warnings.push_back(what +
                             " ignored: it reads other texture coordinates (set or KHR_texture_transform) "
                             "than the base colour, and aplod reads one set");
    return false;
  }

  // Texture `texture`'s image as channel values in [0, 1] (grey spread to RGB, alpha
  // dropped); `what` names it in errors.
  Result<std::shared_ptr<Texture>> decodeImage(int texture, const std::string& what) {
    if (texture >= static_cast<int>(model_.textures.size()))
      return fileError(path_, what + " is texture " + std::to_string(texture) + ", which does not exist");
    const int source = model_.textures[static_cast<size_t>(texture)].source;
    if (source < 0 || source >= static_cast<int>(model_.images.size())) return fileError(path_, what + " has no image");
    const tinygltf::Image& image = model_.images[static_cast<size_t>(source)];
    const std::string image_name = image.uri.empty() ? "image " + std::to_string(source) : image.uri;
    if (image.width <= 0 || image.height <= 0 || image.component < 1 || image.image.empty())
      return fileError(path_, image_name + ": the image could not be decoded");
    if (image.width > kMaxTextureSize || image.height > kMaxTextureSize)
      return fileError(path_, image_name + ": texture is " + std::to_string(image.width) + "x" +
                                  std::to_string(image.height) + ", larger than the supported " +
                                  std::to_string(kMaxTextureSize) + " on a side");
    const int bytes = image.bits == 16 ? 2 : 1;
    if (image.image.size() < static_cast<size_t>(image.width) * image.height * image.component * bytes)
      return fileError(path_, image_name + ": the decoded image is short");
    auto decoded = std::make_shared<Texture>();
    decoded->path = image.uri.empty() ? path_ + "#" + image_name : (fs::path(path_).parent_path() / image.uri).string();
    decoded->file_holds_texels = false;  // decoded here, tinted, or inside the glTF
    decoded->width = image.width, decoded->height = image.height;
    decoded->texels.resize(static_cast<size_t>(image.width) * image.height);
    for (size_t i = 0; i < decoded->texels.size(); ++i) {
      glm::vec3 c;
      for (int k = 0; k < 3; ++k) {
        const size_t at = (i * image.component + static_cast<size_t>(std::min(k, image.component - 1))) * bytes;
        c[k] = bytes == 2 ? (image.image[at] | (image.image[at + 1] << 8)) / 65535.0f : image.image[at] / 255.0f;
      }
      decoded->texels[i] = c;
    }
    return decoded;
  }

  struct Prim {
    size_t first_vertex = 0;
    int material = -1;
    std::vector<glm::vec3> normals, colors;
    std::vector<glm::vec2> uvs;
    std::vector<glm::uvec3> triangles;
  };

  const std::string& path_;
  const tinygltf::Model& model_;
  RawMesh mesh_;
  std::vector<Prim> prims_;
  std::map<int, std::shared_ptr<Texture>> normal_textures_;  // by image
  size_t skipped_primitives_ = 0;
  bool skinned_ = false, morphed_ = false;
};

}  // namespace

// glTF's images decoded by OpenImageIO behind a check of each image's header: its size
// within kMaxTextureSize and, with a budget, its decoded bytes within what the budget leaves.
struct ImageGuard {
  std::string path;
  const tinygltf::Model* model = nullptr;  // as TinyGLTF fills it: its buffers and views come first
  TextureBudget* budget = nullptr;
  std::string refused;  // the first refusal, for the error
};

bool guardedLoadImage(tinygltf::Image* image, const int index, std::string* err, std::string* warn, int req_width,
                      int req_height, const unsigned char* bytes, int size, void* user) {
  auto* guard = static_cast<ImageGuard*>(user);
  (void)warn, (void)req_width, (void)req_height;
  const std::string what = guard->path + ": image " + std::to_string(index);
  // TinyGLTF hands over an image's bufferView without checking it against its buffer (a
  // view past the end gave the decoders bytes beyond it: fuzz_gltf).
  if (image->bufferView >= 0) {
    const auto& views = guard->model->bufferViews;
    const auto& view = views.at(static_cast<size_t>(image->bufferView));  // TinyGLTF checked the indices
    const auto& buffer = guard->model->buffers.at(static_cast<size_t>(view.buffer));
    if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset) {
      if (guard->refused.empty()) guard->refused = what + ": its bufferView reaches past its buffer";
      if (err) *err += guard->refused;
      return false;
    }
  }
  // The header's size against kMaxTextureSize and the budget, before any texel is decoded.
  auto check = [&](int w, int h, int channels) -> Result<void> {
    if (w > kMaxTextureSize || h > kMaxTextureSize)
      return Error{what + ": texture is " + std::to_string(w) + "x" + std::to_string(h) +
                   ", larger than the supported " + std::to_string(kMaxTextureSize) + " on a side"};
    return guard->budget ? guard->budget->reserve(what, w, h, channels) : Result<void>{};
  };
  // Decoded by OpenImageIO, not by TinyGLTF's stb_image (a crafted PNG overflows its
  // decoder: fuzz_gltf); channels as stored, which decodeImage spreads or drops.
  auto decoded =
      decodeImageBytes(std::string_view(reinterpret_cast<const char*>(bytes), static_cast<size_t>(size)), check);
  if (!decoded) {
    const bool ours = decoded.error().message.rfind(what, 0) == 0;  // the check's, whole
    if (guard->refused.empty() && ours) guard->refused = decoded.error().message;
    if (err) *err += ours ? decoded.error().message : what + ": " + decoded.error().message;
    return false;
  }
  image->width = decoded.value().width, image->height = decoded.value().height;
  image->component = decoded.value().channels, image->bits = decoded.value().bits;
  image->pixel_type =
      image->bits == 16 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image = std::move(decoded.value().bytes);
  return true;
}

Result<RawMesh> readGltf(const std::string& path, std::string_view bytes, const ProgressFn& progress,
                         TextureBudget* budget) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  ImageGuard guard{path, &model, budget, {}};
  loader.SetImageLoader(&guardedLoadImage, &guard);
  std::string err, warn;
  const std::string base = fs::path(path).parent_path().string();
  const bool binary = bytes.substr(0, 4) == "glTF";
  if (bytes.size() > 0xFFFFFFFFu) return fileError(path, "larger than 4 GiB");
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), base)
             : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned int>(bytes.size()),
                                          base);
  auto oneLine = [](std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    for (char& c : s)
      if (c == '\n' || c == '\r') c = ';';
    return s;
  };
  if (!ok && !guard.refused.empty()) return Error{guard.refused};
  if (!ok) {
    // A compressed file fails in TinyGLTF first (its accessors have no buffer views): say why.
    const std::string_view json = binary ? bytes.substr(0, std::min<size_t>(bytes.size(), 1 << 24)) : bytes;
    for (const auto& [name, what] : kRefusedExtensions)
      if (json.find(name) != std::string_view::npos)
        return fileError(path, what + " (" + name + ") are not supported: decompress the file first");
    return fileError(path, "not a glTF 2.0 file TinyGLTF can read: " + oneLine(err.empty() ? warn : err));
  }
  reportProgress(progress, 0.5);
  GltfReader reader(path, model);
  auto mesh = reader.read();
  if (!mesh) return mesh.error();
  mesh.value().format = binary ? "glTF binary" : "glTF";
  if (!warn.empty()) mesh.value().warnings.push_back("TinyGLTF: " + oneLine(warn));
  return mesh;
}

}  // namespace aplod
