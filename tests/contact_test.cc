// Hertz contact of the SKF 6205: numbers from docs/model.md §2 unless noted.
#include "model/contact.h"

#include <cmath>

#include "gtest/gtest.h"
#include "model/bearing.h"

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Relative-error matcher: |actual − expected| ≤ tol·|expected|.
#define EXPECT_REL_NEAR(actual, expected, tol) \
  EXPECT_NEAR((actual), (expected), (tol)*std::fabs(static_cast<double>(expected)))

BearingGeometry Skf6205WithConformity(double f_inner, double f_outer) {
  BearingGeometry g = Skf6205();
  g.inner_conformity = f_inner;
  g.outer_conformity = f_outer;
  return g;
}

TEST(EffectiveModulusTest, IdenticalSteels) {
  // docs/model.md §2: E = 208 GPa, ν = 0.3 gives E' = E/(1 − ν²) = 2.2857e11 Pa (not E'/2).
  const ElasticMaterial steel;
  EXPECT_REL_NEAR(EffectiveModulus(steel, steel), 2.2857e11, 1e-4);
  EXPECT_REL_NEAR(EffectiveModulus(steel, steel), 2.08e11 / (1.0 - 0.09), 1e-14);
}

TEST(EffectiveModulusTest, DissimilarMaterials) {
  // By hand: a silicon-nitride ball (310 GPa, 0.27) on steel (208 GPa, 0.3):
  // 2 / (0.9271/3.10e11 + 0.91/2.08e11) = 2 / (2.9906e-12 + 4.3750e-12) = 2.7153e11 Pa.
  ElasticMaterial ceramic;
  ceramic.youngs_modulus_pa = 3.10e11;
  ceramic.poisson_ratio = 0.27;
  const ElasticMaterial steel;
  EXPECT_REL_NEAR(EffectiveModulus(ceramic, steel), 2.0 / (0.9271 / 3.10e11 + 0.91 / 2.08e11),
                  1e-12);
  EXPECT_REL_NEAR(EffectiveModulus(ceramic, steel), 2.7153e11, 1e-4);
  EXPECT_DOUBLE_EQ(EffectiveModulus(ceramic, steel), EffectiveModulus(steel, ceramic));
}

TEST(RaceContactGeometryTest, Skf6205ByHand) {
  // docs/model.md §1/§2: d = 0.3126 in, D = 1.537 in; R_x,i = d(D−d)/(2D), R_x,o = d(D+d)/(2D),
  // R_y = f d/(2f−1) = 13 d for f = 0.52.
  const double d = 0.3126 * 0.0254;
  const double D = 1.537 * 0.0254;
  const BearingGeometry g = Skf6205();
  const ContactGeometry ci = RaceContactGeometry(g, RaceSide::kInner);
  const ContactGeometry co = RaceContactGeometry(g, RaceSide::kOuter);
  EXPECT_REL_NEAR(ci.rx_m, d * (D - d) / (2 * D), 1e-14);
  EXPECT_REL_NEAR(co.rx_m, d * (D + d) / (2 * D), 1e-14);
  EXPECT_REL_NEAR(ci.rx_m, 3.1625e-3, 1e-4);  // 7.94004 mm · 31.0998/78.0796
  EXPECT_REL_NEAR(co.rx_m, 4.7775e-3, 1e-4);
  EXPECT_REL_NEAR(ci.ry_m, 13.0 * d, 1e-14);
  EXPECT_REL_NEAR(co.ry_m, 13.0 * d, 1e-14);
  // Derived quantities follow their definitions.
  for (const ContactGeometry& c : {ci, co}) {
    EXPECT_REL_NEAR(c.effective_radius_m, 1.0 / (1.0 / c.rx_m + 1.0 / c.ry_m), 1e-14);
    EXPECT_REL_NEAR(c.radius_ratio, c.ry_m / c.rx_m, 1e-14);
    EXPECT_REL_NEAR(c.curvature_difference, c.effective_radius_m * (1 / c.rx_m - 1 / c.ry_m),
                    1e-14);
  }
}

TEST(RaceContactGeometryTest, EachRaceUsesItsOwnConformity) {
  const BearingGeometry g = Skf6205WithConformity(0.515, 0.53);
  const double d = g.ball_diameter_m;
  EXPECT_REL_NEAR(RaceContactGeometry(g, RaceSide::kInner).ry_m, 0.515 * d / 0.03, 1e-14);
  EXPECT_REL_NEAR(RaceContactGeometry(g, RaceSide::kOuter).ry_m, 0.53 * d / 0.06, 1e-14);
}

TEST(CompleteEllipticIntegralsTest, KnownValues) {
  // K(0) = E(0) = π/2; K(0.5), E(0.5) and K(0.9), E(0.9) from Abramowitz & Stegun Table 17.1.
  const CompleteEllipticIntegrals zero = ComputeCompleteEllipticIntegrals(0.0);
  EXPECT_NEAR(zero.first_kind, 0.5 * kPi, 1e-15);
  EXPECT_NEAR(zero.second_kind, 0.5 * kPi, 1e-15);
  const CompleteEllipticIntegrals half = ComputeCompleteEllipticIntegrals(0.5);
  EXPECT_NEAR(half.first_kind, 1.854074677, 1e-9);
  EXPECT_NEAR(half.second_kind, 1.350643881, 1e-9);
  const CompleteEllipticIntegrals m09 = ComputeCompleteEllipticIntegrals(0.9);
  EXPECT_NEAR(m09.first_kind, 2.5780921133, 1e-9);
  EXPECT_NEAR(m09.second_kind, 1.1047747327, 1e-9);
  // m → 1: K diverges, E → 1.
  const CompleteEllipticIntegrals one = ComputeCompleteEllipticIntegrals(1.0);
  EXPECT_TRUE(std::isinf(one.first_kind));
  EXPECT_DOUBLE_EQ(one.second_kind, 1.0);
}

TEST(CompleteEllipticIntegralsTest, LegendreRelation) {
  // E(m)K(1−m) + E(1−m)K(m) − K(m)K(1−m) = π/2 for 0 < m < 1 (A&S 17.3.13).
  for (double m : {0.01, 0.2, 0.5, 0.8, 0.97, 0.9885}) {
    const CompleteEllipticIntegrals a = ComputeCompleteEllipticIntegrals(m);
    const CompleteEllipticIntegrals b = ComputeCompleteEllipticIntegrals(1.0 - m);
    EXPECT_NEAR(
        a.second_kind * b.first_kind + b.second_kind * a.first_kind - a.first_kind * b.first_kind,
        0.5 * kPi, 2e-15)
        << "m = " << m;
  }
}

struct EllipticityRow {
  double f_inner, f_outer, k_inner, k_outer;
};

TEST(EllipticityTest, ExactMatchesModelTable) {
  // docs/model.md §2 table, column "k_i / k_o (exact)".
  const EllipticityRow rows[] = {{0.515, 0.515, 11.04, 8.61},
                                 {0.52, 0.52, 9.34, 7.27},
                                 {0.515, 0.53, 11.04, 5.72},
                                 {0.53, 0.53, 7.38, 5.72}};
  for (const EllipticityRow& r : rows) {
    const BearingGeometry g = Skf6205WithConformity(r.f_inner, r.f_outer);
    const Ellipticity ei =
        ComputeEllipticity(RaceContactGeometry(g, RaceSide::kInner), EllipticityMethod::kExact);
    const Ellipticity eo =
        ComputeEllipticity(RaceContactGeometry(g, RaceSide::kOuter), EllipticityMethod::kExact);
    EXPECT_REL_NEAR(ei.k, r.k_inner, 0.01) << "f_i = " << r.f_inner;
    EXPECT_REL_NEAR(eo.k, r.k_outer, 0.01) << "f_o = " << r.f_outer;
  }
}

TEST(EllipticityTest, ExactIsAConvergedFixedPoint) {
  // docs/model.md §2: k = {[2F − ε(1+Fρ)]/[ε(1−Fρ)]}^½ with F, ε at e² = 1 − 1/k². Re-evaluate the
  // right-hand side at the returned k with independently computed integrals.
  for (double f : {0.515, 0.52, 0.53}) {
    const BearingGeometry g = Skf6205WithConformity(f, f);
    for (RaceSide side : {RaceSide::kInner, RaceSide::kOuter}) {
      const ContactGeometry c = RaceContactGeometry(g, side);
      const Ellipticity e = ComputeEllipticity(c, EllipticityMethod::kExact);
      EXPECT_GT(e.iterations, 0);
      EXPECT_LT(e.iterations, 100);
      const CompleteEllipticIntegrals ke = ComputeCompleteEllipticIntegrals(1 - 1 / (e.k * e.k));
      EXPECT_REL_NEAR(ke.first_kind, e.first_kind, 1e-14);
      EXPECT_REL_NEAR(ke.second_kind, e.second_kind, 1e-14);
      const double fr = c.curvature_difference;
      const double rhs =
          std::sqrt((2 * ke.first_kind - ke.second_kind * (1 + fr)) / (ke.second_kind * (1 - fr)));
      EXPECT_REL_NEAR(rhs, e.k, 1e-10);
      EXPECT_REL_NEAR(EllipticityFixedPointMap(c, e.k), e.k, 1e-10);
    }
  }
}

TEST(EllipticityTest, CircularContact) {
  // R_x = R_y: Fρ = 0, the contact is a circle, k = 1 and K = E = π/2 (Hertz).
  ContactGeometry c;
  c.rx_m = c.ry_m = 5e-3;
  c.effective_radius_m = 2.5e-3;
  c.radius_ratio = 1.0;
  c.curvature_difference = 0.0;
  const Ellipticity e = ComputeEllipticity(c, EllipticityMethod::kExact);
  EXPECT_NEAR(e.k, 1.0, 1e-10);
  EXPECT_NEAR(e.first_kind, 0.5 * kPi, 1e-9);
  EXPECT_NEAR(e.second_kind, 0.5 * kPi, 1e-9);
}

TEST(EllipticityTest, NonConvergenceReturnsTheLastIterate) {
  // Nearly circular (α_r = 1.1): the fixed-point map has slope close to 1, so 100 iterations do
  // not reach 1e-12. The contract is: no crash, iterations = 100, the last (finite) iterate,
  // already close to a fixed point, between 1 and the Brewe–Hamrock start.
  ContactGeometry c;
  c.rx_m = 1e-3;
  c.ry_m = 1.1e-3;
  c.effective_radius_m = 1.0 / (1.0 / c.rx_m + 1.0 / c.ry_m);
  c.radius_ratio = 1.1;
  c.curvature_difference = c.effective_radius_m * (1.0 / c.rx_m - 1.0 / c.ry_m);
  const Ellipticity e = ComputeEllipticity(c, EllipticityMethod::kExact);
  EXPECT_EQ(e.iterations, 100);
  ASSERT_TRUE(std::isfinite(e.k));
  EXPECT_GT(e.k, 1.0);
  EXPECT_LT(e.k, ComputeEllipticity(c, EllipticityMethod::kBreweHamrock).k);
  EXPECT_NEAR(EllipticityFixedPointMap(c, e.k), e.k, 1e-4);
}

TEST(EllipticityTest, BreweHamrockWithinThreePercentOfExact) {
  // docs/model.md §2: the Brewe–Hamrock fits agree with the exact values to about 1–3 % in k and
  // about 1 % in K. (Measured here: k ≤ 2.6 %, K ≤ 0.1 %, E ≤ 2.7 %, worst at f = 0.53.)
  for (double f : {0.515, 0.52, 0.53}) {
    const BearingGeometry g = Skf6205WithConformity(f, f);
    for (RaceSide side : {RaceSide::kInner, RaceSide::kOuter}) {
      const ContactGeometry c = RaceContactGeometry(g, side);
      const Ellipticity exact = ComputeEllipticity(c, EllipticityMethod::kExact);
      const Ellipticity fit = ComputeEllipticity(c, EllipticityMethod::kBreweHamrock);
      EXPECT_EQ(fit.iterations, 0);
      EXPECT_REL_NEAR(fit.k, exact.k, 0.03) << "f = " << f;
      EXPECT_REL_NEAR(fit.first_kind, exact.first_kind, 0.03) << "f = " << f;
      EXPECT_REL_NEAR(fit.second_kind, exact.second_kind, 0.03) << "f = " << f;
      // The fit's formulas, by hand.
      EXPECT_REL_NEAR(fit.k, 1.0339 * std::pow(c.radius_ratio, 0.6360), 1e-14);
      EXPECT_REL_NEAR(fit.second_kind, 1.0003 + 0.5968 / c.radius_ratio, 1e-14);
      EXPECT_REL_NEAR(fit.first_kind, 1.5277 + 0.6023 * std::log(c.radius_ratio), 1e-14);
    }
  }
}

TEST(EllipticityTest, HamrockSimplifiedFormulas) {
  // docs/model.md §2 (S5): k = α_r^(2/π), ε = 1 + q_a/α_r, F = π/2 + q_a ln α_r, q_a = π/2 − 1.
  const ContactGeometry c = RaceContactGeometry(Skf6205(), RaceSide::kInner);
  const Ellipticity e = ComputeEllipticity(c, EllipticityMethod::kHamrockSimplified);
  const double qa = 0.5 * kPi - 1.0;
  EXPECT_REL_NEAR(e.k, std::pow(c.radius_ratio, 2.0 / kPi), 1e-14);
  EXPECT_REL_NEAR(e.second_kind, 1.0 + qa / c.radius_ratio, 1e-14);
  EXPECT_REL_NEAR(e.first_kind, 0.5 * kPi + qa * std::log(c.radius_ratio), 1e-14);
  // A cruder fit, but within 10 % of exact for the 6205 (computed: k −5.4 %, K +0.7 %).
  const Ellipticity exact = ComputeEllipticity(c, EllipticityMethod::kExact);
  EXPECT_REL_NEAR(e.k, exact.k, 0.10);
  EXPECT_REL_NEAR(e.first_kind, exact.first_kind, 0.03);
}

struct StiffnessRow {
  double f_inner, f_outer, k_inner, k_outer, k_ball;
};

TEST(ContactStiffnessTest, MatchesModelTable) {
  // docs/model.md §2 table, columns K_i, K_o, K_b [N/m^1.5], E' = 2.2857e11 Pa, exact ellipticity.
  const StiffnessRow rows[] = {{0.515, 0.515, 2.83e10, 2.99e10, 1.03e10},
                               {0.52, 0.52, 2.56e10, 2.71e10, 9.30e9},
                               {0.515, 0.53, 2.83e10, 2.37e10, 9.13e9},
                               {0.53, 0.53, 2.23e10, 2.37e10, 8.11e9}};
  for (const StiffnessRow& r : rows) {
    const BearingContactStiffness s =
        ComputeContactStiffness(Skf6205WithConformity(r.f_inner, r.f_outer));
    EXPECT_REL_NEAR(s.inner_n_per_m1_5, r.k_inner, 0.03) << r.f_inner << "/" << r.f_outer;
    EXPECT_REL_NEAR(s.outer_n_per_m1_5, r.k_outer, 0.03) << r.f_inner << "/" << r.f_outer;
    EXPECT_REL_NEAR(s.combined_n_per_m1_5, r.k_ball, 0.03) << r.f_inner << "/" << r.f_outer;
    // Series law K_b = [K_i^−2/3 + K_o^−2/3]^−3/2.
    EXPECT_REL_NEAR(s.combined_n_per_m1_5,
                    std::pow(std::pow(s.inner_n_per_m1_5, -2.0 / 3.0) +
                                 std::pow(s.outer_n_per_m1_5, -2.0 / 3.0),
                             -1.5),
                    1e-14);
  }
}

TEST(ContactStiffnessTest, DefaultIsTheProjectDefault) {
  // docs/model.md §2: default K_b = 9.3e9 N/m^1.5 for f = 0.52; the shipped 6205 has f = 0.52.
  const BearingContactStiffness s = ComputeContactStiffness(Skf6205());
  EXPECT_REL_NEAR(s.combined_n_per_m1_5, 9.30e9, 0.005);
  EXPECT_REL_NEAR(s.inner.k, 9.34, 0.005);
  EXPECT_REL_NEAR(s.outer.k, 7.27, 0.005);
  // With the curve-fit ellipticity the constants move by about 1 % only.
  const BearingContactStiffness fit =
      ComputeContactStiffness(Skf6205(), EllipticityMethod::kBreweHamrock);
  EXPECT_REL_NEAR(fit.combined_n_per_m1_5, s.combined_n_per_m1_5, 0.03);
}

TEST(ContactStiffnessTest, HarrisCrossCheck) {
  // docs/model.md §2: Harris K = 2.15e5 Σρ^−½ δ*^−3/2 N/mm^1.5, δ* = (2F/π)(π/(2k²ε))^⅓, gives
  // 2.551e10 N/m^1.5 for the 6205 inner contact against 2.557e10 from the Hamrock form.
  const BearingGeometry g = Skf6205();
  const ContactGeometry c = RaceContactGeometry(g, RaceSide::kInner);
  const Ellipticity e = ComputeEllipticity(c, EllipticityMethod::kExact);
  const double hamrock = HertzConstant(c, e, EffectiveModulus(g.ball_material, g.race_material));
  const double sum_rho_per_mm = 1e-3 / c.effective_radius_m;
  const double delta_star =
      (2 * e.first_kind / kPi) * std::cbrt(kPi / (2 * e.k * e.k * e.second_kind));
  const double harris_n_per_mm1_5 = 2.15e5 / std::sqrt(sum_rho_per_mm) / std::pow(delta_star, 1.5);
  const double harris = harris_n_per_mm1_5 * std::pow(1e3, 1.5);  // N/mm^1.5 → N/m^1.5
  EXPECT_REL_NEAR(harris, 2.551e10, 0.001);
  EXPECT_REL_NEAR(hamrock, 2.557e10, 0.001);
  EXPECT_REL_NEAR(harris, hamrock, 0.01);
}

TEST(ContactStiffnessTest, HertzConstantFormula) {
  // K_c = π k E' √(2εR/(9F³)) with made-up inputs, by hand.
  ContactGeometry c;
  c.effective_radius_m = 2e-3;
  Ellipticity e;
  e.k = 4.0;
  e.first_kind = 2.5;
  e.second_kind = 1.1;
  EXPECT_REL_NEAR(HertzConstant(c, e, 2e11),
                  kPi * 4.0 * 2e11 * std::sqrt(2 * 1.1 * 2e-3 / (9 * 2.5 * 2.5 * 2.5)), 1e-14);
}

TEST(HertzLawTest, TangentStiffnessIsTheDerivativeOfTheLaw) {
  // k_H = dQ/dδ of Q = K δ^1.5; compared with a central difference in δ (1e-6 relative step).
  const double k = 9.30e9;
  for (double load : {10.0, 100.0, 244.0, 500.0, 2000.0}) {
    const double delta = HertzDeflection(k, load);
    const double step = 1e-6 * delta;
    const double numeric =
        (k * std::pow(delta + step, 1.5) - k * std::pow(delta - step, 1.5)) / (2 * step);
    EXPECT_REL_NEAR(HertzTangentStiffness(k, load), numeric, 1e-6) << "Q = " << load;
    EXPECT_REL_NEAR(HertzTangentStiffness(k, load), 1.5 * k * std::sqrt(delta), 1e-12);
  }
}

TEST(HertzLawTest, DeflectionInvertsTheLaw) {
  const double k = 2.56e10;
  for (double load : {1.0, 244.0, 5000.0}) {
    const double delta = HertzDeflection(k, load);
    EXPECT_REL_NEAR(k * std::pow(delta, 1.5), load, 1e-13);
  }
  // A 6205 ball at 244 N (the Q_max of docs/model.md §2) with K_b = 9.3e9: δ = (244/9.3e9)^⅔, by hand
  // 8.830 µm.
  EXPECT_REL_NEAR(HertzDeflection(9.3e9, 244.0), 8.830e-6, 1e-3);
}

TEST(HertzLawTest, NoLoadNoContact) {
  EXPECT_EQ(HertzDeflection(9.3e9, 0.0), 0.0);
  EXPECT_EQ(HertzDeflection(9.3e9, -5.0), 0.0);
  EXPECT_EQ(HertzTangentStiffness(9.3e9, 0.0), 0.0);
  EXPECT_EQ(HertzTangentStiffness(9.3e9, -5.0), 0.0);
}

}  // namespace
}  // namespace bearingcal
