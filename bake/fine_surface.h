// The full mesh as the bake and the reference renderer see it: its Embree scene and what
// a hit on it looks like (shading normal and albedo), so that both use exactly the same.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "bake/ray_scene.h"
#include "mesh/mesh.h"

namespace aplod {

class FineSurface {
 public:
  // The mesh must outlive the surface.
  static Result<FineSurface> build(std::shared_ptr<EmbreeDevice> device, const Mesh& mesh);

  const Mesh& mesh() const { return *mesh_; }
  const RayScene& scene() const { return scene_; }
  // Records the scene's later queries into `log` (RayScene::record).
  void recordRays(RayLog* log) { scene_.record(log); }

  // Unit shading normal at barycentrics (u, v) of a face: the interpolated vertex normals,
  // or the face normal where the mesh has none (or they cancel); where the face's material
  // has a normal map, that normal turned by the map's vector in the interpolated tangent
  // frame (cornerTangents): normalize(s x t + s y b + z n), s the map's scale.
  glm::dvec3 shadingNormal(uint32_t face, glm::vec2 uv) const;
  // The interpolated vertex normals alone (no normal map), unit.
  glm::dvec3 vertexNormal(uint32_t face, glm::vec2 uv) const;
  // Unit geometric normal of a face (its winding's).
  glm::dvec3 faceNormal(uint32_t face) const { return face_normals_[face]; }
  // Linear albedo: interpolated vertex colours, else the face's texture at the interpolated
  // corner UVs, else its material's base colour (Mesh::faceMaterial, faceTexture).
  glm::dvec3 albedo(uint32_t face, glm::vec2 uv) const;
  // The material at barycentrics (u, v) of a face: its own where the mesh's faces have
  // several, else `base` (the caller's, which may override the mesh's own), with its
  // roughness and metalness textures (materialAt).
  Material material(uint32_t face, glm::vec2 uv, const Material& base) const {
    return materialAt(*mesh_, face, uv, base);
  }
  glm::dvec3 point(uint32_t face, glm::vec2 uv) const;
  // The surface under a point x of a coarse surface with unit normal g, as the bake projects
  // its samples: along -g, then along +g no farther than the first hit, within `cage`; the
  // nearer wins (two rays).
  std::optional<RayHit> projectFrom(glm::dvec3 x, glm::dvec3 g, double cage) const;

 private:
  FineSurface(const Mesh& mesh, RayScene scene) : mesh_(&mesh), scene_(std::move(scene)) {}
  const Mesh* mesh_;
  RayScene scene_;
  std::vector<glm::vec4> tangents_;  // per corner (cornerTangents), where the mesh has normal maps
  // Each face's unit normal, found once: a mesh without vertex normals shades every bake
  // sample with it (three corners' positions and a square root each time, 3% of the bake).
  std::vector<glm::dvec3> face_normals_;
};

}  // namespace aplod
