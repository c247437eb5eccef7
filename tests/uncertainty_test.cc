// AnalyzeUncertainty on problems with a known answer: a straight-line fit whose covariance has a
// closed form, a rank-deficient pair that only enters as a ratio, flags, and the noise scaling.
#include "calibrate/uncertainty.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace bearingcal {
namespace {

FreeParameter Linear(const std::string& name, double lower, double upper) {
  FreeParameter p;
  p.name = name;
  p.unit = "1";
  p.lower = lower;
  p.upper = upper;
  p.initial = 0.5 * (lower + upper);
  p.log_scale = false;
  return p;
}

FreeParameter Log(const std::string& name, double lower, double upper, double initial) {
  FreeParameter p;
  p.name = name;
  p.unit = "1";
  p.lower = lower;
  p.upper = upper;
  p.initial = initial;
  p.log_scale = true;
  return p;
}

TEST(UncertaintyTest, StraightLineStandardErrorsMatchTheClosedForm) {
  // y_i = a + b x_i + ε_i, ε ~ N(0, σ²), x_i = 0 … 19, σ = 0.3. Whitened residuals
  // r_i = (y_i − a − b x_i)/σ; J w.r.t. the solver variables z = value/(upper − lower).
  // Closed form: var b = σ²/Sxx, var a = σ² Σx²/(N Sxx), cov(a, b) = −σ² x̄/Sxx.
  const int N = 20;
  const double sigma = 0.3;
  const std::vector<FreeParameter> free = {Linear("a", -10, 10), Linear("b", -5, 5)};
  std::vector<double> jac, res;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  double sx = 0, sxx = 0;
  for (int i = 0; i < N; ++i) {
    const double x = i;
    sx += x;
    sxx += x * x;
    jac.push_back(-1.0 / sigma * (free[0].upper - free[0].lower));
    jac.push_back(-x / sigma * (free[1].upper - free[1].lower));
    res.push_back(noise(rng) / sigma);
  }
  const double xbar = sx / N, Sxx = sxx - N * xbar * xbar;
  const std::vector<double> z = {free[0].ToSolver(1.0), free[1].ToSolver(0.5)};
  UncertaintyReport u;
  std::string error;
  ASSERT_TRUE(AnalyzeUncertainty(free, z, z, jac, res, UncertaintyOptions(), &u, &error)) << error;
  ASSERT_TRUE(u.covariance_ok) << u.covariance_message;
  // The covariance is (JᵀJ)⁻¹ of this J, which the closed form is: equal to rounding (1e-9, not
  // 1 %: a factor like √(1 + 1/N) = 1.025 or a bias in the SVD's cut-off must fail).
  EXPECT_NEAR(u.parameters[1].std_error, sigma / std::sqrt(Sxx), 1e-9 * sigma / std::sqrt(Sxx));
  const double sa = sigma * std::sqrt(sxx / (N * Sxx));
  EXPECT_NEAR(u.parameters[0].std_error, sa, 1e-9 * sa);
  const double rho = -xbar / std::sqrt(sxx / N);  // cov/(σ_a σ_b)
  EXPECT_NEAR(u.correlation[0][1], rho, 1e-9);
  EXPECT_NEAR(u.parameters[1].ci95_high - u.parameters[1].value,
              1.959964 * sigma / std::sqrt(Sxx), 1e-9);
  EXPECT_NEAR(u.parameters[1].value - u.parameters[1].ci95_low,
              1.959964 * sigma / std::sqrt(Sxx), 1e-9);
  EXPECT_NEAR(u.parameters[0].ci95_high - u.parameters[0].ci95_low, 2 * 1.959964 * sa, 1e-9);
  EXPECT_EQ(u.m, N);
  EXPECT_EQ(u.dof, N - 2);
  double chi2 = 0;
  for (double r : res) chi2 += r * r;
  EXPECT_DOUBLE_EQ(u.chi2, chi2);
  EXPECT_TRUE(u.parameters[0].not_moved);  // z0 = z
  EXPECT_FALSE(u.parameters[0].not_pinned);
  for (const Direction& d : u.directions) EXPECT_TRUE(d.determined) << d.combination;

  // Estimated noise: the covariance is scaled by χ²/(m − n).
  UncertaintyOptions est;
  est.scaling = NoiseScaling::kEstimated;
  UncertaintyReport ue;
  ASSERT_TRUE(AnalyzeUncertainty(free, z, z, jac, res, est, &ue, &error)) << error;
  EXPECT_NEAR(ue.parameters[1].std_error, u.parameters[1].std_error * std::sqrt(chi2 / (N - 2)),
              1e-12);
  EXPECT_NEAR(u.parameters[1].std_error_scaled, ue.parameters[1].std_error, 1e-12);
  EXPECT_TRUE(u.warnings.empty());  // a fit at the noise level
  // A fit 10× worse than its noise is told so.
  std::vector<double> bad = res;
  for (double& v : bad) v *= 10.0;
  UncertaintyReport ub;
  ASSERT_TRUE(AnalyzeUncertainty(free, z, z, jac, bad, UncertaintyOptions(), &ub, &error));
  ASSERT_EQ(ub.warnings.size(), 1u);
  EXPECT_NE(ub.warnings[0].find("lower bounds"), std::string::npos);
}

TEST(UncertaintyTest, APairThatEntersOnlyAsARatioIsNamedAndRefusesACovariance) {
  // Residuals that depend on k/m only: ∂r/∂ln k = −∂r/∂ln m for every residual, plus a third
  // parameter that is well determined.
  const std::vector<FreeParameter> free = {Log("resonator_stiffness", 1e6, 1e10, 1e8),
                                           Log("resonator_mass", 0.1, 10, 1),
                                           Log("radial_load", 100, 3000, 500)};
  std::vector<double> jac, res;
  for (int i = 0; i < 12; ++i) {
    const double g = 3.0 + std::sin(i), h = 2.0 * std::cos(0.7 * i);
    jac.insert(jac.end(), {g, -g, h});
    res.push_back(0.1 * std::cos(i));
  }
  const std::vector<double> z = {std::log(1e8), 0.0, std::log(500)};
  UncertaintyReport u;
  std::string error;
  ASSERT_TRUE(AnalyzeUncertainty(free, z, z, jac, res, UncertaintyOptions(), &u, &error)) << error;
  EXPECT_FALSE(u.covariance_ok);
  EXPECT_NE(u.covariance_message.find("rank deficient"), std::string::npos);
  const Direction& weakest = u.directions.back();
  EXPECT_FALSE(weakest.determined);
  EXPECT_EQ(weakest.combination, "resonator_stiffness^0.71 · resonator_mass^0.71");
  EXPECT_TRUE(std::isnan(u.parameters[0].std_error));
  EXPECT_TRUE(u.parameters[0].not_pinned);
}

TEST(UncertaintyTest, DeadParametersAndBoundsAreFlagged) {
  const std::vector<FreeParameter> free = {Linear("a", 0, 1), Linear("b", 0, 1)};
  std::vector<double> jac, res;
  for (int i = 0; i < 5; ++i) {
    jac.insert(jac.end(), {1.0 + i, 0.0});  // b has no effect
    res.push_back(0.0);
  }
  UncertaintyReport u;
  std::string error;
  ASSERT_TRUE(AnalyzeUncertainty(free, {1.0, 0.5}, {0.5, 0.5}, jac, res, UncertaintyOptions(), &u,
                                 &error));
  EXPECT_TRUE(u.parameters[1].dead);
  EXPECT_FALSE(u.parameters[0].dead);
  EXPECT_TRUE(u.parameters[0].at_bound);  // z = 1 is the upper bound
  EXPECT_FALSE(u.parameters[0].not_moved);
  EXPECT_FALSE(u.covariance_ok);
  EXPECT_FALSE(AnalyzeUncertainty(free, {1.0}, {0.5, 0.5}, jac, res, UncertaintyOptions(), &u,
                                  &error));
}

}  // namespace
}  // namespace bearingcal
