// An image as aplod renders it: linear HDR radiance and coverage per pixel.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

namespace aplod {

// A linear HDR render: per pixel the box-filtered radiance, with the background counting
// as black (so silhouette pixels hold coverage x radiance), and the covered fraction.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> rgb;   // width * height, row-major
  std::vector<float> coverage;  // width * height, in [0, 1]

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(size_t(w) * h, glm::vec3(0.0f)), coverage(size_t(w) * h, 0.0f) {}
  size_t pixelCount() const { return rgb.size(); }
};

}  // namespace aplod
