// The simulator end to end: impulse timing, step convergence, integrator agreement, step
// refusal, 48 kHz output, and failure instead of NaN.
#include "model/simulator.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <vector>

#include "gtest/gtest.h"
#include "model/contact.h"

namespace bearingcal {
namespace {
constexpr double kPi = 3.14159265358979323846;

// The README's default case (configs/runs/cwru_131_outer_007.yaml), built in code.
void DefaultCase(ModelSetup* s, ModelParameters<double>* p,
                 DefectLocation location = DefectLocation::kOuterRace) {
  *s = ModelSetup();
  s->geometry = Skf6205();
  s->shaft_rpm = 1772.0;
  s->entrainment_speed_m_s = 3.0;
  s->defect.location = location;
  s->defect.length_m = 0.007 * kInchToMeter;
  if (location == DefectLocation::kBall) s->defect.angle_rad = 0.0;
  *p = ModelParameters<double>();
  p->resonator_stiffness_n_per_m = std::pow(2.0 * kPi * 3300.0, 2);
  p->resonator_damping_n_s_per_m = 2.0 * 0.05 * std::sqrt(p->resonator_stiffness_n_per_m);
  p->contact_stiffness_n_per_m1_5 = ComputeContactStiffness(s->geometry).combined_n_per_m1_5;
  p->defect_depth_m = location == DefectLocation::kNone
                          ? 0.0
                          : ComputeDefectGeometry(s->defect, s->geometry).effective_depth_m;
}

double Rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return std::sqrt(s / x.size());
}

double RelativeDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(d / a.size()) / Rms(b);
}

// Amplitude of the DFT of x (mean removed, Hann window) at frequency f, by direct summation.
double ToneAmplitude(const std::vector<double>& x, double fs, double f) {
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  std::complex<double> acc = 0.0;
  double wsum = 0.0;
  for (size_t n = 0; n < x.size(); ++n) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * n / (x.size() - 1));
    acc += w * (x[n] - mean) * std::polar(1.0, -2.0 * kPi * f * n / fs);
    wsum += w;
  }
  return 2.0 * std::abs(acc) / wsum;
}

// In-place radix-2 FFT (size a power of two).
void Fft(std::vector<std::complex<double>>* a) {
  const size_t n = a->size();
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap((*a)[i], (*a)[j]);
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> w = std::polar(1.0, -2.0 * kPi / len);
    for (size_t i = 0; i < n; i += len) {
      std::complex<double> wk = 1.0;
      for (size_t k = 0; k < len / 2; ++k, wk *= w) {
        const std::complex<double> u = (*a)[i + k], v = (*a)[i + k + len / 2] * wk;
        (*a)[i + k] = u + v;
        (*a)[i + k + len / 2] = u - v;
      }
    }
  }
}

// Start times of the impulses in a force signal on a uniform grid: steps of the force larger
// than `threshold` per sample, grouped within `gap` samples.
std::vector<double> ImpulseTimes(const std::vector<double>& force, const std::vector<double>& t,
                                 double threshold, size_t gap) {
  std::vector<double> times;
  size_t last = 0;
  for (size_t i = 1; i < force.size(); ++i) {
    if (std::fabs(force[i] - force[i - 1]) > threshold) {
      if (times.empty() || i - last > gap) times.push_back(t[i]);
      last = i;
    }
  }
  return times;
}

// Least-squares slope of impulse times against their pass number, the number counted from the
// first impulse with a nominal period (so passes without a strike are allowed): the mean period.
double MeanPeriod(const std::vector<double>& times, double nominal_period) {
  const double n = times.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (double t : times) {
    const double k = std::round((t - times[0]) / nominal_period);
    sx += k;
    sy += t;
    sxx += k * k;
    sxy += k * t;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

void CheckImpulsePeriod(DefectLocation location, double expected_hz, double min_fraction) {
  ModelSetup s;
  ModelParameters<double> p;
  DefaultCase(&s, &p, location);
  SimulationOptions o;
  o.duration_s = 1.0;
  o.dual_rate = false;  // a uniform grid, so the force record is evenly sampled
  o.record_contact_force = true;
  SimulationResult<double> r;
  std::string error;
  ASSERT_TRUE(Simulate(s, p, o, &r, &error)) << error;
  // A ball dropping into the defect unloads: the bearing force jumps by tens of newtons within a
  // step, far more than the smooth ball-passage variation does (< 1 N per step).
  const std::vector<double> times =
      ImpulseTimes(r.contact_force_n, r.contact_force_time_s, 5.0,
                   static_cast<size_t>(0.3 / expected_hz / r.step.step_s));
  ASSERT_GT(times.size(), min_fraction * expected_hz) << "too few impulses found";
  const double period = MeanPeriod(times, 1.0 / expected_hz);
  EXPECT_NEAR(period * expected_hz, 1.0, 1e-3)
      << "impulse period " << period << " s against 1/" << expected_hz << " Hz";
}

TEST(Simulator, OuterRaceImpulsesComeAtBpfo) {
  CheckImpulsePeriod(DefectLocation::kOuterRace, ComputeFaultFrequencies(Skf6205(), 1772.0).bpfo_hz,
                     0.9);
}

TEST(Simulator, InnerRaceImpulsesComeAtBpfi) {
  // Only the passes through the load zone strike: the impulse train is BPFI-spaced, modulated by
  // the shaft rate, and the regression over the detected strikes still gives 1/BPFI.
  CheckImpulsePeriod(DefectLocation::kInnerRace, ComputeFaultFrequencies(Skf6205(), 1772.0).bpfi_hz,
                     0.25);
}

TEST(Simulator, HealthyBearingHasNoBpfoLine) {
  // Without a defect and without slip the only ball-pass effect is the varying compliance of the
  // rolling balls, a smooth and tiny line at BPFO; the defect makes it at least 40 dB stronger.
  const double bpfo = ComputeFaultFrequencies(Skf6205(), 1772.0).bpfo_hz;
  ModelSetup s;
  ModelParameters<double> p;
  SimulationOptions o;
  o.duration_s = 1.0;
  std::string error;
  double healthy = 0.0, faulty = 0.0, healthy_rms = 0.0, faulty_rms = 0.0;
  for (DefectLocation loc : {DefectLocation::kNone, DefectLocation::kOuterRace}) {
    DefaultCase(&s, &p, loc);
    SimulationResult<double> r;
    ASSERT_TRUE(Simulate(s, p, o, &r, &error)) << error;
    // The line of the resonator acceleration's envelope: its square's spectrum at BPFO.
    std::vector<double> sq(r.acceleration.size());
    for (size_t i = 0; i < sq.size(); ++i) sq[i] = r.acceleration[i] * r.acceleration[i];
    (loc == DefectLocation::kNone ? healthy : faulty) = ToneAmplitude(sq, o.output_fs_hz, bpfo);
    (loc == DefectLocation::kNone ? healthy_rms : faulty_rms) = Rms(r.acceleration);
  }
  EXPECT_LT(healthy, faulty * 1e-2) << "healthy " << healthy << " faulty " << faulty;
  EXPECT_LT(healthy_rms, 0.05 * faulty_rms);  // 0.025 against 1.18 m/s² when written
}

TEST(Simulator, HalvingTheStepChangesRmsByLessThanOnePercent) {
  ModelSetup s;
  ModelParameters<double> p;
  DefaultCase(&s, &p);
  SimulationOptions o;
  o.duration_s = 1.0;
  SimulationResult<double> a, b;
  std::string error;
  ASSERT_TRUE(Simulate(s, p, o, &a, &error)) << error;
  o.max_h_omega *= 0.5;
  o.min_transit_steps *= 2;
  ASSERT_TRUE(Simulate(s, p, o, &b, &error)) << error;
  EXPECT_NEAR(b.step.coarse_step_s, 0.5 * a.step.coarse_step_s, 1e-12);
  EXPECT_NEAR(b.step.step_s, 0.5 * a.step.step_s, 1e-12);
  EXPECT_LT(std::fabs(Rms(b.acceleration) / Rms(a.acceleration) - 1.0), 0.01);
  EXPECT_LT(RelativeDifference(a.acceleration, b.acceleration), 0.01);
}

TEST(Simulator, RungeKuttaDualRateUniformAndDormandPrinceAgree) {
  ModelSetup s;
  ModelParameters<double> p;
  DefaultCase(&s, &p);
  s.slip_jitter_rad = 0.01;
  SimulationOptions o;
  o.duration_s = 0.5;
  SimulationResult<double> dual, uniform, dp;
  std::string error;
  ASSERT_TRUE(Simulate(s, p, o, &dual, &error)) << error;
  o.dual_rate = false;
  ASSERT_TRUE(Simulate(s, p, o, &uniform, &error)) << error;
  o.integrator = IntegratorKind::kDormandPrince;
  o.dp_rtol = 1e-10;
  ASSERT_TRUE(Simulate(s, p, o, &dp, &error)) << error;
  EXPECT_LT(dual.step.fine_period_fraction, 0.1);
  EXPECT_EQ(uniform.step.fine_period_fraction, 1.0);
  EXPECT_LT(RelativeDifference(uniform.acceleration, dp.acceleration), 2e-3);
  EXPECT_LT(RelativeDifference(dual.acceleration, dp.acceleration), 1e-2);
  EXPECT_LT(std::fabs(Rms(dual.acceleration) / Rms(dp.acceleration) - 1.0), 2e-3);
}

TEST(Simulator, RefusesAnUnstableStep) {
  // The paper's 1e-4 s with the published 15 kHz resonator: hω ≈ 10 (docs/model.md §8).
  ModelSetup s;
  ModelParameters<double> p;
  DefaultCase(&s, &p);
  p.resonator_stiffness_n_per_m = 8.8826e9;
  p.resonator_damping_n_s_per_m = 9424.8;
  SimulationOptions o;
  o.output_fs_hz = 10000.0;
  o.step_s = 1e-4 / 2;  // must divide the 1e-4 s period; still unstable
  SimulationResult<double> r;
  std::string error;
  EXPECT_FALSE(Simulate(s, p, o, &r, &error));
  EXPECT_NE(error.find("unstable"), std::string::npos) << error;
  EXPECT_NE(error.find("step_s"), std::string::npos) << error;
  EXPECT_TRUE(r.acceleration.empty());
  // The limit it names is the RK4 stability bound for the ≈ 16 kHz mode: ≈ 2.8e-5 s.
  StepChoice choice;
  PreparedModel<double> pm;
  ASSERT_TRUE(PrepareModel(s, p, 0.0, &pm, &error));
  o.step_s = 0.0;
  ASSERT_TRUE(ChooseStep(s, p, pm, o, &choice, &error)) << error;
  EXPECT_NEAR(choice.fastest_mode_hz, 16.1e3, 0.5e3);
  EXPECT_NEAR(choice.max_stable_step_s, 2.8e-5, 0.2e-5);
  // A step that does not divide the output period is refused too.
  o.step_s = 3e-6;
  EXPECT_FALSE(ChooseStep(s, p, pm, o, &choice, &error));
  EXPECT_NE(error.find("divide"), std::string::npos) << error;
}

TEST(Simulator, FortyEightKilohertzShowsTheFifteenKilohertzResonator) {
  ModelSetup s;
  ModelParameters<double> p;
  DefaultCase(&s, &p);
  p.resonator_stiffness_n_per_m = 8.8826e9;
  p.resonator_damping_n_s_per_m = 9424.8;
  SimulationOptions o;
  o.output_fs_hz = 48000.0;
  o.duration_s = 0.25;
  SimulationResult<double> r;
  std::string error;
  ASSERT_TRUE(Simulate(s, p, o, &r, &error)) << error;
  ASSERT_EQ(r.acceleration.size(), 12000u);
  // Power in 1 kHz bands from a radix-2 FFT of the first 8192 samples: the resonance stands out
  // above the 8–23 kHz background by an order of magnitude.
  std::vector<std::complex<double>> x(8192);
  for (size_t i = 0; i < x.size(); ++i) x[i] = r.acceleration[i];
  Fft(&x);
  auto band = [&](double lo, double hi) {
    double e = 0.0;
    for (size_t k = 0; k < x.size() / 2; ++k) {
      const double f = k * o.output_fs_hz / x.size();
      if (f >= lo && f < hi) e += std::norm(x[k]);
    }
    return e;
  };
  double best_f = 0.0, best = 0.0;
  for (double lo = 8000.0; lo < 23000.0; lo += 1000.0) {
    if (band(lo, lo + 1000.0) > best) {
      best = band(lo, lo + 1000.0);
      best_f = lo + 500.0;
    }
  }
  EXPECT_NEAR(best_f, 16000.0, 1500.0);
  EXPECT_GT(band(15000.0, 17000.0), 10.0 * band(10000.0, 12000.0));
  EXPECT_GT(band(15000.0, 17000.0), 10.0 * band(20000.0, 22000.0));
}

TEST(Simulator, DivergenceIsAFailureNotNan) {
  // A shaft force that pushes the rings apart by more than a ball radius leaves the model.
  ModelSetup s;
  ModelParameters<double> p;
  DefaultCase(&s, &p);
  s.load_mode = LoadMode::kShaftForce;
  p.radial_load_n = 5e7;
  SimulationOptions o;
  o.duration_s = 0.05;
  SimulationResult<double> r;
  std::string error;
  EXPECT_FALSE(Simulate(s, p, o, &r, &error));
  EXPECT_FALSE(error.empty());
  for (double a : r.acceleration) EXPECT_TRUE(std::isfinite(a));
}

TEST(Simulator, SlipJitterIsSeededAndReproducible) {
  ModelSetup s;
  ModelParameters<double> p;
  DefaultCase(&s, &p);
  s.slip_jitter_rad = 0.01;
  SimulationOptions o;
  o.duration_s = 0.2;
  SimulationResult<double> a, b, c;
  std::string error;
  ASSERT_TRUE(Simulate(s, p, o, &a, &error));
  ASSERT_TRUE(Simulate(s, p, o, &b, &error));
  s.seed = 2;
  ASSERT_TRUE(Simulate(s, p, o, &c, &error));
  EXPECT_EQ(a.acceleration, b.acceleration);  // bit for bit
  EXPECT_NE(a.acceleration, c.acceleration);
}

}  // namespace
}  // namespace bearingcal
