// Embree 3 ray queries against one triangle mesh: the fine mesh for the bake and the
// reference renderer, a coarse LOD for the LOD renderer's shadow rays.
//
// Based on: Wald et al. Embree: a kernel framework for efficient CPU ray tracing. 2014.
#pragma once

#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh/mesh.h"
#include "util/result.h"

namespace aplod {

// The process's Embree device. Create one per process: its thread count ("threads=N")
// caps the whole process's TBB while it lives. Errors Embree reports through its callback
// (installed right after creation) are kept for messages and counted.
class EmbreeDevice {
 public:
  static Result<std::shared_ptr<EmbreeDevice>> create(int threads);
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice handle() const { return device_; }
  int threads() const { return threads_; }
  size_t errorCount() const { return errors_; }
  std::string lastError() const;

 private:
  EmbreeDevice() = default;
  static void onError(void* self, RTCError code, const char* message);

  RTCDevice device_ = nullptr;
  int threads_ = 0;
  std::atomic<size_t> errors_{0};
  mutable std::mutex mutex_;
  std::string last_error_;
};

struct RayHit {
  float t = 0;                       // distance along the (unit or not) direction
  uint32_t face = 0;                 // triangle index in the mesh
  glm::vec2 uv{0.0f};                // barycentrics: p = (1 - u - v) a + u b + v c
  glm::vec3 geometric_normal{0.0f};  // along (b - a) x (c - a), of no particular length
};

// One query as Embree was given it (in the scene's units, after RayScene's scaling).
struct RecordedRay {
  glm::vec3 origin, direction;
  float t_near = 0, t_far = 0;
  bool closest = false;  // rtcIntersect1; else rtcOccluded1
};

// The queries a RayScene is asked while a log is attached: each thread's in the order it
// asked them, so that a benchmark can give Embree exactly a bake's rays (bench/bake_compare.h).
// Each thread's record is kept in blocks of kBlock rays, so that it never grows by copying
// itself (a bake asks hundreds of millions: a doubling vector would hold up to three times
// their bytes while it grows).
class RayLog {
 public:
  static constexpr size_t kBlock = size_t{1} << 20;
  void add(const RecordedRay& ray) {
    std::vector<std::vector<RecordedRay>>& blocks = per_thread_.local();
    if (blocks.empty() || blocks.back().size() == kBlock) blocks.emplace_back().reserve(kBlock);
    blocks.back().push_back(ray);
  }
  size_t size() const;
  // Every thread's record, one after another.
  std::vector<RecordedRay> rays() const;

 private:
  tbb::enumerable_thread_specific<std::vector<std::vector<RecordedRay>>> per_thread_;
};

// A committed scene of one mesh, with Embree's robust traversal: rays through shared edges
// do not slip between triangles. Rays aimed exactly at a vertex can (a known Embree 3
// limitation, about 1% of such rays on a smooth mesh), so samplers jitter their rays.
// Safe to query from many threads.
//
// Embree computes in float with products of up to three coordinates, so it misses
// everything on meshes whose coordinates are far from 1 (beyond about 1e14 the products
// overflow, below about 1e-13 they vanish) and asserts on a ray origin beyond 1.8e18. The
// scene therefore holds the mesh scaled by a power of two, 2^-k with 2^k near its largest
// coordinate, and scales every ray's origin and range the same way: exact in binary
// floating point, so a query gives the same hit (t in the caller's units) at any scale.
class RayScene {
 public:
  static Result<RayScene> build(std::shared_ptr<EmbreeDevice> device, const Mesh& mesh);
  RayScene(RayScene&& other) noexcept;
  RayScene& operator=(RayScene&& other) noexcept;
  ~RayScene();

  // The nearest hit with t in [t_near, t_far], or none. (Inline, as Occluder::occluded: the
  // bake asks two per sample, 30M for igea's LOD 1.)
  std::optional<RayHit> intersect(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    if (!validOrigin(origin * scale_)) return std::nullopt;
    RTCRayHit query = closestQuery(origin * scale_, direction, t_near * scale_, t_far * scale_);
    rtcIntersect1(scene_, &context, &query);
    if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return hitOf(query);
  }
  // The nearer of the hits along `direction` and against it with t in [0, t_far], the first
  // ray along it and the second against it no farther than the first's hit (a tie goes to
  // the second): as intersect() twice, the second's range and the answer chosen from the
  // first's without a branch (half the first rays miss, past any guess).
  std::optional<RayHit> nearerOfBothWays(glm::vec3 origin, glm::vec3 direction, float t_far) const {
    const glm::vec3 o = origin * scale_;
    if (!validOrigin(o)) return std::nullopt;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit query[2];
    query[0] = closestQuery(o, direction, 0.0f, t_far * scale_);
    rtcIntersect1(scene_, &context, &query[0]);
    query[1] = closestQuery(o, -direction, 0.0f, query[0].ray.tfar);  // Embree leaves tfar as it was on a miss
    rtcIntersect1(scene_, &context, &query[1]);
    const RTCRayHit& q = query[query[1].hit.geomID != RTC_INVALID_GEOMETRY_ID ? 1 : 0];
    if (q.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return hitOf(q);
  }
  // Whether anything lies along the ray with t in [t_near, t_far].
  bool occluded(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) const;
  // Occlusion rays from one origin over one range, the origin checked and scaled once: for
  // a search that casts many rays from a point (HorizonSearch). Each answers as occluded().
  class Occluder {
   public:
    // Inline: a horizon search casts 45M of them in igea's bake, a call and its spills each.
    bool occluded(glm::vec3 direction) const {
      if (!valid_) return false;
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      RTCRay ray = makeRay(origin_, direction, t_near_, t_far_);
      if (scene_->log_) [[unlikely]]
        scene_->log_->add({origin_, direction, t_near_, t_far_, false});
      rtcOccluded1(scene_->scene_, &context, &ray);
      return ray.tfar == -std::numeric_limits<float>::infinity();  // Embree's mark of a hit
    }

   private:
    friend class RayScene;
    const RayScene* scene_ = nullptr;
    glm::vec3 origin_{0.0f};        // in the scene's units
    float t_near_ = 0, t_far_ = 0;  // the same
    bool valid_ = false;            // an origin Embree takes
  };
  Occluder occluderFrom(glm::vec3 origin, float t_near, float t_far) const;

  const std::shared_ptr<EmbreeDevice>& device() const { return device_; }
  // The factor (a power of two) between the caller's units and the scene's.
  float scale() const { return scale_; }
  // Embree's scene, for a peer that queries it without this class (the bake benchmark).
  RTCScene handle() const { return scene_; }
  // Records every later query into `log` (none: stops); not while queries run.
  void record(RayLog* log) { log_ = log; }

 private:
  RayScene() = default;
  // Embree asserts on a ray whose origin lies beyond this (its FLT_LARGE, 1.844e18) or is not
  // finite. The callers keep their rays near the mesh (the sweep refuses cameras far beyond
  // it), so such a ray only comes from a mesh and a camera at different scales: it misses.
  static constexpr float kLargestOrigin = 1e18f;
  static bool validOrigin(glm::vec3 o) {
    return std::abs(o.x) <= kLargestOrigin && std::abs(o.y) <= kLargestOrigin && std::abs(o.z) <= kLargestOrigin;
  }
  // A closest-hit query of no hit yet, in the scene's units, recorded where a log is attached.
  RTCRayHit closestQuery(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) const {
    RTCRayHit query;
    query.ray = makeRay(origin, direction, t_near, t_far);
    query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    if (log_) [[unlikely]]
      log_->add({origin, direction, t_near, t_far, true});
    return query;
  }
  RayHit hitOf(const RTCRayHit& query) const {
    RayHit hit;
    hit.t = query.ray.tfar * inverse_scale_;
    hit.face = query.hit.primID;
    hit.uv = glm::vec2(query.hit.u, query.hit.v);
    hit.geometric_normal = glm::vec3(query.hit.Ng_x, query.hit.Ng_y, query.hit.Ng_z);
    return hit;
  }
  static RTCRay makeRay(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) {
    RTCRay ray;
    ray.org_x = origin.x, ray.org_y = origin.y, ray.org_z = origin.z;
    ray.dir_x = direction.x, ray.dir_y = direction.y, ray.dir_z = direction.z;
    ray.tnear = t_near, ray.tfar = t_far, ray.time = 0;
    ray.mask = 0xFFFFFFFFu, ray.id = 0, ray.flags = 0;
    return ray;
  }
  float scale_ = 1, inverse_scale_ = 1;
  RayLog* log_ = nullptr;
  std::shared_ptr<EmbreeDevice> device_;
  RTCScene scene_ = nullptr;
};

}  // namespace aplod
