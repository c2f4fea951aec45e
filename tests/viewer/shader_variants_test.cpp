// The GLSL port of the shading variants (viewer/shaders/variants.glsl, the source the viewer
// compiles) against prefilter::shadeVariant, one case per pixel: every case's footprint,
// material, coarse point and directions go to the GPU in a float texture, a fragment shader
// calls the GLSL shadeVariant and writes its radiance into the float framebuffer, and each
// pixel is compared with the CPU's double evaluation of the same (float-rounded) inputs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <GL/glew.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "prefilter/frame.h"
#include "prefilter/variants.h"
#include "util/check.h"
#include "viewer/gl_context.h"
#include "viewer/viewer_shaders.h"

namespace aplod {
namespace {

using std::numbers::pi;

struct Case {
  Variant variant = Variant::Full;
  Footprint texel;
  Material material;
  CoarsePoint coarse;
  glm::dvec3 tangent_hint{1, 0, 0};  // the coarse frame is frameAbout(g, tangent_hint), on both sides
  glm::dvec3 l{0, 0, 1}, v{0, 0, 1};
};

// One case in kFloatsPerCase floats; the GLSL below reads them at the same offsets.
constexpr int kFloatsPerCase = 72;
constexpr int kTexelsPerCase = kFloatsPerCase / 4;
constexpr int kMaxAzimuths = 8;  // variants.glsl's kMaxAzimuths

std::vector<float> pack(const Case& c) {
  std::vector<float> p(kFloatsPerCase, 0.0f);
  const Footprint& f = c.texel;
  auto put3 = [&](int at, glm::dvec3 x) {
    for (int i = 0; i < 3; ++i) p[static_cast<size_t>(at + i)] = static_cast<float>(x[i]);
  };
  p[0] = static_cast<float>(static_cast<int>(c.variant));
  p[1] = static_cast<float>(f.coverage);
  p[2] = f.maps.has(MapKind::NormalMoments), p[3] = f.maps.has(MapKind::Color);
  p[4] = f.maps.has(MapKind::ColorNormal), p[5] = f.maps.has(MapKind::Horizon);
  p[6] = static_cast<float>(f.horizon.size());
  p[7] = c.material.roughness, p[8] = c.material.metallic;
  put3(9, f.mean_normal);
  const glm::dmat3& s = f.second_moment;
  put3(12, {s[0][0], s[1][1], s[2][2]});
  put3(15, {s[0][1], s[0][2], s[1][2]});
  put3(18, f.color);
  for (int j = 0; j < 3; ++j) put3(21 + 3 * j, f.color_normal[j]);
  put3(30, c.coarse.frame.n);
  put3(33, c.tangent_hint);
  put3(36, c.coarse.color);
  put3(39, c.l);
  put3(42, c.v);
  CHECK_LE(f.horizon.size(), static_cast<size_t>(kMaxAzimuths));
  for (size_t i = 0; i < f.horizon.size(); ++i)
    p[48 + 2 * i] = static_cast<float>(f.horizon[i].x), p[49 + 2 * i] = static_cast<float>(f.horizon[i].y);
  p[64] = f.maps.has(MapKind::Material);
  p[65] = static_cast<float>(f.alpha2), p[66] = static_cast<float>(f.metallic);
  put3(67, f.metallic_albedo);
  p[70] = static_cast<float>(f.alpha4), p[71] = static_cast<float>(f.alpha6);
  return p;
}

const char* const kCaseShader = R"(
uniform sampler2D cases;  // kTexelsPerCase RGBA32F texels per pixel, side by side along x
out vec4 radiance;  // rgb: the radiance; a: the covariances clamped
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  float p[72];
  for (int i = 0; i < 18; ++i) {
    vec4 t = texelFetch(cases, ivec2(18 * pixel.x + i, pixel.y), 0);
    p[4 * i] = t.x; p[4 * i + 1] = t.y; p[4 * i + 2] = t.z; p[4 * i + 3] = t.w;
  }
  Footprint f;
  f.coverage = p[1];
  f.has_normals = p[2] > 0.5; f.has_color = p[3] > 0.5; f.has_color_normal = p[4] > 0.5; f.has_horizon = p[5] > 0.5;
  f.azimuths = int(p[6]);
  f.mean_normal = vec3(p[9], p[10], p[11]);
  f.second_moment = mat3(p[12], p[15], p[16], p[15], p[13], p[17], p[16], p[17], p[14]);
  f.color = vec3(p[18], p[19], p[20]);
  f.color_normal = mat3(p[21], p[22], p[23], p[24], p[25], p[26], p[27], p[28], p[29]);
  for (int i = 0; i < kMaxAzimuths; ++i) f.horizon[i] = vec2(p[48 + 2 * i], p[49 + 2 * i]);
  f.has_material = p[64] > 0.5;
  f.alpha2 = p[65]; f.metallic = p[66]; f.metallic_albedo = vec3(p[67], p[68], p[69]);
  f.alpha4 = p[70]; f.alpha6 = p[71];
  Material material = Material(vec3(0.8), p[7], p[8]);
  vec3 g = vec3(p[30], p[31], p[32]), hint = vec3(p[33], p[34], p[35]), coarse_color = vec3(p[36], p[37], p[38]);
  vec3 l = vec3(p[39], p[40], p[41]), v = vec3(p[42], p[43], p[44]);
  int clamped = 0;
  radiance = vec4(shadeVariant(int(p[0]), f, material, g, hint, coarse_color, l, v, clamped), float(clamped));
}
)";

const char* const kFullScreenTriangle = R"(#version 330 core
void main() { gl_Position = vec4(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID >> 1) * 4 - 1), 0.0, 1.0); }
)";

// The GLSL shadeVariant of every case, in order (one pixel each): the radiance, and in w
// the covariances it clamped.
Result<std::vector<glm::vec4>> shadeOnGpu(const std::vector<Case>& cases) {
  constexpr int kWidth = 128;
  const int height = static_cast<int>((cases.size() + kWidth - 1) / kWidth);
  auto gl = OffscreenGl::create(kWidth, height);
  if (!gl) return gl.error();
  auto program = linkProgram(kFullScreenTriangle, std::string("#version 330 core\n") + kVariantsGlsl + kCaseShader);
  if (!program) return program.error();
  std::vector<float> texels(static_cast<size_t>(kWidth) * height * kFloatsPerCase, 0.0f);
  for (size_t i = 0; i < cases.size(); ++i) std::ranges::copy(pack(cases[i]), texels.begin() + i * kFloatsPerCase);
  GLuint texture = 0, vao = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kWidth * kTexelsPerCase, height, 0, GL_RGBA, GL_FLOAT, texels.data());
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glUseProgram(program.value());
  glUniform1i(glGetUniformLocation(program.value(), "cases"), 0);
  glDisable(GL_DEPTH_TEST);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  const GLenum error = glGetError();
  const std::vector<glm::vec4> pixels = gl.value()->readPixels();
  glDeleteVertexArrays(1, &vao);
  glDeleteTextures(1, &texture);
  glDeleteProgram(program.value());
  if (error != GL_NO_ERROR) return Error{"OpenGL error " + std::to_string(error)};
  return std::vector<glm::vec4>(pixels.begin(), pixels.begin() + static_cast<long>(cases.size()));  // row 0 first
}

// The CPU shades the inputs as the GPU gets them: every number rounded to float, and the
// directions then made unit again (shadeVariant's contract: near the mirror direction at
// roughness 0.01, a normal 1e-8 short moves 1 - (n.h)^2 by as much as alpha^2 does).
glm::dvec3 toFloat(glm::dvec3 x) { return glm::dvec3(glm::vec3(x)); }
glm::dvec3 toFloatUnit(glm::dvec3 x) { return glm::normalize(toFloat(x)); }

void roundToFloat(Case& c) {
  Footprint& f = c.texel;
  f.coverage = static_cast<float>(f.coverage);
  f.mean_normal = toFloat(f.mean_normal);
  for (int j = 0; j < 3; ++j) f.second_moment[j] = toFloat(f.second_moment[j]);
  f.color = toFloat(f.color);
  for (int j = 0; j < 3; ++j) f.color_normal[j] = toFloat(f.color_normal[j]);
  for (glm::dvec2& h : f.horizon) h = glm::dvec2(glm::vec2(h));
  f.alpha2 = static_cast<float>(f.alpha2), f.metallic = static_cast<float>(f.metallic);
  f.alpha4 = static_cast<float>(f.alpha4), f.alpha6 = static_cast<float>(f.alpha6);
  f.metallic_albedo = toFloat(f.metallic_albedo);
  c.tangent_hint = toFloat(c.tangent_hint);
  c.coarse.frame = frameAbout(toFloatUnit(c.coarse.frame.n), c.tangent_hint);
  c.coarse.color = toFloat(c.coarse.color);
  c.l = toFloatUnit(c.l), c.v = toFloatUnit(c.v);
}

glm::dvec3 shadeOnCpu(const Case& c, ShadingStats* stats = nullptr) {
  return shadeVariant(c.variant, c.texel, c.material, c.coarse, c.l, c.v, {}, stats);
}

// |gpu - cpu| over the CPU's radiance, the largest over the channels. Radiances below
// kFloor (3e-5 of a white Lambertian's 1 / pi lit head-on) count as kFloor: there the
// radiance is a small difference of O(1) cosines and probabilities (the terminator, a deep
// shadow, the diffuse clamp's tail), whose float rounding is absolute, not relative.
constexpr double kFloor = 1e-5;
double relativeDifference(glm::dvec3 gpu, glm::dvec3 cpu) {
  double worst = 0;
  for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(gpu[c] - cpu[c]) / std::max(std::abs(cpu[c]), kFloor));
  return worst;
}

// ---- The inputs --------------------------------------------------------------------------

const glm::dvec3 kG = glm::normalize(glm::dvec3(0.25, -0.2, 0.95));  // a coarse normal off the axes
const glm::dvec3 kHint(1, 0.3, 0.1);                                 // not in g's plane: frameAbout projects it
const Frame kFrame = frameAbout(kG, kHint);

glm::dvec3 direction(double elevation_deg, double azimuth_deg) {
  const double e = elevation_deg * pi / 180, a = azimuth_deg * pi / 180;
  return kFrame.toWorld({std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)});
}

struct SurfaceSpec {
  glm::dvec2 mean_slope{0.0};
  double sigma_major = 0, sigma_minor = 0, rotation_deg = 0;  // slope Gaussian (in the coarse frame)
  glm::dvec3 base_color{0.5};
  glm::dvec3 color_slope{0.0};  // k = base + color_slope * (n.t): colour correlated with the normal
  int azimuths = 8;
  double horizon_mean = 0, horizon_swing = 0, horizon_spread = 0;  // theta_i ~ N(mean + swing sin(..), spread(i))
};

// The moments of 512 sampled facets under one texel (MomentAccumulator, as the bake sums
// them), normalized with the maps in `maps`.
Footprint sampledFootprint(const SurfaceSpec& s, MapSet maps, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  const double c = std::cos(s.rotation_deg * pi / 180), sn = std::sin(s.rotation_deg * pi / 180);
  MomentAccumulator acc(s.azimuths);
  std::vector<double> horizon(static_cast<size_t>(s.azimuths));
  for (int i = 0; i < 512; ++i) {
    const double a = s.sigma_major * gauss(rng), b = s.sigma_minor * gauss(rng);
    const glm::dvec2 slope = s.mean_slope + glm::dvec2(c * a - sn * b, sn * a + c * b);
    const glm::dvec3 n = glm::normalize(kFrame.toWorld({-slope.x, -slope.y, 1}));
    const glm::dvec3 k = glm::clamp(s.base_color + s.color_slope * glm::dot(n, kFrame.t), 0.0, 1.0);
    for (int j = 0; j < s.azimuths; ++j) {
      const double phase = 2 * pi * j / s.azimuths, spread = s.horizon_spread * (0.4 + 0.6 * std::abs(std::cos(phase)));
      horizon[static_cast<size_t>(j)] =
          std::max(0.0, s.horizon_mean + s.horizon_swing * std::sin(phase + 0.7) + spread * gauss(rng));
    }
    acc.addCovered(n, k, horizon.data());
  }
  return normalizeMoments(acc.result(), maps);
}

MapSet mapsOf(std::initializer_list<MapKind> kinds) {
  MapSet m = MapSet::none();
  for (MapKind k : kinds) m.set(k, true);
  return m;
}

struct NamedFootprint {
  const char* name;
  Footprint texel;
};

std::vector<NamedFootprint> footprints() {
  using enum MapKind;
  const MapSet all = mapsOf({NormalMoments, Color, ColorNormal, Horizon});
  SurfaceSpec narrow{.sigma_major = 0.09, .sigma_minor = 0.08};
  SurfaceSpec anisotropic{.mean_slope = {0.2, -0.1},
                          .sigma_major = 0.35,
                          .sigma_minor = 0.1,
                          .rotation_deg = 30,
                          .base_color = {0.7, 0.4, 0.2}};
  SurfaceSpec bumps{.mean_slope = {-0.1, 0.15},
                    .sigma_major = 0.3,
                    .sigma_minor = 0.15,
                    .rotation_deg = -20,
                    .base_color = {0.5, 0.45, 0.4},
                    .color_slope = {0.6, -0.1, -0.5},
                    .horizon_mean = 0.2,
                    .horizon_swing = 0.15,
                    .horizon_spread = 0.1};
  SurfaceSpec six = bumps;
  six.azimuths = 6, six.mean_slope = {0.25, 0.05}, six.rotation_deg = 75;
  SurfaceSpec grooves{.mean_slope = {0.1, 0.0},
                      .sigma_major = 0.9,
                      .sigma_minor = 0.2,
                      .rotation_deg = 10,
                      .base_color = {0.3, 0.6, 0.5},
                      .color_slope = {-0.3, 0.4, 0.2},
                      .horizon_mean = 0.5,
                      .horizon_swing = 0.3,
                      .horizon_spread = 0.2};
  std::vector<NamedFootprint> out;
  Footprint none;
  none.coverage = 1;  // covered, but no maps: V1 and up shade with the coarse normal and colour
  out.push_back({"no maps", none});
  out.push_back({"normals, narrow", sampledFootprint(narrow, mapsOf({NormalMoments}), 1)});
  out.push_back({"normals + colour, anisotropic", sampledFootprint(anisotropic, mapsOf({NormalMoments, Color}), 2)});
  out.push_back({"all maps", sampledFootprint(bumps, all, 3)});
  Footprint partial = sampledFootprint(six, all, 4);
  partial.coverage = 0.35;  // normalized moments: a partly covered texel shades like a covered one
  out.push_back({"all maps, 6 azimuths, coverage 0.35", partial});
  out.push_back({"all maps, deep grooves", sampledFootprint(grooves, all, 5)});
  out.push_back(
      {"colour + colour-normal, no normal moments", sampledFootprint(bumps, mapsOf({Color, ColorNormal}), 6)});
  out.push_back({"normals + horizon, no colour", sampledFootprint(grooves, mapsOf({NormalMoments, Horizon}), 7)});
  Footprint indefinite = sampledFootprint(bumps, all, 8);
  // E[n_x^2] lowered by more than the normals' variance along x: an indefinite covariance,
  // which V3 and up clamp (clampToPsd).
  indefinite.second_moment[0][0] -= 0.15;
  out.push_back({"all maps, indefinite covariance", indefinite});
  {
    // Two facets at +-40 degrees along t (v-grooves): kurtosis 1, the quadrature's two
    // lobes and, with the horizons, the diffuse's mixture (ShadingOptions::kurtosis_nodes).
    MomentAccumulator acc(8);
    std::vector<double> horizon(8);
    for (int i = 0; i < 64; ++i) {
      const double side = i % 2 ? 1.0 : -1.0, slope = std::tan(40 * pi / 180);
      const glm::dvec3 n = glm::normalize(kFrame.toWorld({-side * slope, 0, 1}));
      for (int j = 0; j < 8; ++j)
        horizon[static_cast<size_t>(j)] = 0.35 * std::max(0.0, side * std::cos(2 * pi * j / 8)) + 0.01 * (i % 7);
      acc.addCovered(n, glm::dvec3(0.6, 0.5, 0.4) + 0.2 * side, horizon.data());
    }
    out.push_back({"all maps, two facets (kurtosis 1)", normalizeMoments(acc.result(), all)});
  }
  {
    // Two materials under the footprint: half gold (metal, roughness 0.3), half blue
    // plastic (roughness 0.8): E[alpha^2], E[m] and E[m k] (mixedBrdfWeights).
    Footprint mixed = sampledFootprint(bumps, all, 10);
    mixed.maps.set(MapKind::Material, true);
    const glm::dvec3 gold(1.0, 0.78, 0.34), blue(0.1, 0.2, 0.7);
    mixed.color = 0.5 * (gold + blue);
    for (int c = 0; c < 3; ++c) mixed.color_normal[c] = mixed.color[c] * mixed.mean_normal;
    mixed.alpha2 = 0.5 * (std::pow(0.3, 4) + std::pow(0.8, 4));
    mixed.alpha4 = 0.5 * (std::pow(0.3, 8) + std::pow(0.8, 8));
    mixed.alpha6 = 0.5 * (std::pow(0.3, 12) + std::pow(0.8, 12));
    mixed.metallic = 0.5;
    mixed.metallic_albedo = 0.5 * gold;
    out.push_back({"all maps, two materials (gold and plastic)", mixed});
    Footprint smooth = sampledFootprint(narrow, mapsOf({NormalMoments, Material}), 11);
    smooth.alpha2 = std::pow(0.08, 4), smooth.alpha4 = std::pow(0.08, 8), smooth.alpha6 = std::pow(0.08, 12);
    smooth.metallic = 0.2, smooth.metallic_albedo = glm::dvec3(0.16);
    out.push_back({"normals + material, smoother than the base", smooth});
  }
  Footprint empty = sampledFootprint(bumps, all, 9);
  empty.coverage = 5e-7;  // below kMinCoverage: the coarse surface
  out.push_back({"coverage below kMinCoverage", empty});
  return out;
}

// Light and view pairs in the coarse frame: light elevations from below the coarse plane
// (back-lit) to overhead, views from 4 degrees (grazing) up, opposite (near the mirror
// direction), oblique and same-side azimuths, the base azimuth turning so that every
// horizon azimuth is met, and l = v (the hotspot) at three elevations.
std::vector<std::pair<glm::dvec3, glm::dvec3>> directionPairs() {
  std::vector<std::pair<glm::dvec3, glm::dvec3>> out;
  int k = 0;
  for (double light_el : {-10.0, 3.0, 25.0, 60.0, 88.0})
    for (double view_el : {4.0, 30.0, 70.0})
      for (double relative_az : {180.0, 40.0, 0.0}) {
        const double az = 37.0 * k++;
        out.push_back({direction(light_el, az), direction(view_el, az + relative_az)});
      }
  for (double el : {4.0, 30.0, 70.0}) out.push_back({direction(el, 37.0 * k), direction(el, 37.0 * k)}), ++k;
  return out;
}

std::vector<Material> materials() {
  // Near-mirror to rough, dielectric and metal (F0 = the albedo).
  std::vector<Material> out;
  for (auto [roughness, metallic] : {std::pair{0.05f, 0.0f}, {0.2f, 0.0f}, {0.5f, 1.0f}, {1.0f, 0.0f}}) {
    Material m;
    m.roughness = roughness, m.metallic = metallic;
    out.push_back(m);
  }
  return out;
}

struct Grid {
  std::vector<Case> cases;
  std::vector<int> footprint;  // per case: its index in footprints()
};

Grid caseGrid(const std::vector<NamedFootprint>& named) {
  Grid grid;
  const auto pairs = directionPairs();
  for (Variant variant : kVariants)
    for (size_t f = 0; f < named.size(); ++f)
      for (const Material& material : materials())
        for (const auto& [l, v] : pairs) {
          Case c;
          c.variant = variant;
          c.texel = named[f].texel;
          c.material = material;
          c.coarse.frame = kFrame;
          c.coarse.color = glm::dvec3(0.6, 0.5, 0.3);
          c.tangent_hint = kHint;
          c.l = l, c.v = v;
          roundToFloat(c);
          grid.cases.push_back(c);
          grid.footprint.push_back(static_cast<int>(f));
        }
  return grid;
}

// Float against double: exp, erfc, sqrt and the dot products round to about 1e-7, and the
// near-mirror GGX peak at grazing angles amplifies that: measured (llvmpipe, Mesa 22.3)
// 9.1e-5 there (roughness 0.05, l and v 3-4 degrees above the plane). The most, 8.9e-4, is
// where the quadrature's nodes follow the slopes' kurtosis (ShadingOptions::kurtosis_nodes):
// its estimate is a difference of two moments near 1 (Var(n.m) = m^T E[n n^T] m - r^2),
// which float rounds to 1e-7, and just below the trusted margin the rule's kurtosis turns
// 33 times as fast as the estimate; at a near-mirror lit and seen at 3-4 degrees that moves
// the radiance by 9e-4 of itself. The tolerance leaves a margin of 2.
constexpr double kTolerance = 2e-3;

// A term of the shading, and how to take it out of a footprint (false: it has none).
struct Ablation {
  const char* term;
  Variant first, last;  // the variants that read it
  bool (*remove)(Footprint&);
};

glm::dmat3 covariance(const Footprint& f) { return f.second_moment - glm::outerProduct(f.mean_normal, f.mean_normal); }

const Ablation kAblations[] = {
    {"the colour map", Variant::NormalMap, Variant::Full,
     [](Footprint& f) {
       if (!f.maps.has(MapKind::Color)) return false;
       f.maps.set(MapKind::Color, false);
       return true;
     }},
    {"|E[n]| (Toksvig's widening)", Variant::Toksvig, Variant::Toksvig,
     [](Footprint& f) {
       if (!f.maps.has(MapKind::NormalMoments)) return false;
       f.mean_normal = glm::normalize(f.mean_normal);
       return true;
     }},
    {"the normals' covariance", Variant::Moments, Variant::Full,
     [](Footprint& f) {
       if (!f.maps.has(MapKind::NormalMoments)) return false;
       f.second_moment = glm::outerProduct(f.mean_normal, f.mean_normal);
       return true;
     }},
    {"the covariance's anisotropy", Variant::Moments, Variant::Full,
     [](Footprint& f) {
       if (!f.maps.has(MapKind::NormalMoments)) return false;
       const glm::dvec3 m = glm::normalize(f.mean_normal);
       const glm::dmat3 s = covariance(f),
                        isotropic = 0.5 * (s[0][0] + s[1][1] + s[2][2]) * (glm::dmat3(1.0) - glm::outerProduct(m, m));
       f.second_moment = isotropic + glm::outerProduct(f.mean_normal, f.mean_normal);
       return true;
     }},
    {"the horizon moments", Variant::MomentsHorizon, Variant::Full,
     [](Footprint& f) {
       if (!f.maps.has(MapKind::Horizon)) return false;
       f.maps.set(MapKind::Horizon, false);
       f.horizon.clear();
       return true;
     }},
    {"the horizon's change over azimuth", Variant::MomentsHorizon, Variant::Full,
     [](Footprint& f) {
       if (!f.maps.has(MapKind::Horizon)) return false;
       glm::dvec2 mean(0.0);
       for (glm::dvec2 h : f.horizon) mean += h / static_cast<double>(f.horizon.size());
       std::ranges::fill(f.horizon, mean);
       return true;
     }},
    {"the material moments", Variant::NormalMap, Variant::Full,
     [](Footprint& f) {
       if (!hasMaterialMoments(f)) return false;
       f.maps.set(MapKind::Material, false);
       return true;
     }},
    {"E[m k] against E[m] E[k]", Variant::NormalMap, Variant::Full,
     [](Footprint& f) {
       if (!hasMaterialMoments(f) || !f.maps.has(MapKind::Color)) return false;
       f.metallic_albedo = f.metallic * f.color;
       return true;
     }},
    {"the colour-normal correlation", Variant::Full, Variant::Full,
     [](Footprint& f) {
       if (!f.maps.has(MapKind::ColorNormal) || !f.maps.has(MapKind::Color)) return false;
       for (int c = 0; c < 3; ++c) f.color_normal[c] = f.color[c] * f.mean_normal;
       return true;
     }},
};

// The parity test below exercises every term it compares: taking any one out of the
// footprints changes the CPU's radiance by more than 10 tolerances on at least a third of
// the cases that read it (a term the inputs left inert would pass unseen; the rest are
// mostly lit and seen from above every horizon).
TEST(ShaderVariants, EveryTermChangesTheGridsRadiance) {
  const std::vector<NamedFootprint> named = footprints();
  const Grid grid = caseGrid(named);
  for (const Ablation& ablation : kAblations) {
    size_t reading = 0, changed = 0;
    for (const Case& c : grid.cases) {
      if (c.variant < ablation.first || c.variant > ablation.last || c.texel.coverage < kMinCoverage) continue;
      Case without = c;
      if (!ablation.remove(without.texel)) continue;
      ++reading;
      if (relativeDifference(shadeOnCpu(without), shadeOnCpu(c)) > 10 * kTolerance) ++changed;
    }
    EXPECT_GT(reading, 0u) << ablation.term;
    EXPECT_GT(3 * changed, reading) << ablation.term << ": " << changed << " of " << reading << " cases change";
  }
}

// Describes a case for a failure message.
std::string describe(const Case& c, const char* footprint, glm::dvec3 cpu, glm::dvec3 gpu) {
  char text[400];
  std::snprintf(text, sizeof(text),
                "%s on \"%s\", roughness %.2f, metallic %.0f, l.g %.4f, v.g %.4f, l.v %.4f: cpu (%.7g, %.7g, %.7g), "
                "gpu (%.7g, %.7g, %.7g)",
                std::string(variantId(c.variant)).c_str(), footprint, c.material.roughness, c.material.metallic,
                glm::dot(c.l, c.coarse.frame.n), glm::dot(c.v, c.coarse.frame.n), glm::dot(c.l, c.v), cpu.x, cpu.y,
                cpu.z, gpu.x, gpu.y, gpu.z);
  return text;
}

// Every case within kTolerance of the CPU, and the GLSL's PSD clamp counted where the CPU's
// is (the grid's covariances are either indefinite by far, on one footprint, or positive
// semi-definite, zero where a footprint has no normal moments).
TEST(ShaderVariants, TheGlslPortMatchesPrefilterOnTheGrid) {
  const std::vector<NamedFootprint> named = footprints();
  const Grid grid = caseGrid(named);
  auto gpu = shadeOnGpu(grid.cases);
  ASSERT_TRUE(gpu) << gpu.error().message;
  double worst[std::size(kVariants)] = {};
  size_t worst_case[std::size(kVariants)] = {}, clamped = 0;
  for (size_t i = 0; i < grid.cases.size(); ++i) {
    const Case& c = grid.cases[i];
    const glm::vec4 g = gpu.value()[i];
    ShadingStats stats;
    const double d = relativeDifference(glm::dvec3(g), shadeOnCpu(c, &stats));
    const size_t v = static_cast<size_t>(c.variant);
    if (d > worst[v]) worst[v] = d, worst_case[v] = i;
    EXPECT_EQ(g.w, static_cast<float>(stats.clamped_covariances))
        << describe(c, named[static_cast<size_t>(grid.footprint[i])].name, shadeOnCpu(c), glm::dvec3(g));
    clamped += stats.clamped_covariances;
  }
  EXPECT_GT(clamped, 0u);
  for (Variant variant : kVariants) {
    const size_t v = static_cast<size_t>(variant), i = worst_case[v];
    std::printf("figure,viewer_shader,%s,%.3g\n", std::string(variantId(variant)).c_str(), worst[v]);
    EXPECT_LT(worst[v], kTolerance) << "worst: "
                                    << describe(grid.cases[i], named[static_cast<size_t>(grid.footprint[i])].name,
                                                shadeOnCpu(grid.cases[i]), glm::dvec3(gpu.value()[i]));
  }
}

// At the minimum roughness (alpha = 1e-4, which the viewer's roughness scale reaches) the
// GGX peak in the mirror direction is 1 / (pi alpha^2) = 3.2e7; the plain
// (n.h)^2 (alpha^2 - 1) + 1 rounds to 0 in float there, and every such pixel was infinite.
// At the peak D is stationary, so h's float rounding does not move it: kTolerance holds.
TEST(ShaderVariants, TheMirrorPeakAtMinimumRoughnessIsFinite) {
  std::vector<Case> cases;
  Footprint none;
  none.coverage = 1;
  for (Variant variant : {Variant::Coarse, Variant::NormalMap, Variant::Toksvig, Variant::Moments})
    for (double elevation : {5.0, 30.0, 60.0, 89.0})
      for (double azimuth : {0.0, 100.0, 230.0}) {
        Case c;
        c.variant = variant;
        c.texel = none;
        c.material.roughness = Material::kMinRoughness;
        c.coarse.frame = kFrame;
        c.tangent_hint = kHint;
        c.v = direction(elevation, azimuth);
        c.l = direction(elevation, azimuth + 180);  // the mirror direction about g
        roundToFloat(c);
        cases.push_back(c);
      }
  auto gpu = shadeOnGpu(cases);
  ASSERT_TRUE(gpu) << gpu.error().message;
  for (size_t i = 0; i < cases.size(); ++i) {
    const glm::dvec3 cpu = shadeOnCpu(cases[i]), g(gpu.value()[i]);
    EXPECT_LT(relativeDifference(g, cpu), kTolerance) << describe(cases[i], "no maps", cpu, g);
  }
}

// A footprint of one normal (a flat facet) has no covariance; the eigenvalues float
// rounding leaves it, negative on 81% of these and all above -1e-7 (measured by lowering
// kClampedEigenvalue), are not counted as a clamp.
TEST(ShaderVariants, RoundingIsNotCountedAsAClamp) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  std::vector<Case> cases;
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 n = glm::normalize(kFrame.toWorld({0.4 * gauss(rng), 0.4 * gauss(rng), 1}));
    MomentAccumulator acc;
    for (int k = 0; k < 4; ++k) acc.addCovered(n, glm::dvec3(0.5), nullptr);
    Case c;
    c.variant = Variant::Moments;
    c.texel = normalizeMoments(acc.result(), mapsOf({MapKind::NormalMoments}));
    c.coarse.frame = kFrame;
    c.tangent_hint = kHint;
    c.l = direction(40, 30), c.v = direction(60, 200);
    roundToFloat(c);
    cases.push_back(c);
  }
  auto gpu = shadeOnGpu(cases);
  ASSERT_TRUE(gpu) << gpu.error().message;
  size_t clamped = 0;
  for (const glm::vec4& g : gpu.value()) clamped += g.w > 0;
  EXPECT_EQ(clamped, 0u);
}

}  // namespace
}  // namespace aplod
