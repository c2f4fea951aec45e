#include "bake/horizon_search.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"
#include "tests/embree_support.h"

namespace aplod {
namespace {

// The search of every azimuth at once takes their rays in turns and moves each bracket
// without a branch; its angles must be the one-azimuth search's, bit for bit, with as many
// rays, for more azimuths than it takes together (20 > 16) and for a facet tilted off the
// frame, whose bracket starts at its own horizon, or facing away (the search from -pi/2).
TEST(HorizonSearch, AllAzimuthsTogetherGiveEachAzimuthsAngle) {
  GenOptions options;
  options.resolution = 24;
  const Mesh m = generateSurface(SurfaceKind::BumpySphere, options);
  auto scene = RayScene::build(test::embreeDevice(), m);
  ASSERT_TRUE(scene) << scene.error().message;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const int azimuths : {1, 8, 20}) {
    const HorizonSearch search(azimuths, 6);
    int open = 0, blocked = 0;  // searches that found the sky clear near the zenith, or not
    for (int i = 0; i < 200; ++i) {
      const uint32_t face = static_cast<uint32_t>(rng() % m.triangleCount());
      const glm::uvec3 t = m.triangles[face];
      const glm::dvec3 a(m.positions[t.x]), b(m.positions[t.y]), c(m.positions[t.z]);
      const glm::dvec3 facet = glm::normalize(glm::cross(b - a, c - a));
      const glm::dvec3 p = (a + b + c) / 3.0;
      // The frame's normal: the facet's, tilted, or (one search in ten) turned away from it.
      glm::dvec3 n = glm::normalize(facet + 0.4 * glm::dvec3(u(rng), u(rng), u(rng)));
      if (i % 10 == 0) n = -facet;
      const Frame frame = frameAbout(n, glm::dvec3(1, 0, 0));
      const glm::vec3 origin(p + offFacet(p, 0.5) * facet);
      std::vector<double> together(static_cast<size_t>(azimuths));
      size_t rays_together = 0, rays_one_by_one = 0;
      search.angles(scene.value(), 0.5f, origin, facet, frame, together.data(), rays_together);
      for (int k = 0; k < azimuths; ++k) {
        const double one = search.angle(scene.value(), 0.5f, origin, facet, frame, k, rays_one_by_one);
        ASSERT_EQ(together[k], one) << azimuths << " azimuths, search " << i << ", azimuth " << k;
        (one > std::numbers::pi / 2 - 0.05 ? open : blocked) += 1;
      }
      EXPECT_EQ(rays_together, rays_one_by_one);
      EXPECT_EQ(rays_together, static_cast<size_t>(6 * azimuths));
    }
    // Both kinds of answers are compared: the bumps and the tilted frames block some azimuths.
    EXPECT_GT(open, 10 * azimuths);
    EXPECT_GT(blocked, 10 * azimuths);
  }
}

}  // namespace
}  // namespace aplod
