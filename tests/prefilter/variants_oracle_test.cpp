// Every shading variant against the brute-force footprint average (S4) of the base
// material over sample sets of known surfaces: the orderings the README's table shows are
// asserted, and the table itself (per surface and variant, the mean and worst relative error
// over a grid of light and view directions) is printed, also as "oracle," CSV lines that
// scripts/figures.sh collects:
//   build/tests/prefilter_tests --gtest_filter='VariantsOracle.*'
#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <string>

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
      const double got =
          luminance(shadeVariant(variant, p.footprint, p.c.material, coarseOf(p), p.dirs[li], p.dirs[vi], options));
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

using ErrorTable = std::map<std::string, std::map<Variant, ErrorStats>>;  // by surface, variant

ErrorTable errorTable(const ShadingOptions& options) {
  ErrorTable table;
  for (const Prepared& p : cases())
    for (Variant v : kVariants) table[p.c.name][v] = errors(p, v, options);
  return table;
}

// The table, and with a CSV tag the same as "tag,surface,variant,mean,worst" lines.
void printTable(const char* title, const ErrorTable& table, const char* csv_tag) {
  std::printf("\n%s: relative error against the footprint average (S4), mean / worst over %zu light x view pairs\n",
              title, cases().front().dirs.size() * cases().front().dirs.size());
  std::printf("%-15s", "surface");
  for (Variant v : kVariants) std::printf(" %15s", std::string(variantId(v)).c_str());
  std::printf("\n");
  for (const Prepared& p : cases()) {
    std::printf("%-15s", p.c.name.c_str());
    for (Variant v : kVariants)
      std::printf("  %6.3f / %6.2f", table.at(p.c.name).at(v).mean, table.at(p.c.name).at(v).worst);
    std::printf("\n");
  }
  if (!csv_tag) return;
  for (const Prepared& p : cases())
    for (Variant v : kVariants)
      std::printf("%s,%s,%s,%.6g,%.6g\n", csv_tag, p.c.name.c_str(), std::string(variantId(v)).c_str(),
                  table.at(p.c.name).at(v).mean, table.at(p.c.name).at(v).worst);
}

// The sum over every surface of the mean error of a variant (the flat surface adds
// nothing: every variant is exact there).
double totalError(Variant variant, const ShadingOptions& options) {
  double total = 0;
  for (const Prepared& p : cases()) total += errors(p, variant, options).mean;
  return total;
}

// The orderings the README's table shows, with the chosen options: on a flat surface every
// variant is the base material; Toksvig (V2) beats the normal map (V1) on every relief; a
// moment variant (V3, V4 or V5) beats Toksvig on every relief; the horizon moments (V4)
// beat the moments alone (V3) wherever relief shadows itself (slopes of 25 degrees and
// more), and cost at most 25% where nothing casts a shadow (10-degree bumps, a spherical
// cap: the Gaussian fit of near-flat horizons leaves a small bias); V5 equals V4 on
// one-colour surfaces and beats V3 where colour follows relief (two-tone bumps, S8.1.2).
TEST(VariantsOracle, OrderingsOfTheReadmeTable) {
  const ErrorTable table = errorTable(ShadingOptions{});
  printTable("chosen options (ShadingOptions defaults)", table, "oracle");
  printTable("DESIGN formulas", errorTable(designOptions()), nullptr);
  auto mean = [&](const std::string& surface, Variant v) { return table.at(surface).at(v).mean; };
  for (Variant v : kVariants) EXPECT_LT(table.at("flat").at(v).worst, 1e-6) << variantId(v);  // exact up to rounding
  const std::set<std::string> unshadowed = {"bumps-10", "sphere-cap"};
  for (const Prepared& p : cases()) {
    const std::string& s = p.c.name;
    if (s == "flat") continue;
    EXPECT_LT(mean(s, Variant::Toksvig), mean(s, Variant::NormalMap)) << s;
    EXPECT_LT(std::min({mean(s, Variant::Moments), mean(s, Variant::MomentsHorizon), mean(s, Variant::Full)}),
              mean(s, Variant::Toksvig))
        << s;
    if (unshadowed.count(s)) {
      EXPECT_LT(mean(s, Variant::MomentsHorizon), 1.25 * mean(s, Variant::Moments)) << s;
    } else {
      EXPECT_LT(mean(s, Variant::MomentsHorizon), mean(s, Variant::Moments)) << s;
    }
    if (s == "two-tone-bumps") {
      EXPECT_LT(mean(s, Variant::Full), mean(s, Variant::Moments)) << s;
    } else {
      EXPECT_NEAR(mean(s, Variant::Full), mean(s, Variant::MomentsHorizon), 1e-12)
          << s << ": one colour, no correlation";
    }
  }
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
  ShadingOptions slopes = defaults, diffuse = defaults, lobe = defaults, specular = defaults;
  specular.lobe =
      defaults.lobe == ShadingOptions::Lobe::Widened ? ShadingOptions::Lobe::Quadrature : ShadingOptions::Lobe::Widened;
  slopes.slopes = defaults.slopes == ShadingOptions::Slopes::Projected ? ShadingOptions::Slopes::ProjectedOverR2
                                                                       : ShadingOptions::Slopes::Projected;
  diffuse.diffuse = defaults.diffuse == ShadingOptions::Diffuse::Uniform ? ShadingOptions::Diffuse::ViewWeighted
                                                                         : ShadingOptions::Diffuse::Uniform;
  lobe.horizon_lobe = defaults.horizon_lobe == ShadingOptions::HorizonLobe::WidenedG2
                          ? ShadingOptions::HorizonLobe::Normalized
                          : ShadingOptions::HorizonLobe::WidenedG2;
  const Choice choices[] = {{"slopes", slopes, {Variant::Moments, Variant::MomentsHorizon, Variant::Full}},
                            {"diffuse", diffuse, {Variant::Moments, Variant::MomentsHorizon, Variant::Full}},
                            {"horizon lobe", lobe, {Variant::MomentsHorizon, Variant::Full}},
                            {"lobe", specular, {Variant::Moments, Variant::MomentsHorizon, Variant::Full}}};
  std::printf("\nsum over the surfaces of the mean relative error: default against the alternative\n");
  for (const Choice& c : choices)
    for (Variant v : c.affected) {
      const double chosen = totalError(v, defaults), other = totalError(v, c.alternative);
      std::printf("  %-13s %s: default %7.3f, alternative %7.3f\n", c.name, std::string(variantId(v)).c_str(), chosen,
                  other);
      EXPECT_LE(chosen, other) << c.name << " " << variantId(v);
    }
}

}  // namespace
}  // namespace aplod
