#include "verify/render.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "tests/embree_support.h"
#include "lod/gen_surfaces.h"
#include "lod/lod_chain.h"
#include "prefilter/brdf.h"
#include "verify/camera.h"

namespace aplod {
namespace {

std::shared_ptr<EmbreeDevice> device() { return test::embreeDevice(); }

Mesh gen(SurfaceKind kind, int resolution) {
  GenOptions o;
  o.resolution = resolution;
  return generateSurface(kind, o);
}

TEST(Camera, AnglesFollowTheConvention) {
  EXPECT_NEAR(glm::length(directionFromAngles(0, 0) - glm::dvec3(1, 0, 0)), 0, 1e-15);
  EXPECT_NEAR(glm::length(directionFromAngles(90, 0) - glm::dvec3(0, 1, 0)), 0, 1e-15);
  EXPECT_NEAR(glm::length(directionFromAngles(37, 90) - glm::dvec3(0, 0, 1)), 0, 1e-15);
  const Mesh plane = gen(SurfaceKind::Plane, 16);
  const BoundingSphere sphere = boundingSphere(plane);
  const Camera top = makeCamera(sphere, plane, 0, 90, 100, 512);
  EXPECT_NEAR(glm::length(top.forward - glm::dvec3(0, 0, -1)), 0, 1e-12) << "elevation 90 looks down -z";
  const Camera side = makeCamera(sphere, plane, 0, 0, 100, 512);
  EXPECT_NEAR(glm::length(side.forward - glm::dvec3(-1, 0, 0)), 0, 1e-12) << "azimuth 0 looks from +x";
  EXPECT_NEAR(glm::length(side.up - glm::dvec3(0, 0, 1)), 0, 1e-12);
  for (const Camera& c : {top, side}) {
    EXPECT_NEAR(glm::dot(c.right, c.up), 0, 1e-12);
    EXPECT_NEAR(glm::dot(c.right, c.forward), 0, 1e-12);
    // Right-handed (right, up, back), as in OpenGL: the image is not mirrored.
    EXPECT_NEAR(glm::length(glm::cross(c.right, c.up) + c.forward), 0, 1e-12);
  }
}

// The sphere's silhouette: the ray tangent to the sphere makes the angle asin(r / d) with
// the view axis, and it must pass size_px / 2 pixels from the frame's centre.
TEST(Camera, BoundingSphereSpansTheAskedDiameter) {
  const Mesh mesh = gen(SurfaceKind::BumpySphere, 16);
  const BoundingSphere sphere = boundingSphere(mesh);
  for (double size : {1024.0, 100.0, 8.0}) {
    const Camera c = makeCamera(sphere, mesh, 30, 20, size, 4096);
    const double beta = std::asin(sphere.radius / c.distance);
    // Window coordinates of the frame centre, then half the size to the right.
    const double cx = 0.5 * c.frame - c.x0, cy = 0.5 * c.frame - c.y0;
    const glm::dvec3 edge = c.direction(cx + size / 2, cy);
    EXPECT_NEAR(std::acos(glm::dot(edge, c.forward)), beta, 1e-9 * beta) << size;
    // The window holds the object: it is no larger than the diameter (plus rounding).
    EXPECT_LE(c.width, static_cast<int>(std::ceil(size)) + 2);
    EXPECT_GE(c.width, static_cast<int>(0.8 * size));
  }
  const Camera capped = makeCamera(sphere, mesh, 30, 20, 1024, 64);
  EXPECT_EQ(capped.width, 64);
  EXPECT_EQ(capped.height, 64);
}

TEST(Reference, SamplesPerPixelAreAdaptive) {
  EXPECT_EQ(adaptiveSpp(100, 512), 64);  // sparse: the floor
  EXPECT_EQ(adaptiveSpp(1'000'000, 8), 1024);  // dense: the cap
  const int mid = adaptiveSpp(200'000, 64);  // ~31 triangles per pixel: 4 per triangle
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
      const glm::dvec3 expected = shadeBaseMaterial({0, 0, 1}, light, v, glm::dvec3(plane.material.base_color), plane.material);
      // The view direction varies across the pixel: the specular moves by a little.
      EXPECT_NEAR(r.image.rgb[i].x, expected.x, 2e-3 * expected.x + 1e-6) << x << "," << y;
    }
  EXPECT_GT(interior, 1000u);
}

// Stratified jittered sampling of a bumpy surface: the error against a 4096-spp render
// falls from 64 to 256 spp by about 2 (1/sqrt(spp); stratification can do better on
// smooth pixels, so the bound is loose above).
TEST(Reference, ConvergesAsOneOverSqrtSpp) {
  const Mesh mesh = gen(SurfaceKind::TwoToneBumps, 32);
  auto fine = FineSurface::build(device(), mesh);
  ASSERT_TRUE(fine);
  const Camera c = makeCamera(boundingSphere(mesh), mesh, 20, 40, 24, 512);
  const glm::dvec3 light = directionFromAngles(200, 35);
  const ReferenceRender truth = renderReference(fine.value(), mesh.material, c, light, 4096, 7);
  const double e64 = compareImages(truth.image, renderReference(fine.value(), mesh.material, c, light, 64, 1).image).rel_rmse_interior;
  const double e256 = compareImages(truth.image, renderReference(fine.value(), mesh.material, c, light, 256, 2).image).rel_rmse_interior;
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
