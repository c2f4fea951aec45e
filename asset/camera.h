// The sweep's camera (DESIGN 7): perspective, 30 degrees of vertical field of view, aimed
// at the bounding sphere's centre from (azimuth, elevation) in degrees (azimuth 0 along +x,
// 90 along +y; elevation 90 looks down -z), at the distance where the sphere's projected
// diameter is `size_px` pixels of a square frame `frame_px` pixels high. Only a window of
// the frame is rendered: the object's projected bounds, cropped about the centre to at
// most `max_res` pixels a side (the pixels keep their size: a large object is rendered in
// part, never downscaled, so the LOD and the filter footprint stay those of `size_px`).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh/mesh.h"

namespace aplod {

// A direction as (azimuth, elevation) in degrees: azimuth 0 along +x, 90 along +y;
// elevation 90 along +z.
struct Angles {
  double azimuth = 0, elevation = 0;
};

// A unit direction from (azimuth, elevation) in degrees: (cos el cos az, cos el sin az, sin el).
glm::dvec3 directionFromAngles(double azimuth_deg, double elevation_deg);

struct Camera {
  glm::dvec3 eye{0.0}, forward{0, 0, -1}, right{1, 0, 0}, up{0, 1, 0};
  double distance = 0;
  double pixel = 0;                           // the width of a pixel on the image plane at unit distance
  int frame = 0;                              // the frame's height (and width) in pixels
  int x0 = 0, y0 = 0, width = 0, height = 0;  // the rendered window, in frame pixels (y down)

  // The unit direction through window position (x, y) in pixels (0..width, 0..height; the
  // pixel (i, j) spans [i, i + 1) x [j, j + 1)).
  glm::dvec3 direction(double x, double y) const;
  // The direction's derivatives in window pixels, unnormalized directions d(x, y) =
  // forward + ..., for ray differentials: d(x + 1, y) - d(x, y) = pixel right.
  glm::dvec3 rawDirection(double x, double y) const {  // inline: the renderers call it per ray
    const double fx = (x0 + x - 0.5 * frame) * pixel, fy = (0.5 * frame - (y0 + y)) * pixel;
    return forward + fx * right + fy * up;
  }
  // Where `p` projects: (x, y) in window pixels (as direction() takes them) and, as z, its
  // depth along `forward` (not positive: at or behind the eye, x and y meaningless).
  glm::dvec3 project(glm::dvec3 p) const;
};

inline constexpr double kVerticalFovDeg = 30;
inline constexpr int kDefaultFramePx = 1080;  // a 1080-line screen

// `mesh`: its bounds tighten the window around the object. size_px > 0, max_res >= 1.
Camera makeCamera(const BoundingSphere& sphere, const Mesh& mesh, double azimuth_deg, double elevation_deg,
                  double size_px, int max_res, int frame_px = kDefaultFramePx);

}  // namespace aplod
