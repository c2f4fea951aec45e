#include "gltf/gltf_textures.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "util/check.h"
#include "util/image_io.h"

namespace aplod {

namespace {

// The triangle and barycentrics that texel centres take their frame from: the first
// triangle (in index order) that covers the centre, else the nearest one whose clamped
// barycentric point lies within kReach texels (a border texel with coverage whose centre
// is outside every triangle).
constexpr double kReach = 1.5;
struct TexelClaim {
  uint32_t face = UINT32_MAX;
  glm::vec3 bary{0.0f};
  float distance2 = std::numeric_limits<float>::infinity();  // 0: inside
};

std::vector<TexelClaim> claimTexelCentres(const GltfMesh& gltf, int width, int height) {
  std::vector<TexelClaim> claims(static_cast<size_t>(width) * height);
  const size_t faces = gltf.indices.size() / 3;
  for (uint32_t f = 0; f < faces; ++f) {
    glm::dvec2 p[3];
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = gltf.uvs[gltf.indices[3 * f + k]];
      p[k] = {uv.x * width, uv.y * height};
    }
    const glm::dvec2 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double det = e1.x * e2.y - e2.x * e1.y;
    if (std::abs(det) < 1e-12) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].x, p[1].x, p[2].x}) - kReach)));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({p[0].x, p[1].x, p[2].x}) + kReach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].y, p[1].y, p[2].y}) - kReach)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({p[0].y, p[1].y, p[2].y}) + kReach)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        TexelClaim& claim = claims[static_cast<size_t>(y) * width + x];
        if (claim.distance2 == 0) continue;
        const glm::dvec2 d = glm::dvec2(x + 0.5, y + 0.5) - p[0];
        const double b1 = (d.x * e2.y - e2.x * d.y) / det, b2 = (e1.x * d.y - d.x * e1.y) / det;
        glm::dvec3 b(1 - b1 - b2, b1, b2);
        double distance2 = 0;
        if (b.x < -1e-9 || b.y < -1e-9 || b.z < -1e-9) {
          b = glm::max(b, glm::dvec3(0.0));
          b /= b.x + b.y + b.z;
          const glm::dvec2 q = b.x * p[0] + b.y * p[1] + b.z * p[2] - glm::dvec2(x + 0.5, y + 0.5);
          distance2 = glm::dot(q, q);
          if (distance2 > kReach * kReach || distance2 >= claim.distance2) continue;
        }
        claim = {f, glm::vec3(b), static_cast<float>(distance2)};
      }
  }
  return claims;
}

unsigned char toByte(double x) {
  return static_cast<unsigned char>(std::lround(std::clamp(std::isfinite(x) ? x : 0.0, 0.0, 1.0) * 255));
}

GltfImage toImage(int width, int height, int channels, const std::vector<float>& values) {
  GltfImage image{width, height, channels, std::vector<unsigned char>(values.size())};
  for (size_t i = 0; i < values.size(); ++i) image.pixels[i] = toByte(values[i]);
  return image;
}

}  // namespace

void pushPullFill(int width, int height, int channels, std::vector<float>& values, const std::vector<float>& weight) {
  CHECK_EQ(values.size(), static_cast<size_t>(width) * height * channels);
  CHECK_EQ(weight.size(), static_cast<size_t>(width) * height);
  // Pull: weighted sums down to 1 x 1.
  struct Level {
    int w, h;
    std::vector<double> sum, weight;
  };
  std::vector<Level> levels;
  {
    Level base{width, height, std::vector<double>(values.size()), std::vector<double>(weight.begin(), weight.end())};
    for (size_t i = 0; i < weight.size(); ++i)
      for (int c = 0; c < channels; ++c) base.sum[i * channels + c] = double(values[i * channels + c]) * weight[i];
    levels.push_back(std::move(base));
  }
  while (levels.back().w > 1 || levels.back().h > 1) {
    const Level& fine = levels.back();
    Level coarse{std::max(1, (fine.w + 1) / 2), std::max(1, (fine.h + 1) / 2), {}, {}};
    coarse.sum.assign(static_cast<size_t>(coarse.w) * coarse.h * channels, 0.0);
    coarse.weight.assign(static_cast<size_t>(coarse.w) * coarse.h, 0.0);
    for (int y = 0; y < fine.h; ++y)
      for (int x = 0; x < fine.w; ++x) {
        const size_t i = static_cast<size_t>(y) * fine.w + x, j = static_cast<size_t>(y / 2) * coarse.w + x / 2;
        coarse.weight[j] += fine.weight[i];
        for (int c = 0; c < channels; ++c) coarse.sum[j * channels + c] += fine.sum[i * channels + c];
      }
    levels.push_back(std::move(coarse));
  }
  // Push: an empty texel takes its parent's mean (filled first, from the top).
  for (size_t k = levels.size() - 1; k-- > 0;) {
    Level& fine = levels[k];
    const Level& coarse = levels[k + 1];
    for (int y = 0; y < fine.h; ++y)
      for (int x = 0; x < fine.w; ++x) {
        const size_t i = static_cast<size_t>(y) * fine.w + x, j = static_cast<size_t>(y / 2) * coarse.w + x / 2;
        if (fine.weight[i] > 0 || !(coarse.weight[j] > 0)) continue;
        fine.weight[i] = 1;
        for (int c = 0; c < channels; ++c) fine.sum[i * channels + c] = coarse.sum[j * channels + c] / coarse.weight[j];
      }
  }
  const Level& base = levels[0];
  for (size_t i = 0; i < weight.size(); ++i)
    if (!(weight[i] > 0) && base.weight[i] > 0)
      for (int c = 0; c < channels; ++c) values[i * channels + c] = static_cast<float>(base.sum[i * channels + c]);
}

namespace {

// The textures' float channels per texel, before push-pull and 8-bit encoding.
struct TexelPlanes {
  explicit TexelPlanes(size_t n)
      : color(3 * n, 0.0f),
        normal(3 * n, 0.0f),
        direction(2 * n, 0.0f),
        rough(n, 0.0f),
        rough_across(n, 0.0f),
        strength(n, 0.0f),
        occlusion(n, 1.0f),
        metallic(n, 0.0f),
        weight(n, 0.0f) {}
  std::vector<float> color, normal, direction, rough, rough_across, strength, occlusion, metallic, weight;
};

// A unit direction in the engine's frame as a texture's (x, y): the engine builds
// T = t x + b y, so (x, y) solves that for d in the least-squares sense; x > 0 (or x = 0,
// y > 0) picks one of the axis's two directions.
glm::dvec2 axisInFrame(glm::dvec3 d, glm::dvec3 t, glm::dvec3 b) {
  const double tt = glm::dot(t, t), tb = glm::dot(t, b), bb = glm::dot(b, b), det = tt * bb - tb * tb;
  glm::dvec2 xy =
      std::abs(det) > 1e-12
          ? glm::dvec2(bb * glm::dot(d, t) - tb * glm::dot(d, b), tt * glm::dot(d, b) - tb * glm::dot(d, t)) / det
          : glm::dvec2(1, 0);
  xy = glm::length(xy) > 1e-12 ? glm::normalize(xy) : glm::dvec2(1, 0);
  return xy.x > 0 || (xy.x == 0 && xy.y > 0) ? xy : -xy;
}

// The frame an engine interpolates at a claimed texel centre: normal, tangent, and the
// bitangent from each vertex's cross(n, t) w (three.js's vBitangent; glTF 3.7.2.1), each
// normalized; and the coarse point the moments are shaded on.
struct EngineFrame {
  glm::dvec3 n, t, b;
  CoarsePoint coarse;
};
EngineFrame engineFrame(const Mesh& lod, const GltfMesh& gltf, const Material& material, const TexelClaim& claim) {
  glm::dvec3 nrm(0.0), tan(0.0), bit(0.0), base(0.0);
  for (int k = 0; k < 3; ++k) {
    const uint32_t v = gltf.indices[3 * claim.face + k];
    const glm::dvec3 nv = gltf.normals[v], tv = glm::dvec3(gltf.tangents[v]);
    const double b = claim.bary[k];
    nrm += b * nv;
    tan += b * tv;
    bit += b * glm::cross(nv, tv) * static_cast<double>(gltf.tangents[v].w);
    base += b * (lod.hasColors() ? glm::dvec3(lod.colors[gltf.source_vertex[v]]) : glm::dvec3(material.base_color));
  }
  nrm = glm::normalize(nrm), tan = glm::normalize(tan), bit = glm::normalize(bit);
  return {nrm, tan, bit, CoarsePoint{frameAbout(nrm, tan), base}};
}

// The anisotropic texel as the engine rebuilds it from the texture: the axis as (x, y) in
// the frame, and T = t x + b y, B = b x - t y (in the vertex frame, not orthogonal to the
// mapped normal).
GltfTexel engineAnisotropicTexel(const Footprint& footprint, const Material& material, const EngineFrame& f,
                                 const GltfTextureOptions& options, glm::dvec2& xy) {
  GltfTexel texel = gltfTexel(footprint, material, f.coarse, options.fit, GltfLobe::Anisotropic);
  xy = axisInFrame(texel.anisotropy_t, f.t, f.b);
  texel.anisotropy_t = f.t * xy.x + f.b * xy.y, texel.anisotropy_b = f.b * xy.x - f.t * xy.y;
  return texel;
}

// One texel's channels.
void bakeTexel(const Material& material, const GltfTextureOptions& options, const EngineFrame& f,
               const Footprint& footprint, size_t i, TexelPlanes& planes) {
  const GltfTexel texel = gltfTexel(footprint, material, f.coarse, options.fit);
  // The engine decodes n = normalize(T x + B y + N z): invert that matrix.
  const glm::dmat3 tbn(f.t, f.b, f.n);
  glm::dvec3 local =
      std::abs(glm::determinant(tbn)) > 1e-6 ? glm::inverse(tbn) * texel.normal : glm::transpose(tbn) * texel.normal;
  local = glm::length(local) > 0 ? glm::normalize(local) : glm::dvec3(0, 0, 1);
  for (int c = 0; c < 3; ++c) {
    planes.normal[3 * i + c] = static_cast<float>(0.5 * local[c] + 0.5);
    planes.color[3 * i + c] = static_cast<float>(texel.base_color[c]);
  }
  planes.rough[i] = static_cast<float>(texel.roughness);
  planes.occlusion[i] = static_cast<float>(texel.occlusion);
  planes.metallic[i] = static_cast<float>(texel.metallic.value_or(material.metallic));
  if (options.anisotropy != AnisotropyChoice::Off) {
    glm::dvec2 xy;
    const GltfTexel wide = engineAnisotropicTexel(footprint, material, f, options, xy);
    planes.direction[2 * i] = static_cast<float>(xy.x), planes.direction[2 * i + 1] = static_cast<float>(xy.y);
    planes.rough_across[i] = static_cast<float>(wide.roughness);
    planes.strength[i] = static_cast<float>(wide.anisotropy);
  }
}

// Auto's measure: V3's lobe against the isotropic texel and against the engine's
// anisotropic one (gltfLobeError), averaged over up to kLobeSample covered texels evenly
// spread through the texture.
constexpr size_t kLobeSample = 512;
void sampleLobeErrors(const Mesh& lod, const GltfMesh& gltf, const LodMaps& maps, const Material& material,
                      const GltfTextureOptions& options, size_t level, int width, const std::vector<TexelClaim>& claims,
                      const std::vector<float>& weight, GltfLodTextures& out) {
  std::vector<size_t> sample;
  for (size_t i = 0; i < weight.size(); ++i)
    if (weight[i] > 0) sample.push_back(i);
  if (sample.empty()) return;
  const size_t stride = std::max<size_t>(1, sample.size() / kLobeSample);
  for (size_t k = 0; k * stride < sample.size(); ++k) sample[k] = sample[k * stride];
  sample.resize((sample.size() + stride - 1) / stride);
  std::vector<glm::dvec2> errors(sample.size());
  tbb::parallel_for(size_t(0), sample.size(), [&](size_t k) {
    const size_t i = sample[k];
    TexelMoments moments(maps.azimuths);
    for (const MapKind kind : kMapKinds)
      if (maps.maps.has(kind))
        moments.readChannels(kind,
                             maps.of(kind)[level].texel(static_cast<int>(i % width), static_cast<int>(i / width)));
    const Footprint footprint = normalizeMoments(moments, maps.maps);
    const EngineFrame f = engineFrame(lod, gltf, material, claims[i]);
    const AnisotropicGgx lobe = widenedLobe(footprint, material, f.coarse).ggx;
    glm::dvec2 xy;
    errors[k] = {gltfLobeError(lobe, gltfTexel(footprint, material, f.coarse, options.fit)),
                 gltfLobeError(lobe, engineAnisotropicTexel(footprint, material, f, options, xy))};
  });
  glm::dvec2 sum(0.0);
  for (const glm::dvec2& e : errors) sum += e;
  out.lobe_measured = true;
  out.isotropic_error = sum.x / errors.size(), out.anisotropic_error = sum.y / errors.size();
}

// The strength- and coverage-weighted mean of axes given as unit (x, y): half the angle of
// the mean of (cos 2 theta, sin 2 theta); 0 where they cancel.
double meanAxisAngle(const std::vector<float>& direction, const std::vector<float>& strength,
                     const std::vector<float>& weight) {
  glm::dvec2 sum(0.0);
  for (size_t i = 0; i < weight.size(); ++i) {
    const double x = direction[2 * i], y = direction[2 * i + 1], w = double(weight[i]) * strength[i];
    sum += w * glm::dvec2(x * x - y * y, 2 * x * y);
  }
  return glm::length(sum) > 1e-12 ? 0.5 * std::atan2(sum.y, sum.x) : 0.0;
}

// Averaged unit vectors (n channels of `values`, stored as 0.5 d + 0.5 when `encoded`)
// back to unit length; a zero vector becomes `fallback`.
void renormalize(std::vector<float>& values, int n, bool encoded, glm::dvec3 fallback) {
  for (size_t i = 0; i < values.size(); i += static_cast<size_t>(n)) {
    glm::dvec3 d(0.0);
    for (int c = 0; c < n; ++c) d[c] = encoded ? 2.0 * values[i + c] - 1 : values[i + c];
    d = glm::length(d) > 1e-9 ? glm::normalize(d) : fallback;
    for (int c = 0; c < n; ++c) values[i + c] = static_cast<float>(encoded ? 0.5 * d[c] + 0.5 : d[c]);
  }
}

}  // namespace

GltfLodTextures bakeGltfTextures(const Mesh& lod, const GltfMesh& gltf, const LodMaps& maps, const Material& material,
                                 const GltfTextureOptions& options) {
  GltfLodTextures out;
  const bool normals = maps.maps.has(MapKind::NormalMoments), colors = maps.maps.has(MapKind::Color);
  if ((!normals && !colors) || gltf.uvs.empty()) return out;
  const std::vector<MapLevel>& pyramid = maps.of(normals ? MapKind::NormalMoments : MapKind::Color);
  const size_t level = static_cast<size_t>(std::clamp(options.level, 0, static_cast<int>(pyramid.size()) - 1));
  const int width = pyramid[level].width, height = pyramid[level].height;
  const size_t n = static_cast<size_t>(width) * height;
  const std::vector<TexelClaim> claims = claimTexelCentres(gltf, width, height);

  TexelPlanes planes(n);
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    TexelMoments moments(maps.azimuths);
    for (int y = rows.begin(); y < rows.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const size_t i = static_cast<size_t>(y) * width + x;
        if (claims[i].face == UINT32_MAX) continue;
        for (const MapKind kind : kMapKinds)
          if (maps.maps.has(kind)) moments.readChannels(kind, maps.of(kind)[level].texel(x, y));
        if (moments.coverage < kMinCoverage) continue;
        bakeTexel(material, options, engineFrame(lod, gltf, material, claims[i]), normalizeMoments(moments, maps.maps),
                  i, planes);
        planes.weight[i] = static_cast<float>(moments.coverage);
      }
  });
  const std::vector<float>& weight = planes.weight;
  if (colors) {
    pushPullFill(width, height, 3, planes.color, weight);
    for (float& c : planes.color) c = srgbEncode(c);
    out.base_color = toImage(width, height, 3, planes.color);
  }
  if (!normals) return out;
  pushPullFill(width, height, 3, planes.normal, weight);
  renormalize(planes.normal, 3, true, glm::dvec3(0, 0, 1));
  out.normal = toImage(width, height, 3, planes.normal);

  double strength_sum = 0, weight_sum = 0;
  for (size_t i = 0; i < n; ++i) strength_sum += double(weight[i]) * planes.strength[i], weight_sum += weight[i];
  out.mean_strength = weight_sum > 0 ? strength_sum / weight_sum : 0.0;
  if (options.anisotropy == AnisotropyChoice::Auto)
    sampleLobeErrors(lod, gltf, maps, material, options, level, width, claims, weight, out);
  const bool anisotropic = options.anisotropy == AnisotropyChoice::On ||
                           (options.anisotropy == AnisotropyChoice::Auto &&
                            out.anisotropic_error < kAutoAnisotropyRatio * out.isotropic_error);
  std::vector<float>& rough = anisotropic ? planes.rough_across : planes.rough;
  pushPullFill(width, height, 1, rough, weight);
  out.occlusion = maps.maps.has(MapKind::Horizon);
  if (out.occlusion) pushPullFill(width, height, 1, planes.occlusion, weight);
  out.metallic_texels = maps.maps.has(MapKind::Material);
  if (out.metallic_texels) pushPullFill(width, height, 1, planes.metallic, weight);
  std::vector<float> rgb(3 * n);
  for (size_t i = 0; i < n; ++i)
    rgb[3 * i] = out.occlusion ? planes.occlusion[i] : 1.0f, rgb[3 * i + 1] = rough[i],
            rgb[3 * i + 2] = out.metallic_texels ? planes.metallic[i] : 1.0f;
  out.orm = toImage(width, height, 3, rgb);
  if (anisotropic) {
    // The material's anisotropyRotation: the strength-weighted mean axis (by doubled
    // angles, which a direction and its opposite share), and each texel's axis relative to
    // it with x > 0, so that the cut between the two halves lies across the usual axis.
    out.anisotropy_rotation = options.anisotropy_rotation ? *options.anisotropy_rotation
                                                          : meanAxisAngle(planes.direction, planes.strength, weight);
    const double c = std::cos(out.anisotropy_rotation), sn = std::sin(out.anisotropy_rotation);
    for (size_t i = 0; i < n; ++i) {
      const double x = planes.direction[2 * i], y = planes.direction[2 * i + 1];
      glm::dvec2 d(c * x + sn * y, -sn * x + c * y);
      if (d.x < 0 || (d.x == 0 && d.y < 0)) d = -d;
      planes.direction[2 * i] = static_cast<float>(d.x), planes.direction[2 * i + 1] = static_cast<float>(d.y);
    }
    pushPullFill(width, height, 2, planes.direction, weight);
    pushPullFill(width, height, 1, planes.strength, weight);
    renormalize(planes.direction, 2, false, glm::dvec3(1, 0, 0));
    for (size_t i = 0; i < n; ++i) {
      rgb[3 * i] = 0.5f * std::max(planes.direction[2 * i], 0.0f) + 0.5f;
      rgb[3 * i + 1] = 0.5f * planes.direction[2 * i + 1] + 0.5f, rgb[3 * i + 2] = planes.strength[i];
    }
    out.anisotropy = toImage(width, height, 3, rgb);
  }
  return out;
}

std::vector<GltfLodTextures> bakeGltfTextureLevels(const Mesh& lod, const GltfMesh& gltf, const LodMaps& maps,
                                                   const Material& material, const GltfTextureOptions& options) {
  std::vector<GltfLodTextures> levels = {bakeGltfTextures(lod, gltf, maps, material, options)};
  const MapKind kind = maps.maps.has(MapKind::NormalMoments) ? MapKind::NormalMoments : MapKind::Color;
  if (levels[0].normal.empty() && levels[0].base_color.empty()) return levels;
  GltfTextureOptions next = options;
  next.anisotropy = levels[0].anisotropy.empty() ? AnisotropyChoice::Off : AnisotropyChoice::On;
  next.anisotropy_rotation = levels[0].anisotropy_rotation;
  for (next.level = options.level + 1; next.level < static_cast<int>(maps.of(kind).size()); ++next.level)
    levels.push_back(bakeGltfTextures(lod, gltf, maps, material, next));
  return levels;
}

}  // namespace aplod
