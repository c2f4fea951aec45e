// What the sweep's two renderers share: the parallel loop over a camera window's pixels and
// the offset that keeps a shadow ray off the surface it starts on.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <glm/vec3.hpp>

#include "asset/camera.h"

namespace aplod {

// How far off a surface a shadow ray starts: a little more than the float rounding of the
// coordinates, and a millionth of the object.
inline double rayOffset(glm::dvec3 p, double object_radius) {
  const double scale = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  return std::max(4e-7 * scale, 1e-6 * object_radius);
}

// fn(x, y) for every pixel of the camera's window, in parallel over 8 x 8 blocks.
template <class PixelFn>
void forEachPixel(const Camera& camera, PixelFn&& fn) {
  tbb::parallel_for(tbb::blocked_range2d<int>(0, camera.height, 8, 0, camera.width, 8),
                    [&](const tbb::blocked_range2d<int>& r) {
                      for (int y = r.rows().begin(); y != r.rows().end(); ++y)
                        for (int x = r.cols().begin(); x != r.cols().end(); ++x) fn(x, y);
                    });
}

inline double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace aplod
