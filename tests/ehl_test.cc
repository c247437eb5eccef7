// Isothermal EHL film and comprehensive stiffness of the SKF 6205: numbers from
// docs/model.md §3 unless noted. Paper conditions: f = 0.52, u = 3 m/s,
// η₀ = 0.05 Pa·s, α_p = 2.2e-8 m²/N, E' = 2.2857e11 Pa.
#include "model/ehl.h"

#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "model/bearing.h"
#include "model/contact.h"

namespace bearingcal {
namespace {

// Relative-error matcher: |actual − expected| ≤ tol·|expected|.
#define EXPECT_REL_NEAR(actual, expected, tol) \
  EXPECT_NEAR((actual), (expected), (tol)*std::fabs(static_cast<double>(expected)))

constexpr double kPaperSpeed = 3.0;  // m/s, docs/model.md §3.1

// One race contact of the 6205 with everything FilmThickness needs.
struct Race {
  ContactGeometry geometry;
  double k;
  double e_prime;
};

Race MakeRace(RaceSide side, const BearingGeometry& g = Skf6205()) {
  Race r;
  r.geometry = RaceContactGeometry(g, side);
  r.k = ComputeEllipticity(r.geometry, EllipticityMethod::kExact).k;
  r.e_prime = EffectiveModulus(g.ball_material, g.race_material);
  return r;
}

double Film(const Race& r, const Lubricant& lub, double u, double q, FilmFormula formula) {
  return FilmThickness(r.geometry, r.k, r.e_prime, lub, u, q, formula);
}

TEST(LubricantTest, DefaultsAreThePaperOil) {
  const Lubricant lub;
  EXPECT_DOUBLE_EQ(lub.viscosity_pa_s, 0.05);
  EXPECT_DOUBLE_EQ(lub.pressure_viscosity_m2_per_n, 2.2e-8);
  std::string error;
  EXPECT_TRUE(lub.IsValid(&error)) << error;
  EXPECT_TRUE(lub.IsValid(nullptr));
}

TEST(LubricantTest, RejectsUnphysicalValues) {
  std::string error;
  Lubricant lub;
  lub.viscosity_pa_s = -0.05;
  EXPECT_FALSE(lub.IsValid(&error));
  EXPECT_NE(error.find("viscosity"), std::string::npos) << error;
  EXPECT_NE(error.find("Pa"), std::string::npos) << error;  // states the unit and typical range
  EXPECT_FALSE(lub.IsValid(nullptr));

  lub.viscosity_pa_s = std::nan("");
  error.clear();
  EXPECT_FALSE(lub.IsValid(&error));
  EXPECT_NE(error.find("viscosity"), std::string::npos) << error;

  lub = Lubricant();
  lub.pressure_viscosity_m2_per_n = 0.0;
  error.clear();
  EXPECT_FALSE(lub.IsValid(&error));
  EXPECT_NE(error.find("pressure-viscosity"), std::string::npos) << error;

  lub.pressure_viscosity_m2_per_n = HUGE_VAL;
  EXPECT_FALSE(lub.IsValid(&error));
}

TEST(FilmGroupsTest, PaperValuesAt500N) {
  // docs/model.md §3.1: G = 5029; at u = 3 m/s U_i = 2.08e-10, U_o = 1.37e-10; at 500 N
  // W_i = 2.19e-4, W_o = 9.58e-5.
  const Lubricant lub;
  const Race in = MakeRace(RaceSide::kInner);
  const Race out = MakeRace(RaceSide::kOuter);
  const FilmGroups gi = ComputeFilmGroups(in.geometry, in.e_prime, lub, kPaperSpeed, 500.0);
  const FilmGroups go = ComputeFilmGroups(out.geometry, out.e_prime, lub, kPaperSpeed, 500.0);
  EXPECT_REL_NEAR(gi.material, 5029.0, 1e-3);
  EXPECT_REL_NEAR(go.material, 5029.0, 1e-3);
  EXPECT_REL_NEAR(gi.speed, 2.08e-10, 0.005);
  EXPECT_REL_NEAR(go.speed, 1.37e-10, 0.005);
  EXPECT_REL_NEAR(gi.load, 2.19e-4, 0.005);
  EXPECT_REL_NEAR(go.load, 9.58e-5, 0.005);
  // Definitions, by hand.
  EXPECT_REL_NEAR(gi.speed, 0.05 * 3.0 / (in.e_prime * in.geometry.rx_m), 1e-14);
  EXPECT_REL_NEAR(gi.load, 500.0 / (in.e_prime * in.geometry.rx_m * in.geometry.rx_m), 1e-14);
  EXPECT_REL_NEAR(gi.material, 2.2e-8 * in.e_prime, 1e-14);
}

TEST(FilmThicknessTest, FormulaByHand) {
  // h_min = R_x 3.63 U^0.68 G^0.49 W^−0.073 (1 − e^(−0.68k)),
  // h_c = R_x 2.69 U^0.67 G^0.53 W^−0.067 (1 − 0.61 e^(−0.73k)) (docs/model.md §3.1).
  const Lubricant lub;
  const Race in = MakeRace(RaceSide::kInner);
  const FilmGroups g = ComputeFilmGroups(in.geometry, in.e_prime, lub, kPaperSpeed, 500.0);
  const double rx = in.geometry.rx_m;
  EXPECT_REL_NEAR(Film(in, lub, kPaperSpeed, 500.0, FilmFormula::kMinimum),
                  rx * 3.63 * std::pow(g.speed, 0.68) * std::pow(g.material, 0.49) *
                      std::pow(g.load, -0.073) * (1 - std::exp(-0.68 * in.k)),
                  1e-14);
  EXPECT_REL_NEAR(Film(in, lub, kPaperSpeed, 500.0, FilmFormula::kCentral),
                  rx * 2.69 * std::pow(g.speed, 0.67) * std::pow(g.material, 0.53) *
                      std::pow(g.load, -0.067) * (1 - 0.61 * std::exp(-0.73 * in.k)),
                  1e-14);
  EXPECT_DOUBLE_EQ(FilmLoadExponent(FilmFormula::kMinimum), 0.073);
  EXPECT_DOUBLE_EQ(FilmLoadExponent(FilmFormula::kCentral), 0.067);
}

// One row of the docs/model.md §3.3 table (u = 3 m/s, f = 0.52, minimum-film stiffness).
struct TableRow {
  double load_n;
  double h_min_i_um, h_c_i_um, h_min_o_um, h_c_o_um;
  double k_h_i, k_f_i, k_h_o, k_f_o, k_hertz, k_film, ratio;
};

const std::vector<TableRow>& ModelTable() {
  static const std::vector<TableRow> rows = {
      {100, 0.404, 0.496, 0.488, 0.600, 6.04e7, 3.39e9, 6.28e7, 2.81e9, 3.08e7, 3.02e7, 0.980},
      {300, 0.373, 0.461, 0.450, 0.557, 8.72e7, 1.10e10, 9.06e7, 9.13e9, 4.44e7, 4.40e7, 0.991},
      {500, 0.360, 0.446, 0.434, 0.538, 1.03e8, 1.91e10, 1.07e8, 1.58e10, 5.27e7, 5.23e7, 0.994},
      {600, 0.355, 0.440, 0.428, 0.532, 1.10e8, 2.32e10, 1.14e8, 1.92e10, 5.60e7, 5.57e7, 0.995},
      {1000, 0.342, 0.425, 0.412, 0.514, 1.30e8, 4.01e10, 1.35e8, 3.32e10, 6.64e7, 6.61e7, 0.996},
      {1200, 0.337, 0.420, 0.407, 0.508, 1.38e8, 4.87e10, 1.44e8, 4.04e10, 7.05e7, 7.03e7, 0.997},
      {2000, 0.325, 0.406, 0.392, 0.491, 1.64e8, 8.43e10, 1.71e8, 6.99e10, 8.36e7, 8.34e7, 0.998},
  };
  return rows;
}

TEST(BallStiffnessTest, ReproducesModelTable) {
  // docs/model.md §3.3 table, every row and column, within 3 % (the table has 3 significant figures;
  // the largest deviation measured is 0.3 %). The ratio column within 0.003 absolute.
  const BearingGeometry g = Skf6205();
  const Lubricant lub;
  const Race in = MakeRace(RaceSide::kInner);
  const Race out = MakeRace(RaceSide::kOuter);
  for (const TableRow& r : ModelTable()) {
    SCOPED_TRACE("Q = " + std::to_string(r.load_n) + " N");
    const BallStiffness b =
        ComputeBallStiffness(g, lub, kPaperSpeed, r.load_n, FilmFormula::kMinimum);
    EXPECT_REL_NEAR(b.film_inner_m, r.h_min_i_um * 1e-6, 0.03);
    EXPECT_REL_NEAR(b.film_outer_m, r.h_min_o_um * 1e-6, 0.03);
    EXPECT_REL_NEAR(Film(in, lub, kPaperSpeed, r.load_n, FilmFormula::kCentral), r.h_c_i_um * 1e-6,
                    0.03);
    EXPECT_REL_NEAR(Film(out, lub, kPaperSpeed, r.load_n, FilmFormula::kCentral), r.h_c_o_um * 1e-6,
                    0.03);
    EXPECT_REL_NEAR(b.hertz_inner_n_per_m, r.k_h_i, 0.03);
    EXPECT_REL_NEAR(b.film_stiffness_inner_n_per_m, r.k_f_i, 0.03);
    EXPECT_REL_NEAR(b.hertz_outer_n_per_m, r.k_h_o, 0.03);
    EXPECT_REL_NEAR(b.film_stiffness_outer_n_per_m, r.k_f_o, 0.03);
    EXPECT_REL_NEAR(b.hertz_only_n_per_m, r.k_hertz, 0.03);
    EXPECT_REL_NEAR(b.comprehensive_n_per_m, r.k_film, 0.03);
    EXPECT_NEAR(b.comprehensive_n_per_m / b.hertz_only_n_per_m, r.ratio, 0.003);
  }
}

TEST(BallStiffnessTest, ConsistentWithItsParts) {
  // Series laws of docs/model.md §3.3 and the per-race Hertz constants of §2.
  const BearingGeometry g = Skf6205();
  const BearingContactStiffness s = ComputeContactStiffness(g);
  const double q = 500.0;
  const BallStiffness b =
      ComputeBallStiffness(g, Lubricant(), kPaperSpeed, q, FilmFormula::kMinimum);
  EXPECT_REL_NEAR(b.hertz_inner_n_per_m, HertzTangentStiffness(s.inner_n_per_m1_5, q), 1e-14);
  EXPECT_REL_NEAR(b.hertz_outer_n_per_m, HertzTangentStiffness(s.outer_n_per_m1_5, q), 1e-14);
  EXPECT_REL_NEAR(b.film_stiffness_inner_n_per_m, q / (0.073 * b.film_inner_m), 1e-14);
  EXPECT_REL_NEAR(b.hertz_only_n_per_m, 1 / (1 / b.hertz_inner_n_per_m + 1 / b.hertz_outer_n_per_m),
                  1e-14);
  EXPECT_REL_NEAR(b.comprehensive_n_per_m,
                  1 / (1 / b.hertz_inner_n_per_m + 1 / b.film_stiffness_inner_n_per_m +
                       1 / b.hertz_outer_n_per_m + 1 / b.film_stiffness_outer_n_per_m),
                  1e-14);
  // The Hertz-only ball stiffness is the tangent of the lumped law Q = K_b δ^1.5.
  EXPECT_REL_NEAR(b.hertz_only_n_per_m, HertzTangentStiffness(s.combined_n_per_m1_5, q), 1e-12);
  // docs/model.md §3.4 (b): the equivalent constant K_eff = [k_ball/(1.5 Q^⅓)]^1.5 is 0.991 K_b.
  const double k_eff = std::pow(b.comprehensive_n_per_m / (1.5 * std::cbrt(q)), 1.5);
  EXPECT_NEAR(k_eff / s.combined_n_per_m1_5, 0.991, 0.001);
}

TEST(BallStiffnessTest, FilmBarelySoftensTheBall) {
  // docs/model.md §3.3: Hertz-dominated. Over the table's range (100–2000 N) the ratio is ≥ 0.97:
  // 0.980 at 100 N, 0.998 at 2000 N, rising with load towards 1.
  const BearingGeometry g = Skf6205();
  const Lubricant lub;
  double previous = 0.0;
  for (double q : {100.0, 300.0, 500.0, 1000.0, 2000.0, 5000.0}) {
    const BallStiffness b = ComputeBallStiffness(g, lub, kPaperSpeed, q, FilmFormula::kMinimum);
    const double ratio = b.comprehensive_n_per_m / b.hertz_only_n_per_m;
    EXPECT_GE(ratio, 0.97) << "Q = " << q;
    EXPECT_LT(ratio, 1.0) << "Q = " << q;
    EXPECT_GT(ratio, previous) << "Q = " << q;
    previous = ratio;
    if (q == 100.0) {
      EXPECT_NEAR(ratio, 0.980, 0.003);
    }
    if (q == 2000.0) {
      EXPECT_NEAR(ratio, 0.998, 0.003);
    }
  }
  // Beyond the reconstruction notes that docs/model.md started from, computed here: the film compliance grows like Q^−1.073 against Q^−1/3 for
  // Hertz, so lightly loaded balls see a larger film share: 0.968 at 50 N, 0.901 at 10 N. The
  // ratio drops below 0.97 near 56 N; "≥ 0.97" is a statement about the loaded zone only.
  const BallStiffness light =
      ComputeBallStiffness(g, lub, kPaperSpeed, 50.0, FilmFormula::kMinimum);
  EXPECT_NEAR(light.comprehensive_n_per_m / light.hertz_only_n_per_m, 0.968, 0.001);
  const BallStiffness tiny = ComputeBallStiffness(g, lub, kPaperSpeed, 10.0, FilmFormula::kMinimum);
  EXPECT_NEAR(tiny.comprehensive_n_per_m / tiny.hertz_only_n_per_m, 0.901, 0.001);
}

TEST(BallStiffnessTest, CentralFilmGivesLowerFilmStiffness) {
  // docs/model.md §3.4: Q/(0.067 h_c) is ≈ 12 % below Q/(0.073 h_min) at 500 N and 3 m/s (computed:
  // 0.879); the effect on k_ball is negligible. §3.4 also gives h_min,i + h_min,o ≈ 0.79 µm
  // (≈ 0.98 µm with h_c).
  const BearingGeometry g = Skf6205();
  const Lubricant lub;
  const BallStiffness bm = ComputeBallStiffness(g, lub, kPaperSpeed, 500.0, FilmFormula::kMinimum);
  const BallStiffness bc = ComputeBallStiffness(g, lub, kPaperSpeed, 500.0, FilmFormula::kCentral);
  EXPECT_NEAR(bc.film_stiffness_inner_n_per_m / bm.film_stiffness_inner_n_per_m, 0.88, 0.01);
  EXPECT_NEAR(bc.film_stiffness_outer_n_per_m / bm.film_stiffness_outer_n_per_m, 0.88, 0.01);
  EXPECT_REL_NEAR(bc.comprehensive_n_per_m, bm.comprehensive_n_per_m, 0.002);
  EXPECT_REL_NEAR(bm.film_inner_m + bm.film_outer_m, 0.79e-6, 0.01);
  EXPECT_REL_NEAR(bc.film_inner_m + bc.film_outer_m, 0.98e-6, 0.01);
}

TEST(BallStiffnessTest, KinematicSpeed) {
  // docs/model.md §3.1/§3.3: at 1772 rpm u = 1.736 m/s; the films are ≈ 31 % thinner than at 3 m/s
  // (h_min,i = 0.248 µm at 500 N) and k_f is ≈ 45 % higher.
  const BearingGeometry g = Skf6205();
  const Lubricant lub;
  const double u = KinematicEntrainmentSpeed(g, 1772.0);
  EXPECT_REL_NEAR(u, 1.736, 0.001);
  const BallStiffness slow = ComputeBallStiffness(g, lub, u, 500.0, FilmFormula::kMinimum);
  const BallStiffness fast =
      ComputeBallStiffness(g, lub, kPaperSpeed, 500.0, FilmFormula::kMinimum);
  EXPECT_REL_NEAR(slow.film_inner_m, 0.248e-6, 0.01);
  EXPECT_NEAR(1 - slow.film_inner_m / fast.film_inner_m, 0.31, 0.01);
  EXPECT_NEAR(slow.film_stiffness_inner_n_per_m / fast.film_stiffness_inner_n_per_m, 1.45, 0.01);
}

TEST(BallStiffnessTest, NoLoadNoStiffness) {
  const BallStiffness b =
      ComputeBallStiffness(Skf6205(), Lubricant(), kPaperSpeed, 0.0, FilmFormula::kMinimum);
  EXPECT_EQ(b.comprehensive_n_per_m, 0.0);
  EXPECT_EQ(b.hertz_only_n_per_m, 0.0);
  EXPECT_EQ(b.film_inner_m, 0.0);
}

TEST(BallStiffnessTest, StandingContactHasNoFilmCompliance) {
  // u = 0: no film, k_f = inf, and the comprehensive stiffness falls back to Hertz only.
  const BallStiffness b =
      ComputeBallStiffness(Skf6205(), Lubricant(), 0.0, 500.0, FilmFormula::kMinimum);
  EXPECT_EQ(b.film_inner_m, 0.0);
  EXPECT_TRUE(std::isinf(b.film_stiffness_inner_n_per_m));
  EXPECT_DOUBLE_EQ(b.comprehensive_n_per_m, b.hertz_only_n_per_m);
}

TEST(FilmThicknessTest, Trends) {
  // h falls with load, grows with speed, η₀ and α_p (docs/model.md §3.1 exponents).
  const Race in = MakeRace(RaceSide::kInner);
  const Lubricant base;
  for (FilmFormula formula : {FilmFormula::kMinimum, FilmFormula::kCentral}) {
    const double h = Film(in, base, kPaperSpeed, 500.0, formula);
    EXPECT_LT(Film(in, base, kPaperSpeed, 1000.0, formula), h);
    EXPECT_GT(Film(in, base, kPaperSpeed, 250.0, formula), h);
    EXPECT_GT(Film(in, base, 2 * kPaperSpeed, 500.0, formula), h);
    EXPECT_LT(Film(in, base, 0.5 * kPaperSpeed, 500.0, formula), h);
    Lubricant thick = base;
    thick.viscosity_pa_s *= 2;
    EXPECT_GT(Film(in, thick, kPaperSpeed, 500.0, formula), h);
    Lubricant stiff = base;
    stiff.pressure_viscosity_m2_per_n *= 2;
    EXPECT_GT(Film(in, stiff, kPaperSpeed, 500.0, formula), h);
  }
}

TEST(FilmThicknessTest, ExactPowerLaws) {
  // Minimum film: h ∝ u^0.68 η₀^0.68 α_p^0.49 Q^−0.073 exactly; central: u^0.67 ... Q^−0.067.
  const Race in = MakeRace(RaceSide::kInner);
  const Lubricant base;
  const double h = Film(in, base, kPaperSpeed, 500.0, FilmFormula::kMinimum);
  EXPECT_NEAR(Film(in, base, 2 * kPaperSpeed, 500.0, FilmFormula::kMinimum) / h,
              std::pow(2.0, 0.68), 1e-9);
  Lubricant thick = base;
  thick.viscosity_pa_s *= 2;
  EXPECT_NEAR(Film(in, thick, kPaperSpeed, 500.0, FilmFormula::kMinimum) / h, std::pow(2.0, 0.68),
              1e-9);
  Lubricant stiff = base;
  stiff.pressure_viscosity_m2_per_n *= 2;
  EXPECT_NEAR(Film(in, stiff, kPaperSpeed, 500.0, FilmFormula::kMinimum) / h, std::pow(2.0, 0.49),
              1e-9);
  EXPECT_NEAR(Film(in, base, kPaperSpeed, 1000.0, FilmFormula::kMinimum) / h, std::pow(2.0, -0.073),
              1e-9);
  const double hc = Film(in, base, kPaperSpeed, 500.0, FilmFormula::kCentral);
  EXPECT_NEAR(Film(in, base, 2 * kPaperSpeed, 500.0, FilmFormula::kCentral) / hc,
              std::pow(2.0, 0.67), 1e-9);
  // Rolling direction does not matter.
  EXPECT_DOUBLE_EQ(Film(in, base, -kPaperSpeed, 500.0, FilmFormula::kMinimum), h);
}

TEST(FilmThicknessTest, OuterFilmThickerThanInner) {
  // From the table of docs/model.md §3.3: h_min,o/h_min,i = 0.434/0.360 ≈ 1.20 at every load (the
  // larger R_x,o outweighs the smaller U_o and k_o). MDPI (S18) quotes ≈ +13 % for its bearing.
  const Race in = MakeRace(RaceSide::kInner);
  const Race out = MakeRace(RaceSide::kOuter);
  const Lubricant lub;
  for (double q : {100.0, 500.0, 2000.0}) {
    const double ratio = Film(out, lub, kPaperSpeed, q, FilmFormula::kMinimum) /
                         Film(in, lub, kPaperSpeed, q, FilmFormula::kMinimum);
    EXPECT_GT(ratio, 1.0);
    EXPECT_NEAR(ratio, 1.20, 0.02) << "Q = " << q;
  }
}

TEST(FilmThicknessTest, ExactOrFitEllipticityBarelyMatters) {
  // docs/model.md §3.1: Hamrock–Dowson used k ≈ 1.03 α_r^0.64; the exact k changes h by < 0.5 %.
  const Lubricant lub;
  for (RaceSide side : {RaceSide::kInner, RaceSide::kOuter}) {
    const Race r = MakeRace(side);
    const double k_fit = 1.03 * std::pow(r.geometry.radius_ratio, 0.64);
    for (FilmFormula formula : {FilmFormula::kMinimum, FilmFormula::kCentral}) {
      EXPECT_REL_NEAR(FilmThickness(r.geometry, k_fit, r.e_prime, lub, kPaperSpeed, 500.0, formula),
                      Film(r, lub, kPaperSpeed, 500.0, formula), 0.005);
    }
  }
}

TEST(FilmThicknessTest, NoLoadNoFilm) {
  const Race in = MakeRace(RaceSide::kInner);
  EXPECT_EQ(Film(in, Lubricant(), kPaperSpeed, 0.0, FilmFormula::kMinimum), 0.0);
  EXPECT_EQ(Film(in, Lubricant(), kPaperSpeed, -1.0, FilmFormula::kCentral), 0.0);
}

TEST(FilmStiffnessTest, IsTheDerivativeOfTheFilmLaw) {
  // docs/model.md §3.2: k_f = |dQ/dh| = Q/(e h). Numerical dh/dQ of the formula by a central
  // difference (1e-4 relative step in Q; truncation error ~1e-9), inverted.
  const Lubricant lub;
  for (RaceSide side : {RaceSide::kInner, RaceSide::kOuter}) {
    const Race r = MakeRace(side);
    for (FilmFormula formula : {FilmFormula::kMinimum, FilmFormula::kCentral}) {
      for (double q : {100.0, 500.0, 2000.0}) {
        const double step = 1e-4 * q;
        const double dh_dq = (Film(r, lub, kPaperSpeed, q + step, formula) -
                              Film(r, lub, kPaperSpeed, q - step, formula)) /
                             (2 * step);
        const double h = Film(r, lub, kPaperSpeed, q, formula);
        EXPECT_REL_NEAR(FilmStiffness(q, h, formula), 1.0 / std::fabs(dh_dq), 1e-6);
      }
    }
  }
  EXPECT_REL_NEAR(FilmStiffness(500.0, 0.36e-6, FilmFormula::kMinimum), 500.0 / (0.073 * 0.36e-6),
                  1e-14);
  EXPECT_EQ(FilmStiffness(0.0, 0.36e-6, FilmFormula::kMinimum), 0.0);
  EXPECT_TRUE(std::isinf(FilmStiffness(500.0, 0.0, FilmFormula::kMinimum)));
}

}  // namespace
}  // namespace bearingcal
