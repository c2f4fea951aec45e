#include "bench/bake_compare.h"

#include <algorithm>
#include <atomic>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "atlas/atlas.h"
#include "bake/bake_maps.h"
#include "bench/timing.h"
#include "lod/lod_chain.h"
#include "pipeline/build.h"
#include "util/check.h"
#include "util/memory.h"

namespace aplod {

namespace {

constexpr int kPasses = 3;  // each timing the fastest of this many runs

// Interleaves the bits of three 10-bit coordinates.
uint32_t morton(glm::vec3 p, glm::vec3 lo, glm::vec3 hi) {
  auto spread = [](uint32_t x) {
    x = (x | (x << 16)) & 0x030000FF;
    x = (x | (x << 8)) & 0x0300F00F;
    x = (x | (x << 4)) & 0x030C30C3;
    return (x | (x << 2)) & 0x09249249;
  };
  const glm::vec3 q = (p - lo) / glm::max(hi - lo, glm::vec3(1e-30f));
  const glm::uvec3 c = glm::uvec3(glm::clamp(q, 0.0f, 1.0f) * 1023.0f);
  return spread(c.x) | (spread(c.y) << 1) | (spread(c.z) << 2);
}

std::vector<RecordedRay> mortonSorted(const std::vector<RecordedRay>& rays) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const RecordedRay& r : rays) lo = glm::min(lo, r.origin), hi = glm::max(hi, r.origin);
  std::vector<std::pair<uint32_t, uint32_t>> keys(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) keys[i] = {morton(rays[i].origin, lo, hi), static_cast<uint32_t>(i)};
  std::sort(keys.begin(), keys.end());
  std::vector<RecordedRay> sorted;
  sorted.reserve(rays.size());
  for (const auto& [key, i] : keys) sorted.push_back(rays[i]);
  return sorted;
}

// Embree alone on `rays` on `scene`, in blocks of consecutive rays over the threads.
void replay(RTCScene scene, const std::vector<RecordedRay>& rays) {
  std::atomic<size_t> hits{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    size_t local = 0;
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const RecordedRay& in = rays[i];
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      RTCRay ray{};
      ray.org_x = in.origin.x, ray.org_y = in.origin.y, ray.org_z = in.origin.z;
      ray.dir_x = in.direction.x, ray.dir_y = in.direction.y, ray.dir_z = in.direction.z;
      ray.tnear = in.t_near, ray.tfar = in.t_far, ray.mask = 0xFFFFFFFFu;
      if (in.closest) {
        RTCRayHit query{};
        query.ray = ray;
        query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &context, &query);
        local += query.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      } else {
        rtcOccluded1(scene, &context, &ray);
        local += ray.tfar < 0;
      }
    }
    hits += local;
  });
}

}  // namespace

Result<BakeBenchResult> runBakeBench(const std::string& name, const Mesh& full, std::shared_ptr<EmbreeDevice> device,
                                     uint64_t max_memory, const ProgressFn& progress) {
  BakeBenchResult r;
  r.mesh = name;
  r.triangles = full.triangleCount();
  LodOptions lod;
  lod.levels = 1;
  lod.hausdorff_samples = 50000;
  LodChain chain = buildLodChain(full, lod);
  reportProgress(progress, 0.2);
  Mesh& coarse = chain.levels.back().mesh;
  const double error = chain.levels.back().error;
  AtlasOptions atlas;
  atlas.texel_size = atlasTexelSize(error, BuildOptions{}.pixel_error, meanEdgeLength(full));
  const AtlasStats stats = buildAtlas(coarse, atlas);
  r.lod_triangles = coarse.triangleCount();
  r.width = stats.width;
  r.height = stats.height;
  auto fine = FineSurface::build(device, full);
  if (!fine) return Error{name + ": " + fine.error().message};

  BakeOptions options;
  options.selection = BakeOptions::Selection::All;
  // A first bake, not timed, counts the rays: their record is refused where it would not fit
  // in `max_memory`. The record is held twice (in the bake's order
  // and sorted, beside the sort's keys while it sorts) with the bake's maps beside it.
  size_t rays_cast = 0;
  uint64_t map_bytes = 0;
  {
    const BakedLod baked = bakeLod(fine.value(), coarse, stats.width, stats.height, error, options);
    rays_cast = baked.rays;
    for (const std::vector<float>& level : baked.level0) map_bytes += level.size() * sizeof(float);
  }
  const uint64_t record_bytes = uint64_t{rays_cast} * (2 * sizeof(RecordedRay) + sizeof(std::pair<uint32_t, uint32_t>));
  const uint64_t held = residentMemory();
  if (max_memory > 0 && held + record_bytes + map_bytes > max_memory)
    return Error{name + ": the bake's " + std::to_string(rays_cast) + " rays need " + memoryText(record_bytes) +
                 " to be recorded and replayed, beside the " + memoryText(held) + " this process holds and " +
                 memoryText(map_bytes) + " of maps: more than " + memoryLimitText(max_memory)};
  reportProgress(progress, 0.25);
  // The bake again with its rays recorded (not timed: the record costs), and the record
  // sorted by origin.
  std::vector<RecordedRay> rays;
  {
    RayLog log;
    fine.value().recordRays(&log);
    const BakedLod baked = bakeLod(fine.value(), coarse, stats.width, stats.height, error, options);
    fine.value().recordRays(nullptr);
    CHECK_EQ(baked.rays, rays_cast);  // the bake is deterministic
    rays = log.rays();
  }
  CHECK_EQ(rays.size(), rays_cast);  // the bake counts what it asks
  // Counted from the record (two per sample, along -g then +g, a gutter's samples too, which
  // the bake's sample count leaves out as not the charts').
  r.closest_rays =
      static_cast<size_t>(std::count_if(rays.begin(), rays.end(), [](const RecordedRay& ray) { return ray.closest; }));
  r.occlusion_rays = rays_cast - r.closest_rays;
  const std::vector<RecordedRay> sorted = mortonSorted(rays);
  reportProgress(progress, 0.35);
  // Then the bake and Embree alone on its rays in both orders take turns (bench/timing.h),
  // each keeping its fastest pass.
  const RTCScene scene = fine.value().scene().handle();
  int passes = 0;
  const auto ms = millisecondsInTurns(
      kPasses,
      [&] {
        const BakedLod baked = bakeLod(fine.value(), coarse, stats.width, stats.height, error, options);
        CHECK_EQ(baked.rays, rays_cast);  // the bake is deterministic
      },
      [&] { replay(scene, rays); },
      [&] {
        replay(scene, sorted);
        reportProgress(progress, 0.35 + 0.65 * ++passes / kPasses);
      });
  for (const double t : ms[0]) r.bake_pass_seconds.push_back(t / 1000);
  r.bake_seconds = fastest(ms[0]) / 1000;
  r.raw_bake_order_seconds = fastest(ms[1]) / 1000;
  r.raw_sorted_seconds = fastest(ms[2]) / 1000;
  return r;
}

}  // namespace aplod
