// aplod bench: run time against error, as ratios against peers measured in the same run:
// the simplifiers against meshoptimizer, the bake against Embree's raw throughput, the LOD
// renderer against the reference renderer at equal error.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <tbb/global_control.h>

#include "bench/bench_report.h"
#include "cli/cli.h"
#include "gen/surfaces.h"
#include "lod/simplify.h"
#include "mesh/mesh_io.h"
#include "util/file_io.h"
#include "util/memory.h"

namespace aplod::cli {

namespace {

namespace fs = std::filesystem;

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

// Appends the simplify benchmark's rows to `csv` and prints its table; false on failure.
bool benchSimplify(const ParsedArgs& args, BenchCsv& csv) {
  const auto start = std::chrono::steady_clock::now();
  auto inputs = benchInputs(args.text("meshes"));
  if (!inputs) {
    std::cerr << "aplod bench: " << inputs.error().message << "\n";
    return false;
  }
  std::vector<std::string> engines;
  std::stringstream list(args.text("engines"));
  for (std::string name; std::getline(list, name, ',');) {
    if (name.empty()) continue;
    if (!parseSimplifier(name)) {
      std::cerr << "aplod bench: unknown engine '" << name << "' (aplod, cgal, openmesh, openmesh-mc)\n";
      return false;
    }
    engines.push_back(name);
  }
  ProgressLine progress("bench simplify");
  // Timed on one thread (meshoptimizer has no other mode), aplod also on --threads.
  const std::vector<SimplifyBenchRow> rows =
      runSimplifyBench(inputs.value(), args.real("fraction"), engines, static_cast<int>(args.integer("runs")),
                       args.threads, static_cast<size_t>(args.integer("hausdorff-samples")), progress.callback());
  progress.done();
  const SimplifySummary summary =
      reportSimplify(rows, args.real("fraction"), static_cast<int>(args.integer("runs")), std::cout, csv);
  std::cout << "bench: simplify, " << summary.meshes << " meshes: the default engine (aplod) takes "
            << fixed(summary.time_ratio, 2) << "x meshoptimizer's time at " << fixed(summary.error_ratio, 2)
            << "x its Hausdorff error (geometric means), " << secondsText(secondsSince(start)) << "\n";
  return true;
}

// Runs this aplod binary with `args` (output to `log`), timing it and taking its peak memory.
ChildRun runAplod(const std::vector<std::string>& args, const std::string& log) {
  return runChild("/proc/self/exe", args, log);
}

// `aplod build` with `args` (output to `log`) and its stages (--timings, through the file
// `timings`, removed after). The run's peak is the largest of its stages' peaks, each the
// build's own (/proc/self/status): the kernel's peak for a child (wait4's ru_maxrss) counts
// the bench's own resident set, which fork copies before the child's exec replaces it, and
// so reads the bench's size for a build smaller than the bench. `stages` empty: the build
// failed or wrote no timings (run.ok false).
ChildRun runBuild(std::vector<std::string> args, const std::string& timings, const std::string& log,
                  std::vector<StageClock::Stage>& stages) {
  args.insert(args.begin(), "build");
  args.insert(args.end(), {"--timings", timings});
  ChildRun run = runAplod(args, log);
  stages.clear();
  auto text = readFileBytes(timings);
  fs::remove(timings);
  if (!run.ok || !text) {
    run.ok = false;
    return run;
  }
  std::stringstream lines(text.value());
  std::string line;
  std::getline(lines, line);  // the header
  while (std::getline(lines, line)) {
    std::stringstream fields(line);
    StageClock::Stage stage;
    std::string seconds, bytes;
    if (std::getline(fields, stage.name, ',') && std::getline(fields, seconds, ',') && std::getline(fields, bytes)) {
      stage.seconds = std::stod(seconds);
      stage.peak_bytes = std::stoull(bytes);
      stages.push_back(stage);
    }
  }
  if (stages.empty()) {
    run.ok = false;
    return run;
  }
  run.peak_bytes = 0;
  for (const StageClock::Stage& stage : stages) run.peak_bytes = std::max<size_t>(run.peak_bytes, stage.peak_bytes);
  return run;
}

// Appends the bake benchmark's rows to `csv` and prints its figures; false on failure
// (`max_memory`: --max-memory's bytes, 0 for none).
bool benchBake(const ParsedArgs& args, uint64_t max_memory, const fs::path& out, BenchCsv& csv) {
  const auto start = std::chrono::steady_clock::now();
  const auto shared = sharedMeshes();
  // Without the scans, a bumpy sphere whose bake casts about as many rays as igea's (95M
  // against 75M; at 512 cells its 382M rays would need 28.5 GiB to be recorded and replayed).
  std::string name = "bumpy-sphere-256";
  std::string igea;
  Mesh mesh;
  if (const std::string given = args.text("meshes"); !given.empty()) {  // the first of them
    const std::string path = given.substr(0, given.find(','));
    auto loaded = loadMesh(path);
    if (!loaded) {
      std::cerr << "aplod bench: " << loaded.error().message << "\n";
      return false;
    }
    mesh = std::move(loaded.value());
    name = fs::path(path).stem().string();
  } else if (shared && fs::exists(*shared / "scans/igea.ply")) {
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
    g.resolution = 256;
    mesh = generateSurface(SurfaceKind::BumpySphere, g);
  }
  auto device = EmbreeDevice::create(args.threads);
  if (!device) {
    std::cerr << "aplod bench: " << device.error().message << "\n";
    return false;
  }
  const Result<BakeBenchResult> bench = [&] {
    ProgressLine progress("bench bake: rays");  // cleared before the report
    return runBakeBench(name, mesh, device.value(), max_memory, progress.callback());
  }();
  if (!bench) {
    std::cerr << "aplod bench: " << bench.error().message << "\n";
    return false;
  }
  const BakeBenchResult& r = bench.value();
  reportBake(r, args.threads, std::cout, csv);
  if (args.given("no-builds")) return true;

  // Whole builds, each in a child process of its own: wall time and peak memory.
  // Each build's targets: its wall time (on 2 threads) and its peak memory.
  struct Build {
    std::string name, mesh;
    double target_seconds, target_bytes;
  };
  constexpr double kGiB = 1024.0 * 1024 * 1024;
  std::vector<Build> builds;
  if (!igea.empty()) builds.push_back({"igea", igea, 10, 1 * kGiB});
  const std::string sphere = (out / "bumpy-sphere-1m.ply").string();
  const std::string log = (out / "bench-bake.log").string();
  fs::remove(log);
  const std::string threads = std::to_string(args.threads);
  if (!runAplod({"gen", "bumpy-sphere", "--resolution", "578", "-o", sphere, "--threads", threads}, log).ok) {
    std::cerr << "aplod bench: gen bumpy-sphere failed (see " << log << ")\n";
    return false;
  }
  builds.push_back({"bumpy-sphere-1m", sphere, 60, 1.2 * kGiB});
  for (const Build& b : builds) {
    ProgressLine progress("bench bake: build " + b.name);
    const std::string asset = (out / (b.name + ".aplod")).string();
    std::vector<StageClock::Stage> stages;
    const ChildRun run = runBuild({b.mesh, "-o", asset, "--force", "--threads", threads},
                                  (out / "build-timings.csv").string(), log, stages);
    progress.done();
    if (!run.ok) {
      std::cerr << "aplod bench: the build of " << b.mesh << " failed (see " << log << ")\n";
      return false;
    }
    reportBuild(b.name, run, b.target_seconds, b.target_bytes, std::cout, csv);
    fs::remove_all(asset);
  }
  fs::remove(sphere);
  std::cout << "bench: bake, ray throughput " << fixed(r.bakeRaysPerSecond() / r.rawRaysPerSecond(), 2)
            << "x Embree's raw, " << secondsText(secondsSince(start)) << "\n";
  return true;
}

// Appends the render benchmark's rows to `csv`, its plots to `html`; false on failure.
bool benchRender(const ParsedArgs& args, const fs::path& out, BenchCsv& csv, std::string& html) {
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
  if (!runAplod({"gen", "bumpy-sphere", "--resolution", "256", "-o", sphere, "--threads", threads}, log).ok) {
    std::cerr << "aplod bench: gen bumpy-sphere failed (see " << log << ")\n";
    return false;
  }
  inputs.push_back({"bumpy-sphere-256-glossy-64px", sphere, {"--roughness", "0.15"}, 64});
  auto device = EmbreeDevice::create(args.threads);
  if (!device) {
    std::cerr << "aplod bench: " << device.error().message << "\n";
    return false;
  }
  std::cout << "render: the reference at 1-256 spp and the LOD at 1 ray and 1 binary shadow ray per pixel ("
            << variantId(Variant::Full) << "), against a 4096-spp reference; view 30:45, light 60:50, " << args.threads
            << " threads, best of " << args.integer("runs") << " runs\n";
  std::cout << "input                          renderer      spp    time ms   rel RMSE   silhouette\n"
            << "(rel RMSE over the interior pixels, which both images cover fully; silhouette: over the rest)\n";
  bool headline = false;
  std::string built_for;
  const std::string asset = (out / "bench-render.aplod").string();
  for (const Input& in : inputs) {
    if (built_for != in.mesh + (in.build_flags.empty() ? "" : in.build_flags[1])) {
      std::vector<std::string> build = {"build", in.mesh, "-o", asset, "--force", "--threads", threads};
      build.insert(build.end(), in.build_flags.begin(), in.build_flags.end());
      ProgressLine progress("bench render: build " + in.name);
      if (!runAplod(build, log).ok) {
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
    reportRender(result.value(), !headline, std::cout, csv, html);
    headline = true;
  }
  fs::remove_all(asset);
  fs::remove(sphere);
  std::cout << "bench: render, " << inputs.size() << " inputs, " << secondsText(secondsSince(start)) << "\n";
  return true;
}

// Builds the bumpy sphere at four sizes, each in a child process with --timings, and
// appends the scaling rows to `csv`, its plots to `html`; false on failure.
bool benchScale(const ParsedArgs& args, const fs::path& out, BenchCsv& csv, std::string& html) {
  const auto start = std::chrono::steady_clock::now();
  const std::string threads = std::to_string(args.threads);
  const std::string log = (out / "bench-scale.log").string();
  fs::remove(log);
  const std::string mesh = (out / "scale-sphere.ply").string(), asset = (out / "scale-sphere.aplod").string(),
                    timings = (out / "scale-timings.csv").string();
  std::vector<ScalePoint> points;
  for (int resolution : {129, 258, 516, 1033}) {  // 3 r^2 triangles: 50k, 200k, 800k and 3.2M
    ScalePoint p;
    p.triangles = 3 * static_cast<size_t>(resolution) * resolution;
    ProgressLine progress("bench scale: " + withCommas(p.triangles) + " triangles");
    if (!runAplod({"gen", "bumpy-sphere", "--resolution", std::to_string(resolution), "-o", mesh}, log).ok) {
      std::cerr << "aplod bench: gen bumpy-sphere failed (see " << log << ")\n";
      return false;
    }
    p.run = runBuild({mesh, "-o", asset, "--force", "--threads", threads}, timings, log, p.stages);
    progress.done();
    if (!p.run.ok) {
      std::cerr << "aplod bench: the build of " << mesh << " failed (see " << log << ")\n";
      return false;
    }
    points.push_back(std::move(p));
    fs::remove_all(asset);
  }
  fs::remove(mesh);
  reportScale(points, std::cout, csv, html);
  std::cout << "bench: scale, " << points.size() << " builds, " << secondsText(secondsSince(start)) << "\n";
  return true;
}

}  // namespace

int runBench(const ParsedArgs& args) {
  const std::string name = args.positional.empty() ? "" : args.positional[0];
  if (!name.empty() && name != "simplify" && name != "bake" && name != "render" && name != "scale")
    return usageError(findCommand("bench"), "unknown benchmark '" + name + "' (simplify, bake, render, scale)");
  const auto max_memory = parseMemorySize(args.text("max-memory"));
  if (!max_memory) return usageError(findCommand("bench"), "--max-memory: " + max_memory.error().message);
  const fs::path out = args.text("out");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "aplod bench: " << out.string() << ": cannot create the folder: " << ec.message() << "\n";
    return kExitFailure;
  }
  BenchCsv csv;
  if ((name.empty() || name == "simplify") && !benchSimplify(args, csv)) return kExitFailure;
  if ((name.empty() || name == "bake") && !benchBake(args, max_memory.value(), out, csv)) return kExitFailure;
  std::string html;
  if ((name.empty() || name == "render") && !benchRender(args, out, csv, html)) return kExitFailure;
  if ((name.empty() || name == "scale") && !benchScale(args, out, csv, html)) return kExitFailure;
  const std::string csv_path = (out / "bench.csv").string();
  if (auto ok = writeFileAtomic(csv_path, csv.text()); !ok) {
    std::cerr << "aplod bench: " << ok.error().message << "\n";
    return kExitFailure;
  }
  std::cout << "bench: -> " << csv_path << "\n";
  if (!html.empty()) {
    const std::string html_path = (out / "bench.html").string();
    if (auto ok = writeFileAtomic(html_path, benchPage(html)); !ok) {
      std::cerr << "aplod bench: " << ok.error().message << "\n";
      return kExitFailure;
    }
    std::cout << "bench: -> " << html_path << "\n";
  }
  return kExitOk;
}

}  // namespace aplod::cli
