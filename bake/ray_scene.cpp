#include "bake/ray_scene.h"

#include "util/check.h"

#include <cstring>
#include <limits>

namespace aplod {

namespace {

const char* errorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "error";
}

}  // namespace

Result<std::shared_ptr<EmbreeDevice>> EmbreeDevice::create(int threads) {
  std::shared_ptr<EmbreeDevice> device(new EmbreeDevice());
  const std::string config = "threads=" + std::to_string(threads);
  device->device_ = rtcNewDevice(config.c_str());
  if (!device->device_)
    return Error{std::string("Embree: cannot create a device: ") + errorName(rtcGetDeviceError(nullptr))};
  rtcSetDeviceErrorFunction(device->device_, &EmbreeDevice::onError, device.get());
  device->threads_ = threads;
  return device;
}

EmbreeDevice::~EmbreeDevice() {
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeDevice::onError(void* self, RTCError code, const char* message) {
  auto* device = static_cast<EmbreeDevice*>(self);
  std::lock_guard<std::mutex> lock(device->mutex_);
  device->last_error_ = std::string("Embree: ") + errorName(code) + (message ? std::string(": ") + message : "");
  ++device->errors_;
}

std::string EmbreeDevice::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

Result<RayScene> RayScene::build(std::shared_ptr<EmbreeDevice> device, const Mesh& mesh) {
  if (mesh.triangles.empty()) return Error{"Embree: a scene needs at least one triangle"};
  checkMesh(mesh);
  const size_t errors_before = device->errorCount();
  RayScene scene;
  scene.device_ = std::move(device);
  const RTCDevice d = scene.device_->handle();
  scene.scene_ = rtcNewScene(d);
  if (!scene.scene_) return Error{scene.device_->lastError()};
  rtcSetSceneFlags(scene.scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene.scene_, RTC_BUILD_QUALITY_HIGH);

  RTCGeometry geometry = rtcNewGeometry(d, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree owns (and pads) these buffers, so the mesh may go away after the build.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.positions.size()));
  auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(uint32_t), mesh.triangles.size()));
  if (!vertices || !indices) {
    rtcReleaseGeometry(geometry);
    return Error{"Embree: cannot allocate the mesh buffers: " + scene.device_->lastError()};
  }
  std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * 3 * sizeof(float));
  std::memcpy(indices, mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(uint32_t));
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene.scene_, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene.scene_);
  if (scene.device_->errorCount() != errors_before) return Error{scene.device_->lastError()};
  return scene;
}

RayScene::RayScene(RayScene&& other) noexcept : device_(std::move(other.device_)), scene_(other.scene_) {
  other.scene_ = nullptr;
}

RayScene& RayScene::operator=(RayScene&& other) noexcept {
  if (this != &other) {
    if (scene_) rtcReleaseScene(scene_);
    device_ = std::move(other.device_);
    scene_ = other.scene_;
    other.scene_ = nullptr;
  }
  return *this;
}

RayScene::~RayScene() {
  if (scene_) rtcReleaseScene(scene_);
}

namespace {

RTCRay makeRay(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) {
  RTCRay ray;
  ray.org_x = origin.x, ray.org_y = origin.y, ray.org_z = origin.z;
  ray.dir_x = direction.x, ray.dir_y = direction.y, ray.dir_z = direction.z;
  ray.tnear = t_near;
  ray.tfar = t_far;
  ray.time = 0;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  return ray;
}

}  // namespace

std::optional<RayHit> RayScene::intersect(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit query;
  query.ray = makeRay(origin, direction, t_near, t_far);
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &query);
  if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.t = query.ray.tfar;
  hit.face = query.hit.primID;
  hit.uv = glm::vec2(query.hit.u, query.hit.v);
  hit.geometric_normal = glm::vec3(query.hit.Ng_x, query.hit.Ng_y, query.hit.Ng_z);
  return hit;
}

bool RayScene::occluded(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = makeRay(origin, direction, t_near, t_far);
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar == -std::numeric_limits<float>::infinity();
}

}  // namespace aplod
