// aplod bench: run time against error, as ratios against peers measured in the same run.
// So far the simplifiers (against meshoptimizer); the bake and the renderers join later.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <tbb/global_control.h>

#include "bench/simplify_compare.h"
#include "cli/cli.h"
#include "lod/file_io.h"
#include "lod/gen_surfaces.h"
#include "lod/mesh_io.h"

namespace aplod::cli {

namespace {

namespace fs = std::filesystem;

// The larger mesh collection next to the repository, if this checkout has it.
std::optional<fs::path> sharedMeshes() {
  if (const char* env = std::getenv("APLOD_SHARED_DATA"); env && *env) {
    if (fs::is_directory(fs::path(env) / "meshes")) return fs::path(env) / "meshes";
    return std::nullopt;
  }
  const fs::path guess = fs::path(APLOD_SOURCE_DIR).parent_path() / "shared" / "data" / "meshes";
  if (fs::is_directory(guess)) return guess;
  return std::nullopt;
}

Result<std::vector<SimplifyBenchInput>> benchInputs(const std::string& list) {
  std::vector<SimplifyBenchInput> inputs;
  std::vector<std::string> paths;
  if (!list.empty()) {
    std::stringstream s(list);
    for (std::string p; std::getline(s, p, ',');)
      if (!p.empty()) paths.push_back(p);
  } else if (const auto shared = sharedMeshes()) {
    for (const char* scan : {"scans/stanford-bunny.obj", "scans/armadillo-52k.off", "scans/horse.ply", "scans/igea.ply",
                             "scans/nefertiti.obj", "scans/lucy-15k.ply", "scans/fandisk.off"})
      paths.push_back((*shared / scan).string());
  }
  for (const std::string& p : paths) {
    auto mesh = loadMesh(p);
    if (!mesh) return mesh.error();
    inputs.push_back({fs::path(p).stem().string(), std::move(mesh.value())});
  }
  if (list.empty()) {
    // Procedural surfaces at stated sizes, present in every checkout.
    GenOptions g;
    g.resolution = 512;
    inputs.push_back({"bumpy-sphere-512", generateSurface(SurfaceKind::BumpySphere, g)});
    inputs.push_back({"terrain-512", generateSurface(SurfaceKind::Terrain, g)});
  }
  return inputs;
}

std::string csvNumber(double v) {
  std::ostringstream s;
  s.precision(8);
  s << v;
  return s.str();
}

}  // namespace

int runBench(const ParsedArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const std::string name = args.positional.empty() ? "" : args.positional[0];
  if (name == "bake" || name == "render") {
    std::cerr << "aplod bench: the " << name << " benchmark is not available yet in aplod " << version()
              << "; it arrives with the " << (name == "bake" ? "bake" : "renderers") << "\n";
    return kExitFailure;
  }
  if (!name.empty() && name != "simplify") return usageError(findCommand("bench"), "unknown benchmark '" + name + "' (simplify, bake, render)");
  auto inputs = benchInputs(args.text("meshes"));
  if (!inputs) {
    std::cerr << "aplod bench: " << inputs.error().message << "\n";
    return kExitFailure;
  }
  const fs::path out = args.text("out");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "aplod bench: " << out.string() << ": cannot create the folder: " << ec.message() << "\n";
    return kExitFailure;
  }
  ProgressLine progress("bench simplify");
  // One thread while timing: meshoptimizer has no other mode.
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::vector<SimplifyBenchRow> rows =
      runSimplifyBench(inputs.value(), args.real("fraction"), static_cast<int>(args.integer("runs")),
                       static_cast<size_t>(args.integer("hausdorff-samples")), progress.callback());
  progress.done();

  std::ostringstream csv;
  csv << "benchmark,metric,value,unit,peer,peer_value,ratio\n";
  std::cout << "simplify to " << fixed(100 * args.real("fraction"), 1) << "% of the triangles; time: fastest of " << args.integer("runs")
            << " runs, one thread; error: symmetric Hausdorff / bounding-box diagonal\n";
  std::cout << "mesh                 triangles  engine          result     time ms  x meshopt  error      x meshopt\n";
  double total = 0, peer_total = 0, log_time_ratio = 0, log_error_ratio = 0, mean_error = 0, peer_mean_error = 0;
  size_t meshes = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const SimplifyBenchRow& r = rows[i];
    const SimplifyBenchRow& peer = rows[i - i % 5 + 4];  // meshoptimizer, last of each mesh's five
    const double time_ratio = r.seconds / std::max(peer.seconds, 1e-9);
    const double error = r.hausdorff / r.diagonal, peer_error = peer.hausdorff / peer.diagonal;
    const double error_ratio = peer_error > 0 ? error / peer_error : 1.0;
    std::printf("%-20s %10s  %-13s %8s %11.1f %10.2f  %.3e %10.2f\n", r.mesh.c_str(), withCommas(r.input_triangles).c_str(), r.engine.c_str(),
                withCommas(r.triangles).c_str(), 1000 * r.seconds, time_ratio, error, error_ratio);
    csv << "simplify,time:" << r.mesh << ":" << r.engine << "," << csvNumber(r.seconds) << ",s,meshoptimizer," << csvNumber(peer.seconds)
        << "," << csvNumber(time_ratio) << "\n";
    csv << "simplify,hausdorff:" << r.mesh << ":" << r.engine << "," << csvNumber(error) << ",diagonal,meshoptimizer,"
        << csvNumber(peer_error) << "," << csvNumber(error_ratio) << "\n";
    if (r.engine == "aplod") {  // the default engine
      total += r.seconds, peer_total += peer.seconds;
      log_time_ratio += std::log(time_ratio), log_error_ratio += std::log(error_ratio);
      mean_error += error, peer_mean_error += peer_error;
      ++meshes;
    }
  }
  const double time_ratio = std::exp(log_time_ratio / std::max<size_t>(meshes, 1));
  const double error_ratio = std::exp(log_error_ratio / std::max<size_t>(meshes, 1));
  // Totals and means for the default engine; the ratio is the geometric mean of the per-mesh ratios.
  csv << "simplify,time," << csvNumber(total) << ",s,meshoptimizer," << csvNumber(peer_total) << "," << csvNumber(time_ratio) << "\n";
  csv << "simplify,hausdorff," << csvNumber(mean_error / std::max<size_t>(meshes, 1)) << ",diagonal,meshoptimizer,"
      << csvNumber(peer_mean_error / std::max<size_t>(meshes, 1)) << "," << csvNumber(error_ratio) << "\n";
  const std::string csv_path = (out / "bench.csv").string();
  if (auto ok = writeFileAtomic(csv_path, csv.str()); !ok) {
    std::cerr << "aplod bench: " << ok.error().message << "\n";
    return kExitFailure;
  }
  std::cout << "bench: simplify, " << meshes << " meshes: the default engine (aplod) takes " << fixed(time_ratio, 2)
            << "x meshoptimizer's time at " << fixed(error_ratio, 2) << "x its Hausdorff error (geometric means), "
            << secondsText(secondsSince(start)) << " -> " << csv_path << "\n";
  return kExitOk;
}

}  // namespace aplod::cli
