#include "asset/asset_folder.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include <fcntl.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "mesh/mesh_io.h"
#include "mesh/texture.h"
#include "prefilter/color.h"
#include "prefilter/storage.h"
#include "util/check.h"
#include "util/file_io.h"
#include "util/image_io.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Removes "<folder>.tmp-<pid>-*" folders whose process is gone (a killed build's).
void removeStaleTemporaries(const fs::path& folder) {
  std::error_code ec;
  const fs::path parent = folder.parent_path().empty() ? fs::path(".") : folder.parent_path();
  const std::string prefix = folder.filename().string() + ".tmp-";
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      fs::remove_all(entry.path(), ec);
  }
}

int counter = 0;

// Makes the files durable before the folder appears under its name.
void syncFolder(const std::string& folder) {
  if (const int fd = ::open(folder.c_str(), O_RDONLY); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

bool isAssetFolder(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return false;
  auto text = readFileBytes((fs::path(folder) / "manifest.json").string());
  if (!text) return false;
  const json j = json::parse(text.value(), nullptr, false);
  return j.is_object() && j.contains("format") && j["format"] == "aplod";
}

// The full mesh's normal, roughness and metalness maps the manifest names, onto `mesh`
// (lod_0.ply, its materials named already); each file read once.
Result<void> loadNormalMaps(const std::string& folder, const AssetManifest& manifest, Mesh& mesh) {
  std::map<std::string, std::shared_ptr<const Texture>> loaded;
  auto texture = [&](const std::string& file, TextureData data) -> Result<std::shared_ptr<const Texture>> {
    const std::string path = (fs::path(folder) / file).string();
    if (!mesh.hasUvs()) return fileError(path, "a texture of a full mesh without texture coordinates");
    std::shared_ptr<const Texture>& t = loaded[path];
    if (!t) {
      auto read = loadTexture(path, data);
      if (!read) return read.error();
      t = std::make_shared<const Texture>(std::move(read.value()));
    }
    return t;
  };
  auto load = [&](const std::optional<AssetManifest::NormalMapFile>& entry, NormalMap& map) -> Result<void> {
    if (!entry) return {};
    auto t = texture(entry->file, TextureData::Normal);
    if (!t) return t.error();
    map = NormalMap{t.value(), entry->scale};
    return {};
  };
  auto loadMaps = [&](const AssetManifest::MaterialMapFiles& files, MaterialMaps& maps) -> Result<void> {
    auto one = [&](const std::optional<AssetManifest::TextureChannel>& entry, std::shared_ptr<const Texture>& out,
                   int& channel) -> Result<void> {
      if (!entry) return {};
      auto t = texture(entry->file, TextureData::Linear);
      if (!t) return t.error();
      out = t.value(), channel = entry->channel;
      return {};
    };
    if (auto ok = one(files.roughness, maps.roughness, maps.roughness_channel); !ok) return ok;
    return one(files.metallic, maps.metallic, maps.metallic_channel);
  };
  if (auto ok = load(manifest.normal_map, mesh.normal_map); !ok) return ok;
  if (auto ok = loadMaps(manifest.material_maps, mesh.material_maps); !ok) return ok;
  for (size_t k = 0; k < manifest.materials.size() && k < mesh.materials.size(); ++k) {
    if (auto ok = load(manifest.materials[k].normal_map, mesh.materials[k].normal_map); !ok) return ok;
    if (auto ok = loadMaps(manifest.materials[k].maps, mesh.materials[k].maps); !ok) return ok;
  }
  return {};
}

Result<Asset> readAsset(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return fileError(folder, "no such asset folder");
  const std::string manifest_path = (fs::path(folder) / "manifest.json").string();
  auto text = readFileBytes(manifest_path);
  if (!text) return text.error();
  auto manifest = manifestFromJson(text.value(), manifest_path);
  if (!manifest) return manifest.error();
  Asset asset{folder, std::move(manifest.value()), {}};
  for (const AssetLod& l : asset.manifest.lods) {
    auto mesh = loadMesh((fs::path(folder) / l.mesh).string());
    if (!mesh) return mesh.error();
    mesh.value().material = asset.manifest.material;  // PLY has no material; the manifest does
    const std::vector<AssetManifest::FaceMaterial>& listed = asset.manifest.materials;
    if (l.index == 0 && mesh.value().materials.size() != listed.size() && !listed.empty())
      return fileError((fs::path(folder) / l.mesh).string(),
                       "has " + std::to_string(std::max<size_t>(1, mesh.value().materials.size())) +
                           " materials, the manifest says " + std::to_string(listed.size()));
    if (l.index == 0) {
      for (size_t k = 0; k < listed.size(); ++k)
        mesh.value().materials[k].name = listed[k].name, mesh.value().materials[k].material = listed[k].material;
      if (auto ok = loadNormalMaps(folder, asset.manifest, mesh.value()); !ok) return ok.error();
    }
    if (mesh.value().triangleCount() != l.triangles)
      return fileError((fs::path(folder) / l.mesh).string(), "has " + std::to_string(mesh.value().triangleCount()) +
                                                                 " triangles, the manifest says " +
                                                                 std::to_string(l.triangles));
    asset.meshes.push_back(std::move(mesh.value()));
  }
  return asset;
}

Result<AssetTransaction> AssetTransaction::begin(const std::string& folder_text, bool replace) {
  const fs::path folder = fs::absolute(folder_text);
  std::error_code ec;
  const bool exists = fs::exists(folder, ec);
  if (exists && !replace) return fileError(folder_text, "already exists (use --force to replace it)");
  if (exists && !isAssetFolder(folder.string()))
    return fileError(folder_text, "exists and is not an aplod asset; not replacing it");
  removeStaleTemporaries(folder);
  const fs::path temp = folder.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  fs::create_directories(temp, ec);
  if (ec) return fileError(temp.string(), "cannot create: " + ec.message());
  return AssetTransaction(folder.string(), folder_text, temp.string(), exists);
}

AssetTransaction::AssetTransaction(AssetTransaction&& other) noexcept
    : folder_(std::move(other.folder_)),
      folder_text_(std::move(other.folder_text_)),
      temp_(std::move(other.temp_)),
      exists_(other.exists_),
      done_(other.done_) {
  other.done_ = true;
}

AssetTransaction::~AssetTransaction() {
  if (done_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

namespace {

// A copy of `texture` inside the asset's folder `temp`, named stem + its extension: the
// file copied, or texels no file holds (embedded in a glTF, or tinted) as an 8-bit sRGB PNG.
Result<std::shared_ptr<const Texture>> placeTexture(const Texture& texture, const fs::path& temp,
                                                    const std::string& stem) {
  auto copy = std::make_shared<Texture>(texture);
  if (!texture.file_holds_texels) {
    const std::string name = stem + ".png";
    std::vector<float> rgb;
    rgb.reserve(texture.texels.size() * 3);
    for (const glm::vec3& c : texture.texels)
      for (int k = 0; k < 3; ++k) rgb.push_back(linearToSrgb(c[k]));
    if (auto ok = writePng((temp / name).string(), texture.width, texture.height, rgb); !ok) return ok.error();
    copy->path = (temp / name).string();
    copy->file_holds_texels = true;
  } else if (!texture.path.empty()) {
    const std::string name = stem + fs::path(texture.path).extension().string();
    std::error_code ec;
    fs::copy_file(texture.path, temp / name, fs::copy_options::overwrite_existing, ec);
    if (ec) return fileError(texture.path, "cannot copy the texture into the asset: " + ec.message());
    copy->path = (temp / name).string();
  }
  return std::shared_ptr<const Texture>(std::move(copy));
}

}  // namespace

// A normal map (normal: texels n written as (n + 1) / 2) or a linear texture inside the
// asset's folder `temp` as stem + its extension: the file copied, or texels no file holds
// (decoded from a glTF) as an 8-bit PNG.
Result<std::string> placeDataTexture(const Texture& texture, const fs::path& temp, const std::string& stem,
                                     bool normal) {
  if (texture.file_holds_texels && !texture.path.empty()) {
    const std::string name = stem + fs::path(texture.path).extension().string();
    std::error_code ec;
    fs::copy_file(texture.path, temp / name, fs::copy_options::overwrite_existing, ec);
    if (ec) return fileError(texture.path, "cannot copy the normal map into the asset: " + ec.message());
    return name;
  }
  const std::string name = stem + ".png";
  std::vector<float> rgb;
  rgb.reserve(texture.texels.size() * 3);
  for (const glm::vec3& n : texture.texels)
    for (int k = 0; k < 3; ++k) rgb.push_back(std::clamp(normal ? 0.5f * (n[k] + 1.0f) : n[k], 0.0f, 1.0f));
  if (auto ok = writePng((temp / name).string(), texture.width, texture.height, rgb); !ok) return ok.error();
  return name;
}

Result<void> AssetTransaction::writeMeshes(AssetManifest& manifest, const std::vector<Mesh>& meshes) {
  CHECK_EQ(meshes.size(), manifest.lods.size());
  const fs::path temp(temp_);
  std::error_code ec;
  for (size_t i = 0; i < meshes.size(); ++i) {
    Mesh mesh = meshes[i];
    // Self-contained: every texture travels with the asset, as lod_I_texture.EXT (or
    // lod_I_texture_K.EXT for material K of several).
    std::map<const Texture*, std::shared_ptr<const Texture>> placed;  // materials sharing a texture share its copy
    for (size_t k = 0; k < std::max<size_t>(1, mesh.materials.size()); ++k) {
      const bool several = !mesh.materials.empty();
      std::shared_ptr<const Texture>& texture = several ? mesh.materials[k].texture : mesh.texture;
      if (!texture) continue;
      std::shared_ptr<const Texture>& copy = placed[texture.get()];
      if (!copy) {
        const std::string stem = "lod_" + std::to_string(i) + "_texture" + (several ? "_" + std::to_string(k) : "");
        auto made = placeTexture(*texture, temp, stem);
        if (!made) return made.error();
        copy = std::move(made).value();
      }
      texture = copy;
    }
    if (mesh.texture && placed.count(mesh.texture.get())) mesh.texture = placed[mesh.texture.get()];
    if (i == 0) {
      std::map<const Texture*, std::string> normal_placed;
      auto place = [&](const NormalMap& map, const std::string& stem,
                       std::optional<AssetManifest::NormalMapFile>& entry) -> Result<void> {
        entry.reset();
        if (!map) return {};
        std::string& name = normal_placed[map.texture.get()];
        if (name.empty()) {
          auto made = placeDataTexture(*map.texture, temp, stem, true);
          if (!made) return made.error();
          name = made.value();
        }
        entry = AssetManifest::NormalMapFile{name, map.scale};
        return {};
      };
      std::map<const Texture*, std::string> linear_placed;
      auto placeMaps = [&](const MaterialMaps& maps, const std::string& suffix,
                           AssetManifest::MaterialMapFiles& entry) -> Result<void> {
        entry = {};
        auto one = [&](const std::shared_ptr<const Texture>& texture, int channel, const std::string& stem,
                       std::optional<AssetManifest::TextureChannel>& out) -> Result<void> {
          if (!texture) return {};
          std::string& name = linear_placed[texture.get()];
          if (name.empty()) {
            auto made = placeDataTexture(*texture, temp, stem + suffix, false);
            if (!made) return made.error();
            name = made.value();
          }
          out = AssetManifest::TextureChannel{name, channel};
          return {};
        };
        const bool shared = maps.roughness == maps.metallic;
        if (auto ok = one(maps.roughness, maps.roughness_channel,
                          shared ? "lod_0_metallic_roughness" : "lod_0_roughness", entry.roughness);
            !ok)
          return ok;
        return one(maps.metallic, maps.metallic_channel, "lod_0_metallic", entry.metallic);
      };
      if (auto ok = place(mesh.normal_map, "lod_0_normal", manifest.normal_map); !ok) return ok;
      if (auto ok = placeMaps(mesh.material_maps, "", manifest.material_maps); !ok) return ok;
      for (size_t k = 0; k < mesh.materials.size() && k < manifest.materials.size(); ++k) {
        if (auto ok = place(mesh.materials[k].normal_map, "lod_0_normal_" + std::to_string(k),
                            manifest.materials[k].normal_map);
            !ok)
          return ok;
        if (auto ok = placeMaps(mesh.materials[k].maps, "_" + std::to_string(k), manifest.materials[k].maps); !ok)
          return ok;
      }
    }
    if (auto ok = writePly(mesh, (temp / manifest.lods[i].mesh).string()); !ok) return ok.error();
  }
  return {};
}

Result<void> AssetTransaction::commit(const AssetManifest& manifest) {
  CHECK(!done_);
  const fs::path folder(folder_), temp(temp_);
  std::error_code ec;
  if (auto ok = writeFileAtomic((temp / "manifest.json").string(), manifestToJson(manifest)); !ok) return ok.error();
  syncFolder(temp_);
  if (exists_) {
    // Swap old and new in one step; the old one then goes away under the temporary name.
    if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, folder.c_str(), RENAME_EXCHANGE) != 0) {
      const fs::path old = folder.string() + ".old-" + std::to_string(::getpid());
      if (std::rename(folder.c_str(), old.c_str()) != 0 || std::rename(temp.c_str(), folder.c_str()) != 0)
        return fileError(folder_text_, std::string("cannot replace the asset: ") + std::strerror(errno));
      done_ = true;
      fs::remove_all(old, ec);
      return {};
    }
    done_ = true;
    fs::remove_all(temp, ec);  // the old asset, now under the temporary name
    return {};
  }
  if (std::rename(temp.c_str(), folder.c_str()) != 0)
    return fileError(folder_text_, std::string("cannot move the asset into place: ") + std::strerror(errno));
  done_ = true;
  return {};
}

Result<void> writeAsset(const std::string& folder, const AssetManifest& manifest, const std::vector<Mesh>& meshes,
                        bool replace) {
  auto transaction = AssetTransaction::begin(folder, replace);
  if (!transaction) return transaction.error();
  AssetManifest written = manifest;
  if (auto ok = transaction.value().writeMeshes(written, meshes); !ok) return ok;
  return transaction.value().commit(written);
}

Result<LodMaps> readLodMaps(const Asset& asset, int index) {
  CHECK(index >= 0 && static_cast<size_t>(index) < asset.manifest.lods.size());
  LodMaps out;
  if (asset.manifest.bake) out.azimuths = std::max(1, asset.manifest.bake->horizon_azimuths);
  for (const MapEntry& entry : asset.manifest.lods[static_cast<size_t>(index)].maps) {
    const std::optional<MapKind> kind = parseMapName(entry.name);
    if (!kind) continue;  // a map of a later version: not ours to shade with
    const std::string path = (std::filesystem::path(asset.folder) / entry.file).string();
    auto file = readMapFile(path, entry.channels);
    if (!file) return file.error();
    if (static_cast<int>(entry.channels.size()) != channelCount(*kind, out.azimuths))
      return Error{path + ": " + std::to_string(entry.channels.size()) + " channels, expected " +
                   std::to_string(channelCount(*kind, out.azimuths))};
    MapFile& f = file.value();
    if (f.levels.empty()) return Error{path + ": no MIP level"};
    if (*kind == MapKind::NormalMoments && isStoredNormalMoments(entry.channels))
      convertTexels(f.levels, 10, decodeNormalMoments);  // before anything filters them (prefilter/storage.h)
    out.bytes += static_cast<size_t>(f.levels[0].width) * f.levels[0].height *
                 static_cast<size_t>(bytesPerTexel(entry.precision));
    out.levels[static_cast<size_t>(*kind)] = std::move(f.levels);
    out.maps.set(*kind, true);
  }
  for (const std::vector<MapLevel>& a : out.levels)
    for (const std::vector<MapLevel>& b : out.levels)
      if (!a.empty() && !b.empty() && (a.size() != b.size() || a[0].width != b[0].width || a[0].height != b[0].height))
        return Error{asset.folder + ": LOD " + std::to_string(index) + ": its maps differ in size"};
  return out;
}

}  // namespace aplod
