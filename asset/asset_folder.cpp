#include "asset/asset_folder.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "asset/asset_dir.h"
#include "mesh/mesh_io.h"
#include "mesh/texture.h"
#include "prefilter/color.h"
#include "prefilter/storage.h"
#include "util/check.h"
#include "util/file_io.h"
#include "util/format.h"
#include "util/image_io.h"
#include "util/sha256.h"
#include "util/temporaries.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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

// `name`'s content from `dir` (AssetDir::read) and, where the manifest records the asset's
// files, checked to be the file it records (AssetDir::verify); checkRecorded drops it.
Result<std::string> readRecorded(const AssetDir& dir, const AssetManifest& manifest, const std::string& name) {
  auto content = dir.read(name);  // checks the name and that it is a regular file
  if (!content) return content.error();
  if (manifest.files.empty()) return content;  // written before the record
  const auto it = manifest.files.find(name);
  if (it == manifest.files.end())
    return fileError(dir.shown(name), "is not among the files the manifest records (an asset of another build?)");
  if (auto ok = dir.verify(name, content.value(), it->second.bytes, it->second.sha256); !ok) return ok.error();
  return content;
}

Result<void> checkRecorded(const AssetDir& dir, const AssetManifest& manifest, const std::string& name) {
  auto content = readRecorded(dir, manifest, name);
  if (!content) return content.error();
  return {};
}

// The full mesh's normal, roughness and metalness maps the manifest names, onto `mesh`
// (lod_0.ply, its materials named already); each file read once.
Result<void> loadNormalMaps(const AssetDir& dir, const AssetManifest& manifest, Mesh& mesh, TextureBudget& budget) {
  std::map<std::string, std::shared_ptr<const Texture>> loaded;
  auto texture = [&](const std::string& file, TextureData data) -> Result<std::shared_ptr<const Texture>> {
    if (!mesh.hasUvs()) return fileError(dir.shown(file), "a texture of a full mesh without texture coordinates");
    std::shared_ptr<const Texture>& t = loaded[file];
    if (!t) {
      if (auto ok = checkRecorded(dir, manifest, file); !ok) return ok.error();
      auto read = loadTexture(dir.path(file), data, &budget);
      if (!read) return dir.shownError(read.error());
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

namespace {

// The manifest's bounding sphere is the full mesh's (boundingSphere of lod_0.ply, as the
// build computed it from the same floats): the sweep's cameras and the viewer's framing
// stand on it, and one that does not fit the meshes (a radius of 1e20, or 0) frames nothing.
Result<void> checkSphere(const std::string& manifest_path, const BoundingSphere& listed, const Mesh& full,
                         const std::string& mesh_name) {
  const BoundingSphere actual = boundingSphere(full);
  const double tolerance = 1e-5 * actual.radius;  // the manifest's 17 digits against float positions
  if (!(actual.radius > 0)) return fileError(manifest_path, mesh_name + " has no extent (every vertex at one point)");
  if (!(std::abs(listed.radius - actual.radius) <= tolerance &&
        glm::length(listed.center - actual.center) <= tolerance))
    return fileError(manifest_path, "bounding_sphere (" + describeSphere(listed) + ") does not fit " + mesh_name +
                                        " (" + describeSphere(actual) + ")");
  return {};
}

// The names a PLY's header gives in "comment TextureFile NAME" lines (read up to its
// end_header, at most 1 MiB in).
std::vector<std::string> plyTextureNames(std::istream& in) {
  std::vector<std::string> names;
  std::string line;
  size_t read = 0;
  while (read < (1u << 20) && std::getline(in, line)) {
    read += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "end_header") break;
    const std::string key = "comment TextureFile ";
    if (line.rfind(key, 0) == 0 && line.size() > key.size()) names.push_back(line.substr(key.size()));
  }
  return names;
}

// The files of the asset `m` in `folder` (assetFileNames).
std::vector<std::string> fileNamesOf(const AssetManifest& m, const std::string& folder) {
  std::vector<std::string> names = {"manifest.json"};
  auto addMaps = [&](const AssetManifest::MaterialMapFiles& maps) {
    if (maps.roughness) names.push_back(maps.roughness->file);
    if (maps.metallic) names.push_back(maps.metallic->file);
  };
  for (const AssetLod& l : m.lods) {
    names.push_back(l.mesh);
    std::ifstream in(fs::path(folder) / l.mesh, std::ios::binary);
    for (const std::string& t : plyTextureNames(in))
      if (!t.empty()) names.push_back(t);
    for (const MapEntry& e : l.maps) names.push_back(e.file);
  }
  if (m.normal_map) names.push_back(m.normal_map->file);
  addMaps(m.material_maps);
  for (const AssetManifest::FaceMaterial& f : m.materials) {
    if (f.normal_map) names.push_back(f.normal_map->file);
    addMaps(f.maps);
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

}  // namespace

Result<Asset> readAsset(const std::string& folder, uint64_t max_memory) {
  auto opened = AssetDir::open(folder);
  if (!opened) return opened.error();
  const AssetDir& dir = *opened.value();
  const std::string manifest_path = dir.shown("manifest.json");
  auto text = dir.read("manifest.json");
  if (!text) return text.error();
  if (text.value().empty()) return fileError(manifest_path, "empty file (0 bytes)");
  auto manifest = manifestFromJson(text.value(), manifest_path);
  if (!manifest) return manifest.error();
  Asset asset{folder, std::move(manifest.value()), {}, opened.value()};
  const AssetManifest& m = asset.manifest;
  for (const AssetLod& l : m.lods) {
    const std::string shown = dir.shown(l.mesh);
    // The textures it names, checked before the mesh reader opens them.
    auto bytes = readRecorded(dir, m, l.mesh);
    if (!bytes) return bytes.error();
    std::istringstream header(bytes.value().substr(0, std::min<size_t>(bytes.value().size(), 1u << 20)));
    for (const std::string& t : plyTextureNames(header))
      if (!t.empty())
        if (auto ok = checkRecorded(dir, m, t); !ok) return fileError(shown, "its texture: " + ok.error().message);
    LoadOptions load;
    load.max_memory = max_memory;
    auto mesh = loadMesh(dir.path(l.mesh), load);
    if (!mesh) return dir.shownError(mesh.error());
    mesh.value().material = m.material;  // PLY has no material; the manifest does
    const std::vector<AssetManifest::FaceMaterial>& listed = m.materials;
    if (l.index == 0 && mesh.value().materials.size() != listed.size() && !listed.empty())
      return fileError(shown, "has " + std::to_string(std::max<size_t>(1, mesh.value().materials.size())) +
                                  " materials, the manifest says " + std::to_string(listed.size()));
    if (l.index == 0) {
      for (size_t k = 0; k < listed.size(); ++k)
        mesh.value().materials[k].name = listed[k].name, mesh.value().materials[k].material = listed[k].material;
      // Beside the mesh's own textures, which loadMesh held to the same limit.
      TextureBudget budget{max_memory, textureBytes(mesh.value())};
      if (auto ok = loadNormalMaps(dir, m, mesh.value(), budget); !ok) return ok.error();
    }
    if (mesh.value().triangleCount() != l.triangles)
      return fileError(shown, "has " + std::to_string(mesh.value().triangleCount()) + " triangles, the manifest says " +
                                  std::to_string(l.triangles));
    if (l.index == 0)
      if (auto ok = checkSphere(manifest_path, m.sphere, mesh.value(), l.mesh); !ok) return ok.error();
    asset.meshes.push_back(std::move(mesh.value()));
  }
  return asset;
}

Result<std::vector<std::string>> assetFileNames(const std::string& folder) {
  const std::string manifest_path = (fs::path(folder) / "manifest.json").string();
  auto text = readFileBytes(manifest_path);
  if (!text) return text.error();
  auto manifest = manifestFromJson(text.value(), manifest_path);
  if (!manifest) return manifest.error();
  return fileNamesOf(manifest.value(), folder);
}

Result<AssetTransaction> AssetTransaction::begin(const std::string& folder_text, bool replace, ExtraFiles extra) {
  const fs::path folder = fs::absolute(folder_text);
  std::error_code ec;
  // Killed builds' folders: their temporaries; and an old asset a build killed between the
  // two renames of commit()'s fallback left aside, put back where nothing replaced it.
  const std::string stem = temporaryStem(folder.filename().string());
  removeStaleTemporaries(folder.parent_path().string(), stem + ".tmp-");
  const std::string old_prefix = stem + ".old-";
  for (const auto& entry : fs::directory_iterator(folder.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(old_prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + old_prefix.size(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code put_back;
    if (!fs::exists(fs::symlink_status(folder, put_back))) {
      fs::rename(entry.path(), folder, put_back);
    } else {
      fs::remove_all(entry.path(), put_back);
    }
  }
  ec.clear();
  const bool exists = fs::exists(fs::symlink_status(folder, ec));
  std::vector<std::string> kept;
  if (exists) {
    if (!replace) return fileError(folder_text, "already exists (use --force to replace it)");
    if (!fs::is_directory(fs::symlink_status(folder, ec)))
      return fileError(folder_text, "exists and is not a folder (a file or a symbolic link); not replacing it");
    if (!isAssetFolder(folder.string()))
      return fileError(folder_text, "exists and is not an aplod asset; not replacing it");
    auto names = assetFileNames(folder.string());
    if (!names)
      return fileError(folder_text, "exists but its manifest does not pass the asset check (" + names.error().message +
                                        "); not replacing it");
    std::vector<std::string> extras;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const std::string name = entry.path().filename().string();
      if (!std::binary_search(names.value().begin(), names.value().end(), name)) extras.push_back(name);
    }
    if (ec) return fileError(folder_text, "cannot list the folder: " + ec.message());
    std::sort(extras.begin(), extras.end());
    if (!extras.empty() && extra == ExtraFiles::Refuse) {
      std::string list;
      for (size_t i = 0; i < extras.size() && i < 3; ++i) list += (i ? ", " : "") + validUtf8(extras[i]);
      if (extras.size() > 3) list += " and " + std::to_string(extras.size() - 3) + " more";
      return fileError(folder_text, "holds " + std::to_string(extras.size()) +
                                        " entries that are not part of the asset (" + list +
                                        "); not replacing it (move them out, or --force-delete-extra deletes them)");
    }
    if (extra == ExtraFiles::Keep) kept = std::move(extras);
  }
  const fs::path temp =
      folder.parent_path() / (stem + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  registerTemporary(temp.string());
  fs::create_directories(temp, ec);
  if (ec) {
    unregisterTemporary(temp.string());
    return fileError(temp.string(), "cannot create: " + ec.message());
  }
  return AssetTransaction(folder.string(), folder_text, temp.string(), exists, std::move(kept));
}

AssetTransaction::AssetTransaction(AssetTransaction&& other) noexcept
    : folder_(std::move(other.folder_)),
      folder_text_(std::move(other.folder_text_)),
      temp_(std::move(other.temp_)),
      kept_(std::move(other.kept_)),
      exists_(other.exists_),
      done_(other.done_) {
  other.done_ = true;
  other.temp_.clear();
}

AssetTransaction::~AssetTransaction() {
  if (temp_.empty()) return;  // moved from
  if (!done_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
  unregisterTemporary(temp_);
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
  // The old folder's extra entries, carried over: hard links where the filesystem allows
  // (the same one: the temporary folder is beside the old), else copies.
  for (const std::string& name : kept_) {
    if (fs::exists(fs::symlink_status(temp / name, ec))) continue;  // the new asset's own file now
    fs::copy(folder / name, temp / name,
             fs::copy_options::recursive | fs::copy_options::create_hard_links | fs::copy_options::copy_symlinks, ec);
    if (ec) {
      ec.clear();
      fs::remove_all(temp / name, ec);
      fs::copy(folder / name, temp / name, fs::copy_options::recursive | fs::copy_options::copy_symlinks, ec);
    }
    if (ec) return fileError((folder / name).string(), "cannot keep it in the rewritten asset: " + ec.message());
  }
  // The record of every file of the asset, for readers to check what they read against (of
  // those written: a manifest naming maps that a later --stage bake writes has no record of
  // them until then).
  AssetManifest recorded = manifest;
  recorded.files.clear();
  for (const std::string& name : fileNamesOf(manifest, temp_)) {
    const std::string path = (temp / name).string();
    if (name == "manifest.json" || !fs::exists(fs::symlink_status(path, ec))) continue;
    auto size = regularFileSize(path);
    if (!size) return size.error();
    auto hash = sha256File(path);
    if (!hash) return hash.error();
    recorded.files[name] = {static_cast<uint64_t>(size.value()), hash.value()};
  }
  if (auto ok = writeFileAtomic((temp / "manifest.json").string(), manifestToJson(recorded)); !ok) return ok.error();
  syncFolder(temp_);
  if (exists_) {
    // Swap old and new in one step; the old one then goes away under the temporary name.
    if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, folder.c_str(), RENAME_EXCHANGE) != 0) {
      // Where the filesystem cannot exchange: two renames, the old asset back in place if the
      // second fails (a run killed between them leaves it as NAME.old-PID, which the next
      // write puts back: begin()).
      const fs::path old = fs::path(folder).parent_path() /
                           (temporaryStem(fs::path(folder).filename().string()) + ".old-" + std::to_string(::getpid()));
      if (std::rename(folder.c_str(), old.c_str()) != 0)
        return fileError(folder_text_, std::string("cannot replace the asset: ") + std::strerror(errno));
      if (std::rename(temp.c_str(), folder.c_str()) != 0) {
        const int e = errno;
        std::rename(old.c_str(), folder.c_str());
        return fileError(folder_text_, std::string("cannot replace the asset: ") + std::strerror(e));
      }
      registerTemporary(old.string());
      done_ = true;
      fs::remove_all(old, ec);
      unregisterTemporary(old.string());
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
    if (!kind) return Error{asset.folder + ": '" + validUtf8(entry.name) + "' is not a map aplod knows"};
    const std::string path = asset.dir ? asset.dir->shown(entry.file) : (fs::path(asset.folder) / entry.file).string();
    Result<MapFile> file = Error{};
    if (asset.dir) {  // read as the manifest was: from the opened folder, checked against its record
      if (auto ok = checkRecorded(*asset.dir, asset.manifest, entry.file); !ok) return ok.error();
      file = readMapFile(asset.dir->path(entry.file), entry.channels);
      if (!file) return asset.dir->shownError(file.error());
    } else {
      file = readMapFile(path, entry.channels);
      if (!file) return file.error();
    }
    if (static_cast<int>(entry.channels.size()) != channelCount(*kind, out.azimuths))
      return Error{path + ": " + std::to_string(entry.channels.size()) + " channels, expected " +
                   std::to_string(channelCount(*kind, out.azimuths))};
    MapFile& f = file.value();
    if (f.levels.empty()) return Error{path + ": no MIP level"};
    // The file is the map the manifest describes: its atlas's size, every MIP level of it.
    const std::optional<AtlasStats>& atlas = asset.manifest.lods[static_cast<size_t>(index)].atlas;
    if (atlas && (f.levels[0].width != atlas->width || f.levels[0].height != atlas->height))
      return Error{path + ": " + std::to_string(f.levels[0].width) + " x " + std::to_string(f.levels[0].height) +
                   " texels, the manifest's atlas is " + std::to_string(atlas->width) + " x " +
                   std::to_string(atlas->height)};
    if (static_cast<int>(f.levels.size()) != entry.levels)
      return Error{path + ": " + std::to_string(f.levels.size()) + " MIP levels, the manifest says " +
                   std::to_string(entry.levels)};
    for (size_t i = 1; i < f.levels.size(); ++i)
      if (f.levels[i].width != std::max(1, f.levels[i - 1].width / 2) ||
          f.levels[i].height != std::max(1, f.levels[i - 1].height / 2))
        return Error{path + ": MIP level " + std::to_string(i) + " is " + std::to_string(f.levels[i].width) + " x " +
                     std::to_string(f.levels[i].height) + ", not half of the level above"};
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
