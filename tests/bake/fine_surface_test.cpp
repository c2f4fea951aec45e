// The fine shading normal under a normal map (bake/fine_surface.h) against closed forms:
// on a plane the tangent frame is dP/du, the bitangent w cross(n, t) along +v, so a map's
// vector turns to s x t + s y b + z n for any UV layout (rotated, mirrored, scaled); and
// per-corner tangents (mesh/mesh.h) are orthogonal to the vertex normals and along dP/du.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "bake/fine_surface.h"
#include "tests/embree_support.h"

namespace aplod {
namespace {

// The unit square at z = 0, UVs from `uv_of` (a map of the xy-plane), a 1 x 1 normal map of
// `vector` with `scale`.
Mesh mappedSquare(glm::vec2 (*uv_of)(glm::vec2), glm::vec3 vector, float scale) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.normals.assign(4, glm::vec3(0, 0, 1));
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  for (const glm::uvec3& t : m.triangles)
    for (uint32_t v : {t.x, t.y, t.z}) m.corner_uvs.push_back(uv_of(glm::vec2(m.positions[v])));
  auto texture = std::make_shared<Texture>();
  texture->width = texture->height = 1;
  texture->texels = {vector};
  m.normal_map = NormalMap{texture, scale};
  return m;
}

glm::dvec3 normalAtCentre(const Mesh& m) {
  auto fine = FineSurface::build(test::embreeDevice(), m);
  EXPECT_TRUE(fine) << (fine ? "" : fine.error().message);
  return fine.value().shadingNormal(0, glm::vec2(1.0f / 3));
}

void expectNear(glm::dvec3 got, glm::dvec3 want) {
  // The frame is built in double from float positions and UVs: 1e-6 is their rounding.
  EXPECT_NEAR(glm::length(got - want), 0.0, 1e-6) << got.x << " " << got.y << " " << got.z;
}

TEST(FineSurface, NormalMapTurnsTheNormalInTheUvFrame) {
  const glm::vec3 v(0.6f, 0.0f, 0.8f);
  // u along +x, v along +y: the map's frame is the world's.
  expectNear(normalAtCentre(mappedSquare([](glm::vec2 p) { return p; }, v, 1)), {0.6, 0, 0.8});
  // Mirrored (u along -x): the tangent turns to -x, handedness -1 keeps the bitangent +y.
  expectNear(normalAtCentre(mappedSquare([](glm::vec2 p) { return glm::vec2(-p.x, p.y); }, v, 1)), {-0.6, 0, 0.8});
  expectNear(normalAtCentre(mappedSquare([](glm::vec2 p) { return glm::vec2(-p.x, p.y); }, {0, 0.6f, 0.8f}, 1)),
             {0, 0.6, 0.8});
  // Turned a quarter (u along +y, v along -x), and scaled UVs do not matter.
  expectNear(normalAtCentre(mappedSquare([](glm::vec2 p) { return glm::vec2(3 * p.y, -3 * p.x); }, v, 1)),
             {0, 0.6, 0.8});
  expectNear(normalAtCentre(mappedSquare([](glm::vec2 p) { return glm::vec2(3 * p.y, -3 * p.x); }, {0, 0.6f, 0.8f}, 1)),
             {-0.6, 0, 0.8});
  // glTF's scale multiplies x and y, then the vector is normalized.
  expectNear(normalAtCentre(mappedSquare([](glm::vec2 p) { return p; }, v, 0.5f)),
             glm::normalize(glm::dvec3(0.3, 0, 0.8)));
  // UVs without area give no frame: the vertex normal.
  expectNear(normalAtCentre(mappedSquare([](glm::vec2) { return glm::vec2(0.5f); }, v, 1)), {0, 0, 1});
}

// A cylinder of radius 1 about z with u = angle / 2 pi, v = z: every corner's tangent is
// the circle's direction at its vertex, (-sin, cos, 0), orthogonal to the radial normal,
// with handedness +1 (outward faces, u counter-clockwise seen from +z).
TEST(FineSurface, CornerTangentsFollowTheParameterization) {
  Mesh m;
  constexpr int kSides = 24;
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i <= kSides; ++i) {  // the seam's vertices twice, as a UV seam has them
      const double a = 2 * std::numbers::pi * i / kSides;
      m.positions.emplace_back(std::cos(a), std::sin(a), j);
      m.normals.emplace_back(std::cos(a), std::sin(a), 0);
    }
  for (int i = 0; i < kSides; ++i) {
    const uint32_t a = i, b = i + 1, c = kSides + 1 + i, d = kSides + 2 + i;
    m.triangles.emplace_back(a, b, d);
    m.triangles.emplace_back(a, d, c);
  }
  for (const glm::uvec3& t : m.triangles)
    for (uint32_t v : {t.x, t.y, t.z})
      m.corner_uvs.emplace_back(float(v % (kSides + 1)) / kSides, float(v / (kSides + 1)));
  const std::vector<glm::vec4> tangents = cornerTangents(m);
  ASSERT_EQ(tangents.size(), 3 * m.triangles.size());
  for (size_t c = 0; c < tangents.size(); ++c) {
    const glm::vec3 p = m.positions[m.triangles[c / 3][c % 3]];
    const glm::vec3 want = glm::normalize(glm::vec3(-p.y, p.x, 0));
    // Each corner's tangent sums its two faces' dP/du, chords of the circle at +-7.5
    // degrees either side: their mean is the tangent up to float rounding.
    EXPECT_NEAR(glm::dot(glm::vec3(tangents[c]), want), 1.0f, 1e-5f) << c;
    EXPECT_EQ(tangents[c].w, 1.0f) << c;
  }
}

}  // namespace
}  // namespace aplod
