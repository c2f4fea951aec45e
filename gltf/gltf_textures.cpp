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

GltfLodTextures bakeGltfTextures(const Mesh& lod, const GltfMesh& gltf, const LodMaps& maps, const Material& material,
                                 IsotropicFit fit, int level) {
  GltfLodTextures out;
  const bool normals = maps.maps.has(MapKind::NormalMoments), colors = maps.maps.has(MapKind::Color);
  if ((!normals && !colors) || gltf.uvs.empty()) return out;
  const std::vector<MapLevel>& pyramid = maps.of(normals ? MapKind::NormalMoments : MapKind::Color);
  level = std::clamp(level, 0, static_cast<int>(pyramid.size()) - 1);
  const MapLevel& first = pyramid[static_cast<size_t>(level)];
  const int width = first.width, height = first.height;
  const size_t n = static_cast<size_t>(width) * height;
  const std::vector<TexelClaim> claims = claimTexelCentres(gltf, width, height);

  std::vector<float> color(3 * n, 0.0f), normal(3 * n, 0.0f), rough(n, 0.0f), occlusion(n, 1.0f), weight(n, 0.0f);
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    TexelMoments moments(maps.azimuths);
    for (int y = rows.begin(); y < rows.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const size_t i = static_cast<size_t>(y) * width + x;
        const TexelClaim& claim = claims[i];
        if (claim.face == UINT32_MAX) continue;
        for (const MapKind kind : kMapKinds)
          if (maps.maps.has(kind)) moments.readChannels(kind, maps.of(kind)[static_cast<size_t>(level)].texel(x, y));
        if (moments.coverage < kMinCoverage) continue;
        const Footprint footprint = normalizeMoments(moments, maps.maps);
        // The frame an engine interpolates: normal and tangent, and the bitangent from each
        // vertex's cross(n, t) w (three.js's vBitangent; glTF 3.7.2.1).
        glm::dvec3 nrm(0.0), tan(0.0), bit(0.0), base(0.0);
        for (int k = 0; k < 3; ++k) {
          const uint32_t v = gltf.indices[3 * claim.face + k];
          const glm::dvec3 nv = gltf.normals[v], tv = glm::dvec3(gltf.tangents[v]);
          const double b = claim.bary[k];
          nrm += b * nv;
          tan += b * tv;
          bit += b * glm::cross(nv, tv) * static_cast<double>(gltf.tangents[v].w);
          base +=
              b * (lod.hasColors() ? glm::dvec3(lod.colors[gltf.source_vertex[v]]) : glm::dvec3(material.base_color));
        }
        nrm = glm::normalize(nrm), tan = glm::normalize(tan), bit = glm::normalize(bit);
        const CoarsePoint coarse{frameAbout(nrm, tan), base};
        const GltfTexel texel = gltfTexel(footprint, material, coarse, fit);
        // The engine decodes n = normalize(T x + B y + N z): invert that matrix.
        const glm::dmat3 tbn(tan, bit, nrm);
        glm::dvec3 local = std::abs(glm::determinant(tbn)) > 1e-6 ? glm::inverse(tbn) * texel.normal
                                                                  : glm::transpose(tbn) * texel.normal;
        local = glm::length(local) > 0 ? glm::normalize(local) : glm::dvec3(0, 0, 1);
        for (int c = 0; c < 3; ++c) {
          normal[3 * i + c] = static_cast<float>(0.5 * local[c] + 0.5);
          color[3 * i + c] = static_cast<float>(texel.base_color[c]);
        }
        rough[i] = static_cast<float>(texel.roughness);
        occlusion[i] = static_cast<float>(texel.occlusion);
        weight[i] = static_cast<float>(moments.coverage);
      }
  });
  if (colors) {
    pushPullFill(width, height, 3, color, weight);
    for (float& c : color) c = srgbEncode(c);
    out.base_color = toImage(width, height, 3, color);
  }
  if (normals) {
    pushPullFill(width, height, 3, normal, weight);
    for (size_t i = 0; i < n; ++i) {  // averaged unit vectors: back to unit length
      glm::dvec3 t(2.0 * normal[3 * i] - 1, 2.0 * normal[3 * i + 1] - 1, 2.0 * normal[3 * i + 2] - 1);
      t = glm::length(t) > 1e-9 ? glm::normalize(t) : glm::dvec3(0, 0, 1);
      for (int c = 0; c < 3; ++c) normal[3 * i + c] = static_cast<float>(0.5 * t[c] + 0.5);
    }
    out.normal = toImage(width, height, 3, normal);
    pushPullFill(width, height, 1, rough, weight);
    out.occlusion = maps.maps.has(MapKind::Horizon);
    if (out.occlusion) pushPullFill(width, height, 1, occlusion, weight);
    std::vector<float> orm(3 * n);
    for (size_t i = 0; i < n; ++i)
      orm[3 * i] = out.occlusion ? occlusion[i] : 1.0f, orm[3 * i + 1] = rough[i], orm[3 * i + 2] = 1.0f;
    out.orm = toImage(width, height, 3, orm);
  }
  return out;
}

}  // namespace aplod
