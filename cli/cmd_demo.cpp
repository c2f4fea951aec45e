// aplod demo: end to end. Generates every test surface, writes it, loads it back through
// the same reader and cleaner as user meshes, and checks that nothing changed; loads the
// bundled meshes in data/ and prints their figures; builds assets from two of them and
// runs a short distance sweep of the scan, ending with the report's path.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

#include "cli/cli.h"
#include "cli/mesh_summary.h"
#include "gen/surfaces.h"
#include "pipeline/build.h"
#include "verify/sweep.h"

namespace aplod::cli {

namespace {

namespace fs = std::filesystem;

struct BundledMesh {
  const char* path;     // under data/
  const char* texture;  // under data/, or null
};

// data/ holds small meshes whose licences allow redistribution (data/README.md).
constexpr BundledMesh kBundled[] = {
    {"spot/spot_triangulated.obj", "spot/spot_texture.png"},
    {"knot/knot.obj", nullptr},
    {"cgal/eight.off", nullptr},
    {"cgal/mesh_with_border.off", nullptr},
    {"cgal/sphere.stl", nullptr},
    {"cgal/colored_tetra.ply", nullptr},
    {"cgal/armadillo-52k.off", nullptr},
};

// What the demo did, for its last line.
struct DemoCounts {
  size_t surfaces = 0, bundled = 0, assets = 0;
  int failures = 0;
};

// Every test surface generated, written, loaded back through the same reader and cleaner
// as user meshes, and checked unchanged; false where it cannot write.
bool demoSurfaces(const fs::path& out_dir, int resolution, DemoCounts& n) {
  std::cout << "generated test surfaces (resolution " << resolution << "), written and read back:\n";
  for (const SurfaceInfo& info : surfaceKinds()) {
    GenOptions options;
    options.resolution = resolution;
    const Mesh generated = generateSurface(info.kind, options);
    const std::string path = (out_dir / (std::string(info.name) + ".ply")).string();
    if (auto written = writePly(generated, path); !written) {
      std::cerr << "aplod demo: " << written.error().message << "\n";
      return false;
    }
    LoadReport report;
    auto loaded = loadMesh(path, {}, &report);
    if (!loaded) {
      std::cerr << "aplod demo: " << loaded.error().message << "\n";
      ++n.failures;
      continue;
    }
    const Topology t = analyzeTopology(loaded.value());
    const bool same =
        loaded.value().positions == generated.positions && loaded.value().triangles == generated.triangles;
    const bool shape_ok = info.closed ? t.closed() && t.components == 1 : t.manifold() && t.boundary_loops == 1;
    n.failures += !same || !shape_ok;
    std::cout << "  " << info.name << std::string(16 - info.name.size(), ' ') << withCommas(generated.triangleCount())
              << " triangles, " << (t.closed() ? "closed" : withCommas(t.boundary_loops) + " boundary loop") << ", "
              << genusText(t) << ", " << (same ? "identical after reload" : "CHANGED on reload")
              << (shape_ok ? "" : ", UNEXPECTED topology") << "  (" << path << ")\n";
    ++n.surfaces;
  }
  return true;
}

// The bundled meshes loaded and described.
void demoBundled(const fs::path& data, DemoCounts& n) {
  std::cout << "\nbundled meshes (" << data.string() << "):\n";
  for (const BundledMesh& b : kBundled) {
    LoadOptions options;
    if (b.texture) options.texture = (data / b.texture).string();
    const std::string path = (data / b.path).string();
    LoadReport report;
    auto mesh = loadMesh(path, options, &report);
    if (!mesh) {
      std::cerr << "aplod demo: " << mesh.error().message << "\n";
      ++n.failures;
      continue;
    }
    const Topology t = analyzeTopology(mesh.value());
    std::cout << "  " << b.path << ": " << report.format << ", " << withCommas(mesh.value().triangleCount())
              << " triangles, " << (t.closed() ? "closed" : withCommas(t.boundary_edges) + " boundary edges") << ", "
              << genusText(t)
              << (mesh.value().texture       ? ", textured"
                  : mesh.value().hasColors() ? ", vertex colours"
                                             : "")
              << "; cleaning: " << cleaningText(report.clean) << "\n";
    ++n.bundled;
  }
}

// Assets from bundled meshes: the LOD chain with its errors, switch sizes, atlases and maps.
void demoAssets(const fs::path& data, const fs::path& out_dir, const std::shared_ptr<EmbreeDevice>& device,
                DemoCounts& n) {
  struct DemoAsset {
    const char* mesh;
    const char* texture;
    const char* name;
    size_t min_triangles;
    std::optional<UpAxis> up;  // none: the format's default
  };
  // The armadillo, a Stanford scan, is +Y up in an OFF file (whose default is +Z).
  for (const DemoAsset& d :
       {DemoAsset{"spot/spot_triangulated.obj", "spot/spot_texture.png", "spot.aplod", 300, std::nullopt},
        DemoAsset{"cgal/armadillo-52k.off", nullptr, "armadillo.aplod", 500, UpAxis::Y}}) {
    BuildOptions build;
    build.mesh = (data / d.mesh).string();
    build.load.up = d.up;
    if (d.texture) build.load.texture = (data / d.texture).string();
    build.output = (out_dir / d.name).string();
    build.force = true;
    build.lod.min_triangles = d.min_triangles;
    build.generator = "aplod " + version();
    std::cout << "\nasset built from " << build.mesh << ":\n";
    build.device = device;
    build.bake_log = [](const std::string& line) { std::cout << "  bake: " << line << "\n"; };
    auto built = buildAsset(build);
    if (!built) {
      std::cerr << "aplod demo: " << built.error().message << "\n";
      ++n.failures;
      continue;
    }
    printAssetReport(build.output, built.value().manifest, std::cout);
    ++n.assets;
    // And as glTF 2.0 binary, which Blender, three.js and the engines load.
    auto asset = readAsset(build.output);
    GltfExportOptions glb;
    glb.output = (out_dir / fs::path(d.name).replace_extension(".glb")).string();
    glb.generator = build.generator;
    auto exported = asset ? exportGltf(asset.value(), glb) : Result<GltfExportSummary>(asset.error());
    if (!exported) {
      std::cerr << "aplod demo: " << exported.error().message << "\n";
      ++n.failures;
      continue;
    }
    std::cout << "  export: " << glb.output << " (" << bytesText(exported.value().bytes) << ")\n";
  }
}

// A short distance sweep of the scan: the full mesh against every variant of its LODs, the
// mean error per size; returns the report's path ("" where the sweep failed).
std::string demoSweep(const fs::path& out_dir, const std::shared_ptr<EmbreeDevice>& device, DemoCounts& n) {
  SweepOptions sweep;
  sweep.asset = (out_dir / "armadillo.aplod").string();
  sweep.out = (out_dir / "armadillo-sweep").string();
  sweep.sizes = {256, 64, 16};
  sweep.views = {{30, 20}, {200, 10}};
  sweep.lights = {{60, 45}};
  sweep.max_res = 256;
  sweep.floor_samples = 8;  // a quick demo: the floor and the converged columns at 8 x 8 and 4 x 4
  sweep.converged = 4;
  std::cout << "\ndistance sweep of " << sweep.asset << " (relative RMSE over the interior pixels):\n";
  sweep.log = [](const std::string& line) { std::cout << "  " << line << "\n"; };
  auto swept = runSweep(device, sweep);
  if (!swept) {
    std::cerr << "aplod demo: " << swept.error().message << "\n";
    ++n.failures;
    return "";
  }
  std::cout << "  size   lod";
  for (Variant v : kSweepVariants) std::cout << "  " << variantId(v) << "    ";
  std::cout << "floor   noise floor\n";
  for (double size : sweep.sizes) {
    std::map<Variant, double> error;
    double noise = 0, floor = 0;
    int lod = 0, count = 0;
    for (const SweepRow& r : swept.value().rows)
      if (r.size_px == size) {
        error[r.variant] += r.rel_rmse_interior / (sweep.views.size() * sweep.lights.size());
        noise += r.noise_floor, floor += r.floor_rmse, lod = r.lod, ++count;
      }
    std::printf("  %4.0f %5d", size, lod);
    for (Variant v : kSweepVariants) std::printf("  %.4f", error[v]);
    std::printf("  %.4f  %.4f\n", count ? floor / count : 0.0, count ? noise / count : 0.0);
  }
  std::cout << "  (floor: the best a pre-filtered LOD could score at 1 ray per pixel, the same pixels shaded by "
               "exact pre-filtering of the full mesh)\n";
  return swept.value().html;
}

}  // namespace

int runDemo(const ParsedArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path out_dir = args.text("out");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "aplod demo: " << out_dir.string() << ": cannot create the folder: " << ec.message() << "\n";
    return kExitFailure;
  }
  DemoCounts n;
  if (!demoSurfaces(out_dir, static_cast<int>(args.integer("resolution")), n)) return kExitFailure;
  const fs::path data = APLOD_DATA_DIR;
  demoBundled(data, n);
  auto device = EmbreeDevice::create(args.threads);
  if (!device) {
    std::cerr << "aplod demo: " << device.error().message << "\n";
    return kExitFailure;
  }
  demoAssets(data, out_dir, device.value(), n);
  const std::string report_path = demoSweep(out_dir, device.value(), n);
  std::cout << "\ndemo: " << n.surfaces << " test surfaces generated and reloaded, " << n.bundled
            << " bundled meshes loaded, " << n.assets << " assets built, " << (report_path.empty() ? "" : "1 sweep, ")
            << n.failures << " problems, files in " << out_dir.string() << ", " << secondsText(secondsSince(start))
            << "\n";
  if (!report_path.empty()) std::cout << report_path << "\n";
  return n.failures ? kExitFailure : kExitOk;
}

}  // namespace aplod::cli
