// The horizon of a point in each of N azimuths of the coarse tangent frame (DESIGN 6): the
// highest occluded elevation within a search radius, found by bisecting the elevation with
// occlusion rays (horizon_steps bisections: at most 90 degrees / 2^steps off, 1.4 degrees
// for 6).
#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "bake/ray_scene.h"
#include "prefilter/frame.h"

namespace aplod {

class HorizonSearch {
 public:
  HorizonSearch(int azimuths, int steps);

  int azimuths() const { return static_cast<int>(cos_.size()); }
  // The unit tangent direction of azimuth i in `frame`: 2 pi i / N from t towards b.
  glm::dvec3 direction(const Frame& frame, int i) const { return cos_[i] * frame.t + sin_[i] * frame.b; }

  // The highest occluded elevation (radians above frame's tangent plane) in azimuth i seen
  // from `origin` (just above a facet of `scene` with unit normal `facet`, facing frame.n),
  // within `reach`; `rays` counts the occlusion rays cast. Every direction below the facet's
  // own plane is occluded by the facet: the search bisects from that elevation up to pi/2.
  // (Bisecting from -pi/2 with an offset origin instead lets rays just below a convex
  // surface's tangent plane slip past it: a bias of 2 sqrt(curvature x offset), 3 degrees
  // on the tests' waves.)
  double angle(const RayScene& scene, float reach, glm::vec3 origin, glm::dvec3 facet, const Frame& frame, int i,
               size_t& rays) const;

 private:
  int steps_;
  std::vector<double> cos_, sin_;
};

// How far off a facet at p a horizon ray starts: a little more than the float rounding of
// the coordinates, and 1e-4 of the search radius.
double offFacet(glm::dvec3 p, double radius);

}  // namespace aplod
