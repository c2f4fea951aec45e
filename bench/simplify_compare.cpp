#include "bench/simplify_compare.h"

#include <chrono>
#include <limits>

#include <meshoptimizer.h>

#include "lod/hausdorff.h"
#include "lod/simplify.h"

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

std::vector<SimplifyBenchRow> runSimplifyBench(const std::vector<SimplifyBenchInput>& inputs, double target_fraction,
                                               int runs, size_t samples, const ProgressFn& progress) {
  std::vector<SimplifyBenchRow> rows;
  const char* engines[] = {"aplod", "cgal", "openmesh", "openmesh-mc", "meshoptimizer"};
  size_t step = 0;
  for (const SimplifyBenchInput& input : inputs) {
    const Mesh welded = positionWelded(input.mesh);
    const SurfaceQuery full_query(welded);
    const size_t target = std::max<size_t>(4, static_cast<size_t>(welded.triangleCount() * target_fraction));
    for (const char* engine : engines) {
      SimplifyBenchRow row{input.name,
                           engine,
                           welded.triangleCount(),
                           target,
                           0,
                           std::numeric_limits<double>::infinity(),
                           0,
                           computeBounds(welded.positions).diagonal()};
      Mesh result;
      for (int r = 0; r < runs; ++r) {
        const auto start = std::chrono::steady_clock::now();
        if (std::string(engine) == "meshoptimizer") {
          result = simplifyMeshoptimizer(welded, target);
        } else {
          std::vector<Mesh> chain = simplifyChain(welded, {target}, *parseSimplifier(engine));
          result = chain.empty() ? welded : std::move(chain.back());
        }
        row.seconds =
            std::min(row.seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      }
      row.triangles = result.triangleCount();
      const SurfaceQuery query(result);
      row.hausdorff = hausdorffDistance(welded, full_query, result, query, samples).value();
      rows.push_back(row);
      reportProgress(progress, double(++step) / (inputs.size() * std::size(engines)));
    }
  }
  return rows;
}

}  // namespace aplod
