// The simplifiers' speed alone, aplod's against meshoptimizer's on the same welded mesh to the
// same triangle count, one thread, in the same run (compare the ratio: the machines are
// shared). The mesh is a 512-cell bumpy sphere, or APLOD_BENCH_MESH where set; the error of
// each result is `aplod bench simplify`'s business.
//   build/bench/simplify_bench --benchmark_counters_tabular=true
#include <sys/resource.h>

#include <cstdlib>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "bench/simplify_compare.h"
#include "gen/surfaces.h"
#include "lod/simplify.h"
#include "mesh/mesh_io.h"

namespace {

const aplod::Mesh& welded() {
  static const aplod::Mesh m = [] {
    if (const char* path = std::getenv("APLOD_BENCH_MESH"); path && *path) {
      auto mesh = aplod::loadMesh(path);
      if (!mesh) std::abort();
      return aplod::positionWelded(mesh.value());
    }
    aplod::GenOptions options;
    options.resolution = 512;
    return aplod::positionWelded(aplod::generateSurface(aplod::SurfaceKind::BumpySphere, options));
  }();
  return m;
}

size_t target() { return welded().triangleCount() / 16; }

// Minor page faults so far: first touches of fresh memory, costly on virtual machines.
double pageFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_minflt);
}

void Aplod(benchmark::State& state) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  welded();  // loaded outside the timing
  const double faults = pageFaults();
  for (auto _ : state) benchmark::DoNotOptimize(aplod::simplifyChain(welded(), {target()}, aplod::Simplifier::Aplod));
  state.counters["faults"] = benchmark::Counter(pageFaults() - faults, benchmark::Counter::kAvgIterations);
  state.counters["tris/s"] =
      benchmark::Counter(double(welded().triangleCount()), benchmark::Counter::kIsIterationInvariantRate);
}

void Meshoptimizer(benchmark::State& state) {
  welded();
  const double faults = pageFaults();
  for (auto _ : state) benchmark::DoNotOptimize(aplod::simplifyMeshoptimizer(welded(), target()));
  state.counters["faults"] = benchmark::Counter(pageFaults() - faults, benchmark::Counter::kAvgIterations);
  state.counters["tris/s"] =
      benchmark::Counter(double(welded().triangleCount()), benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(Aplod)->Unit(benchmark::kMillisecond);
BENCHMARK(Meshoptimizer)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
