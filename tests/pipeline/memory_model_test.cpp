// The memory model's closed forms. Its coefficients are checked against measured peaks in
// tests/cli (Cli.MemoryEstimateBoundsTheMeasuredPeak).
#include "pipeline/memory_model.h"

#include <gtest/gtest.h>

namespace aplod {
namespace {

// The mesh-proportional terms: per triangle, per Hausdorff sample, the texture, the UVs.
TEST(MemoryModel, MeshMemoryGrowsWithWhatTheMeshHolds) {
  using namespace memory_model;
  Mesh m;
  m.positions.resize(500);
  m.triangles.resize(1000);
  EXPECT_EQ(estimateHeldMemory(m), kBaseBytes + 1000 * kBytesPerTriangle);
  EXPECT_EQ(estimateMeshMemory(m, 1000), estimateHeldMemory(m) + 1000 * kBytesPerHausdorffSample);
  auto texture = std::make_shared<Texture>();
  texture->texels.resize(2048 * 2048);
  m.texture = texture;
  EXPECT_EQ(estimateHeldMemory(m), kBaseBytes + 1000 * kBytesPerTriangle + 2048 * 2048 * sizeof(glm::vec3));
  m.texture.reset();
  m.corner_uvs.resize(3000);
  EXPECT_EQ(estimateHeldMemory(m), kBaseBytes + 1000 * kBytesPerTriangle + 3000 * sizeof(glm::vec2));
  EXPECT_EQ(estimateLoadMemory(100 * kMiB), kBaseBytes + 200 * kMiB);
}

}  // namespace
}  // namespace aplod
