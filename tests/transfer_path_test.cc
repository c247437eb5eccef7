// The transfer path (model/transfer_path.h) against closed forms: its steady-state response to a
// sinusoidal force is the modal accelerance A(ω) = Σ (−ω²/m_k)/(ω_k² − ω² + 2iζ_kω_kω), with the
// second-order error of the linear interpolation of the force; a constant force leaves it at rest;
// its free decay has the damped frequency and decay rate of the mode; its Jet derivatives agree
// with central differences. The modes' signs (a transfer FRF's modal constants, either sign): the
// response is Σ s_k A_k, and opposite signs make it fall as ω⁻² above the modes. Then the simulator
// with the path sensor, and the run config's path.
#include "model/transfer_path.h"

#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "model/simulator.h"
#include "workflows/run_config.h"

namespace bearingcal {
namespace {

constexpr double kTwoPiD = 2.0 * M_PI;

// Σ_k s_k A_k(ω), the closed form of the path's accelerance.
std::complex<double> Accelerance(const std::vector<PathMode<double>>& modes, double f_hz) {
  const double w = kTwoPiD * f_hz;
  std::complex<double> a = 0.0;
  for (const PathMode<double>& m : modes) {
    const double wk = kTwoPiD * m.frequency_hz;
    a += (-w * w * m.sign / m.modal_mass_kg) /
         std::complex<double>(wk * wk - w * w, 2.0 * m.damping_ratio * wk * w);
  }
  return a;
}

// The complex amplitude of the response to F = sin(2π f t) sampled every h, fitted over whole
// periods after 40 decay times.
std::complex<double> Response(const std::vector<PathMode<double>>& modes, double f_hz, double h) {
  ModalPath<double> path(modes.data(), static_cast<int>(modes.size()), h);
  double slowest = 1e9;
  for (const PathMode<double>& m : modes) {
    slowest = std::min(slowest, m.damping_ratio * kTwoPiD * m.frequency_hz);
  }
  const long settle = static_cast<long>(40.0 / slowest / h);
  const long window = static_cast<long>(std::llround(20.0 / f_hz / h));  // ≈ 20 periods
  double sc = 0, ss = 0, cc = 0, c_s = 0, y_s = 0, y_c = 0;
  for (long n = 0; n < settle + window; ++n) {
    const double t = n * h;
    const double y = path.Push(std::sin(kTwoPiD * f_hz * t));
    if (n < settle) continue;
    const double s = std::sin(kTwoPiD * f_hz * t), c = std::cos(kTwoPiD * f_hz * t);
    ss += s * s;
    cc += c * c;
    c_s += s * c;
    y_s += y * s;
    y_c += y * c;
    sc += 1;
  }
  // y ≈ p sin + q cos, least squares; the response of A to sin is Im(A e^{iωt}) = Re A sin + Im A cos.
  const double det = ss * cc - c_s * c_s;
  const double p = (y_s * cc - y_c * c_s) / det;
  const double q = (y_c * ss - y_s * c_s) / det;
  return {p, q};
}

TEST(TransferPathTest, SteadyStateIsTheModalAccelerance) {
  const std::vector<PathMode<double>> modes = {{2850.0, 0.02, 1.5}, {3400.0, 0.01, 0.8}};
  const double h = 1.0 / 960000.0;  // fine: the interpolation error is ~1e-4
  for (double f : {600.0, 2000.0, 2850.0, 3100.0, 3400.0, 4500.0}) {
    const std::complex<double> want = Accelerance(modes, f);
    const std::complex<double> got = Response(modes, f, h);
    EXPECT_NEAR(std::abs(got - want) / std::abs(want), 0.0, 2e-3) << f << " Hz: got " << got
                                                                 << ", want " << want;
  }
  // At resonance one mode's accelerance is i/(2 ζ m): 1/(2·0.01·0.8) = 62.5 (m/s²)/N, plus the
  // other mode's mass line.
  EXPECT_NEAR(std::abs(Accelerance({{3400.0, 0.01, 0.8}}, 3400.0)), 62.5, 1e-9);
}

PathMode<double> Mode(double f_hz, double zeta, double mass_kg, int sign) {
  PathMode<double> m;
  m.frequency_hz = f_hz;
  m.damping_ratio = zeta;
  m.modal_mass_kg = mass_kg;
  m.sign = sign;
  return m;
}

// Two modes of opposite sign: the steady state is |Σ s_k A_k| below, at, between and above them,
// within the interpolation error (2e-3 at 960 kHz). A path that dropped the sign (or put it on
// the force only, or on one term of the acceleration) gives |Σ A_k|, which differs by far more.
TEST(TransferPathTest, OppositeSignsGiveTheSignedSum) {
  const std::vector<PathMode<double>> signed_modes = {Mode(2850.0, 0.02, 1.5, +1),
                                                      Mode(3400.0, 0.01, 0.8, -1)};
  const std::vector<PathMode<double>> unsigned_modes = {Mode(2850.0, 0.02, 1.5, +1),
                                                        Mode(3400.0, 0.01, 0.8, +1)};
  const double h = 1.0 / 960000.0;
  for (double f : {600.0, 2000.0, 2850.0, 3100.0, 3400.0, 4500.0, 9000.0}) {
    const std::complex<double> want = Accelerance(signed_modes, f);
    const std::complex<double> got = Response(signed_modes, f, h);
    EXPECT_NEAR(std::abs(got) / std::abs(want), 1.0, 2e-3) << f << " Hz: got " << got
                                                           << ", want " << want;
    EXPECT_NEAR(std::abs(got - want) / std::abs(want), 0.0, 2e-3) << f << " Hz";
    // The test has power: off the resonances (where one mode dominates and the two sums differ
    // by 1-2 %) the unsigned sum is at least 10 % away.
    if (f != 2850.0 && f != 3400.0) {
      EXPECT_GT(std::abs(std::abs(Accelerance(unsigned_modes, f)) / std::abs(want) - 1.0), 0.1)
          << f << " Hz";
    }
  }
  // Flipping every sign flips the response: the path is linear in s_k/m_k.
  const std::vector<PathMode<double>> flipped = {Mode(2850.0, 0.02, 1.5, -1),
                                                 Mode(3400.0, 0.01, 0.8, +1)};
  const std::complex<double> a = Response(signed_modes, 3100.0, h);
  const std::complex<double> b = Response(flipped, 3100.0, h);
  EXPECT_NEAR(std::abs(a + b), 0.0, 1e-12 * std::abs(a));
}

// Above both modes: with equal masses and opposite signs the mass lines cancel and the accelerance
// falls as ω⁻² (−40 dB/decade); with equal signs it is flat at Σ 1/m_k. Measured on the path's own
// steady state at 10 and 20 kHz, ten times the modes. A sign that did not reach the mass line
// (e.g. applied to the stiffness term only) would leave it flat in both cases.
TEST(TransferPathTest, OppositeSignsFallAsOmegaToTheMinusTwoAboveTheModes) {
  const double h = 1.0 / 960000.0;
  const auto slope_db_per_decade = [&](const std::vector<PathMode<double>>& modes) {
    const double a1 = std::abs(Response(modes, 10000.0, h));
    const double a2 = std::abs(Response(modes, 20000.0, h));
    return 20.0 * std::log10(a2 / a1) / std::log10(2.0);
  };
  const double opposite =
      slope_db_per_decade({Mode(1000.0, 0.02, 2.0, +1), Mode(1500.0, 0.02, 2.0, -1)});
  const double same =
      slope_db_per_decade({Mode(1000.0, 0.02, 2.0, +1), Mode(1500.0, 0.02, 2.0, +1)});
  EXPECT_NEAR(opposite, -40.0, 1.5);
  EXPECT_NEAR(same, 0.0, 0.5);
  // The same-sign level is near the mass line 2/m = 1 (m/s²)/N (1.0165 at 10 kHz); the
  // opposite-sign one is far below it, ≈ (f₂² − f₁²)/(m f²): 0.00654 at 10 kHz (closed form).
  EXPECT_NEAR(std::abs(Response({Mode(1000.0, 0.02, 2.0, +1), Mode(1500.0, 0.02, 2.0, +1)},
                                10000.0, h)),
              1.0165, 0.005);
  EXPECT_NEAR(std::abs(Response({Mode(1000.0, 0.02, 2.0, +1), Mode(1500.0, 0.02, 2.0, -1)},
                                10000.0, h)),
              0.00654, 0.0002);
}

TEST(TransferPathTest, InterpolationErrorIsSecondOrder) {
  const std::vector<PathMode<double>> modes = {{3000.0, 0.03, 1.0}};
  const double f = 2500.0;
  const std::complex<double> want = Accelerance(modes, f);
  const double e1 = std::abs(Response(modes, f, 1.0 / 48000.0) - want);
  const double e2 = std::abs(Response(modes, f, 1.0 / 96000.0) - want);
  const double e4 = std::abs(Response(modes, f, 1.0 / 192000.0) - want);
  EXPECT_NEAR(std::log2(e1 / e2), 2.0, 0.15);
  EXPECT_NEAR(std::log2(e2 / e4), 2.0, 0.15);
  // At 48 kHz (4 filter samples per 12 kHz output period) the error stays below 2 %.
  EXPECT_LT(e1 / std::abs(want), 0.02);
}

TEST(TransferPathTest, ConstantForceLeavesItAtRestAndFreeDecayIsTheMode) {
  const std::vector<PathMode<double>> modes = {{2000.0, 0.05, 2.0}};
  const double h = 1.0 / 48000.0;
  ModalPath<double> path(modes.data(), 1, h);
  for (int n = 0; n < 1000; ++n) EXPECT_EQ(path.Push(500.0), 0.0) << n;  // 500 N static load
  // A force step of 1 N: a(0+) = F/m (the mass line), then the damped oscillation: the ratio of
  // successive peaks is exp(−2π ζ/√(1 − ζ²)).
  std::vector<double> a;
  for (int n = 0; n < 2000; ++n) a.push_back(path.Push(501.0));
  // The first sample after the step holds half the step's ramp; the peaks come later.
  std::vector<double> peaks;
  for (size_t n = 2; n + 1 < a.size(); ++n) {
    if (a[n] > a[n - 1] && a[n] >= a[n + 1] && a[n] > 0) peaks.push_back(a[n]);
  }
  ASSERT_GE(peaks.size(), 4u);
  const double zeta = 0.05;
  const double decrement = std::exp(-kTwoPiD * zeta / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(peaks[2] / peaks[1], decrement, 0.01);
  EXPECT_NEAR(peaks[3] / peaks[2], decrement, 0.01);
}

TEST(TransferPathTest, JetDerivativesMatchCentralDifferences) {
  // The response at one sample after a burst of force, differentiated with respect to f, ζ, m.
  const auto run = [](const PathMode<Jet>& mode) {
    ModalPath<Jet> path(&mode, 1, 1.0 / 48000.0);
    Jet y(0.0);
    for (int n = 0; n < 400; ++n) y = path.Push(Jet(n < 20 ? 100.0 * n : 0.0));
    return y;
  };
  PathMode<Jet> m;
  m.frequency_hz = Jet(2900.0, 0);
  m.damping_ratio = Jet(0.03, 1);
  m.modal_mass_kg = Jet(1.2, 2);
  const Jet y = run(m);
  const double base[3] = {2900.0, 0.03, 1.2};
  for (int i = 0; i < 3; ++i) {
    const double step = 1e-6 * base[i];
    double v[2][3] = {{base[0], base[1], base[2]}, {base[0], base[1], base[2]}};
    v[0][i] += step;
    v[1][i] -= step;
    double y_pm[2];
    for (int s = 0; s < 2; ++s) {
      PathMode<Jet> q;
      q.frequency_hz = Jet(v[s][0]);
      q.damping_ratio = Jet(v[s][1]);
      q.modal_mass_kg = Jet(v[s][2]);
      y_pm[s] = run(q).a;
    }
    const double fd = (y_pm[0] - y_pm[1]) / (2 * step);
    EXPECT_NEAR(y.v[i], fd, 1e-5 * std::abs(fd) + 1e-9) << "parameter " << i;
  }
  EXPECT_NEAR(y.v[2], -y.a / 1.2, 1e-12 * std::abs(y.a));  // a ∝ 1/m exactly
}

// The sign is not a parameter: Cast keeps it (the calibration's Jet parameters come from Cast),
// and a negative mode negates the Jet path's value and its derivatives.
TEST(TransferPathTest, SignSurvivesCastAndNegatesTheJetPath) {
  ModelParameters<double> p;
  p.path_modes[1].sign = -1;
  const ModelParameters<Jet> pj = p.Cast<Jet>();
  EXPECT_EQ(pj.path_modes[0].sign, 1);
  EXPECT_EQ(pj.path_modes[1].sign, -1);
  const auto run = [](int sign) {
    PathMode<Jet> mode;
    mode.frequency_hz = Jet(2900.0, 0);
    mode.damping_ratio = Jet(0.03, 1);
    mode.modal_mass_kg = Jet(1.2, 2);
    mode.sign = sign;
    ModalPath<Jet> path(&mode, 1, 1.0 / 48000.0);
    Jet y(0.0);
    for (int n = 0; n < 400; ++n) y = path.Push(Jet(n < 20 ? 100.0 * n : 0.0));
    return y;
  };
  const Jet plus = run(+1), minus = run(-1);
  ASSERT_NE(plus.a, 0.0);
  EXPECT_EQ(minus.a, -plus.a);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(minus.v[i], -plus.v[i]) << "parameter " << i;
  // The model refuses a sign other than ±1.
  p.path_modes[1].sign = 0;
  std::string error;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("path mode 2 sign 0 must be +1 or -1"), std::string::npos) << error;
}

std::string SourceDir() {
  const char* env = std::getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}

TEST(TransferPathTest, SimulatorWithThePathSensorRingsAtTheMode) {
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(SourceDir() + "/configs/runs/cwru_131_outer_007.yaml", &run, &error))
      << error;
  run.setup.sensor = SensorOutput::kTransferPath;
  run.setup.path_modes = 1;
  run.params.path_modes[0] = {3000.0, 0.02, 1.0};
  run.simulation.duration_s = 0.5;
  SimulationResult<double> result;
  ASSERT_TRUE(Simulate(run.setup, run.params, run.simulation, &result, &error)) << error;
  ASSERT_EQ(result.acceleration.size(), 6000u);
  // The signal's power peaks near the mode: compare the DFT power in 2.8–3.2 kHz with
  // 1.0–1.4 kHz and 4.6–5.0 kHz (Goertzel sums every 10 Hz).
  const auto band_power = [&](double lo, double hi) {
    double p = 0;
    for (double f = lo; f <= hi; f += 10.0) {
      std::complex<double> s = 0;
      for (size_t n = 0; n < result.acceleration.size(); ++n) {
        s += result.acceleration[n] * std::polar(1.0, -kTwoPiD * f * n / 12000.0);
      }
      p += std::norm(s);
    }
    return p;
  };
  const double at_mode = band_power(2800, 3200);
  EXPECT_GT(at_mode, 100 * band_power(1000, 1400));
  EXPECT_GT(at_mode, 100 * band_power(4600, 5000));
  for (double a : result.acceleration) ASSERT_TRUE(std::isfinite(a));
  // Halving the modal mass doubles the signal (the path is linear in 1/m and one-way).
  SimulationResult<double> half;
  run.params.path_modes[0].modal_mass_kg = 0.5;
  ASSERT_TRUE(Simulate(run.setup, run.params, run.simulation, &half, &error)) << error;
  for (size_t n = 0; n < result.acceleration.size(); n += 997) {
    EXPECT_NEAR(half.acceleration[n], 2.0 * result.acceleration[n],
                1e-9 * std::abs(result.acceleration[n]) + 1e-12);
  }
  // A mode between the passband edge (4.8 kHz) and Nyquist runs; one at Nyquist is refused.
  run.params.path_modes[0].frequency_hz = 5500.0;
  EXPECT_TRUE(Simulate(run.setup, run.params, run.simulation, &half, &error)) << error;
  run.params.path_modes[0].frequency_hz = 6000.0;
  EXPECT_FALSE(Simulate(run.setup, run.params, run.simulation, &half, &error));
  EXPECT_NE(error.find("path mode 1 at 6000 Hz lies at or above the Nyquist frequency 6000 Hz of "
                       "the 12000 Hz output"),
            std::string::npos)
      << error;
}

// ReplayPath: the path driven by a recorded bearing force is the simulator's path signal, to the
// bit in double (the same pushes through the same filter), for other path modes than the
// recording's (the bearing does not see the path), and with Jet modes its derivatives are those
// of the full Jet simulation. Catches: a force recorded at other points than the pushes (every
// step instead of every filter-grid point), a decimator with another first centre, a replay that
// ignores the modes, a path that acts back on the bearing.
TEST(TransferPathTest, ReplayedPathIsTheSimulatorsSignal) {
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(SourceDir() + "/configs/runs/cwru_131_outer_007.yaml", &run, &error))
      << error;
  run.setup.sensor = SensorOutput::kTransferPath;
  run.setup.path_modes = 2;
  run.params.path_modes[0] = {2900.0, 0.01, 3.0};
  run.params.path_modes[1] = {3500.0, 0.02, 5.0, -1};
  run.simulation.duration_s = 0.25;
  SimulationOptions recorded = run.simulation;
  recorded.record_path_force = true;
  SimulationResult<double> bearing;
  ASSERT_TRUE(Simulate(run.setup, run.params, recorded, &bearing, &error)) << error;
  ASSERT_GT(bearing.path_force_n.size(), bearing.acceleration.size());
  // Other modes than the recording's: the replay against a full simulation with them.
  ModelParameters<double> other = run.params;
  other.path_modes[0] = {2700.0, 0.005, 1.5};
  other.path_modes[1].modal_mass_kg = 9.0;
  SimulationResult<double> full, replayed;
  ASSERT_TRUE(Simulate(run.setup, other, run.simulation, &full, &error)) << error;
  ASSERT_TRUE(ReplayPath(bearing, run.setup, other, run.simulation, &replayed, &error)) << error;
  ASSERT_EQ(replayed.acceleration.size(), full.acceleration.size());
  EXPECT_EQ(replayed.acceleration, full.acceleration);
  EXPECT_EQ(replayed.output_fs_hz, full.output_fs_hz);
  // Jet: mode 1's frequency and mode 2's mass carry derivatives.
  ModelParameters<Jet> jp = other.Cast<Jet>();
  jp.path_modes[0].frequency_hz.v[0] = 1.0;
  jp.path_modes[1].modal_mass_kg.v[1] = 1.0;
  SimulationResult<Jet> jfull, jreplayed;
  ASSERT_TRUE(Simulate(run.setup, jp, run.simulation, &jfull, &error)) << error;
  ASSERT_TRUE(ReplayPath(bearing, run.setup, jp, run.simulation, &jreplayed, &error)) << error;
  ASSERT_EQ(jreplayed.acceleration.size(), jfull.acceleration.size());
  // The full Jet run integrates the bearing in Jet arithmetic, which rounds differently from the
  // double run the replay's force comes from: agreement to 1e-9 of the signal's scale.
  double scale = 0, scale0 = 0, scale1 = 0;
  for (const Jet& a : jfull.acceleration) {
    scale = std::max(scale, std::abs(a.a));
    scale0 = std::max(scale0, std::abs(a.v[0]));
    scale1 = std::max(scale1, std::abs(a.v[1]));
  }
  ASSERT_GT(scale0, 0.0);
  ASSERT_GT(scale1, 0.0);
  for (size_t n = 0; n < jfull.acceleration.size(); ++n) {
    ASSERT_NEAR(jreplayed.acceleration[n].a, jfull.acceleration[n].a, 1e-9 * scale) << n;
    ASSERT_NEAR(jreplayed.acceleration[n].v[0], jfull.acceleration[n].v[0], 1e-9 * scale0) << n;
    ASSERT_NEAR(jreplayed.acceleration[n].v[1], jfull.acceleration[n].v[1], 1e-9 * scale1) << n;
  }
  // What it refuses, with the reason.
  other.path_modes[0].frequency_hz = 6000.0;
  EXPECT_FALSE(ReplayPath(bearing, run.setup, other, run.simulation, &replayed, &error));
  EXPECT_NE(error.find("path mode 1 at 6000 Hz lies at or above the Nyquist"), std::string::npos)
      << error;
  other.path_modes[0].frequency_hz = 2700.0;
  other.path_modes[0].damping_ratio = 1.5;
  EXPECT_FALSE(ReplayPath(bearing, run.setup, other, run.simulation, &replayed, &error));
  EXPECT_NE(error.find("path mode 1 damping ratio 1.5 must lie in (0, 1)"), std::string::npos)
      << error;
  other.path_modes[0].damping_ratio = 0.005;
  SimulationResult<double> unrecorded;
  ASSERT_TRUE(Simulate(run.setup, run.params, run.simulation, &unrecorded, &error)) << error;
  EXPECT_FALSE(ReplayPath(unrecorded, run.setup, other, run.simulation, &replayed, &error));
  EXPECT_NE(error.find("record_path_force"), std::string::npos) << error;
  SimulationOptions longer = run.simulation;
  longer.duration_s = 0.5;
  EXPECT_FALSE(ReplayPath(bearing, run.setup, other, longer, &replayed, &error));
  EXPECT_NE(error.find("samples"), std::string::npos) << error;
}

TEST(TransferPathTest, RunConfigPathSection) {
  const std::string dir = ::testing::TempDir();
  const auto load = [&](const std::string& sensor, RunConfig* run) {
    const std::string path = dir + "/path_run.yaml";
    std::ofstream(path) << "bearing: " << SourceDir() << "/configs/bearings/skf6205.yaml\n"
                        << "rig: " << SourceDir() << "/configs/rigs/sawalhi_3k3.yaml\n"
                        << "operating: {speed_rpm: 1772, bearing_load_n: 500}\n"
                        << "defect: {location: outer_race, length_in: 0.007}\n"
                        << "sensor:\n" << sensor;
    std::string error;
    return LoadRunConfig(path, run, &error) ? std::string() : error;
  };
  RunConfig run;
  EXPECT_EQ(load("  output: path\n  path_modes:\n"
                 "    - {frequency_hz: 2850, damping_ratio: 0.02, modal_mass_kg: 1.5}\n"
                 "    - {frequency_hz: 3400, damping_ratio: 0.01, modal_mass_kg: 0.8}\n",
                 &run),
            "");
  EXPECT_EQ(run.setup.sensor, SensorOutput::kTransferPath);
  EXPECT_EQ(run.setup.path_modes, 2);
  EXPECT_EQ(run.params.path_modes[1].frequency_hz, 3400.0);
  EXPECT_EQ(run.params.path_modes[1].damping_ratio, 0.01);
  EXPECT_EQ(run.params.path_modes[1].modal_mass_kg, 0.8);
  EXPECT_EQ(run.params.path_modes[0].sign, 1);  // the default
  EXPECT_EQ(run.params.path_modes[1].sign, 1);
  EXPECT_EQ(load("  output: path\n  path_modes:\n"
                 "    - {frequency_hz: 2850, damping_ratio: 0.02, modal_mass_kg: 1.5, sign: +1}\n"
                 "    - {frequency_hz: 3400, damping_ratio: 0.01, modal_mass_kg: 0.8, sign: -1}\n",
                 &run),
            "");
  EXPECT_EQ(run.params.path_modes[0].sign, 1);
  EXPECT_EQ(run.params.path_modes[1].sign, -1);
  // A sign other than ±1 is refused at its line, naming the key and the fix.
  for (const std::string bad : {"0", "2"}) {
    const std::string e = load("  output: path\n  path_modes:\n"
                               "    - {frequency_hz: 2850, damping_ratio: 0.02, modal_mass_kg: 1.5}\n"
                               "    - {frequency_hz: 3400, damping_ratio: 0.01, modal_mass_kg: 0.8, "
                               "sign: " + bad + "}\n",
                               &run);
    EXPECT_NE(e.find("path_run.yaml:9:"), std::string::npos) << e;
    EXPECT_NE(e.find("key 'sensor.path_modes[1].sign' = " + bad + " must be +1 or -1"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("e.g. sign: -1"), std::string::npos) << e;
  }
  EXPECT_NE(load("  output: path\n  path_modes:\n    - {frequency_hz: 2000, damping_ratio: 0.02, "
                 "modal_mass_kg: 1, sign: minus}\n",
                 &run)
                .find("sensor.path_modes[0].sign"),
            std::string::npos);
  EXPECT_NE(load("  output: path\n", &run).find("output: path needs 1 to 4 path_modes"),
            std::string::npos);
  EXPECT_NE(load("  path_modes:\n    - {frequency_hz: 2850, damping_ratio: 0.02, "
                 "modal_mass_kg: 1}\n",
                 &run)
                .find("path_modes apply to output: path only"),
            std::string::npos);
  const std::string high = load("  output: path\n  path_modes:\n    - {frequency_hz: 6500, "
                                "damping_ratio: 0.02, modal_mass_kg: 1}\n",
                                &run);
  EXPECT_NE(high.find("sensor.path_modes[0].frequency_hz' = 6500 Hz lies at or above the Nyquist "
                      "frequency 6000 Hz"),
            std::string::npos)
      << high;
  EXPECT_NE(load("  output: path\n  path_modes:\n    - {frequency_hz: 2000, damping_ratio: 0, "
                 "modal_mass_kg: 1}\n",
                 &run)
                .find("damping_ratio"),
            std::string::npos);
  EXPECT_NE(load("  output: path\n  path_modes:\n    - {frequency_hz: 2000, damping_ratio: 0.02, "
                 "modal_mas_kg: 1}\n",
                 &run)
                .find("modal_mas_kg"),
            std::string::npos);
}

}  // namespace
}  // namespace bearingcal
