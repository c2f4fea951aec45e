#include "prefilter/variants.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/packing.hpp>

#include "prefilter/brdf.h"
#include "prefilter/storage.h"
#include "tests/prefilter/oracle_surfaces.h"

namespace aplod {
namespace {

using std::numbers::pi;

const CoarsePoint kCoarse{Frame{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, glm::dvec3(0.5)};

template <class Engine>
glm::dvec3 randomUnit(Engine& rng) {
  std::normal_distribution<double> g;
  return glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
}

// One footprint from explicit samples (normal, colour, horizon at 8 azimuths).
Footprint footprint(const std::vector<std::pair<glm::dvec3, glm::dvec3>>& samples, double horizon = -pi / 2) {
  MomentAccumulator acc(8);
  const std::vector<double> h(8, horizon);
  for (const auto& [n, k] : samples) acc.addCovered(n, k, h.data());
  return normalizeMoments(acc.result(), MapSet{});
}

bool finiteNonNegative(glm::dvec3 c) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(c[i]) || c[i] < 0) return false;
  return true;
}

// Variance -> 0: a patch whose every sample has the same normal and colour is the base
// material with that normal, for every variant and every direction, mirror-like included.
TEST(Variants, UniformPatchIsTheBaseMaterial) {
  std::mt19937 rng(1);
  for (int i = 0; i < 3000; ++i) {
    glm::dvec3 n = randomUnit(rng);
    if (n.z < 0.2) n = glm::normalize(glm::dvec3(n.x, n.y, 0.2 + std::abs(n.z)));
    const glm::dvec3 k(0.2, 0.5, 0.9), l = randomUnit(rng), v = randomUnit(rng);
    Material m;
    m.roughness = static_cast<float>(i % 3 == 0 ? 0.01 : 0.05 + 0.9 * (i % 17) / 17.0);
    m.metallic = i % 4 == 0 ? 1.0f : 0.0f;
    const Footprint f = footprint({{n, k}, {n, k}, {n, k}});
    const glm::dvec3 expected = shadeBaseMaterial(n, l, v, k, m);
    for (Variant variant :
         {Variant::NormalMap, Variant::Toksvig, Variant::Moments, Variant::MomentsHorizon, Variant::Full}) {
      const glm::dvec3 got = shadeVariant(variant, f, m, kCoarse, l, v);
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(got[c], expected[c], 1e-7 * (1 + expected[c]))
            << variantId(variant) << " sample " << i;  // rounding of Sigma ~ 1e-17
    }
  }
}

// The survey's example (S8.1.2): two equal halves, k = 0.1 where n.l = 0.1 and k = 0.9
// where n.l = 0.9, vertical light and view. The diffuse is 0.41 with the correlation and
// 0.25 without (per unit (1 - F) / pi); the Gaussian clamp lifts the uncorrelated value a
// little (the half with n.l = 0.1 is near the clamp), the correlated one barely.
TEST(Variants, SurveyTwoToneExample) {
  const glm::dvec3 l(0, 0, 1), v(0, 0, 1);
  const glm::dvec3 dark_n(std::sqrt(1 - 0.01), 0, 0.1), bright_n(-std::sqrt(1 - 0.81), 0, 0.9);
  const Footprint f = footprint({{dark_n, glm::dvec3(0.1)}, {bright_n, glm::dvec3(0.9)}});
  Material m;
  m.roughness = 1.0f;
  const double unit = (1 - 0.04) / pi;  // (1 - F(v.h = 1)) / pi
  auto diffuse = [&](Variant variant) {
    Footprint black = f;
    black.color = glm::dvec3(0.0);
    black.color_normal = glm::dmat3(0.0);
    // Subtracting the albedo-free shading removes the specular, which does not depend on k.
    return (shadeVariant(variant, f, m, kCoarse, l, v).x - shadeVariant(variant, black, m, kCoarse, l, v).x) / unit;
  };
  EXPECT_NEAR(diffuse(Variant::Full), 0.41, 0.02 * 0.41);
  EXPECT_NEAR(diffuse(Variant::Moments), 0.25, 0.05 * 0.25);  // 0.26: the clamp of N(0.5, 0.4^2)
  EXPECT_LT(diffuse(Variant::Moments), 0.27);
}

TEST(Variants, HotspotSeesNoShadows) {
  // Half the footprint's horizons at 0.6 rad, half at -0.2: directions at 0.3 rad of
  // elevation are seen by (and light) half of it; with l = v every visible point is lit.
  MomentAccumulator acc(8);
  const std::vector<double> high(8, 0.6), low(8, -0.2);
  for (int i = 0; i < 10; ++i) acc.addCovered(glm::dvec3(0, 0, 1), glm::dvec3(0.5), i % 2 ? high.data() : low.data());
  const Footprint shadowed = normalizeMoments(acc.result(), MapSet{});
  Footprint open = shadowed;
  for (glm::dvec2& h : open.horizon) h = glm::dvec2(-pi / 2, pi * pi / 4);
  const glm::dvec3 w(std::cos(0.3), 0, std::sin(0.3));
  Material m;
  for (Variant variant : {Variant::MomentsHorizon, Variant::Full}) {
    const glm::dvec3 hot = shadeVariant(variant, shadowed, m, kCoarse, w, w),
                     free = shadeVariant(variant, open, m, kCoarse, w, w);
    EXPECT_NEAR(hot.x, free.x, 1e-12) << variantId(variant);
    // Away from the hotspot the shadows show.
    const glm::dvec3 l(-std::cos(0.3), 0, std::sin(0.3));
    EXPECT_LT(shadeVariant(variant, shadowed, m, kCoarse, l, w).x, shadeVariant(variant, open, m, kCoarse, l, w).x);
  }
}

// "V3 no worse than V1 and V2 for bumpy glossy patches": the normal distribution is what
// V3 adds, so it is compared where masking and shadowing are minor (light and view at 30
// degrees of elevation or more; grazing directions are V4's).
TEST(Variants, MomentsBeatNormalMapAndToksvigOnBumpyGlossyPatches) {
  const test::OracleCase cases[] = {test::bumpsCase("bumps-10", 10, 1, 0.15),
                                    test::bumpsCase("bumps-25", 25, 1, 0.15),
                                    test::bumpsCase("bumps-25-fine", 25, 4, 0.15),
                                    test::sineCase("sine-30", 30, 0.15, false),
                                    test::sineCase("ridges-25", 25, 0.15, true),
                                    test::cylindersCase(0.15),
                                    test::sphereCapCase(30, 0.15)};
  std::vector<glm::dvec3> dirs;
  for (const glm::dvec3& d : test::oracleDirections())
    if (d.z >= std::sin(pi / 6) - 1e-9) dirs.push_back(d);
  for (const test::OracleCase& c : cases) {
    const std::vector<glm::dvec3> ref = test::footprintReferences(c, dirs);
    const Footprint f = test::footprintOf(c);
    const CoarsePoint coarse{kCoarse.frame, f.color};
    double floor = 0;
    for (const glm::dvec3& r : ref) floor += 0.1 * r.x / ref.size();
    auto meanError = [&](Variant variant) {
      double sum = 0;
      for (size_t i = 0; i < dirs.size(); ++i)
        for (size_t j = 0; j < dirs.size(); ++j) {
          const double r = ref[i * dirs.size() + j].x,
                       got = shadeVariant(variant, f, c.material, coarse, dirs[i], dirs[j]).x;
          sum += std::abs(got - r) / std::max(r, floor);
        }
      return sum / double(dirs.size() * dirs.size());
    };
    const double v1 = meanError(Variant::NormalMap), v2 = meanError(Variant::Toksvig), v3 = meanError(Variant::Moments);
    std::printf("%-14s V1 %.3f  V2 %.3f  V3 %.3f (light and view at 30 degrees or more)\n", c.name.c_str(), v1, v2, v3);
    EXPECT_LE(v3, v1) << c.name;
    EXPECT_LE(v3, v2) << c.name;
  }
}

// ---- Numerical stability (DESIGN 4.5) --------------------------------------------------

TEST(VariantsStability, NoMeanDirection) {
  // Normals all over the sphere (a whole small sphere inside one texel): |E[n]| ~ 0, and
  // the mean direction is sampling noise.
  std::mt19937 rng(2);
  std::vector<std::pair<glm::dvec3, glm::dvec3>> samples;
  for (int i = 0; i < 4000; ++i) samples.push_back({randomUnit(rng), glm::dvec3(0.5)});
  const Footprint f = footprint(samples);
  EXPECT_LT(glm::length(f.mean_normal), 0.05);
  Material m;
  double brute_max = 0, v3_max = 0;
  for (int i = 0; i < 200; ++i) {
    const glm::dvec3 l = randomUnit(rng), v = randomUnit(rng);
    glm::dvec3 brute(0.0);  // the uniform average of the base material over the samples
    for (const auto& s : samples) brute += shadeBaseMaterial(s.first, l, v, s.second, m) / double(samples.size());
    for (Variant variant : kVariants)
      ASSERT_TRUE(finiteNonNegative(shadeVariant(variant, f, m, kCoarse, l, v))) << variantId(variant);
    brute_max = std::max(brute_max, brute.x);
    v3_max = std::max(v3_max, shadeVariant(Variant::Moments, f, m, kCoarse, l, v).x);
  }
  // A smooth, diffuse-like lobe: no highlight brighter than the brightest the ball of
  // normals shows (V1's mirror-like lobe about the noise direction would be).
  EXPECT_LT(v3_max, 1.5 * brute_max);
  EXPECT_GT(v3_max, 0.5 * brute_max);
}

TEST(VariantsStability, NonPositiveCovarianceIsClamped) {
  Footprint f = footprint({{glm::normalize(glm::dvec3(0.1, 0, 1)), glm::dvec3(0.5)},
                           {glm::normalize(glm::dvec3(-0.1, 0, 1)), glm::dvec3(0.5)}});
  f.second_moment[0][0] -= 0.05;  // E[n_x^2] below E[n_x]^2: as half-float rounding can leave it
  ShadingStats stats;
  Material m;
  for (Variant variant : kVariants) {
    const glm::dvec3 got =
        shadeVariant(variant, f, m, kCoarse, glm::normalize(glm::dvec3(0.3, 0.1, 1)), glm::dvec3(0, 0, 1), {}, &stats);
    EXPECT_TRUE(finiteNonNegative(got)) << variantId(variant);
  }
  EXPECT_GT(stats.clamped_covariances, 0u);
}

TEST(VariantsStability, ZeroHorizonSpreadIsAStep) {
  Footprint f = footprint({{glm::dvec3(0, 0, 1), glm::dvec3(0.5)}}, 0.25);  // every horizon exactly 0.25 rad
  Material m;
  const glm::dvec3 above(std::cos(0.3), 0, std::sin(0.3)), below(std::cos(0.2), 0, std::sin(0.2));
  const glm::dvec3 view(0, 0, 1);
  EXPECT_GT(shadeVariant(Variant::MomentsHorizon, f, m, kCoarse, above, view).x, 0);
  EXPECT_EQ(shadeVariant(Variant::MomentsHorizon, f, m, kCoarse, below, view).x, 0);
}

TEST(VariantsStability, GrazingAndOppositeDirections) {
  std::mt19937 rng(3);
  std::vector<std::pair<glm::dvec3, glm::dvec3>> samples;
  for (int i = 0; i < 100; ++i)
    samples.push_back({glm::normalize(glm::dvec3(0.3 * randomUnit(rng)) + glm::dvec3(0, 0, 1)), glm::dvec3(0.7)});
  const Footprint f = footprint(samples, 0.1);
  Material m;
  m.roughness = 0.01f;
  const double grazing[] = {0.0, 1e-12, 1e-6, std::cos(89.9 * pi / 180)};
  for (double z : grazing)
    for (double az : {0.0, 1.0, pi}) {
      const glm::dvec3 l = glm::normalize(glm::dvec3(std::cos(az), std::sin(az), z));
      for (const glm::dvec3& v : {l, -l, glm::normalize(glm::dvec3(-l.x, -l.y, z)), glm::dvec3(0, 0, 1)})
        for (Variant variant : kVariants)
          EXPECT_TRUE(finiteNonNegative(shadeVariant(variant, f, m, kCoarse, l, v))) << variantId(variant);
    }
}

TEST(VariantsStability, VanishingCoverageShadesTheCoarseSurface) {
  TexelMoments t(8);
  t.coverage = 1e-300;
  t.n = glm::dvec3(0, 1e-300, 0);
  const Footprint f = normalizeMoments(t, MapSet{});
  Material m;
  const glm::dvec3 l = glm::normalize(glm::dvec3(1, 0, 1)), v(0, 0, 1);
  for (Variant variant : kVariants)
    EXPECT_EQ(shadeVariant(variant, f, m, kCoarse, l, v), shadeVariant(Variant::Coarse, f, m, kCoarse, l, v))
        << variantId(variant);
}

// ---- Fuzzing the math -------------------------------------------------------------------

// A million random and adversarial footprints through every variant: zero and tiny
// coverage, |E[n]| from 0 to beyond 1 (rounding), second moments that are not positive
// semi-definite, colours at and past their range, horizons anywhere in [-pi, pi] with any
// "variance", extreme roughness and metalness, and directions up to opposite.
TEST(VariantsFuzz, MillionTexelsNeverNaNNorNegative) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1), s(-1, 1);
  auto extreme = [&]() {
    const double pick = u(rng);
    return pick < 0.1    ? 0.0
           : pick < 0.2  ? 1e-300 * s(rng)
           : pick < 0.3  ? 1e-9 * s(rng)
           : pick < 0.35 ? 10 * s(rng)
                         : s(rng);
  };
  size_t bad = 0;
  for (int i = 0; i < 1000000; ++i) {
    TexelMoments t(8);
    t.coverage = u(rng) < 0.1 ? (u(rng) < 0.5 ? 0.0 : 1e-7) : u(rng);
    t.n = t.coverage * glm::dvec3(extreme(), extreme(), extreme());
    t.nn = {t.coverage * std::abs(extreme()), t.coverage * std::abs(extreme()), t.coverage * std::abs(extreme()),
            t.coverage * extreme(),           t.coverage * extreme(),           t.coverage * extreme()};
    t.k = t.coverage * glm::dvec3(u(rng) * 1.1, u(rng), u(rng) < 0.1 ? 0.0 : u(rng));
    for (int c = 0; c < 3; ++c) t.kn[c] = t.coverage * glm::dvec3(extreme(), extreme(), extreme());
    for (int a = 0; a < 8; ++a) {
      t.horizon[2 * a] = t.coverage * pi * s(rng);
      t.horizon[2 * a + 1] = t.coverage * (u(rng) < 0.2 ? 0.0 : 12 * u(rng));
    }
    const Footprint f = normalizeMoments(t, MapSet{});
    Material m;
    m.roughness = static_cast<float>(u(rng) < 0.2 ? 0.01 : u(rng));
    m.metallic = static_cast<float>(u(rng) < 0.3 ? 1.0 : u(rng));
    m.base_color = glm::vec3(u(rng), u(rng), u(rng));
    const glm::dvec3 l = randomUnit(rng);
    const glm::dvec3 v = u(rng) < 0.1 ? -l : u(rng) < 0.1 ? l : randomUnit(rng);
    const CoarsePoint coarse{frameAbout(glm::normalize(glm::dvec3(s(rng), s(rng), 1)), glm::dvec3(1, 0, 0)),
                             glm::dvec3(u(rng))};
    for (Variant variant : kVariants) {
      const glm::dvec3 c = shadeVariant(variant, f, m, coarse, l, v);
      if (!finiteNonNegative(c) && ++bad <= 5)
        ADD_FAILURE() << "texel " << i << " " << variantId(variant) << ": " << c.x << " " << c.y << " " << c.z;
    }
  }
  EXPECT_EQ(bad, 0u);
}

// ---- Stored precision against float -----------------------------------------------------

// Some of a map's stored channels (prefilter/storage.h: the normal moments as their
// covariance about E[n]) at a precision (8 bits or half, as prefilter/storage.h's quantize
// keeps them) instead of float: the change of the shading over the direction grid, as the
// RMS of the change over the RMS of the shading (the sweep's relative RMSE over a frame) and
// as the worst relative change of one direction pair (for the record: it is dominated by
// pairs near black). The baseline is the same map stored in float. The samples may be turned
// by `tilt` radians about y, coarse frame and directions with them: world-frame normals of a
// coarse surface that is not axis-aligned; and a share `missing` of the texel's samples may
// miss the surface, as at a chart's border: premultiplied channels below coverage 1, where an
// 8-bit step is larger against the value.
struct StorageChange {
  double rms = 0, worst = 0;
};

StorageChange storageChange(const test::OracleCase& c, MapKind kind, const std::vector<Precision>& precision,
                            Variant variant, double tilt = 0, double missing = 0) {
  const glm::dmat3 r(std::cos(tilt), 0, -std::sin(tilt), 0, 1, 0, std::sin(tilt), 0, std::cos(tilt));
  MomentAccumulator acc(8);
  // Two materials in a checkerboard of the samples (the case's and one 2.5x rougher; half
  // of them metal), so that the material map's channels carry a footprint's mixture.
  for (size_t i = 0; i < c.samples.size(); ++i) {
    const test::OracleSample& s = c.samples[i];
    const double roughness = std::min(1.0, (i % 2 ? 2.5 : 1.0) * c.material.roughness);
    acc.addCovered(r * s.n, s.k, s.horizon.data(), std::pow(roughness, 4), (i / 2) % 2 ? 1.0 : 0.0);
    if (static_cast<double>(i % 100) < 100 * missing) acc.addUncovered();
  }
  const TexelMoments exact = acc.result();
  TexelMoments as_float = exact, as_stored = exact;
  for (MapKind k : kMapKinds) {
    std::vector<float> channels(channelCount(k, 8));
    exact.writeChannels(k, channels.data());
    // As the file holds it, in float (the baseline) and with its channels at `precision`.
    const bool encoded = k == MapKind::NormalMoments;
    std::vector<float> stored = channels, linear = channels;
    if (encoded) encodeNormalMoments(channels.data(), stored.data());
    if (encoded) decodeNormalMoments(stored.data(), linear.data());
    as_float.readChannels(k, linear.data());
    if (k == kind) {
      for (size_t i = 0; i < stored.size(); ++i) stored[i] = quantize(precision[i], stored[i]);
      if (encoded) {
        decodeNormalMoments(stored.data(), linear.data());
      } else {
        linear = stored;
      }
    }
    as_stored.readChannels(k, linear.data());
  }
  // Every map's coverage is the same half value (storage.h), whichever the reader takes last,
  // and the same the normal moments' encoding used; the float baseline's too.
  as_stored.coverage = as_float.coverage = quantize(Precision::Half, static_cast<float>(exact.coverage));
  const Footprint ff = normalizeMoments(as_float, MapSet{}), fs = normalizeMoments(as_stored, MapSet{});
  const CoarsePoint coarse{Frame{r * kCoarse.frame.t, r * kCoarse.frame.b, r * kCoarse.frame.n}, ff.color};
  StorageChange change;
  double d2 = 0, a2 = 0;
  const auto dirs = test::oracleDirections();
  for (const glm::dvec3& l : dirs)
    for (const glm::dvec3& v : dirs) {
      const double a = shadeVariant(variant, ff, c.material, coarse, r * l, r * v).x;
      const double b = shadeVariant(variant, fs, c.material, coarse, r * l, r * v).x;
      change.worst = std::max(change.worst, std::abs(a - b) / std::max(a, 1e-3));
      d2 += (a - b) * (a - b), a2 += a * a;
    }
  change.rms = a2 > 0 ? std::sqrt(d2 / a2) : 0;
  return change;
}

// `kind`'s stored precision with the channels `channels` at `p` instead.
std::vector<Precision> storedWith(MapKind kind, std::initializer_list<size_t> channels, Precision p) {
  std::vector<Precision> out = storedPrecision(kind, 8);
  for (size_t c : channels) out[c] = p;
  return out;
}

// Decides, per map and channel, the precision a file keeps (prefilter/storage.h): the
// stored precisions may change the shading by at most kHalfTolerance (RMS over the direction
// grid) on glossy and near-mirror patches, axis-aligned or tilted, fully covered and at a
// chart's border; and each channel kept wider is needed: 8 bits for the normal moments' mean
// normal, color_normal's moments and the material map's metalness, half for its moments of
// alpha^2, exceed that somewhere. (The horizon's moments are radians, outside an 8-bit
// channel's range; every map's coverage is half because a reader divides every map by one.) (The sweep checks the
// normal moments' decision on the shared scans: storage.h.)
TEST(VariantsStorage, PrecisionErrorPerMap) {
  const test::OracleCase cases[] = {test::bumpsCase("bumps-2-mirror", 2, 1, 0.03),
                                    test::bumpsCase("bumps-10", 10, 1, 0.15), test::bumpsCase("bumps-25", 25, 1, 0.15),
                                    test::vGrooveCase(0.3), test::twoToneBumpsCase(0.5)};
  const auto variant = [](MapKind kind) { return kind == MapKind::NormalMoments ? Variant::Moments : Variant::Full; };
  struct Wider {
    const char* what;
    MapKind kind;
    std::vector<Precision> precision;
    double worst = 0;
  };
  std::vector<Wider> wider = {
      {"normal_moments' n in snorm8", MapKind::NormalMoments,
       storedWith(MapKind::NormalMoments, {1, 2, 3}, Precision::Snorm8)},
      {"color_normal's kn in snorm8", MapKind::ColorNormal,
       storedWith(MapKind::ColorNormal, {1, 2, 3, 4, 5, 6, 7, 8, 9}, Precision::Snorm8)},
      {"material's m, mk in unorm8", MapKind::Material, storedWith(MapKind::Material, {4, 5, 6, 7}, Precision::Unorm8)},
      {"material's a2, a4, a6 in half", MapKind::Material, storedWith(MapKind::Material, {1, 2, 3}, Precision::Half)}};
  std::printf(
      "\nshading change, RMS / worst pair, with the channels at the precision storage.h stores them (V5; V3\n"
      "for normal_moments); then the worst RMS of each wider channel set at 8 bits (half for a2, a4, a6)\n");
  std::printf("%-16s %5s %7s %19s %19s %19s %19s %19s\n", "surface", "tilt", "missing", "normal_moments", "color",
              "color_normal", "horizon", "material");
  std::array<double, kMapKindCount> worst{};
  for (const test::OracleCase& c : cases)
    for (double tilt_deg : {0.0, 40.0})
      for (double missing : {0.0, 0.3, 0.9}) {
        const double tilt = tilt_deg * pi / 180;
        std::printf("%-16s %5.0f %7.1f", c.name.c_str(), tilt_deg, missing);
        for (MapKind kind : kMapKinds) {
          const StorageChange e = storageChange(c, kind, storedPrecision(kind, 8), variant(kind), tilt, missing);
          worst[static_cast<size_t>(kind)] = std::max(worst[static_cast<size_t>(kind)], e.rms);
          std::printf("  %8.2e/%8.2e", e.rms, e.worst);
        }
        std::printf("\n");
        for (Wider& w : wider)
          w.worst = std::max(w.worst, storageChange(c, w.kind, w.precision, variant(w.kind), tilt, missing).rms);
      }
  for (const Wider& w : wider) std::printf("%-32s %8.2e\n", w.what, w.worst);
  for (MapKind kind : kMapKinds) EXPECT_LE(worst[static_cast<size_t>(kind)], kHalfTolerance) << mapName(kind);
  for (const Wider& w : wider) EXPECT_GT(w.worst, kHalfTolerance) << w.what << ": the narrower precision is enough";
}

}  // namespace
}  // namespace aplod
