#include "bake/fine_surface.h"

#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

namespace aplod {

Result<FineSurface> FineSurface::build(std::shared_ptr<EmbreeDevice> device, const Mesh& mesh) {
  auto scene = RayScene::build(std::move(device), mesh);
  if (!scene) return scene.error();
  FineSurface surface(mesh, std::move(scene.value()));
  if (mesh.hasNormalMaps()) surface.tangents_ = cornerTangents(mesh);
  surface.face_normals_.resize(mesh.triangleCount());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.triangleCount(), 16384),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t f = r.begin(); f != r.end(); ++f) {
                        const glm::dvec3 n = faceNormalTimes2Area(mesh, f);
                        const double len = glm::length(n);
                        surface.face_normals_[f] = len > 0 ? n / len : glm::dvec3(0, 0, 1);
                      }
                    });
  return surface;
}

glm::dvec3 FineSurface::shadingNormal(uint32_t face, glm::vec2 uv) const {
  return normalMapped(*mesh_, tangents_, face, uv, vertexNormal(face, uv));
}

glm::dvec3 FineSurface::vertexNormal(uint32_t face, glm::vec2 uv) const {
  if (!mesh_->hasNormals()) return faceNormal(face);
  const glm::uvec3 t = mesh_->triangles[face];
  const glm::dvec3 n = double(1 - uv.x - uv.y) * glm::dvec3(mesh_->normals[t.x]) +
                       double(uv.x) * glm::dvec3(mesh_->normals[t.y]) + double(uv.y) * glm::dvec3(mesh_->normals[t.z]);
  const double len = glm::length(n);
  return len > 1e-12 ? n / len : faceNormal(face);
}

glm::dvec3 FineSurface::albedo(uint32_t face, glm::vec2 uv) const {
  const float w = 1 - uv.x - uv.y;
  if (mesh_->hasColors()) {
    const glm::uvec3 t = mesh_->triangles[face];
    return glm::dvec3(w * mesh_->colors[t.x] + uv.x * mesh_->colors[t.y] + uv.y * mesh_->colors[t.z]);
  }
  if (const Texture* texture = mesh_->faceTexture(face); texture && mesh_->hasUvs()) {
    const glm::vec2 texcoord = w * mesh_->corner_uvs[3 * face] + uv.x * mesh_->corner_uvs[3 * face + 1] +
                               uv.y * mesh_->corner_uvs[3 * face + 2];
    return glm::dvec3(texture->sample(texcoord));
  }
  return glm::dvec3(mesh_->faceMaterial(face).base_color);
}

glm::dvec3 FineSurface::point(uint32_t face, glm::vec2 uv) const {
  const glm::uvec3 t = mesh_->triangles[face];
  return double(1 - uv.x - uv.y) * glm::dvec3(mesh_->positions[t.x]) +
         double(uv.x) * glm::dvec3(mesh_->positions[t.y]) + double(uv.y) * glm::dvec3(mesh_->positions[t.z]);
}

std::optional<RayHit> FineSurface::projectFrom(glm::dvec3 x, glm::dvec3 g, double cage) const {
  return scene_.nearerOfBothWays(glm::vec3(x), glm::vec3(-g), static_cast<float>(cage));
}

}  // namespace aplod
