#include <iostream>

#include "cli/cli.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "util/file_io.h"

namespace aplod::cli {

int runGen(const ParsedArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const std::string& name = args.positional[0];
  const auto kind = parseSurfaceKind(name);
  if (!kind) {
    std::string names;
    for (const SurfaceInfo& info : surfaceKinds()) names += (names.empty() ? "" : ", ") + std::string(info.name);
    return usageError(findCommand("gen"), "unknown kind '" + name + "' (expected one of " + names + ")");
  }
  const std::string output = args.text("output");
  GenOptions options;
  options.resolution = static_cast<int>(args.integer("resolution"));
  options.seed = static_cast<uint64_t>(args.integer("seed"));
  ProgressLine progress("gen " + name);
  options.progress = progress.callback();
  const Mesh mesh = generateSurface(*kind, options);
  progress.done();
  if (auto written = writePly(mesh, output); !written) {
    std::cerr << "aplod gen: " << written.error().message << "\n";
    return kExitFailure;
  }
  const auto size = regularFileSize(output);
  std::cout << "gen: " << name << ", " << withCommas(mesh.triangleCount()) << " triangles, "
            << withCommas(mesh.vertexCount()) << " vertices -> " << output << " (" << bytesText(size ? size.value() : 0)
            << "), " << secondsText(secondsSince(start)) << "\n";
  return kExitOk;
}

}  // namespace aplod::cli
