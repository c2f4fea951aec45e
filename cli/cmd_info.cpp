#include <algorithm>
#include <iostream>
#include <map>

#include "cli/cli.h"
#include "cli/mesh_summary.h"
#include "util/file_io.h"
#include "util/memory.h"

namespace aplod::cli {

Result<LoadOptions> meshLoadOptions(const ParsedArgs& args) {
  LoadOptions options;
  options.texture = args.text("texture");
  MaterialOverrides flags;
  if (args.given("base-color")) flags.base_color = args.vec3("base-color");
  if (args.given("roughness")) flags.roughness = static_cast<float>(args.real("roughness"));
  if (args.given("metallic")) flags.metallic = static_cast<float>(args.real("metallic"));
  MaterialOverrides file;
  if (args.given("material")) {
    auto read = readMaterialFile(args.text("material"));
    if (!read) return read.error();
    file = read.value();
  }
  options.material = flags.over(file);
  if (args.given("up")) options.up = args.text("up") == "y" ? UpAxis::Y : UpAxis::Z;
  options.scale = args.real("scale");
  return options;
}

std::string genusText(const Topology& t) {
  if (t.genus.empty()) return "genus undefined";
  if (t.genus.size() == 1) return t.genus[0] < 0 ? "genus undefined" : "genus " + std::to_string(t.genus[0]);
  std::map<int, size_t> counts;
  for (int g : t.genus) ++counts[g];
  std::string text;
  for (const auto& [g, n] : counts)
    text += (text.empty() ? "" : ", ") + (g < 0 ? std::string("undefined") : "genus " + std::to_string(g)) + " x" +
            withCommas(n);
  return text;
}

std::string cleaningText(const CleanStats& c) {
  const std::pair<size_t, const char*> items[] = {
      {c.polygons_triangulated, "polygons triangulated"},
      {c.normal_seam_splits, "vertices split at normal seams"},
      {c.duplicate_vertices, "duplicate vertices merged"},
      {c.degenerate_faces, "degenerate faces removed"},
      {c.duplicate_faces, "duplicate faces removed"},
      {c.nonmanifold_edges, "non-manifold edges cut"},
      {c.nonmanifold_vertices, "vertex copies made at non-manifold vertices"},
      {c.faces_flipped, "faces flipped to a consistent orientation"},
      {c.nonorientable_components, "non-orientable components"},
      {c.unreferenced_vertices, "unreferenced vertices removed"},
      {c.normals_repaired, "zero normals recomputed"},
  };
  std::string text;
  for (const auto& [n, what] : items)
    if (n) text += (text.empty() ? "" : ", ") + withCommas(n) + " " + what;
  return text.empty() ? "nothing to repair" : text;
}

namespace {

std::string normalMapText(const NormalMap& map) {
  return "normal map " + map.texture->path + " (" + std::to_string(map.texture->width) + "x" +
         std::to_string(map.texture->height) + (map.scale != 1 ? ", scale " + fixed(map.scale, 3) : "") + ")";
}

nlohmann::json normalMapJson(const NormalMap& map) {
  if (!map) return nullptr;
  return {{"path", map.texture->path}, {"scale", map.scale}};
}

std::string attributesText(const Mesh& mesh) {
  std::string text = "positions";
  if (mesh.hasNormals()) text += ", vertex normals";
  if (mesh.hasColors()) text += ", vertex colours";
  if (mesh.hasUvs()) text += ", corner UVs";
  if (mesh.texture && !mesh.hasFaceMaterials())
    text += ", texture " + mesh.texture->path + " (" + std::to_string(mesh.texture->width) + "x" +
            std::to_string(mesh.texture->height) + ")";
  if (mesh.normal_map && !mesh.hasFaceMaterials()) text += ", " + normalMapText(mesh.normal_map);
  return text;
}

}  // namespace

void printMeshReport(const std::string& path, const Mesh& mesh, const LoadReport& r, const Topology& t,
                     std::ostream& out) {
  const Bounds b = computeBounds(mesh.positions);
  const CleanStats& c = r.clean;
  auto row = [&](const char* label, const std::string& text) {
    out << "  " << label << std::string(12 - std::string(label).size(), ' ') << text << "\n";
  };
  out << path << ": " << r.format << ", " << bytesText(r.file_bytes) << "\n";
  row("vertices", withCommas(mesh.vertexCount()) + " (file: " + withCommas(c.file_vertices) + ")");
  row("triangles", withCommas(mesh.triangleCount()) + " (file: " + withCommas(c.file_polygons) + " polygons, " +
                       withCommas(c.file_triangles) + " triangles)");
  row("up",
      std::string(r.up == UpAxis::Y ? "+Y, turned to aplod's +Z" : "+Z, as aplod") +
          (r.up_given ? " (--up)" : " (the default for " + r.format.substr(0, r.format.find(' ')) + "; --up sets it)"));
  row("bounds", "min " + vec3Text(b.min, 4) + " max " + vec3Text(b.max, 4) + ", diagonal " + fixed(b.diagonal(), 4));
  row("attributes", attributesText(mesh));
  row("topology", withCommas(t.components) + (t.components == 1 ? " component" : " components") + " (" +
                      withCommas(t.closed_components) + " closed), " + (t.manifold() ? "manifold" : "non-manifold") +
                      ", " + (t.oriented() ? "consistently oriented" : "not consistently oriented") + ", " +
                      genusText(t) + ", Euler characteristic " + std::to_string(t.euler));
  row("edges", withCommas(t.edges) + ", " + withCommas(t.boundary_edges) + " on the boundary in " +
                   withCommas(t.boundary_loops) + (t.boundary_loops == 1 ? " loop" : " loops") +
                   (t.nonmanifold_edges ? ", " + withCommas(t.nonmanifold_edges) + " non-manifold" : ""));
  if (t.nonmanifold_vertices) row("", withCommas(t.nonmanifold_vertices) + " non-manifold vertices");
  row("seams", withCommas(t.seam_vertices) + " vertices share their position with another");
  row("cleaning", cleaningText(c));
  auto materialText = [](const Material& m, bool coloured) {
    return "base colour " + vec3Text(m.base_color) + (coloured ? " (unused: the mesh is coloured)" : "") +
           ", roughness " + fixed(m.roughness, 3) + ", metallic " + fixed(m.metallic, 3);
  };
  if (!mesh.hasFaceMaterials()) {
    row("material", materialText(mesh.material, mesh.hasColors() || mesh.texture));
  } else {
    std::vector<size_t> faces(mesh.materials.size(), 0);
    for (uint32_t f : mesh.face_materials) ++faces[f];
    row("materials", std::to_string(mesh.materials.size()) + ", each face its own; the coarse LODs' maps merge them");
    constexpr size_t kListed = 8;  // the rest are in --json
    for (size_t k = 0; k < std::min(kListed, mesh.materials.size()); ++k) {
      const SurfaceMaterial& s = mesh.materials[k];
      row("", "'" + s.name + "': " + withCommas(faces[k]) + " faces, " +
                  (s.texture ? "texture " + s.texture->path + " (" + std::to_string(s.texture->width) + "x" +
                                   std::to_string(s.texture->height) + "), roughness " +
                                   fixed(s.material.roughness, 3) + ", metallic " + fixed(s.material.metallic, 3)
                             : materialText(s.material, mesh.hasColors())) +
                  (s.normal_map ? ", " + normalMapText(s.normal_map) : ""));
    }
    if (mesh.materials.size() > kListed)
      row("", "and " + std::to_string(mesh.materials.size() - kListed) + " more (--json lists them all)");
  }
  for (const std::string& w : r.warnings) row("warning", w);
}

nlohmann::json meshReportJson(const std::string& path, const Mesh& mesh, const LoadReport& r, const Topology& t) {
  const Bounds b = computeBounds(mesh.positions);
  const CleanStats& c = r.clean;
  nlohmann::json j;
  j["file"] = path;
  j["format"] = r.format;
  j["bytes"] = r.file_bytes;
  j["vertices"] = mesh.vertexCount();
  j["triangles"] = mesh.triangleCount();
  j["file_vertices"] = c.file_vertices;
  j["file_polygons"] = c.file_polygons;
  j["file_triangles"] = c.file_triangles;
  j["up"] = upAxisName(r.up);
  j["bounds"] = {
      {"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}, {"diagonal", b.diagonal()}};
  j["attributes"] = {{"normals", mesh.hasNormals()},
                     {"colors", mesh.hasColors()},
                     {"uvs", mesh.hasUvs()},
                     {"texture", mesh.texture ? nlohmann::json(mesh.texture->path) : nlohmann::json(nullptr)},
                     {"normal_map", normalMapJson(mesh.normal_map)}};
  j["topology"] = {{"vertices", t.vertices},
                   {"edges", t.edges},
                   {"faces", t.faces},
                   {"boundary_edges", t.boundary_edges},
                   {"boundary_loops", t.boundary_loops},
                   {"nonmanifold_edges", t.nonmanifold_edges},
                   {"nonmanifold_vertices", t.nonmanifold_vertices},
                   {"seam_vertices", t.seam_vertices},
                   {"components", t.components},
                   {"closed_components", t.closed_components},
                   {"misoriented_edges", t.misoriented_edges},
                   {"manifold", t.manifold()},
                   {"closed", t.closed()},
                   {"euler", t.euler},
                   {"genus", t.genus}};
  j["cleaning"] = {{"polygons_triangulated", c.polygons_triangulated},
                   {"normal_seam_splits", c.normal_seam_splits},
                   {"duplicate_vertices", c.duplicate_vertices},
                   {"degenerate_faces", c.degenerate_faces},
                   {"duplicate_faces", c.duplicate_faces},
                   {"nonmanifold_edges", c.nonmanifold_edges},
                   {"nonmanifold_vertices", c.nonmanifold_vertices},
                   {"faces_flipped", c.faces_flipped},
                   {"nonorientable_components", c.nonorientable_components},
                   {"unreferenced_vertices", c.unreferenced_vertices},
                   {"normals_repaired", c.normals_repaired}};
  const Material& m = mesh.material;
  j["material"] = {{"base_color", {m.base_color.x, m.base_color.y, m.base_color.z}},
                   {"roughness", m.roughness},
                   {"metallic", m.metallic}};
  j["materials"] = nlohmann::json::array();  // empty where every face has the main material
  for (size_t k = 0; k < mesh.materials.size(); ++k) {
    const SurfaceMaterial& s = mesh.materials[k];
    j["materials"].push_back(
        {{"name", s.name},
         {"faces", std::count(mesh.face_materials.begin(), mesh.face_materials.end(), uint32_t(k))},
         {"texture", s.texture ? nlohmann::json(s.texture->path) : nlohmann::json(nullptr)},
         {"normal_map", normalMapJson(s.normal_map)},
         {"base_color", {s.material.base_color.x, s.material.base_color.y, s.material.base_color.z}},
         {"roughness", s.material.roughness},
         {"metallic", s.material.metallic}});
  }
  j["warnings"] = r.warnings;
  return j;
}

void printAssetReport(const std::string& folder, const AssetManifest& m, std::ostream& out) {
  out << folder << ": aplod asset, version " << m.version << ", written by " << m.generator << "\n";
  out << "  source      " << m.source.path << " (" << withCommas(m.source.triangles) << " triangles, sha256 "
      << m.source.sha256.substr(0, 16) << "...), read +" << (m.source.up == UpAxis::Y ? "Y" : "Z") << " up"
      << (m.source.scale != 1 ? ", scaled by " + std::to_string(m.source.scale) : std::string()) << "\n";
  if (!m.materials.empty()) {
    out << "  materials   " << m.materials.size() << " on the full mesh:";
    for (const AssetManifest::FaceMaterial& f : m.materials) out << " '" << f.name << "'";
    out << " (the main one below is every coarse LOD's)\n";
  }
  out << "  material    base colour " << vec3Text(m.material.base_color) << ", roughness "
      << fixed(m.material.roughness, 3) << ", metallic " << fixed(m.material.metallic, 3) << "\n";
  out << "  sphere      centre " << vec3Text(glm::vec3(m.sphere.center), 4) << ", radius " << m.sphere.radius << "\n";
  out << "  chain       " << m.simplifier << ", pixel error " << m.pixel_error << ", Hausdorff from "
      << withCommas(m.hausdorff_samples) << " samples per surface; " << m.chain_stopped << "\n";
  for (const AssetLod& l : m.lods) {
    out << "  lod " << l.index << "       " << withCommas(l.triangles) << " triangles, ";
    if (l.index == 0) {
      out << "the full mesh";
    } else {
      out << "Hausdorff " << l.hausdorff << " (" << fixed(100 * l.hausdorff / (2 * m.sphere.radius), 3)
          << "% of the diameter), "
          << "used at " << fixed(l.switch_size_px, 1) << " px and below";
      if (l.atlas)
        out << ", atlas " << l.atlas->width << "x" << l.atlas->height << " (" << l.atlas->charts << " charts, packing "
            << fixed(l.atlas->packing_efficiency, 2) << ", stretch " << fixed(l.atlas->worst_stretch, 2)
            << (l.atlas->capped ? ", capped" : "") << ")";
      std::string maps, skipped;
      for (const MapEntry& e : l.maps) maps += (maps.empty() ? "" : ", ") + e.name;
      for (const SkippedMap& s : l.skipped) skipped += (skipped.empty() ? "" : ", ") + s.map;
      out << "; maps: " << (maps.empty() ? "none" : maps);
      if (!maps.empty())
        out << " (" << l.bytesPerTexel() << " bytes per texel; " << bytesText(l.mapGpuBytes())
            << " with their MIP levels, "
            << fixed(double(l.mapGpuBytes()) / double(std::max<uint64_t>(1, m.lods[0].meshGpuBytes())), 2)
            << "x the full mesh's " << bytesText(m.lods[0].meshGpuBytes()) << " of vertex and index buffers)";
      if (l.max_map_bytes > 0) {
        out << "; maps held to " << bytesText(l.max_map_bytes);
        if (l.budget_texel_scale > 1 && !l.maps.empty())
          out << " (texels " << fixed(l.budget_texel_scale, 2) << "x coarser for it)";
      }
      if (!skipped.empty()) {
        // One reason for all when they share it (an unbaked asset), else see the manifest.
        const bool same = std::all_of(l.skipped.begin(), l.skipped.end(),
                                      [&](const SkippedMap& s) { return s.reason == l.skipped.front().reason; });
        out << "; skipped: " << skipped << (same ? " (" + l.skipped.front().reason + ")" : "");
      }
      if (l.bake && l.bake->misses > 0)
        out << "; " << withCommas(l.bake->misses) << " of " << withCommas(l.bake->samples)
            << " bake samples missed the full mesh";
    }
    out << "\n";
  }
}

int runInfo(const ParsedArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const std::string& path = args.positional[0];
  auto max_memory = parseMemorySize(args.text("max-memory"));
  if (!max_memory) return usageError(findCommand("info"), "--max-memory: " + max_memory.error().message);
  if (isAssetFolder(path)) {
    auto asset = readAsset(path, max_memory.value());
    if (!asset) {
      std::cerr << "aplod info: " << asset.error().message << "\n";
      return kExitFailure;
    }
    const AssetManifest& m = asset.value().manifest;
    if (args.given("json")) {
      if (auto written = writeFileAtomic(args.text("json"), manifestToJson(m)); !written) {
        std::cerr << "aplod info: " << written.error().message << "\n";
        return kExitFailure;
      }
    }
    printAssetReport(path, m, std::cout);
    std::cout << "info: " << path << ": asset of " << m.lods.size() << " LODs (" << withCommas(m.lods.front().triangles)
              << ".." << withCommas(m.lods.back().triangles) << " triangles), " << secondsText(secondsSince(start))
              << "\n";
    return kExitOk;
  }
  auto options = meshLoadOptions(args);
  if (!options) {
    std::cerr << "aplod info: " << options.error().message << "\n";
    return kExitFailure;
  }
  ProgressLine progress("info: loading " + path);
  options.value().progress = progress.callback();
  options.value().max_memory = max_memory.value();
  LoadReport report;
  auto mesh = loadMesh(path, options.value(), &report);
  progress.done();
  if (!mesh) {
    std::cerr << "aplod info: " << mesh.error().message << "\n";
    return kExitFailure;
  }
  const Topology topology = analyzeTopology(mesh.value());
  if (args.given("json")) {
    const std::string json_path = args.text("json");
    if (auto written =
            writeFileAtomic(json_path, meshReportJson(path, mesh.value(), report, topology)
                                               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace) +
                                           "\n");
        !written) {
      std::cerr << "aplod info: " << written.error().message << "\n";
      return kExitFailure;
    }
  }
  printMeshReport(path, mesh.value(), report, topology, std::cout);
  std::cout << "info: " << path << ": " << withCommas(mesh.value().vertexCount()) << " vertices, "
            << withCommas(mesh.value().triangleCount()) << " triangles, " << withCommas(topology.components)
            << (topology.components == 1 ? " component, " : " components, ")
            << (topology.closed() ? "closed" : withCommas(topology.boundary_edges) + " boundary edges") << ", "
            << genusText(topology) << ", " << secondsText(secondsSince(start)) << "\n";
  return kExitOk;
}

}  // namespace aplod::cli
