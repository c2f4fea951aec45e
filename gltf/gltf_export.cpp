#include "gltf/gltf_export.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <optional>

#include "gltf/glb_writer.h"
#include "gltf/gltf_mesh.h"
#include "gltf/gltf_textures.h"
#include "gltf/ktx2_writer.h"
#include "util/check.h"
#include "util/file_io.h"
#include "util/image_io.h"

namespace aplod {

namespace fs = std::filesystem;

namespace {

// One LOD ready to be written: its split mesh and encoded textures.
struct LodContent {
  int index = 0;
  GltfMesh mesh;
  std::string base_color_png, normal_png, orm_png, anisotropy_png;
  float normal_scale = 1;  // the full mesh's input normal map's (normalTexture.scale)
  bool occlusion = false;
  bool metallic_texels = false;  // the ORM texture's B holds each texel's metalness
  double mean_strength = 0, anisotropy_rotation = 0;
  std::optional<std::pair<double, double>> lobe_error;    // (isotropic, anisotropic), measured for auto
  std::vector<std::pair<std::string, std::string>> ktx2;  // (texture name, KTX2 bytes)
  bool vertex_colors = false;
  int texture_width = 0, texture_height = 0;
  // The full mesh's faces by material, where it has several: one primitive each.
  struct Part {
    std::string name;
    Material material;
    int texture = -1;  // into part_pngs, or none
    int normal = -1;   // its input normal map, into part_pngs, or none
    float normal_scale = 1;
    int orm = -1;  // its roughness and metalness (absolute, G and B), into part_pngs, or none
    std::vector<uint32_t> indices;
  };
  std::vector<Part> parts;
  std::vector<std::string> part_pngs;       // the parts' base colour textures and normal maps, each once
  std::vector<std::string> part_png_kinds;  // per part_pngs: "base_color", "normal" or "metallic_roughness"
};

Result<std::string> encode(const GltfImage& image, const std::string& what) {
  auto png = encodePng(image.width, image.height, image.channels, image.pixels);
  if (!png) return Error{what + ": " + png.error().message};
  return png.value();
}

// A texture as an 8-bit sRGB PNG.
Result<std::string> texturePng(const Texture& t) {
  GltfImage image{t.width, t.height, 3, std::vector<unsigned char>(t.texels.size() * 3)};
  for (size_t i = 0; i < t.texels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      image.pixels[3 * i + c] = static_cast<unsigned char>(std::lround(srgbEncode(t.texels[i][c]) * 255));
  return encode(image, t.path);
}

// A normal map as an 8-bit PNG of (n + 1) / 2, as glTF's normalTexture holds it.
Result<std::string> normalMapPng(const Texture& t) {
  GltfImage image{t.width, t.height, 3, std::vector<unsigned char>(t.texels.size() * 3)};
  for (size_t i = 0; i < t.texels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      image.pixels[3 * i + c] =
          static_cast<unsigned char>(std::lround(std::clamp(0.5f * (t.texels[i][c] + 1), 0.0f, 1.0f) * 255));
  return encode(image, t.path);
}

// A material's roughness and metalness textures as glTF's metallicRoughnessTexture holds
// them, with the factors applied (the material then has factors 1): G the roughness, B the
// metalness, R 255, at the roughness texture's size (else the metalness's), each sampled
// bilinearly at the texel centres.
Result<std::string> materialMapsPng(const MaterialMaps& maps, const Material& material) {
  const Texture& size = maps.roughness ? *maps.roughness : *maps.metallic;
  GltfImage image{size.width, size.height, 3, std::vector<unsigned char>(size_t(size.width) * size.height * 3)};
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const glm::vec2 uv((x + 0.5f) / size.width, 1 - (y + 0.5f) / size.height);  // row 0 at the top
      const float r = material.roughness * (maps.roughness ? maps.roughness->sample(uv)[maps.roughness_channel] : 1),
                  m = material.metallic * (maps.metallic ? maps.metallic->sample(uv)[maps.metallic_channel] : 1);
      unsigned char* p = &image.pixels[(size_t(y) * size.width + x) * 3];
      p[0] = 255;
      p[1] = static_cast<unsigned char>(std::lround(std::clamp(r, Material::kMinRoughness, 1.0f) * 255));
      p[2] = static_cast<unsigned char>(std::lround(std::clamp(m, 0.0f, 1.0f) * 255));
    }
  return encode(image, size.path);
}

// The full mesh's own texture (colours win over it, as in the viewer) and input normal map;
// where its faces have several materials, a part per material with its textures.
Result<void> fullMeshTexture(const Mesh& mesh, LodContent& content) {
  const bool textures = mesh.hasUvs() && !mesh.hasColors();
  if (mesh.hasFaceMaterials()) {
    std::map<const Texture*, int> encoded;
    auto index = [&](const Texture& texture, bool normal) -> Result<int> {
      auto [it, added] = encoded.try_emplace(&texture, static_cast<int>(content.part_pngs.size()));
      if (added) {
        auto png = normal ? normalMapPng(texture) : texturePng(texture);
        if (!png) return png.error();
        content.part_pngs.push_back(std::move(png.value()));
        content.part_png_kinds.push_back(normal ? "normal" : "base_color");
      }
      return it->second;
    };
    for (const SurfaceMaterial& m : mesh.materials) {
      LodContent::Part part;
      part.name = m.name, part.material = m.material;
      if (m.texture && textures) {
        auto texture = index(*m.texture, false);
        if (!texture) return texture.error();
        part.texture = texture.value();
      }
      if (m.normal_map && mesh.hasUvs()) {
        auto normal = index(*m.normal_map.texture, true);
        if (!normal) return normal.error();
        part.normal = normal.value(), part.normal_scale = m.normal_map.scale;
      }
      if (m.maps.any() && mesh.hasUvs()) {
        auto png = materialMapsPng(m.maps, m.material);
        if (!png) return png.error();
        part.orm = static_cast<int>(content.part_pngs.size());
        content.part_pngs.push_back(std::move(png.value()));
        content.part_png_kinds.push_back("metallic_roughness");
      }
      content.parts.push_back(std::move(part));
    }
    for (size_t f = 0; f < mesh.triangleCount(); ++f)
      for (int k = 0; k < 3; ++k)
        content.parts[mesh.face_materials[f]].indices.push_back(content.mesh.indices[3 * f + k]);
    return {};
  }
  if (mesh.normal_map && mesh.hasUvs()) {
    auto png = normalMapPng(*mesh.normal_map.texture);
    if (!png) return png.error();
    content.normal_png = std::move(png.value());
    content.normal_scale = mesh.normal_map.scale;
  }
  if (mesh.material_maps.any() && mesh.hasUvs()) {
    auto png = materialMapsPng(mesh.material_maps, mesh.material);
    if (!png) return png.error();
    content.orm_png = std::move(png.value());
    content.metallic_texels = true;
  }
  if (!mesh.texture || !textures) return {};
  auto png = texturePng(*mesh.texture);
  if (!png) return png.error();
  content.base_color_png = std::move(png.value());
  content.texture_width = mesh.texture->width, content.texture_height = mesh.texture->height;
  return {};
}

// The KTX2 files of a LOD's texture levels, by texture.
std::vector<std::pair<std::string, std::string>> ktx2Files(const std::vector<GltfLodTextures>& levels,
                                                           const std::string& writer) {
  std::vector<std::pair<std::string, std::string>> files;
  const std::pair<const char*, GltfImage GltfLodTextures::*> textures[] = {
      {"base_color", &GltfLodTextures::base_color},
      {"normal", &GltfLodTextures::normal},
      {"occlusion_roughness_metallic", &GltfLodTextures::orm},
      {"anisotropy", &GltfLodTextures::anisotropy}};
  for (const auto& [name, member] : textures) {
    if ((levels[0].*member).empty()) continue;
    std::vector<GltfImage> images;
    for (const GltfLodTextures& l : levels) images.push_back(l.*member);
    files.emplace_back(name, encodeKtx2(images, member == &GltfLodTextures::base_color, writer));
  }
  return files;
}

Result<LodContent> prepareLod(const Asset& asset, int index, const GltfExportOptions& options) {
  const Mesh& mesh = asset.meshes[static_cast<size_t>(index)];
  LodContent content;
  content.index = index;
  content.mesh = toGltfMesh(mesh);
  if (index == 0) {
    if (auto r = fullMeshTexture(mesh, content); !r) return r.error();
  } else {
    auto maps = readLodMaps(asset, index);
    if (!maps) return maps.error();
    const GltfTextureOptions texture_options = lodTextureOptions(asset.manifest, index, options.textures);
    const std::vector<GltfLodTextures> levels =
        options.textures.ktx2
            ? bakeGltfTextureLevels(mesh, content.mesh, maps.value(), asset.manifest.material, texture_options)
            : std::vector<GltfLodTextures>{
                  bakeGltfTextures(mesh, content.mesh, maps.value(), asset.manifest.material, texture_options)};
    const GltfLodTextures& t = levels[0];
    if (options.textures.ktx2) content.ktx2 = ktx2Files(levels, options.generator);
    const std::string what = asset.folder + ": LOD " + std::to_string(index);
    for (auto [image, png] :
         {std::pair{&t.base_color, &content.base_color_png}, std::pair{&t.normal, &content.normal_png},
          std::pair{&t.orm, &content.orm_png}, std::pair{&t.anisotropy, &content.anisotropy_png}}) {
      if (image->empty()) continue;
      auto encoded = encode(*image, what);
      if (!encoded) return encoded.error();
      *png = std::move(encoded.value());
      content.texture_width = image->width, content.texture_height = image->height;
    }
    content.occlusion = t.occlusion;
    content.metallic_texels = t.metallic_texels && !content.orm_png.empty();
    content.mean_strength = t.mean_strength;
    content.anisotropy_rotation = t.anisotropy_rotation;
    if (t.lobe_measured) content.lobe_error = std::pair{t.isotropic_error, t.anisotropic_error};
  }
  content.vertex_colors = mesh.hasColors() && content.base_color_png.empty();
  return content;
}

std::vector<glm::vec3> yUp(const std::vector<glm::vec3>& v) {
  std::vector<glm::vec3> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = zUpToYUp(v[i]);
  return out;
}

// The LOD's material, mesh and node; the node's index.
int emitLod(GlbWriter& glb, const LodContent& c, const Asset& asset, const std::string& name) {
  const Material& material = asset.manifest.material;
  const AssetLod& entry = asset.manifest.lods[static_cast<size_t>(c.index)];
  nlohmann::json& doc = glb.document();
  // The LOD's material; the full mesh's materials, where it has several, are the parts' below.
  int material_index = -1;
  if (c.parts.empty()) {
    nlohmann::json pbr = {{"metallicFactor", c.metallic_texels ? 1.0 : material.metallic}};
    nlohmann::json mat = {{"name", name}};
    if (!c.base_color_png.empty()) {
      pbr["baseColorTexture"] = {{"index", glb.addPngTexture(c.base_color_png, name + "_base_color")}};
    } else if (!c.vertex_colors) {
      pbr["baseColorFactor"] = {material.base_color.r, material.base_color.g, material.base_color.b, 1.0};
    }
    if (!c.orm_png.empty()) {
      const int orm = glb.addPngTexture(c.orm_png, name + "_occlusion_roughness_metallic");
      pbr["metallicRoughnessTexture"] = {{"index", orm}};
      pbr["roughnessFactor"] = 1.0;
      if (c.occlusion) mat["occlusionTexture"] = {{"index", orm}};
    } else {
      pbr["roughnessFactor"] = material.roughness;
    }
    if (!c.normal_png.empty()) {
      mat["normalTexture"] = {{"index", glb.addPngTexture(c.normal_png, name + "_normal")}};
      if (c.normal_scale != 1) mat["normalTexture"]["scale"] = c.normal_scale;
    }
    if (!c.anisotropy_png.empty()) {
      const int texture = glb.addPngTexture(c.anisotropy_png, name + "_anisotropy");
      mat["extensions"]["KHR_materials_anisotropy"] = {{"anisotropyStrength", 1.0},
                                                       {"anisotropyRotation", c.anisotropy_rotation},
                                                       {"anisotropyTexture", {{"index", texture}}}};
      glb.useExtension("KHR_materials_anisotropy");
    }
    mat["pbrMetallicRoughness"] = pbr;
    doc["materials"].push_back(mat);
    material_index = static_cast<int>(doc["materials"].size()) - 1;
  }

  const GltfMesh& m = c.mesh;
  nlohmann::json attributes = {{"POSITION", glb.addVec3(yUp(m.positions), true)},
                               {"NORMAL", glb.addVec3(yUp(m.normals), false)}};
  const bool textured =
      !c.base_color_png.empty() || !c.normal_png.empty() || !c.orm_png.empty() || !c.part_pngs.empty();
  if (textured) attributes["TEXCOORD_0"] = glb.addVec2(m.uvs);
  const bool part_normals =
      std::any_of(c.parts.begin(), c.parts.end(), [](const LodContent::Part& p) { return p.normal >= 0; });
  if (!c.normal_png.empty() || part_normals) {
    std::vector<glm::vec4> tangents(m.tangents.size());
    for (size_t i = 0; i < tangents.size(); ++i)
      tangents[i] = glm::vec4(zUpToYUp(glm::vec3(m.tangents[i])), m.tangents[i].w);
    attributes["TANGENT"] = glb.addVec4(tangents);
  }
  if (c.vertex_colors) attributes["COLOR_0"] = glb.addVec3(m.colors, false);
  nlohmann::json primitives = nlohmann::json::array();
  if (c.parts.empty()) {
    primitives.push_back({{"attributes", attributes},
                          {"indices", glb.addIndices(m.indices, m.positions.size())},
                          {"material", material_index},
                          {"mode", 4}});
  } else {
    // The full mesh's materials: one primitive each over the shared vertices.
    std::vector<int> textures;
    for (size_t k = 0; k < c.part_pngs.size(); ++k)
      textures.push_back(glb.addPngTexture(c.part_pngs[k], name + "_" + c.part_png_kinds[k] + "_" + std::to_string(k)));
    for (const LodContent::Part& part : c.parts) {
      if (part.indices.empty()) continue;
      nlohmann::json part_pbr = {{"metallicFactor", part.orm >= 0 ? 1.0f : part.material.metallic},
                                 {"roughnessFactor", part.orm >= 0 ? 1.0f : part.material.roughness}};
      if (part.orm >= 0) part_pbr["metallicRoughnessTexture"] = {{"index", textures[static_cast<size_t>(part.orm)]}};
      if (part.texture >= 0)
        part_pbr["baseColorTexture"] = {{"index", textures[static_cast<size_t>(part.texture)]}};
      else if (!c.vertex_colors)
        part_pbr["baseColorFactor"] = {part.material.base_color.r, part.material.base_color.g,
                                       part.material.base_color.b, 1.0};
      nlohmann::json part_material = {{"name", part.name.empty() ? name : part.name},
                                      {"pbrMetallicRoughness", part_pbr}};
      if (part.normal >= 0) {
        part_material["normalTexture"] = {{"index", textures[static_cast<size_t>(part.normal)]}};
        if (part.normal_scale != 1) part_material["normalTexture"]["scale"] = part.normal_scale;
      }
      doc["materials"].push_back(std::move(part_material));
      primitives.push_back({{"attributes", attributes},
                            {"indices", glb.addIndices(part.indices, m.positions.size())},
                            {"material", static_cast<int>(doc["materials"].size()) - 1},
                            {"mode", 4}});
    }
  }
  doc["meshes"].push_back({{"name", name}, {"primitives", primitives}});
  nlohmann::json node = {{"name", name}, {"mesh", static_cast<int>(doc["meshes"].size()) - 1}};
  node["extras"] = {{"lod", c.index},
                    {"triangles", entry.triangles},
                    {"hausdorff", entry.hausdorff},
                    {"error", entry.error},
                    {"switch_size_px", entry.switch_size_px}};
  if (c.index > 0 && !c.normal_png.empty()) {
    if (!c.anisotropy_png.empty()) node["extras"]["anisotropy_strength"] = c.mean_strength;
    if (c.lobe_error)
      node["extras"]["lobe_error"] = {{"isotropic", c.lobe_error->first}, {"anisotropic", c.lobe_error->second}};
  }
  doc["nodes"].push_back(node);
  return static_cast<int>(doc["nodes"].size()) - 1;
}

std::string stemOf(const std::string& path) { return fs::path(path).stem().string(); }

}  // namespace

int autoTextureLevel(const AssetManifest& manifest, int index) {
  const std::vector<AssetLod>& lods = manifest.lods;
  CHECK(index >= 0 && static_cast<size_t>(index) < lods.size());
  if (index == 0 || lods.size() < 2) return 0;
  // The use range [switch(i + 1), switch(i)]; the last level's lower end at the span of the one before.
  const size_t i = static_cast<size_t>(index);
  const double span = i + 1 < lods.size() ? lods[i].switch_size_px / lods[i + 1].switch_size_px
                                          : lods[i - 1].switch_size_px / lods[i].switch_size_px;
  if (!(span > 1)) return 0;
  return std::min(1, static_cast<int>(std::floor(std::log2(span) / 2)));
}

GltfTextureOptions lodTextureOptions(const AssetManifest& manifest, int index, const GltfTextureChoice& choice) {
  GltfTextureOptions o;
  o.fit = choice.fit;
  o.level = choice.level == kAutoTextureLevel ? autoTextureLevel(manifest, index) : choice.level;
  o.anisotropy = choice.anisotropy;
  return o;
}

double screenCoverage(double diameter_px, int width, int height) {
  return std::numbers::pi * diameter_px * diameter_px / (4.0 * width * height);
}

Result<GltfExportSummary> exportGltf(const Asset& asset, const GltfExportOptions& options) {
  const fs::path out(options.output);
  const fs::path folder = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    return fileError(options.output, "its folder " + folder.string() + " does not exist");
  if (fs::is_directory(out, ec)) return fileError(options.output, "is a folder");
  const size_t levels = asset.meshes.size();
  CHECK_EQ(levels, asset.manifest.lods.size());
  if (levels == 0) return fileError(asset.folder, "the asset has no LOD");

  std::vector<LodContent> contents;
  for (size_t i = 0; i < levels; ++i) {
    auto c = prepareLod(asset, static_cast<int>(i), options);
    if (!c) return c.error();
    contents.push_back(std::move(c.value()));
  }
  const std::string name = stemOf(options.output);
  GltfExportSummary summary;
  for (size_t i = 0; i < levels; ++i) {
    GltfExportLevel level;
    level.texture_width = contents[i].texture_width, level.texture_height = contents[i].texture_height;
    level.anisotropy = !contents[i].anisotropy_png.empty();
    // Level i draws down to where level i + 1 may be used; the last to nothing.
    level.coverage = i + 1 < levels ? screenCoverage(asset.manifest.lods[i + 1].switch_size_px, options.screen_width,
                                                     options.screen_height)
                                    : 0.0;
    summary.levels.push_back(level);
  }

  // Every file in memory first, then written: a failure writes nothing.
  std::vector<std::pair<std::string, std::string>> files;
  {
    GlbWriter glb(options.generator);
    std::vector<int> nodes;
    for (size_t i = 0; i < levels; ++i)
      nodes.push_back(emitLod(glb, contents[i], asset, name + "_LOD" + std::to_string(i)));
    nlohmann::json& doc = glb.document();
    if (levels > 1) {
      glb.useExtension("MSFT_lod");
      doc["nodes"][nodes[0]]["extensions"]["MSFT_lod"]["ids"] = std::vector<int>(nodes.begin() + 1, nodes.end());
      nlohmann::json coverage = nlohmann::json::array();
      for (const GltfExportLevel& l : summary.levels) coverage.push_back(l.coverage);
      doc["nodes"][nodes[0]]["extras"]["MSFT_screencoverage"] = coverage;
    }
    doc["scenes"] = nlohmann::json::array({{{"name", name}, {"nodes", {nodes[0]}}}});
    doc["scene"] = 0;
    files.emplace_back(options.output, glb.serialize());
  }
  if (options.split)
    for (size_t i = 0; i < levels; ++i) {
      GlbWriter glb(options.generator);
      const std::string lod_name = name + "_LOD" + std::to_string(i);
      const int node = emitLod(glb, contents[i], asset, lod_name);
      glb.document()["scenes"] = nlohmann::json::array({{{"name", lod_name}, {"nodes", {node}}}});
      glb.document()["scene"] = 0;
      files.emplace_back((folder / (lod_name + ".glb")).string(), glb.serialize());
    }
  for (const LodContent& c : contents)
    for (const auto& [texture, bytes] : c.ktx2)
      files.emplace_back((folder / (name + "_LOD" + std::to_string(c.index) + "_" + texture + ".ktx2")).string(),
                         bytes);
  std::vector<std::unique_ptr<AtomicFile>> pending;
  for (const auto& [path, bytes] : files)
    if (auto ok = checkReplaceable(path); !ok) return ok.error();
  for (const auto& [path, bytes] : files) {
    pending.push_back(std::make_unique<AtomicFile>(path));
    if (!pending.back()->isOpen()) return fileError(path, "cannot be written");
    pending.back()->stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!pending.back()->stream()) return fileError(path, "write failed");
  }
  for (auto& file : pending)
    if (auto r = file->commit(); !r) return r.error();
  summary.bytes = files[0].second.size();
  for (const auto& f : files) summary.files.push_back(f.first);
  return summary;
}

}  // namespace aplod
