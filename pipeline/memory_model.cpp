#include "pipeline/memory_model.h"

#include <set>

namespace aplod {

uint64_t estimateLoadMemory(uint64_t file_bytes) { return memory_model::kBaseBytes + 2 * file_bytes; }

uint64_t estimateHeldMemory(const Mesh& full) {
  using namespace memory_model;
  // The per-triangle figure was measured on meshes with normals and colours, whose LODs
  // carry their atlas UVs; a full mesh with its own per-corner UVs holds those on top, and
  // its texture (shared by the LODs) once.
  const uint64_t uvs = full.corner_uvs.size() * sizeof(glm::vec2);
  // Every distinct texture once (base colour and normal maps; materials may share one),
  // and the normal maps' per-corner tangent frames.
  std::set<const Texture*> textures;
  auto add = [&](const Texture* t) {
    if (t) textures.insert(t);
  };
  add(full.texture.get());
  add(full.normal_map.texture.get());
  add(full.material_maps.roughness.get()), add(full.material_maps.metallic.get());
  for (const SurfaceMaterial& m : full.materials) {
    add(m.texture.get()), add(m.normal_map.texture.get());
    add(m.maps.roughness.get()), add(m.maps.metallic.get());
  }
  uint64_t texels = 0;
  for (const Texture* t : textures) texels += t->texels.size();
  const uint64_t tangents = full.hasNormalMaps() ? full.corner_uvs.size() * sizeof(glm::vec4) : 0;
  return kBaseBytes + kBytesPerTriangle * full.triangleCount() + uvs + texels * sizeof(glm::vec3) + tangents;
}

uint64_t estimateMeshMemory(const Mesh& full, size_t hausdorff_samples) {
  return estimateHeldMemory(full) + memory_model::kBytesPerHausdorffSample * hausdorff_samples;
}

}  // namespace aplod
