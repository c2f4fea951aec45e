#include "bench/bench_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

std::optional<std::filesystem::path> sharedMeshes() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("APLOD_SHARED_DATA"); env && *env) {
    if (fs::is_directory(fs::path(env) / "meshes")) return fs::path(env) / "meshes";
    return std::nullopt;
  }
  const fs::path guess = fs::path(APLOD_SOURCE_DIR).parent_path() / "shared" / "data" / "meshes";
  if (fs::is_directory(guess)) return guess;
  return std::nullopt;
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
  out << "mesh                 triangles  engine          result     time ms  x meshopt  error      x meshopt  "
         "threads ms  speedup\n";
  double total = 0, peer_total = 0, log_time_ratio = 0, log_error_ratio = 0, mean_error = 0, peer_mean_error = 0;
  SimplifySummary summary;
  for (size_t i = 0; i < rows.size(); ++i) {
    const SimplifyBenchRow& r = rows[i];
    size_t last = i;  // meshoptimizer, the last of each mesh's rows
    while (rows[last].engine != "meshoptimizer") ++last;
    const SimplifyBenchRow& peer = rows[last];
    const double time_ratio = r.seconds / std::max(peer.seconds, 1e-9);
    const double error = r.hausdorff / r.diagonal, peer_error = peer.hausdorff / peer.diagonal;
    const double error_ratio = peer_error > 0 ? error / peer_error : 1.0;
    out << printed("%-20s %10s  %-13s %8s %11.1f %10.2f  %.3e %10.2f", r.mesh.c_str(),
                   withCommas(r.input_triangles).c_str(), r.engine.c_str(), withCommas(r.triangles).c_str(),
                   1000 * r.seconds, time_ratio, error, error_ratio);
    if (r.seconds_threaded > 0) {
      out << printed(" %11.1f %8.2f", 1000 * r.seconds_threaded, r.seconds / r.seconds_threaded);
      csv.row("simplify", "time_threaded:" + r.mesh + ":" + r.engine, benchNumber(r.seconds_threaded), "s",
              "one thread", benchNumber(r.seconds), benchNumber(r.seconds / r.seconds_threaded));
    }
    out << "\n";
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
  const double ratio = r.rawSeconds() / r.bake_seconds;
  std::string passes;
  for (const double s : r.bake_pass_seconds) passes += (passes.empty() ? "" : ", ") + secondsText(s);
  out << "bake of " << r.mesh << " (" << withCommas(r.triangles) << " triangles) into its LOD 1 ("
      << withCommas(r.lod_triangles) << " triangles, " << r.width << "x" << r.height << ", every map), " << threads
      << " threads:\n"
      << "  bake        " << withCommas(r.closest_rays) << " closest-hit + " << withCommas(r.occlusion_rays)
      << " occlusion rays in " << secondsText(r.bake_seconds) << " (fastest of " << passes << ")"
      << ": " << fixed(r.bakeRaysPerSecond() / 1e6, 2) << " M rays/s\n"
      << "  Embree raw  the same rays replayed: " << secondsText(r.raw_bake_order_seconds) << " in the bake's order, "
      << secondsText(r.raw_sorted_seconds)
      << " Morton sorted (fastest of 3 each): " << fixed(r.rawRaysPerSecond() / 1e6, 2) << " M rays/s\n"
      << "  ratio       " << fixed(ratio, 2) << " of Embree's raw throughput on the same rays (target >= 0.9)\n";
  csv.row("bake", "ray_throughput", benchNumber(r.bakeRaysPerSecond()), "rays/s", "embree_raw",
          benchNumber(r.rawRaysPerSecond()), benchNumber(ratio));
  csv.row("bake", "rays_per_s:" + r.mesh, benchNumber(r.bakeRaysPerSecond()), "rays/s", "embree_raw",
          benchNumber(r.rawRaysPerSecond()), benchNumber(ratio));
  csv.row("bake", "replay_bake_order:" + r.mesh, benchNumber(r.raw_bake_order_seconds), "s", "morton_sorted",
          benchNumber(r.raw_sorted_seconds), benchNumber(r.raw_bake_order_seconds / r.raw_sorted_seconds));
  for (size_t i = 0; i < r.bake_pass_seconds.size(); ++i)
    csv.row("bake", "bake_seconds:" + r.mesh + ":run_" + std::to_string(i + 1), benchNumber(r.bake_pass_seconds[i]),
            "s");
  csv.row("bake", "closest_rays:" + r.mesh, std::to_string(r.closest_rays), "rays");
  csv.row("bake", "occlusion_rays:" + r.mesh, std::to_string(r.occlusion_rays), "rays");
}

void reportBuild(const std::string& name, const ChildRun& run, double target_seconds, double target_bytes,
                 std::ostream& out, BenchCsv& csv) {
  out << "  build       " << name << ": " << secondsText(run.seconds) << " wall"
      << (target_seconds > 0 ? " (target <= " + fixed(target_seconds, 0) + " s)" : "") << ", peak memory "
      << bytesText(run.peak_bytes) << " (target <= " << bytesText(static_cast<size_t>(target_bytes)) << ")\n";
  csv.row("bake", "build_seconds:" + name, benchNumber(run.seconds), "s", "target", benchNumber(target_seconds),
          benchNumber(run.seconds / target_seconds));
  csv.row("bake", "build_peak_memory:" + name, std::to_string(run.peak_bytes), "bytes", "target",
          benchNumber(target_bytes), benchNumber(run.peak_bytes / target_bytes));
}

void reportScale(const std::vector<ScalePoint>& points, std::ostream& out, BenchCsv& csv, std::string& html) {
  if (points.size() < 2) return;
  // The stages, in the builds' order, and the whole build as a stage of its own.
  std::vector<std::string> names;
  for (const StageClock::Stage& s : points.front().stages) names.push_back(s.name);
  names.push_back("build");
  auto figure = [&](const ScalePoint& p, const std::string& name, bool memory) -> double {
    if (name == "build") return memory ? double(p.run.peak_bytes) : p.run.seconds;
    for (const StageClock::Stage& s : p.stages)
      if (s.name == name) return memory ? double(s.peak_bytes) : s.seconds;
    return 0;
  };
  const double n0 = double(points.front().triangles), n1 = double(points.back().triangles);
  const double nlogn = std::log(n1 * std::log(n1) / (n0 * std::log(n0))) / std::log(n1 / n0);
  out << "scale: default builds of the bumpy sphere, wall time and peak memory per stage (--timings; 'build' is the "
         "whole process: its wall time, and its peak, the largest of its stages')\n";
  out << printed("%-10s", "stage");
  for (const ScalePoint& p : points) out << printed(" %17s", (withCommas(p.triangles) + " tris").c_str());
  out << "   growth (n log n: " << fixed(nlogn, 2) << ")\n";
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#000000"};
  std::vector<PlotSeries> times, memories;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    PlotSeries t{name, colors[k % std::size(colors)], {}, name == "build"},
        m{name, colors[k % std::size(colors)], {}, name == "build"};
    out << printed("%-10s", name.c_str());
    for (const ScalePoint& p : points) {
      const double seconds = figure(p, name, false), bytes = figure(p, name, true);
      out << printed(" %7.2f s %6.0f MiB", seconds, bytes / (1024.0 * 1024.0));
      csv.row("scale", "seconds:" + name + ":" + std::to_string(p.triangles), benchNumber(seconds), "s");
      csv.row("scale", "peak_bytes:" + name + ":" + std::to_string(p.triangles), benchNumber(bytes), "bytes");
      t.points.emplace_back(double(p.triangles), seconds);
      m.points.emplace_back(double(p.triangles), bytes / (1024.0 * 1024.0));
    }
    // The slope in log-log of the time from the smallest build to the largest.
    const double t0 = figure(points.front(), name, false), t1 = figure(points.back(), name, false);
    const double growth = t0 > 0 && t1 > 0 ? std::log(t1 / t0) / std::log(n1 / n0) : 0;
    const double m0 = figure(points.front(), name, true), m1 = figure(points.back(), name, true);
    const double memory_growth = m0 > 0 && m1 > 0 ? std::log(m1 / m0) / std::log(n1 / n0) : 0;
    out << printed("   time n^%.2f, memory n^%.2f%s\n", growth, memory_growth,
                   growth > nlogn + 0.1 ? "  (worse than n log n)" : "");
    csv.row("scale", "time_growth:" + name, benchNumber(growth), "exponent", "n_log_n", benchNumber(nlogn),
            benchNumber(growth / nlogn));
    csv.row("scale", "memory_growth:" + name, benchNumber(memory_growth), "exponent");
    times.push_back(std::move(t));
    memories.push_back(std::move(m));
  }
  html += "<h2>Scaling: the bumpy sphere from " + withCommas(points.front().triangles) + " to " +
          withCommas(points.back().triangles) +
          " triangles</h2>\n<p>Wall time and peak memory of each stage of a default "
          "build (aplod build --timings); n log n grows as n^" +
          fixed(nlogn, 2) + " over this range.</p>\n" + svgPlot(times, "triangles", "seconds") + "\n" +
          svgPlot(memories, "triangles", "peak MiB") + "\n";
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
  // The LOD frame's parts against the reference's 1-spp frame of the full mesh.
  const RenderBenchPoint& one = r.points.front();
  const double parts_ratio = r.lod_unshadowed.ms / std::max(one.ms, 1e-9);
  for (const RenderBenchPoint* p : {&r.lod_unshadowed, &r.lod_filtered})
    out << printed("%-30s %-10s %6d %10.2f %10.4f %12.4f\n", r.name.c_str(),
                   p == &r.lod_unshadowed ? "lod, no shadow" : "lod, filtered shadow", p->spp, p->ms, p->rel_rmse,
                   p->rel_rmse_silhouette);
  out << "  " << r.name << ": the LOD's primary rays, map lookups and shading " << fixed(r.lod_unshadowed.ms, 2)
      << " ms, " << fixed(parts_ratio, 2) << "x the reference's 1-spp frame (" << fixed(one.ms, 2)
      << " ms); shadows: binary +" << fixed(lod.ms - r.lod_unshadowed.ms, 2) << " ms (rel RMSE "
      << fixed(r.lod_unshadowed.rel_rmse, 4) << " -> " << fixed(lod.rel_rmse, 4) << "), filtered +"
      << fixed(r.lod_filtered.ms - r.lod_unshadowed.ms, 2) << " ms (-> " << fixed(r.lod_filtered.rel_rmse, 4) << ")\n";
  // What the unshadowed frame costs beyond V0's rays and hits: its footprints, map lookups
  // and shading (V0's base-material shade subtracted with them).
  const double lookups_ms = std::max(r.lod_unshadowed.ms - r.lod_coarse.ms, 0.0);
  const double lookups_ratio = lookups_ms / std::max(one.ms, 1e-9);
  out << "  " << r.name << ": of which the primary rays and hits (V0) " << fixed(r.lod_coarse.ms, 2)
      << " ms, the footprints, map lookups and shading beyond them " << fixed(lookups_ms, 2)
      << " ms: " << fixed(lookups_ratio, 2) << "x the reference's 1-spp frame (target <= 1)\n";
  csv.row("render", "lod_unshadowed_ms:" + r.name, benchNumber(r.lod_unshadowed.ms), "ms", "reference_1spp",
          benchNumber(one.ms), benchNumber(parts_ratio));
  csv.row("render", "lod_coarse_unshadowed_ms:" + r.name, benchNumber(r.lod_coarse.ms), "ms", "reference_1spp",
          benchNumber(one.ms), benchNumber(r.lod_coarse.ms / std::max(one.ms, 1e-9)));
  csv.row("render", "lod_lookups_shading_ms:" + r.name, benchNumber(lookups_ms), "ms", "reference_1spp",
          benchNumber(one.ms), benchNumber(lookups_ratio));
  csv.row("render", "lod_binary_shadow_ms:" + r.name, benchNumber(lod.ms - r.lod_unshadowed.ms), "ms", "rel_rmse",
          benchNumber(lod.rel_rmse), benchNumber(r.lod_unshadowed.rel_rmse));
  csv.row("render", "lod_filtered_shadow_ms:" + r.name, benchNumber(r.lod_filtered.ms - r.lod_unshadowed.ms), "ms",
          "rel_rmse", benchNumber(r.lod_filtered.rel_rmse), benchNumber(r.lod_unshadowed.rel_rmse));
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
