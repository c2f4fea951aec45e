// aplod bench: run time against error, as ratios against peers measured in the same run:
// the simplifiers against meshoptimizer, the bake against Embree's raw throughput, the LOD
// renderer against the reference renderer at equal error.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include "bench/bake_compare.h"
#include "bench/render_compare.h"
#include "bench/simplify_compare.h"
#include "cli/cli.h"
#include "util/file_io.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "verify/report_html.h"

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

namespace {

// Appends the simplify benchmark's rows to `csv` and prints its table; false on failure.
bool benchSimplify(const ParsedArgs& args, std::ostringstream& csv) {
  const auto start = std::chrono::steady_clock::now();
  auto inputs = benchInputs(args.text("meshes"));
  if (!inputs) {
    std::cerr << "aplod bench: " << inputs.error().message << "\n";
    return false;
  }
  ProgressLine progress("bench simplify");
  // One thread while timing: meshoptimizer has no other mode.
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::vector<SimplifyBenchRow> rows =
      runSimplifyBench(inputs.value(), args.real("fraction"), static_cast<int>(args.integer("runs")),
                       static_cast<size_t>(args.integer("hausdorff-samples")), progress.callback());
  progress.done();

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
  std::cout << "bench: simplify, " << meshes << " meshes: the default engine (aplod) takes " << fixed(time_ratio, 2)
            << "x meshoptimizer's time at " << fixed(error_ratio, 2) << "x its Hausdorff error (geometric means), "
            << secondsText(secondsSince(start)) << "\n";
  return true;
}

struct ChildRun {
  bool ok = false;
  double seconds = 0;
  size_t peak_bytes = 0;  // the child's peak resident set
};

// Runs this aplod binary with `args` (output to `log`), timing it and taking its peak memory.
ChildRun runChild(const std::vector<std::string>& args, const std::string& log) {
  ChildRun r;
  std::vector<char*> argv;
  std::string self = "/proc/self/exe";
  argv.push_back(self.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid < 0) return r;
  int status = 0;
  struct rusage usage {};
  if (::wait4(pid, &status, 0, &usage) != pid) return r;
  r.seconds = secondsSince(start);
  r.peak_bytes = static_cast<size_t>(usage.ru_maxrss) * 1024;
  r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return r;
}

// Appends the bake benchmark's rows to `csv` and prints its figures; false on failure.
bool benchBake(const ParsedArgs& args, const fs::path& out, std::ostringstream& csv) {
  const auto start = std::chrono::steady_clock::now();
  const auto shared = sharedMeshes();
  std::string name = "bumpy-sphere-512";
  std::string igea;
  Mesh mesh;
  if (shared && fs::exists(*shared / "scans/igea.ply")) {
    igea = (*shared / "scans/igea.ply").string();
    auto loaded = loadMesh(igea);
    if (!loaded) {
      std::cerr << "aplod bench: " << loaded.error().message << "\n";
      return false;
    }
    mesh = std::move(loaded.value());
    name = "igea";
  } else {
    GenOptions g;
    g.resolution = 512;
    mesh = generateSurface(SurfaceKind::BumpySphere, g);
  }
  auto device = EmbreeDevice::create(args.threads);
  if (!device) {
    std::cerr << "aplod bench: " << device.error().message << "\n";
    return false;
  }
  BakeBenchResult r;
  {
    ProgressLine progress("bench bake: rays");
    r = runBakeBench(name, mesh, device.value(), progress.callback());
  }
  if (r.bake_seconds <= 0) {
    std::cerr << "aplod bench: the bake of " << name << " did not run\n";
    return false;
  }
  const double ratio = r.bakeRaysPerSecond() / r.rawRaysPerSecond();
  std::cout << "bake of " << name << " (" << withCommas(r.triangles) << " triangles) into its LOD 1 (" << withCommas(r.lod_triangles)
            << " triangles, " << r.width << "x" << r.height << ", every map), " << args.threads << " threads:\n"
            << "  bake        " << withCommas(r.closest_rays) << " closest-hit + " << withCommas(r.occlusion_rays) << " occlusion rays in "
            << secondsText(r.bake_seconds) << ": " << fixed(r.bakeRaysPerSecond() / 1e6, 2) << " M rays/s\n"
            << "  Embree raw  " << fixed(r.raw_closest_per_s / 1e6, 2) << " M closest-hit/s, " << fixed(r.raw_occlusion_per_s / 1e6, 2)
            << " M occlusion/s: the same rays in " << secondsText(r.rawSeconds()) << ", " << fixed(r.rawRaysPerSecond() / 1e6, 2)
            << " M rays/s\n"
            << "  ratio       " << fixed(ratio, 2) << " of Embree's raw throughput (target >= 0.5)\n";
  csv << "bake,ray_throughput," << csvNumber(r.bakeRaysPerSecond()) << ",rays/s,embree_raw," << csvNumber(r.rawRaysPerSecond()) << ","
      << csvNumber(ratio) << "\n";
  csv << "bake,rays_per_s:" << name << "," << csvNumber(r.bakeRaysPerSecond()) << ",rays/s,embree_raw," << csvNumber(r.rawRaysPerSecond())
      << "," << csvNumber(ratio) << "\n";
  csv << "bake,closest_rays:" << name << "," << r.closest_rays << ",rays,,,\n";
  csv << "bake,occlusion_rays:" << name << "," << r.occlusion_rays << ",rays,,,\n";

  // Whole builds, each in a child process of its own: wall time and peak memory.
  struct Build {
    std::string name, mesh;
    double target_seconds;
  };
  std::vector<Build> builds;
  if (!igea.empty()) builds.push_back({"igea", igea, 90});
  const std::string sphere = (out / "bumpy-sphere-1m.ply").string();
  const std::string log = (out / "bench-bake.log").string();
  fs::remove(log);
  const std::string threads = std::to_string(args.threads);
  if (!runChild({"gen", "bumpy-sphere", "--resolution", "578", "-o", sphere, "--threads", threads}, log).ok) {
    std::cerr << "aplod bench: gen bumpy-sphere failed (see " << log << ")\n";
    return false;
  }
  builds.push_back({"bumpy-sphere-1m", sphere, 0});
  for (const Build& b : builds) {
    ProgressLine progress("bench bake: build " + b.name);
    const std::string asset = (out / (b.name + ".aplod")).string();
    const ChildRun run = runChild({"build", b.mesh, "-o", asset, "--force", "--threads", threads}, log);
    progress.done();
    if (!run.ok) {
      std::cerr << "aplod bench: the build of " << b.mesh << " failed (see " << log << ")\n";
      return false;
    }
    constexpr double kMemoryTarget = 4.0 * 1024 * 1024 * 1024;
    std::cout << "  build       " << b.name << ": " << secondsText(run.seconds) << " wall"
              << (b.target_seconds > 0 ? " (target <= " + fixed(b.target_seconds, 0) + " s)" : "") << ", peak memory "
              << bytesText(run.peak_bytes) << " (target <= 4 GiB)\n";
    csv << "bake,build_seconds:" << b.name << "," << csvNumber(run.seconds) << ",s,"
        << (b.target_seconds > 0 ? "target," + csvNumber(b.target_seconds) + "," + csvNumber(run.seconds / b.target_seconds) : ",,") << "\n";
    csv << "bake,build_peak_memory:" << b.name << "," << run.peak_bytes << ",bytes,target," << csvNumber(kMemoryTarget) << ","
        << csvNumber(run.peak_bytes / kMemoryTarget) << "\n";
    fs::remove_all(asset);
  }
  fs::remove(sphere);
  std::cout << "bench: bake, ray throughput " << fixed(ratio, 2) << "x Embree's raw, " << secondsText(secondsSince(start)) << "\n";
  return true;
}

// Appends the render benchmark's rows to `csv`, its plots to `html`; false on failure.
bool benchRender(const ParsedArgs& args, const fs::path& out, std::ostringstream& csv, std::string& html) {
  const auto start = std::chrono::steady_clock::now();
  const std::string threads = std::to_string(args.threads);
  const std::string log = (out / "bench-render.log").string();
  fs::remove(log);
  struct Input {
    std::string name, mesh;
    std::vector<std::string> build_flags;
    double size_px;
  };
  std::vector<Input> inputs;
  const auto shared = sharedMeshes();
  if (shared && fs::exists(*shared / "scans/igea.ply")) {
    inputs.push_back({"igea-64px", (*shared / "scans/igea.ply").string(), {}, 64});
    inputs.push_back({"igea-256px", (*shared / "scans/igea.ply").string(), {}, 256});
  }
  const std::string sphere = (out / "bumpy-sphere-256.ply").string();
  if (!runChild({"gen", "bumpy-sphere", "--resolution", "256", "-o", sphere, "--threads", threads}, log).ok) {
    std::cerr << "aplod bench: gen bumpy-sphere failed (see " << log << ")\n";
    return false;
  }
  inputs.push_back({"bumpy-sphere-256-glossy-64px", sphere, {"--roughness", "0.15"}, 64});
  auto device = EmbreeDevice::create(args.threads);
  if (!device) {
    std::cerr << "aplod bench: " << device.error().message << "\n";
    return false;
  }
  std::cout << "render: the reference at 1-256 spp and the LOD at 1 ray per pixel (" << variantId(Variant::Full)
            << "), against a 4096-spp reference; view 30:45, light 60:50, " << args.threads << " threads, best of "
            << args.integer("runs") << " runs\n";
  std::cout << "input                          renderer      spp    time ms   rel RMSE\n";
  bool headline = false;
  std::string built_for;
  const std::string asset = (out / "bench-render.aplod").string();
  for (const Input& in : inputs) {
    if (built_for != in.mesh + (in.build_flags.empty() ? "" : in.build_flags[1])) {
      std::vector<std::string> build = {"build", in.mesh, "-o", asset, "--force", "--threads", threads};
      build.insert(build.end(), in.build_flags.begin(), in.build_flags.end());
      ProgressLine progress("bench render: build " + in.name);
      if (!runChild(build, log).ok) {
        std::cerr << "aplod bench: the build of " << in.mesh << " failed (see " << log << ")\n";
        return false;
      }
      built_for = in.mesh + (in.build_flags.empty() ? "" : in.build_flags[1]);
    }
    ProgressLine progress("bench render: " + in.name);
    auto result = runRenderBench(device.value(), in.name, asset, in.size_px, static_cast<int>(args.integer("runs")));
    progress.done();
    if (!result) {
      std::cerr << "aplod bench: " << result.error().message << "\n";
      return false;
    }
    const RenderBenchResult& r = result.value();
    const RenderBenchPoint& lod = r.points.back();
    PlotSeries reference{"reference, 1-256 spp", "#000000", {}, false}, lod_series{"LOD, 1 ray per pixel", "#d62728", {}, false};
    for (const RenderBenchPoint& p : r.points) {
      std::printf("%-30s %-10s %6d %10.2f %10.4f\n", r.name.c_str(), p.renderer == "lod" ? ("lod " + std::to_string(r.lod)).c_str() : "reference",
                  p.spp, p.ms, p.rel_rmse);
      const std::string what = p.renderer == "lod" ? "lod_1spp" : "reference_" + std::to_string(p.spp) + "spp";
      csv << "render,frame_ms:" << r.name << ":" << what << "," << csvNumber(p.ms) << ",ms,rel_rmse," << csvNumber(p.rel_rmse) << ","
          << csvNumber(p.ms / std::max(lod.ms, 1e-9)) << "\n";
      (p.renderer == "lod" ? lod_series : reference).points.emplace_back(p.ms, p.rel_rmse);
    }
    const std::string peer = "reference_spp_" + std::to_string(static_cast<long long>(std::lround(r.equal_error_spp)));
    std::cout << "  " << r.name << ": the LOD (" << withCommas(r.lod_triangles) << " of " << withCommas(r.full_triangles)
              << " triangles) reaches in " << fixed(lod.ms, 2) << " ms the error the reference needs " << fixed(r.equal_error_spp, 0)
              << " spp (" << fixed(r.equal_error_ms, 1) << " ms) for: " << fixed(r.speedup, 1) << "x faster\n";
    csv << "render,equal_error_speedup:" << r.name << "," << csvNumber(r.speedup) << ",x," << peer << "," << csvNumber(r.equal_error_ms)
        << "," << csvNumber(r.speedup) << "\n";
    if (!headline) {
      csv << "render,equal_error_speedup," << csvNumber(r.speedup) << ",x," << peer << "," << csvNumber(r.equal_error_ms) << ","
          << csvNumber(r.speedup) << "\n";
      headline = true;
    }
    html += "<h2>" + htmlEscape(r.name) + "</h2>\n<p>LOD " + std::to_string(r.lod) + " (" + withCommas(r.lod_triangles) +
            " triangles) at 1 ray per pixel: " + fixed(r.speedup, 1) + "x faster than the reference at equal error (" +
            fixed(r.equal_error_spp, 0) + " spp).</p>\n" + svgPlot({reference, lod_series}, "frame time (ms)", "relative RMSE") + "\n";
  }
  fs::remove_all(asset);
  fs::remove(sphere);
  std::cout << "bench: render, " << inputs.size() << " inputs, " << secondsText(secondsSince(start)) << "\n";
  return true;
}

}  // namespace

int runBench(const ParsedArgs& args) {
  const std::string name = args.positional.empty() ? "" : args.positional[0];
  if (!name.empty() && name != "simplify" && name != "bake" && name != "render")
    return usageError(findCommand("bench"), "unknown benchmark '" + name + "' (simplify, bake, render)");
  const fs::path out = args.text("out");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "aplod bench: " << out.string() << ": cannot create the folder: " << ec.message() << "\n";
    return kExitFailure;
  }
  std::ostringstream csv;
  csv << "benchmark,metric,value,unit,peer,peer_value,ratio\n";
  if ((name.empty() || name == "simplify") && !benchSimplify(args, csv)) return kExitFailure;
  if ((name.empty() || name == "bake") && !benchBake(args, out, csv)) return kExitFailure;
  std::string html;
  if ((name.empty() || name == "render") && !benchRender(args, out, csv, html)) return kExitFailure;
  const std::string csv_path = (out / "bench.csv").string();
  if (auto ok = writeFileAtomic(csv_path, csv.str()); !ok) {
    std::cerr << "aplod bench: " << ok.error().message << "\n";
    return kExitFailure;
  }
  std::cout << "bench: -> " << csv_path << "\n";
  if (!html.empty()) {
    const std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>aplod bench</title><style>"
                             "body{font:14px/1.4 sans-serif;margin:24px}.plot text{font:11px sans-serif}</style></head><body>\n"
                             "<h1>Run time against error</h1>\n" + html + "</body></html>\n";
    const std::string html_path = (out / "bench.html").string();
    if (auto ok = writeFileAtomic(html_path, page); !ok) {
      std::cerr << "aplod bench: " << ok.error().message << "\n";
      return kExitFailure;
    }
    std::cout << "bench: -> " << html_path << "\n";
  }
  return kExitOk;
}

}  // namespace aplod::cli
