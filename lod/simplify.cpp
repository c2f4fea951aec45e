#include "lod/simplify.h"

#include "lod/quadric_simplify.h"
#include "lod/simplify_cgal.h"
#include "lod/simplify_openmesh.h"
#include "mesh/mesh_clean.h"
#include "util/check.h"

namespace aplod {

std::string_view simplifierName(Simplifier s) {
  switch (s) {
    case Simplifier::Aplod:
      return "aplod";
    case Simplifier::OpenMesh:
      return "openmesh";
    case Simplifier::OpenMeshMultipleChoice:
      return "openmesh-mc";
    case Simplifier::Cgal:
      return "cgal";
  }
  return "";
}

std::optional<Simplifier> parseSimplifier(std::string_view name) {
  for (Simplifier s : {Simplifier::Aplod, Simplifier::Cgal, Simplifier::OpenMesh, Simplifier::OpenMeshMultipleChoice})
    if (simplifierName(s) == name) return s;
  return std::nullopt;
}

Mesh positionWelded(const Mesh& mesh) {
  RawMesh raw;
  raw.positions = mesh.positions;
  raw.corners.reserve(3 * mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles) raw.addPolygon(&t.x, 3);
  auto cleaned = cleanMesh(std::move(raw), mesh.source);
  // A mesh that loaded cleanly has faces left after welding; an empty result means it had
  // none to begin with.
  return cleaned ? std::move(cleaned.value()) : Mesh{};
}

std::vector<Mesh> simplifyChain(const Mesh& welded, const std::vector<size_t>& targets, Simplifier engine,
                                const ProgressFn& progress, bool lock_border) {
  checkMesh(welded);
  CHECK(!lock_border || engine == Simplifier::Aplod);                                // the CLI refuses the others
  for (size_t i = 1; i < targets.size(); ++i) CHECK_LT(targets[i], targets[i - 1]);  // each level coarser
  if (welded.triangles.empty()) return {};
  switch (engine) {
    case Simplifier::Aplod:
      return simplifyQuadricChain(welded, targets, progress, lock_border);
    case Simplifier::OpenMesh:
      return simplifyOpenMeshChain(welded, targets, false, progress);
    case Simplifier::OpenMeshMultipleChoice:
      return simplifyOpenMeshChain(welded, targets, true, progress);
    case Simplifier::Cgal: {
      std::vector<Mesh> levels;
      const Mesh* previous = &welded;
      for (size_t i = 0; i < targets.size(); ++i) {
        Mesh next = simplifyCgal(*previous, targets[i]);
        const bool removed = next.triangleCount() < previous->triangleCount();
        const bool reached = next.triangleCount() <= targets[i] + targets[i] / 20;
        if (removed) levels.push_back(std::move(next));
        reportProgress(progress, double(i + 1) / targets.size());
        if (!removed || !reached) break;
        previous = &levels.back();
      }
      return levels;
    }
  }
  return {};
}

}  // namespace aplod
