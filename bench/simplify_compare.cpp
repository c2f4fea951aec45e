#include "bench/simplify_compare.h"

#include <chrono>
#include <limits>

#include <meshoptimizer.h>
#include <tbb/global_control.h>

#include "lod/hausdorff.h"
#include "lod/simplify.h"
#include "util/check.h"

namespace aplod {

Mesh simplifyMeshoptimizer(const Mesh& welded, size_t target_triangles) {
  std::vector<unsigned int> indices(3 * welded.triangles.size()), out(indices.size());
  for (size_t f = 0; f < welded.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = welded.triangles[f][k];
  float error = 0;
  const size_t count =
      meshopt_simplify(out.data(), indices.data(), indices.size(), &welded.positions[0].x, welded.positions.size(),
                       sizeof(glm::vec3), 3 * target_triangles, std::numeric_limits<float>::max(), 0, &error);
  Mesh m;
  std::vector<uint32_t> remap(welded.positions.size(), UINT32_MAX);
  for (size_t i = 0; i + 2 < count; i += 3) {
    glm::uvec3 t;
    for (int k = 0; k < 3; ++k) {
      uint32_t& r = remap[out[i + k]];
      if (r == UINT32_MAX)
        r = static_cast<uint32_t>(m.positions.size()), m.positions.push_back(welded.positions[out[i + k]]);
      t[k] = r;
    }
    m.triangles.push_back(t);
  }
  return m;
}

namespace {

// The time `simplify` takes on at most `threads` threads, and its result.
template <class F>
double timed(int threads, F&& simplify, Mesh& result) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  const auto start = std::chrono::steady_clock::now();
  result = simplify();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::vector<SimplifyBenchRow> runSimplifyBench(const std::vector<SimplifyBenchInput>& inputs, double target_fraction,
                                               const std::vector<std::string>& engine_names, int runs, int threads,
                                               size_t samples, const ProgressFn& progress) {
  std::vector<SimplifyBenchRow> rows;
  std::vector<std::string> engines = engine_names;
  engines.push_back("meshoptimizer");
  size_t step = 0;
  for (const SimplifyBenchInput& input : inputs) {
    const Mesh welded = positionWelded(input.mesh);
    const SurfaceQuery full_query(welded);
    const size_t target = std::max<size_t>(4, static_cast<size_t>(welded.triangleCount() * target_fraction));
    // The engines take turns run by run, so that a slow spell of a shared machine falls on
    // all of them rather than on one; each keeps its fastest run.
    std::vector<SimplifyBenchRow> mesh_rows(engines.size());
    std::vector<Mesh> results(engines.size());
    for (size_t e = 0; e < engines.size(); ++e) {
      SimplifyBenchRow& row = mesh_rows[e];
      row.mesh = input.name;
      row.engine = engines[e];
      row.input_triangles = welded.triangleCount();
      row.target = target;
      row.diagonal = computeBounds(welded.positions).diagonal();
      row.seconds = std::numeric_limits<double>::infinity();
    }
    for (int r = 0; r < runs; ++r)
      for (size_t e = 0; e < engines.size(); ++e) {
        const std::string& engine = engines[e];
        auto simplify = [&] {
          if (engine == "meshoptimizer") return simplifyMeshoptimizer(welded, target);
          std::vector<Mesh> chain = simplifyChain(welded, {target}, *parseSimplifier(engine));
          return chain.empty() ? welded : std::move(chain.back());
        };
        SimplifyBenchRow& row = mesh_rows[e];
        row.seconds = std::min(row.seconds, timed(1, simplify, results[e]));
        if (engine == "aplod" && threads > 1) {
          Mesh threaded;
          const double seconds = timed(threads, simplify, threaded);
          row.seconds_threaded = r == 0 ? seconds : std::min(row.seconds_threaded, seconds);
          CHECK(threaded.triangles == results[e].triangles);  // the thread count never changes the result
        }
      }
    for (size_t e = 0; e < engines.size(); ++e) {
      SimplifyBenchRow& row = mesh_rows[e];
      row.triangles = results[e].triangleCount();
      const SurfaceQuery query(results[e]);
      row.hausdorff = hausdorffDistance(welded, full_query, results[e], query, samples).value();
      rows.push_back(row);
      reportProgress(progress, double(++step) / (inputs.size() * engines.size()));
    }
  }
  return rows;
}

}  // namespace aplod
