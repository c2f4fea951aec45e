#include "verify/lod_renderer.h"

#include <atomic>
#include <cmath>
#include <limits>
#include <optional>

#include <glm/geometric.hpp>

#include "gltf/gltf_export.h"
#include "prefilter/brdf.h"
#include "prefilter/frame.h"
#include "prefilter/gltf_material.h"
#include "util/random.h"
#include "verify/render_common.h"

namespace aplod {

namespace {

// A ray's hit on the coarse mesh: barycentric weights, corners, the point, and the unit
// geometric normal ng and interpolated normal g, both turned towards the viewer when the
// hit is on the face's back.
struct LodHit {
  uint32_t face = 0;
  double w0 = 1, w1 = 0, w2 = 0;
  glm::dvec3 a{0.0}, b{0.0}, c{0.0}, p{0.0}, ng{0.0}, g{0.0};
  bool back = false;
};

LodHit describeHit(const Mesh& mesh, const RayHit& hit, glm::dvec3 dir,
                   const std::vector<glm::vec4>& map_tangents = {}) {
  LodHit h;
  h.face = hit.face;
  const glm::uvec3 tri = mesh.triangles[hit.face];
  h.w1 = hit.uv.x, h.w2 = hit.uv.y, h.w0 = 1 - h.w1 - h.w2;
  h.a = glm::dvec3(mesh.positions[tri.x]), h.b = glm::dvec3(mesh.positions[tri.y]),
  h.c = glm::dvec3(mesh.positions[tri.z]);
  glm::dvec3 ng = glm::cross(h.b - h.a, h.c - h.a);
  const double ng_len = glm::length(ng);
  ng = ng_len > 0 ? ng / ng_len : -dir;
  glm::dvec3 g = mesh.hasNormals() ? h.w0 * glm::dvec3(mesh.normals[tri.x]) + h.w1 * glm::dvec3(mesh.normals[tri.y]) +
                                         h.w2 * glm::dvec3(mesh.normals[tri.z])
                                   : ng;
  const double g_len = glm::length(g);
  g = g_len > 1e-12 ? g / g_len : ng;
  g = normalMapped(mesh, map_tangents, hit.face, hit.uv, g);  // the full mesh's input normal map
  h.back = glm::dot(ng, -dir) < 0;
  if (h.back) ng = -ng, g = -g;
  h.ng = ng, h.g = g;
  h.p = h.w0 * h.a + h.w1 * h.b + h.w2 * h.c;
  return h;
}

// The coarse surface's own colour at the hit: vertex colours, else the texture (the full
// mesh as lods[0]), else the material's.
glm::dvec3 coarseColor(const Mesh& mesh, const LodHit& h) {
  const glm::uvec3 tri = mesh.triangles[h.face];
  if (mesh.hasColors())
    return h.w0 * glm::dvec3(mesh.colors[tri.x]) + h.w1 * glm::dvec3(mesh.colors[tri.y]) +
           h.w2 * glm::dvec3(mesh.colors[tri.z]);
  if (const Texture* texture = mesh.faceTexture(h.face); texture && mesh.hasUvs())
    return glm::dvec3(texture->sample(glm::vec2(h.w0 * glm::dvec2(mesh.corner_uvs[3 * h.face]) +
                                                h.w1 * glm::dvec2(mesh.corner_uvs[3 * h.face + 1]) +
                                                h.w2 * glm::dvec2(mesh.corner_uvs[3 * h.face + 2]))));
  return glm::dvec3(mesh.faceMaterial(h.face).base_color);
}

// The UV at the hit and the pixel's footprint there: the next pixels' rays (ray
// differentials) meet the triangle's plane at p + dp, whose UVs give the derivatives, and
// whose interpolated normals the coarse normal's change across the pixel (zero where they
// cannot be taken).
struct PixelFootprint {
  glm::dvec2 uv{0.0}, duv_dx{0.0}, duv_dy{0.0};
  glm::dvec3 dg_dx{0.0}, dg_dy{0.0};
};

PixelFootprint pixelFootprint(const Camera& camera, const Mesh& mesh, const LodHit& h, int x, int y,
                              bool normal_change = false) {
  const double plane = glm::dot(h.a - camera.eye, h.ng);  // the eye's distance to the face's plane
  auto onPlane = [&](glm::dvec3 ray) { return camera.eye + ray * (plane / glm::dot(ray, h.ng)); };
  const glm::dvec3 e1 = h.b - h.a, e2 = h.c - h.a;
  const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2), det = d11 * d22 - d12 * d12;
  const glm::uvec3 tri = mesh.triangles[h.face];
  const glm::dvec2 uv0(mesh.corner_uvs[3 * h.face]), uv1(mesh.corner_uvs[3 * h.face + 1]),
      uv2(mesh.corner_uvs[3 * h.face + 2]);
  const double inv_det = 1 / det;
  auto barycentric = [&](glm::dvec3 q) {
    const glm::dvec3 r = q - h.a;
    const double r1 = glm::dot(r, e1), r2 = glm::dot(r, e2);
    const double s = (d22 * r1 - d12 * r2) * inv_det, t = (d11 * r2 - d12 * r1) * inv_det;
    return glm::dvec3(1 - s - t, s, t);
  };
  auto uvAt = [&](glm::dvec3 w) { return w.x * uv0 + w.y * uv1 + w.z * uv2; };
  auto normalAt = [&](glm::dvec3 w) {
    const glm::dvec3 n = w.x * glm::dvec3(mesh.normals[tri.x]) + w.y * glm::dvec3(mesh.normals[tri.y]) +
                         w.z * glm::dvec3(mesh.normals[tri.z]);
    return glm::normalize(h.back ? -n : n);
  };
  PixelFootprint f;
  f.uv = h.w0 * uv0 + h.w1 * uv1 + h.w2 * uv2;
  if (!(std::abs(det) > 0)) return f;
  const glm::dvec3 wx = barycentric(onPlane(camera.rawDirection(x + 1.5, y + 0.5))),
                   wy = barycentric(onPlane(camera.rawDirection(x + 0.5, y + 1.5)));
  f.duv_dx = uvAt(wx) - f.uv, f.duv_dy = uvAt(wy) - f.uv;
  if (!std::isfinite(f.duv_dx.x + f.duv_dx.y + f.duv_dy.x + f.duv_dy.y)) f.duv_dx = f.duv_dy = glm::dvec2(0.0);
  if (normal_change && mesh.hasNormals()) {
    // The normal at the next pixel's point, or where the way there leaves the triangle: an
    // LOD's triangles can be smaller than a pixel, and the vertex normals extrapolated
    // beyond them say nothing of the surface there (on v-grooves they turned a flat LOD's
    // constant normal into a change of 60 degrees a pixel).
    auto inside = [&](glm::dvec3 w) {
      if (w.x >= 0 && w.y >= 0 && w.z >= 0) return w;
      const glm::dvec3 c(h.w0, h.w1, h.w2);
      double t = 1;
      for (int i = 0; i < 3; ++i)
        if (w[i] < 0) t = std::min(t, c[i] / (c[i] - w[i]));
      return c + t * (w - c);
    };
    f.dg_dx = normalAt(inside(wx)) - h.g, f.dg_dy = normalAt(inside(wy)) - h.g;
    if (!std::isfinite(glm::dot(f.dg_dx, f.dg_dx) + glm::dot(f.dg_dy, f.dg_dy))) f.dg_dx = f.dg_dy = glm::dvec3(0.0);
  }
  return f;
}

// A seed per pixel of the camera's frame (not of its window), for the jittered samples.
uint64_t pixelKey(const Camera& camera, int x, int y) {
  return splitmix(splitmix((static_cast<uint64_t>(y + camera.y0) << 32) ^ static_cast<uint32_t>(x + camera.x0)));
}

// How render() and renderFloor() cast a pixel's shadow (CastShadowOptions): the shadow
// rays per pixel, whether the centre's face must turn towards the light, and the distance
// within which the LOD casts no shadow (the horizon maps' or the full mesh's near field).
struct ShadowRule {
  int samples = 1;
  bool facet_test = true;
  double skip = 0;
};

// Whether the light reaches the LOD's point `h` past the LOD.
bool seesLight(const RayScene& scene, const LodHit& h, glm::dvec3 light, double object_radius, const ShadowRule& o) {
  const double offset = rayOffset(h.p, object_radius);
  return !scene.occluded(glm::vec3(h.p + offset * h.ng), glm::vec3(light), static_cast<float>(o.skip),
                         std::numeric_limits<float>::infinity());
}

// The fraction of pixel (x, y)'s footprint on the LOD that sees the light, `centre` its
// centre ray's hit (LodScene::ShadowOptions).
double castShadow(const Mesh& mesh, const RayScene& scene, const Camera& camera, glm::dvec3 light, double object_radius,
                  const ShadowRule& o, int x, int y, const LodHit& centre) {
  if (o.facet_test && glm::dot(centre.ng, light) <= 0) return 0;  // the face turns away from the light
  if (o.samples <= 0) return 1;                                   // no shadow rays
  if (o.samples == 1) return seesLight(scene, centre, light, object_radius, o) ? 1.0 : 0.0;
  const glm::vec3 eye(camera.eye);
  const uint64_t key = pixelKey(camera, x, y);
  int lit = 0, hits = 0;
  auto strata = [&](int n, uint64_t salt) {
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx) {
        const uint64_t r = splitmix(key + salt + static_cast<uint64_t>(sy * n + sx));
        const glm::dvec3 dir = glm::normalize(
            camera.rawDirection(x + (sx + unitInterval(r)) / n, y + (sy + unitInterval(splitmix(r))) / n));
        const std::optional<RayHit> hit =
            scene.intersect(eye, glm::vec3(dir), 0.0f, std::numeric_limits<float>::infinity());
        if (!hit) continue;  // this part of the pixel is not the LOD's
        ++hits;
        lit += seesLight(scene, describeHit(mesh, *hit, dir), light, object_radius, o) ? 1 : 0;
      }
  };
  strata(2, 0x5eed);
  if (hits == 4 && (lit == 0 || lit == 4)) return lit / 4.0;
  strata(o.samples, 0xfee1);
  if (hits == 0) return seesLight(scene, centre, light, object_radius, o) ? 1.0 : 0.0;
  return static_cast<double>(lit) / hits;
}

// fn(x, y, i, hit, h, dir, shadow) for every pixel whose primary ray hits the LOD and some
// of whose footprint sees the light, `shadow` that part (the coverage is set for every hit;
// the rest stay dark): what render() and renderFloor() share.
template <class Fn>
void forEachLitPixel(const Mesh& mesh, const RayScene& scene, const std::vector<glm::vec4>& map_tangents,
                     const Camera& camera, glm::dvec3 light, const ShadowRule& shadows, Image& image, Fn&& fn) {
  const double radius = computeBounds(mesh.positions).diagonal() / 2;
  const glm::vec3 eye(camera.eye);
  forEachPixel(camera, [&](int x, int y) {
    const glm::dvec3 dir = glm::normalize(camera.rawDirection(x + 0.5, y + 0.5));
    const std::optional<RayHit> hit =
        scene.intersect(eye, glm::vec3(dir), 0.0f, std::numeric_limits<float>::infinity());
    if (!hit) return;
    const size_t i = static_cast<size_t>(y) * camera.width + x;
    image.coverage[i] = 1.0f;
    const LodHit h = describeHit(mesh, *hit, dir, map_tangents);
    const double shadow = castShadow(mesh, scene, camera, light, radius, shadows, x, y, h);
    if (shadow > 0) fn(x, y, i, *hit, h, dir, shadow);
  });
}

}  // namespace

Result<std::unique_ptr<LodScene>> LodScene::load(std::shared_ptr<EmbreeDevice> device, const Asset& asset, int index,
                                                 const GltfTextureChoice* gltf) {
  if (index < 0 || static_cast<size_t>(index) >= asset.meshes.size())
    return Error{asset.folder + ": no LOD " + std::to_string(index)};
  const Mesh& mesh = asset.meshes[static_cast<size_t>(index)];
  auto scene = RayScene::build(std::move(device), mesh);
  if (!scene) return Error{asset.folder + ": LOD " + std::to_string(index) + ": " + scene.error().message};
  auto sampler = MapSampler::load(asset, index);
  if (!sampler) return sampler.error();
  std::unique_ptr<LodScene> s(new LodScene(mesh, std::move(scene).value(), std::move(sampler).value()));
  s->index_ = index;
  if (mesh.hasNormalMaps()) s->map_tangents_ = cornerTangents(mesh);
  if (gltf && index > 0 && mesh.hasUvs()) {
    auto maps = readLodMaps(asset, index);
    if (!maps) return maps.error();
    s->gltf_ = GltfSampler(mesh, maps.value(), asset.manifest.material, lodTextureOptions(asset.manifest, index, *gltf),
                           gltf->ktx2);
  }
  // The atlas's tangent per face (dP/du), the frame the horizon azimuths are measured in.
  s->horizon_radius_ =
      lodBakeReach(asset.manifest, static_cast<size_t>(index), computeBounds(mesh.positions).diagonal()).horizon_radius;
  s->tangents_.resize(mesh.triangleCount());
  for (size_t f = 0; f < mesh.triangleCount(); ++f) s->tangents_[f] = faceUvTangent(mesh, f);
  return s;
}

Image LodScene::render(const Camera& camera, glm::dvec3 light, Variant variant, const ShadingOptions& options,
                       MapFilter map_filter, ShadingStats* stats, const ShadowOptions& shadows) const {
  Image image(camera.width, camera.height);
  const Mesh& mesh = *mesh_;
  const MapSet used = mapsUsedBy(variant);
  MapSet present = MapSet::none();
  for (MapKind k : kMapKinds) present.set(k, sampler_.maps().has(k) && used.has(k));
  const bool any_map = present.has(MapKind::NormalMoments) || present.has(MapKind::Color) ||
                       present.has(MapKind::ColorNormal) || present.has(MapKind::Horizon);
  // The coarse normal's change across each pixel, for the diffuse weightings that use it.
  const bool wants_spread = options.diffuse == ShadingOptions::Diffuse::ReliefWeighted ||
                            options.diffuse == ShadingOptions::Diffuse::CurvatureCorrected;
  std::atomic<size_t> clamped{0};
  ShadowRule rule{shadows.samples, true, 0.0};
  if (shadows.horizon_near && variant >= Variant::MomentsHorizon && variant != Variant::Gltf &&
      present.has(MapKind::Horizon) && horizon_radius_ > 0)
    rule.facet_test = false, rule.skip = horizon_radius_;
  forEachLitPixel(
      mesh, scene_, map_tangents_, camera, light, rule, image,
      [&](int x, int y, size_t i, const RayHit& hit, const LodHit& h, glm::dvec3 dir, double shadow) {
        CoarsePoint coarse;
        coarse.frame = frameAbout(h.g, tangents_[hit.face]);
        coarse.color = coarseColor(mesh, h);
        if (variant == Variant::Gltf) {
          GltfTexel texel;
          if (!h.back && mesh.hasUvs() && gltf_.textured()) {
            const PixelFootprint f = pixelFootprint(camera, mesh, h, x, y);
            texel =
                gltf_.texel(map_filter, hit.face, {h.w0, h.w1, h.w2}, f.uv, f.duv_dx, f.duv_dy, coarse, mesh.material);
          } else {
            texel = gltfTexel(Footprint{}, mesh.material, coarse);  // untextured, as on back faces
          }
          image.rgb[i] = glm::vec3(shadow * shadeGltf(texel, mesh.material, light, -dir));
          return;
        }
        Footprint footprint;
        thread_local TexelMoments moments;
        if (!h.back && mesh.hasUvs() && any_map) {
          const PixelFootprint f = pixelFootprint(camera, mesh, h, x, y, wants_spread);
          sampler_.filter(map_filter, f.uv, f.duv_dx, f.duv_dy, moments);
          footprint = normalizeMoments(moments, present);
          if (wants_spread) coarse.normal_spread = coarseNormalSpread(f.dg_dx, f.dg_dy);
        }
        ShadingStats pixel_stats;
        const Material material = materialAt(mesh, h.face, glm::vec2(float(h.w1), float(h.w2)), mesh.material);
        image.rgb[i] =
            glm::vec3(shadow * shadeVariant(variant, footprint, material, coarse, light, -dir, options, &pixel_stats));
        if (pixel_stats.clamped_covariances > 0) ++clamped;
      });
  if (stats) stats->clamped_covariances += clamped;
  return image;
}

Image LodScene::renderFloor(const Camera& camera, glm::dvec3 light, const FineSurface& fine,
                            const FloorOptions& o) const {
  Image image(camera.width, camera.height);
  const Mesh& mesh = *mesh_;
  const Material& material = mesh.material;
  const int s = std::max(1, o.samples);
  const double object_radius = computeBounds(fine.mesh().positions).diagonal() / 2;
  const float reach = static_cast<float>(o.radius);
  // The full mesh's own shadows within the horizon radius, the LOD's beyond it.
  const ShadowRule rule{o.shadows.samples, !o.shadows.horizon_near, o.shadows.horizon_near ? o.radius : 0.0};
  forEachLitPixel(
      mesh, scene_, {}, camera, light, rule, image,
      [&](int x, int y, size_t i, const RayHit&, const LodHit& h, glm::dvec3 dir, double shadow) {
        const glm::dvec3 v = -dir;
        glm::dvec3 weighted(0.0);
        double weight = 0;
        int found = 0;
        const uint64_t pixel_key = pixelKey(camera, x, y);
        for (int sy = 0; sy < s; ++sy)
          for (int sx = 0; sx < s; ++sx) {
            // A jittered stratum's ray on the plane of the hit's face (the pixel's footprint
            // there); a single stratum is the pixel's centre unless jitter_single.
            const uint64_t r = splitmix(pixel_key + static_cast<uint64_t>(sy * s + sx));
            const bool jitter = s > 1 || o.jitter_single;
            const double jx = jitter ? unitInterval(r) : 0.5, jy = jitter ? unitInterval(splitmix(r)) : 0.5;
            const glm::dvec3 ray = camera.rawDirection(x + (sx + jx) / s, y + (sy + jy) / s);
            const double along = glm::dot(ray, h.ng);
            const glm::dvec3 q =
                std::abs(along) > 1e-12 ? camera.eye + ray * (glm::dot(h.a - camera.eye, h.ng) / along) : h.p;
            const std::optional<RayHit> f = fine.projectFrom(q, h.g, o.cage);
            if (!f) continue;
            ++found;
            glm::dvec3 n = fine.shadingNormal(f->face, f->uv), side = fine.faceNormal(f->face);
            if (glm::dot(side, h.g) < 0) n = -n, side = -side;  // facing the coarse side, as the bake
            const glm::dvec3 p = fine.point(f->face, f->uv);
            const glm::vec3 origin(p + rayOffset(p, object_radius) * side);
            if (fine.scene().occluded(origin, glm::vec3(v), 0.0f, reach)) continue;  // masked
            glm::dvec3 radiance =
                shadeBaseMaterial(n, light, v, fine.albedo(f->face, f->uv), fine.material(f->face, f->uv, material));
            if (glm::dot(radiance, radiance) > 0 && fine.scene().occluded(origin, glm::vec3(light), 0.0f, reach))
              radiance = glm::dvec3(0.0);  // shadowed by the fine surface nearby
            const double jacobian = std::max(glm::dot(n, v), 0.0) / std::max(glm::dot(n, h.g), 1e-3);
            weighted += jacobian * radiance, weight += jacobian;
          }
        // No point on the full mesh: the coarse surface; every point masked or turned away: dark.
        const glm::dvec3 rgb = found == 0
                                   ? shadeBaseMaterial(h.g, light, v, coarseColor(mesh, h), mesh.faceMaterial(h.face))
                               : weight > 0 ? weighted / weight
                                            : glm::dvec3(0.0);
        image.rgb[i] = glm::vec3(shadow * rgb);
      });
  return image;
}

}  // namespace aplod
