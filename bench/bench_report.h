// What `aplod bench` reports: a table per benchmark on the console, bench.csv (one row per
// figure: benchmark, metric, value, unit, peer, peer value, ratio) and bench.html (the
// render benchmark's plots of run time against error).
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "bench/bake_compare.h"
#include "bench/render_compare.h"
#include "bench/simplify_compare.h"
#include "util/child_process.h"
#include "util/memory.h"

namespace aplod {

class BenchCsv {
 public:
  // A figure with its peer; empty strings leave a column blank.
  void row(const std::string& benchmark, const std::string& metric, const std::string& value, const std::string& unit,
           const std::string& peer = "", const std::string& peer_value = "", const std::string& ratio = "");
  std::string text() const { return "benchmark,metric,value,unit,peer,peer_value,ratio\n" + rows_; }

 private:
  std::string rows_;
};

// A number as bench.csv writes it (8 significant digits).
std::string benchNumber(double value);

// The larger mesh collection next to the repository (APLOD_SHARED_DATA/meshes, else
// ../shared/data/meshes beside the source tree), if this checkout has it.
std::optional<std::filesystem::path> sharedMeshes();

struct SimplifySummary {
  size_t meshes = 0;
  double time_ratio = 1, error_ratio = 1;  // the default engine's, geometric means over the meshes
};
// The simplify benchmark's per-mesh table and rows (each engine against meshoptimizer, the
// last of each mesh's rows; aplod's threaded time against its one-thread time), and the
// default engine's totals and geometric means.
SimplifySummary reportSimplify(const std::vector<SimplifyBenchRow>& rows, double fraction, int runs, std::ostream& out,
                               BenchCsv& csv);

// The bake's throughput against Embree's raw throughput on rays of the same kinds and counts
// (bench/bake_compare.h says which).
void reportBake(const BakeBenchResult& result, int threads, std::ostream& out, BenchCsv& csv);
// One build of the scaling benchmark: its input's triangles, the child's wall time and peak
// memory, and its stages (aplod build --timings).
struct ScalePoint {
  size_t triangles = 0;
  ChildRun run;
  std::vector<StageClock::Stage> stages;
};
// The scaling benchmark's table (each stage's time and peak memory against the triangles),
// the growth exponent of each (the slope in log-log from the smallest build to the largest,
// set against n log n's over the same range), its rows and two log-log plots.
void reportScale(const std::vector<ScalePoint>& points, std::ostream& out, BenchCsv& csv, std::string& html);

// One whole build's wall time and peak memory, against its targets.
void reportBuild(const std::string& name, const ChildRun& run, double target_seconds, double target_bytes,
                 std::ostream& out, BenchCsv& csv);

// One render benchmark input: its table rows, the equal-error speedup (the first input's
// also as the headline row) and its plot for bench.html.
void reportRender(const RenderBenchResult& result, bool headline, std::ostream& out, BenchCsv& csv, std::string& html);

// bench.html around the render benchmark's sections.
std::string benchPage(const std::string& sections);

}  // namespace aplod
