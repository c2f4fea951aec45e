#include "verify/reference_renderer.h"
#include "verify/image_metrics.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "asset/camera.h"
#include "gen/surfaces.h"
#include "lod/lod_chain.h"
#include "prefilter/brdf.h"
#include "tests/embree_support.h"

namespace aplod {
namespace {

std::shared_ptr<EmbreeDevice> device() { return test::embreeDevice(); }

Mesh gen(SurfaceKind kind, int resolution) {
  GenOptions o;
  o.resolution = resolution;
  return generateSurface(kind, o);
}

TEST(Reference, SamplesPerPixelAreAdaptive) {
  EXPECT_EQ(adaptiveSpp(100, 512), 64);        // sparse: the floor
  EXPECT_EQ(adaptiveSpp(1'000'000, 8), 1024);  // dense: the cap
  const int mid = adaptiveSpp(200'000, 64);    // ~31 triangles per pixel: 4 per triangle
  EXPECT_GE(mid, 121);
  EXPECT_LE(mid, 144);
  EXPECT_EQ(static_cast<int>(std::lround(std::sqrt(mid))) * static_cast<int>(std::lround(std::sqrt(mid))), mid);
}

// A flat, uniform, lit plane seen from above: every sample has the base material's closed
// form, so the reference is that times the coverage, and its noise floor is rounding.
TEST(Reference, FlatPlaneIsTheClosedForm) {
  const Mesh plane = gen(SurfaceKind::Plane, 16);
  auto fine = FineSurface::build(device(), plane);
  ASSERT_TRUE(fine);
  const Camera c = makeCamera(boundingSphere(plane), plane, 0, 90, 64, 512);
  const glm::dvec3 light = directionFromAngles(0, 60);
  const ReferenceRender r = renderReference(fine.value(), plane.material, c, light, 16);
  EXPECT_EQ(r.spp, 16);
  EXPECT_LT(r.noise_floor, 1e-5);  // float rounding only
  size_t interior = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const size_t i = static_cast<size_t>(y) * c.width + x;
      if (r.image.coverage[i] < 1) continue;
      ++interior;
      const glm::dvec3 v = -c.direction(x + 0.5, y + 0.5);
      const glm::dvec3 expected =
          shadeBaseMaterial({0, 0, 1}, light, v, glm::dvec3(plane.material.base_color), plane.material);
      // The view direction varies across the pixel: the specular moves by a little.
      EXPECT_NEAR(r.image.rgb[i].x, expected.x, 2e-3 * expected.x + 1e-6) << x << "," << y;
    }
  EXPECT_GT(interior, 1000u);
}

// Stratified jittered sampling of a bumpy surface: the error against a 4096-spp render
// falls from 64 to 256 spp by about 2 (1/sqrt(spp); stratification can do better on
// smooth pixels, so the bound is loose above).
// Faces with their own materials shade with their own roughness, metalness and base colour:
// the plane's faces left of x = 0 get a rough metal, those right of it a glossy dielectric,
// and each half of the picture is the closed form of its own material.
TEST(Reference, EachFaceShadesWithItsOwnMaterial) {
  Mesh plane = gen(SurfaceKind::Plane, 16);
  plane.colors.clear();  // vertex colours are the albedo where a mesh has them
  plane.materials.resize(2);
  plane.materials[0].material = {{0.9f, 0.5f, 0.1f}, 0.8f, 1.0f};
  plane.materials[1].material = {{0.2f, 0.3f, 0.7f}, 0.2f, 0.0f};
  for (const glm::uvec3& t : plane.triangles)
    plane.face_materials.push_back(plane.positions[t.x].x + plane.positions[t.y].x + plane.positions[t.z].x < 0 ? 0
                                                                                                                : 1);
  checkMesh(plane);
  auto fine = FineSurface::build(device(), plane);
  ASSERT_TRUE(fine);
  const Camera c = makeCamera(boundingSphere(plane), plane, 0, 90, 64, 512);
  const glm::dvec3 light = directionFromAngles(0, 60);
  const ReferenceRender r = renderReference(fine.value(), Material{}, c, light, 16);
  size_t checked[2] = {0, 0};
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const size_t i = static_cast<size_t>(y) * c.width + x;
      if (r.image.coverage[i] < 1) continue;
      // The pixel's corners on the plane z = 0: both on one side of x = 0, or skipped.
      auto onPlane = [&](double px, double py) {
        const glm::dvec3 d = c.direction(px, py);
        return c.eye.x - d.x * c.eye.z / d.z;
      };
      const double x0 = onPlane(x, y), x1 = onPlane(x + 1, y + 1);
      if ((x0 < 0) != (x1 < 0)) continue;
      const Material& m = plane.materials[x0 < 0 ? 0 : 1].material;
      const glm::dvec3 v = -c.direction(x + 0.5, y + 0.5);
      const glm::dvec3 expected = shadeBaseMaterial({0, 0, 1}, light, v, glm::dvec3(m.base_color), m);
      // As for one material: the view direction varies across the pixel.
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(r.image.rgb[i][k], expected[k], 3e-3 * expected[k] + 1e-6) << x << "," << y;
      ++checked[x0 < 0 ? 0 : 1];
    }
  EXPECT_GT(checked[0], 400u);
  EXPECT_GT(checked[1], 400u);
}

TEST(Reference, ConvergesAsOneOverSqrtSpp) {
  const Mesh mesh = gen(SurfaceKind::TwoToneBumps, 32);
  auto fine = FineSurface::build(device(), mesh);
  ASSERT_TRUE(fine);
  const Camera c = makeCamera(boundingSphere(mesh), mesh, 20, 40, 24, 512);
  const glm::dvec3 light = directionFromAngles(200, 35);
  const ReferenceRender truth = renderReference(fine.value(), mesh.material, c, light, 4096, 7);
  const double e64 =
      compareImages(truth.image, renderReference(fine.value(), mesh.material, c, light, 64, 1).image).rel_rmse_interior;
  const double e256 = compareImages(truth.image, renderReference(fine.value(), mesh.material, c, light, 256, 2).image)
                          .rel_rmse_interior;
  EXPECT_GT(e64, 0);
  EXPECT_GT(e64 / e256, 1.6) << e64 << " " << e256;
  EXPECT_LT(e64 / e256, 4.0) << e64 << " " << e256;
  // The noise floor estimates the half-sample error: near sqrt(2) x the full render's.
  const ReferenceRender r64 = renderReference(fine.value(), mesh.material, c, light, 64, 1);
  EXPECT_NEAR(r64.noise_floor / (std::sqrt(2.0) * e64), 1.0, 0.35);
}

TEST(Reference, IsDeterministicForASeed) {
  const Mesh mesh = gen(SurfaceKind::BumpySphere, 16);
  auto fine = FineSurface::build(device(), mesh);
  ASSERT_TRUE(fine);
  const Camera c = makeCamera(boundingSphere(mesh), mesh, 10, 10, 32, 512);
  const ReferenceRender a = renderReference(fine.value(), mesh.material, c, directionFromAngles(0, 30), 16, 3);
  const ReferenceRender b = renderReference(fine.value(), mesh.material, c, directionFromAngles(0, 30), 16, 3);
  EXPECT_TRUE(a.image.rgb == b.image.rgb);
  EXPECT_TRUE(a.image.coverage == b.image.coverage);
}

}  // namespace
}  // namespace aplod
