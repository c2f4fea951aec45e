#include "asset/camera.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"

namespace aplod {
namespace {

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

}  // namespace
}  // namespace aplod
