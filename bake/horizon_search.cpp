#include "bake/horizon_search.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace aplod {

HorizonSearch::HorizonSearch(int azimuths, int steps) : steps_(steps) {
  for (int i = 0; i < azimuths; ++i) {
    const double phi = 2 * std::numbers::pi * i / azimuths;
    cos_.push_back(std::cos(phi));
    sin_.push_back(std::sin(phi));
  }
}

double HorizonSearch::angle(const RayScene& scene, float reach, glm::vec3 origin, glm::dvec3 facet, const Frame& frame,
                            int i, size_t& rays) const {
  const glm::dvec3 d = direction(frame, i);
  const double facing = glm::dot(facet, frame.n);
  // The bracket's lower end, the facet's own horizon along d: the angle whose direction
  // (cos, sin) in the plane of d and n is (facing, -facet.d) normalized.
  const double across = -glm::dot(facet, d);
  double lo = facing > 1e-9 ? std::atan(across / facing) : -std::numbers::pi / 2, hi = std::numbers::pi / 2;
  // The bracket's ends as unit vectors (cos, sin) in that plane: the middle direction is
  // their normalized sum (no sine or cosine per ray), or d where they are opposite (the
  // first step from -pi/2).
  glm::dvec2 v_lo = facing > 1e-9 ? glm::dvec2(facing, across) / std::sqrt(facing * facing + across * across)
                                  : glm::dvec2(0, -1),
             v_hi(0, 1);
  const RayScene::Occluder occluder = scene.occluderFrom(origin, 0.0f, reach);
  for (int step = 0; step < steps_; ++step) {
    const double mid = 0.5 * (lo + hi);
    const glm::dvec2 sum = v_lo + v_hi;
    const double length = glm::length(sum);
    const glm::dvec2 v_mid = length > 1e-12 ? sum / length : glm::dvec2(1, 0);
    const glm::dvec3 w = v_mid.x * d + v_mid.y * frame.n;
    ++rays;
    if (occluder.occluded(glm::vec3(w)))
      lo = mid, v_lo = v_mid;
    else
      hi = mid, v_hi = v_mid;
  }
  return 0.5 * (lo + hi);
}

double offFacet(glm::dvec3 p, double radius) {
  const double scale = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  return std::max(1e-4 * radius, 4e-7 * scale);
}

}  // namespace aplod
