#include "bench/bench_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "util/format.h"
#include "verify/report_html.h"

namespace aplod {

namespace {

std::string printed(const char* format, auto... values) {
  char line[256];
  std::snprintf(line, sizeof line, format, values...);
  return line;
}

}  // namespace

void BenchCsv::row(const std::string& benchmark, const std::string& metric, const std::string& value,
                   const std::string& unit, const std::string& peer, const std::string& peer_value,
                   const std::string& ratio) {
  rows_ += benchmark + "," + metric + "," + value + "," + unit + "," + peer + "," + peer_value + "," + ratio + "\n";
}

std::string benchNumber(double v) {
  std::ostringstream s;
  s.precision(8);
  s << v;
  return s.str();
}

SimplifySummary reportSimplify(const std::vector<SimplifyBenchRow>& rows, double fraction, int runs, std::ostream& out,
                               BenchCsv& csv) {
  out << "simplify to " << fixed(100 * fraction, 1) << "% of the triangles; time: fastest of " << runs
      << " runs, one thread; error: symmetric Hausdorff / bounding-box diagonal\n";
  out << "mesh                 triangles  engine          result     time ms  x meshopt  error      x meshopt\n";
  double total = 0, peer_total = 0, log_time_ratio = 0, log_error_ratio = 0, mean_error = 0, peer_mean_error = 0;
  SimplifySummary summary;
  for (size_t i = 0; i < rows.size(); ++i) {
    const SimplifyBenchRow& r = rows[i];
    const SimplifyBenchRow& peer = rows[i - i % 5 + 4];  // meshoptimizer, last of each mesh's five
    const double time_ratio = r.seconds / std::max(peer.seconds, 1e-9);
    const double error = r.hausdorff / r.diagonal, peer_error = peer.hausdorff / peer.diagonal;
    const double error_ratio = peer_error > 0 ? error / peer_error : 1.0;
    out << printed("%-20s %10s  %-13s %8s %11.1f %10.2f  %.3e %10.2f\n", r.mesh.c_str(),
                   withCommas(r.input_triangles).c_str(), r.engine.c_str(), withCommas(r.triangles).c_str(),
                   1000 * r.seconds, time_ratio, error, error_ratio);
    const std::string what = r.mesh + ":" + r.engine;
    csv.row("simplify", "time:" + what, benchNumber(r.seconds), "s", "meshoptimizer", benchNumber(peer.seconds),
            benchNumber(time_ratio));
    csv.row("simplify", "hausdorff:" + what, benchNumber(error), "diagonal", "meshoptimizer", benchNumber(peer_error),
            benchNumber(error_ratio));
    if (r.engine == "aplod") {  // the default engine
      total += r.seconds, peer_total += peer.seconds;
      log_time_ratio += std::log(time_ratio), log_error_ratio += std::log(error_ratio);
      mean_error += error, peer_mean_error += peer_error;
      ++summary.meshes;
    }
  }
  const double meshes = static_cast<double>(std::max<size_t>(summary.meshes, 1));
  summary.time_ratio = std::exp(log_time_ratio / meshes);
  summary.error_ratio = std::exp(log_error_ratio / meshes);
  // Totals and means for the default engine; the ratio is the geometric mean of the per-mesh ratios.
  csv.row("simplify", "time", benchNumber(total), "s", "meshoptimizer", benchNumber(peer_total),
          benchNumber(summary.time_ratio));
  csv.row("simplify", "hausdorff", benchNumber(mean_error / meshes), "diagonal", "meshoptimizer",
          benchNumber(peer_mean_error / meshes), benchNumber(summary.error_ratio));
  return summary;
}

void reportBake(const BakeBenchResult& r, int threads, std::ostream& out, BenchCsv& csv) {
  const double ratio = r.bakeRaysPerSecond() / r.rawRaysPerSecond();
  out << "bake of " << r.mesh << " (" << withCommas(r.triangles) << " triangles) into its LOD 1 ("
      << withCommas(r.lod_triangles) << " triangles, " << r.width << "x" << r.height << ", every map), " << threads
      << " threads:\n"
      << "  bake        " << withCommas(r.closest_rays) << " closest-hit + " << withCommas(r.occlusion_rays)
      << " occlusion rays in " << secondsText(r.bake_seconds) << ": " << fixed(r.bakeRaysPerSecond() / 1e6, 2)
      << " M rays/s\n"
      << "  Embree raw  " << fixed(r.raw_closest_per_s / 1e6, 2) << " M closest-hit/s, "
      << fixed(r.raw_occlusion_per_s / 1e6, 2)
      << " M occlusion/s (up to 4M rays of each kind, fastest of 3): the bake's ray counts in "
      << secondsText(r.rawSeconds()) << ", " << fixed(r.rawRaysPerSecond() / 1e6, 2) << " M rays/s\n"
      << "  ratio       " << fixed(ratio, 2) << " of Embree's raw throughput (target >= 0.5)\n";
  csv.row("bake", "ray_throughput", benchNumber(r.bakeRaysPerSecond()), "rays/s", "embree_raw",
          benchNumber(r.rawRaysPerSecond()), benchNumber(ratio));
  csv.row("bake", "rays_per_s:" + r.mesh, benchNumber(r.bakeRaysPerSecond()), "rays/s", "embree_raw",
          benchNumber(r.rawRaysPerSecond()), benchNumber(ratio));
  csv.row("bake", "closest_rays:" + r.mesh, std::to_string(r.closest_rays), "rays");
  csv.row("bake", "occlusion_rays:" + r.mesh, std::to_string(r.occlusion_rays), "rays");
}

void reportBuild(const std::string& name, const ChildRun& run, double target_seconds, std::ostream& out,
                 BenchCsv& csv) {
  constexpr double kMemoryTarget = 4.0 * 1024 * 1024 * 1024;
  out << "  build       " << name << ": " << secondsText(run.seconds) << " wall"
      << (target_seconds > 0 ? " (target <= " + fixed(target_seconds, 0) + " s)" : "") << ", peak memory "
      << bytesText(run.peak_bytes) << " (target <= 4 GiB)\n";
  if (target_seconds > 0)
    csv.row("bake", "build_seconds:" + name, benchNumber(run.seconds), "s", "target", benchNumber(target_seconds),
            benchNumber(run.seconds / target_seconds));
  else
    csv.row("bake", "build_seconds:" + name, benchNumber(run.seconds), "s");
  csv.row("bake", "build_peak_memory:" + name, std::to_string(run.peak_bytes), "bytes", "target",
          benchNumber(kMemoryTarget), benchNumber(run.peak_bytes / kMemoryTarget));
}

void reportRender(const RenderBenchResult& r, bool headline, std::ostream& out, BenchCsv& csv, std::string& html) {
  const RenderBenchPoint& lod = r.points.back();
  PlotSeries reference{"reference, 1-256 spp", "#000000", {}, false},
      lod_series{"LOD, 1 ray per pixel", "#d62728", {}, false};
  for (const RenderBenchPoint& p : r.points) {
    const std::string renderer = p.renderer == "lod" ? "lod " + std::to_string(r.lod) : "reference";
    out << printed("%-30s %-10s %6d %10.2f %10.4f %12.4f\n", r.name.c_str(), renderer.c_str(), p.spp, p.ms, p.rel_rmse,
                   p.rel_rmse_silhouette);
    const std::string what = p.renderer == "lod" ? "lod_1spp" : "reference_" + std::to_string(p.spp) + "spp";
    csv.row("render", "frame_ms:" + r.name + ":" + what, benchNumber(p.ms), "ms", "rel_rmse", benchNumber(p.rel_rmse),
            benchNumber(p.ms / std::max(lod.ms, 1e-9)));
    csv.row("render", "silhouette:" + r.name + ":" + what, benchNumber(p.rel_rmse_silhouette), "rel_rmse");
    (p.renderer == "lod" ? lod_series : reference).points.emplace_back(p.ms, p.rel_rmse);
  }
  csv.row("render", "lod:" + r.name, std::to_string(r.lod), "lod", "triangles", std::to_string(r.lod_triangles));
  const std::string peer = "reference_spp_" + std::to_string(static_cast<long long>(std::lround(r.equal_error_spp)));
  out << "  " << r.name << ": the LOD (" << withCommas(r.lod_triangles) << " of " << withCommas(r.full_triangles)
      << " triangles) reaches in " << fixed(lod.ms, 2) << " ms the error the reference needs "
      << fixed(r.equal_error_spp, 0) << " spp (" << fixed(r.equal_error_ms, 1) << " ms) for: " << fixed(r.speedup, 1)
      << "x faster\n";
  csv.row("render", "equal_error_speedup:" + r.name, benchNumber(r.speedup), "x", peer, benchNumber(r.equal_error_ms),
          benchNumber(r.speedup));
  if (headline)
    csv.row("render", "equal_error_speedup", benchNumber(r.speedup), "x", peer, benchNumber(r.equal_error_ms),
            benchNumber(r.speedup));
  html += "<h2>" + htmlEscape(r.name) + "</h2>\n<p>LOD " + std::to_string(r.lod) + " (" + withCommas(r.lod_triangles) +
          " triangles) at 1 ray per pixel: " + fixed(r.speedup, 1) + "x faster than the reference at equal error (" +
          fixed(r.equal_error_spp, 0) + " spp).</p>\n" +
          svgPlot({reference, lod_series}, "frame time (ms)", "relative RMSE") + "\n";
}

std::string benchPage(const std::string& sections) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>aplod bench</title><style>"
         "body{font:14px/1.4 sans-serif;margin:24px}.plot text{font:11px sans-serif}</style></head><body>\n"
         "<h1>Run time against error</h1>\n" +
         sections + "</body></html>\n";
}

}  // namespace aplod
