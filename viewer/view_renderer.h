// The viewer's renderer: an asset's LODs on the GPU (OpenGL 3.3 core), shaded per variant by
// the GLSL port of prefilter/ (viewer/shaders/variants.glsl) with the maps as float
// textures, every MIP level from the files, hardware trilinear and anisotropic filtering.
// It draws with the sweep's camera (asset/camera.h), so that a frame matches the CPU LOD
// renderer's pixel for pixel (up to the filtering, and the cast shadows, which the GPU takes
// from a shadow map of the LOD filtered over the pixel's footprint where the CPU traces
// sub-pixel shadow rays: see tests/viewer).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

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
  std::array<std::vector<unsigned>, kMapKindCount> textures_;  // per MapKind
  // The full mesh's faces by material, each drawn with its own base colour texture and
  // normal map (if any), roughness and metalness; one part for a mesh of one material (and
  // every coarse LOD).
  struct Part {
    size_t first = 0, triangles = 0;  // a range of the corner buffer's triangles
    unsigned base_texture = 0;        // shared between parts with one texture
    unsigned normal_texture = 0;      // the input normal map, or 0
    float normal_scale = 1;
    unsigned roughness_texture = 0, metallic_texture = 0;  // MaterialMaps, or 0
    int roughness_channel = 1, metallic_channel = 2;
    std::optional<Material> material;  // none: the frame's material
  };
  std::vector<Part> parts_;
  std::vector<unsigned> base_textures_;  // owned; the parts' textures and normal maps
  int azimuths_ = 8;
  glm::vec3 centre_{0.0f};  // the LOD's bounding sphere, which the shadow map covers
  float radius_ = 0;
  uint64_t serial_ = 0;       // unique to this upload (what the renderer's shadow map holds)
  float horizon_radius_ = 0;  // the bake's horizon search radius for this LOD (0: none)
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
    bool shadows = true;  // the LOD's cast shadows (a shadow map filtered over each pixel)
  };
  // Draws `lod` into the bound framebuffer (viewport = the camera window's size).
  void draw(const GpuLod& lod, const Frame& frame) const;

  static constexpr int kShadowMapSize = 2048;

 private:
  ViewRenderer() = default;
  // Renders `lod`'s depth from `light` into the shadow map unless it holds that already;
  // returns the map's world-to-clip matrix.
  glm::mat4 shadowPass(const GpuLod& lod, glm::vec3 light) const;

  unsigned program_ = 0, shadow_program_ = 0;
  unsigned shadow_framebuffer_ = 0, shadow_depth_ = 0;
  // What the shadow map holds: the LOD (its upload's serial) and the light.
  mutable uint64_t shadow_serial_ = 0;
  mutable glm::vec3 shadow_light_{0.0f};
  mutable glm::mat4 shadow_projection_{1.0f};
};

// The camera's world-to-clip matrix for its window (what draw() renders with).
glm::mat4 viewProjection(const Camera& camera);

// The split view: `full` (the full mesh) left of a divider at `split_at` of the frame's
// width, `shown` right of it, the divider a 2-pixel line of `divider`'s colour.
void drawSplit(const ViewRenderer& renderer, const GpuLod& full, const GpuLod& shown, const ViewRenderer::Frame& frame,
               double split_at, glm::vec4 divider);

// The camera the viewer uses for an object `size_px` across in a width x height window:
// the sweep's camera with a frame of `height` lines and the window centred on it.
Camera viewerCamera(const BoundingSphere& sphere, const Mesh& mesh, double azimuth_deg, double elevation_deg,
                    double size_px, int width, int height);

}  // namespace aplod
