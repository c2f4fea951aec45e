#include "verify/reference_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

#include "prefilter/brdf.h"
#include "util/random.h"
#include "verify/image_metrics.h"
#include "verify/render_common.h"

namespace aplod {

int adaptiveSpp(size_t triangles, double size_px) {
  const double disc = std::numbers::pi / 4 * size_px * size_px;
  const double per_pixel = 0.5 * static_cast<double>(triangles) / std::max(disc, 1.0);
  const double wanted = std::clamp(4 * per_pixel, 64.0, 1024.0);
  const int n = static_cast<int>(std::ceil(std::sqrt(wanted) - 1e-9));
  return n * n;
}

ReferenceRender renderReference(const FineSurface& fine, const Material& material, const Camera& camera,
                                glm::dvec3 light, int spp, uint64_t seed) {
  const auto start = std::chrono::steady_clock::now();
  const int n = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(std::max(spp, 1))) - 1e-9)));
  const double radius = computeBounds(fine.mesh().positions).diagonal() / 2;
  Image half[2] = {Image(camera.width, camera.height), Image(camera.width, camera.height)};
  const glm::vec3 eye(camera.eye);
  forEachPixel(camera, [&](int x, int y) {
    glm::dvec3 sum[2] = {glm::dvec3(0.0), glm::dvec3(0.0)};
    int hits[2] = {0, 0}, count[2] = {0, 0};
    const uint64_t pixel_key =
        splitmix(seed ^ splitmix((static_cast<uint64_t>(y + camera.y0) << 32) ^ static_cast<uint32_t>(x + camera.x0)));
    for (int j = 0; j < n * n; ++j) {
      const int sx = j % n, sy = j / n, h = (sx + sy) & 1;
      const uint64_t r = splitmix(pixel_key + static_cast<uint64_t>(j));
      const glm::dvec3 dir = camera.direction(x + (sx + unitInterval(r)) / n, y + (sy + unitInterval(splitmix(r))) / n);
      ++count[h];
      const std::optional<RayHit> hit =
          fine.scene().intersect(eye, glm::vec3(dir), 0.0f, std::numeric_limits<float>::infinity());
      if (!hit) continue;
      ++hits[h];
      const glm::dvec3 v = -dir;
      glm::dvec3 ng = fine.faceNormal(hit->face), ns = fine.shadingNormal(hit->face, hit->uv);
      if (glm::dot(ng, v) < 0) ng = -ng, ns = -ns;
      if (glm::dot(ng, light) <= 0) continue;  // the face turns away from the light
      // The hit from its barycentrics: eye + t dir carries the float rounding of t at the
      // camera's distance, enough to put shadow rays below the surface.
      const glm::dvec3 p = fine.point(hit->face, hit->uv);
      if (fine.scene().occluded(glm::vec3(p + rayOffset(p, radius) * ng), glm::vec3(light), 0.0f,
                                std::numeric_limits<float>::infinity()))
        continue;
      sum[h] +=
          shadeBaseMaterial(ns, light, v, fine.albedo(hit->face, hit->uv), fine.material(hit->face, hit->uv, material));
    }
    const size_t i = static_cast<size_t>(y) * camera.width + x;
    for (int h = 0; h < 2; ++h)
      if (count[h] > 0) {
        half[h].rgb[i] = glm::vec3(sum[h] / double(count[h]));
        half[h].coverage[i] = static_cast<float>(double(hits[h]) / count[h]);
      }
  });
  ReferenceRender out;
  out.spp = n * n;
  out.noise_floor = n > 1 ? noiseFloor(half[0], half[1]) : 0.0;  // one sample: no halves to compare
  // The halves' weights: n^2 odd leaves one more sample in half 0.
  const int c0 = (n * n + 1) / 2, c1 = n * n / 2;
  out.image = Image(camera.width, camera.height);
  for (size_t i = 0; i < out.image.pixelCount(); ++i) {
    out.image.rgb[i] = (float(c0) * half[0].rgb[i] + float(c1) * half[1].rgb[i]) / float(c0 + c1);
    out.image.coverage[i] = (float(c0) * half[0].coverage[i] + float(c1) * half[1].coverage[i]) / float(c0 + c1);
  }
  out.ms = millisecondsSince(start);
  return out;
}

ReferenceRender renderAdaptiveReference(const FineSurface& fine, const Material& material, const Camera& camera,
                                        glm::dvec3 light, int spp) {
  ReferenceRender ref = renderReference(fine, material, camera, light, spp);
  double ms = ref.ms;
  const double pixels = double(camera.width) * camera.height;
  while (ref.noise_floor > kNoiseTarget && ref.spp * 4 <= kMaxAdaptiveSpp &&
         pixels * ref.spp * 4 <= kMaxAdaptiveSamples) {
    ref = renderReference(fine, material, camera, light, ref.spp * 4);
    ms += ref.ms;
  }
  ref.ms = ms;
  return ref;
}

}  // namespace aplod
