#include "asset/manifest.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "asset/map_file.h"
#include "prefilter/storage.h"
#include "util/file_io.h"
#include "util/format.h"
#include "util/json_number.h"

namespace aplod {

namespace {

using nlohmann::json;

json optionalNumber(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

std::optional<double> optionalField(const json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_number()) return j[key].get<double>();
  return std::nullopt;
}

// One precision name where every channel has it, else one per channel.
json precisionJson(const std::vector<Precision>& precision) {
  if (!precision.empty() &&
      std::all_of(precision.begin(), precision.end(), [&](Precision p) { return p == precision.front(); }))
    return precisionName(precision.front());
  json out = json::array();
  for (Precision p : precision) out.push_back(precisionName(p));
  return out;
}

json atlasJson(const AtlasStats& a, int gutter) {
  return {{"width", a.width},
          {"height", a.height},
          {"texel_size", a.texel_size},
          {"capped", a.capped},
          {"charts", a.charts},
          {"charts_split", a.charts_split},
          {"lscm_fallbacks", a.lscm_fallbacks},
          {"packing_efficiency", a.packing_efficiency},
          {"worst_stretch", a.worst_stretch},
          {"gutter", gutter}};
}

// Typed access that turns a missing or mistyped key into an error naming it.
struct Reader {
  const std::string& path;
  std::string problem;

  template <class T>
  T get(const json& j, const char* key, const std::string& where) {
    if (!problem.empty()) return T{};
    if (!j.is_object() || !j.contains(key)) {
      problem = where + key + " is missing";
      return T{};
    }
    const json& v = j.at(key);
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      return number<T>(v, where + key);
    } else if constexpr (IsNumberVector<T>::value) {
      T out;
      if (!v.is_array()) problem = where + key + " has the wrong type";
      for (size_t i = 0; problem.empty() && i < v.size(); ++i)
        out.push_back(number<typename T::value_type>(v[i], where + key + "[" + std::to_string(i) + "]"));
      return problem.empty() ? out : T{};
    } else {
      try {
        return v.get<T>();
      } catch (const json::exception&) {
        problem = where + key + " has the wrong type";
        return T{};
      }
    }
  }

 private:
  template <class T>
  struct IsNumberVector : std::false_type {};
  template <class U>
  struct IsNumberVector<std::vector<U>> : std::bool_constant<std::is_arithmetic_v<U> && !std::is_same_v<U, bool>> {};

  template <class T>
  T number(const json& v, const std::string& what) {
    if (!v.is_number()) {
      problem = what + " has the wrong type";
      return T{};
    }
    const std::optional<T> x = jsonNumber<T>(v);
    if (!x) problem = what + " is out of range" + (std::is_integral_v<T> ? " or not a whole number" : "");
    return x.value_or(T{});
  }
};

// One lods[] entry.
AssetLod readLod(Reader& r, const json& lj, const std::string& where) {
  AssetLod l;
  l.index = r.get<int>(lj, "index", where);
  l.mesh = r.get<std::string>(lj, "mesh", where);
  l.triangles = r.get<size_t>(lj, "triangles", where);
  l.vertices = r.get<size_t>(lj, "vertices", where);
  l.target = r.get<size_t>(lj, "target_triangles", where);
  l.hausdorff = r.get<double>(lj, "hausdorff", where);
  l.error = r.get<double>(lj, "error", where);
  l.switch_size_px = r.get<double>(lj, "switch_size_px", where);
  const json atlas = r.get<json>(lj, "atlas", where);
  if (r.problem.empty() && !atlas.is_null()) {
    AtlasStats a;
    a.width = r.get<int>(atlas, "width", where + "atlas.");
    a.height = r.get<int>(atlas, "height", where + "atlas.");
    a.texel_size = r.get<double>(atlas, "texel_size", where + "atlas.");
    a.capped = r.get<bool>(atlas, "capped", where + "atlas.");
    a.charts = r.get<size_t>(atlas, "charts", where + "atlas.");
    a.charts_split = r.get<size_t>(atlas, "charts_split", where + "atlas.");
    a.lscm_fallbacks = r.get<size_t>(atlas, "lscm_fallbacks", where + "atlas.");
    a.packing_efficiency = r.get<double>(atlas, "packing_efficiency", where + "atlas.");
    a.worst_stretch = r.get<double>(atlas, "worst_stretch", where + "atlas.");
    l.gutter = r.get<int>(atlas, "gutter", where + "atlas.");
    l.atlas = a;
  }
  for (const json& e : r.get<json>(lj, "maps", where)) {
    MapEntry entry{r.get<std::string>(e, "name", where + "maps[]."),
                   r.get<std::string>(e, "file", where + "maps[]."),
                   r.get<std::vector<std::string>>(e, "channels", where + "maps[]."),
                   {},
                   r.get<int>(e, "levels", where + "maps[]."),
                   {},
                   {}};
    entry.measured = optionalField(e, "measured");
    entry.threshold = optionalField(e, "threshold");
    if (r.problem.empty() && !isPlainFileName(entry.file))
      r.problem = where + "maps[].file must be a file name inside the asset";
    // precision: one name for every channel, or one per channel.
    const json precision = r.get<json>(e, "precision", where + "maps[].");
    const auto parse = [](const json& p) {
      return p.is_string() ? parsePrecision(p.get<std::string>()) : std::nullopt;
    };
    if (const std::optional<Precision> all = parse(precision)) {
      entry.precision.assign(entry.channels.size(), *all);
    } else if (precision.is_array() && precision.size() == entry.channels.size() &&
               std::all_of(precision.begin(), precision.end(), [&](const json& p) { return parse(p).has_value(); })) {
      for (const json& p : precision) entry.precision.push_back(*parse(p));
    } else if (r.problem.empty()) {
      r.problem =
          where + "maps[].precision must be \"unorm8\", \"snorm8\", \"half\", \"float\" or one of them per channel";
    }
    l.maps.push_back(std::move(entry));
  }
  for (const json& s : r.get<json>(lj, "skipped", where)) {
    SkippedMap k{r.get<std::string>(s, "map", where + "skipped[]."),
                 r.get<std::string>(s, "reason", where + "skipped[]."),
                 {},
                 {}};
    k.measured = optionalField(s, "measured");
    k.threshold = optionalField(s, "threshold");
    l.skipped.push_back(std::move(k));
  }
  // Since the map budget (absent from older manifests, null: no limit).
  if (lj.is_object() && lj.contains("max_map_bytes") && !lj["max_map_bytes"].is_null()) {
    l.max_map_bytes = r.get<uint64_t>(lj, "max_map_bytes", where);
    if (r.problem.empty() && l.max_map_bytes == 0) r.problem = where + "max_map_bytes must be null or at least 1";
  }
  if (lj.is_object() && lj.contains("budget_texel_scale")) {
    l.budget_texel_scale = r.get<double>(lj, "budget_texel_scale", where);
    if (r.problem.empty() && !(l.budget_texel_scale >= 1 && std::isfinite(l.budget_texel_scale)))
      r.problem = where + "budget_texel_scale must be at least 1";
  }
  if (lj.contains("bake") && lj["bake"].is_object()) {
    const json& b = lj["bake"];
    l.bake = BakeStats{r.get<size_t>(b, "samples", where + "bake."), r.get<size_t>(b, "misses", where + "bake."),
                       r.get<size_t>(b, "rays", where + "bake."), r.get<double>(b, "seconds", where + "bake.")};
  }
  if (r.problem.empty() && !isPlainFileName(l.mesh)) r.problem = where + "mesh must be a file name inside the asset";
  return l;
}

Material readMaterial(Reader& r, const json& material, const std::string& where) {
  Material m;
  const auto color = r.get<std::vector<float>>(material, "base_color", where);
  if (r.problem.empty() && color.size() != 3) r.problem = where + "base_color needs three numbers";
  if (color.size() == 3) m.base_color = glm::vec3(color[0], color[1], color[2]);
  m.roughness = r.get<float>(material, "roughness", where);
  m.metallic = r.get<float>(material, "metallic", where);
  return m;
}

// A material's "normal_map": {"file", "scale"}, absent in assets without one.
std::optional<AssetManifest::NormalMapFile> readNormalMap(Reader& r, const json& material, const std::string& where) {
  if (!material.is_object() || !material.contains("normal_map")) return std::nullopt;
  const json map = r.get<json>(material, "normal_map", where);
  AssetManifest::NormalMapFile f;
  f.file = r.get<std::string>(map, "file", where + "normal_map.");
  f.scale = r.get<float>(map, "scale", where + "normal_map.");
  if (r.problem.empty() &&
      (f.file.empty() || f.file.find('/') != std::string::npos || f.file.find("..") != std::string::npos))
    r.problem = where + "normal_map.file must be a file name inside the asset";
  if (r.problem.empty() && !(f.scale > 0 && f.scale <= 100)) r.problem = where + "normal_map.scale must be in (0, 100]";
  return f;
}

// A material's "roughness_map" and "metallic_map": {"file", "channel"}, each absent in
// assets without one.
AssetManifest::MaterialMapFiles readMaterialMaps(Reader& r, const json& material, const std::string& where) {
  AssetManifest::MaterialMapFiles out;
  auto one = [&](const char* key) -> std::optional<AssetManifest::TextureChannel> {
    if (!material.is_object() || !material.contains(key)) return std::nullopt;
    const json map = r.get<json>(material, key, where);
    AssetManifest::TextureChannel t;
    t.file = r.get<std::string>(map, "file", where + key + ".");
    t.channel = r.get<int>(map, "channel", where + key + ".");
    if (r.problem.empty() &&
        (t.file.empty() || t.file.find('/') != std::string::npos || t.file.find("..") != std::string::npos))
      r.problem = where + key + ".file must be a file name inside the asset";
    if (r.problem.empty() && !(t.channel >= 0 && t.channel <= 2))
      r.problem = where + key + ".channel must be 0, 1 or 2";
    return t;
  };
  out.roughness = one("roughness_map");
  out.metallic = one("metallic_map");
  return out;
}

bool isSha256Hex(const std::string& s) {
  return s.size() == 64 &&
         std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

// The range checks of one material (the command line's and the readers' ranges).
std::string materialProblem(const Material& m, const std::string& where) {
  for (int c = 0; c < 3; ++c)
    if (!(m.base_color[c] >= 0 && m.base_color[c] <= 1))
      return where + "base_color[" + std::to_string(c) + "] (" + numberText(m.base_color[c]) + ") is not in [0, 1]";
  if (!(m.roughness >= Material::kMinRoughness && m.roughness <= 1))
    return where + "roughness (" + numberText(m.roughness) + ") is not in [" + numberText(Material::kMinRoughness) +
           ", 1]";
  if (!(m.metallic >= 0 && m.metallic <= 1))
    return where + "metallic (" + numberText(m.metallic) + ") is not in [0, 1]";
  return {};
}

// One coarse LOD's atlas, maps and skipped maps.
std::string lodMapsProblem(const AssetManifest& m, const AssetLod& l, const std::string& where,
                           std::vector<std::string>& files) {
  if (l.atlas) {
    const AtlasStats& a = *l.atlas;
    for (const auto& [key, side] : {std::pair<const char*, int>{"width", a.width}, {"height", a.height}})
      if (!(side >= 4 && side <= kMaxAtlasSide && side % 4 == 0))
        return where + "atlas." + key + " (" + std::to_string(side) + ") must be a multiple of 4 in [4, " +
               std::to_string(kMaxAtlasSide) + "]";
    if (!(a.texel_size > 0 && std::isfinite(a.texel_size))) return where + "atlas.texel_size must be positive";
    if (!(a.packing_efficiency >= 0 && a.packing_efficiency <= 1))
      return where + "atlas.packing_efficiency must be in [0, 1]";
    if (!(a.worst_stretch > 0 && std::isfinite(a.worst_stretch))) return where + "atlas.worst_stretch must be positive";
    if (a.charts == 0) return where + "atlas.charts must be at least 1";
    if (!(l.gutter >= 0 && l.gutter <= 64)) return where + "atlas.gutter must be in [0, 64]";
  }
  if (!l.maps.empty() && !l.atlas) return where + "maps needs an atlas (the level has none)";
  if (!l.maps.empty() && !m.bake) return where + "maps needs the bake record (the manifest has none)";
  const int azimuths = m.bake ? m.bake->horizon_azimuths : kDefaultHorizonAzimuths;
  MapSet seen = MapSet::none();
  for (size_t k = 0; k < l.maps.size(); ++k) {
    const MapEntry& e = l.maps[k];
    const std::string at = where + "maps[" + std::to_string(k) + "].";
    const std::optional<MapKind> kind = parseMapName(e.name);
    if (!kind) return at + "name '" + validUtf8(e.name) + "' is not a map aplod knows";
    if (seen.has(*kind)) return at + "name: " + e.name + " is listed twice";
    seen.set(*kind, true);
    const bool stored = e.channels == storedChannelNames(*kind, azimuths);
    const bool linear = *kind == MapKind::NormalMoments && e.channels == channelNames(*kind);  // the older form
    if (!stored && !linear)
      return at + "channels are not " + e.name + "'s (" + std::to_string(channelCount(*kind, azimuths)) +
             " channels, as docs/asset-format.md lists them)";
    const int levels = mipLevelCount(l.atlas->width, l.atlas->height);
    if (e.levels != levels)
      return at + "levels (" + std::to_string(e.levels) + ") must be " + std::to_string(levels) +
             ", the MIP levels of a " + std::to_string(l.atlas->width) + " x " + std::to_string(l.atlas->height) +
             " atlas";
    files.push_back(e.file);
  }
  for (size_t k = 0; k < l.skipped.size(); ++k) {
    const std::optional<MapKind> kind = parseMapName(l.skipped[k].map);
    const std::string at = where + "skipped[" + std::to_string(k) + "].map";
    if (!kind) return at + " '" + validUtf8(l.skipped[k].map) + "' is not a map aplod knows";
    if (seen.has(*kind)) return at + ": " + l.skipped[k].map + " is listed as baked and as skipped";
    seen.set(*kind, true);
  }
  if (l.bake && l.bake->misses > l.bake->samples) return where + "bake.misses must not exceed bake.samples";
  if (l.bake && !(l.bake->seconds >= 0)) return where + "bake.seconds must not be negative";
  return {};
}

}  // namespace

std::string manifestProblem(const AssetManifest& m) {
  if (!m.source.sha256.empty() && !isSha256Hex(m.source.sha256))
    return "source.sha256 must be 64 lower-case hex digits";
  if (m.source.triangles == 0) return "source.triangles must be at least 1";
  if (!(m.source.scale > 0 && std::isfinite(m.source.scale))) return "source.scale must be positive";
  if (auto p = materialProblem(m.material, "material."); !p.empty()) return p;
  for (size_t i = 0; i < m.materials.size(); ++i)
    if (auto p = materialProblem(m.materials[i].material, "materials[" + std::to_string(i) + "]."); !p.empty())
      return p;
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(m.sphere.center[c])) return "bounding_sphere.center must be three finite numbers";
  if (!(m.sphere.radius > 0 && std::isfinite(m.sphere.radius)))
    return "bounding_sphere.radius (" + numberText(m.sphere.radius) + ") must be positive";
  if (!(m.pixel_error >= 0.01 && m.pixel_error <= 100))
    return "pixel_error (" + numberText(m.pixel_error) + ") must be in [0.01, 100], as --pixel-error";
  if (m.bake) {
    const BakeParameters& b = *m.bake;
    if (!(b.samples >= 1 && b.samples <= 16)) return "bake.samples must be in [1, 16], as --samples";
    if (!(b.horizon_azimuths >= 1 && b.horizon_azimuths <= 32))
      return "bake.horizon_azimuths must be in [1, 32], as --horizon-azimuths";
    if (!(b.horizon_samples >= 1 && b.horizon_samples <= 256))
      return "bake.horizon_samples must be in [1, 256], as --horizon-samples";
    if (!(b.horizon_steps >= 1 && b.horizon_steps <= 4096)) return "bake.horizon_steps must be in [1, 4096]";
    if (!(b.cage > 0 && std::isfinite(b.cage))) return "bake.cage must be positive";
    if (!(b.horizon_radius > 0 && std::isfinite(b.horizon_radius))) return "bake.horizon_radius must be positive";
    if (!(b.threshold >= 0 && std::isfinite(b.threshold))) return "bake.threshold must not be negative";
  }
  // The levels: the full mesh first, then coarser ones, each used below a smaller size.
  std::vector<std::string> files;
  for (size_t i = 0; i < m.lods.size(); ++i) {
    const AssetLod& l = m.lods[i];
    const std::string where = "lods[" + std::to_string(i) + "].";
    if (l.index != static_cast<int>(i)) return where + "index is " + std::to_string(l.index) + ", not its position";
    if (l.triangles == 0) return where + "triangles must be at least 1";
    if (l.vertices < 3) return where + "vertices must be at least 3";
    if (!(l.hausdorff >= 0 && std::isfinite(l.hausdorff))) return where + "hausdorff must not be negative";
    if (!(l.error >= 0 && std::isfinite(l.error))) return where + "error must not be negative";
    if (!(l.switch_size_px > 0 && l.switch_size_px <= kExactSwitchSize))
      return where + "switch_size_px (" + numberText(l.switch_size_px) + ") must be in (0, " +
             numberText(kExactSwitchSize) + "]";
    if (i == 0) {
      if (l.error != 0 || l.hausdorff != 0) return where + "error and hausdorff must be 0 (it is the full mesh)";
      if (l.switch_size_px != kExactSwitchSize)
        return where + "switch_size_px must be " + numberText(kExactSwitchSize) + " (it is the full mesh)";
      if (l.atlas || !l.maps.empty()) return where + "atlas must be null and maps empty (it is the full mesh)";
    } else {
      const AssetLod& finer = m.lods[i - 1];
      if (l.triangles > finer.triangles)
        return where + "triangles (" + std::to_string(l.triangles) + ") exceed the finer level's (" +
               std::to_string(finer.triangles) + "): the levels must not grow";
      if (l.error < finer.error)
        return where + "error (" + numberText(l.error) + ") is below the finer level's (" + numberText(finer.error) +
               "): the levels' errors must not decrease";
      if (l.switch_size_px > finer.switch_size_px)
        return where + "switch_size_px (" + numberText(l.switch_size_px) + ") is above the finer level's (" +
               numberText(finer.switch_size_px) + "): the levels' switch sizes must not increase";
    }
    if (auto p = lodMapsProblem(m, l, where, files); !p.empty()) return p;
    files.push_back(l.mesh);
  }
  std::sort(files.begin(), files.end());
  if (const auto twice = std::adjacent_find(files.begin(), files.end()); twice != files.end())
    return "lods name the file " + validUtf8(*twice) + " twice (each level's mesh and maps are files of their own)";
  if (std::binary_search(files.begin(), files.end(), "manifest.json"))
    return "lods name manifest.json as one of their files";
  return {};
}

std::string manifestToJson(const AssetManifest& m) {
  json j;
  j["format"] = "aplod";
  j["version"] = m.version;
  j["generator"] = m.generator;
  if (!m.build_options.empty()) {
    json options = json::array();
    for (const std::string& o : m.build_options) options.push_back(validUtf8(o));
    j["build_options"] = options;
  }
  j["source"] = {{"path", validUtf8(m.source.path)}, {"sha256", m.source.sha256},     {"triangles", m.source.triangles},
                 {"vertices", m.source.vertices},    {"up", upAxisName(m.source.up)}, {"scale", m.source.scale}};
  auto materialJson = [](const Material& material) {
    return json{{"base_color", {material.base_color.x, material.base_color.y, material.base_color.z}},
                {"roughness", material.roughness},
                {"metallic", material.metallic}};
  };
  auto addNormalMap = [](json& material, const std::optional<AssetManifest::NormalMapFile>& map) {
    if (map) material["normal_map"] = {{"file", map->file}, {"scale", map->scale}};
  };
  auto addMaterialMaps = [](json& material, const AssetManifest::MaterialMapFiles& maps) {
    if (maps.roughness)
      material["roughness_map"] = {{"file", maps.roughness->file}, {"channel", maps.roughness->channel}};
    if (maps.metallic) material["metallic_map"] = {{"file", maps.metallic->file}, {"channel", maps.metallic->channel}};
  };
  j["material"] = materialJson(m.material);
  addNormalMap(j["material"], m.normal_map);
  addMaterialMaps(j["material"], m.material_maps);
  if (!m.materials.empty()) {
    j["materials"] = json::array();
    for (const AssetManifest::FaceMaterial& f : m.materials) {
      json one = materialJson(f.material);
      one["name"] = f.name;
      addNormalMap(one, f.normal_map);
      addMaterialMaps(one, f.maps);
      j["materials"].push_back(std::move(one));
    }
  }
  j["bounding_sphere"] = {{"center", {m.sphere.center.x, m.sphere.center.y, m.sphere.center.z}},
                          {"radius", m.sphere.radius}};
  j["pixel_error"] = m.pixel_error;
  j["switch_sizes"] = m.switch_sizes_given ? "given" : "measured";
  j["simplifier"] = m.simplifier;
  j["hausdorff_samples"] = m.hausdorff_samples;
  j["chain_stopped"] = m.chain_stopped;
  j["bake"] = m.bake ? json{{"samples", m.bake->samples},
                            {"horizon_azimuths", m.bake->horizon_azimuths},
                            {"horizon_samples", m.bake->horizon_samples},
                            {"horizon_steps", m.bake->horizon_steps},
                            {"cage", m.bake->cage},
                            {"horizon_radius", m.bake->horizon_radius},
                            {"selection", m.bake->selection},
                            {"threshold", m.bake->threshold}}
                     : json(nullptr);
  j["lods"] = json::array();
  for (const AssetLod& l : m.lods) {
    json lod = {{"index", l.index},
                {"mesh", l.mesh},
                {"triangles", l.triangles},
                {"vertices", l.vertices},
                {"target_triangles", l.target},
                {"hausdorff", l.hausdorff},
                {"error", l.error},
                {"switch_size_px", l.switch_size_px},
                {"atlas", l.atlas ? atlasJson(*l.atlas, l.gutter) : json(nullptr)},
                {"maps", json::array()},
                {"skipped", json::array()}};
    for (const MapEntry& e : l.maps)
      lod["maps"].push_back({{"name", e.name},
                             {"file", e.file},
                             {"channels", e.channels},
                             {"precision", precisionJson(e.precision)},
                             {"levels", e.levels},
                             {"measured", optionalNumber(e.measured)},
                             {"threshold", optionalNumber(e.threshold)}});
    for (const SkippedMap& s : l.skipped)
      lod["skipped"].push_back({{"map", s.map},
                                {"reason", s.reason},
                                {"measured", optionalNumber(s.measured)},
                                {"threshold", optionalNumber(s.threshold)}});
    lod["max_map_bytes"] = l.max_map_bytes > 0 ? json(l.max_map_bytes) : json(nullptr);
    lod["budget_texel_scale"] = l.budget_texel_scale;
    lod["bytes_per_texel"] = l.bytesPerTexel();
    lod["map_gpu_bytes"] = l.mapGpuBytes();  // derived, for readers: not read back
    lod["mesh_gpu_bytes"] = l.meshGpuBytes();
    lod["bake"] = l.bake ? json{{"samples", l.bake->samples},
                                {"misses", l.bake->misses},
                                {"rays", l.bake->rays},
                                {"seconds", l.bake->seconds}}
                         : json(nullptr);
    j["lods"].push_back(std::move(lod));
  }
  if (!m.files.empty()) {
    json files = json::object();
    for (const auto& [name, record] : m.files) files[name] = {{"bytes", record.bytes}, {"sha256", record.sha256}};
    j["files"] = std::move(files);
  }
  // Every other string is aplod's or a name from an input file (a material's): any byte
  // that is not UTF-8 there becomes U+FFFD rather than an exception.
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

Result<AssetManifest> manifestFromJson(const std::string& text, const std::string& path) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return fileError(path, "not a JSON object");
  if (!j.contains("format") || j["format"] != "aplod")
    return fileError(path, "not an aplod manifest (\"format\" is not \"aplod\")");
  Reader r{path, ""};
  AssetManifest m;
  m.version = r.get<int>(j, "version", "");
  if (r.problem.empty() && m.version != kAssetVersion)
    return fileError(path, "manifest version " + std::to_string(m.version) + " (this aplod reads version " +
                               std::to_string(kAssetVersion) + ")");
  m.generator = r.get<std::string>(j, "generator", "");
  // Absent in assets written before it.
  if (j.contains("build_options")) {
    const json& options = j["build_options"];
    if (!options.is_array() && r.problem.empty()) r.problem = "build_options must be an array of strings";
    for (const json& o : options.is_array() ? options : json::array()) {
      if (!o.is_string()) {
        if (r.problem.empty()) r.problem = "build_options must be an array of strings";
        break;
      }
      m.build_options.push_back(o.get<std::string>());
    }
  }
  const json source = r.get<json>(j, "source", "");
  m.source.path = r.get<std::string>(source, "path", "source.");
  m.source.sha256 = r.get<std::string>(source, "sha256", "source.");
  m.source.triangles = r.get<size_t>(source, "triangles", "source.");
  m.source.vertices = r.get<size_t>(source, "vertices", "source.");
  // Absent in the assets of aplod before the up axis (which read every file +Z up).
  if (source.is_object() && source.contains("up")) {
    const std::string up = r.get<std::string>(source, "up", "source.");
    if (up != "y" && up != "z" && r.problem.empty()) r.problem = "source.up must be \"y\" or \"z\"";
    m.source.up = up == "y" ? UpAxis::Y : UpAxis::Z;
  }
  if (source.is_object() && source.contains("scale")) {
    m.source.scale = r.get<double>(source, "scale", "source.");
    if (!(m.source.scale > 0) && r.problem.empty()) r.problem = "source.scale must be positive";
  }
  m.material = readMaterial(r, r.get<json>(j, "material", ""), "material.");
  m.normal_map = readNormalMap(r, r.get<json>(j, "material", ""), "material.");
  m.material_maps = readMaterialMaps(r, r.get<json>(j, "material", ""), "material.");
  if (j.contains("materials")) {
    const json& list = j["materials"];
    if (!list.is_array() && r.problem.empty()) r.problem = "materials is not an array";
    for (size_t i = 0; r.problem.empty() && i < list.size(); ++i) {
      const std::string where = "materials[" + std::to_string(i) + "].";
      m.materials.push_back({r.get<std::string>(list[i], "name", where), readMaterial(r, list[i], where),
                             readNormalMap(r, list[i], where), readMaterialMaps(r, list[i], where)});
    }
  }
  const json sphere = r.get<json>(j, "bounding_sphere", "");
  const auto center = r.get<std::vector<double>>(sphere, "center", "bounding_sphere.");
  if (r.problem.empty() && center.size() != 3) r.problem = "bounding_sphere.center needs three numbers";
  if (center.size() == 3) m.sphere.center = glm::dvec3(center[0], center[1], center[2]);
  m.sphere.radius = r.get<double>(sphere, "radius", "bounding_sphere.");
  m.pixel_error = r.get<double>(j, "pixel_error", "");
  if (j.contains("switch_sizes")) {  // absent before --switch-sizes: measured
    const std::string how = r.get<std::string>(j, "switch_sizes", "");
    if (how != "given" && how != "measured" && r.problem.empty())
      r.problem = "switch_sizes must be \"given\" or \"measured\"";
    m.switch_sizes_given = how == "given";
  }
  m.simplifier = r.get<std::string>(j, "simplifier", "");
  m.hausdorff_samples = r.get<size_t>(j, "hausdorff_samples", "");
  m.chain_stopped = r.get<std::string>(j, "chain_stopped", "");
  if (j.contains("bake") && j["bake"].is_object()) {
    const json& b = j["bake"];
    m.bake = BakeParameters{r.get<int>(b, "samples", "bake."),           r.get<int>(b, "horizon_azimuths", "bake."),
                            r.get<int>(b, "horizon_samples", "bake."),   r.get<int>(b, "horizon_steps", "bake."),
                            r.get<double>(b, "cage", "bake."),           r.get<double>(b, "horizon_radius", "bake."),
                            r.get<std::string>(b, "selection", "bake."), r.get<double>(b, "threshold", "bake.")};
  }
  const json lods = r.get<json>(j, "lods", "");
  if (r.problem.empty() && (!lods.is_array() || lods.empty())) r.problem = "lods must be a non-empty array";
  for (size_t i = 0; r.problem.empty() && i < lods.size(); ++i)
    m.lods.push_back(readLod(r, lods[i], "lods[" + std::to_string(i) + "]."));
  if (r.problem.empty() && j.contains("files")) {
    const json& files = j["files"];
    if (!files.is_object()) r.problem = "files must be an object of file names";
    for (auto it = files.begin(); r.problem.empty() && it != files.end(); ++it) {
      const std::string where = "files[\"" + validUtf8(it.key()) + "\"].";
      AssetManifest::FileRecord record{r.get<uint64_t>(it.value(), "bytes", where),
                                       r.get<std::string>(it.value(), "sha256", where)};
      if (r.problem.empty() && !isSha256Hex(record.sha256))
        r.problem = where + "sha256 must be 64 lower-case hex digits";
      if (r.problem.empty() && !isPlainFileName(it.key()))
        r.problem = "files names '" + validUtf8(it.key()) + "', which is not a file name inside the asset";
      m.files[it.key()] = std::move(record);
    }
  }
  if (r.problem.empty()) r.problem = manifestProblem(m);
  if (!r.problem.empty()) return fileError(path, r.problem);
  return m;
}

uint64_t AssetLod::mapGpuBytes() const {
  if (!atlas) return 0;
  uint64_t bytes = 0;
  for (const MapEntry& e : maps) {
    const uint64_t texel = static_cast<uint64_t>(aplod::bytesPerTexel(e.precision));
    for (int i = 0; i < e.levels; ++i)
      bytes += texel * uint64_t(std::max(1, atlas->width >> i)) * uint64_t(std::max(1, atlas->height >> i));
  }
  return bytes;
}

uint64_t AssetLod::mapFloatBytes() const {
  if (!atlas) return 0;
  uint64_t bytes = 0;
  for (const MapEntry& e : maps) bytes += 4 * uint64_t(e.channels.size()) * mipChainTexels(atlas->width, atlas->height);
  return bytes;
}

size_t AssetLod::bytesPerTexel() const {
  size_t bytes = 0;
  for (const MapEntry& e : maps) bytes += static_cast<size_t>(aplod::bytesPerTexel(e.precision));
  return bytes;
}

LodBakeReach lodBakeReach(const AssetManifest& manifest, size_t lod, double diagonal) {
  if (!manifest.bake || lod >= manifest.lods.size()) return {};
  const double e = lodErrorScale(manifest.lods[lod].error, diagonal);
  return {manifest.bake->cage * e, manifest.bake->horizon_radius * e};
}

}  // namespace aplod
