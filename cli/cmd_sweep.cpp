#include <cstdlib>
#include <iostream>

#include "cli/cli.h"
#include "util/memory.h"
#include "verify/sweep.h"

namespace aplod::cli {

int runSweep(const ParsedArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const CommandSpec* command = findCommand("sweep");
  SweepOptions o;
  o.asset = args.positional[0];
  o.source = args.text("source");
  o.texture = args.text("texture");
  if (!o.texture.empty() && o.source.empty()) return usageError(command, "--texture needs --source");
  if (args.given("sizes")) {
    std::string bad;
    const auto sizes = parseNumberList(args.text("sizes"), 1, 1e6, bad);
    if (!sizes) return usageError(command, "--sizes: '" + bad + "' is not a size in pixels (1 to 1e6)");
    o.sizes = *sizes;
  }
  for (const char* name : {"view", "light"}) {
    if (!args.given(name)) continue;
    std::vector<Angles>& list = std::string(name) == "view" ? o.views : o.lights;
    list.clear();
    for (const std::string& text : args.all(name)) {
      const auto a = parseAzimuthElevation(text);
      if (!a)
        return usageError(command, flagName(name) + ": '" + text + "' is not AZ:EL in degrees (elevation -90 to 90)");
      list.push_back({a->x, a->y});
    }
  }
  const std::string variants = args.text("variants");
  if (variants != "all")
    for (const std::string& v : splitCommas(variants)) {
      const auto parsed = parseVariant(v);
      if (!parsed)
        return usageError(command,
                          "--variants: unknown variant '" + v +
                              "' (V0..V6 or coarse, normal-map, toksvig, moments, moments+horizon, full, gltf)");
      o.variants.push_back(*parsed);
    }
  o.spp = static_cast<int>(args.integer("spp"));
  o.max_res = static_cast<int>(args.integer("max-res"));
  auto max_memory = parseMemorySize(args.text("max-memory"));
  if (!max_memory) return usageError(command, "--max-memory: " + max_memory.error().message);
  o.max_memory = max_memory.value();
  o.out = args.text("out");
  o.cache = args.text("cache");
  o.images = !args.given("no-images");
  o.gltf = gltfTextureChoiceFrom(args);
  o.floor_samples = static_cast<int>(args.integer("floor-samples"));
  o.converged = static_cast<int>(args.integer("converged"));
  o.shadow_samples = static_cast<int>(args.integer("shadow-samples"));
  o.filter = args.text("filter") == "trilinear" ? MapFilter::Trilinear
             : args.text("filter") == "box"     ? MapFilter::Box
                                                : MapFilter::Anisotropic;

  auto device = EmbreeDevice::create(args.threads);
  if (!device) {
    std::cerr << "aplod sweep: " << device.error().message << "\n";
    return kExitFailure;
  }
  ProgressLine progress("sweep " + o.asset);
  o.progress = progress.callback();
  o.log = [&](const std::string& line) {
    progress.done();
    std::cout << "sweep: " << line << "\n" << std::flush;
  };
  auto report = runSweep(device.value(), o);
  progress.done();
  if (!report) {
    std::cerr << "aplod sweep: " << report.error().message << "\n";
    return kExitFailure;
  }
  const SweepReport& r = report.value();
  std::cout << "sweep: " << o.asset << ": " << withCommas(r.rows.size()) << " rows, " << r.references << " references ("
            << r.cache_hits << " from the cache), " << secondsText(secondsSince(start)) << " -> " << r.csv << "\n";
  if (!r.html.empty()) std::cout << r.html << "\n";
  return kExitOk;
}

}  // namespace aplod::cli
