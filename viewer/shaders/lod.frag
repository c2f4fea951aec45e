// (prepended: #version 330 core and variants.glsl)
// The CPU LOD renderer's pixel (verify/lod_renderer.cpp, LodScene::render): two-sided, black
// where the face turns from the light (unless horizon maps shade it), the maps at the corner's UV (row 0 of a map is its
// top: v is flipped), then shadeVariant, times the cast shadow: the fraction of the pixel's
// footprint the LOD's shadow map sees lit (castShadow), as the CPU's sub-pixel shadow rays.
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;
in vec2 v_uv;
flat in vec3 v_tangent;
flat in vec3 v_face_normal;
in vec4 v_map_tangent;
uniform vec3 eye;
uniform vec3 light;
uniform int variant;
uniform vec3 base_color;
uniform float roughness;
uniform float metallic;
uniform bool has_colors;
uniform bool has_base_texture;
uniform sampler2D base_texture;
uniform bool has_normal_map;  // the full mesh's input normal map (bake/fine_surface.h's shading normal)
uniform sampler2D normal_texture;
uniform float normal_scale;
uniform bool has_roughness_map, has_metallic_map;  // the full mesh's MaterialMaps (mesh/mesh.h: materialAt)
uniform sampler2D roughness_texture, metallic_texture;
uniform int roughness_channel, metallic_channel;
uniform bool has_normal_moments;
uniform bool has_color;
uniform bool has_color_normal;
uniform bool has_horizon;
uniform bool has_material;
uniform int azimuths;
uniform sampler2D nm0, nm1, nm2, col0, cn0, cn1, cn2, hz0, hz1, hz2, hz3, hz4, mt0, mt1;
uniform bool tone_map;
uniform float exposure;
uniform bool wireframe_tint;
uniform bool has_shadows;
uniform sampler2DShadow shadow_map;  // depth from the light, compared with hardware 2 x 2 filtering
uniform mat4 light_projection;       // world to the shadow map's clip space (orthographic)
uniform float shadow_bias;           // in the map's depth units
uniform float shadow_slope;          // the rise allowed within a footprint, per its width
uniform float horizon_skip;          // the bake's horizon radius in the map's depth units
layout(location = 0) out vec4 out_color;
// 1 where the shading clamped a slope covariance to PSD (a negative eigenvalue beyond
// rounding), else 0: the screenshot counts these pixels (DESIGN 4.5).
layout(location = 1) out float out_clamped;

float srgb(float x) {
  x = clamp(x, 0.0, 1.0);
  return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

// The lit fraction of the pixel's footprint: 4 x 4 strata of the pixel (its derivatives
// in the shadow map's coordinates), each compared at its own depth on the surface's plane
// there (receiver-plane depth), so that a footprint many texels wide is filtered whole.
// The LOD under a pixel is not one plane: the comparison also allows the surface to rise
// towards the light by as much as the footprint is wide (a 45 degree slope within the
// pixel), which the horizon maps' near shadows hold instead.
float castShadow(vec3 s, vec3 ds_dx, vec3 ds_dy, float skip) {
  float bias = shadow_bias + skip + shadow_slope * (length(ds_dx.xy) + length(ds_dy.xy));
  float lit = 0.0;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      vec2 o = (vec2(i, j) + 0.5) / 4.0 - 0.5;
      vec3 p = s + o.x * ds_dx + o.y * ds_dy;
      lit += texture(shadow_map, vec3(p.xy, p.z - bias));
    }
  return lit / 16.0;
}

void main() {
  // Derivatives in uniform control flow, before any branch.
  vec3 s = (light_projection * vec4(v_world, 1.0)).xyz * 0.5 + 0.5;
  vec3 ds_dx = dFdx(s), ds_dy = dFdy(s);
  vec3 v = normalize(eye - v_world);
  vec3 ng = normalize(v_face_normal);
  vec3 g = length(v_normal) > 1e-6 ? normalize(v_normal) : ng;
  if (has_normal_map && v_map_tangent.w != 0.0) {
    // The map's vector in the corner tangents' frame, as FineSurface::shadingNormal.
    vec3 t = v_map_tangent.xyz - g * dot(g, v_map_tangent.xyz);
    if (length(t) > 1e-6) {
      t = normalize(t);
      vec3 b = (v_map_tangent.w < 0.0 ? -1.0 : 1.0) * cross(g, t);
      vec3 m = texture(normal_texture, vec2(v_uv.x, 1.0 - v_uv.y)).xyz;
      vec3 turned = normal_scale * m.x * t + normal_scale * m.y * b + m.z * g;
      if (length(turned) > 1e-6) g = normalize(turned);
    }
  }
  bool back = dot(ng, v) < 0.0;
  if (back) { ng = -ng; g = -g; }
  vec3 radiance = vec3(0.0);
  int clamped = 0;
  // Where the horizon maps shade, they hold the near shadows (CastShadowOptions): no face
  // test, and the LOD shadows only from beyond the horizon radius.
  bool maps_near = variant >= 4 && has_horizon && horizon_skip > 0.0;
  if (maps_near || dot(ng, light) > 0.0) {
    vec3 coarse_color = has_colors ? v_color : has_base_texture ? texture(base_texture, vec2(v_uv.x, 1.0 - v_uv.y)).rgb : base_color;
    Material material = Material(base_color, roughness, metallic);
    vec2 map_uv = vec2(v_uv.x, 1.0 - v_uv.y);
    if (has_roughness_map)
      material.roughness = clamp(material.roughness * texture(roughness_texture, map_uv)[roughness_channel], kMinRoughness, 1.0);
    if (has_metallic_map)
      material.metallic = clamp(material.metallic * texture(metallic_texture, map_uv)[metallic_channel], 0.0, 1.0);
    Footprint f;
    f.coverage = 0.0;
    f.has_normals = false; f.has_color = false; f.has_color_normal = false; f.has_horizon = false;
    f.mean_normal = g; f.second_moment = mat3(1.0); f.color = vec3(0.0); f.color_normal = mat3(0.0); f.azimuths = 0;
    for (int i = 0; i < kMaxAzimuths; ++i) f.horizon[i] = vec2(0.0);
    f.has_material = false; f.alpha2 = 0.0; f.alpha4 = 0.0; f.alpha6 = 0.0; f.metallic = 0.0; f.metallic_albedo = vec3(0.0);
    bool used_nm = variant >= 1 && has_normal_moments, used_col = variant >= 1 && has_color;
    bool used_cn = variant == 5 && has_color_normal, used_hz = variant >= 4 && has_horizon;
    bool used_mt = variant >= 1 && has_material;
    if (!back && (used_nm || used_col || used_cn || used_hz || used_mt)) {
      vec2 t = vec2(v_uv.x, 1.0 - v_uv.y);
      float coverage = 0.0;
      vec4 a, b, c;
      if (used_nm) {
        a = texture(nm0, t); b = texture(nm1, t); c = texture(nm2, t);
        f.mean_normal = a.yzw;
        f.second_moment = mat3(b.x, b.w, c.x, b.w, b.y, c.y, c.x, c.y, b.z);
        f.has_normals = true;
      }
      if (used_col) {
        a = texture(col0, t);
        f.color = a.yzw;
        f.has_color = true;
      }
      if (used_cn) {
        a = texture(cn0, t); b = texture(cn1, t); c = texture(cn2, t);
        f.color_normal = mat3(a.yzw, b.xyz, vec3(b.w, c.x, c.y));
        f.has_color_normal = true;
      }
      if (used_hz) {
        float h[20];
        vec4 t0 = texture(hz0, t), t1 = texture(hz1, t), t2 = texture(hz2, t), t3 = texture(hz3, t), t4 = texture(hz4, t);
        h[0] = t0.x; h[1] = t0.y; h[2] = t0.z; h[3] = t0.w; h[4] = t1.x; h[5] = t1.y; h[6] = t1.z; h[7] = t1.w;
        h[8] = t2.x; h[9] = t2.y; h[10] = t2.z; h[11] = t2.w; h[12] = t3.x; h[13] = t3.y; h[14] = t3.z; h[15] = t3.w;
        h[16] = t4.x; h[17] = t4.y; h[18] = t4.z; h[19] = t4.w;
        f.azimuths = azimuths;
        for (int i = 0; i < kMaxAzimuths; ++i) f.horizon[i] = vec2(h[1 + 2 * i], h[2 + 2 * i]);
        f.has_horizon = true;
      }
      if (used_mt) {
        a = texture(mt0, t); b = texture(mt1, t);
        f.alpha2 = a.y; f.alpha4 = a.z; f.alpha6 = a.w; f.metallic = b.x; f.metallic_albedo = b.yzw;
        f.has_material = true;
      }
      // As on the CPU, every map the LOD has is read, and the last one's coverage counts.
      coverage = has_material ? texture(mt0, t).x : has_horizon ? texture(hz0, t).x : has_color_normal ? texture(cn0, t).x
                 : has_color ? texture(col0, t).x : texture(nm0, t).x;
      if (coverage >= kMinCoverage) {
        float inv = 1.0 / coverage;
        f.coverage = coverage;
        f.mean_normal *= used_nm ? inv : 1.0;
        if (used_nm) f.second_moment *= inv;
        f.color *= inv;
        f.color_normal *= inv;
        for (int i = 0; i < kMaxAzimuths; ++i) f.horizon[i] *= inv;
        f.alpha2 *= inv; f.alpha4 *= inv; f.alpha6 *= inv; f.metallic *= inv; f.metallic_albedo *= inv;
      }
    }
    radiance = shadeVariant(variant, f, material, g, v_tangent, coarse_color, light, v, clamped);
    if (has_shadows) radiance *= castShadow(s, ds_dx, ds_dy, maps_near ? horizon_skip : 0.0);
  }
  if (wireframe_tint) {  // a line shows the tint, not the shading
    radiance = vec3(0.9, 0.9, 0.2) / max(exposure, 1e-6);
    clamped = 0;
  }
  out_color = tone_map ? vec4(srgb(radiance.r * exposure), srgb(radiance.g * exposure), srgb(radiance.b * exposure), 1.0)
                       : vec4(radiance, 1.0);
  out_clamped = clamped > 0 ? 1.0 : 0.0;
}
