// Every shading variant against the brute-force footprint average (S4) of the base
// material over sample sets of known surfaces: the orderings the README's table shows are
// asserted, and the table itself (per surface and variant, the mean and worst relative error
// over a grid of light and view directions) is printed, also as "oracle," CSV lines that
// scripts/figures.sh collects:
//   build/tests/prefilter_tests --gtest_filter='VariantsOracle.*'
#include <algorithm>
#include <cstdio>
#include <map>
#include <numbers>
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
  ShadingOptions slopes = defaults, diffuse = defaults, lobe = defaults, specular = defaults, kurtosis = defaults;
  kurtosis.kurtosis_nodes = !defaults.kurtosis_nodes;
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
                            {"lobe", specular, {Variant::Moments, Variant::MomentsHorizon, Variant::Full}},
                            {"kurtosis nodes", kurtosis, {Variant::Moments, Variant::MomentsHorizon, Variant::Full}}};
  std::printf("\nsum over the surfaces of the mean relative error: default against the alternative\n");
  for (const Choice& c : choices)
    for (Variant v : c.affected) {
      const double chosen = totalError(v, defaults), other = totalError(v, c.alternative);
      std::printf("  %-15s %s: default %7.3f, alternative %7.3f\n", c.name, std::string(variantId(v)).c_str(), chosen,
                  other);
      EXPECT_LE(chosen, other) << c.name << " " << variantId(v);
    }
}

// The diffuse weighting where the coarse surface resolves curvature. Pixels of an
// orthographic view of a unit cylinder (axis y), seen at `alpha` from the normal at the
// pixel's centre, the pixel spanning `span` radians of arc there: the LOD is the cylinder
// itself (its normal g and its change to the next pixel known), its maps the moments over
// the pixel's linearized footprint (uniform in arc length, as the box filter takes the ray
// differentials' parallelogram), and the reference the pixel's own average, uniform in
// screen position over its exact preimage, of the footprint average (S4) of the relief at
// each point of the arc (J-weighted; no relief: the cylinder's own normal). The relief
// ignores masking on both sides (slopes of 10 degrees, the pixel kept 10 degrees from the
// silhouette): only the weighting differs between the options.
struct CurvedCase {
  std::string name;
  Material material;
  std::vector<test::OracleSample> relief;  // normals in the frame (t, y, g) of each point of the arc
};

std::vector<CurvedCase> curvedCases() {
  const test::OracleCase bumps = test::bumpsCase("bumps-10", 10, 1, 0.15);
  CurvedCase plain{"cylinder", bumps.material, {}};
  test::OracleSample flat;
  flat.n = glm::dvec3(0, 0, 1), flat.k = glm::dvec3(0.5, 0.4, 0.3);
  plain.relief.push_back(flat);
  CurvedCase bumpy{"cylinder+bumps-10", bumps.material, {}};
  for (size_t i = 0; i < bumps.samples.size(); i += 16) bumpy.relief.push_back(bumps.samples[i]);
  return {plain, bumpy};
}

// The summed (over lights, pixels and spans) mean relative error of `variant` on a case.
double curvedError(const CurvedCase& c, Variant variant, const ShadingOptions& options) {
  constexpr int kSteps = 200;  // quadrature points across the pixel, for the reference and the maps
  const std::vector<glm::dvec3> lights = test::oracleDirections();
  auto normalAt = [](glm::dvec3 n, double theta) {
    const glm::dvec3 t(std::cos(theta), 0, -std::sin(theta)), g(std::sin(theta), 0, std::cos(theta));
    return n.x * t + n.y * glm::dvec3(0, 1, 0) + n.z * g;
  };
  double total = 0;
  int pixels = 0;
  for (double alpha_deg : {-60.0, -30.0, 0.0, 30.0, 50.0, 65.0})
    for (double span_deg : {10.0, 25.0, 40.0}) {
      const double alpha = alpha_deg * std::numbers::pi / 180, span = span_deg * std::numbers::pi / 180;
      const glm::dvec3 v(-std::sin(alpha), 0, std::cos(alpha));
      // Screen position s = sin(theta + alpha); the pixel's width there is its span times
      // ds/dtheta at the centre (theta = 0).
      const double s0 = std::sin(alpha), width = std::cos(alpha) * span;
      const double limit = std::sin(80 * std::numbers::pi / 180);
      if (std::abs(s0) + width / 2 >= limit) continue;
      // The maps: moments of the relief over the linearized footprint, uniform in arc length.
      MomentAccumulator acc(0);
      for (int j = 0; j < kSteps; ++j) {
        const double theta = ((j + 0.5) / kSteps - 0.5) * span;
        for (const test::OracleSample& r : c.relief) acc.addCovered(normalAt(r.n, theta), r.k, nullptr);
      }
      MapSet maps = MapSet::none();
      maps.set(MapKind::NormalMoments, true), maps.set(MapKind::Color, true);
      const Footprint footprint = normalizeMoments(acc.result(), maps);
      const CoarsePoint coarse{Frame{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, footprint.color,
                               coarseNormalSpread(glm::dvec3(span, 0, 0), glm::dvec3(0.0))};
      std::vector<double> reference(lights.size(), 0.0);
      for (int i = 0; i < kSteps; ++i) {
        const double theta = std::asin(s0 + ((i + 0.5) / kSteps - 0.5) * width) - alpha;
        const glm::dvec3 g = normalAt({0, 0, 1}, theta);
        std::vector<double> num(lights.size(), 0.0);
        double den = 0;
        for (const test::OracleSample& r : c.relief) {
          const glm::dvec3 n = normalAt(r.n, theta);
          const double jacobian = std::max(glm::dot(n, v), 0.0) / glm::dot(n, g);
          den += jacobian;
          for (size_t li = 0; li < lights.size(); ++li)
            num[li] += jacobian * luminance(shadeBaseMaterial(n, lights[li], v, r.k, c.material));
        }
        for (size_t li = 0; li < lights.size(); ++li) reference[li] += num[li] / den / kSteps;
      }
      double mean_reference = 0;
      for (double r : reference) mean_reference += r / double(reference.size());
      double error = 0;
      for (size_t li = 0; li < lights.size(); ++li) {
        const double got = luminance(shadeVariant(variant, footprint, c.material, coarse, lights[li], v, options));
        error += std::abs(got - reference[li]) / std::max(reference[li], 0.1 * mean_reference);
      }
      total += error / double(lights.size());
      ++pixels;
    }
  return total / pixels;
}

// The oracle for the diffuse weighting of ShadingOptions: summed over the relief surfaces
// above (g fixed: all spread is relief) and the curved cases (spread that the LOD
// resolves, with relief and without), J's weighting beats the uniform mean, and the
// default is within 1% of the best choice (the weighting of the relief alone, 0.3-0.4%
// lower here, is not the default: ShadingOptions::Diffuse says why); on the cylinder
// alone, as the second-order analysis says, J's weighting is worse than none, weighting
// the relief only is none, and the corrected one is better than none.
TEST(VariantsOracle, DiffuseWeightingSeparatesCurvatureFromRelief) {
  using Diffuse = ShadingOptions::Diffuse;
  const std::vector<CurvedCase> curved = curvedCases();
  auto with = [](Diffuse d) {
    ShadingOptions o;
    o.diffuse = d;
    return o;
  };
  const Diffuse choices[] = {Diffuse::Uniform, Diffuse::ViewWeighted, Diffuse::ReliefWeighted,
                             Diffuse::CurvatureCorrected};
  const char* names[] = {"uniform", "view-weighted", "relief-weighted", "curvature-corrected"};
  std::map<Diffuse, double> summed;
  std::map<Diffuse, double> cylinder;
  std::printf("\ndiffuse weighting, V3 mean relative error: relief surfaces (summed), then each curved case\n");
  for (size_t i = 0; i < std::size(choices); ++i) {
    const ShadingOptions o = with(choices[i]);
    const double relief = totalError(Variant::Moments, o);
    std::printf("  %-20s relief %7.4f", names[i], relief);
    summed[choices[i]] = relief;
    for (const CurvedCase& c : curved) {
      const double e = curvedError(c, Variant::Moments, o);
      std::printf("  %s %7.4f", c.name.c_str(), e);
      summed[choices[i]] += e;
      if (c.name == "cylinder") cylinder[choices[i]] = e;
    }
    std::printf("  sum %7.4f\n", summed[choices[i]]);
    std::printf("oracle-diffuse,%s,%.6g,%.6g\n", names[i], summed[choices[i]], cylinder[choices[i]]);
  }
  const Diffuse chosen = ShadingOptions{}.diffuse;
  EXPECT_LT(summed[Diffuse::ViewWeighted], summed[Diffuse::Uniform]);
  for (Diffuse d : choices) EXPECT_LE(summed[chosen], 1.01 * summed[d]) << names[static_cast<int>(d)];
  EXPECT_GT(cylinder[Diffuse::ViewWeighted], cylinder[Diffuse::Uniform]);
  // No relief: the relief's part of the spread is rounding, and so is its shift.
  EXPECT_NEAR(cylinder[Diffuse::ReliefWeighted], cylinder[Diffuse::Uniform], 1e-3 * cylinder[Diffuse::Uniform]);
  EXPECT_LT(cylinder[Diffuse::CurvatureCorrected], cylinder[Diffuse::Uniform]);
}

}  // namespace
}  // namespace aplod
