// Every shading variant against the brute-force footprint average (S4) of the base
// material over sample sets of known surfaces. Prints, per surface and variant, the mean
// and worst relative error over a grid of light and view directions:
//   build/tests/prefilter_tests --gtest_filter='VariantsOracle.*'
#include <cstdio>
#include <map>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "prefilter/brdf.h"
#include "prefilter/variants.h"
#include "tests/prefilter/oracle_surfaces.h"

namespace aplod {
namespace {

struct ErrorStats {
  double mean = 0, worst = 0;
};

struct Prepared {
  test::OracleCase c;
  Footprint footprint;
  std::vector<glm::dvec3> dirs, reference;
  double floor = 0;  // errors are relative to max(reference, floor)
};

double luminance(glm::dvec3 c) { return (c.r + c.g + c.b) / 3; }

const std::vector<Prepared>& cases() {
  static const std::vector<Prepared> prepared = [] {
    std::vector<test::OracleCase> raw = {
        test::flatCase(0.3),
        test::bumpsCase("bumps-10", 10, 1, 0.15),
        test::bumpsCase("bumps-25", 25, 1, 0.15),
        test::bumpsCase("bumps-25-fine", 25, 4, 0.15),
        test::bumpsCase("bumps-25-rough", 25, 1, 0.6),
        test::sineCase("sine-30", 30, 0.15, false),
        test::sineCase("ridges-25", 25, 0.15, true),
        test::vGrooveCase(0.3),
        test::cylindersCase(0.15),
        test::sphereCapCase(30, 0.15),
        test::twoToneBumpsCase(0.5),
    };
    std::vector<Prepared> out;
    for (test::OracleCase& c : raw) {
      Prepared p;
      p.dirs = test::oracleDirections();
      p.reference = test::footprintReferences(c, p.dirs);
      p.footprint = test::footprintOf(c);
      double sum = 0;
      for (const glm::dvec3& r : p.reference) sum += luminance(r);
      // 10% of the mean radiance over the grid: a direction where the footprint reflects
      // almost nothing counts its error against a tenth of the typical value.
      p.floor = 0.1 * sum / p.reference.size();
      p.c = std::move(c);
      out.push_back(std::move(p));
    }
    return out;
  }();
  return prepared;
}

CoarsePoint coarseOf(const Prepared& p) {
  // A plain simplifier keeps the average colour on a flat coarse surface.
  return CoarsePoint{Frame{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, p.footprint.color};
}

ErrorStats errors(const Prepared& p, Variant variant, const ShadingOptions& options) {
  ErrorStats e;
  const size_t n = p.dirs.size();
  for (size_t li = 0; li < n; ++li)
    for (size_t vi = 0; vi < n; ++vi) {
      const double ref = luminance(p.reference[li * n + vi]);
      const double got = luminance(shadeVariant(variant, p.footprint, p.c.material, coarseOf(p), p.dirs[li], p.dirs[vi], options));
      const double err = std::abs(got - ref) / std::max(ref, p.floor);
      e.mean += err / double(n * n);
      e.worst = std::max(e.worst, err);
    }
  return e;
}

// The DESIGN's formulas, each ShadingOptions alternative at its DESIGN value.
ShadingOptions designOptions() {
  ShadingOptions o;
  o.slopes = ShadingOptions::Slopes::Projected;
  o.diffuse = ShadingOptions::Diffuse::Uniform;
  o.horizon_lobe = ShadingOptions::HorizonLobe::WidenedG2;
  return o;
}

void printTable(const char* title, const ShadingOptions& options) {
  std::printf("\n%s: relative error against the footprint average (S4), mean / worst over %zu light x view pairs\n",
              title, cases().front().dirs.size() * cases().front().dirs.size());
  std::printf("%-15s", "surface");
  for (Variant v : kVariants) std::printf(" %15s", std::string(variantId(v)).c_str());
  std::printf("\n");
  for (const Prepared& p : cases()) {
    std::printf("%-15s", p.c.name.c_str());
    for (Variant v : kVariants) {
      const ErrorStats e = errors(p, v, options);
      std::printf("  %6.3f / %6.2f", e.mean, e.worst);
    }
    std::printf("\n");
  }
}

// The sum over the non-flat surfaces of the mean error of a variant.
double totalError(Variant variant, const ShadingOptions& options) {
  double total = 0;
  for (const Prepared& p : cases()) total += errors(p, variant, options).mean;
  return total;
}

TEST(VariantsOracle, ErrorTable) {
  printTable("chosen options (ShadingOptions defaults)", ShadingOptions{});
  printTable("DESIGN formulas", designOptions());
}

// "Let the tests choose": for every approximation with an alternative, the default must
// do at least as well as the alternative, summed over the surfaces, for the variants it
// affects.
TEST(VariantsOracle, DefaultsAreTheBetterAlternatives) {
  struct Choice {
    const char* name;
    ShadingOptions alternative;
    std::vector<Variant> affected;
  };
  const ShadingOptions defaults;
  ShadingOptions slopes = defaults, diffuse = defaults, lobe = defaults;
  slopes.slopes = defaults.slopes == ShadingOptions::Slopes::Projected ? ShadingOptions::Slopes::ProjectedOverR2
                                                                         : ShadingOptions::Slopes::Projected;
  diffuse.diffuse = defaults.diffuse == ShadingOptions::Diffuse::Uniform ? ShadingOptions::Diffuse::ViewWeighted
                                                                           : ShadingOptions::Diffuse::Uniform;
  lobe.horizon_lobe = defaults.horizon_lobe == ShadingOptions::HorizonLobe::WidenedG2 ? ShadingOptions::HorizonLobe::Normalized
                                                                                      : ShadingOptions::HorizonLobe::WidenedG2;
  const Choice choices[] = {{"slopes", slopes, {Variant::Moments, Variant::MomentsHorizon, Variant::Full}},
                            {"diffuse", diffuse, {Variant::Moments, Variant::MomentsHorizon, Variant::Full}},
                            {"horizon lobe", lobe, {Variant::MomentsHorizon, Variant::Full}}};
  std::printf("\nsum over the surfaces of the mean relative error: default against the alternative\n");
  for (const Choice& c : choices)
    for (Variant v : c.affected) {
      const double chosen = totalError(v, defaults), other = totalError(v, c.alternative);
      std::printf("  %-13s %s: default %7.3f, alternative %7.3f\n", c.name, std::string(variantId(v)).c_str(), chosen, other);
      EXPECT_LE(chosen, other) << c.name << " " << variantId(v);
    }
}

}  // namespace
}  // namespace aplod
