// The viewer's renderer: an asset's LODs on the GPU (OpenGL 3.3 core), shaded per variant by
// the GLSL port of prefilter/ (viewer/shaders/variants.glsl) with the maps as float
// textures, every MIP level from the files, hardware trilinear and anisotropic filtering.
// It draws with the sweep's camera (asset/camera.h), so that a frame matches the CPU LOD
// renderer's pixel for pixel (up to the filtering and the shadows, which the GPU does not
// trace: see tests/viewer).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "asset/asset_folder.h"
#include "asset/camera.h"
#include "prefilter/variants.h"
#include "util/result.h"

namespace aplod {

// One LOD's vertex buffer (three corners per triangle: UVs live on the corners) and map
// textures (ceil(channels / 4) RGBA32F textures per map, all MIP levels). Needs a current
// GL context; frees its objects in the destructor (with that context still current).
class GpuLod {
 public:
  static Result<std::unique_ptr<GpuLod>> upload(const Asset& asset, int index, float max_anisotropy);
  ~GpuLod();
  GpuLod(const GpuLod&) = delete;
  GpuLod& operator=(const GpuLod&) = delete;

  int index() const { return index_; }
  size_t triangles() const { return triangles_; }
  const MapSet& maps() const { return maps_; }

 private:
  friend class ViewRenderer;
  GpuLod() = default;
  int index_ = 0;
  size_t triangles_ = 0;
  unsigned vao_ = 0, vbo_ = 0;
  MapSet maps_ = MapSet::none();
  std::array<std::vector<unsigned>, 4> textures_;  // per MapKind
  unsigned base_texture_ = 0;                      // the full mesh's diffuse texture, if any
  int azimuths_ = 8;
};

class ViewRenderer {
 public:
  // Compiles the programs (the error carries the GL log).
  static Result<std::unique_ptr<ViewRenderer>> create();
  ~ViewRenderer();

  struct Frame {
    Camera camera;  // its window is the viewport
    glm::dvec3 light{0, 0, 1};
    Variant variant = Variant::Full;
    Material material;
    float roughness_scale = 1;
    bool wireframe = false;
    bool tone_map = false;  // false: linear radiance (float targets); true: display sRGB
    float exposure = 1;
  };
  // Draws `lod` into the bound framebuffer (viewport = the camera window's size).
  void draw(const GpuLod& lod, const Frame& frame) const;

 private:
  ViewRenderer() = default;
  unsigned program_ = 0;
};

// The camera the viewer uses for an object `size_px` across in a width x height window:
// the sweep's camera with a frame of `height` lines and the window centred on it.
Camera viewerCamera(const BoundingSphere& sphere, const Mesh& mesh, double azimuth_deg, double elevation_deg,
                    double size_px, int width, int height);

}  // namespace aplod
