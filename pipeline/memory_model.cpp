#include "pipeline/memory_model.h"

namespace aplod {

uint64_t estimateLoadMemory(uint64_t file_bytes) { return memory_model::kBaseBytes + 2 * file_bytes; }

uint64_t estimateHeldMemory(const Mesh& full) {
  using namespace memory_model;
  // The per-triangle figure was measured on meshes with normals and colours, whose LODs
  // carry their atlas UVs; a full mesh with its own per-corner UVs holds those on top, and
  // its texture (shared by the LODs) once.
  const uint64_t uvs = full.corner_uvs.size() * sizeof(glm::vec2);
  const uint64_t texture = full.texture ? uint64_t(full.texture->texels.size()) * sizeof(glm::vec3) : 0;
  return kBaseBytes + kBytesPerTriangle * full.triangleCount() + uvs + texture;
}

uint64_t estimateMeshMemory(const Mesh& full, size_t hausdorff_samples) {
  return estimateHeldMemory(full) + memory_model::kBytesPerHausdorffSample * hausdorff_samples;
}

}  // namespace aplod
