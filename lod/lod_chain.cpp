#include "lod/lod_chain.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <glm/geometric.hpp>

#include "lod/hausdorff.h"
#include "mesh/mesh_clean.h"

namespace aplod {

namespace {

// The full mesh's side of the measure, made once for every level: its closest-point queries
// and its samples.
struct FullMeasure {
  SurfaceQuery query;
  HausdorffSamples samples;
  FullMeasure(const Mesh& welded, size_t samples_) : query(welded), samples(welded, samples_) {}
};

// A level's measured error: its degenerate faces dropped (collapses can leave exact slivers;
// readers drop them), then its symmetric Hausdorff distance to the welded full mesh.

HausdorffResult measureLevel(const FullMeasure& full, Mesh& level) {
  removeDegenerateFaces(level);
  const SurfaceQuery query(level);
  return hausdorffDistance(full.samples, full.query, level, query);
}

// The coarsest simplification of `from` (the full mesh or the level before) whose error is at most
// `target`: a search over triangle counts below from's, each candidate simplified from
// `from` and measured. The error of a simplification falls roughly as 1 / triangles, so each
// guess scales the last by error / target (kept inside the bracket of counts known to meet
// the target and counts known not to), until the bracket is within 5% or after 10 tries.
// Empty where not even the count just below from's meets it.
struct Searched {
  Mesh mesh;  // positions and triangles, cleaned of degenerate faces
  size_t target = 0;
};
std::optional<Searched> searchErrorTarget(const FullMeasure& full, const Mesh& from, double target,
                                          const LodOptions& o) {
  std::optional<Searched> best;
  size_t meets = 0, fails = 4;  // counts known to meet the target (0: none yet) and not to
  const size_t top = from.triangleCount() > 1 ? from.triangleCount() - 1 : 0;
  if (top < 4) return best;
  size_t guess = std::max<size_t>(4, top / 4);
  for (int attempt = 0; attempt < 10; ++attempt) {
    std::vector<Mesh> made = simplifyChain(from, {guess}, o.engine, {}, o.lock_border);
    if (made.empty()) break;
    const double e = measureLevel(full, made.back()).value();
    const size_t got = made.back().triangleCount();
    if (e <= target) {
      if (!best || got < best->mesh.triangleCount()) best = Searched{std::move(made.back()), guess};
      meets = meets == 0 ? guess : std::min(meets, guess);
    } else {
      fails = std::max(fails, guess);
    }
    const size_t hi = meets == 0 ? top : meets;
    if (hi <= fails + std::max<size_t>(1, fails / 20)) break;  // the bracket is within 5%
    // The error's scaling law, safeguarded: where it would not land in the middle half of
    // the bracket (in log: near an end, or outside; an error that plateaus over a range of
    // counts, as a scan's worst spot can), the bracket's midpoint instead.
    const double lo = std::log(double(fails)), up = std::log(double(hi)), quarter = 0.25 * (up - lo);
    double x = std::log(double(guess) * std::max(e, 1e-300) / target);
    if (!(x >= lo + quarter && x <= up - quarter)) x = 0.5 * (lo + up);
    const size_t next = std::clamp(static_cast<size_t>(std::llround(std::exp(x))), fails + 1, hi);
    if (next == guess) break;
    guess = next;
  }
  return best;
}

// Measures each of `meshes` (simplified from `welded`, target counts `targets`) against the
// full mesh and appends it to the chain as a level: degenerate faces dropped, Hausdorff
// distance, the chain's non-decreasing error, attributes transferred. The levels are
// measured at once (each in parallel too), so that one's serial parts (its tree, its
// samples) overlap another's queries; the same figures as one after another.
void appendLevels(LodChain& chain, const Mesh& full, const Mesh& welded, const FullMeasure& measure,
                  std::vector<Mesh>& meshes, const std::vector<size_t>& targets, const LodOptions& o) {
  // Attributes come from the full mesh as loaded: the same tree where welding changed
  // nothing (no seams), else its own.
  const bool same = full.positions == welded.positions && full.triangles == welded.triangles;
  std::optional<SurfaceQuery> own_attribute_query;
  if (!same) own_attribute_query.emplace(full);
  const SurfaceQuery& attribute_query = same ? measure.query : *own_attribute_query;
  std::vector<LodLevel> levels(meshes.size());
  std::vector<HausdorffResult> measured(meshes.size());
  std::mutex progress_lock;  // the levels finish on any thread, the progress is told one at a time
  size_t finished = 0;
  tbb::parallel_for(size_t{0}, meshes.size(), [&](size_t i) {
    LodLevel& level = levels[i];
    level.mesh = std::move(meshes[i]);
    level.mesh.source = full.source;
    level.target = targets[i];
    measured[i] = measureLevel(measure, level.mesh);
    transferAttributes(level.mesh, full, attribute_query, o.keep_creases_deg);
    const std::lock_guard<std::mutex> lock(progress_lock);
    reportProgress(o.progress, 0.7 + 0.3 * double(++finished) / double(meshes.size()));
  });
  double error = 0;
  for (size_t i = 0; i < levels.size(); ++i) {
    chain.hausdorff_samples = std::max(measured[i].samples_a, measured[i].samples_b);
    levels[i].hausdorff = measured[i].value();
    error = std::max(error, levels[i].hausdorff);
    levels[i].error = error;
    chain.levels.push_back(std::move(levels[i]));
  }
}

// --target-error: one level per error, each the coarsest that meets it.
LodChain buildErrorTargetChain(const Mesh& full, const LodOptions& o, LodChain chain) {
  const Mesh welded = positionWelded(full);
  const FullMeasure measure(welded, o.hausdorff_samples);
  std::vector<Mesh> meshes;
  std::vector<size_t> targets;
  std::string missed;
  for (size_t i = 0; i < o.target_errors.size(); ++i) {
    const LodOptions::TargetError& t = o.target_errors[i];
    const double target = t.of_diameter ? t.value * 2 * chain.sphere.radius : t.value;
    const Mesh& from = meshes.empty() ? welded : meshes.back();
    std::optional<Searched> found = searchErrorTarget(measure, from, target, o);
    reportProgress(o.progress, 0.7 * double(i + 1) / o.target_errors.size());
    if (!found) {
      missed += (missed.empty() ? "" : ", ") + std::to_string(target);
      continue;
    }
    targets.push_back(found->target);
    meshes.push_back(std::move(found->mesh));
  }
  appendLevels(chain, full, welded, measure, meshes, targets, o);
  chain.stopped = "made " + std::to_string(meshes.size()) + " of the " + std::to_string(o.target_errors.size()) +
                  " levels asked for by their error";
  if (!missed.empty())
    chain.stopped += "; no coarser level meets the error " + missed + " (the level before has more already, or the " +
                     std::string(simplifierName(o.engine)) + " simplifier cannot remove a triangle within it)";
  return chain;
}

}  // namespace

LodChain buildLodChain(const Mesh& full, const LodOptions& o) {
  LodChain chain;
  chain.sphere = boundingSphere(full);
  chain.levels.push_back(LodLevel{full, 0, 0, 0});
  if (!o.target_errors.empty()) return buildErrorTargetChain(full, o, std::move(chain));

  std::vector<size_t> targets;
  size_t left_out = 0;  // explicit levels not below the full mesh
  if (!o.triangles.empty() || !o.ratios.empty()) {
    std::vector<size_t> asked = o.triangles;
    for (double r : o.ratios) asked.push_back(static_cast<size_t>(std::llround(r * full.triangleCount())));
    for (size_t target : asked) {
      // Decreasing as asked (the CLI checks), but rounding may make two ratios one count.
      if (target >= full.triangleCount() || target < 4 || (!targets.empty() && target >= targets.back()))
        ++left_out;
      else
        targets.push_back(target);
    }
  } else {
    for (double t = full.triangleCount() * o.ratio;; t *= o.ratio) {
      const size_t target = static_cast<size_t>(std::llround(t));
      if (o.levels > 0 ? static_cast<int>(targets.size()) >= o.levels : target < o.min_triangles) break;
      if (target < 4) break;  // a closed surface needs four
      targets.push_back(target);
    }
  }
  const std::string left_out_text =
      left_out == 0
          ? ""
          : "; " + std::to_string(left_out) + " level(s) asked for left out: not between 4 and the " +
                std::to_string(full.triangleCount()) + " triangles of the full mesh, or not below the level before";
  if (targets.empty()) {
    chain.stopped = "the mesh has too few triangles for a coarser level" + left_out_text;
    return chain;
  }
  const Mesh welded = positionWelded(full);
  auto progress = [&](double f) { reportProgress(o.progress, 0.7 * f); };
  // The full mesh's tree and samples are made while the chain is simplified.
  std::vector<Mesh> meshes;
  std::optional<FullMeasure> measure;
  tbb::parallel_invoke([&] { meshes = simplifyChain(welded, targets, o.engine, progress, o.lock_border); },
                       [&] { measure.emplace(welded, o.hausdorff_samples); });
  const size_t made = meshes.size();
  appendLevels(chain, full, welded, *measure, meshes, targets, o);
  const size_t last = chain.levels.back().mesh.triangleCount();
  if (made < targets.size() || (made > 0 && last > targets[made - 1] + targets[made - 1] / 20))
    chain.stopped = "level " + std::to_string(chain.levels.size() - (made == 0 ? 0 : 1)) + " could not reach " +
                    std::to_string(targets[std::min(made, targets.size() - 1)]) + " triangles (the " +
                    std::string(simplifierName(o.engine)) + " simplifier found no more legal collapses)";
  else if (!o.triangles.empty() || !o.ratios.empty())
    chain.stopped = "made the " + std::to_string(targets.size()) + " levels asked for";
  else
    chain.stopped = o.levels > 0
                        ? "made the " + std::to_string(o.levels) + " levels asked for"
                        : "the next level would have fewer than " + std::to_string(o.min_triangles) + " triangles";
  chain.stopped += left_out_text;
  return chain;
}

void transferAttributes(Mesh& coarse, const Mesh& fine, const SurfaceQuery& fine_query, double crease_deg) {
  coarse.normals = computeVertexNormals(coarse.positions, coarse.triangles);
  if (crease_deg > 0) splitCreaseNormals(coarse, crease_deg);
  coarse.colors.clear();
  coarse.material = fine.material;
  if (!fine.hasColors() && !(fine.texture && fine.hasUvs()) && !fine.hasFaceMaterials()) return;
  coarse.colors.resize(coarse.positions.size());
  for (size_t v = 0; v < coarse.positions.size(); ++v) {
    const SurfaceQuery::Closest c = fine_query.closest(glm::dvec3(coarse.positions[v]));
    const glm::uvec3 t = fine.triangles[c.face];
    if (fine.hasColors()) {
      coarse.colors[v] =
          glm::vec3(c.barycentric.x * glm::dvec3(fine.colors[t.x]) + c.barycentric.y * glm::dvec3(fine.colors[t.y]) +
                    c.barycentric.z * glm::dvec3(fine.colors[t.z]));
    } else if (const Texture* texture = fine.faceTexture(c.face); texture && fine.hasUvs()) {
      const glm::vec2 uv = float(c.barycentric.x) * fine.corner_uvs[3 * c.face] +
                           float(c.barycentric.y) * fine.corner_uvs[3 * c.face + 1] +
                           float(c.barycentric.z) * fine.corner_uvs[3 * c.face + 2];
      coarse.colors[v] = texture->sample(uv);
    } else {
      coarse.colors[v] = fine.faceMaterial(c.face).base_color;
    }
  }
}

}  // namespace aplod
