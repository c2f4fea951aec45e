// Materials that vary under a footprint (DESIGN 4): the material map's moments E[alpha^2],
// E[m] and E[m k] against the footprint average of the base BRDF (S4) over its samples,
// on flat footprints, where the mixing of materials is all that differs.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "prefilter/brdf.h"
#include "prefilter/texel_moments.h"
#include "prefilter/variants.h"
#include "tests/prefilter/oracle_surfaces.h"

namespace aplod {
namespace {

const CoarsePoint kFlat = [] {
  CoarsePoint c;
  c.frame = frameAbout(glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0));
  c.color = glm::dvec3(0.8);
  return c;
}();

struct Sample {
  glm::dvec3 k;
  Material material;
};

// The footprint a bake stores for equal shares of `samples` on the plane z = 0: every map.
Footprint flatFootprint(const std::vector<Sample>& samples) {
  MomentAccumulator acc;
  std::vector<double> horizon(kDefaultHorizonAzimuths, -1.5);  // nothing above the plane
  for (const Sample& s : samples) {
    const double alpha = materialAlpha(s.material);
    acc.addCovered(glm::dvec3(0, 0, 1), s.k, horizon.data(), alpha * alpha, s.material.metallic);
  }
  return normalizeMoments(acc.result(), MapSet{});
}

// The footprint average of the base material (S4) over the samples: on a plane their mean.
glm::dvec3 exactMixture(const std::vector<Sample>& samples, glm::dvec3 l, glm::dvec3 v) {
  glm::dvec3 sum(0.0);
  for (const Sample& s : samples) sum += shadeBaseMaterial(glm::dvec3(0, 0, 1), l, v, s.k, s.material);
  return sum / double(samples.size());
}

// RMS of (shade - exact) over the RMS of exact, over every light and view of the oracle grid.
template <class Shade>
double relativeRms(const std::vector<Sample>& samples, Shade&& shade) {
  const std::vector<glm::dvec3> dirs = test::oracleDirections();
  double diff2 = 0, ref2 = 0;
  for (const glm::dvec3& l : dirs)
    for (const glm::dvec3& v : dirs) {
      const glm::dvec3 want = exactMixture(samples, l, v), got = shade(l, v);
      diff2 += glm::dot(got - want, got - want);
      ref2 += glm::dot(want, want);
    }
  return std::sqrt(diff2 / ref2);
}

Material material(float roughness, float metallic) {
  Material m;
  m.roughness = roughness, m.metallic = metallic;
  return m;
}

// Metalness that varies with the colour: half gold (a metal), half blue plastic, one
// roughness. f is linear in (1 - m) k, m and m k, so E[m] and E[m k] give the footprint's
// mean exactly, in every variant that reads the map; E[m] E[k] in place of E[m k] (what a
// metalness texture beside the albedo's would give) is far off: gold's coloured Fresnel
// lands on the plastic's share too.
TEST(MaterialMoments, VaryingMetalnessIsExactWithTheMetallicAlbedo) {
  const std::vector<Sample> samples = {{{1.0, 0.78, 0.34}, material(0.4f, 1)}, {{0.1, 0.2, 0.7}, material(0.4f, 0)}};
  const Footprint f = flatFootprint(samples);
  ASSERT_TRUE(hasMaterialMoments(f));
  EXPECT_NEAR(f.metallic, 0.5, 1e-15);
  const Material main = material(0.4f, 1);  // the coarse LOD's own: the first material
  for (Variant variant :
       {Variant::NormalMap, Variant::Toksvig, Variant::Moments, Variant::MomentsHorizon, Variant::Full}) {
    const double exact =
        relativeRms(samples, [&](glm::dvec3 l, glm::dvec3 v) { return shadeVariant(variant, f, main, kFlat, l, v); });
    // A flat footprint's lobe is the base GGX up to the rounding of Sigma ~ 1e-17, and
    // the clamped Gaussian of n.l with no variance is n.l itself.
    EXPECT_LT(exact, 1e-7) << variantId(variant);
    Footprint product = f;
    product.metallic_albedo = f.metallic * f.color;
    const double approximate = relativeRms(
        samples, [&](glm::dvec3 l, glm::dvec3 v) { return shadeVariant(variant, product, main, kFlat, l, v); });
    Footprint without = f;
    without.maps.set(MapKind::Material, false);
    const double main_only = relativeRms(
        samples, [&](glm::dvec3 l, glm::dvec3 v) { return shadeVariant(variant, without, main, kFlat, l, v); });
    std::printf("figure,metallic_mixing,%s,exact,%.3g,product,%.4f,main_material,%.4f\n",
                std::string(variantId(variant)).c_str(), exact, approximate, main_only);
    EXPECT_GT(approximate, 0.05) << "E[m] E[k] must be measurably wrong here, or the test shows nothing";
    EXPECT_GT(main_only, 0.05);
  }
}

// Roughness that varies: the mixture of GGX lobes under a flat footprint against the base
// lobes (baseLobes: the two-node Gauss rule of E[alpha^2], E[alpha^4], E[alpha^6]), and
// against every single lobe a linear moment could give: E[alpha^2] (the mixture's slope
// second moment), E[alpha]^2, E[roughness]^4, and the main material's alpha^2 (what a LOD
// without the map shades with). Two materials in any shares are held exactly (the nodes
// and weights are theirs); three approximately, and far nearer than any single lobe, none
// of which holds a narrow and a wide lobe at once (errors near 100% RMS where the
// roughness differs by 6x).
TEST(MaterialMoments, TwoBaseLobesHoldTheMixture) {
  struct Mix {
    std::vector<float> roughness;  // equal shares
  };
  const Mix mixes[] = {{{0.1f, 0.6f}},
                       {{0.3f, 0.9f}},
                       {{0.05f, 0.4f}},
                       {{0.5f, 0.7f}},
                       {{0.2f, 0.25f}},
                       {{0.1f, 0.6f, 0.6f, 0.6f}},
                       {{0.9f, 0.9f, 0.9f, 0.05f}},
                       {{0.2f, 0.5f, 0.9f}},
                       {{0.1f, 0.3f, 0.5f, 0.8f}}};
  const char* names[5] = {"two lobes", "E[alpha^2]", "E[alpha]^2", "E[roughness]^4", "main material"};
  double sums[5] = {};
  for (size_t mix = 0; mix < std::size(mixes); ++mix) {
    std::vector<Sample> samples;
    double mean_alpha = 0, mean_roughness = 0;
    for (float r : mixes[mix].roughness) {
      samples.push_back({glm::dvec3(0.5), material(r, 0)});
      mean_alpha += double(r) * r / mixes[mix].roughness.size();
      mean_roughness += double(r) / mixes[mix].roughness.size();
    }
    const Footprint f = flatFootprint(samples);
    const Material main = samples[0].material;
    auto single = [&](double alpha2) {
      Footprint one = f;
      one.alpha2 = alpha2, one.alpha4 = alpha2 * alpha2, one.alpha6 = alpha2 * alpha2 * alpha2;  // one lobe
      return relativeRms(
          samples, [&](glm::dvec3 l, glm::dvec3 v) { return shadeVariant(Variant::Moments, one, main, kFlat, l, v); });
    };
    const double errors[5] = {
        relativeRms(samples,
                    [&](glm::dvec3 l, glm::dvec3 v) { return shadeVariant(Variant::Moments, f, main, kFlat, l, v); }),
        single(f.alpha2), single(mean_alpha * mean_alpha), single(std::pow(mean_roughness, 4)),
        single(std::pow(double(main.roughness), 4))};
    std::printf("figure,roughness_mixing,%zu,%.4f,%.4f,%.4f,%.4f,%.4f\n", mix, errors[0], errors[1], errors[2],
                errors[3], errors[4]);
    for (int i = 0; i < 5; ++i) sums[i] += errors[i];
    std::vector<float> distinct = mixes[mix].roughness;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    if (distinct.size() == 2) {
      // The quadrature's nodes with no slope spread are the base lobe itself, and two
      // materials' moments give their own lobes back: rounding (of float roughness) only.
      EXPECT_LT(errors[0], 1e-5) << mix;
    }
    // Three or four materials: two lobes hold four moments, not every peak. Measured: 0.94
    // and 0.99 where the narrowest lobe (roughness 0.2, 0.1) is one of three or four, whose
    // peak dominates the RMS and which a node shares with its neighbour; below every
    // single lobe still (the loop below), which is all that is claimed for them.
    for (int i = 1; i < 5; ++i) EXPECT_LT(errors[0], errors[i]) << mix << " " << names[i];
  }
  for (int i = 0; i < 5; ++i) std::printf("figure,roughness_mixing,sum,%s,%.4f\n", names[i], sums[i]);
}

// The bake's E[alpha^2] and E[alpha^4] are the plain means over the samples, and the two
// lobes are the materials' own for two in equal shares.
TEST(MaterialMoments, BaseLobesOfTwoMaterialsAreTheirs) {
  const Footprint f = flatFootprint({{glm::dvec3(0.5), material(0.2f, 0)}, {glm::dvec3(0.5), material(0.7f, 0)}});
  const BaseLobes lobes = baseLobes(f, material(0.5f, 0));
  ASSERT_EQ(lobes.count, 2);
  EXPECT_NEAR(lobes.alpha2[0], std::pow(0.2, 4), 1e-9);  // float roughness, double moments
  EXPECT_NEAR(lobes.alpha2[1], std::pow(0.7, 4), 1e-7);
  EXPECT_NEAR(lobes.weight[0], 0.5, 1e-9);
  // A quarter and three quarters: the shares come back as the weights.
  const Footprint quarter = flatFootprint({{glm::dvec3(0.5), material(0.1f, 0)},
                                           {glm::dvec3(0.5), material(0.9f, 0)},
                                           {glm::dvec3(0.5), material(0.9f, 0)},
                                           {glm::dvec3(0.5), material(0.9f, 0)}});
  const BaseLobes unequal = baseLobes(quarter, material(0.5f, 0));
  ASSERT_EQ(unequal.count, 2);
  EXPECT_NEAR(unequal.alpha2[0], std::pow(0.1, 4), 1e-9);
  EXPECT_NEAR(unequal.weight[0], 0.25, 1e-6);
  const Footprint one = flatFootprint({{glm::dvec3(0.5), material(0.4f, 1)}, {glm::dvec3(0.5), material(0.4f, 1)}});
  EXPECT_EQ(baseLobes(one, material(0.9f, 0)).count, 1);
  EXPECT_NEAR(baseLobes(one, material(0.9f, 0)).alpha2[0], std::pow(0.4, 4), 1e-8);
  EXPECT_NEAR(texelMaterial(one, material(0.9f, 0)).roughness, 0.4f, 1e-6f);
  EXPECT_NEAR(texelMaterial(one, material(0.9f, 0)).metallic, 1.0f, 1e-6f);
  Footprint none = one;
  none.maps.set(MapKind::Material, false);
  EXPECT_NEAR(baseLobes(none, material(0.9f, 0)).alpha2[0], std::pow(0.9, 4), 1e-7);
}

}  // namespace
}  // namespace aplod
