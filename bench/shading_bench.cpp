// Shading evaluations per second, per variant, single thread, on a bumpy footprint with
// every map present and light and view directions varying per call:
//   build/bench/shading_bench
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>

#include "prefilter/brdf.h"
#include "prefilter/variants.h"

namespace {

using namespace aplod;

struct Setup {
  Footprint footprint;
  std::vector<glm::dvec3> dirs;
  Material material;
  CoarsePoint coarse{Frame{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, glm::dvec3(0.5)};
};

const Setup& setup() {
  static const Setup s = [] {
    Setup setup;
    std::mt19937 rng(1);
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> u(0, 1);
    MomentAccumulator acc(8);
    std::vector<double> horizon(8);
    for (int i = 0; i < 256; ++i) {
      for (double& h : horizon) h = 0.3 * u(rng);
      acc.addCovered(glm::normalize(glm::dvec3(0.3 * g(rng), 0.2 * g(rng), 1)), glm::dvec3(u(rng), u(rng), u(rng)),
                     horizon.data());
    }
    setup.footprint = normalizeMoments(acc.result(), MapSet{});
    for (int i = 0; i < 1024; ++i) {
      glm::dvec3 d(g(rng), g(rng), std::abs(g(rng)));
      setup.dirs.push_back(glm::normalize(d));
    }
    return setup;
  }();
  return s;
}

void BM_Shade(benchmark::State& state) {
  const Variant variant = static_cast<Variant>(state.range(0));
  const Setup& s = setup();
  size_t i = 0;
  for (auto _ : state) {
    const glm::dvec3& l = s.dirs[i & 1023];
    const glm::dvec3& v = s.dirs[(i * 7 + 3) & 1023];
    benchmark::DoNotOptimize(shadeVariant(variant, s.footprint, s.material, s.coarse, l, v));
    ++i;
  }
  state.SetLabel(std::string(variantId(variant)) + " " + std::string(variantName(variant)));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_BaseMaterial(benchmark::State& state) {
  const Setup& s = setup();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(shadeBaseMaterial(glm::dvec3(0, 0, 1), s.dirs[i & 1023], s.dirs[(i * 7 + 3) & 1023],
                                               glm::dvec3(0.5), s.material));
    ++i;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

BENCHMARK(BM_BaseMaterial);
BENCHMARK(BM_Shade)->DenseRange(0, 5);

}  // namespace

BENCHMARK_MAIN();
