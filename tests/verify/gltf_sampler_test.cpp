// The `gltf` variant's engine emulation: the filters' probe weights sum to one (a constant
// texture comes back constant under every filter), and on a flat chart whose maps hold one
// footprint the engine's texel is that footprint's glTF reduction (gltfTexel) up to the
// 8-bit encoding.
#include "verify/gltf_sampler.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "prefilter/color.h"
#include "prefilter/frame.h"
#include "tests/gltf/gltf_support.h"

namespace aplod {
namespace {

TEST(GltfSampler, EveryFilterKeepsAConstant) {
  MapLevel level{32, 16, 3, std::vector<float>(32 * 16 * 3)};
  for (size_t i = 0; i < level.texels.size(); i += 3)
    level.texels[i] = 0.25f, level.texels[i + 1] = 0.5f, level.texels[i + 2] = 1;
  const std::vector<MapLevel> levels = mipChain(level);
  for (const MapFilter f : {MapFilter::Box, MapFilter::Trilinear, MapFilter::Anisotropic})
    for (const glm::dvec2 dx : {glm::dvec2(0.001, 0), glm::dvec2(0.05, 0.01), glm::dvec2(0.4, 0.3)}) {
      const glm::dvec3 v = GltfSampler::filtered(levels, f, {0.3, 0.7}, dx, {-0.2 * dx.y, 0.2 * dx.x});
      EXPECT_NEAR(v.x, 0.25, 1e-6);  // float texels, weights summed in double
      EXPECT_NEAR(v.y, 0.5, 1e-6);
      EXPECT_NEAR(v.z, 1.0, 1e-6);
    }
}

// A unit square in z = 0 with identity UVs, maps of one footprint: normals half tilted by
// +-0.2 rad about y from n0, colour (0.3, 0.6, 0.1).
TEST(GltfSampler, AFlatChartShowsItsFootprintsReduction) {
  Mesh lod;
  lod.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  lod.triangles = {{0, 1, 2}, {0, 2, 3}};
  for (const glm::uvec3& t : lod.triangles)
    for (int k = 0; k < 3; ++k) lod.corner_uvs.push_back(glm::vec2(lod.positions[t[k]]));
  lod.normals.assign(4, glm::vec3(0, 0, 1));
  const glm::dvec3 n0 = glm::normalize(glm::dvec3(0.2, 0.1, 1)), axis = glm::normalize(glm::cross(n0, {0, 1, 0}));
  const TexelMoments t = test::twoNormalMoments(n0, axis, 0.2, {0.3, 0.6, 0.1});
  const LodMaps maps = test::constantMaps(16, t);
  Material material;
  material.roughness = 0.35f;
  const GltfSampler sampler(lod, maps, material, GltfTextureOptions{});
  ASSERT_TRUE(sampler.textured());
  const CoarsePoint coarse{frameAbout({0, 0, 1}, {1, 0, 0}), glm::dvec3(0.8)};
  const GltfTexel ideal = gltfTexel(normalizeMoments(t, maps.maps), material, coarse);
  for (const glm::dvec2 uv : {glm::dvec2(0.5, 0.5), glm::dvec2(0.2, 0.7), glm::dvec2(0.8, 0.15)}) {
    // Face 0 holds x >= y; barycentrics of (x, y) there: (1 - x, x - y, y).
    const uint32_t face = uv.x >= uv.y ? 0 : 1;
    const glm::dvec3 bary =
        face == 0 ? glm::dvec3(1 - uv.x, uv.x - uv.y, uv.y) : glm::dvec3(1 - uv.y, uv.x, uv.y - uv.x);
    const GltfTexel e = sampler.texel(MapFilter::Box, face, bary, uv, {0.02, 0}, {0, 0.02}, coarse, material);
    // 8 bits a component: the normal within a degree, roughness and colour within a step.
    EXPECT_LT(std::acos(std::min(1.0, glm::dot(e.normal, ideal.normal))), std::numbers::pi / 180);
    EXPECT_NEAR(e.roughness, ideal.roughness, 1.0 / 255);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(linearToSrgb(float(e.base_color[c])), linearToSrgb(float(ideal.base_color[c])), 1.0 / 255);
  }

  // With KHR_materials_anisotropy: the strength and the roughness across within a step, and
  // the direction the engine builds (in the chart's plane, z = 0) along the ideal's widest
  // axis (in the plane of the tilted mean normal) projected onto the chart, either sign.
  GltfTextureOptions options;
  options.anisotropy = AnisotropyChoice::On;
  const GltfSampler wide(lod, maps, material, options);
  ASSERT_TRUE(wide.anisotropic());
  const GltfTexel ideal_wide =
      gltfTexel(normalizeMoments(t, maps.maps), material, coarse, kDefaultIsotropicFit, GltfLobe::Anisotropic);
  ASSERT_GT(ideal_wide.anisotropy, 0.3) << "the two-normal footprint is strongly anisotropic";
  const glm::dvec3 axis_on_chart =
      glm::normalize(glm::dvec3(ideal_wide.anisotropy_t.x, ideal_wide.anisotropy_t.y, 0.0));
  const GltfTexel e =
      wide.texel(MapFilter::Box, 0, {0.5, 0.3, 0.2}, {0.5, 0.2}, {0.02, 0}, {0, 0.02}, coarse, material);
  EXPECT_TRUE(e.anisotropic);
  EXPECT_NEAR(e.anisotropy, ideal_wide.anisotropy, 1.0 / 255);
  EXPECT_NEAR(e.roughness, ideal_wide.roughness, 1.0 / 255);
  // 8-bit direction components: within a degree.
  EXPECT_LT(std::acos(std::min(1.0, std::abs(glm::dot(e.anisotropy_t, axis_on_chart)))), std::numbers::pi / 180);
  EXPECT_NEAR(glm::dot(e.anisotropy_b, e.anisotropy_t), 0, 1e-9);  // the chart's frame is orthonormal
}

}  // namespace
}  // namespace aplod
