#include "lod/lod_chain.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "lod/hausdorff.h"
#include "mesh/mesh_clean.h"

namespace aplod {

LodChain buildLodChain(const Mesh& full, const LodOptions& o) {
  LodChain chain;
  chain.sphere = boundingSphere(full);
  chain.levels.push_back(LodLevel{full, 0, 0, 0});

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
  std::vector<Mesh> meshes = simplifyChain(welded, targets, o.engine, progress, o.lock_border);

  const SurfaceQuery full_query(welded), attribute_query(full);
  double error = 0;
  for (size_t i = 0; i < meshes.size(); ++i) {
    LodLevel level;
    level.mesh = std::move(meshes[i]);
    level.mesh.source = full.source;
    removeDegenerateFaces(level.mesh);  // collapses can leave exact slivers; readers drop them
    level.target = targets[i];
    const SurfaceQuery query(level.mesh);
    const HausdorffResult h = hausdorffDistance(welded, full_query, level.mesh, query, o.hausdorff_samples);
    chain.hausdorff_samples = std::max(h.samples_a, h.samples_b);
    level.hausdorff = h.value();
    error = std::max(error, level.hausdorff);
    level.error = error;
    transferAttributes(level.mesh, full, attribute_query, o.keep_creases_deg);
    chain.levels.push_back(std::move(level));
    reportProgress(o.progress, 0.7 + 0.3 * double(i + 1) / meshes.size());
  }
  const size_t last = chain.levels.back().mesh.triangleCount();
  if (meshes.size() < targets.size() ||
      (!meshes.empty() && last > targets[meshes.size() - 1] + targets[meshes.size() - 1] / 20))
    chain.stopped = "level " + std::to_string(chain.levels.size() - (meshes.empty() ? 0 : 1)) + " could not reach " +
                    std::to_string(targets[std::min(meshes.size(), targets.size() - 1)]) + " triangles (the " +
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
