#include <cmath>
#include <iostream>
#include <optional>

#include "cli/cli.h"
#include "cli/mesh_summary.h"
#include "pipeline/build.h"
#include "util/file_io.h"
#include "util/memory.h"

namespace aplod::cli {

namespace {

// --maps auto|all|LIST into the bake's selection; the bad name, if any.
std::optional<std::string> parseMaps(const std::string& maps, BakeOptions& bake) {
  if (maps == "auto") return std::nullopt;
  if (maps == "all") {
    bake.selection = BakeOptions::Selection::All;
    return std::nullopt;
  }
  bake.selection = BakeOptions::Selection::List;
  bake.list = MapSet::none();
  for (size_t begin = 0; begin <= maps.size();) {
    const size_t end = std::min(maps.find(',', begin), maps.size());
    const std::string name = maps.substr(begin, end - begin);
    const auto kind = parseMapName(name);
    if (!kind) return name;
    bake.list.set(*kind, true);
    begin = end + 1;
  }
  return std::nullopt;
}

// The command's last line: the levels' triangles, the atlases, the time.
void printSummary(const BuildOptions& o, const AssetManifest& m, std::chrono::steady_clock::time_point start) {
  std::string counts;
  for (const AssetLod& l : m.lods) counts += (counts.empty() ? "" : " / ") + withCommas(l.triangles);
  std::string atlases = "no atlases";
  if (m.lods.size() > 1) {
    const AtlasStats& first = *m.lods[1].atlas;
    const AtlasStats& last = *m.lods.back().atlas;
    atlases = "atlases " + std::to_string(first.width) + "x" + std::to_string(first.height) + ".." +
              std::to_string(last.width) + "x" + std::to_string(last.height);
  }
  std::cout << "build: " << (o.mesh.empty() ? m.source.path : o.mesh) << ": " << m.lods.size() << " LODs (" << counts
            << " triangles), " << atlases << ", " << secondsText(secondsSince(start)) << " -> " << o.output << "\n";
}

}  // namespace

std::vector<std::string> buildOptionsRecord(const ParsedArgs& args) {
  // Where the output goes and how fast it is made do not shape the asset (the build is the
  // same on any number of threads).
  return args.canonicalOptions(
      {"output", "glb", "force", "force-delete-extra", "threads", "timings", "max-memory", "help"});
}

int runBuild(const ParsedArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const CommandSpec* command = findCommand("build");
  const std::string stage = args.text("stage");
  BuildOptions o;
  o.stage = stage == "atlas"  ? BuildOptions::Stage::Atlas
            : stage == "bake" ? BuildOptions::Stage::Bake
                              : BuildOptions::Stage::Simplify;
  if (o.stage == BuildOptions::Stage::Simplify && args.positional.empty()) return usageError(command, "missing MESH");
  if (!args.positional.empty()) o.mesh = args.positional[0];
  o.output = args.text("output");
  // -o names the asset folder: a name that reads as glTF would get a folder called x.glb.
  if (namesGltf(o.output))
    return usageError(command, "-o " + o.output + " names the asset folder (NAME.aplod); for glTF use --glb " +
                                   o.output + " beside it, or aplod export");
  GltfExportOptions glb;
  glb.output = args.text("glb");
  if (!glb.output.empty()) {
    if (const auto problem = gltfOptionsFrom(args, glb)) return usageError(command, "--glb " + *problem);
  } else {
    for (const char* option : {"split", "screen", "texture-level", "anisotropy", "ktx2"})
      if (args.given(option)) return usageError(command, std::string("--") + option + " goes with --glb");
  }
  o.force_delete_extra = args.given("force-delete-extra");
  o.force = args.given("force") || o.force_delete_extra;
  o.generator = "aplod " + version();
  o.build_options = buildOptionsRecord(args);
  o.lod.engine = *parseSimplifier(args.text("simplifier"));
  o.lod.ratio = args.real("ratio");
  o.lod.min_triangles = static_cast<size_t>(args.integer("min-triangles"));
  o.lod.levels = static_cast<int>(args.integer("levels"));
  o.pixel_error = args.real("pixel-error");
  // Explicit levels: a decreasing list each, one of --ratios and --triangles.
  auto decreasing = [&](const char* name, double min, double max, const char* what,
                        std::vector<double>& out) -> std::optional<std::string> {
    if (!args.given(name)) return std::nullopt;
    std::string bad;
    const auto values = parseNumberList(args.text(name), min, max, bad);
    if (!values) return "--" + std::string(name) + ": '" + bad + "' is not " + what;
    for (size_t i = 1; i < values->size(); ++i)
      if (!((*values)[i] < (*values)[i - 1])) return "--" + std::string(name) + " must decrease from level to level";
    if (values->size() > 32) return "--" + std::string(name) + ": at most 32 levels";
    out = *values;
    return std::nullopt;
  };
  std::vector<double> ratios, triangles;
  if (auto problem = decreasing("ratios", 1e-9, 1 - 1e-9, "a share of the triangles between 0 and 1", ratios))
    return usageError(command, *problem);
  if (auto problem = decreasing("triangles", 4, 1e12, "a triangle count (4 or more)", triangles))
    return usageError(command, *problem);
  if (auto problem = decreasing("switch-sizes", 0.01, 1e8, "a size in pixels", o.switch_sizes))
    return usageError(command, *problem);
  // One item of a list that may be a number or N% (then `share` and N / 100), within min-max.
  auto numberOrShare = [](const std::string& item, double min, double max, bool& share) -> std::optional<double> {
    share = !item.empty() && item.back() == '%';
    std::string bad;
    const auto value = parseNumberList(share ? item.substr(0, item.size() - 1) : item, min, max, bad);
    if (!value || value->size() != 1) return std::nullopt;
    return share ? value->front() / 100 : value->front();
  };
  // --target-error: increasing errors, each in world units or a share of the diameter (1%).
  if (args.given("target-error")) {
    for (const std::string& item : splitCommas(args.text("target-error"))) {
      bool share = false;
      const auto value = numberOrShare(item, 1e-30, 1e30, share);
      if (!value)
        return usageError(command,
                          "--target-error: '" + item + "' is not an error (world units, or N% of the diameter)");
      const double e = *value;
      if (!o.lod.target_errors.empty() &&
          (share != o.lod.target_errors.back().of_diameter || !(e > o.lod.target_errors.back().value)))
        return usageError(command, "--target-error must increase from level to level, all in one unit");
      o.lod.target_errors.push_back({e, share});
    }
    if (o.lod.target_errors.size() > 32) return usageError(command, "--target-error: at most 32 levels");
  }
  const int explicit_kinds = !ratios.empty() + !triangles.empty() + !o.lod.target_errors.empty();
  if (explicit_kinds > 1) return usageError(command, "--ratios, --triangles and --target-error exclude each other");
  const bool explicit_levels = explicit_kinds > 0;
  if (explicit_levels)
    for (const char* option : {"ratio", "levels", "min-triangles"})
      if (args.given(option))
        return usageError(command,
                          std::string("--") + option + " goes without --ratios, --triangles and --target-error");
  o.lod.ratios = ratios;
  o.lod.lock_border = args.given("lock-border");
  o.lod.keep_creases_deg = args.real("keep-creases");
  if (o.lod.lock_border && o.lod.engine != Simplifier::Aplod)
    return usageError(command, "--lock-border works with --simplifier aplod");
  for (double t : triangles) o.lod.triangles.push_back(static_cast<size_t>(std::llround(t)));
  if (!o.switch_sizes.empty()) {
    const size_t levels = explicit_levels        ? ratios.size() + triangles.size() + o.lod.target_errors.size()
                          : args.given("levels") ? static_cast<size_t>(o.lod.levels)
                                                 : o.switch_sizes.size();
    if (levels != o.switch_sizes.size())
      return usageError(command, "--switch-sizes gives " + std::to_string(o.switch_sizes.size()) + " sizes for " +
                                     std::to_string(levels) + " levels");
    if (!explicit_levels) o.lod.levels = static_cast<int>(levels);
  }
  o.lod.hausdorff_samples = static_cast<size_t>(args.integer("hausdorff-samples"));
  o.max_atlas = static_cast<int>(args.integer("max-atlas"));
  if ((o.max_atlas & (o.max_atlas - 1)) != 0) return usageError(command, "--max-atlas must be a power of two");
  o.gutter = static_cast<int>(args.integer("gutter"));
  if (args.given("texel-density")) {
    std::string bad;
    const auto density = parseNumberList(args.text("texel-density"), 1e-30, 1e30, bad);
    if (!density) return usageError(command, "--texel-density: '" + bad + "' is not a number of texels per unit");
    o.texel_density = *density;
  }
  o.max_map_bytes.clear();
  for (const std::string& item : splitCommas(args.text("max-map-bytes"))) {
    BuildOptions::MapBytes b;
    bool share = false;
    if (const auto value = numberOrShare(item, 1e-6, 1e8, share); share) {
      if (!value) return usageError(command, "--max-map-bytes: '" + item + "' is not a share of the full mesh's bytes");
      b.of_full_mesh = *value;
    } else {
      auto bytes = parseMemorySize(item);
      if (!bytes) return usageError(command, "--max-map-bytes: " + bytes.error().message);
      b.bytes = bytes.value();
    }
    o.max_map_bytes.push_back(b);
  }
  auto max_asset = parseMemorySize(args.text("max-asset-bytes"));
  if (!max_asset || args.text("max-asset-bytes").find('%') != std::string::npos)
    return usageError(command, "--max-asset-bytes: " + (max_asset ? "'" + args.text("max-asset-bytes") +
                                                                        "' is not a size (e.g. 4M, 512K, none)"
                                                                  : max_asset.error().message));
  o.max_asset_bytes = max_asset.value();
  o.no_maps_below_px = args.real("no-maps-below");
  auto max_memory = parseMemorySize(args.text("max-memory"));
  if (!max_memory) return usageError(command, "--max-memory: " + max_memory.error().message);
  o.max_memory = max_memory.value();
  auto load = meshLoadOptions(args);
  if (!load) {
    std::cerr << "aplod build: " << load.error().message << "\n";
    return kExitFailure;
  }
  o.load = load.value();

  BakeOptions& bake = o.bake;
  bake.samples = static_cast<int>(args.integer("samples"));
  bake.horizon_azimuths = static_cast<int>(args.integer("horizon-azimuths"));
  bake.horizon_samples = static_cast<int>(args.integer("horizon-samples"));
  bake.cage = args.real("cage");
  bake.empty_gutters = args.given("empty-gutters");
  if (const auto bad = parseMaps(args.text("maps"), bake))
    return usageError(command,
                      "--maps: unknown map '" + *bad +
                          "' (auto, all, or a list of normal_moments, color, color_normal, horizon, material)");
  auto device = EmbreeDevice::create(args.threads);
  if (!device) {
    std::cerr << "aplod build: " << device.error().message << "\n";
    return kExitFailure;
  }
  ProgressLine progress("build " + o.output);
  o.progress = progress.callback();
  o.device = device.value();
  o.bake_log = [&](const std::string& line) {
    progress.done();
    std::cout << "bake: " << line << "\n" << std::flush;
  };
  auto report = buildAsset(o);
  progress.done();
  if (!report) {
    std::cerr << "aplod build: " << report.error().message << "\n";
    return kExitFailure;
  }
  const AssetManifest& m = report.value().manifest;
  for (const std::string& w : report.value().load.warnings)
    std::cerr << "aplod build: " << o.mesh << ": warning: " << w << "\n";
  printAssetReport(o.output, m, std::cout);
  printSummary(o, m, start);
  if (const std::string timings = args.text("timings"); !timings.empty()) {
    if (auto ok = writeFileAtomic(timings, stagesCsv(report.value().stages)); !ok) {
      std::cerr << "aplod build: " << ok.error().message << "\n";
      return kExitFailure;
    }
  }
  if (!glb.output.empty()) return exportAssetToGlb("build", o.output, glb);
  return kExitOk;
}

}  // namespace aplod::cli
