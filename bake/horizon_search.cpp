#include "bake/horizon_search.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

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
  double lo = facing > 1e-9 ? std::atan(-glm::dot(facet, d) / facing) : -std::numbers::pi / 2,
         hi = std::numbers::pi / 2;
  for (int step = 0; step < steps_; ++step) {
    const double mid = 0.5 * (lo + hi);
    const glm::dvec3 w = std::cos(mid) * d + std::sin(mid) * frame.n;
    ++rays;
    if (scene.occluded(origin, glm::vec3(w), 0.0f, reach))
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

double offFacet(glm::dvec3 p, double radius) {
  const double scale = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  return std::max(1e-4 * radius, 4e-7 * scale);
}

}  // namespace aplod
