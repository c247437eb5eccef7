// Slip of the cage as a process (model/dynamics.h, ModelSetup::cage_slip, cage_speed_sd,
// cage_speed_correlation_s): the mean cage speed is ω_c(1 − s̄); the speed's fluctuation has the
// Ornstein–Uhlenbeck statistics it is drawn with; the fault frequencies follow the mean slip and
// the mean slip is recovered from an observed line; the defect breakpoints follow the random
// phase; a simulated record's BPFO line sits at the slipped frequency.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "calibrate/features.h"
#include "gtest/gtest.h"
#include "model/dynamics.h"
#include "model/simulator.h"
#include "signal/envelope.h"
#include "workflows/run_config.h"

namespace bearingcal {
namespace {

ModelSetup SlipSetup(double slip, double sd, double tau) {
  ModelSetup s;
  s.geometry = Skf6205();
  s.shaft_rpm = 1772.0;
  s.cage_slip = slip;
  s.cage_speed_sd = sd;
  s.cage_speed_correlation_s = tau;
  s.seed = 3;
  return s;
}

TEST(SlipTest, MeanCageSpeedIsTheKinematicOneLessTheSlip) {
  const double kin = CageAngularSpeed(Skf6205(), 1772.0);
  const BallKinematics steady(SlipSetup(0.004, 0.0, 0.1), 10.0);
  EXPECT_NEAR(steady.CagePhase(10.0), kin * (1 - 0.004) * 10.0, 1e-9);
  // With a spread of 1 % and τ = 0.1 s, the mean rate over 200 s has a standard error of
  // σ √(2τ/T) = 3.2e-4 of the speed.
  const BallKinematics random(SlipSetup(0.004, 0.01, 0.1), 200.0);
  EXPECT_NEAR(random.CagePhase(200.0) / (kin * (1 - 0.004) * 200.0), 1.0, 1.3e-3);
}

TEST(SlipTest, SpeedFluctuationHasTheOrnsteinUhlenbeckStatistics) {
  const double sd = 0.01, tau = 0.05, step = 2.5e-4;  // the table's step: min(2.5e-4, 0.05 τ)
  const BallKinematics k(SlipSetup(0.0, sd, tau), 400.0);
  const double rate = k.cage_rad_s();
  std::vector<double> eps;
  for (double t = 0; t + step < 400.0; t += step) {
    eps.push_back((k.CagePhase(t + step) - k.CagePhase(t)) / (rate * step) - 1.0);
  }
  double mean = 0, var = 0;
  for (double e : eps) mean += e / eps.size();
  for (double e : eps) var += (e - mean) * (e - mean) / eps.size();
  EXPECT_NEAR(mean, 0.0, 5e-4);
  // Each difference is the mean of two consecutive knots: variance σ² (1 + e^{−Δ/τ})/2.
  EXPECT_NEAR(std::sqrt(var), sd * std::sqrt(0.5 * (1 + std::exp(-step / tau))), 0.05 * sd);
  // Autocorrelation at lag τ: e^{−1}.
  const size_t lag = static_cast<size_t>(std::lround(tau / step));
  double c = 0;
  for (size_t i = 0; i + lag < eps.size(); ++i) c += (eps[i] - mean) * (eps[i + lag] - mean);
  c /= (eps.size() - lag) * var;
  EXPECT_NEAR(c, std::exp(-1.0), 0.05);
}

TEST(SlipTest, FaultFrequenciesFollowTheMeanSlipAndGiveItBack) {
  ModelSetup s = SlipSetup(0.0, 0.0, 0.1);
  const FaultFrequencies kin = ComputeFaultFrequencies(s.geometry, s.shaft_rpm);
  s.cage_slip = 0.0035;
  const FaultFrequencies f = SlippedFaultFrequencies(s);
  EXPECT_NEAR(f.bpfo_hz, kin.bpfo_hz * (1 - 0.0035), 1e-9);
  EXPECT_NEAR(f.ftf_hz, kin.ftf_hz * (1 - 0.0035), 1e-12);
  // BPFO + BPFI = Z f_s whatever the slip.
  EXPECT_NEAR(f.bpfo_hz + f.bpfi_hz, 9 * 1772.0 / 60.0, 1e-9);
  EXPECT_EQ(f.bsf_hz, kin.bsf_hz);
  ModelSetup k = s;
  k.cage_slip = 0.0;
  EXPECT_NEAR(MeanSlipFromFault(k, "bpfo", f.bpfo_hz), 0.0035, 1e-12);
  EXPECT_NEAR(MeanSlipFromFault(k, "bpfi", f.bpfi_hz), 0.0035, 1e-12);
  // CWRU 131: 1773 rpm, BPFO tracked at 105.55 Hz against the kinematic 105.93 (0.36 %).
  ModelSetup r = SlipSetup(0.0, 0.0, 0.1);
  r.shaft_rpm = 1773.0;
  const double nominal = ComputeFaultFrequencies(r.geometry, 1773.0).bpfo_hz;
  EXPECT_NEAR(MeanSlipFromFault(r, "bpfo", nominal * (1 - 0.0036)), 0.0036, 1e-12);
}

TEST(SlipTest, DefectBreakpointsFollowTheRandomPhase) {
  ModelSetup s = SlipSetup(0.003, 0.02, 0.05);
  s.defect.location = DefectLocation::kOuterRace;
  s.defect.profile = DefectProfile::kRectangular;
  s.defect.length_m = 0.178e-3;
  const BallKinematics k(s, 2.0);
  const std::vector<double> breaks = k.DefectBreakpoints(0.0, 1.5);
  // Where a ball enters or leaves the window (dense sampling every 2 µs), a breakpoint lies
  // within 4 µs: computed on the nominal phase they would drift by milliseconds.
  KinematicFrame a, b;
  int flips = 0;
  k.Evaluate(0.0, &a);
  for (double t = 2e-6; t < 1.5; t += 2e-6) {
    k.Evaluate(t, &b);
    bool changed = false;
    for (int j = 0; j < 9; ++j) changed = changed || ((a.defect_drop[j] > 0) != (b.defect_drop[j] > 0));
    if (changed) {
      ++flips;
      const auto it = std::lower_bound(breaks.begin(), breaks.end(), t - 4e-6);
      ASSERT_TRUE(it != breaks.end() && *it <= t + 4e-6) << "a ball crosses an edge at " << t
                                                           << " s with no breakpoint near";
    }
    std::swap(a, b);
  }
  // Two edges per ball passage: Z passages per cage turn.
  const double turns = k.CagePhase(1.5) / (2 * M_PI);
  EXPECT_NEAR(flips, 2 * 9 * turns, 2.5);
  EXPECT_NEAR(static_cast<double>(breaks.size()), 2 * 9 * turns, 2.5);
}

std::string SourceDir() {
  const char* env = std::getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}

TEST(SlipTest, SimulatedBpfoLineSitsAtTheSlippedFrequency) {
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(SourceDir() + "/configs/runs/cwru_131_outer_007.yaml", &run, &error))
      << error;
  run.setup.cage_slip = 0.01;  // 1 %: BPFO 105.87 -> 104.81 Hz
  run.simulation.duration_s = 4.0;
  SimulationResult<double> sim;
  ASSERT_TRUE(Simulate(run.setup, run.params, run.simulation, &sim, &error)) << error;
  EnvelopeOptions e;
  e.band_lo_hz = 2000;
  e.band_hi_hz = 4500;
  e.squared = true;
  e.max_frequency_hz = 700;
  EnvelopeSpectrum<double> ses;
  ASSERT_TRUE(ComputeEnvelopeSpectrum(sim.acceleration, 12000.0, e, &ses, &error)) << error;
  const double kin = ComputeFaultFrequencies(run.setup.geometry, run.setup.shaft_rpm).bpfo_hz;
  const double tracked = features::TrackFundamental(ses, kin, 5, 0.02);
  EXPECT_NEAR(tracked, kin * 0.99, 0.05);
  EXPECT_NEAR(SlippedFaultFrequencies(run.setup).bpfo_hz, kin * 0.99, 1e-9);
}

}  // namespace
}  // namespace bearingcal
