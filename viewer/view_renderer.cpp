#include "viewer/view_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

#include <GL/glew.h>
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include "asset/map_file.h"
#include "viewer/gl_context.h"
#include "viewer/viewer_shaders.h"

namespace aplod {

namespace {

constexpr int kFloatsPerCorner = 21;  // position, normal, colour, uv, tangent, face normal, map tangent
// How far the LOD under a pixel may rise towards the light, per footprint width, before it
// shadows itself in the shadow map (lod.frag, castShadow): measured on the viewer tests'
// two-tone bumps lit along the view, where 1 still left acne on LOD 1 (95th percentile
// 3.6% against none at 2) and 3 loses more of the terrain's shadows (mean difference from
// the CPU's shadow rays 3.9% against 3.2% at 2).
constexpr float kShadowSlope = 2.0f;
constexpr float kShadowMargin = 1.01f;  // the shadow map's half-width over the LOD's bounding radius

// The bound texture's minification filter (magnification: linear) and its clamp to `border`.
void setFilterAndBorder(GLint min_filter, const float border[4]) {
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min_filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
}

// Uploads `levels` (channels c0 .. c0 + 3 of each texel) as one RGBA32F texture with every
// MIP level, trilinear, anisotropic up to `anisotropy`, black outside.
unsigned uploadTexture(const std::vector<MapLevel>& levels, int c0, float anisotropy) {
  unsigned texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  std::vector<float> rgba;
  for (size_t l = 0; l < levels.size(); ++l) {
    const MapLevel& m = levels[l];
    rgba.assign(static_cast<size_t>(m.width) * m.height * 4, 0.0f);
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        const float* t = m.texel(x, y);
        for (int c = 0; c < 4 && c0 + c < m.channels; ++c)
          rgba[(static_cast<size_t>(y) * m.width + x) * 4 + c] = t[c0 + c];
      }
    glTexImage2D(GL_TEXTURE_2D, static_cast<int>(l), GL_RGBA32F, m.width, m.height, 0, GL_RGBA, GL_FLOAT, rgba.data());
  }
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, static_cast<int>(levels.size()) - 1);
  const float black[4] = {0, 0, 0, 0};
  setFilterAndBorder(GL_LINEAR_MIPMAP_LINEAR, black);
  if (anisotropy > 1 && GLEW_EXT_texture_filter_anisotropic)
    glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY_EXT, anisotropy);
  return texture;
}

std::string shaderSource(const char* body) { return std::string("#version 330 core\n") + kVariantsGlsl + "\n" + body; }

// Three corners per triangle (UVs live on the corners): position, normal, colour, UV, the
// face's tangent (dP/du, as LodScene and the bake use it), its unnormalized normal, and
// the corner's tangent frame of an input normal map (cornerTangents, as the bake's fine
// surface uses it; zero without one). Faces in `order`; an untextured face's colour
// attribute is its material's base colour.
std::vector<float> cornerAttributes(const Mesh& mesh, const std::vector<uint32_t>& order) {
  std::vector<float> corners(mesh.triangleCount() * 3 * kFloatsPerCorner, 0.0f);
  const std::vector<glm::vec4> map_tangents = mesh.hasNormalMaps() ? cornerTangents(mesh) : std::vector<glm::vec4>{};
  for (size_t slot = 0; slot < order.size(); ++slot) {
    const size_t f = order[slot];
    const glm::uvec3 tri = mesh.triangles[f];
    const glm::dvec3 p0(mesh.positions[tri.x]), dp1 = glm::dvec3(mesh.positions[tri.y]) - p0,
                                                dp2 = glm::dvec3(mesh.positions[tri.z]) - p0;
    const glm::dvec3 face = glm::cross(dp1, dp2);
    const glm::dvec3 tangent = faceUvTangent(mesh, f);  // as LodScene and the bake use it
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = tri[k];
      float* c = &corners[(3 * slot + k) * kFloatsPerCorner];
      const glm::vec3 n = mesh.hasNormals() ? mesh.normals[v] : glm::vec3(0.0f);
      const glm::vec3 col = mesh.hasColors() ? mesh.colors[v] : mesh.faceMaterial(f).base_color;
      const glm::vec2 uv = mesh.hasUvs() ? mesh.corner_uvs[3 * f + k] : glm::vec2(0.0f);
      const glm::vec4 mt = map_tangents.empty() ? glm::vec4(0.0f) : map_tangents[3 * f + k];
      const float values[kFloatsPerCorner] = {mesh.positions[v].x,
                                              mesh.positions[v].y,
                                              mesh.positions[v].z,
                                              n.x,
                                              n.y,
                                              n.z,
                                              col.r,
                                              col.g,
                                              col.b,
                                              uv.x,
                                              uv.y,
                                              float(tangent.x),
                                              float(tangent.y),
                                              float(tangent.z),
                                              float(face.x),
                                              float(face.y),
                                              float(face.z),
                                              mt.x,
                                              mt.y,
                                              mt.z,
                                              mt.w};
      std::copy(values, values + kFloatsPerCorner, c);
    }
  }
  return corners;
}

// The corners as the vertex array's buffer: attribute a at offsets[a] floats.
void uploadCorners(const std::vector<float>& corners, unsigned& vao, unsigned& vbo) {
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(corners.size() * sizeof(float)), corners.data(),
               GL_STATIC_DRAW);
  const int offsets[7] = {0, 3, 6, 9, 11, 14, 17}, sizes[7] = {3, 3, 3, 2, 3, 3, 4};
  for (int a = 0; a < 7; ++a) {
    glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, kFloatsPerCorner * sizeof(float),
                          reinterpret_cast<const void*>(static_cast<uintptr_t>(offsets[a] * sizeof(float))));
    glEnableVertexAttribArray(a);
  }
  glBindVertexArray(0);
}

}  // namespace

Result<std::unique_ptr<GpuLod>> GpuLod::upload(const Asset& asset, int index, float max_anisotropy) {
  if (index < 0 || static_cast<size_t>(index) >= asset.meshes.size())
    return Error{asset.folder + ": no LOD " + std::to_string(index)};
  const Mesh& mesh = asset.meshes[static_cast<size_t>(index)];
  std::unique_ptr<GpuLod> lod(new GpuLod());
  lod->index_ = index;
  lod->triangles_ = mesh.triangleCount();
  if (asset.manifest.bake) lod->azimuths_ = std::max(1, asset.manifest.bake->horizon_azimuths);
  if (lod->azimuths_ > 8) return Error{asset.folder + ": the viewer shades at most 8 horizon azimuths"};

  // Faces grouped by material (stable), one part each.
  std::vector<uint32_t> order(mesh.triangleCount());
  for (uint32_t f = 0; f < order.size(); ++f) order[f] = f;
  if (mesh.hasFaceMaterials())
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return mesh.face_materials[a] < mesh.face_materials[b]; });
  uploadCorners(cornerAttributes(mesh, order), lod->vao_, lod->vbo_);
  const Bounds bounds = computeBounds(mesh.positions);
  lod->centre_ = bounds.center();
  lod->radius_ = std::max(bounds.diagonal() / 2, 1e-30f);
  lod->horizon_radius_ =
      static_cast<float>(lodBakeReach(asset.manifest, static_cast<size_t>(index), bounds.diagonal()).horizon_radius);
  static std::atomic<uint64_t> serials{0};
  lod->serial_ = ++serials;

  auto maps = readLodMaps(asset, index);
  if (!maps) return maps.error();
  for (const MapKind kind : kMapKinds) {
    const std::vector<MapLevel>& levels = maps.value().of(kind);
    if (levels.empty()) continue;
    for (int c0 = 0; c0 < levels[0].channels; c0 += 4)
      lod->textures_[static_cast<size_t>(kind)].push_back(uploadTexture(levels, c0, max_anisotropy));
    lod->maps_.set(kind, true);
  }
  std::map<const Texture*, unsigned> uploaded;
  // A texture's texels as an RGB32F texture with its MIP levels (linear: a base colour
  // is decoded already, a normal map holds vectors).
  auto upload = [&](const Texture* texture) -> unsigned {
    unsigned& id = uploaded[texture];
    if (id) return id;
    MapLevel level;
    level.width = texture->width, level.height = texture->height, level.channels = 3;
    for (const glm::vec3& t : texture->texels) level.texels.insert(level.texels.end(), {t.r, t.g, t.b});
    // Texture rows are top first like map rows, so both sample at (u, 1 - v).
    id = uploadTexture(mipChain(std::move(level)), 0, max_anisotropy);
    lod->base_textures_.push_back(id);
    return id;
  };
  auto baseTexture = [&](const Texture* texture) -> unsigned {
    return !texture || !mesh.hasUvs() || mesh.hasColors() ? 0 : upload(texture);
  };
  auto normalTexture = [&](const NormalMap& map) -> unsigned {
    return !map || !mesh.hasUvs() ? 0 : upload(map.texture.get());
  };
  auto dataTexture = [&](const std::shared_ptr<const Texture>& t) -> unsigned {
    return !t || !mesh.hasUvs() ? 0 : upload(t.get());
  };
  auto part = [&](size_t first, size_t triangles, const Texture* base, const NormalMap& normal,
                  const MaterialMaps& textures, std::optional<Material> material) {
    GpuLod::Part p;
    p.first = first, p.triangles = triangles;
    p.base_texture = baseTexture(base), p.normal_texture = normalTexture(normal), p.normal_scale = normal.scale;
    p.roughness_texture = dataTexture(textures.roughness), p.metallic_texture = dataTexture(textures.metallic);
    p.roughness_channel = textures.roughness_channel, p.metallic_channel = textures.metallic_channel;
    p.material = material;
    return p;
  };
  if (!mesh.hasFaceMaterials()) {
    lod->parts_.push_back(
        part(0, mesh.triangleCount(), mesh.texture.get(), mesh.normal_map, mesh.material_maps, std::nullopt));
  } else {
    for (size_t slot = 0; slot < order.size(); ++slot) {
      const SurfaceMaterial& m = mesh.materials[mesh.face_materials[order[slot]]];
      if (slot == 0 || mesh.face_materials[order[slot]] != mesh.face_materials[order[slot - 1]])
        lod->parts_.push_back(part(slot, 0, m.texture.get(), m.normal_map, m.maps, m.material));
      ++lod->parts_.back().triangles;
    }
  }
  if (glGetError() != GL_NO_ERROR)
    return Error{asset.folder + ": LOD " + std::to_string(index) + ": OpenGL refused the upload"};
  return lod;
}

GpuLod::~GpuLod() {
  for (const std::vector<unsigned>& t : textures_)
    if (!t.empty()) glDeleteTextures(static_cast<int>(t.size()), t.data());
  if (!base_textures_.empty()) glDeleteTextures(static_cast<int>(base_textures_.size()), base_textures_.data());
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
}

Result<std::unique_ptr<ViewRenderer>> ViewRenderer::create() {
  std::unique_ptr<ViewRenderer> r(new ViewRenderer());
  auto program = linkProgram(kLodVert, shaderSource(kLodFrag));
  if (!program) return program.error();
  r->program_ = program.value();
  auto shadow = linkProgram(kShadowVert, kShadowFrag);
  if (!shadow) return shadow.error();
  r->shadow_program_ = shadow.value();

  // The shadow map: a depth texture compared in the sampler (sampler2DShadow) with linear
  // filtering, the hardware's 2 x 2 percentage-closer filter; lit outside the map.
  GLint previous = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
  glGenTextures(1, &r->shadow_depth_);
  glBindTexture(GL_TEXTURE_2D, r->shadow_depth_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, kShadowMapSize, kShadowMapSize, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
               nullptr);
  const float far_depth[4] = {1, 1, 1, 1};
  setFilterAndBorder(GL_LINEAR, far_depth);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glGenFramebuffers(1, &r->shadow_framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, r->shadow_framebuffer_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r->shadow_depth_, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
  if (!complete) return Error{"OpenGL: the shadow map's framebuffer is incomplete"};
  return r;
}

ViewRenderer::~ViewRenderer() {
  if (program_) glDeleteProgram(program_);
  if (shadow_program_) glDeleteProgram(shadow_program_);
  if (shadow_framebuffer_) glDeleteFramebuffers(1, &shadow_framebuffer_);
  if (shadow_depth_) glDeleteTextures(1, &shadow_depth_);
}

glm::mat4 ViewRenderer::shadowPass(const GpuLod& lod, glm::vec3 light) const {
  if (shadow_serial_ == lod.serial_ && shadow_light_ == light) return shadow_projection_;
  // An orthographic view along -light that holds the LOD's bounding sphere, depth 0 at the
  // sphere's light side.
  const glm::vec3 forward = -glm::normalize(light);
  const glm::vec3 helper = std::abs(forward.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
  const glm::vec3 right = glm::normalize(glm::cross(helper, forward)), up = glm::cross(forward, right);
  const float r = lod.radius_ * kShadowMargin;
  glm::mat4 m(1.0f);  // column-major: m[column][row]
  for (int i = 0; i < 3; ++i) {
    m[i][0] = right[i] / r;
    m[i][1] = up[i] / r;
    m[i][2] = forward[i] / r;  // depth -1 .. 1 over the sphere
  }
  m[3] = glm::vec4(-glm::dot(right, lod.centre_) / r, -glm::dot(up, lod.centre_) / r,
                   -glm::dot(forward, lod.centre_) / r, 1.0f);

  GLint previous = 0, viewport[4] = {};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
  glGetIntegerv(GL_VIEWPORT, viewport);
  const bool scissor = glIsEnabled(GL_SCISSOR_TEST);  // a split view's half: not the shadow map's
  glDisable(GL_SCISSOR_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_framebuffer_);
  glViewport(0, 0, kShadowMapSize, kShadowMapSize);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  // The depth slope's offset keeps a surface tilted from the light off its own texels
  // (the 2 x 2 filter compares a texel's neighbours too).
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(2.0f, 4.0f);
  glUseProgram(shadow_program_);
  glUniformMatrix4fv(glGetUniformLocation(shadow_program_, "light_projection"), 1, GL_FALSE, glm::value_ptr(m));
  glBindVertexArray(lod.vao_);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<int>(3 * lod.triangles_));
  glBindVertexArray(0);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
  glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
  if (scissor) glEnable(GL_SCISSOR_TEST);
  shadow_serial_ = lod.serial_, shadow_light_ = light, shadow_projection_ = m;
  return m;
}

glm::mat4 viewProjection(const Camera& c) {
  // Clip coordinates from the camera's own pixel mapping (Camera::rawDirection): a point at
  // (x_c, y_c, z_c) in the (right, up, forward) frame lands on window pixel
  // (x_c / z_c / pixel + frame / 2 - x0, frame / 2 - y_c / z_c / pixel - y0) (y down).
  const double a = 1 / c.pixel, cx = 0.5 * c.frame - c.x0, cy = 0.5 * c.frame - c.y0, w = c.width, h = c.height;
  const double near = std::max(1e-4 * c.distance, 1e-6), far = 4 * c.distance + 1;
  glm::dmat4 view(1.0);  // rows: right, up, forward; then the eye
  for (int i = 0; i < 3; ++i) {
    view[i][0] = c.right[i];
    view[i][1] = c.up[i];
    view[i][2] = c.forward[i];
  }
  view[3] = glm::dvec4(-glm::dot(c.right, c.eye), -glm::dot(c.up, c.eye), -glm::dot(c.forward, c.eye), 1.0);
  glm::dmat4 projection(0.0);  // column-major: projection[column][row]
  projection[0][0] = 2 * a / w;
  projection[2][0] = 2 * cx / w - 1;
  projection[1][1] = 2 * a / h;
  projection[2][1] = 1 - 2 * cy / h;
  projection[2][2] = (far + near) / (far - near);
  projection[3][2] = -2 * far * near / (far - near);
  projection[2][3] = 1;
  return glm::mat4(projection * view);
}

void ViewRenderer::draw(const GpuLod& lod, const Frame& frame) const {
  const Camera& c = frame.camera;
  const glm::mat4 vp = viewProjection(c);
  const glm::mat4 light_projection = frame.shadows ? shadowPass(lod, glm::vec3(frame.light)) : glm::mat4(1.0f);

  glUseProgram(program_);
  auto loc = [&](const char* name) { return glGetUniformLocation(program_, name); };
  glUniformMatrix4fv(loc("view_projection"), 1, GL_FALSE, glm::value_ptr(vp));
  glUniform3f(loc("eye"), float(c.eye.x), float(c.eye.y), float(c.eye.z));
  glUniform3f(loc("light"), float(frame.light.x), float(frame.light.y), float(frame.light.z));
  glUniform1i(loc("variant"), static_cast<int>(frame.variant));
  glUniform3f(loc("base_color"), frame.material.base_color.r, frame.material.base_color.g, frame.material.base_color.b);
  glUniform1f(loc("roughness"),
              std::clamp(frame.material.roughness * frame.roughness_scale, Material::kMinRoughness, 1.0f));
  glUniform1f(loc("metallic"), frame.material.metallic);
  glUniform1i(loc("tone_map"), frame.tone_map ? 1 : 0);
  glUniform1f(loc("exposure"), frame.exposure);
  glUniform1i(loc("azimuths"), lod.azimuths_);
  glUniform1i(loc("wireframe_tint"), 0);
  const char* names[kMapKindCount][5] = {{"nm0", "nm1", "nm2", nullptr, nullptr},
                                         {"col0", nullptr, nullptr, nullptr, nullptr},
                                         {"cn0", "cn1", "cn2", nullptr, nullptr},
                                         {"hz0", "hz1", "hz2", "hz3", "hz4"},
                                         {"mt0", "mt1", nullptr, nullptr, nullptr}};
  const char* flags[kMapKindCount] = {"has_normal_moments", "has_color", "has_color_normal", "has_horizon",
                                      "has_material"};
  int unit = 0;
  for (size_t k = 0; k < kMapKindCount; ++k) {
    const std::vector<unsigned>& t = lod.textures_[static_cast<size_t>(k)];
    glUniform1i(loc(flags[k]), t.empty() ? 0 : 1);
    for (int i = 0; i < 5 && names[k][i]; ++i) {
      glActiveTexture(GL_TEXTURE0 + unit);
      glBindTexture(GL_TEXTURE_2D, i < static_cast<int>(t.size()) ? t[static_cast<size_t>(i)] : 0);
      glUniform1i(loc(names[k][i]), unit++);
    }
  }
  // 14 map units, the base colour's and the shadow map's: 16, OpenGL 3.3's least. The full
  // mesh's normal, roughness and metalness textures share map units (mt1, nm0, nm1): only
  // the full mesh has them, and it has no maps.
  const int normal_unit = unit - 1, roughness_unit = 0, metallic_unit = 1, base_unit = unit;
  glUniform1i(loc("base_texture"), base_unit);
  glUniform1i(loc("normal_texture"), normal_unit);
  glUniform1i(loc("roughness_texture"), roughness_unit);
  glUniform1i(loc("metallic_texture"), metallic_unit);
  glActiveTexture(GL_TEXTURE0 + ++unit);
  glBindTexture(GL_TEXTURE_2D, shadow_depth_);
  glUniform1i(loc("shadow_map"), unit);
  glUniform1i(loc("has_shadows"), frame.shadows ? 1 : 0);
  glUniformMatrix4fv(loc("light_projection"), 1, GL_FALSE, glm::value_ptr(light_projection));
  glUniform1f(loc("shadow_bias"), 1.0f / kShadowMapSize);  // depth 0..1 over the sphere's diameter
  glUniform1f(loc("shadow_slope"), kShadowSlope);
  glUniform1f(loc("horizon_skip"), lod.horizon_radius_ / (2 * lod.radius_ * kShadowMargin));

  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glBindVertexArray(lod.vao_);
  for (const GpuLod::Part& part : lod.parts_) {
    glActiveTexture(GL_TEXTURE0 + base_unit);
    glBindTexture(GL_TEXTURE_2D, part.base_texture);
    glUniform1i(loc("has_base_texture"), part.base_texture ? 1 : 0);
    if (part.normal_texture) {
      glActiveTexture(GL_TEXTURE0 + normal_unit);
      glBindTexture(GL_TEXTURE_2D, part.normal_texture);
    }
    glUniform1i(loc("has_normal_map"), part.normal_texture ? 1 : 0);
    const std::tuple<unsigned, int, const char*, int, const char*> data_textures[] = {
        {part.roughness_texture, roughness_unit, "has_roughness_map", part.roughness_channel, "roughness_channel"},
        {part.metallic_texture, metallic_unit, "has_metallic_map", part.metallic_channel, "metallic_channel"}};
    for (const auto& [texture, texture_unit, flag, channel, name] : data_textures) {
      if (texture) {
        glActiveTexture(GL_TEXTURE0 + texture_unit);
        glBindTexture(GL_TEXTURE_2D, texture);
      }
      glUniform1i(loc(flag), texture ? 1 : 0);
      glUniform1i(loc(name), channel);
    }
    glUniform1f(loc("normal_scale"), part.normal_scale);
    // Vertex colours: the LOD meshes carry them when the full mesh has colour; the attribute
    // holds the face's base colour otherwise, so the shader may always read it.
    glUniform1i(loc("has_colors"), part.base_texture ? 0 : 1);
    if (part.material) {
      glUniform1f(loc("roughness"),
                  std::clamp(part.material->roughness * frame.roughness_scale, Material::kMinRoughness, 1.0f));
      glUniform1f(loc("metallic"), part.material->metallic);
    }
    glDrawArrays(GL_TRIANGLES, static_cast<int>(3 * part.first), static_cast<int>(3 * part.triangles));
  }
  if (frame.wireframe) {
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    glEnable(GL_POLYGON_OFFSET_LINE);
    glPolygonOffset(-1, -1);
    glUniform1i(loc("wireframe_tint"), 1);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<int>(3 * lod.triangles_));
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glDisable(GL_POLYGON_OFFSET_LINE);
  }
  glBindVertexArray(0);
}

Camera viewerCamera(const BoundingSphere& sphere, const Mesh& mesh, double azimuth_deg, double elevation_deg,
                    double size_px, int width, int height) {
  Camera c = makeCamera(sphere, mesh, azimuth_deg, elevation_deg, size_px, std::max(width, height), height);
  c.x0 = (height - width) / 2;
  c.y0 = 0;
  c.width = width;
  c.height = height;
  return c;
}

void drawSplit(const ViewRenderer& renderer, const GpuLod& full, const GpuLod& shown, const ViewRenderer::Frame& frame,
               double split_at, glm::vec4 divider) {
  const int width = frame.camera.width, height = frame.camera.height;
  const int x = std::clamp(static_cast<int>(std::lround(split_at * width)), 0, width);
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, 0, x, height);
  renderer.draw(full, frame);
  glScissor(x, 0, width - x, height);
  renderer.draw(shown, frame);
  glScissor(std::max(0, x - 1), 0, 2, height);
  glClearBufferfv(GL_COLOR, 0, glm::value_ptr(divider));  // the colour only, not the clamp flags
  glDisable(GL_SCISSOR_TEST);
}

}  // namespace aplod
