// Calibration: parameter transforms (closed forms), features of a synthetic "measured" record
// against the model at its truth, the autodiff Jacobian against central differences, a small
// twin fit that recovers its truth, and bad configs refused before any simulation.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "workflows/calibration_config.h"
#include "workflows/run_config.h"
#include "calibrate/calibration.h"
#include "calibrate/parameters.h"
#include "calibrate/uncertainty.h"
#include "ceres/gradient_checker.h"
#include "ceres/jet.h"
#include "gtest/gtest.h"

namespace bearingcal {
namespace {

std::string Config(const std::string& relative) {
  return std::string(BEARINGCAL_SOURCE_DIR) + "/configs/" + relative;
}

FreeParameter Free(const std::string& name, double initial, double lo, double hi) {
  FreeParameter p;
  std::string error;
  EXPECT_TRUE(MakeFreeParameter(name, initial, lo, hi, "test", &p, &error)) << error;
  return p;
}

TEST(ParametersTest, ResonatorFrequencyAndDampingRatioSetStiffnessAndDamping) {
  ModelParameters<double> base;
  base.resonator_mass_kg = 0.5;
  const std::vector<FreeParameter> free = {Free("resonator_frequency_hz", 3000, 1000, 6000),
                                           Free("resonator_damping_ratio", 0.05, 0.01, 0.3)};
  const double values[] = {3000.0, 0.05};
  ModelParameters<double> p;
  double gain = 0;
  ApplyParameters(free, values, base, 9e9, &p, &gain);
  const double k = 0.5 * std::pow(2 * M_PI * 3000.0, 2);
  EXPECT_NEAR(p.resonator_stiffness_n_per_m, k, 1e-6 * k);
  EXPECT_NEAR(p.resonator_damping_n_s_per_m, 2 * 0.05 * std::sqrt(k * 0.5), 1e-9);
  EXPECT_EQ(gain, 1.0);
  EXPECT_NEAR(CurrentValue(ParameterId::kResonatorFrequency, p, 9e9), 3000.0, 1e-9);
  EXPECT_NEAR(CurrentValue(ParameterId::kResonatorDampingRatio, p, 9e9), 0.05, 1e-12);
  // Jets carry d k_r / d f_r = 2 m_r (2π)² f_r.
  ceres::Jet<double, 8> jv[2] = {ceres::Jet<double, 8>(3000.0, 0), ceres::Jet<double, 8>(0.05, 1)};
  ModelParameters<ceres::Jet<double, 8>> pj;
  ceres::Jet<double, 8> gj;
  ApplyParameters(free, jv, base, 9e9, &pj, &gj);
  EXPECT_NEAR(pj.resonator_stiffness_n_per_m.v[0], 2 * 0.5 * std::pow(2 * M_PI, 2) * 3000.0, 1e-6);
}

TEST(ParametersTest, ScalingIsLogForPositiveQuantities) {
  const FreeParameter f = Free("shaft_stiffness", 7e7, 1e7, 1e9);
  EXPECT_TRUE(f.log_scale);
  EXPECT_NEAR(f.FromSolver(f.ToSolver(7e7)), 7e7, 1e-3);
  EXPECT_NEAR(f.SolverUpper() - f.SolverLower(), std::log(100.0), 1e-12);
  const FreeParameter c = Free("radial_clearance", 5e-6, -5e-6, 2e-5);
  EXPECT_FALSE(c.log_scale);
  EXPECT_NEAR(c.FromSolver(c.ToSolver(5e-6)), 5e-6, 1e-18);
}

// A path mode fitted outside the spectrum's range is named with the range and the fix; one
// inside it, a damping ratio or a mass, and any fit without spectrum bands are not. Catches: the
// range test on the wrong quantity (a mass of 8 kg is "outside" 1500-4400 Hz), an inclusive
// bound made exclusive, the warning given without psd_bands.
TEST(ParametersTest, APathModeOutsideTheSpectrumsRangeIsNamed) {
  std::vector<FreeParameter> free(4);
  std::string error;
  ASSERT_TRUE(MakeFreeParameter("path_mode1_frequency_hz", 1900, 1400, 2300, "", &free[0], &error))
      << error;
  ASSERT_TRUE(MakeFreeParameter("path_mode1_mass_kg", 8, 0.05, 200, "", &free[1], &error)) << error;
  ASSERT_TRUE(MakeFreeParameter("path_mode2_frequency_hz", 2800, 2400, 3100, "", &free[2], &error))
      << error;
  ASSERT_TRUE(MakeFreeParameter("path_mode2_damping_ratio", 0.01, 0.002, 0.2, "", &free[3], &error))
      << error;
  FeatureOptions f;
  f.psd_bands = 16;
  f.psd_lo_hz = 2000;
  f.psd_hi_hz = 4400;
  std::vector<std::string> w = PathModeRangeWarnings(free, f, {1902, 8, 2744, 0.02});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("path_mode1_frequency_hz = 1902 Hz lies outside the spectrum's range "
                      "[2000, 4400] Hz"),
            std::string::npos)
      << w[0];
  EXPECT_NE(w[0].find("widen psd_range_hz"), std::string::npos) << w[0];
  f.psd_lo_hz = 1902;  // the edge is inside
  EXPECT_TRUE(PathModeRangeWarnings(free, f, {1902, 8, 2744, 0.02}).empty());
  f.psd_lo_hz = 1500;
  EXPECT_TRUE(PathModeRangeWarnings(free, f, {1902, 8, 2744, 0.02}).empty());
  EXPECT_EQ(PathModeRangeWarnings(free, f, {1902, 8, 4401, 0.02}).size(), 1u);
  f.psd_bands = 0;
  EXPECT_TRUE(PathModeRangeWarnings(free, f, {1000, 8, 5000, 0.02}).empty());
}

TEST(ParametersTest, BadParametersAreRefusedWithTheReason) {
  FreeParameter p;
  std::string error;
  EXPECT_FALSE(MakeFreeParameter("resonator_freq", 1, 0.5, 2, "c.yaml:3", &p, &error));
  EXPECT_NE(error.find("unknown parameter 'resonator_freq'"), std::string::npos) << error;
  EXPECT_NE(error.find("resonator_frequency_hz"), std::string::npos) << error;
  EXPECT_FALSE(MakeFreeParameter("shaft_damping", 5000, 100, 3000, "c.yaml:4", &p, &error));
  EXPECT_NE(error.find("outside its bounds"), std::string::npos) << error;
  EXPECT_FALSE(MakeFreeParameter("shaft_damping", 500, 0, 3000, "c.yaml:5", &p, &error));
  EXPECT_NE(error.find("lower bound 0 is not allowed"), std::string::npos) << error;
  EXPECT_FALSE(CheckParameterSet({Free("resonator_frequency_hz", 3000, 1000, 6000),
                                  Free("resonator_stiffness", 1e8, 1e7, 1e10)},
                                 &error));
  EXPECT_NE(error.find("set the same model field"), std::string::npos) << error;
}

// A twin record: the shipped 131 case with the resonator at (3 kHz, ζ 0.05), simulated for
// `seconds` with the config's slip jitter (seed `jitter_seed`), plus white noise of 20 % of its RMS
// (seed `noise_seed`).
bool TwinRecording(const RunConfig& run, double seconds, unsigned jitter_seed, unsigned noise_seed,
                   Recording* rec, std::string* error) {
  const std::vector<FreeParameter> truth = {Free("resonator_frequency_hz", 3000, 1500, 5500),
                                            Free("resonator_damping_ratio", 0.05, 0.01, 0.3)};
  const double values[] = {3000.0, 0.05};
  ModelParameters<double> p;
  double gain;
  ApplyParameters(truth, values, run.params, run.params.contact_stiffness_n_per_m1_5, &p, &gain);
  SimulationOptions sim = run.simulation;
  sim.duration_s = seconds;
  ModelSetup setup = run.setup;
  setup.seed = jitter_seed;
  SimulationResult<double> r;
  if (!Simulate(setup, p, sim, &r, error)) return false;
  double rms = 0;
  for (double a : r.acceleration) rms += a * a;
  rms = std::sqrt(rms / r.acceleration.size());
  std::mt19937 rng(noise_seed);
  std::normal_distribution<double> n(0.0, 0.2 * rms);
  rec->record = "twin";
  rec->source = "test";
  rec->unit = SignalUnit::kMetersPerSecondSquared;
  rec->fs_hz = r.output_fs_hz;
  rec->rpm = setup.shaft_rpm;
  rec->samples = r.acceleration;
  for (double& a : rec->samples) a += n(rng);
  return true;
}

// The twin's resonator started 30 % off (+30 % in f_r, −30 % in ζ_r).
std::vector<FreeParameter> ThirtyPercentOff() {
  return {Free("resonator_frequency_hz", 3900, 1500, 5500),
          Free("resonator_damping_ratio", 0.035, 0.01, 0.3)};
}

// One full LM run from the configured start, no multi-start.
SolveOptions OneRun() {
  SolveOptions so;
  so.starts = 0;
  so.refine = 1;
  so.max_iterations = 20;
  return so;
}

class TwinFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    ASSERT_TRUE(LoadRunConfig(Config("runs/cwru_131_outer_007.yaml"), &run_, &error)) << error;
    truth_ = {Free("resonator_frequency_hz", 3000, 1500, 5500),
              Free("resonator_damping_ratio", 0.05, 0.01, 0.3)};
    ASSERT_TRUE(TwinRecording(run_, 4.0, 11, 5, &rec_, &error)) << error;
    features_.segment_s = 0.5;
    ASSERT_TRUE(PrepareRecord(rec_, run_.setup, run_.params, run_.simulation, features_, &record_,
                              &error))
        << error;
  }
  RunConfig run_;
  std::vector<FreeParameter> truth_;
  Recording rec_;
  FeatureOptions features_;
  CalibrationRecord record_;
};

TEST_F(TwinFixture, FeaturesAtTheTruthMatchTheMeasuredOnesWithinTheirNoise) {
  const MeasuredFeatures& m = record_.features;
  EXPECT_EQ(m.segments, 8);
  // The model's fault frequency has no mean slip (only jitter): the tracking finds it to its
  // step, δ/(4K) = 0.25 Hz/20 on the 4 s record, and the linear interpolation between bins
  // (measured: 0.008 Hz off). Two steps.
  EXPECT_NEAR(m.tracked_fault_hz, m.nominal_fault_hz, 2 * 0.25 / (4 * 5));
  EXPECT_LE(m.band.lo_hz, 3000.0 + 1500.0);  // near the resonance, above the fault harmonics
  EXPECT_GE(m.band.lo_hz, 6 * m.nominal_fault_hz);
  std::vector<double> r;
  std::string error;
  ASSERT_TRUE(EvaluateRecord(record_, truth_, features_, {3000.0, 0.05}, &r, nullptr, &error))
      << error;
  ASSERT_EQ(r.size(), 13u);  // 5 line levels + 8 shape levels
  double chi2 = 0;
  for (double v : r) chi2 += v * v;
  // At the truth the residuals are noise: whitened by the right σ their χ² over 13 residuals
  // stays below χ²_13's 95 % quantile, 22.4 (measured: 1.8; σ is conservative there, as the
  // coverage test's 20/20 says).
  EXPECT_LT(chi2, 22.4) << "whitened residuals at the truth are not at the noise level";
  // 20 % off in frequency is far outside the noise: an RMS residual beyond 10 σ (measured: 38 σ).
  ASSERT_TRUE(EvaluateRecord(record_, truth_, features_, {3600.0, 0.05}, &r, nullptr, &error));
  double off = 0;
  for (double v : r) off += v * v;
  EXPECT_GT(off, 100.0 * r.size());
}

TEST_F(TwinFixture, AutodiffJacobianMatchesCentralDifferences) {
  const std::vector<double> at = {3300.0, 0.06};
  std::vector<double> r, jac;
  std::string error;
  ASSERT_TRUE(EvaluateRecord(record_, truth_, features_, at, &r, &jac, &error)) << error;
  const size_t m = r.size(), n = at.size();
  for (size_t i = 0; i < n; ++i) {
    const double h = 1e-4;  // in the solver variable z = ln(value)
    std::vector<double> up = at, down = at, rp, rm;
    up[i] = at[i] * std::exp(h);
    down[i] = at[i] * std::exp(-h);
    ASSERT_TRUE(EvaluateRecord(record_, truth_, features_, up, &rp, nullptr, &error));
    ASSERT_TRUE(EvaluateRecord(record_, truth_, features_, down, &rm, nullptr, &error));
    double scale = 0;
    for (size_t k = 0; k < m; ++k) scale = std::max(scale, std::abs(jac[k * n + i]));
    for (size_t k = 0; k < m; ++k) {
      const double fd = (rp[k] - rm[k]) / (2 * h);
      EXPECT_NEAR(jac[k * n + i], fd, 2e-3 * scale + 1e-6) << "residual " << k << " parameter " << i;
    }
  }
}

// Two free parameters take one pass of the narrow Jet (Jet4); the same two with three more at
// their model values (5 free) take one pass of Jet 8. The model is the same but for rounding (the
// extra parameters pass through z = ln(value) and back, an ulp off their model values), so the
// residuals and the two columns agree to 1e-9 (measured: 3e-12 relative). Catches: a narrow pass seeding
// the wrong channel or parameter, a narrow path that fills only part of the Jacobian, and a
// width chosen as narrow for five parameters (its columns 3-5 would stay unset).
TEST_F(TwinFixture, TheNarrowJetGivesTheWideJetsDerivatives) {
  // 2 free parameters take one pass of Jet4, 5 one of Jet6, 7 one of Jet 8: the columns the
  // three share and the residuals agree.
  const double c = run_.params.shaft_damping_n_s_per_m, load = run_.params.radial_load_n;
  const double k = run_.params.shaft_stiffness_n_per_m, cp = run_.params.pedestal_damping_n_s_per_m;
  std::vector<FreeParameter> mid = truth_;
  mid.push_back(Free("sensor_gain", 1.0, 0.1, 10));
  mid.push_back(Free("shaft_damping", c, 0.1 * c, 10 * c));
  mid.push_back(Free("radial_load", load, 0.1 * load, 10 * load));
  std::vector<FreeParameter> wide = mid;
  wide.push_back(Free("shaft_stiffness", k, 0.1 * k, 10 * k));
  wide.push_back(Free("pedestal_damping", cp, 0.1 * cp, 10 * cp));
  const std::vector<double> at2 = {3300.0, 0.06}, at5 = {3300.0, 0.06, 1.0, c, load};
  const std::vector<double> at7 = {3300.0, 0.06, 1.0, c, load, k, cp};
  std::vector<double> r2, j2, r5, j5, r7, j7;
  std::string error;
  ASSERT_TRUE(EvaluateRecord(record_, truth_, features_, at2, &r2, &j2, &error)) << error;
  ASSERT_TRUE(EvaluateRecord(record_, mid, features_, at5, &r5, &j5, &error)) << error;
  ASSERT_TRUE(EvaluateRecord(record_, wide, features_, at7, &r7, &j7, &error)) << error;
  ASSERT_EQ(r2.size(), r5.size());
  ASSERT_EQ(r2.size(), r7.size());
  const size_t m = r2.size();
  ASSERT_EQ(j2.size(), m * 2);
  ASSERT_EQ(j5.size(), m * 5);
  ASSERT_EQ(j7.size(), m * 7);
  double scale = 0;
  for (double v : j7) scale = std::max(scale, std::abs(v));
  ASSERT_GT(scale, 0.0);
  for (size_t r = 0; r < m; ++r) {
    EXPECT_NEAR(r2[r], r7[r], 1e-9 * (1 + std::abs(r7[r]))) << "residual " << r;
    EXPECT_NEAR(r5[r], r7[r], 1e-9 * (1 + std::abs(r7[r]))) << "residual " << r;
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_NEAR(j2[r * 2 + i], j7[r * 7 + i], 1e-9 * scale) << "residual " << r << " column " << i;
    }
    for (size_t i = 0; i < 5; ++i) {
      EXPECT_NEAR(j5[r * 5 + i], j7[r * 7 + i], 1e-9 * scale) << "residual " << r << " column " << i;
    }
  }
  // The wider fits' own columns are filled: the gain moves every line level, and the shaft
  // stiffness moves some.
  double gain_column = 0, stiffness_column = 0;
  for (size_t r = 0; r < m; ++r) {
    gain_column = std::max(gain_column, std::abs(j5[r * 5 + 2]));
    stiffness_column = std::max(stiffness_column, std::abs(j7[r * 7 + 5]));
  }
  EXPECT_GT(gain_column, 0.0);
  EXPECT_GT(stiffness_column, 0.0);
}

TEST_F(TwinFixture, GradientCheckerAcceptsTheFullResidual) {
  // ceres::GradientChecker compares the autodiff Jacobian of the whole residual (model, RK4,
  // envelope, features) with its own central differences.
  const std::unique_ptr<ceres::CostFunction> cost = MakeRecordCost(record_, truth_, features_);
  // GradientChecker differentiates by Ridders' extrapolation, from a first step of
  // ridders_relative_initial_step_size·|z| (default 1e-2: an 8 % change of f_r, far wider than
  // the resonance's curvature allows); 1e-5 starts it where the residual is locally linear.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-5;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  const ceres::GradientChecker checker(cost.get(), no_manifolds, nd);
  double z[2] = {truth_[0].ToSolver(3300.0), truth_[1].ToSolver(0.06)};
  const double* blocks[] = {z};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks, 2e-3, &results)) << results.error_log;
  EXPECT_LT(results.maximum_relative_error, 2e-3);
}

TEST_F(TwinFixture, AFailingSimulationRejectsTheStepWithoutNaN) {
  const std::vector<FreeParameter> free = {Free("contact_stiffness", 9e9, 1.0, 1e11)};
  std::vector<double> r, jac;
  std::string error;
  // Balls of K_b = 1 N/m^1.5 under 500 N would sink metres into the races: the model leaves its
  // validity (a ring displacement beyond a ball radius) or finds no equilibrium.
  EXPECT_FALSE(EvaluateRecord(record_, free, features_, {1.0}, &r, &jac, &error));
  EXPECT_NE(error.find("left the model's validity"), std::string::npos) << error;
  EXPECT_FALSE(error.empty());
  std::unique_ptr<ceres::CostFunction> cost = MakeRecordCost(record_, free, features_);
  double z = free[0].ToSolver(1.0);
  EXPECT_FALSE(EvaluateRecord(record_, free, features_, {1.0}, &r, nullptr, &error));
  const double* blocks[] = {&z};
  std::vector<double> residuals(cost->num_residuals(), 0.0);
  EXPECT_FALSE(cost->Evaluate(blocks, residuals.data(), nullptr));
}

// Fault injection: the model gives NaN features for f_r > 4200 Hz (above the start, inside the
// bounds, where the start's resonator scan looks). Those evaluations fail, are counted and named,
// and the fit still ends at the truth.
TEST_F(TwinFixture, NaNEvaluationsAreRejectedCountedAndReported) {
  SolveOptions so = OneRun();
  so.inject_nan = [](const std::vector<double>& v) { return v[0] > 4200.0; };
  CalibrationResult result;
  std::string error;
  ASSERT_TRUE(Calibrate({record_}, ThirtyPercentOff(), features_, so, &result, &error)) << error;
  EXPECT_GT(result.failed_evaluations, 0);
  ASSERT_FALSE(result.failure_messages.empty());
  EXPECT_NE(result.failure_messages[0].find("not finite"), std::string::npos)
      << result.failure_messages[0];
  // The scan's points above 4200 Hz have no cost.
  int scan_failed = 0;
  for (const auto& [f, cost] : result.resonator_scan) {
    if (f > 4200.0) {
      EXPECT_FALSE(std::isfinite(cost)) << f;
      ++scan_failed;
    }
  }
  EXPECT_GT(scan_failed, 0);
  EXPECT_TRUE(result.converged) << result.termination;
  // The twin's estimate scatters about the truth by its σ (the coverage test): within 3 σ
  // (12 Hz; measured 1.6 Hz off, the same optimum as without the NaNs).
  EXPECT_NEAR(result.parameters[0].value, 3000.0, 3 * result.parameters[0].std_error);
  bool warned = false;
  for (const std::string& w : result.uncertainty.warnings) {
    warned = warned || w.find("model evaluations failed and were rejected") != std::string::npos;
  }
  EXPECT_TRUE(warned);
  // Everywhere NaN: a clear failure, not a fit.
  so.inject_nan = [](const std::vector<double>&) { return true; };
  EXPECT_FALSE(Calibrate({record_}, ThirtyPercentOff(), features_, so, &result, &error));
  EXPECT_NE(error.find("not finite"), std::string::npos) << error;
}

// A simulation that breaks down at the edge of the bounds: balls of K_b down to 1 N/m^1.5 sink
// through the races (the model refuses). Multi-starts that land there fail and are reported; the
// fit goes on from the others.
TEST_F(TwinFixture, StartsWhereTheModelBreaksDownAreSkipped) {
  std::vector<FreeParameter> free = ThirtyPercentOff();
  free.push_back(Free("contact_stiffness", run_.params.contact_stiffness_n_per_m1_5, 1.0, 1e11));
  SolveOptions so = OneRun();
  so.starts = 4;
  so.start_iterations = 2;
  so.refine = 1;
  so.max_iterations = 15;
  CalibrationResult result;
  std::string error;
  ASSERT_TRUE(Calibrate({record_}, free, features_, so, &result, &error)) << error;
  int failed_starts = 0;
  for (const StartOutcome& s : result.starts) failed_starts += !s.ok;
  EXPECT_GT(failed_starts, 0);
  EXPECT_LT(failed_starts, static_cast<int>(result.starts.size()));
  EXPECT_GT(result.failed_evaluations, 0);
  bool validity = false;
  for (const std::string& m : result.failure_messages) {
    validity = validity || m.find("validity") != std::string::npos ||
               m.find("equilibrium") != std::string::npos;
  }
  EXPECT_TRUE(validity) << (result.failure_messages.empty() ? "" : result.failure_messages[0]);
  EXPECT_TRUE(std::isfinite(result.cost_final));
  EXPECT_NEAR(result.parameters[0].value, 3000.0, 3 * result.parameters[0].std_error);
  EXPECT_NEAR(result.parameters[1].value, 0.05, 3 * result.parameters[1].std_error);
}

// A dropout (a run of zeros) and a clipped stretch in a record: their segments are left out,
// said so, and the fit still recovers the truth. A record that is nearly all dropout fails
// clearly.
TEST_F(TwinFixture, DropoutAndClippedSegmentsAreLeftOut) {
  Recording rec = rec_;
  const size_t seg = static_cast<size_t>(0.5 * rec.fs_hz);
  for (size_t i = 2 * seg + 1000; i < 2 * seg + 1600; ++i) rec.samples[i] = 0.0;  // segment 2
  double peak = 0;
  for (double v : rec.samples) peak = std::max(peak, std::fabs(v));
  for (size_t i = 5 * seg + 100; i < 5 * seg + 2100; ++i) {                     // segment 5
    rec.samples[i] = std::clamp(rec.samples[i] * 4.0, -peak, peak);
  }
  CalibrationRecord record;
  std::string error;
  ASSERT_TRUE(PrepareRecord(rec, run_.setup, run_.params, run_.simulation, features_, &record,
                            &error))
      << error;
  const MeasuredFeatures& m = record.features;
  EXPECT_EQ(m.segments_total, 8);
  EXPECT_EQ(m.segments, 6);
  ASSERT_EQ(m.rejected_segments.size(), 2u);
  EXPECT_EQ(m.rejected_segments[0].index, 2);
  EXPECT_NE(m.rejected_segments[0].reason.find("dropout at 1.0833"), std::string::npos)
      << m.rejected_segments[0].reason;
  EXPECT_EQ(m.rejected_segments[1].index, 5);
  EXPECT_NE(m.rejected_segments[1].reason.find("clipping"), std::string::npos);
  EXPECT_EQ(m.segment_features.size(), 6u);
  CalibrationResult result;
  ASSERT_TRUE(Calibrate({record}, ThirtyPercentOff(), features_, OneRun(), &result, &error)) << error;
  EXPECT_TRUE(result.converged) << result.termination;
  EXPECT_NEAR(result.parameters[0].value, 3000.0, 3 * result.parameters[0].std_error);
  EXPECT_NEAR(result.parameters[1].value, 0.05, 3 * result.parameters[1].std_error);
  bool warned = false;
  for (const std::string& w : result.uncertainty.warnings) {
    warned = warned || w.find("2 of 8 segments left out") != std::string::npos;
  }
  EXPECT_TRUE(warned);
  // Seven of eight segments with a dropout: refused, with the reason and the fix.
  for (size_t s = 0; s < 7; ++s) {
    for (size_t i = s * seg + 10; i < s * seg + 500; ++i) rec.samples[i] = 0.0;
  }
  EXPECT_FALSE(PrepareRecord(rec, run_.setup, run_.params, run_.simulation, features_, &record,
                             &error));
  EXPECT_NE(error.find("segments of 0.5 s hold a dropout or clipping"), std::string::npos) << error;
  EXPECT_NE(error.find("a fit needs two clean segments"), std::string::npos) << error;
}

// Determinism: the same record, start and seed give the same result, bit for bit, run after run
// and whatever the thread count (multi-starts and refines run in parallel, Ceres' Jacobian
// evaluation too).
TEST_F(TwinFixture, TheSameFitTwiceIsBitIdenticalWhateverTheThreads) {
  SolveOptions so = OneRun();
  so.starts = 3;
  so.start_iterations = 2;
  so.refine = 2;
  so.max_iterations = 6;
  std::vector<CalibrationResult> results;
  for (int threads : {2, 2, 1}) {
    so.num_threads = threads;
    CalibrationResult r;
    std::string error;
    ASSERT_TRUE(Calibrate({record_}, ThirtyPercentOff(), features_, so, &r, &error)) << error;
    results.push_back(std::move(r));
  }
  for (size_t k = 1; k < results.size(); ++k) {
    SCOPED_TRACE(k);
    const CalibrationResult& a = results[0];
    const CalibrationResult& b = results[k];
    EXPECT_EQ(a.cost_final, b.cost_final);
    EXPECT_EQ(a.cost_initial, b.cost_initial);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.trace, b.trace);
    ASSERT_EQ(a.parameters.size(), b.parameters.size());
    for (size_t i = 0; i < a.parameters.size(); ++i) {
      EXPECT_EQ(a.parameters[i].value, b.parameters[i].value);
      EXPECT_EQ(a.parameters[i].std_error, b.parameters[i].std_error);
    }
    ASSERT_EQ(a.starts.size(), b.starts.size());
    for (size_t i = 0; i < a.starts.size(); ++i) EXPECT_EQ(a.starts[i].cost, b.starts[i].cost);
    EXPECT_EQ(a.records[0].calibrated_db, b.records[0].calibrated_db);
    EXPECT_EQ(a.uncertainty.correlation, b.uncertainty.correlation);
  }
}

// SolveOptions::evaluation_memo: a residual block answers the repeated requests for its last
// point (Ceres' line search, candidate cost and accepted step all ask for it) from memory. The
// fit must be the one without the memo, to rounding (the Jet and double paths round
// differently, ~1e-14), with fewer Jacobians computed. Catches: a memo that ignores z (a stale
// answer moves the fit far), one that answers a Jacobian request from a residual-only
// evaluation (the fit without derivatives stalls), and a memo that saves nothing.
TEST_F(TwinFixture, TheEvaluationMemoSavesJacobiansAndChangesNoResult) {
  SolveOptions so = OneRun();
  so.max_iterations = 8;
  CalibrationResult with, without;
  std::string error;
  ASSERT_TRUE(Calibrate({record_}, ThirtyPercentOff(), features_, so, &with, &error)) << error;
  so.evaluation_memo = false;
  ASSERT_TRUE(Calibrate({record_}, ThirtyPercentOff(), features_, so, &without, &error)) << error;
  EXPECT_EQ(with.iterations, without.iterations);
  EXPECT_EQ(with.jacobian_evaluations, without.jacobian_evaluations);  // Ceres asks as often
  EXPECT_NEAR(with.cost_final, without.cost_final, 1e-10 * without.cost_final);
  ASSERT_EQ(with.parameters.size(), without.parameters.size());
  for (size_t i = 0; i < with.parameters.size(); ++i) {
    EXPECT_NEAR(with.parameters[i].value, without.parameters[i].value,
                1e-9 * std::abs(without.parameters[i].value))
        << with.parameters[i].spec.name;
    EXPECT_NEAR(with.parameters[i].std_error, without.parameters[i].std_error,
                1e-7 * without.parameters[i].std_error);
  }
  // Without the memo an accepted step costs two Jacobians (line search, then the step), with it
  // one; a rejected step one either way. This fit accepts 3 steps (measured: 7 vs 10).
  EXPECT_GT(without.model_jacobians, 0);
  EXPECT_LE(with.model_jacobians, without.model_jacobians - 3)
      << with.model_jacobians << " vs " << without.model_jacobians;
}

// A calibration of the transfer path alone integrates the bearing once per record and replays
// its force through the path at each evaluation (RecordEvaluator, model/simulator.h ReplayPath).
// Its residuals and Jacobian must be a full simulation's: the same parameters with one bearing
// parameter (the radial load, at its configured value) also free make every evaluation simulate
// in full. Catches: a replay of another realisation's bearing (cage-speed wander is random), of a
// bearing at the start's values instead of the record's, derivatives of the path lost in the
// replay, and a free bearing parameter that does not switch the replay off (its column would be
// zero).
TEST(PathReplayTest, PathOnlyEvaluationsAreFullSimulations) {
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(Config("runs/cwru_131_outer_007_path.yaml"), &run, &error)) << error;
  Recording rec;
  ASSERT_TRUE(TwinRecording(run, 2.0, 11, 5, &rec, &error)) << error;
  FeatureOptions features;
  features.segment_s = 0.5;
  features.psd_bands = 8;
  features.psd_lo_hz = 2000.0;
  features.psd_hi_hz = 4400.0;
  features.realisations = 2;
  CalibrationRecord record;
  ASSERT_TRUE(PrepareRecord(rec, run.setup, run.params, run.simulation, features, &record,
                            &error))
      << error;
  ASSERT_GT(record.setup.cage_speed_sd, 0.0);  // two realisations that differ
  const std::vector<FreeParameter> path = {Free("path_mode1_frequency_hz", 2800, 2400, 3100),
                                           Free("path_mode1_mass_kg", 5.0, 0.05, 200),
                                           Free("path_mode2_damping_ratio", 0.01, 0.002, 0.2)};
  std::vector<FreeParameter> full = path;
  full.push_back(Free("radial_load", run.params.radial_load_n, 10, 3000));
  // Away from the start: the bearing recorded at the start is the bearing here too.
  const std::vector<double> at = {2750.0, 3.0, 0.02};
  std::vector<double> at_full = at;
  at_full.push_back(run.params.radial_load_n);
  std::vector<double> r_path, j_path, r_full, j_full;
  ASSERT_TRUE(EvaluateRecord(record, path, features, at, &r_path, &j_path, &error)) << error;
  ASSERT_TRUE(EvaluateRecord(record, full, features, at_full, &r_full, &j_full, &error)) << error;
  ASSERT_EQ(r_path.size(), r_full.size());
  const size_t m = r_path.size(), n = path.size();
  for (size_t i = 0; i < m; ++i) {
    EXPECT_NEAR(r_path[i], r_full[i], 1e-8 * (1 + std::abs(r_full[i]))) << i;
    for (size_t k = 0; k < n; ++k) {
      EXPECT_NEAR(j_path[i * n + k], j_full[i * (n + 1) + k],
                  1e-7 * (1 + std::abs(j_full[i * (n + 1) + k])))
          << "residual " << i << ", " << path[k].name;
    }
  }
  double load_column = 0;
  for (size_t i = 0; i < m; ++i) load_column += std::abs(j_full[i * (n + 1) + n]);
  EXPECT_GT(load_column, 1e-3);  // the load moves the bearing: the full run saw it
  // The residual-only evaluation agrees with the value part of the Jacobian's.
  std::vector<double> r_only;
  ASSERT_TRUE(EvaluateRecord(record, path, features, at, &r_only, nullptr, &error)) << error;
  for (size_t i = 0; i < m; ++i) EXPECT_NEAR(r_only[i], r_path[i], 1e-9 * (1 + std::abs(r_path[i])));
}

// model_realisations: the features are the mean over R realisations of the model's random
// processes, realisation r with the seed + r·0x9E3779B97F4A7C15; residuals and Jacobian are then
// the means of the single realisations' (σ is the record's either way). A model without
// randomness is simulated once, whatever R. Catches: the sum not divided by R, every
// realisation with the same seed, the Jet path averaging differently from the double path.
TEST_F(TwinFixture, ModelRealisationsAverageTheFeaturesOfTheirSeeds) {
  CalibrationRecord rec = record_;
  rec.setup.cage_speed_sd = 0.01;
  rec.setup.cage_speed_correlation_s = 0.1;
  const std::vector<double> at = {3100.0, 0.06};
  const auto evaluate = [&](const CalibrationRecord& r, int realisations, std::vector<double>* res,
                            std::vector<double>* jac) {
    FeatureOptions o = features_;
    o.realisations = realisations;
    std::string error;
    ASSERT_TRUE(EvaluateRecord(r, truth_, o, at, res, jac, &error)) << error;
  };
  std::vector<double> r0, j0, r1, j1, r2, j2;
  evaluate(rec, 1, &r0, &j0);
  CalibrationRecord second = rec;
  second.setup.seed += 0x9E3779B97F4A7C15ull;
  evaluate(second, 1, &r1, &j1);
  evaluate(rec, 2, &r2, &j2);
  ASSERT_EQ(r2.size(), r0.size());
  double differ = 0;
  for (size_t i = 0; i < r0.size(); ++i) {
    EXPECT_NEAR(r2[i], 0.5 * (r0[i] + r1[i]), 1e-9 * (1 + std::abs(r2[i]))) << i;
    differ = std::max(differ, std::abs(r0[i] - r1[i]));
  }
  EXPECT_GT(differ, 1e-3);  // the two seeds are two realisations
  for (size_t i = 0; i < j0.size(); ++i) {
    EXPECT_NEAR(j2[i], 0.5 * (j0[i] + j1[i]), 1e-7 * (1 + std::abs(j2[i]))) << i;
  }
  // Without randomness R changes nothing.
  CalibrationRecord fixed = record_;
  fixed.setup.cage_speed_sd = 0.0;
  fixed.setup.slip_jitter_rad = 0.0;
  evaluate(fixed, 1, &r0, nullptr);
  evaluate(fixed, 3, &r2, nullptr);
  EXPECT_EQ(r0, r2);
}

TEST_F(TwinFixture, FitRecoversTheTruthFromThirtyPercentOff) {
  const std::vector<FreeParameter> start = ThirtyPercentOff();
  SolveOptions so = OneRun();
  CalibrationResult result;
  std::string error;
  ASSERT_TRUE(Calibrate({record_}, start, features_, so, &result, &error)) << error;
  EXPECT_TRUE(result.converged) << result.termination;
  ASSERT_EQ(result.parameters.size(), 2u);
  const double truth[] = {3000.0, 0.05};
  for (int i = 0; i < 2; ++i) {
    const ParameterEstimate& e = result.parameters[i];
    EXPECT_NEAR(e.value, truth[i], 3 * e.std_error) << e.spec.name;  // measured: 0.4 σ, 0.1 σ
    EXPECT_LE(e.ci95_low, truth[i]) << e.spec.name;
    EXPECT_GE(e.ci95_high, truth[i]) << e.spec.name;
    EXPECT_GT(e.std_error, 0.0) << e.spec.name;
  }
  // At the optimum the residuals are noise: χ² = 2·cost below χ²_11's 99 % quantile, 24.7
  // (measured: 1.7, from 2·10170 at the start).
  EXPECT_LT(2.0 * result.cost_final, 24.7);
  // Ceres' covariance (DENSE_SVD, null_space_rank 0) and our SVD of the same Jacobian agree.
  ASSERT_TRUE(result.uncertainty.covariance_ok) << result.uncertainty.covariance_message;
  ASSERT_EQ(result.uncertainty.parameters.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(result.uncertainty.parameters[i].std_error, result.parameters[i].std_error,
                1e-6 * result.parameters[i].std_error);
  }
  EXPECT_EQ(result.uncertainty.m, 13);
  EXPECT_EQ(result.uncertainty.dof, 11);
  EXPECT_NEAR(result.uncertainty.chi2, 2.0 * result.cost_final, 1e-9 * result.cost_final);
  for (const Direction& d : result.uncertainty.directions) EXPECT_TRUE(d.determined);
  // The one-at-a-time attribution and the interaction add up to the change, by construction;
  // moving the resonator from the config's 15 kHz into the band is what changes the lines.
  const RecordFit& fit = result.records[0];
  ASSERT_EQ(fit.attribution_db.size(), 2u);
  for (int k = 0; k < 5; ++k) {
    const double sum = fit.attribution_db[0][k] + fit.attribution_db[1][k] + fit.interaction_db[k];
    EXPECT_NEAR(sum, fit.calibrated_db[k] - fit.nominal_db[k], 1e-9) << k;
  }
  EXPECT_GT(std::abs(fit.attribution_db[0][0]), std::abs(fit.attribution_db[1][0]));
  // The gap by mechanism: its end points are EvaluateFit's RMS gaps (computed apart from it),
  // the shares add up to their difference, and the resonator's frequency (stiffness) closes more
  // of it than its damping; the spread over the covariance draws is there and below the gap.
  const GapAttribution& a = fit.gap_attribution;
  EXPECT_EQ(a.method, "order-averaged (Shapley) over the mechanisms");
  EXPECT_NEAR(a.nominal_gap_db, fit.gap_rms_nominal_db, 1e-9);
  EXPECT_NEAR(a.calibrated_gap_db, fit.gap_rms_calibrated_db, 1e-9);
  ASSERT_EQ(a.shares.size(), 2u);
  EXPECT_EQ(a.shares[0].mechanism, "stiffness");
  EXPECT_EQ(a.shares[1].mechanism, "damping");
  EXPECT_NEAR(a.shares[0].share_db + a.shares[1].share_db,
              a.calibrated_gap_db - a.nominal_gap_db, 1e-9);
  EXPECT_LT(a.shares[0].share_db, a.shares[1].share_db);
  EXPECT_EQ(a.draws + a.draws_failed, so.attribution_draws);
  EXPECT_GT(a.calibrated_gap_sd_db, 0.0);
  EXPECT_LT(a.calibrated_gap_sd_db, a.nominal_gap_db);
  ASSERT_EQ(result.records.size(), 1u);
  // The fitted lines sit within their σ (0.25–0.7 dB; χ² ≈ 1.7 for 13 residuals): measured gap
  // 0.03 dB.
  EXPECT_LT(result.records[0].gap_rms_calibrated_db, 0.25);
}

TEST_F(TwinFixture, SegmentBootstrapSpreadIsBesideTheLinearisedError) {
  const std::vector<FreeParameter> start = ThirtyPercentOff();
  SolveOptions so = OneRun();
  so.bootstrap = 8;
  so.bootstrap_iterations = 6;
  CalibrationResult a, b;
  std::string error;
  ASSERT_TRUE(Calibrate({record_}, start, features_, so, &a, &error)) << error;
  ASSERT_EQ(a.bootstrap_values.size(), 8u);
  // What the ratio bootstrap/linearised must be. Each feature's σ is s·√(1 + 1/S) (the measured
  // mean's error s/√S and the simulated segment's own scatter s), the bootstrap resamples only
  // the measured segments, whose mean scatters by s/√S·√((S − 1)/S) under resampling. So the
  // bootstrap standard deviation is 1/√(S + 1)·√((S − 1)/S) = 0.31 of the linearised error
  // (S = 8), lower where floor_db raises a feature's σ above s·√(1 + 1/S). From B = 8 refits the
  // sample standard deviation is that times √(χ²_7/7), within [0.49, 1.51] at 95 %: the ratio
  // lies in [0.15, 0.47]; measured 0.37 (f_r) and 0.20 (ζ_r). The window is that with a margin,
  // [0.4, 1.6]·1/√(S + 1): a linearised error 2× off, either way, fails it for one of the two
  // parameters at least (the old window, 0.05–3·σ, let a 20× error pass).
  const double S = static_cast<double>(record_.features.segments);
  ASSERT_EQ(S, 8.0);
  for (const ParameterEstimate& e : a.parameters) {
    const double ratio = e.bootstrap_std / e.std_error;
    EXPECT_GT(ratio, 0.4 / std::sqrt(S + 1.0)) << e.spec.name;
    EXPECT_LT(ratio, 1.6 / std::sqrt(S + 1.0)) << e.spec.name;
    // The 2.5–97.5 % percentiles of 8 refits are about their extremes: the optimum lies outside
    // them with a probability of about 2·2⁻⁸.
    EXPECT_LE(e.bootstrap_low, e.value) << e.spec.name;
    EXPECT_GE(e.bootstrap_high, e.value) << e.spec.name;
  }
  // Seeded: the same numbers again, whatever the threads (and a profile of ζ_r on the way).
  so.profile = {"resonator_damping_ratio"};
  so.profile_points = 7;
  so.num_threads = 1;
  ASSERT_TRUE(Calibrate({record_}, start, features_, so, &b, &error)) << error;
  EXPECT_EQ(a.bootstrap_values, b.bootstrap_values);
  // Near a quadratic optimum the profile interval is the linearised one, up to how the profile
  // finds its ends: 7 points over ±4 σ lie 1.33 σ apart, and interpolating the cost linearly
  // between the two about 1.96 σ puts the end up to 0.11 σ (3 % of the 3.92 σ width) inside.
  // Measured: 2.4 % and 3.3 %.
  ASSERT_EQ(b.profiles.size(), 1u);
  const ProfileLikelihood& pl = b.profiles[0];
  EXPECT_FALSE(pl.low_open);
  EXPECT_FALSE(pl.high_open);
  const ParameterEstimate& z = b.parameters[1];
  const double width = z.ci95_high - z.ci95_low;
  EXPECT_NEAR(pl.low, z.ci95_low, 0.05 * width);
  EXPECT_NEAR(pl.high, z.ci95_high, 0.05 * width);
}

TEST_F(TwinFixture, StiffnessAndMassOfTheResonatorAreNamedAsTheWeakDirection) {
  // k_r and m_r both free: the envelope sees mostly √(k_r/m_r) (the resonance). In this model
  // k_r·m_r at a fixed ratio still acts through the resonator's reaction on the 6.6 kg pedestal,
  // so that direction is weakly (14.5× worse), not un-, determined; the report must name it.
  const std::vector<FreeParameter> free = {Free("resonator_stiffness", 3.553e8, 1e7, 1e10),
                                           Free("resonator_mass", 1.0, 0.05, 20.0)};
  std::vector<double> r, jac;
  std::string error;
  ASSERT_TRUE(EvaluateRecord(record_, free, features_, {3.553e8, 1.0}, &r, &jac, &error)) << error;
  std::vector<double> z = {free[0].ToSolver(3.553e8), free[1].ToSolver(1.0)};
  UncertaintyReport u;
  ASSERT_TRUE(AnalyzeUncertainty(free, z, z, jac, r, UncertaintyOptions(), &u, &error)) << error;
  ASSERT_EQ(u.directions.size(), 2u);
  const Direction& strong = u.directions[0];
  const Direction& weak = u.directions[1];
  // The determined combination is the ratio (opposite signs), the weak one the product.
  EXPECT_LT(strong.components[0] * strong.components[1], 0.0) << strong.combination;
  EXPECT_GT(weak.components[0] * weak.components[1], 0.0) << weak.combination;
  EXPECT_NE(weak.combination.find("resonator_stiffness^"), std::string::npos);
  EXPECT_NE(weak.combination.find("resonator_mass^"), std::string::npos);
  EXPECT_GT(weak.half_width, 10.0 * strong.half_width);  // measured: 14.5×
  ASSERT_TRUE(u.covariance_ok);
  EXPECT_GT(std::abs(u.correlation[0][1]), 0.99);
  ASSERT_EQ(u.strongly_correlated.size(), 1u);
}

TEST_F(TwinFixture, EstimatedNoiseScalesTheErrorsByTheReducedChi2) {
  const std::vector<FreeParameter> start = ThirtyPercentOff();
  SolveOptions so = OneRun();
  CalibrationResult measured, estimated;
  std::string error;
  ASSERT_TRUE(Calibrate({record_}, start, features_, so, &measured, &error)) << error;
  so.noise_scaling = NoiseScaling::kEstimated;
  ASSERT_TRUE(Calibrate({record_}, start, features_, so, &estimated, &error)) << error;
  const double factor = std::sqrt(measured.uncertainty.reduced_chi2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(estimated.parameters[i].std_error, measured.parameters[i].std_error * factor,
                1e-6 * estimated.parameters[i].std_error);
  }
  EXPECT_NE(estimated.uncertainty.scaling.find("2·cost/(m − n)"), std::string::npos);
}

TEST_F(TwinFixture, CentralDifferencesReachTheSameFit) {
  const std::vector<FreeParameter> start = ThirtyPercentOff();
  SolveOptions so = OneRun();
  CalibrationResult autodiff, result;
  std::string error;
  ASSERT_TRUE(Calibrate({record_}, start, features_, so, &autodiff, &error)) << error;
  so.autodiff = false;
  ASSERT_TRUE(Calibrate({record_}, start, features_, so, &result, &error)) << error;
  // Both minimise the same cost; only the derivatives differ: the same optimum, to far below its
  // σ (measured: 1e-5 σ), not just near the truth.
  EXPECT_TRUE(result.converged) << result.termination;
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(result.parameters[i].value, autodiff.parameters[i].value,
                0.01 * autodiff.parameters[i].std_error)
        << result.parameters[i].spec.name;
  }
}

TEST_F(TwinFixture, AFamilyTheRecordCannotShowIsRefused) {
  // BPFI harmonics 1 … 20 reach 3.2 kHz: beyond what a record at 6 kHz can show (0.4·fs).
  Recording slow = rec_;
  slow.fs_hz = 6000.0;
  FeatureOptions f = features_;
  f.family = "bpfi";
  f.harmonics = 20;
  CalibrationRecord r;
  std::string error;
  EXPECT_FALSE(PrepareRecord(slow, run_.setup, run_.params, run_.simulation, f, &r, &error));
  EXPECT_NE(error.find("beyond what a 6000 Hz record can show"), std::string::npos) << error;
  EXPECT_NE(error.find("lower calibration.harmonics"), std::string::npos) << error;
}

TEST(TwinCoverageTest, IntervalsHoldTheTruthOverSeededTwins) {
  // The small version of scripts/twin_coverage.sh: four seeded twins (jitter and noise), 3 s
  // each; the 95 % intervals of f_r and ζ_r must hold the truth in at least 3 of 4 (the full
  // script's 20 runs: 20/20).
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(Config("runs/cwru_131_outer_007.yaml"), &run, &error)) << error;
  const double values[] = {3000.0, 0.05};
  int inside[2] = {0, 0};
  for (unsigned seed = 21; seed < 25; ++seed) {
    Recording rec;
    ASSERT_TRUE(TwinRecording(run, 3.0, seed, seed, &rec, &error)) << error;
    FeatureOptions features;
    features.segment_s = 0.5;
    CalibrationRecord record;
    ASSERT_TRUE(PrepareRecord(rec, run.setup, run.params, run.simulation, features, &record, &error))
        << error;
    const SolveOptions so = OneRun();
    const std::vector<FreeParameter> start = ThirtyPercentOff();
    CalibrationResult result;
    ASSERT_TRUE(Calibrate({record}, start, features, so, &result, &error)) << error;
    for (int i = 0; i < 2; ++i) {
      const ParameterEstimate& e = result.parameters[i];
      if (e.ci95_low <= values[i] && values[i] <= e.ci95_high) ++inside[i];
    }
  }
  EXPECT_GE(inside[0], 3);
  EXPECT_GE(inside[1], 3);
}

TEST(CalibrationConfigTest, BadConfigsAreRefusedBeforeAnySimulation) {
  const std::string dir = ::testing::TempDir();
  const auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
    return path;
  };
  const std::string model = "model: " + Config("runs/cwru_131_outer_007.yaml") + "\n";
  CalibrationConfig c;
  std::string error;
  EXPECT_FALSE(LoadCalibrationConfig(
      write("a.yaml", model + "records:\n  - path: /nonexistent/999.mat\ncalibration:\n"
                              "  parameters:\n    - {name: resonator_freq, initial: 3000, "
                              "lower: 1000, upper: 6000}\n    - {name: shaft_damping, initial: "
                              "9000, lower: 100, upper: 5000}\n  familly: bpfo\n"),
      &c, &error));
  EXPECT_NE(error.find("record file '/nonexistent/999.mat' does not exist"), std::string::npos)
      << error;
  EXPECT_NE(error.find("unknown parameter 'resonator_freq'"), std::string::npos) << error;
  EXPECT_NE(error.find("outside its bounds"), std::string::npos) << error;
  EXPECT_NE(error.find("familly"), std::string::npos) << error;
  EXPECT_NE(error.find("did you mean 'family'"), std::string::npos) << error;
  EXPECT_NE(error.find("a.yaml:"), std::string::npos) << error;  // file and line
}

// cage_speed_sd_per_record chooses each record's spread from the grid: without a grid of two
// values there is nothing to choose from, and the config is refused with the key's line.
TEST(CalibrationConfigTest, APerRecordSpreadNeedsAGridToChooseFrom) {
  const std::string path = ::testing::TempDir() + "/per_record.yaml";
  const auto load = [&](const std::string& grid, CalibrationConfig* c, std::string* error) {
    std::ofstream(path) << "model: " << Config("runs/cwru_131_outer_007_path.yaml") << "\n"
                        << "records:\n  - {path: " << Config("runs/cwru_131_outer_007.yaml")
                        << "}\ncalibration:\n" << grid
                        << "  cage_speed_sd_per_record: true\n  parameters:\n"
                        << "    - {name: path_mode1_mass_kg, initial: 5, lower: 0.05, upper: 200}\n";
    return LoadCalibrationConfig(path, c, error);
  };
  CalibrationConfig c;
  std::string error;
  EXPECT_FALSE(load("  cage_speed_sd_grid_percent: [1]\n", &c, &error));
  EXPECT_NE(error.find("per_record.yaml:"), std::string::npos) << error;
  EXPECT_NE(error.find("cage_speed_sd_per_record needs a cage_speed_sd_grid_percent of at least "
                       "two values"),
            std::string::npos)
      << error;
  EXPECT_FALSE(load("", &c, &error));
  EXPECT_NE(error.find("cage_speed_sd_per_record needs"), std::string::npos) << error;
}

// grid_search: continuation continues along a grid: without one of two values, or with a word
// other than full/continuation, the config is refused with the key's line and the choices.
TEST(CalibrationConfigTest, AGridContinuationNeedsAGridAndAKnownWord) {
  const std::string path = ::testing::TempDir() + "/grid_search.yaml";
  const auto load = [&](const std::string& lines, CalibrationConfig* c, std::string* error) {
    std::ofstream(path) << "model: " << Config("runs/cwru_131_outer_007_path.yaml") << "\n"
                        << "records:\n  - {path: " << Config("runs/cwru_131_outer_007.yaml")
                        << "}\ncalibration:\n" << lines << "  parameters:\n"
                        << "    - {name: path_mode1_mass_kg, initial: 5, lower: 0.05, upper: 200}\n";
    return LoadCalibrationConfig(path, c, error);
  };
  CalibrationConfig c;
  std::string error;
  EXPECT_FALSE(load("  cage_speed_sd_grid_percent: [1]\n  grid_search: continuation\n", &c, &error));
  EXPECT_NE(error.find("grid_search.yaml:6:"), std::string::npos) << error;
  EXPECT_NE(error.find("continuation needs a cage_speed_sd_grid_percent or slip_jitter_grid_rad"),
            std::string::npos)
      << error;
  EXPECT_FALSE(load("  cage_speed_sd_grid_percent: [0.1, 1]\n  grid_search: warm\n", &c, &error));
  EXPECT_NE(error.find("full"), std::string::npos) << error;
  EXPECT_NE(error.find("continuation"), std::string::npos) << error;
  error.clear();
  ASSERT_TRUE(load("  cage_speed_sd_grid_percent: [0.1, 1]\n  grid_search: continuation\n", &c,
                   &error))
      << error;
  EXPECT_TRUE(c.grid_continuation);
  ASSERT_TRUE(load("  slip_jitter_grid_rad: [0, 0.01]\n", &c, &error)) << error;
  EXPECT_FALSE(c.grid_continuation);  // full, the default
}

TEST(CalibrationConfigTest, MechanismNamesAreCheckedAndCarriedToTheFreeParameters) {
  const std::string dir = ::testing::TempDir();
  const auto write = [&](const std::string& text) {
    const std::string path = dir + "/mechanism.yaml";
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(("model: " + Config("runs/cwru_131_outer_007_path.yaml") + "\nrecords:\n  - path: " +
                Config("runs/cwru_131_outer_007.yaml") + "\ncalibration:\n  parameters:\n" + text)
                   .c_str(),
               f);
    std::fclose(f);
    return path;
  };
  CalibrationConfig c;
  std::string error;
  // A misspelt mechanism: refused, with the file, the key and the names it may take.
  EXPECT_FALSE(LoadCalibrationConfig(
      write("    - {name: pedestal_mass, initial: 6, lower: 1, upper: 20, mechanism: mas}\n"), &c,
      &error));
  EXPECT_NE(error.find("mechanism.yaml:"), std::string::npos) << error;
  EXPECT_NE(error.find("mechanism"), std::string::npos) << error;
  EXPECT_NE(error.find("effective mass"), std::string::npos) << error;
  // A named one regroups the parameter: the pedestal's mass counted with the load.
  ASSERT_TRUE(LoadCalibrationConfig(
      write("    - {name: pedestal_mass, initial: 6, lower: 1, upper: 20, mechanism: load}\n"
            "    - {name: path_mode1_mass_kg, initial: 5, lower: 0.1, upper: 50}\n"),
      &c, &error))
      << error;
  std::vector<FreeParameter> free;
  ASSERT_TRUE(MakeFreeParameters(c, 3000, &free, &error)) << error;
  ASSERT_EQ(free.size(), 2u);
  EXPECT_EQ(free[0].mechanism, "load");
  EXPECT_EQ(free[1].mechanism, "");  // its default, MechanismOf: effective mass
}

TEST(CalibrationConfigTest, PathModeParametersNeedTheirModes) {
  const std::string dir = ::testing::TempDir();
  const auto load = [&](const std::string& model, const std::string& calibration) {
    const std::string path = dir + "/path_cal.yaml";
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(("model: " + Config(model) + "\nrecords:\n  - path: " + Config("runs/cwru_131_outer_007.yaml") +
                "\ncalibration:\n" + calibration)
                   .c_str(),
               f);
    std::fclose(f);
    CalibrationConfig c;
    std::string error;
    EXPECT_FALSE(LoadCalibrationConfig(path, &c, &error));
    return error;
  };
  // The paper's resonator sensor has no path modes; the path config has two.
  std::string e = load("runs/cwru_131_outer_007.yaml",
                       "  parameters:\n    - {name: path_mode1_mass_kg, initial: 1, lower: 0.1, "
                       "upper: 10}\n");
  EXPECT_NE(e.find("parameter 'path_mode1_mass_kg' frees path mode 1, but the model has 0 path "
                   "modes"),
            std::string::npos)
      << e;
  e = load("runs/cwru_131_outer_007_path.yaml",
           "  parameters:\n    - {name: path_mode3_damping_ratio, initial: 0.01, lower: 0.002, "
           "upper: 0.2}\n    - {name: path_mode1_frequency_hz, initial: 3000, lower: 2000, "
           "upper: 6000}\n    - {name: path_mode2_damping_ratio, initial: 0.01, lower: 0.002, "
           "upper: 1.5}\n  psd_bands: 8\n");
  EXPECT_NE(e.find("frees path mode 3, but the model has 2 path modes"), std::string::npos) << e;
  EXPECT_NE(e.find("upper bound 6000 Hz lies at or above the Nyquist frequency 6000 Hz"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("upper bound 1.500 must be below 1"), std::string::npos) << e;
  EXPECT_NE(e.find("psd_bands needs a range 0 < lo < hi"), std::string::npos) << e;
  // The spectrum's background without a spectrum feature.
  e = load("runs/cwru_131_outer_007_path.yaml",
           "  parameters:\n    - {name: psd_background, initial: 0.01, lower: 1e-5, upper: 1}\n");
  EXPECT_NE(e.find("parameter 'psd_background' is the spectrum feature's background, but "
                   "calibration.psd_bands is not set"),
            std::string::npos)
      << e;
}

TEST(CalibrationConfigTest, EveryShippedCalibrationConfigLoads) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations")) {
    if (entry.path().extension() != ".yaml") continue;
    CalibrationConfig c;
    std::string error;
    EXPECT_TRUE(LoadCalibrationConfig(entry.path().string(), &c, &error)) << error;
    EXPECT_FALSE(c.parameters.empty()) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 4);
}

}  // namespace
}  // namespace bearingcal
