// AttributeGap against closed forms: Shapley values of small games written out by hand, the
// ordered fallback, grouping of parameters into mechanisms, and the spread over the covariance
// draws of a gap that is linear in the solver variables (whose standard deviation is √(aᵀCa)).
#include "calibrate/gap_attribution.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "calibrate/parameters.h"
#include "gtest/gtest.h"

namespace bearingcal {
namespace {

FreeParameter Param(const std::string& name, double lower, double upper) {
  FreeParameter p;
  std::string error;
  EXPECT_TRUE(MakeFreeParameter(name, std::sqrt(lower * upper), lower, upper, "test", &p, &error))
      << error;
  return p;
}

// A gap read from which parameters are "on" (at 2, the fitted value) rather than "off" (at 1).
double On(double v) { return v > 1.5 ? 1.0 : 0.0; }

TEST(GapAttributionTest, TwoMechanismsGetTheirShapleyValues) {
  // v(∅) = 4, v({stiffness}) = 2, v({mass}) = 3, v(both) = 0:
  // φ_stiffness = ½[(2 − 4) + (0 − 3)] = −2.5, φ_mass = ½[(3 − 4) + (0 − 2)] = −1.5.
  const std::vector<FreeParameter> free = {Param("path_mode1_frequency_hz", 0.5, 4),
                                           Param("path_mode1_mass_kg", 0.5, 4)};
  const GapFunction gap = [](const std::vector<double>& v, double* g) {
    const double a = On(v[0]), b = On(v[1]);
    *g = 4 - 2 * a - 1 * b - 1 * a * b;
    return true;
  };
  GapAttribution out;
  std::string error;
  ASSERT_TRUE(AttributeGap(gap, free, {1, 1}, {2, 2}, {}, AttributionOptions(), &out, &error))
      << error;
  EXPECT_EQ(out.method, "order-averaged (Shapley) over the mechanisms");
  ASSERT_EQ(out.shares.size(), 2u);
  EXPECT_EQ(out.shares[0].mechanism, "stiffness");
  EXPECT_EQ(out.shares[1].mechanism, "effective mass");
  EXPECT_DOUBLE_EQ(out.shares[0].share_db, -2.5);
  EXPECT_DOUBLE_EQ(out.shares[1].share_db, -1.5);
  EXPECT_DOUBLE_EQ(out.nominal_gap_db, 4.0);
  EXPECT_DOUBLE_EQ(out.calibrated_gap_db, 0.0);
  EXPECT_EQ(out.draws, 0);  // no covariance: no spread
  EXPECT_TRUE(std::isnan(out.shares[0].share_sd_db));
}

TEST(GapAttributionTest, ParametersOfOneMechanismMoveTogether) {
  // Two frequencies are one mechanism (stiffness), the mass another; an interaction of +4
  // between the first frequency and the mass is split evenly: v(∅) = 10, v(stiffness) = 7,
  // v(mass) = 7, v(both) = 8, so both shares are ½[(7 − 10) + (8 − 7)] = −1.
  const std::vector<FreeParameter> free = {Param("path_mode1_frequency_hz", 0.5, 4),
                                           Param("path_mode1_mass_kg", 0.5, 4),
                                           Param("path_mode2_frequency_hz", 0.5, 4)};
  const GapFunction gap = [](const std::vector<double>& v, double* g) {
    const double a = On(v[0]), c = On(v[1]), b = On(v[2]);
    *g = 10 - 1 * a - 2 * b - 3 * c + 4 * a * c;
    return true;
  };
  GapAttribution out;
  std::string error;
  ASSERT_TRUE(AttributeGap(gap, free, {1, 1, 1}, {2, 2, 2}, {}, AttributionOptions(), &out, &error))
      << error;
  ASSERT_EQ(out.shares.size(), 2u);
  EXPECT_EQ(out.shares[0].parameters,
            (std::vector<std::string>{"path_mode1_frequency_hz", "path_mode2_frequency_hz"}));
  EXPECT_DOUBLE_EQ(out.shares[0].share_db, -1.0);
  EXPECT_DOUBLE_EQ(out.shares[1].share_db, -1.0);
  EXPECT_DOUBLE_EQ(out.calibrated_gap_db, 8.0);
}

TEST(GapAttributionTest, ThreeMechanismGameMatchesTheWrittenOutSum) {
  // v(S) = 9 − 3·[s] − 2·[d] − 1·[m] + 3·[s][d][m]: the three-way term goes one third to each.
  const std::vector<FreeParameter> free = {Param("path_mode1_frequency_hz", 0.5, 4),
                                           Param("path_mode1_damping_ratio", 0.5, 4),
                                           Param("path_mode1_mass_kg", 0.5, 4)};
  const GapFunction gap = [](const std::vector<double>& v, double* g) {
    const double s = On(v[0]), d = On(v[1]), m = On(v[2]);
    *g = 9 - 3 * s - 2 * d - 1 * m + 3 * s * d * m;
    return true;
  };
  GapAttribution out;
  std::string error;
  ASSERT_TRUE(AttributeGap(gap, free, {1, 1, 1}, {2, 2, 2}, {}, AttributionOptions(), &out, &error));
  ASSERT_EQ(out.shares.size(), 3u);
  EXPECT_EQ(out.shares[1].mechanism, "damping");
  EXPECT_NEAR(out.shares[0].share_db, -3 + 1.0, 1e-12);
  EXPECT_NEAR(out.shares[1].share_db, -2 + 1.0, 1e-12);
  EXPECT_NEAR(out.shares[2].share_db, -1 + 1.0, 1e-12);
}

TEST(GapAttributionTest, ManyMechanismsAreOrdered) {
  // Seven mechanisms (above kMaxShapleyMechanisms): switched on in the parameters' order, so an
  // interaction between the first and the last goes wholly to the last.
  const std::vector<std::string> names = {"path_mode1_frequency_hz", "path_mode1_damping_ratio",
                                          "path_mode1_mass_kg",      "contact_stiffness_scale",
                                          "friction_coefficient",    "defect_depth",
                                          "radial_load"};
  std::vector<FreeParameter> free;
  for (const std::string& n : names) free.push_back(Param(n, 0.5, 4));
  const GapFunction gap = [](const std::vector<double>& v, double* g) {
    *g = 20;
    for (size_t i = 0; i < v.size(); ++i) *g -= (i + 1) * On(v[i]);
    *g += 5 * On(v[0]) * On(v[6]);
    return true;
  };
  GapAttribution out;
  std::string error;
  ASSERT_TRUE(AttributeGap(gap, free, std::vector<double>(7, 1), std::vector<double>(7, 2), {},
                           AttributionOptions(), &out, &error));
  EXPECT_EQ(out.method, "ordered (mechanisms switched on in the parameters' order)");
  ASSERT_EQ(out.shares.size(), 7u);
  EXPECT_EQ(out.shares[6].mechanism, "load");
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(out.shares[i].share_db, -(i + 1.0)) << i;
  EXPECT_DOUBLE_EQ(out.shares[6].share_db, -7.0 + 5.0);
}

TEST(GapAttributionTest, SpreadOfALinearGapIsTheDeltaMethodsOne) {
  // g = 3 + a·z with z = ln(value) (both parameters log-scaled): the shares are a_i Δz_i exactly,
  // and the spreads scaled by √k are each share's |a_i| √(k C_ii) and the calibrated gap's
  // √(k aᵀCa).
  const std::vector<FreeParameter> free = {Param("path_mode1_frequency_hz", 1e-3, 1e3),
                                           Param("path_mode1_mass_kg", 1e-3, 1e3)};
  const double a0 = 2.0, a1 = -1.5;
  const GapFunction gap = [&](const std::vector<double>& v, double* g) {
    *g = 3 + a0 * std::log(v[0]) + a1 * std::log(v[1]);
    return true;
  };
  const std::vector<double> C = {0.04, 0.018, 0.018, 0.09};  // ρ = 0.3
  AttributionOptions o;
  o.draws = 4000;
  o.covariance_inflation = 2.0;
  o.threads = 2;
  GapAttribution out;
  std::string error;
  ASSERT_TRUE(AttributeGap(gap, free, {1, 1}, {std::exp(0.5), std::exp(-1.0)}, C, o, &out, &error));
  EXPECT_NEAR(out.shares[0].share_db, a0 * 0.5, 1e-12);
  EXPECT_NEAR(out.shares[1].share_db, a1 * -1.0, 1e-12);
  EXPECT_EQ(out.draws, 4000);
  // Sampling error of a standard deviation from 4000 draws: 1/√8000 ≈ 1.1 %; allow 5 %.
  EXPECT_NEAR(out.shares[0].share_sd_db, std::abs(a0) * std::sqrt(2 * C[0]),
              0.05 * std::abs(a0) * std::sqrt(2 * C[0]));
  EXPECT_NEAR(out.shares[1].share_sd_db, std::abs(a1) * std::sqrt(2 * C[3]),
              0.05 * std::abs(a1) * std::sqrt(2 * C[3]));
  const double var = 2 * (a0 * a0 * C[0] + 2 * a0 * a1 * C[1] + a1 * a1 * C[3]);
  EXPECT_NEAR(out.calibrated_gap_sd_db, std::sqrt(var), 0.05 * std::sqrt(var));
  // The same seed gives the same spread, whatever the threads.
  GapAttribution again;
  o.threads = 1;
  ASSERT_TRUE(AttributeGap(gap, free, {1, 1}, {std::exp(0.5), std::exp(-1.0)}, C, o, &again, &error));
  EXPECT_EQ(again.shares[0].share_sd_db, out.shares[0].share_sd_db);
}

TEST(GapAttributionTest, FailuresAreReportedOrCounted) {
  const std::vector<FreeParameter> free = {Param("radial_load", 1, 1e4)};
  GapAttribution out;
  std::string error;
  // The model failing at the fitted point: no attribution, a message.
  const GapFunction fails_at_fit = [](const std::vector<double>& v, double* g) {
    *g = 1;
    return v[0] < 150;
  };
  EXPECT_FALSE(AttributeGap(fails_at_fit, free, {100}, {200}, {}, AttributionOptions(), &out, &error));
  EXPECT_NE(error.find("failed"), std::string::npos) << error;
  // Failing in part of the draws: those are left out and counted.
  const GapFunction fails_above = [](const std::vector<double>& v, double* g) {
    *g = std::log(v[0]);
    return v[0] < 210;
  };
  AttributionOptions o;
  o.draws = 200;
  ASSERT_TRUE(AttributeGap(fails_above, free, {100}, {200}, {0.01}, o, &out, &error)) << error;
  EXPECT_GT(out.draws_failed, 40);  // P(z > ẑ + ln 1.05 = 0.49 σ) ≈ 0.31
  EXPECT_LT(out.draws_failed, 100);
  EXPECT_EQ(out.draws + out.draws_failed, 200);
  // Inconsistent sizes.
  EXPECT_FALSE(AttributeGap(fails_above, free, {100, 1}, {200}, {}, o, &out, &error));
}

TEST(GapAttributionTest, AParameterMayNameItsMechanism) {
  // The second frequency counted as an effective mass: it joins the mass's group, and the three
  // parameters form two mechanisms whose shares are the sums of their parameters' effects.
  std::vector<FreeParameter> free = {Param("path_mode1_frequency_hz", 0.5, 4),
                                     Param("path_mode1_mass_kg", 0.5, 4),
                                     Param("path_mode2_frequency_hz", 0.5, 4)};
  free[2].mechanism = "effective mass";
  const GapFunction gap = [](const std::vector<double>& v, double* g) {
    *g = 10 - 1 * On(v[0]) - 2 * On(v[1]) - 3 * On(v[2]);
    return true;
  };
  GapAttribution out;
  std::string error;
  ASSERT_TRUE(AttributeGap(gap, free, {1, 1, 1}, {2, 2, 2}, {}, AttributionOptions(), &out, &error));
  ASSERT_EQ(out.shares.size(), 2u);
  EXPECT_EQ(out.shares[1].mechanism, "effective mass");
  EXPECT_EQ(out.shares[1].parameters,
            (std::vector<std::string>{"path_mode1_mass_kg", "path_mode2_frequency_hz"}));
  EXPECT_DOUBLE_EQ(out.shares[0].share_db, -1.0);
  EXPECT_DOUBLE_EQ(out.shares[1].share_db, -5.0);
}

TEST(GapAttributionTest, MechanismNames) {
  for (const ParameterInfo& p : AllParameters()) {  // every default is a name a config may give
    const std::vector<std::string>& names = MechanismNames();
    EXPECT_NE(std::find(names.begin(), names.end(), MechanismOf(p.id)), names.end()) << p.name;
  }
  EXPECT_EQ(MechanismOf(ParameterId::kRadialLoad), "load");
  EXPECT_EQ(MechanismOf(ParameterId::kSensorGain), "sensor gain (not physics)");
  EXPECT_EQ(MechanismOf(ParameterId::kPathMode3Mass), "effective mass");
  EXPECT_EQ(MechanismOf(ParameterId::kPathMode4DampingRatio), "damping");
  EXPECT_EQ(MechanismOf(ParameterId::kResonatorFrequency), "stiffness");
  EXPECT_EQ(MechanismOf(ParameterId::kPedestalMass), "effective mass");
  EXPECT_EQ(MechanismOf(ParameterId::kContactLossFactor), "damping");
  EXPECT_EQ(MechanismOf(ParameterId::kDefectDepth), "defect geometry");
}

}  // namespace
}  // namespace bearingcal
