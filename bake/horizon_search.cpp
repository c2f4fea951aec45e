#include "bake/horizon_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "util/check.h"

namespace aplod {

HorizonSearch::HorizonSearch(int azimuths, int steps) : steps_(steps) {
  for (int i = 0; i < azimuths; ++i) {
    const double phi = 2 * std::numbers::pi * i / azimuths;
    cos_.push_back(std::cos(phi));
    sin_.push_back(std::sin(phi));
  }
}

void HorizonSearch::angles(const RayScene& scene, float reach, glm::vec3 origin, glm::dvec3 facet, const Frame& frame,
                           double* angles, size_t& rays) const {
  for (int first = 0; first < azimuths(); first += kGroup)
    search(scene, reach, origin, facet, frame, first, std::min(kGroup, azimuths() - first), angles + first, rays);
}

void HorizonSearch::search(const RayScene& scene, float reach, glm::vec3 origin, glm::dvec3 facet, const Frame& frame,
                           int first, int count, double* out, size_t& rays) const {
  DCHECK_LE(count, kGroup);
  // One azimuth's bracket of elevations: end[0] the high end (unoccluded), end[1] the low
  // (occluded), and the same as unit vectors (cos, sin) in the plane of d and n. The middle
  // direction is their normalized sum (no sine or cosine per ray), or d where they are
  // opposite (the first step from -pi/2).
  // (No initializers: every member of the first `count` is set below, and the others are
  // never read.)
  struct Bracket {
    glm::dvec3 d;
    double end[2];
    glm::dvec2 v[2];
    // The bracket's angle halves at every step whichever way its ray goes, so the length of
    // v[0] + v[1] at step k, 2 cos(theta_k / 2), does not wait for the rays: each step finds
    // the next one's by the half-angle formula, cos(theta / 2) = sqrt((1 + cos theta) / 2)
    // from cos theta_0 = v[0].v[1].
    double cos_half, inverse_length;
  };
  const auto inverseLength = [](double cos_half) { return cos_half > 5e-13 ? 0.5 / cos_half : 0.0; };
  std::array<Bracket, kGroup> brackets;
  const double facing = glm::dot(facet, frame.n);
  for (int k = 0; k < count; ++k) {
    Bracket& b = brackets[k];
    b.d = direction(frame, first + k);
    // The low end, the facet's own horizon along d: the angle whose direction (cos, sin) is
    // (facing, -facet.d) normalized.
    const double across = -glm::dot(facet, b.d);
    b.end[1] = facing > 1e-9 ? std::atan(across / facing) : -std::numbers::pi / 2;
    b.end[0] = std::numbers::pi / 2;
    b.v[1] =
        facing > 1e-9 ? glm::dvec2(facing, across) / std::sqrt(facing * facing + across * across) : glm::dvec2(0, -1);
    b.v[0] = glm::dvec2(0, 1);
    b.cos_half = std::sqrt(std::max(0.0, 0.5 * (1 + b.v[1].y)));  // v[0] is (0, 1)
    b.inverse_length = inverseLength(b.cos_half);
  }
  const RayScene::Occluder occluder = scene.occluderFrom(origin, 0.0f, reach);
  for (int step = 0; step < steps_; ++step)
    for (int k = 0; k < count; ++k) {
      Bracket& b = brackets[k];
      const double mid = 0.5 * (b.end[0] + b.end[1]);
      const glm::dvec2 v_mid = b.inverse_length > 0 ? (b.v[0] + b.v[1]) * b.inverse_length : glm::dvec2(1, 0);
      const glm::dvec3 w = v_mid.x * b.d + v_mid.y * frame.n;
      b.cos_half = std::sqrt(0.5 * (1 + b.cos_half));
      b.inverse_length = inverseLength(b.cos_half);
      const int occluded = occluder.occluded(glm::vec3(w)) ? 1 : 0;  // the end that moves
      b.end[occluded] = mid;
      b.v[occluded] = v_mid;
    }
  rays += static_cast<size_t>(steps_) * count;
  for (int k = 0; k < count; ++k) out[k] = 0.5 * (brackets[k].end[0] + brackets[k].end[1]);
}

double offFacet(glm::dvec3 p, double radius) {
  const double scale = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  return std::max(1e-4 * radius, 4e-7 * scale);
}

}  // namespace aplod
