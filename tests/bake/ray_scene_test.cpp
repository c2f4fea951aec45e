#include "bake/ray_scene.h"

#include <cmath>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"
#include "tests/embree_support.h"

namespace aplod {
namespace {

std::shared_ptr<EmbreeDevice> device() { return test::embreeDevice(); }

// Moeller-Trumbore in double: the oracle for the nearest hit.
std::optional<double> hitDistance(glm::dvec3 o, glm::dvec3 d, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-300) return std::nullopt;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, p) / det;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) / det;
  if (u < 0 || v < 0 || u + v > 1) return std::nullopt;
  const double t = glm::dot(e2, q) / det;
  return t > 0 ? std::optional<double>(t) : std::nullopt;
}

TEST(RayScene, NearestHitAgreesWithBruteForce) {
  GenOptions options;
  options.resolution = 16;
  const Mesh m = generateSurface(SurfaceKind::BumpySphere, options);
  auto scene = RayScene::build(device(), m);
  ASSERT_TRUE(scene) << scene.error().message;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 origin = 3.0 * glm::dvec3(u(rng), u(rng), u(rng));
    const glm::dvec3 dir = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) * 0.5 - origin);
    double best = std::numeric_limits<double>::infinity();
    uint32_t best_face = 0;
    for (uint32_t f = 0; f < m.triangleCount(); ++f) {
      const auto t = hitDistance(origin, dir, m.positions[m.triangles[f].x], m.positions[m.triangles[f].y],
                                 m.positions[m.triangles[f].z]);
      if (t && *t < best) best = *t, best_face = f;
    }
    const auto hit = scene.value().intersect(glm::vec3(origin), glm::vec3(dir), 0.0f, 100.0f);
    ASSERT_EQ(hit.has_value(), std::isfinite(best)) << "ray " << i;
    if (!hit) continue;
    ++hits;
    EXPECT_NEAR(hit->t, best, 1e-4 * best) << "ray " << i;  // float traversal against double
    // Same face, unless two faces are within rounding of each other along the ray.
    if (hit->face != best_face) {
      const glm::uvec3 t = m.triangles[hit->face];
      const auto other = hitDistance(origin, dir, m.positions[t.x], m.positions[t.y], m.positions[t.z]);
      ASSERT_TRUE(other);
      EXPECT_NEAR(*other, best, 1e-5 * best);
    }
    // The barycentrics reconstruct the hit point.
    const glm::uvec3 t = m.triangles[hit->face];
    const glm::vec3 p =
        (1 - hit->uv.x - hit->uv.y) * m.positions[t.x] + hit->uv.x * m.positions[t.y] + hit->uv.y * m.positions[t.z];
    EXPECT_LT(glm::length(p - glm::vec3(origin + double(hit->t) * dir)), 1e-4f);
    EXPECT_TRUE(scene.value().occluded(glm::vec3(origin), glm::vec3(dir), 0.0f, hit->t * 1.001f));
    EXPECT_FALSE(scene.value().occluded(glm::vec3(origin), glm::vec3(dir), 0.0f, hit->t * 0.999f));
  }
  EXPECT_GT(hits, 1000);  // most rays aim at the sphere
}

// Embree's float products of coordinates overflow beyond about 1e14 and vanish below about
// 1e-13 (every ray missed a mesh at 1e15 or 1e-20). The scene scales by a power of two,
// exactly, so the same rays at any scale give the same hits, with t in the caller's units.
TEST(RayScene, HitsTheSameAtEveryScale) {
  GenOptions options;
  options.resolution = 16;
  const Mesh unit = generateSurface(SurfaceKind::BumpySphere, options);
  auto base = RayScene::build(device(), unit);
  ASSERT_TRUE(base);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<std::pair<glm::vec3, glm::vec3>> rays;
  for (int i = 0; i < 500; ++i) {
    const glm::vec3 origin = 3.0f * glm::vec3(u(rng), u(rng), u(rng));
    rays.emplace_back(origin, glm::normalize(0.5f * glm::vec3(u(rng), u(rng), u(rng)) - origin));
  }
  for (int power : {-90, -66, -40, 40, 50, 66, 90}) {  // about 1e-27, 1e-20, 1e-12, 1e12, 1e15, 1e20, 1e27
    const float s = std::ldexp(1.0f, power);
    Mesh scaled = unit;
    for (glm::vec3& p : scaled.positions) p *= s;
    auto scene = RayScene::build(device(), scaled);
    ASSERT_TRUE(scene) << power;
    int hits = 0;
    for (const auto& [origin, dir] : rays) {
      const auto want = base.value().intersect(origin, dir, 0.0f, 100.0f);
      const auto got = scene.value().intersect(origin * s, dir, 0.0f, 100.0f * s);
      ASSERT_EQ(got.has_value(), want.has_value()) << "2^" << power;
      if (!got) continue;
      ++hits;
      EXPECT_EQ(got->face, want->face) << "2^" << power;
      EXPECT_EQ(got->t, want->t * s) << "2^" << power;  // exact: powers of two
      EXPECT_EQ(scene.value().occluded(origin * s, dir, 0.0f, 100.0f * s), true);
    }
    EXPECT_GT(hits, 200) << "2^" << power;
  }
}

// A log records each query as Embree was given it (scaled into the scene's units, with its
// range and kind), so replaying the record through Embree directly gives the same answers:
// the bake benchmark's peer casts exactly the bake's rays. Queries without a log attached
// are not recorded.
TEST(RayScene, ALogReplaysTheSameQueries) {
  GenOptions options;
  options.resolution = 16;
  Mesh m = generateSurface(SurfaceKind::BumpySphere, options);
  for (glm::vec3& p : m.positions) p *= 1e6f;  // a scale the scene divides out
  auto scene = RayScene::build(device(), m);
  ASSERT_TRUE(scene);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  RayLog log;
  scene.value().record(&log);
  std::vector<std::optional<RayHit>> hits;
  std::vector<bool> blocked;
  for (int i = 0; i < 300; ++i) {
    const glm::vec3 origin = 3e6f * glm::vec3(u(rng), u(rng), u(rng));
    const glm::vec3 dir = glm::normalize(0.5e6f * glm::vec3(u(rng), u(rng), u(rng)) - origin);
    hits.push_back(scene.value().intersect(origin, dir, 0.0f, 1e7f));
    blocked.push_back(scene.value().occluded(origin, dir, 0.0f, 2e6f));
  }
  scene.value().record(nullptr);
  scene.value().occluded(glm::vec3(0), glm::vec3(0, 0, 1), 0.0f, 1.0f);  // not recorded
  const std::vector<RecordedRay> rays = log.rays();
  ASSERT_EQ(rays.size(), 600u);
  int hit_count = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    const RecordedRay& closest = rays[2 * i];
    const RecordedRay& shadow = rays[2 * i + 1];
    ASSERT_TRUE(closest.closest);
    ASSERT_FALSE(shadow.closest);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit query{};
    query.ray.org_x = closest.origin.x, query.ray.org_y = closest.origin.y, query.ray.org_z = closest.origin.z;
    query.ray.dir_x = closest.direction.x, query.ray.dir_y = closest.direction.y, query.ray.dir_z = closest.direction.z;
    query.ray.tnear = closest.t_near, query.ray.tfar = closest.t_far, query.ray.mask = 0xFFFFFFFFu;
    query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene.value().handle(), &context, &query);
    ASSERT_EQ(query.hit.geomID != RTC_INVALID_GEOMETRY_ID, hits[i].has_value()) << "ray " << i;
    if (hits[i]) {
      ++hit_count;
      EXPECT_EQ(query.hit.primID, hits[i]->face) << "ray " << i;
      EXPECT_EQ(query.ray.tfar / scene.value().scale(), hits[i]->t) << "ray " << i;  // exact: a power of two
    }
    RTCRay ray = query.ray;
    ray.org_x = shadow.origin.x, ray.org_y = shadow.origin.y, ray.org_z = shadow.origin.z;
    ray.tnear = shadow.t_near, ray.tfar = shadow.t_far;
    rtcOccluded1(scene.value().handle(), &context, &ray);
    EXPECT_EQ(ray.tfar < 0, blocked[i]) << "ray " << i;
  }
  EXPECT_GT(hit_count, 100);  // most rays aim at the sphere
}

// The bake's projection (FineSurface::projectFrom) casts both rays at once, the second's range
// and the answer taken from the first without a branch. It must answer as two intersect()
// calls do: along d within t_far, then against d up to that hit, the second's hit winning;
// and a log must record those two rays. From points around and between two concentric bumpy
// spheres (radii 1 and 1.2) at a scale the scene divides out, with ranges that reach them or
// stop short: both rays hit where a point lies between the shells.
TEST(RayScene, NearerOfBothWaysIsTwoIntersectionsInTurn) {
  GenOptions options;
  options.resolution = 16;
  const Mesh sphere = generateSurface(SurfaceKind::BumpySphere, options);
  Mesh m;
  for (const float radius : {1.0f, 1.2f}) {
    const uint32_t first = static_cast<uint32_t>(m.positions.size());
    for (const glm::vec3& p : sphere.positions) m.positions.push_back(1e6f * radius * p);
    for (const glm::uvec3& t : sphere.triangles) m.triangles.push_back(t + first);
  }
  auto scene = RayScene::build(device(), m);
  ASSERT_TRUE(scene);
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> u(-1, 1), r(0.8f, 1.4f), reach(0.05f, 0.6f);
  int along = 0, against = 0, both = 0, misses = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 dir = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
    const glm::vec3 origin = 1e6f * r(rng) * dir, g = glm::normalize(dir + 0.3f * glm::vec3(u(rng), u(rng), u(rng)));
    const float t_far = 1e6f * reach(rng);
    const std::optional<RayHit> first = scene.value().intersect(origin, -g, 0.0f, t_far);
    const std::optional<RayHit> second = scene.value().intersect(origin, g, 0.0f, first ? first->t : t_far);
    const std::optional<RayHit> want = second ? second : first;
    RayLog log;
    scene.value().record(&log);
    const std::optional<RayHit> got = scene.value().nearerOfBothWays(origin, -g, t_far);
    scene.value().record(nullptr);
    ASSERT_EQ(got.has_value(), want.has_value()) << "ray " << i;
    const std::vector<RecordedRay> rays = log.rays();
    ASSERT_EQ(rays.size(), 2u);
    EXPECT_EQ(rays[0].t_far, t_far * scene.value().scale());
    EXPECT_EQ(rays[1].t_far, (first ? first->t : t_far) * scene.value().scale());  // exact: a power of two
    EXPECT_EQ(rays[0].direction, -g);
    EXPECT_EQ(rays[1].direction, g);
    if (!got) {
      ++misses;
      continue;
    }
    (second ? against : along) += 1;
    both += first && second ? 1 : 0;
    EXPECT_EQ(got->face, want->face) << "ray " << i;
    EXPECT_EQ(got->t, want->t) << "ray " << i;
    EXPECT_EQ(got->uv, want->uv) << "ray " << i;
    EXPECT_EQ(got->geometric_normal, want->geometric_normal) << "ray " << i;
  }
  // Every case is met: the first ray's hit alone, the second's (with the first's or not), and neither.
  EXPECT_GT(along, 100);
  EXPECT_GT(against, 100);
  EXPECT_GT(both, 100);
  EXPECT_GT(misses, 100);
}

// Rays from the centre through every edge midpoint and vertex of a closed mesh that every
// face turns away from (star-shaped about the origin). Robust traversal keeps shared edges
// watertight; exactly at vertices Embree 3 leaves tiny cracks (RenderKit/embree issues 174,
// 181, 387), so callers jitter their samples rather than aim at vertices. This measures both.
// A thread's record is kept in blocks of RayLog::kBlock rays: past a block's end every ray
// still comes back, in the order it was added.
TEST(RayLog, KeepsEveryRayInOrderPastABlock) {
  RayLog log;
  const size_t n = RayLog::kBlock + 5;
  for (size_t i = 0; i < n; ++i)  // the indices are exact in float below 2^24
    log.add({glm::vec3(static_cast<float>(i), 0, 0), glm::vec3(0, 0, 1), 0.0f, 1.0f, i % 2 == 0});
  EXPECT_EQ(log.size(), n);
  const std::vector<RecordedRay> rays = log.rays();
  ASSERT_EQ(rays.size(), n);
  size_t out_of_order = 0;
  for (size_t i = 0; i < n; ++i)
    out_of_order += rays[i].origin.x != static_cast<float>(i) || rays[i].closest != (i % 2 == 0);
  EXPECT_EQ(out_of_order, 0u);
}

TEST(RayScene, RaysThroughEdgesDoNotLeakAndVertexCracksAreRare) {
  GenOptions options;
  options.resolution = 128;
  const Mesh m = generateSurface(SurfaceKind::BumpySphere, options);
  for (size_t f = 0; f < m.triangleCount(); ++f)
    ASSERT_GT(glm::dot(faceNormalTimes2Area(m, f), glm::dvec3(m.positions[m.triangles[f].x])), 0)
        << "not star-shaped at " << f;
  auto scene = RayScene::build(device(), m);
  ASSERT_TRUE(scene);
  int edge_misses = 0, vertex_misses = 0;
  for (const glm::uvec3& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 mid = 0.5f * (m.positions[t[k]] + m.positions[t[(k + 1) % 3]]);
      edge_misses += !scene.value().intersect(glm::vec3(0), glm::normalize(mid), 0, 10).has_value();
    }
  for (const glm::vec3& p : m.positions)
    vertex_misses += !scene.value().intersect(glm::vec3(0), glm::normalize(p), 0, 10).has_value();
  EXPECT_EQ(edge_misses, 0);
  // Measured: 186 of 24,578 vertices (0.8%) on Debian's Embree 3.13.5; a regression in
  // robust mode (or the flag missing) misses far more, and edges too.
  EXPECT_LT(vertex_misses, 0.02 * m.vertexCount());
  RecordProperty("vertex_misses", vertex_misses);
}

TEST(RayScene, EmptyMeshIsAnError) {
  auto scene = RayScene::build(device(), Mesh{});
  ASSERT_FALSE(scene);
  EXPECT_THAT(scene.error().message, ::testing::HasSubstr("at least one triangle"));
}

TEST(EmbreeDevice, ReportsErrorsThroughItsCallback) {
  const size_t before = device()->errorCount();
  RTCGeometry bad = rtcNewGeometry(device()->handle(), static_cast<RTCGeometryType>(999));
  EXPECT_EQ(bad, nullptr);
  EXPECT_EQ(device()->errorCount(), before + 1);
  EXPECT_THAT(device()->lastError(), ::testing::StartsWith("Embree: "));
  EXPECT_THAT(device()->lastError(), ::testing::HasSubstr("invalid geometry type"));
}

}  // namespace
}  // namespace aplod
