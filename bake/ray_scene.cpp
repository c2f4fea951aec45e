#include "bake/ray_scene.h"

#include "util/check.h"

#include <algorithm>
#include <cmath>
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
  // 2^-k with 2^(k-1) <= the largest |coordinate| < 2^k: coordinates in (-1, 1).
  float largest = 0;
  for (const glm::vec3& p : mesh.positions) largest = std::max({largest, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  int k = 0;
  if (largest > 0 && std::isfinite(largest)) std::frexp(largest, &k);
  scene.scale_ = std::ldexp(1.0f, -k);
  scene.inverse_scale_ = std::ldexp(1.0f, k);
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) vertices[3 * i + c] = mesh.positions[i][c] * scene.scale_;
  std::memcpy(indices, mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(uint32_t));
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene.scene_, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene.scene_);
  if (scene.device_->errorCount() != errors_before) return Error{scene.device_->lastError()};
  return scene;
}

size_t RayLog::size() const {
  size_t n = 0;
  for (const auto& blocks : per_thread_)
    for (const std::vector<RecordedRay>& b : blocks) n += b.size();
  return n;
}

std::vector<RecordedRay> RayLog::rays() const {
  std::vector<RecordedRay> all;
  all.reserve(size());
  for (const auto& blocks : per_thread_)
    for (const std::vector<RecordedRay>& b : blocks) all.insert(all.end(), b.begin(), b.end());
  return all;
}

RayScene::RayScene(RayScene&& other) noexcept
    : scale_(other.scale_),
      inverse_scale_(other.inverse_scale_),
      log_(other.log_),
      device_(std::move(other.device_)),
      scene_(other.scene_) {
  other.scene_ = nullptr;
}

RayScene& RayScene::operator=(RayScene&& other) noexcept {
  if (this != &other) {
    if (scene_) rtcReleaseScene(scene_);
    device_ = std::move(other.device_);
    scene_ = other.scene_;
    scale_ = other.scale_;
    inverse_scale_ = other.inverse_scale_;
    log_ = other.log_;
    other.scene_ = nullptr;
  }
  return *this;
}

RayScene::~RayScene() {
  if (scene_) rtcReleaseScene(scene_);
}

bool RayScene::occluded(glm::vec3 origin, glm::vec3 direction, float t_near, float t_far) const {
  return occluderFrom(origin, t_near, t_far).occluded(direction);
}

RayScene::Occluder RayScene::occluderFrom(glm::vec3 origin, float t_near, float t_far) const {
  Occluder o;
  o.scene_ = this;
  o.origin_ = origin * scale_;
  o.t_near_ = t_near * scale_, o.t_far_ = t_far * scale_;
  o.valid_ = validOrigin(o.origin_);
  return o;
}

}  // namespace aplod
