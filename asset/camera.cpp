#include "asset/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

namespace aplod {

glm::dvec3 directionFromAngles(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * std::numbers::pi / 180, el = elevation_deg * std::numbers::pi / 180;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

glm::dvec3 Camera::direction(double x, double y) const { return glm::normalize(rawDirection(x, y)); }

glm::dvec3 Camera::project(glm::dvec3 p) const {
  const glm::dvec3 q = p - eye;
  const double depth = glm::dot(q, forward);
  return {glm::dot(q, right) / depth / pixel + 0.5 * frame - x0, 0.5 * frame - glm::dot(q, up) / depth / pixel - y0,
          depth};
}

Camera makeCamera(const BoundingSphere& sphere, const Mesh& mesh, double azimuth_deg, double elevation_deg,
                  double size_px, int max_res, int frame_px) {
  Camera c;
  const double az = azimuth_deg * std::numbers::pi / 180, el = elevation_deg * std::numbers::pi / 180;
  const glm::dvec3 w = directionFromAngles(azimuth_deg, elevation_deg);
  c.frame = frame_px;
  c.pixel = 2 * std::tan(kVerticalFovDeg / 2 * std::numbers::pi / 180) / frame_px;
  // The sphere's silhouette, a circle of radius tan(beta) at unit distance with
  // sin(beta) = r / d, spans size_px pixels.
  const double radius = std::max(sphere.radius, 1e-30);
  const double beta = std::atan(0.5 * size_px * c.pixel);
  c.distance = radius / std::sin(beta);
  c.eye = sphere.center + c.distance * w;
  c.forward = -w;
  // The world's +z projected onto the image plane, continued to (-cos az, -sin az, 0) when
  // looking straight down.
  c.up = glm::dvec3(-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el));
  c.right = glm::cross(c.forward, c.up);

  // The window: the projected vertices' bounds (all in front of the eye: they lie in the
  // sphere), at least one pixel, cropped about their centre to max_res.
  double lo_x = std::numeric_limits<double>::max(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (const glm::vec3& p : mesh.positions) {
    const glm::dvec3 at = c.project(glm::dvec3(p));  // in frame pixels: the window is not placed yet
    if (!(at.z > 0)) continue;
    const double x = at.x, y = at.y;
    lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
  }
  if (!(lo_x <= hi_x)) lo_x = hi_x = lo_y = hi_y = 0.5 * frame_px;
  auto span = [&](double lo, double hi, int& start, int& size) {
    int a = static_cast<int>(std::floor(lo)), b = static_cast<int>(std::ceil(hi));
    if (b <= a) b = a + 1;
    if (b - a > max_res) {
      const int centre = static_cast<int>(std::floor(0.5 * (lo + hi)));
      a = centre - max_res / 2;
      b = a + max_res;
    }
    start = a;
    size = b - a;
  };
  span(lo_x, hi_x, c.x0, c.width);
  span(lo_y, hi_y, c.y0, c.height);
  return c;
}

}  // namespace aplod
