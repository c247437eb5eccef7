// Absolute response levels against closed forms and against an independent implementation.
//
// Ratio laws (bigger defect, louder signal) cannot see a wrong absolute level: doubling the
// resonator damping in model/dynamics.cc passed the dynamics, simulator, jet and calibrate tests.
// These tests pin the level itself:
//   1. the unit resonator (docs/model.md §5: m_r ÿ_b + c_r(ẏ_b − ẏ_p) + k_r(y_b − y_p) = −m_r g), driven
//      through BearingDynamics::Derivatives with the pedestal held still, against the textbook
//      single-degree-of-freedom step and impulse responses;
//   2. the RMS of the README's default case (simplified: no film, no friction, no gravity) from
//      Simulate against a separate, straightforward implementation of the same 5-DOF equations in
//      this file (its own kinematics, defect profile, contact law, equilibrium and RK4).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "model/dynamics.h"
#include "model/simulator.h"

namespace bearingcal {
namespace {
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// 1. The unit resonator on a pedestal held still.

struct Resonator {
  double m, k, c;
  double wn() const { return std::sqrt(k / m); }
  double zeta() const { return c / (2.0 * std::sqrt(k * m)); }
  double wd() const { return wn() * std::sqrt(1.0 - zeta() * zeta()); }
};

// Integrates (y_b, ẏ_b) with classical RK4, the accelerations taken from the project's
// BearingDynamics::Derivatives with every other state held at zero (the pedestal is ground and
// the rings never touch: the clearance is 1 mm). Returns y_b at t = n h, n = 0 … steps.
std::vector<double> ResonatorResponse(const Resonator& r, bool gravity, double y0, double v0,
                                      double h, int steps) {
  ModelSetup s;
  s.geometry = Skf6205();
  s.film_model = FilmModel::kOff;
  s.gravity = gravity;
  ModelParameters<double> p;
  p.resonator_mass_kg = r.m;
  p.resonator_stiffness_n_per_m = r.k;
  p.resonator_damping_n_s_per_m = r.c;
  p.radial_clearance_m = 1e-3;
  BearingDynamics<double>::Derived derived;  // no contact, no shaft force
  derived.contact_constant = p.contact_stiffness_n_per_m1_5;
  BearingDynamics<double> dyn(s, p, derived);
  BallKinematics kin(s, 0.0);
  KinematicFrame frame;
  kin.Evaluate(0.0, &frame);
  auto rhs = [&](double y, double v, double* dy, double* dv) {
    StateVector<double> x = StateVector<double>::Zero(), d;
    x[kYb] = y;
    x[kVyb] = v;
    dyn.Derivatives(frame, x, &d);
    *dy = d[kYb];
    *dv = d[kVyb];
    EXPECT_EQ(dyn.SensorAcceleration(d), d[kVyb]);  // the default sensor is ÿ_b
  };
  std::vector<double> y(steps + 1);
  double yy = y0, vv = v0;
  y[0] = yy;
  for (int n = 0; n < steps; ++n) {
    double k1y, k1v, k2y, k2v, k3y, k3v, k4y, k4v;
    rhs(yy, vv, &k1y, &k1v);
    rhs(yy + 0.5 * h * k1y, vv + 0.5 * h * k1v, &k2y, &k2v);
    rhs(yy + 0.5 * h * k2y, vv + 0.5 * h * k2v, &k3y, &k3v);
    rhs(yy + h * k3y, vv + h * k3v, &k4y, &k4v);
    yy += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
    vv += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    y[n + 1] = yy;
  }
  return y;
}

// Times (linearly interpolated) where y − level changes sign from below to above.
std::vector<double> UpCrossings(const std::vector<double>& y, double level, double h) {
  std::vector<double> t;
  for (size_t n = 1; n < y.size(); ++n) {
    const double a = y[n - 1] - level, b = y[n] - level;
    if (a < 0.0 && b >= 0.0) t.push_back(h * (n - 1 + a / (a - b)));
  }
  return t;
}

// Local maxima of y, refined by a parabola through three samples: (time, value).
std::vector<std::pair<double, double>> Maxima(const std::vector<double>& y, double h) {
  std::vector<std::pair<double, double>> out;
  for (size_t n = 1; n + 1 < y.size(); ++n) {
    if (y[n] > y[n - 1] && y[n] >= y[n + 1]) {
      const double a = y[n - 1], b = y[n], c = y[n + 1];
      const double den = a - 2.0 * b + c;
      const double delta = den != 0.0 ? 0.5 * (a - c) / den : 0.0;
      out.push_back({h * (n + delta), b - 0.25 * (a - c) * delta});
    }
  }
  return out;
}

// The published 15 kHz, 5 % resonator (docs/model.md §6, the model's defaults) and the 3.3 kHz one of
// the README's default rig (configs/rigs/sawalhi_3k3.yaml).
std::vector<Resonator> Resonators() {
  const ModelParameters<double> defaults;
  const double k33 = std::pow(2.0 * kPi * 3300.0, 2);
  return {{defaults.resonator_mass_kg, defaults.resonator_stiffness_n_per_m,
           defaults.resonator_damping_n_s_per_m},
          {1.0, k33, 2.0 * 0.05 * std::sqrt(k33)}};
}

TEST(UnitResonator, DefaultsAreTheFifteenKilohertzFivePercentResonator) {
  // docs/model.md §6: k_r = 8.8826e9 N/m, c_r = 9424.8 N s/m, m_r = 1 kg give 15.000 kHz and ζ = 0.0500.
  const Resonator r = Resonators()[0];
  EXPECT_NEAR(r.wn() / (2.0 * kPi), 15000.0, 0.5);
  EXPECT_NEAR(r.zeta(), 0.05, 1e-5);
}

TEST(UnitResonator, StepResponseHasTheClosedFormDeflectionOvershootAndPeriod) {
  // Gravity switched on at t = 0 with the resonator at rest and its spring unstretched is a force
  // step F = −m_r g. A linear oscillator answers with
  //   y(t) = y_st [1 − e^{−ζω_n t}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t)],  y_st = F/k_r,
  // first extreme at t = π/ω_d with overshoot (y_max − y_st)/y_st = exp(−ζπ/√(1−ζ²)) (0.85447 for
  // ζ = 0.05), period 2π/ω_d, settling on y_st.
  // Bugs caught: c_r doubled or dropped in spring_r (overshoot 0.7292 or 1; dynamics.cc), k_r or
  // m_r mis-scaled (y_st, period), the resonator's gravity term lost (no response at all).
  // Tried on a scratch copy: c_r doubled in spring_r fails the overshoot, its time and the period.
  for (const Resonator& r : Resonators()) {
    SCOPED_TRACE(r.wn() / (2.0 * kPi));
    const double period = 2.0 * kPi / r.wd();
    const double h = period / 2000.0;
    const int steps = static_cast<int>(60.0 * period / h);
    const std::vector<double> y = ResonatorResponse(r, true, 0.0, 0.0, h, steps);
    const double y_st = -r.m * kStandardGravity / r.k;
    // Settled: after 60 periods the transient is e^{−2π·0.05·60} ≈ 7e-9 of y_st.
    EXPECT_NEAR(y.back() / y_st, 1.0, 1e-6);
    // y_st is negative (downward): the first extreme is the minimum.
    std::vector<double> neg(y.size());
    for (size_t n = 0; n < y.size(); ++n) neg[n] = -y[n];
    const auto peaks = Maxima(neg, h);
    ASSERT_GE(peaks.size(), 3u);
    const double z = r.zeta();
    const double overshoot = std::exp(-z * kPi / std::sqrt(1.0 - z * z));
    EXPECT_NEAR(overshoot, 0.854467, 1e-5);
    EXPECT_NEAR(-peaks[0].second / y_st - 1.0, overshoot, 1e-5);
    EXPECT_NEAR(peaks[0].first / (0.5 * period), 1.0, 1e-4);
    // Period from the crossings of y_st (linear interpolation, 2000 steps per period).
    std::vector<double> up;
    for (size_t n = 1; n < y.size(); ++n) {
      const double a = y[n - 1] - y_st, b = y[n] - y_st;
      if (a > 0.0 && b <= 0.0) up.push_back(h * (n - 1 + a / (a - b)));
      if (up.size() == 11) break;
    }
    ASSERT_EQ(up.size(), 11u);
    EXPECT_NEAR((up[10] - up[0]) / 10.0 / period, 1.0, 1e-6);
  }
}

TEST(UnitResonator, ImpulseResponseHasTheClosedFormPeakAndDecayRate) {
  // An impulse I on the resonator at rest gives ẏ_b(0+) = I/m_r and then
  //   y(t) = I/(m_r ω_d) e^{−ζω_n t} sin ω_d t.
  // Its first peak is at tan(ω_d t_p) = √(1−ζ²)/ζ, of height
  //   y_p = I/(m_r ω_d) e^{−ζω_n t_p} sin(ω_d t_p) = I/(m_r ω_n) exp(−ζω_n t_p)   (= 0.92553 I/(m ω_d)
  // for ζ = 0.05); successive peaks decay as e^{−ζω_n t}.
  // Bugs caught: c_r doubled (decay rate ×2, peak −7 %), c_r applied to the pedestal's velocity
  // only or with the wrong sign (no decay or growth), k_r or m_r mis-scaled (peak, period).
  // Tried on a scratch copy: c_r doubled fails the peak, its time, the decay rate and the period.
  const double impulse = 1e-3;  // N s
  for (const Resonator& r : Resonators()) {
    SCOPED_TRACE(r.wn() / (2.0 * kPi));
    const double period = 2.0 * kPi / r.wd();
    const double h = period / 2000.0;
    const int steps = static_cast<int>(12.0 * period / h);
    const std::vector<double> y = ResonatorResponse(r, false, 0.0, impulse / r.m, h, steps);
    const double z = r.zeta();
    const double tp = std::atan(std::sqrt(1.0 - z * z) / z) / r.wd();
    const double yp = impulse / (r.m * r.wd()) * std::exp(-z * r.wn() * tp) * std::sin(r.wd() * tp);
    EXPECT_NEAR(yp / (impulse / (r.m * r.wd())), 0.92553, 1e-5);
    const auto peaks = Maxima(y, h);
    ASSERT_GE(peaks.size(), 11u);
    EXPECT_NEAR(peaks[0].second / yp, 1.0, 1e-6);
    EXPECT_NEAR(peaks[0].first / tp, 1.0, 1e-4);
    // Decay rate from the first and eleventh peaks (ten periods apart): ζω_n.
    const double rate =
        std::log(peaks[0].second / peaks[10].second) / (peaks[10].first - peaks[0].first);
    EXPECT_NEAR(rate / (z * r.wn()), 1.0, 1e-5);
    EXPECT_NEAR((peaks[10].first - peaks[0].first) / 10.0 / period, 1.0, 1e-5);
    // Zero crossings upward are a period apart, the first one period after the impulse.
    const std::vector<double> up = UpCrossings(y, 0.0, h);
    ASSERT_GE(up.size(), 2u);
    EXPECT_NEAR(up[0] / period, 1.0, 1e-5);
  }
}

// ---------------------------------------------------------------------------------------------
// 2. The default case's RMS from an independent implementation.
//
// Simplified default case: SKF 6205 at 1772 rpm, 500 N carried by the bearing, 5 µm clearance,
// K = 9.3e9 N/m^1.5, loss factor 0.05 at 2π·BPFO, 0.007 in outer-race defect at 6:00 (sine entry,
// λ_e = 0.2, race curvature on), the Sawalhi rig with the 3.3 kHz, 5 % resonator — as
// configs/runs/cwru_131_outer_007.yaml — but without the oil film, friction and gravity, so that
// the equations below stay short. Output at 120 kHz so that the anti-alias filter (passband
// 48 kHz) passes everything the resonator rings with and the two sides can be compared sample by
// sample, without modelling the decimator.

struct Rig {
  double ms = 3.2638, ks = 7.42e7, cs = 1376.8;
  double mp = 6.638, kp = 1.51e7, cp = 2210.7;
  double mr = 1.0, kr = std::pow(2.0 * kPi * 3300.0, 2), cr = 2.0 * 0.05 * std::sqrt(kr);
  double kb = 9.3e9, clearance = 5e-6, loss = 0.05, bearing_load = 500.0;
  // The 6205 (docs/model.md §1) and the defect (docs/model.md §4).
  int z = 9;
  double d = 0.3126 * 0.0254, dp = 1.537 * 0.0254, rpm = 1772.0;
  double length = 0.007 * 0.0254, depth = 0.011 * 0.0254, entry = 0.2, angle = 1.5 * kPi;

  double ws() const { return 2.0 * kPi * rpm / 60.0; }
  double wc() const { return 0.5 * ws() * (1.0 - d / dp); }
  double bpfo_hz() const { return 0.5 * z * rpm / 60.0 * (1.0 - d / dp); }
  double window() const { return 2.0 * std::asin(length / (dp + d)); }
  double drop() const {
    const double r = 0.5 * d, ro = 0.5 * (dp + d), l2 = 0.25 * length * length;
    return std::min(depth, (r - std::sqrt(r * r - l2)) - (ro - std::sqrt(ro * ro - l2)));
  }
  double damping() const { return loss / (2.0 * kPi * bpfo_hz()) * 1.5 * kb; }
};

// State y = [xs, ys, xp, yp, yb, vxs, vys, vxp, vyp, vyb] (the model's order, by coincidence).
using State = std::array<double, 10>;

class IndependentModel {
 public:
  explicit IndependentModel(const Rig& rig) : r_(rig), window_(rig.window()), hr_(rig.drop()) {}

  // Bearing force (fx, fy) on the pedestal from the rings' relative motion at time t.
  void Contact(double t, double dx, double dy, double dvx, double dvy, bool defect, double* fx,
               double* fy) const {
    *fx = *fy = 0.0;
    for (int j = 0; j < r_.z; ++j) {
      const double th = 2.0 * kPi * j / r_.z + r_.wc() * t;
      const double c = std::cos(th), s = std::sin(th);
      double lambda = 0.0;
      if (defect) {
        const double u = std::fmod(std::fmod(th - r_.angle, 2.0 * kPi) + 2.0 * kPi, 2.0 * kPi);
        if (u <= window_) {
          const double xi = u / window_, e = r_.entry;
          lambda = xi < e ? std::sin(0.5 * kPi * xi / e)
                          : (xi <= 1.0 - e ? 1.0 : std::cos(0.5 * kPi * (xi - 1.0 + e) / e));
        }
      }
      const double delta = dx * c + dy * s - r_.clearance - hr_ * lambda;
      if (delta <= 0.0) continue;
      const double q = std::max(0.0, std::sqrt(delta) * (r_.kb * delta +
                                                         r_.damping() * (dvx * c + dvy * s)));
      *fx += q * c;
      *fy += q * s;
    }
  }

  // Static equilibrium at t = 0 carrying bearing_load: Newton on (Δx, Δy) with a central
  // difference Jacobian; sets the state and the shaft force W.
  void Equilibrium(State* x) {
    double dx = 0.0, dy = -(r_.clearance + 8e-6);
    const double compliance_x = 1.0 / r_.ks + 1.0 / r_.kp;
    auto residual = [&](double a, double b, double* r1, double* r2) {
      double fx, fy;
      Contact(0.0, a, b, 0.0, 0.0, false, &fx, &fy);
      *r1 = fy + r_.bearing_load;
      *r2 = a + fx * compliance_x;
    };
    for (int it = 0; it < 50; ++it) {
      double r1, r2;
      residual(dx, dy, &r1, &r2);
      const double e = 1e-10;
      double a1, a2, b1, b2, c1, c2, d1, d2;
      residual(dx + e, dy, &a1, &a2);
      residual(dx - e, dy, &b1, &b2);
      residual(dx, dy + e, &c1, &c2);
      residual(dx, dy - e, &d1, &d2);
      const double j11 = (a1 - b1) / (2 * e), j21 = (a2 - b2) / (2 * e);
      const double j12 = (c1 - d1) / (2 * e), j22 = (c2 - d2) / (2 * e);
      const double det = j11 * j22 - j12 * j21;
      dx -= (j22 * r1 - j12 * r2) / det;
      dy -= (-j21 * r1 + j11 * r2) / det;
    }
    double fx, fy;
    Contact(0.0, dx, dy, 0.0, 0.0, false, &fx, &fy);
    EXPECT_NEAR(-fy, r_.bearing_load, 1e-6);
    x->fill(0.0);
    (*x)[0] = -fx / r_.ks;
    (*x)[2] = fx / r_.kp;
    (*x)[3] = fy / r_.kp;
    (*x)[4] = (*x)[3];
    (*x)[1] = (*x)[3] + dy;
    w_ = -r_.ks * (*x)[1] - fy;
  }

  // dy/dt; *accel = ÿ_b.
  State Rhs(double t, const State& y, double* accel) const {
    double fx, fy;
    Contact(t, y[0] - y[2], y[1] - y[3], y[5] - y[7], y[6] - y[8], true, &fx, &fy);
    const double res = r_.kr * (y[3] - y[4]) + r_.cr * (y[8] - y[9]);
    State d;
    for (int i = 0; i < 5; ++i) d[i] = y[i + 5];
    d[5] = (-r_.cs * y[5] - r_.ks * y[0] - fx) / r_.ms;
    d[6] = (-r_.cs * y[6] - r_.ks * y[1] - fy - w_) / r_.ms;
    d[7] = (-r_.cp * y[7] - r_.kp * y[2] + fx) / r_.mp;
    d[8] = (-r_.cp * y[8] - r_.kp * y[3] - res + fy) / r_.mp;
    d[9] = res / r_.mr;
    if (accel != nullptr) *accel = d[9];
    return d;
  }

  double shaft_force() const { return w_; }

 private:
  Rig r_;
  double window_, hr_;
  double w_ = 0.0;
};

TEST(DefaultCaseLevel, RmsMatchesAnIndependentImplementation) {
  const Rig rig;
  // The project's configuration of the same case.
  ModelSetup s;
  s.geometry = Skf6205();
  s.shaft_rpm = rig.rpm;
  s.film_model = FilmModel::kOff;
  s.gravity = false;
  s.defect.location = DefectLocation::kOuterRace;
  s.defect.length_m = rig.length;
  ModelParameters<double> p;
  p.resonator_stiffness_n_per_m = rig.kr;
  p.resonator_damping_n_s_per_m = rig.cr;
  p.contact_stiffness_n_per_m1_5 = rig.kb;
  p.friction_coefficient = 0.0;
  p.defect_depth_m = rig.drop();
  // docs/model.md §4: H_r = 0.827 µm with the race sagitta.
  EXPECT_NEAR(p.defect_depth_m, 0.827e-6, 0.002e-6);
  SimulationOptions o;
  o.output_fs_hz = 120000.0;
  o.duration_s = 0.5;
  o.transient_s = 0.1;
  SimulationResult<double> sim;
  std::string error;
  ASSERT_TRUE(Simulate(s, p, o, &sim, &error)) << error;

  // The independent side: same start (its own equilibrium), RK4 at 4 steps per output sample,
  // ÿ_b taken at the output instants t = t_first + n/f_out.
  IndependentModel model(rig);
  State x;
  model.Equilibrium(&x);
  EXPECT_NEAR(model.shaft_force() / sim.prepared.shaft_force_n, 1.0, 1e-6);
  const int per_sample = 4;
  const double h = 1.0 / (o.output_fs_hz * per_sample);
  const long first = std::lround(o.transient_s * o.output_fs_hz);
  const long samples = std::lround(o.duration_s * o.output_fs_hz);
  std::vector<double> mine;
  mine.reserve(samples);
  for (long k = 0; k < (first + samples) * per_sample; ++k) {
    const double t = k * h;
    double a;
    const State k1 = model.Rhs(t, x, &a);
    if (k >= first * per_sample && k % per_sample == 0) mine.push_back(a);
    State y2, y3, y4;
    for (int i = 0; i < 10; ++i) y2[i] = x[i] + 0.5 * h * k1[i];
    const State k2 = model.Rhs(t + 0.5 * h, y2, nullptr);
    for (int i = 0; i < 10; ++i) y3[i] = x[i] + 0.5 * h * k2[i];
    const State k3 = model.Rhs(t + 0.5 * h, y3, nullptr);
    for (int i = 0; i < 10; ++i) y4[i] = x[i] + h * k3[i];
    const State k4 = model.Rhs(t + h, y4, nullptr);
    for (int i = 0; i < 10; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  ASSERT_EQ(mine.size(), sim.acceleration.size());
  auto rms = [](const std::vector<double>& v) {
    double s2 = 0.0;
    for (double a : v) s2 += a * a;
    return std::sqrt(s2 / v.size());
  };
  double diff = 0.0;
  for (size_t n = 0; n < mine.size(); ++n) {
    diff += (mine[n] - sim.acceleration[n]) * (mine[n] - sim.acceleration[n]);
  }
  diff = std::sqrt(diff / mine.size());
  const double rms_sim = rms(sim.acceleration), rms_mine = rms(mine);
  std::printf("RMS: Simulate %.6g m/s^2, independent %.6g m/s^2, difference %.3g m/s^2\n", rms_sim,
              rms_mine, diff);
  // Measured: 1.20766 against 1.20756 m/s², the samples differing by 0.05 % of the RMS (the two
  // integrate with different steps; the anti-alias filter passes up to 48 kHz). A doubled c_r
  // lowers the level by ≈ 30 %, a dropped contact damping or a K off by 10 % by several per cent.
  // Tried on a scratch copy: c_r doubled in dynamics.cc gives 0.902 m/s² from Simulate against
  // 1.208 m/s² here.
  EXPECT_NEAR(rms_sim, 1.2077, 0.0005 * 1.2077);
  EXPECT_NEAR(rms_sim / rms_mine, 1.0, 0.002);
  EXPECT_LT(diff, 0.005 * rms_mine);
}

}  // namespace
}  // namespace bearingcal
