#include "verify/gltf_sampler.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "prefilter/color.h"

namespace aplod {

namespace {

// 8-bit texels as floats; `srgb` decodes to linear first (as a GPU's sRGB texture does
// before filtering).
MapLevel decoded(const GltfImage& image, bool srgb) {
  MapLevel level{image.width, image.height, image.channels, std::vector<float>(image.pixels.size())};
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const float x = image.pixels[i] / 255.0f;
    level.texels[i] = srgb ? srgbToLinear(x) : x;
  }
  return level;
}

// One texture's pyramid: its given levels, or with one level the engine's 2x2 averages.
std::vector<MapLevel> pyramid(const std::vector<GltfLodTextures>& levels, GltfImage GltfLodTextures::*texture,
                              bool srgb) {
  if ((levels[0].*texture).empty()) return {};
  if (levels.size() == 1) return mipChain(decoded(levels[0].*texture, srgb));
  std::vector<MapLevel> out;
  for (const GltfLodTextures& l : levels) out.push_back(decoded(l.*texture, srgb));
  return out;
}

glm::dvec3 bilinear(const MapLevel& m, glm::dvec2 uv) {
  const double s = uv.x * m.width - 0.5, t = uv.y * m.height - 0.5;
  const int x0 = static_cast<int>(std::floor(s)), y0 = static_cast<int>(std::floor(t));
  const double fx = s - x0, fy = t - y0;
  glm::dvec3 sum(0.0);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int x = std::clamp(x0 + dx, 0, m.width - 1), y = std::clamp(y0 + dy, 0, m.height - 1);
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      const float* p = m.texel(x, y);
      sum += w * glm::dvec3(p[0], p[1], p[2]);
    }
  return sum;
}

}  // namespace

GltfSampler::GltfSampler(const Mesh& lod, const LodMaps& maps, const Material& material,
                         const GltfTextureOptions& options, bool moment_levels)
    : mesh_(toGltfMesh(lod)) {
  const std::vector<GltfLodTextures> t =
      moment_levels ? bakeGltfTextureLevels(lod, mesh_, maps, material, options)
                    : std::vector<GltfLodTextures>{bakeGltfTextures(lod, mesh_, maps, material, options)};
  base_color_ = pyramid(t, &GltfLodTextures::base_color, true);
  normal_ = pyramid(t, &GltfLodTextures::normal, false);
  orm_ = pyramid(t, &GltfLodTextures::orm, false);
  metallic_texels_ = !t.empty() && t[0].metallic_texels;
  anisotropy_ = pyramid(t, &GltfLodTextures::anisotropy, false);
  anisotropy_rotation_ = {std::cos(t[0].anisotropy_rotation), std::sin(t[0].anisotropy_rotation)};
}

glm::dvec3 GltfSampler::filtered(const std::vector<MapLevel>& levels, MapFilter filter, glm::dvec2 uv,
                                 glm::dvec2 duv_dx, glm::dvec2 duv_dy) {
  thread_local std::vector<FilterProbe> probes;
  footprintProbes(filter, uv, duv_dx, duv_dy, glm::dvec2(levels[0].width, levels[0].height), probes);
  glm::dvec3 sum(0.0);
  for (const FilterProbe& p : probes) {
    // Trilinear: bilinear at the two levels about `level`, clamped to the pyramid.
    const double lambda = std::clamp(std::isfinite(p.level) ? p.level : 0.0, 0.0, double(levels.size() - 1));
    const int l0 = static_cast<int>(std::floor(lambda)), l1 = std::min(l0 + 1, static_cast<int>(levels.size()) - 1);
    const double f = lambda - l0;
    glm::dvec3 value = bilinear(levels[static_cast<size_t>(l0)], p.uv);
    if (f > 0) value = (1 - f) * value + f * bilinear(levels[static_cast<size_t>(l1)], p.uv);
    sum += p.weight * value;
  }
  return sum;
}

GltfTexel GltfSampler::texel(MapFilter filter, uint32_t face, glm::dvec3 bary, glm::dvec2 uv, glm::dvec2 duv_dx,
                             glm::dvec2 duv_dy, const CoarsePoint& coarse, const Material& material) const {
  GltfTexel out = gltfTexel(Footprint{}, material, coarse);  // the untextured material
  const glm::dvec2 gl_uv(uv.x, 1 - uv.y);                    // glTF's origin is the top left
  const glm::dvec2 gl_dx(duv_dx.x, -duv_dx.y), gl_dy(duv_dy.x, -duv_dy.y);
  if (!base_color_.empty()) out.base_color = filtered(base_color_, filter, gl_uv, gl_dx, gl_dy);
  if (!orm_.empty()) {
    const glm::dvec3 orm = filtered(orm_, filter, gl_uv, gl_dx, gl_dy);
    out.roughness = std::clamp(orm.y, 0.0, 1.0);
    if (metallic_texels_) out.metallic = std::clamp(orm.z, 0.0, 1.0);  // metallicFactor 1
  }
  if (!normal_.empty() && !mesh_.tangents.empty()) {
    glm::dvec3 n(0.0), t(0.0), b(0.0);
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh_.indices[3 * face + k];
      const glm::dvec3 nv = mesh_.normals[v], tv = glm::dvec3(mesh_.tangents[v]);
      n += bary[k] * nv;
      t += bary[k] * tv;
      b += bary[k] * glm::cross(nv, tv) * double(mesh_.tangents[v].w);
    }
    t = glm::normalize(t), b = glm::normalize(b);
    const glm::dvec3 local = 2.0 * filtered(normal_, filter, gl_uv, gl_dx, gl_dy) - 1.0;
    const glm::dvec3 world = local.x * t + local.y * b + local.z * glm::normalize(n);
    if (glm::length(world) > 1e-12) out.normal = glm::normalize(world);
    if (!anisotropy_.empty()) {
      const glm::dvec3 a = filtered(anisotropy_, filter, gl_uv, gl_dx, gl_dy);
      glm::dvec2 d(2 * a.x - 1, 2 * a.y - 1);
      d = glm::length(d) > 0 ? glm::normalize(d) : glm::dvec2(1, 0);  // x > 0 as written: never zero
      const double c = anisotropy_rotation_.x, sn = anisotropy_rotation_.y;
      d = glm::dvec2(c * d.x - sn * d.y, sn * d.x + c * d.y);  // three.js: the anisotropyRotation matrix
      out.anisotropic = true;
      out.anisotropy = std::clamp(a.z, 0.0, 1.0);
      out.anisotropy_t = t * d.x + b * d.y, out.anisotropy_b = b * d.x - t * d.y;
    }
  }
  return out;
}

}  // namespace aplod
