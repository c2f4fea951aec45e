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
               size_t& rays) const {
    double a = 0;
    search(scene, reach, origin, facet, frame, i, 1, &a, rays);
    return a;
  }
  // The same for every azimuth, into angles[0, azimuths()): the same angles, faster. The
  // azimuths' bisections take turns, a ray of each per step, and each step moves its bracket's
  // end by the ray's answer as an index, not a branch: the next azimuth's ray does not wait for
  // this one's answer, nor is it undone when a guess at the answer (right half the time) fails.
  void angles(const RayScene& scene, float reach, glm::vec3 origin, glm::dvec3 facet, const Frame& frame,
              double* angles, size_t& rays) const;

 private:
  // Azimuths [first, first + count) into out[0, count).
  void search(const RayScene& scene, float reach, glm::vec3 origin, glm::dvec3 facet, const Frame& frame, int first,
              int count, double* out, size_t& rays) const;

  static constexpr int kGroup = 16;  // azimuths searched together
  int steps_;
  std::vector<double> cos_, sin_;
};

// How far off a facet at p a horizon ray starts: a little more than the float rounding of
// the coordinates, and 1e-4 of the search radius.
double offFacet(glm::dvec3 p, double radius);

}  // namespace aplod
