// The shading variants of prefilter/ in GLSL 3.30: a line-by-line port of
// prefilter/variants.cpp (shadeVariant with the default ShadingOptions), brdf.cpp, ggx.cpp,
// horizon.cpp and gaussian.h, in the same order. A change to one must be made to the other;
// tests/viewer/shader_variants_test.cpp compares the two case by case to float precision,
// view_renderer_test.cpp the renders. Where float needs another form of the same formula
// (a cancellation, a built-in without stated precision) the comment says so.

const float PI = 3.14159265358979;
const float kMinCoverage = 1e-6;
const float kMinMeanLength = 1e-6;
const float kMinRoughness = 0.01;
const int kMaxAzimuths = 8;
const float kClampedEigenvalue = 1e-6;

// gaussian.h
float normalPdf(float x) { return exp(-0.5 * x * x) / sqrt(2.0 * PI); }
// Phi(x) = erfc(-x / sqrt 2) / 2; GLSL has no erfc: Numerical Recipes' erfcc (Press et al.,
// 2nd ed., 6.2, Chebyshev fit), relative error below 1.2e-7 everywhere, so that the tails
// (back-lit diffuse, deep horizons) keep float precision (Abramowitz-Stegun 7.1.26 is
// within 1.5e-7 absolute but 1% off at erfc(6)).
float erfcApprox(float x) {
  float z = abs(x), t = 1.0 / (1.0 + 0.5 * z);
  float p = 0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)));
  p = -1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 + t * (-0.18628806 + t * p))));
  float y = t * exp(-z * z + p);
  return x >= 0.0 ? y : 2.0 - y;
}
float normalCdf(float x) { return 0.5 * erfcApprox(-x / sqrt(2.0)); }
float clampedGaussianMean(float mean, float sigma) {
  if (!(sigma > 1e-6 * (1.0 + abs(mean)))) return mean > 0.0 ? mean : 0.0;
  float z = mean / sigma;
  return mean * normalCdf(z) + sigma * normalPdf(z);
}

// ggx.cpp
// Its d = (n.h)^2 (a^2 - 1) + 1 loses 1 - (n.h)^2 to float rounding near the mirror
// direction (0.25% at roughness 0.05, d = 0 and D infinite at 0.01); for unit n and h it is
// |n x h|^2 + (n.h)^2 a^2 (Lagrange's identity), which keeps float precision (Filament's D_GGX).
float ggxD(vec3 n, vec3 h, float alpha) {
  float n_dot_h = dot(n, h);
  if (n_dot_h <= 0.0) return 0.0;
  vec3 n_x_h = cross(n, h);
  float a2 = alpha * alpha, d = dot(n_x_h, n_x_h) + n_dot_h * n_dot_h * a2;
  return a2 / (PI * d * d);
}
float ggxVisibility(float n_dot_l, float n_dot_v, float alpha) {
  float a2 = alpha * alpha;
  float ggx_v = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
  float ggx_l = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
  float s = ggx_v + ggx_l;
  return s > 0.0 ? 0.5 / s : 0.0;
}
struct AnisotropicGgx { vec3 t, b, m; mat2 a2; };
float anisoD(AnisotropicGgx g, vec3 h) {
  float hm = dot(h, g.m);
  if (hm <= 0.0) return 0.0;
  vec2 s = vec2(dot(h, g.t), dot(h, g.b)) / hm;
  float det = determinant(g.a2);
  if (!(det > 0.0)) return 0.0;
  float q = 1.0 + dot(s, inverse(g.a2) * s);
  float hm2 = hm * hm;
  return 1.0 / (PI * sqrt(det) * hm2 * hm2 * q * q);
}
float anisoLambda(AnisotropicGgx g, vec3 w) {
  float wm = dot(w, g.m);
  vec2 ws = vec2(dot(w, g.t), dot(w, g.b));
  float x = dot(ws, g.a2 * ws) / max(wm * wm, 1e-30);
  return 0.5 * (-1.0 + sqrt(1.0 + x));
}
float anisoVisibility(AnisotropicGgx g, vec3 l, vec3 v) {
  float ml = min(dot(g.m, l), 1.0);
  if (!(ml > 0.0)) return 0.0;
  float mv = clamp(dot(g.m, v), 0.0, 1.0);
  vec2 vs = vec2(dot(v, g.t), dot(v, g.b));
  if (dot(g.m, v) <= 0.0) {
    float len = length(vs);
    vs = len > 0.0 ? vs / len : vec2(1.0, 0.0);
  }
  float qv = dot(vs, g.a2 * vs);
  float denominator = 4.0 * ml * (mv * (1.0 + anisoLambda(g, l)) + 0.5 * (sqrt(mv * mv + qv) - mv));
  return denominator > 0.0 ? 1.0 / denominator : 0.0;
}
vec3 schlickFresnel(vec3 f0, float v_dot_h) {
  float x = 1.0 - clamp(v_dot_h, 0.0, 1.0), x2 = x * x;
  return f0 + (vec3(1.0) - f0) * (x2 * x2 * x);
}

// brdf.cpp
struct Material { vec3 base_color; float roughness; float metallic; };
vec3 halfVector(vec3 l, vec3 v) {
  vec3 s = l + v;
  float len = length(s);
  return len > 1e-6 ? s / len : vec3(0.0);
}
float materialAlpha(Material m) { float r = clamp(m.roughness, kMinRoughness, 1.0); return r * r; }
void mixedBrdfWeights(vec3 l, vec3 v, vec3 albedo, float metallic, vec3 metallic_albedo, out vec3 diffuse,
                      out vec3 specular) {
  float v_dot_h = max(dot(v, halfVector(l, v)), 0.0);
  vec3 f_dielectric = schlickFresnel(vec3(0.04), v_dot_h), s = schlickFresnel(vec3(0.0), v_dot_h);
  diffuse = (vec3(1.0) - f_dielectric) * max(albedo - metallic_albedo, vec3(0.0)) / PI;
  specular = (1.0 - metallic) * f_dielectric + metallic * s + metallic_albedo * (vec3(1.0) - s);
}
void brdfWeights(vec3 l, vec3 v, vec3 albedo, Material m, out vec3 diffuse, out vec3 specular) {
  float metal = clamp(m.metallic, 0.0, 1.0);
  mixedBrdfWeights(l, v, albedo, metal, metal * albedo, diffuse, specular);
}
vec3 shadeWeights(vec3 n, vec3 l, vec3 v, vec3 diffuse, vec3 specular, float alpha) {
  float n_dot_l = dot(n, l);
  if (!(n_dot_l > 0.0)) return vec3(0.0);
  float n_dot_v = clamp(dot(n, v), 0.0, 1.0);
  vec3 h = halfVector(l, v);
  float s = ggxD(n, h, alpha) * ggxVisibility(min(n_dot_l, 1.0), n_dot_v, alpha);
  return (diffuse + specular * s) * min(n_dot_l, 1.0);
}
vec3 shadeBaseMaterial(vec3 n, vec3 l, vec3 v, vec3 albedo, Material m, float alpha) {
  if (!(dot(n, l) > 0.0)) return vec3(0.0);
  vec3 diffuse, specular;
  brdfWeights(l, v, albedo, m, diffuse, specular);
  return shadeWeights(n, l, v, diffuse, specular, alpha);
}

// horizon.cpp: moments[i] = (E[theta_i], E[theta_i^2]) for `count` azimuths.
vec2 horizonGaussian(vec2 moments[kMaxAzimuths], int count, float phi) {
  if (count == 0) return vec2(-PI / 2.0, 0.0);
  float u = phi / (2.0 * PI) * float(count), floor_u = floor(u), f = u - floor_u;
  int i0 = ((int(floor_u) % count) + count) % count, i1 = (i0 + 1) % count;
  vec2 m = (1.0 - f) * moments[i0] + f * moments[i1];
  return vec2(m.x, sqrt(max(m.y - m.x * m.x, 0.0)));
}
// std::asin: GLSL's asin has no stated precision, and Mesa's is off by up to 4e-4 rad (0.6%
// of a horizon visibility of spread 0.05 at its mean); Cephes' asinf (Moshier), relative
// error below 2.5e-7 on [-1, 1]: a polynomial in x^2 up to 0.5, asin x = pi/2 - 2 asin
// sqrt((1 - x) / 2) beyond.
float preciseAsin(float x) {
  float a = abs(x), y = a > 0.5 ? sqrt(0.5 * (1.0 - a)) : a, z = y * y;
  float p = ((((4.2163199048e-2 * z + 2.4181311049e-2) * z + 4.5470025998e-2) * z + 7.4953002686e-2) * z +
             1.6666752422e-1) * z * y + y;
  if (a > 0.5) p = PI / 2.0 - 2.0 * p;
  return x < 0.0 ? -p : p;
}
// (V, 1 - V): the complement from its own erfc, as float cannot take it from a V near 1
// (1 - 1e-9 rounds to 1) and bidirectionalVisibility divides it by a V_v that may be 1e-7.
vec2 visibleFraction(vec2 moments[kMaxAzimuths], int count, vec3 t, vec3 b, vec3 n, vec3 w) {
  if (count == 0) return vec2(1.0, 0.0);
  vec3 local = vec3(dot(w, t), dot(w, b), dot(w, n));
  float elevation = preciseAsin(clamp(local.z, -1.0, 1.0));
  float azimuth = atan(local.y, local.x);
  if (azimuth < 0.0) azimuth += 2.0 * PI;
  vec2 g = horizonGaussian(moments, count, azimuth);
  float d = elevation - g.x;
  if (!(g.y > 1e-6)) return d > 0.0 ? vec2(1.0, 0.0) : d < 0.0 ? vec2(0.0, 1.0) : vec2(0.5);
  return vec2(normalCdf(d / g.y), normalCdf(-d / g.y));
}
// l, v: (V, 1 - V) of each direction.
float bidirectionalVisibility(vec2 l, vec2 v, float l_dot_v) {
  float v_l = clamp(l.x, 0.0, 1.0), v_v = clamp(v.x, 1e-9, 1.0);
  float a = clamp(0.5 * (1.0 + l_dot_v), 0.0, 1.0);
  // v_l + v_v - 1 as the smaller minus the larger's complement: in float the sum rounds
  // near 1 and loses the smaller visibility (0.6% of V4 at a grazing view into grooves).
  float overlap = v_l < v_v ? v_l - v.y : v_v - l.y;
  float both = a * min(v_l, v_v) + (1.0 - a) * max(overlap, 0.0);
  return clamp(both / v_v, 0.0, 1.0);
}

// A filtered, normalized footprint (prefilter's Footprint).
struct Footprint {
  float coverage;
  bool has_normals, has_color, has_color_normal, has_horizon;
  vec3 mean_normal;
  mat3 second_moment;
  vec3 color;
  mat3 color_normal;  // column c: E[k_c n]
  vec2 horizon[kMaxAzimuths];
  int azimuths;
  bool has_material;  // E[alpha^2], E[alpha^4], E[alpha^6], E[m], E[m k]
  float alpha2, alpha4, alpha6, metallic;
  vec3 metallic_albedo;
};

// texel_moments.cpp: texelMaterial.
bool hasMaterialMoments(Footprint f) { return f.coverage >= kMinCoverage && f.has_material && f.alpha2 > 0.0; }
// texel_moments.cpp: baseLobes, the two-node Gauss rule of the moments of alpha^2.
struct BaseLobes { int count; float alpha2[2]; float weight[2]; };
BaseLobes baseLobes(Footprint f, Material base) {
  BaseLobes lobes;
  lobes.count = 1; lobes.alpha2[1] = 0.0; lobes.weight[0] = 1.0; lobes.weight[1] = 0.0;
  float lowest = pow(kMinRoughness, 4.0);
  if (!hasMaterialMoments(f)) {
    lobes.alpha2[0] = pow(clamp(base.roughness, kMinRoughness, 1.0), 4.0);
    return lobes;
  }
  float m1 = clamp(f.alpha2, lowest, 1.0), m2 = f.alpha4, m3 = f.alpha6;
  float variance = m2 - m1 * m1;
  lobes.alpha2[0] = m1;
  if (!(variance > 1e-6 * m1 * m1)) return lobes;
  float c1 = (m1 * m2 - m3) / variance, c0 = -m2 - c1 * m1;
  float root = sqrt(max(c1 * c1 - 4.0 * c0, 0.0));
  float low = clamp(0.5 * (-c1 - root), lowest, 1.0), high = clamp(0.5 * (-c1 + root), lowest, 1.0);
  if (!(high > low)) return lobes;
  float w_high = clamp((m1 - low) / (high - low), 0.0, 1.0);
  lobes.count = 2;
  lobes.alpha2[0] = low; lobes.alpha2[1] = high;
  lobes.weight[0] = 1.0 - w_high; lobes.weight[1] = w_high;
  return lobes;
}
Material texelMaterial(Footprint f, Material base) {
  if (!hasMaterialMoments(f)) return base;
  return Material(base.base_color, clamp(pow(max(f.alpha2, 0.0), 0.25), kMinRoughness, 1.0), clamp(f.metallic, 0.0, 1.0));
}

float toksvigAlpha(float alpha, float r) {
  r = clamp(r, 1e-12, 1.0);
  float sigma2 = (1.0 - r) / r, s = 2.0 / (alpha * alpha) - 2.0, s_wide = s / (1.0 + s * sigma2);
  return min(sqrt(2.0 / (s_wide + 2.0)), 1.0);
}
// clamped: ShadingStats::clamped_covariances.
mat2 clampToPsd(mat2 s, inout int clamped) {
  float a = s[0][0], b = s[1][0], d = s[1][1];
  float mean = 0.5 * (a + d), radius = sqrt(0.25 * (a - d) * (a - d) + b * b);
  float l1 = mean + radius, l2 = mean - radius;
  if (l2 >= 0.0) return s;
  // Float rounding leaves a flat footprint (covariance 0) eigenvalues down to about -1e-7;
  // below -kClampedEigenvalue means real cancellation.
  if (l2 < -kClampedEigenvalue) ++clamped;
  if (l1 <= 0.0) return mat2(0.0);
  vec2 e = abs(b) > 1e-30 ? vec2(b, l1 - a) : (a >= d ? vec2(1.0, 0.0) : vec2(0.0, 1.0));
  e = normalize(e);
  return l1 * outerProduct(e, e);
}
// frame.h: frameAbout(n, hint) (Duff et al. where the hint is parallel to n).
void frameAbout(vec3 n, vec3 hint, out vec3 t, out vec3 b) {
  t = hint - dot(hint, n) * n;
  float len = length(t);
  if (len > 1e-6) {
    t /= len;
  } else {
    float sign_z = n.z >= 0.0 ? 1.0 : -1.0, a = -1.0 / (sign_z + n.z), c = n.x * n.y * a;
    t = vec3(1.0 + sign_z * n.x * n.x * a, sign_z * c, -sign_z * n.x);
  }
  b = cross(n, t);
}

// viewWeightedShift in prefilter/variants.cpp.
float viewWeightedShift(vec3 mu, mat3 weighted, mat3 spread, vec3 g, vec3 l, vec3 v) {
  float mu_g = dot(mu, g);
  if (!(mu_g >= 0.1)) return 0.0;
  vec3 v_t = v - dot(v, g) * g;
  float mean_y = dot(v, g) + dot(mu, v_t) / mu_g;
  float sigma_y = sqrt(max(dot(v_t, spread * v_t), 0.0)) / mu_g;
  float seen = clampedGaussianMean(mean_y, sigma_y);
  if (!(seen > 1e-9 && sigma_y > 1e-12)) return 0.0;
  return dot(l, weighted * v_t) / mu_g * normalCdf(mean_y / sigma_y) / seen;
}


// shadeVariant's diffuseCosine in prefilter/variants.cpp: the clamped Gaussian mean of n.l,
// with horizons times the cast-shadow part V / P(n.l > 0) only. float: the point-mass test
// is 1e-6 relative where double uses 1e-12.
float diffuseCosine(float mean, float spread, bool horizon, float visibility) {
  float clamped = clampedGaussianMean(mean, spread);
  if (!horizon) return clamped;
  float facing = spread > 1e-6 * (1.0 + abs(mean)) ? normalCdf(mean / spread) : (mean > 0.0 ? 1.0 : 0.0);
  return facing > 0.0 ? clamped * min(1.0, visibility / facing) : 0.0;
}

// ShadingOptions::Lobe::Quadrature: quadratureLobe in prefilter/variants.cpp, the slope
// covariance s given (the CPU's WidenedLobe::slopes). float: the axes' angle is 0 where s
// is isotropic (GLSL's atan(0, 0) is undefined).
const float kQuadratureShare = 0.2;
float widenedLobeValue(AnisotropicGgx wide, vec3 l, vec3 v, vec3 h) {
  return anisoD(wide, h) * anisoVisibility(wide, l, v) * max(dot(wide.m, l), 0.0);
}
// slopeNodes in prefilter/variants.cpp: the share and the three-point rule matched to the
// slopes' kurtosis from the normal moments (ShadingOptions::kurtosis_nodes).
struct NodeNormals {
  bool gaussian;
  float share;
  vec3 n[9];
  float w[9];
};

// nodeNormals in prefilter/variants.cpp, the slope covariance s given.
NodeNormals nodeNormals(AnisotropicGgx wide, mat2 s, mat3 sigma) {
  NodeNormals result;
  result.gaussian = true;
  result.share = kQuadratureShare;
  float k_p = 3.0;
  float sa = dot(wide.t, sigma * wide.t), sb = dot(wide.t, sigma * wide.b), sd = dot(wide.b, sigma * wide.b);
  float squares = sa * sa + 2.0 * sb * sb + sd * sd;
  if (squares >= 1e-3) {
    float along_m = max(dot(wide.m, sigma * wide.m), 0.0);
    float measured = clamp(1.0 + 4.0 * along_m / squares, 1.0, 3.0);
    float k = 3.0 - 2.0 * clamp((3.0 - measured - 0.5) / 1.5, 0.0, 1.0);  // kKurtosisMargin 0.5
    if (k < 3.0) {
      result.gaussian = false;
      result.share = max(kQuadratureShare, sqrt((3.0 - k) / 2.0));
      k_p = max(3.0 - (3.0 - k) / (result.share * result.share), 1.0);
    }
  }
  float nodes[3] = float[3](-sqrt(k_p), 0.0, sqrt(k_p));
  float weights[3] = float[3](0.5 / k_p, 1.0 - 1.0 / k_p, 0.5 / k_p);
  float a = s[0][0], b = s[1][0], d = s[1][1];
  float mean = 0.5 * (a + d), half_spread = sqrt(max(0.25 * (a - d) * (a - d) + b * b, 0.0));
  float l1 = max(mean + half_spread, 0.0), l2 = max(mean - half_spread, 0.0);
  float angle = abs(b) + abs(a - d) > 0.0 ? 0.5 * atan(2.0 * b, a - d) : 0.0;
  vec2 e1 = vec2(cos(angle), sin(angle)), e2 = vec2(-e1.y, e1.x);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      vec2 slope = nodes[i] * sqrt(result.share * l1) * e1 + nodes[j] * sqrt(result.share * l2) * e2;
      result.n[3 * i + j] = normalize(wide.m - slope.x * wide.t - slope.y * wide.b);
      result.w[3 * i + j] = weights[i] * weights[j];
    }
  return result;
}

float quadratureLobe(AnisotropicGgx wide, mat2 s, NodeNormals nodes, vec3 mu, float alpha, vec3 g, vec3 l, vec3 v,
                     vec3 h) {
  if (!(dot(mu, g) >= 0.1)) return widenedLobeValue(wide, l, v, h);
  mat2 node_a2 = alpha * alpha * mat2(1.0) + 2.0 * (1.0 - nodes.share) * s;
  float sum = 0.0, total = 0.0;
  for (int k = 0; k < 9; ++k) {
    vec3 n = nodes.n[k];
    float jacobian = max(dot(n, v), 0.0) / max(dot(n, g), 1e-3);
    float w = nodes.w[k] * jacobian;
    if (!(w > 0.0)) continue;
    total += w;
    vec3 nt, nb;
    frameAbout(n, wide.t, nt, nb);
    AnisotropicGgx lobe = AnisotropicGgx(nt, nb, n, node_a2);
    sum += w * anisoD(lobe, h) * anisoVisibility(lobe, l, v) * max(dot(n, l), 0.0);
  }
  return total > 0.0 ? sum / total : widenedLobeValue(wide, l, v, h);
}

// shadeVariant's diffuse mixture in prefilter/variants.cpp: with horizons, where the
// slopes' kurtosis is below a Gaussian's, n.l as the nodes' offsets along l plus a Gaussian
// of the variance they leave.
struct DiffuseMixture {
  bool on;
  float offsets[9];
  float residual;
};

DiffuseMixture diffuseMixture(bool on, NodeNormals nodes, vec3 l, float sigma_l2) {
  DiffuseMixture m;
  m.on = on;
  m.residual = sqrt(sigma_l2);
  for (int k = 0; k < 9; ++k) m.offsets[k] = 0.0;
  if (!on) return m;
  float centre = 0.0, spread = 0.0;
  for (int k = 0; k < 9; ++k) centre += nodes.w[k] * dot(nodes.n[k], l);
  for (int k = 0; k < 9; ++k) {
    m.offsets[k] = dot(nodes.n[k], l) - centre;
    spread += nodes.w[k] * m.offsets[k] * m.offsets[k];
  }
  if (spread > sigma_l2 && spread > 0.0)
    for (int k = 0; k < 9; ++k) m.offsets[k] *= sqrt(sigma_l2 / spread);
  m.residual = sqrt(max(sigma_l2 - min(spread, sigma_l2), 0.0));
  return m;
}

float gaussianFacing(float mean, float spread) {
  return spread > 1e-6 * (1.0 + abs(mean)) ? normalCdf(mean / spread) : (mean > 0.0 ? 1.0 : 0.0);
}

// diffuseCosine with the mixture (the Gaussian of spread sigma_l where it is off).
float mixtureCosine(DiffuseMixture m, NodeNormals nodes, float mean, float sigma_l, bool horizon, float visibility) {
  if (!m.on) return diffuseCosine(mean, sigma_l, horizon, visibility);
  float clamped = 0.0, facing = 0.0;
  for (int k = 0; k < 9; ++k) {
    clamped += nodes.w[k] * clampedGaussianMean(mean + m.offsets[k], m.residual);
    facing += nodes.w[k] * gaussianFacing(mean + m.offsets[k], m.residual);
  }
  if (!horizon) return clamped;
  return facing > 0.0 ? clamped * min(1.0, visibility / facing) : 0.0;
}

// shadeVariant: g, tangent: the coarse frame (n, t hint); coarse_color: its own colour.
// clamped_covariances: ShadingStats::clamped_covariances, counted up.
vec3 shadeVariant(int variant, Footprint f, Material base, vec3 g, vec3 tangent_hint, vec3 coarse_color, vec3 l,
                  vec3 v, inout int clamped_covariances) {
  vec3 ft, fb;
  frameAbout(g, tangent_hint, ft, fb);
  if (variant == 0 || f.coverage < kMinCoverage)
    return max(shadeBaseMaterial(g, l, v, coarse_color, base, materialAlpha(base)), vec3(0.0));
  Material material = texelMaterial(f, base);
  BaseLobes bases = baseLobes(f, base);
  float alpha = sqrt(bases.alpha2[0]);
  vec3 albedo = f.has_color ? f.color : coarse_color;
  vec3 a_diffuse, a_specular;
  bool mixed = hasMaterialMoments(f);
  if (mixed)
    mixedBrdfWeights(l, v, albedo, f.metallic, f.metallic_albedo, a_diffuse, a_specular);
  else
    brdfWeights(l, v, albedo, material, a_diffuse, a_specular);
  vec3 mu = f.has_normals ? f.mean_normal : g;
  float r = length(mu);
  vec3 m = r > kMinMeanLength ? mu / r : g;
  if (variant == 1 || variant == 2) {
    vec3 sum = vec3(0.0);
    for (int i = 0; i < bases.count; ++i) {
      float a = sqrt(bases.alpha2[i]);
      sum += bases.weight[i] * shadeWeights(m, l, v, a_diffuse, a_specular,
                                            variant == 1 ? a : toksvigAlpha(a, f.has_normals ? r : 1.0));
    }
    return max(sum, vec3(0.0));
  }

  mat3 sigma = f.has_normals ? f.second_moment - outerProduct(mu, mu) : mat3(0.0);
  vec3 lt, lb;
  frameAbout(m, ft, lt, lb);
  // glm::dmat2(c00, c01, c10, c11) is column-major, like GLSL's mat2.
  mat2 s = mat2(dot(lt, sigma * lt), dot(lb, sigma * lt), dot(lt, sigma * lb), dot(lb, sigma * lb));
  s = clampToPsd(s, clamped_covariances);
  s /= max(r * r, 1e-12);  // ShadingOptions::Slopes::ProjectedOverR2
  AnisotropicGgx wide = AnisotropicGgx(lt, lb, m, alpha * alpha * mat2(1.0) + 2.0 * s);
  bool horizon = variant >= 4 && f.has_horizon && f.azimuths > 0;
  float visibility = horizon ? bidirectionalVisibility(visibleFraction(f.horizon, f.azimuths, ft, fb, g, l),
                                                       visibleFraction(f.horizon, f.azimuths, ft, fb, g, v), dot(l, v))
                             : 1.0;
  vec3 h = halfVector(l, v);
  NodeNormals nodes = nodeNormals(wide, s, sigma);
  // HorizonLobe::WidenedG2, Lobe::Quadrature
  float lobe_value = quadratureLobe(wide, s, nodes, mu, alpha, g, l, v, h) * visibility;
  if (bases.count == 2) {
    float alpha_1 = sqrt(bases.alpha2[1]);
    AnisotropicGgx wide_1 = AnisotropicGgx(lt, lb, m, alpha_1 * alpha_1 * mat2(1.0) + 2.0 * s);
    NodeNormals nodes_1 = nodeNormals(wide_1, s, sigma);
    lobe_value = bases.weight[0] * lobe_value +
                 bases.weight[1] * quadratureLobe(wide_1, s, nodes_1, mu, alpha_1, g, l, v, h) * visibility;
  }
  vec3 w_diffuse, w_specular;  // the diffuse per unit albedo, channel by channel
  brdfWeights(l, v, vec3(1.0), material, w_diffuse, w_specular);
  if (mixed)
    for (int c = 0; c < 3; ++c)
      if (albedo[c] > 1e-9) w_diffuse[c] = a_diffuse[c] / albedo[c];
  vec3 radiance = a_specular * lobe_value;

  float sigma_l2 = max(dot(l, sigma * l), 0.0), sigma_l = sqrt(sigma_l2);
  DiffuseMixture mixture = diffuseMixture(horizon && !nodes.gaussian && r > kMinMeanLength, nodes, l, sigma_l2);
  float view_shift = viewWeightedShift(mu, sigma, sigma, g, l, v);  // ShadingOptions::Diffuse::ViewWeighted
  if (variant == 5 && f.has_color_normal && f.has_color) {
    for (int c = 0; c < 3; ++c) {
      float weight = f.color[c];
      float mean_c = weight > 1e-9 ? dot(f.color_normal[c], l) / weight : dot(mu, l);
      radiance[c] += w_diffuse[c] * weight * mixtureCosine(mixture, nodes, mean_c + view_shift, sigma_l, horizon, visibility);
    }
  } else {
    radiance += w_diffuse * albedo * mixtureCosine(mixture, nodes, dot(mu, l) + view_shift, sigma_l, horizon, visibility);
  }
  return max(radiance, vec3(0.0));
}
