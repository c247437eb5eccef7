#include "model/dynamics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "model/scalar.h"
#include "model/contact.h"

namespace bearingcal {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
// How far (rad of cage phase) Evaluate rotates a frame's anchor before it takes cos and sin anew.
constexpr double kAnchorReach = 0.02;

double Wrap2Pi(double x) { return x - kTwoPi * std::floor(x / kTwoPi); }

// Uniform in [-1, 1] from the raw 64-bit output, identical on every standard library.
double UniformSymmetric(std::mt19937_64* rng) {
  const double u = static_cast<double>((*rng)() >> 11) * (1.0 / 9007199254740992.0);
  return 2.0 * u - 1.0;
}

// Standard normal (Box–Muller on UniformSymmetric's bits), identical on every standard library.
double StandardNormal(std::mt19937_64* rng) {
  const double u1 = (static_cast<double>((*rng)() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  const double u2 = static_cast<double>((*rng)() >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

template <typename T>
bool CheckPositive(const T& v, const char* name, const char* unit, std::ostringstream* msg) {
  const double x = ScalarValue(v);
  if (x > 0.0 && std::isfinite(x)) return true;
  *msg << name << " must be positive (got " << x << " " << unit << ")";
  return false;
}

template <typename T>
bool CheckNonNegative(const T& v, const char* name, const char* unit, std::ostringstream* msg) {
  const double x = ScalarValue(v);
  if (x >= 0.0 && std::isfinite(x)) return true;
  *msg << name << " must not be negative (got " << x << " " << unit << ")";
  return false;
}
}  // namespace

template <typename T>
bool ModelParameters<T>::IsValid(std::string* error) const {
  std::ostringstream msg;
  const bool ok =
      CheckPositive(shaft_mass_kg, "shaft mass", "kg", &msg) &&
      CheckPositive(shaft_stiffness_n_per_m, "shaft stiffness", "N/m", &msg) &&
      CheckNonNegative(shaft_damping_n_s_per_m, "shaft damping", "N s/m", &msg) &&
      CheckPositive(pedestal_mass_kg, "pedestal mass", "kg", &msg) &&
      CheckPositive(pedestal_stiffness_n_per_m, "pedestal stiffness", "N/m", &msg) &&
      CheckNonNegative(pedestal_damping_n_s_per_m, "pedestal damping", "N s/m", &msg) &&
      CheckPositive(resonator_mass_kg, "resonator mass", "kg", &msg) &&
      CheckPositive(resonator_stiffness_n_per_m, "resonator stiffness", "N/m", &msg) &&
      CheckNonNegative(resonator_damping_n_s_per_m, "resonator damping", "N s/m", &msg) &&
      CheckPositive(contact_stiffness_n_per_m1_5, "contact stiffness K_b", "N/m^1.5", &msg) &&
      CheckNonNegative(radial_clearance_m, "radial clearance", "m", &msg) &&
      CheckNonNegative(contact_loss_factor, "contact loss factor", "", &msg) &&
      CheckNonNegative(friction_coefficient, "friction coefficient", "", &msg) &&
      CheckNonNegative(defect_depth_m, "defect depth", "m", &msg) &&
      CheckNonNegative(radial_load_n, "radial load", "N", &msg);
  if (ok && ScalarValue(friction_coefficient) > 0.5) {
    msg << "friction coefficient " << ScalarValue(friction_coefficient)
        << " is not a lubricated contact (EHL traction is 0.001–0.1)";
  } else if (ok) {
    for (int k = 0; k < kMaxPathModes; ++k) {
      const PathMode<T>& m = path_modes[k];
      const double zeta = ScalarValue(m.damping_ratio);
      const std::string name = "path mode " + std::to_string(k + 1);
      if (!CheckPositive(m.frequency_hz, (name + " frequency").c_str(), "Hz", &msg) ||
          !CheckPositive(m.modal_mass_kg, (name + " modal mass").c_str(), "kg", &msg)) {
        if (error != nullptr) *error = msg.str();
        return false;
      }
      if (!(zeta > 0.0 && zeta < 1.0)) {
        msg << name << " damping ratio " << zeta
            << " must lie in (0, 1) (structural modes: 0.002–0.1)";
        if (error != nullptr) *error = msg.str();
        return false;
      }
      if (m.sign != 1 && m.sign != -1) {
        msg << name << " sign " << m.sign << " must be +1 or -1 (the sign of its modal constant)";
        if (error != nullptr) *error = msg.str();
        return false;
      }
    }
    return true;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

bool ModelSetup::IsValid(std::string* error) const {
  std::string why;
  if (!geometry.IsValid(&why)) {
    if (error) *error = "bearing: " + why;
    return false;
  }
  if (geometry.num_balls > kMaxBalls) {
    if (error) *error = "bearing: at most " + std::to_string(kMaxBalls) + " balls are supported";
    return false;
  }
  if (!(shaft_rpm > 0.0) || !std::isfinite(shaft_rpm) || shaft_rpm > 1e5) {
    std::ostringstream m;
    m << "shaft speed must be positive and below 100000 rpm (got " << shaft_rpm << " rpm)";
    if (error) *error = m.str();
    return false;
  }
  if (!lubricant.IsValid(&why)) {
    if (error) *error = "lubricant: " + why;
    return false;
  }
  if (!defect.IsValid(geometry, &why)) {
    if (error) *error = "defect: " + why;
    return false;
  }
  if (!(cage_slip > -0.05 && cage_slip < 0.2)) {
    if (error) *error = "cage slip must lie in (-0.05, 0.2) (a fraction; rolling bearings: 0.001-0.05)";
    return false;
  }
  if (!(cage_speed_sd >= 0.0 && cage_speed_sd <= 0.1)) {
    if (error) *error = "cage speed standard deviation must lie in [0, 0.1] (a fraction of the speed)";
    return false;
  }
  if (!(cage_speed_correlation_s >= 1e-3 && cage_speed_correlation_s <= 100.0)) {
    if (error) *error = "cage speed correlation time must lie in [0.001, 100] s";
    return false;
  }
  if (!(slip_jitter_rad >= 0.0 && slip_jitter_rad < 0.5)) {
    if (error) *error = "slip jitter must lie in [0, 0.5) rad (typical 0.01–0.02)";
    return false;
  }
  if (!std::isfinite(entrainment_speed_m_s) || !std::isfinite(damping_excitation_rad_s)) {
    if (error) *error = "entrainment speed and damping excitation must be finite";
    return false;
  }
  const bool path = sensor == SensorOutput::kTransferPath;
  if (path && !(path_modes >= 1 && path_modes <= kMaxPathModes)) {
    if (error) {
      *error = "the transfer-path sensor needs 1 to " + std::to_string(kMaxPathModes) +
               " path modes (got " + std::to_string(path_modes) + ")";
    }
    return false;
  }
  if (!path && path_modes != 0) {
    if (error) *error = "path modes are given but the sensor is not the transfer path";
    return false;
  }
  return true;
}

FaultFrequencies SlippedFaultFrequencies(const ModelSetup& setup) {
  FaultFrequencies f = ComputeFaultFrequencies(setup.geometry, setup.shaft_rpm);
  if (setup.cage_slip == 0.0) return f;
  const double z = setup.geometry.num_balls;
  const double shaft_hz = setup.shaft_rpm / 60.0;
  f.ftf_hz *= 1.0 - setup.cage_slip;
  f.bpfo_hz = z * f.ftf_hz;
  f.bpfi_hz = z * (shaft_hz - f.ftf_hz);
  return f;
}

double MeanSlipFromFault(const ModelSetup& setup, const std::string& family, double observed_hz) {
  const FaultFrequencies f = ComputeFaultFrequencies(setup.geometry, setup.shaft_rpm);
  const double z = setup.geometry.num_balls;
  if (family == "bpfo") return 1.0 - observed_hz / (z * f.ftf_hz);
  if (family == "bpfi") return 1.0 - (setup.shaft_rpm / 60.0 - observed_hz / z) / f.ftf_hz;
  return 0.0;
}

double DampingExcitation(const ModelSetup& setup) {
  if (setup.damping_excitation_rad_s > 0.0) return setup.damping_excitation_rad_s;
  return kTwoPi * ComputeFaultFrequencies(setup.geometry, setup.shaft_rpm).bpfo_hz;
}

// ---------------------------------------------------------------------------------------------
// Kinematics

BallKinematics::BallKinematics(const ModelSetup& setup, double horizon_s) : setup_(setup) {
  const BearingGeometry& g = setup.geometry;
  defect_ = ComputeDefectGeometry(setup.defect, g);
  cage_rad_s_ = CageAngularSpeed(g, setup.shaft_rpm) * (1.0 - setup.cage_slip);
  shaft_rad_s_ = ShaftAngularSpeed(setup.shaft_rpm);
  spin_rad_s_ = BallSpinAngularSpeed(g, setup.shaft_rpm);
  const int z = g.num_balls;
  revolutions_ = 1;
  if (setup.slip_jitter_rad > 0.0) {
    revolutions_ = static_cast<int>(std::ceil(cage_rad_s_ * std::max(horizon_s, 0.0) / kTwoPi)) + 3;
  }
  if (setup.cage_speed_sd > 0.0) {
    // The slip process on a grid fine against its correlation time and the defect transit: the
    // exact OU update ε_{k+1} = a ε_k + σ √(1 − a²) N(0, 1), a = e^{−Δ/τ}, from the stationary
    // law; the phase integrates ω_c (1 + ε) by the trapezoid rule (exact for a linear ε between
    // knots, which the table then interpolates).
    const double tau = setup.cage_speed_correlation_s;
    phase_step_s_ = std::min(2.5e-4, 0.05 * tau);
    const long knots = static_cast<long>(std::ceil(std::max(horizon_s, 0.0) / phase_step_s_)) + 3;
    std::mt19937_64 slip_rng(setup.seed ^ 0x5bd1e9955bd1e995ULL);
    const double a = std::exp(-phase_step_s_ / tau);
    const double kick = setup.cage_speed_sd * std::sqrt(1.0 - a * a);
    double eps = setup.cage_speed_sd * StandardNormal(&slip_rng);
    phase_table_.resize(knots);
    phase_table_[0] = 0.0;
    for (long k = 1; k < knots; ++k) {
      const double next = a * eps + kick * StandardNormal(&slip_rng);
      // ε > −1 always in practice (σ ≤ 0.1); the floor keeps the phase increasing regardless.
      const double mean_rate = 1.0 + 0.5 * (eps + next);
      phase_table_[k] = phase_table_[k - 1] + cage_rad_s_ * std::max(mean_rate, 0.05) * phase_step_s_;
      eps = next;
    }
    if (setup.slip_jitter_rad > 0.0) {
      revolutions_ = static_cast<int>(std::ceil(phase_table_.back() / kTwoPi)) + 3;
    }
  }
  offset_cos_.resize(static_cast<size_t>(z) * revolutions_);
  offset_sin_.resize(offset_cos_.size());
  offset_rad_.resize(offset_cos_.size());
  std::mt19937_64 rng(setup.seed);
  for (int n = 0; n < revolutions_; ++n) {
    for (int j = 0; j < z; ++j) {
      double a = kTwoPi * j / z;
      if (setup.slip_jitter_rad > 0.0) a += setup.slip_jitter_rad * UniformSymmetric(&rng);
      const size_t idx = static_cast<size_t>(n) * z + j;
      offset_rad_[idx] = a;
      offset_cos_[idx] = std::cos(a);
      offset_sin_[idx] = std::sin(a);
    }
  }
  for (int j = 0; j < z; ++j) ball_fraction_[j] = static_cast<double>(j) / z;
  inverse_spacing_ = z / kTwoPi;
}

void BallKinematics::Evaluate(double t, KinematicFrame* f) const {
  // EvaluateReference's arithmetic on every value it writes but the cage angle's cos and sin
  // (rotated from the frame's anchor, within a few 1e-16 of it; the tests compare), without its
  // per-ball work: the jitter revolution changes at one ball index for all balls, so
  // the balls are two contiguous runs of the offset table; the three balls next to a race defect
  // are found without integer division or a libm call.
  const int z = setup_.geometry.num_balls;
  f->time_s = t;
  f->num_balls = z;
  const double phase = CagePhase(t);
  const double base = setup_.initial_cage_angle_rad + phase;
  // cos and sin of the cage angle: the frame's anchor (an earlier evaluation into it) rotated by
  // the phase advanced since, d, by the Taylor series of cos d and sin d (truncation below
  // 1e-20 for |d| <= kAnchorReach), or exactly, which re-anchors the frame.
  double c0, s0;
  const double d = phase - f->anchor_phase_rad;  // NaN without an anchor
  if (std::fabs(d) <= kAnchorReach) {
    const double d2 = d * d;
    constexpr double k3 = 1.0 / 6.0, k5 = 1.0 / 20.0, k7 = 1.0 / 42.0;
    constexpr double k2 = 0.5, k4 = 1.0 / 12.0, k6 = 1.0 / 30.0, k8 = 1.0 / 56.0;
    const double sd = d * (1.0 - d2 * k3 * (1.0 - d2 * k5 * (1.0 - d2 * k7)));
    const double cd = 1.0 - d2 * k2 * (1.0 - d2 * k4 * (1.0 - d2 * k6 * (1.0 - d2 * k8)));
    c0 = f->anchor_cos * cd - f->anchor_sin * sd;
    s0 = f->anchor_sin * cd + f->anchor_cos * sd;
  } else {
    c0 = std::cos(base);
    s0 = std::sin(base);
    f->anchor_phase_rad = phase;
    f->anchor_cos = c0;
    f->anchor_sin = s0;
  }
  int j_switch = z;  // balls [0, j_switch) use row_lo, [j_switch, z) row_hi
  size_t row_lo = 0, row_hi = 0;
  if (revolutions_ > 1) {
    const double x = (base - setup_.initial_cage_angle_rad - 0.5 * kPi) / kTwoPi;
    const double x_floor = std::floor(x);
    const double x_frac = x - x_floor;
    const int n0 = static_cast<int>(x_floor) + 1;
    j_switch = 0;
    while (j_switch < z && !(x_frac + ball_fraction_[j_switch] >= 1.0)) ++j_switch;
    row_lo = static_cast<size_t>(std::clamp(n0, 0, revolutions_ - 1)) * z;
    row_hi = static_cast<size_t>(std::clamp(n0 + 1, 0, revolutions_ - 1)) * z;
  }
  const auto rotate = [&](size_t row, int j0, int j1) {
    const double* oc = offset_cos_.data() + row;
    const double* os = offset_sin_.data() + row;
    for (int j = j0; j < j1; ++j) {
      f->cos_theta[j] = c0 * oc[j] - s0 * os[j];
      f->sin_theta[j] = s0 * oc[j] + c0 * os[j];
    }
  };
  rotate(row_lo, 0, j_switch);
  rotate(row_hi, j_switch, z);
  if (setup_.load_zone_mask) {
    for (int j = 0; j < z; ++j) f->may_load[j] = f->sin_theta[j] <= 0.0;
  } else {
    std::fill_n(f->may_load.begin(), z, true);
  }
  std::fill_n(f->defect_drop.begin(), z, 0.0);
  const DefectLocation loc = setup_.defect.location;
  if (loc == DefectLocation::kNone) return;
  const DefectProfile profile = setup_.defect.profile;
  const double entry = setup_.defect.entry_fraction;
  const double window = defect_.window_rad;
  if (loc == DefectLocation::kBall) {
    const double spin = setup_.defect.angle_rad + spin_rad_s_ * t;
    const double uo = Wrap2Pi(spin);
    const double ui = Wrap2Pi(spin - kPi);
    if (uo <= window) {
      f->defect_drop[0] = DefectProfileValue(profile, entry, uo / window, &defect_);
    } else if (ui <= window) {
      f->defect_drop[0] =
          defect_.inner_to_outer_depth_ratio *
          DefectProfileValue(profile, entry, ui / window, &defect_);
    }
    return;
  }
  const double defect_now =
      setup_.defect.angle_rad + (loc == DefectLocation::kInnerRace ? shaft_rad_s_ * t : 0.0);
  const double rel = Wrap2Pi(defect_now - base);  // in [0, 2π]
  // The nominal ball nearest the defect: any of two at a tie will do, as a ball within the
  // window (far narrower than the spacing) is next to both.
  int nearest = static_cast<int>(rel * inverse_spacing_ + 0.5);
  if (nearest >= z) nearest -= z;
  for (int k = -1; k <= 1; ++k) {
    int j = nearest + k;
    if (j < 0) j += z;
    if (j >= z) j -= z;
    const size_t idx = (j < j_switch ? row_lo : row_hi) + j;
    double u = offset_rad_[idx] - rel;
    if (u < 0.0) u += kTwoPi;
    if (u >= kTwoPi) u -= kTwoPi;
    if (u > window) continue;
    const double xi = loc == DefectLocation::kOuterRace ? u / window : (window - u) / window;
    f->defect_drop[j] = DefectProfileValue(profile, entry, xi, &defect_);
  }
}

// The direct formula, per ball (the kernel before the issue-13 work): the reference Evaluate is
// tested and benchmarked against.
void BallKinematics::EvaluateReference(double t, KinematicFrame* f) const {
  const int z = setup_.geometry.num_balls;
  f->time_s = t;
  f->num_balls = z;
  const double base = setup_.initial_cage_angle_rad + CagePhase(t);
  const double c0 = std::cos(base);
  const double s0 = std::sin(base);
  const DefectLocation loc = setup_.defect.location;
  const DefectProfile profile = setup_.defect.profile;
  const double entry = setup_.defect.entry_fraction;
  const double window = defect_.window_rad;
  // The jitter offset of ball j changes as it passes the top of the bearing (θ = π/2), far from the
  // load zone: its revolution is floor(x + j/Z) + 1 with x = (ω_c t − π/2)/2π; one floor for all.
  const double x = (base - setup_.initial_cage_angle_rad - 0.5 * kPi) / kTwoPi;
  const double x_floor = std::floor(x);
  const double x_frac = x - x_floor;
  const int n0 = static_cast<int>(x_floor) + 1;
  auto row = [&](int j) {
    if (revolutions_ == 1) return static_cast<size_t>(j);
    const int n = std::clamp(n0 + (x_frac + static_cast<double>(j) / z >= 1.0 ? 1 : 0), 0,
                             revolutions_ - 1);
    return static_cast<size_t>(n) * z + j;
  };
  for (int j = 0; j < z; ++j) {
    const size_t idx = row(j);
    const double oc = offset_cos_[idx];
    const double os = offset_sin_[idx];
    f->cos_theta[j] = c0 * oc - s0 * os;
    f->sin_theta[j] = s0 * oc + c0 * os;
    f->may_load[j] = !setup_.load_zone_mask || f->sin_theta[j] <= 0.0;
    f->defect_drop[j] = 0.0;
  }
  if (loc == DefectLocation::kNone) return;
  if (loc == DefectLocation::kBall) {
    const double spin = setup_.defect.angle_rad + spin_rad_s_ * t;
    const double uo = Wrap2Pi(spin);
    const double ui = Wrap2Pi(spin - kPi);
    if (uo <= window) {
      f->defect_drop[0] = DefectProfileValue(profile, entry, uo / window, &defect_);
    } else if (ui <= window) {
      f->defect_drop[0] =
          defect_.inner_to_outer_depth_ratio *
          DefectProfileValue(profile, entry, ui / window, &defect_);
    }
    return;
  }
  // Race defects: only the ball whose nominal position is next to the defect, and its neighbours
  // (the slip jitter moves a ball by far less than the ball spacing), can be in the window.
  const double spacing = kTwoPi / z;
  const double defect_now =
      setup_.defect.angle_rad + (loc == DefectLocation::kInnerRace ? shaft_rad_s_ * t : 0.0);
  const double rel = Wrap2Pi(defect_now - base);  // nominal offset of the ball at the defect
  const int nearest = static_cast<int>(std::lround(rel / spacing)) % z;
  for (int k = -1; k <= 1; ++k) {
    const int j = (nearest + k + z) % z;
    const size_t idx = row(j);
    // base + offset − defect = offset − rel, within (−2π, 2π) since both lie in [0, 2π) (plus
    // jitter).
    double u = offset_rad_[idx] - rel;
    if (u < 0.0) u += kTwoPi;
    if (u >= kTwoPi) u -= kTwoPi;
    if (u > window) continue;
    // Outer race: the ball moves forward over the defect; inner race: the defect overtakes it.
    const double xi = loc == DefectLocation::kOuterRace ? u / window : (window - u) / window;
    f->defect_drop[j] = DefectProfileValue(profile, entry, xi, &defect_);
  }
}

double BallKinematics::CagePhase(double t) const {
  if (phase_table_.empty()) return cage_rad_s_ * t;
  const double u = std::max(t, 0.0) / phase_step_s_;
  const long k = std::min(static_cast<long>(u), static_cast<long>(phase_table_.size()) - 2);
  const double f = u - k;
  return phase_table_[k] + f * (phase_table_[k + 1] - phase_table_[k]);
}

double BallKinematics::TimeAtPhase(double value, double rate) const {
  const long n = static_cast<long>(phase_table_.size());
  const auto g = [&](long k) { return phase_table_[k] - rate * k * phase_step_s_; };
  if (value <= g(0)) return 0.0;
  if (value >= g(n - 1)) return (n - 1) * phase_step_s_;
  long lo = 0, hi = n - 1;  // g(lo) < value <= g(hi)
  while (hi - lo > 1) {
    const long mid = (lo + hi) / 2;
    (g(mid) < value ? lo : hi) = mid;
  }
  return (lo + (value - g(lo)) / (g(hi) - g(lo))) * phase_step_s_;
}

void BallKinematics::PhaseCrossings(double rate, double phase0, const std::vector<double>& edges,
                                    double t0, double t1, std::vector<double>* out) const {
  const long n = static_cast<long>(phase_table_.size());
  const long k0 = std::max(0L, static_cast<long>(std::floor(t0 / phase_step_s_)));
  const long k1 = std::min(n - 1, static_cast<long>(std::ceil(t1 / phase_step_s_)));
  for (long k = k0; k < k1; ++k) {
    const double ta = k * phase_step_s_, tb = (k + 1) * phase_step_s_;
    const double ga = phase_table_[k] - rate * ta + phase0;
    const double gb = phase_table_[k + 1] - rate * tb + phase0;
    for (double edge : edges) {
      const double a = (ga - edge) / kTwoPi, b = (gb - edge) / kTwoPi;
      const long m0 = static_cast<long>(std::ceil(std::min(a, b)));
      const long m1 = static_cast<long>(std::floor(std::max(a, b)));
      for (long m = m0; m <= m1; ++m) {
        const double target = edge + kTwoPi * m;
        const double t = gb != ga ? ta + (target - ga) / (gb - ga) * (tb - ta) : ta;
        if (t >= t0 && t <= t1) out->push_back(t);
      }
    }
  }
}

std::vector<double> BallKinematics::DefectBreakpoints(double t0, double t1) const {
  std::vector<double> out;
  const DefectLocation loc = setup_.defect.location;
  if (loc == DefectLocation::kNone || !(t1 > t0)) return out;
  const double window = defect_.window_rad;
  const double e = setup_.defect.entry_fraction;
  std::vector<double> edges = {0.0, window};
  if (setup_.defect.profile == DefectProfile::kSineEntryFlatExit) {
    edges.push_back(e * window);
    edges.push_back((1.0 - e) * window);
  } else if (setup_.defect.profile == DefectProfile::kHalfSine ||
             setup_.defect.profile == DefectProfile::kEdmPit) {
    edges.push_back(0.5 * window);
  }
  auto add_crossings = [&](double rate, double phase0) {
    // phase(t) = rate t + phase0 crosses edge + 2πm.
    for (double edge : edges) {
      const double a = (rate * t0 + phase0 - edge) / kTwoPi;
      const double b = (rate * t1 + phase0 - edge) / kTwoPi;
      const long m0 = static_cast<long>(std::ceil(std::min(a, b)));
      const long m1 = static_cast<long>(std::floor(std::max(a, b)));
      for (long m = m0; m <= m1; ++m) {
        const double t = (edge + kTwoPi * m - phase0) / rate;
        if (t >= t0 && t <= t1) out.push_back(t);
      }
    }
  };
  const int z = setup_.geometry.num_balls;
  if (loc == DefectLocation::kBall) {
    add_crossings(spin_rad_s_, setup_.defect.angle_rad);
    add_crossings(spin_rad_s_, setup_.defect.angle_rad - kPi);
  } else {
    const double rate =
        loc == DefectLocation::kOuterRace ? cage_rad_s_ : cage_rad_s_ - shaft_rad_s_;
    for (int j = 0; j < z; ++j) {
      // The jitter offset is piecewise constant; take each revolution's offset over its span.
      for (int n = 0; n < revolutions_; ++n) {
        const size_t idx = static_cast<size_t>(n) * z + j;
        const double phase0 =
            setup_.initial_cage_angle_rad + offset_rad_[idx] - setup_.defect.angle_rad;
        const bool slip = !phase_table_.empty();
        double lo = t0, hi = t1;
        if (revolutions_ > 1) {
          // Revolution n covers cage angles φ_c(t) with floor((φ_c + 2πj/Z − π/2)/2π) + 1 == n.
          const double a_lo = kTwoPi * (n - 1) + 0.5 * kPi - kTwoPi * j / z;
          lo = std::max(t0, slip ? TimeAtPhase(a_lo, 0.0) : a_lo / cage_rad_s_);
          hi = std::min(t1, slip ? TimeAtPhase(a_lo + kTwoPi, 0.0) : (a_lo + kTwoPi) / cage_rad_s_);
          if (n == 0) lo = t0;
          if (n == revolutions_ - 1) hi = t1;
          if (!(hi > lo)) continue;
        }
        const size_t before = out.size();
        if (slip) {
          // phase(t) = φ_c(t) − (ω_s t for an inner race) + phase0.
          PhaseCrossings(loc == DefectLocation::kOuterRace ? 0.0 : shaft_rad_s_, phase0, edges,
                         lo, hi, &out);
        } else {
          add_crossings(rate, phase0);
        }
        // Keep only crossings inside this revolution's span.
        out.erase(std::remove_if(out.begin() + before, out.end(),
                                 [&](double t) { return t < lo || t > hi; }),
                  out.end());
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// ---------------------------------------------------------------------------------------------
// Dynamics

template <typename T>
BearingDynamics<T>::BearingDynamics(const ModelSetup& setup, const ModelParameters<T>& params,
                                    const Derived& derived)
    : setup_(setup),
      params_(params),
      derived_(derived),
      gravity_(setup.gravity ? kStandardGravity : 0.0),
      inverse_shaft_mass_(1.0 / params.shaft_mass_kg),
      inverse_pedestal_mass_(1.0 / params.pedestal_mass_kg),
      inverse_resonator_mass_(1.0 / params.resonator_mass_kg) {
  // How much overlap the film can add: the precheck in Derivatives skips balls beyond it.
  if (setup.film_model == FilmModel::kReferenceLoad) {
    film_reach_m_ = ScalarValue(derived.film_thickness_m);
  } else if (setup.film_model == FilmModel::kExact) {
    film_reach_m_ = ScalarValue(derived.film_thickness_m) * std::pow(0.01, -derived.film_exponent);
  }
}

template <typename T>
T BearingDynamics<T>::BallLoad(const T& delta_geom, const T& rate) const {
  const T& k = derived_.contact_constant;
  T delta(0.0);  // total elastic compression, film included
  switch (setup_.film_model) {
    case FilmModel::kOff:
      delta = delta_geom;
      break;
    case FilmModel::kReferenceLoad:
      delta = delta_geom + derived_.film_thickness_m;
      break;
    case FilmModel::kExact: {
      // Q = K (δ_geom + h(Q))^{3/2}, h(Q) = h_ref (max(Q, Q_floor)/Q_ref)^{-e}; the contraction
      // factor is ≈ 1.5 e h/δ, small wherever the load matters, so a few sweeps converge.
      const T& q_ref = derived_.reference_ball_load_n;
      const T q_floor = 0.01 * q_ref;
      if (!(ScalarValue(delta_geom) + film_reach_m_ > 0.0)) return T(0.0);
      T h = derived_.film_thickness_m;
      for (int it = 0; it < 4; ++it) {
        delta = delta_geom + h;
        if (!(ScalarValue(delta) > 0.0)) return T(0.0);
        const T q = k * delta * sqrt(delta);
        const T q_eff = ScalarValue(q) > ScalarValue(q_floor) ? q : q_floor;
        h = derived_.film_thickness_m * pow(q_eff / q_ref, -derived_.film_exponent);
      }
      delta = delta_geom + h;
      break;
    }
  }
  if (!(ScalarValue(delta) > 0.0)) return T(0.0);
  // Q = K δ^{3/2} + D δ^{1/2} δ̇: Hertz plus loss-factor damping on the local tangent stiffness.
  const T root = sqrt(delta);
  const T q = root * (k * delta + derived_.damping_coefficient * rate);
  return ScalarValue(q) > 0.0 ? q : T(0.0);
}

template <typename T>
void BearingDynamics<T>::Derivatives(const KinematicFrame& f, const StateVector<T>& x,
                                     StateVector<T>* dxdt, ContactForces<T>* forces) const {
  DerivativesImpl<true>(f, x, dxdt, forces);
}

template <typename T>
void BearingDynamics<T>::DerivativesReference(const KinematicFrame& f, const StateVector<T>& x,
                                              StateVector<T>* dxdt,
                                              ContactForces<T>* forces) const {
  DerivativesImpl<false>(f, x, dxdt, forces);
}

// kReciprocal: the accelerations as products with the masses' reciprocals, taken once
// (BearingDynamics' constructor; Derivatives), or as quotients by the masses (the kernel before
// issue 13; DerivativesReference): the two may differ in the last bit.
template <typename T>
template <bool kReciprocal>
void BearingDynamics<T>::DerivativesImpl(const KinematicFrame& f, const StateVector<T>& x,
                                         StateVector<T>* dxdt, ContactForces<T>* forces) const {
  const ModelParameters<T>& p = params_;
  const T dx = x[kXs] - x[kXp];
  const T dy = x[kYs] - x[kYp];
  const T dvx = x[kVxs] - x[kVxp];
  const T dvy = x[kVys] - x[kVyp];
  const T base = -p.radial_clearance_m;
  const T& depth = p.defect_depth_m;
  const T& mu = p.friction_coefficient;
  const double dx_v = ScalarValue(dx), dy_v = ScalarValue(dy);
  // Pass 1, on values only (vectorisable): the overlap of every ball including the film's reach.
  const double base_v = ScalarValue(base) + film_reach_m_;
  const double depth_v = ScalarValue(depth);
  const int z = f.num_balls;
  std::array<double, kMaxBalls> overlap;
  for (int j = 0; j < z; ++j) {
    overlap[j] =
        dx_v * f.cos_theta[j] + dy_v * f.sin_theta[j] - depth_v * f.defect_drop[j] + base_v;
  }
  // Pass 2: the few balls that touch.
  T fx(0.0), fy(0.0);
  int loaded = 0;
  double max_load = 0.0;
  T max_load_t(0.0);
  const bool simple_film = setup_.film_model != FilmModel::kExact;
  const auto add_ball = [&](int j, const T& q) {
    if (!(ScalarValue(q) > 0.0)) return;
    const double c = f.cos_theta[j];
    const double s = f.sin_theta[j];
    ++loaded;
    const T ft = mu * q;
    fx += q * c - ft * s;
    fy += q * s + ft * c;
    if (forces != nullptr && ScalarValue(q) > max_load) {
      max_load = ScalarValue(q);
      max_load_t = q;
    }
  };
  for (int j = 0; j < z; ++j) {
    if (overlap[j] <= 0.0 || !f.may_load[j]) continue;
    const double c = f.cos_theta[j];
    const double s = f.sin_theta[j];
    if constexpr (std::is_same<T, double>::value) {
      if (simple_film) {
        // overlap already holds δ for the off and reference-load films.
        const double delta = overlap[j];
        add_ball(j, std::sqrt(delta) * (derived_.contact_constant * delta +
                                        derived_.damping_coefficient * (dvx * c + dvy * s)));
      } else {
        add_ball(j, BallLoad(dx * c + dy * s + base - depth * f.defect_drop[j], dvx * c + dvy * s));
      }
    } else {
      T delta = dx * c + dy * s + base;
      if (f.defect_drop[j] != 0.0) delta -= depth * f.defect_drop[j];
      add_ball(j, BallLoad(delta, dvx * c + dvy * s));
    }
  }
  const double g = gravity_;
  const T w = derived_.shaft_force_n;
  const T spring_r = p.resonator_stiffness_n_per_m * (x[kYp] - x[kYb]) +
                     p.resonator_damping_n_s_per_m * (x[kVyp] - x[kVyb]);
  StateVector<T>& d = *dxdt;
  d[kXs] = x[kVxs];
  d[kYs] = x[kVys];
  d[kXp] = x[kVxp];
  d[kYp] = x[kVyp];
  d[kYb] = x[kVyb];
  const auto over = [](const T& force, const T& mass, const T& inverse_mass) -> T {
    if constexpr (kReciprocal) {
      return force * inverse_mass;
    } else {
      return force / mass;
    }
  };
  d[kVxs] = over(-(p.shaft_damping_n_s_per_m * x[kVxs] + p.shaft_stiffness_n_per_m * x[kXs] + fx),
                 p.shaft_mass_kg, inverse_shaft_mass_);
  d[kVys] =
      over(-(p.shaft_damping_n_s_per_m * x[kVys] + p.shaft_stiffness_n_per_m * x[kYs] + fy + w),
           p.shaft_mass_kg, inverse_shaft_mass_) -
      g;
  d[kVxp] = over(
      -(p.pedestal_damping_n_s_per_m * x[kVxp] + p.pedestal_stiffness_n_per_m * x[kXp] - fx),
      p.pedestal_mass_kg, inverse_pedestal_mass_);
  d[kVyp] = over(-(p.pedestal_damping_n_s_per_m * x[kVyp] +
                   p.pedestal_stiffness_n_per_m * x[kYp] + spring_r - fy),
                 p.pedestal_mass_kg, inverse_pedestal_mass_) -
            g;
  d[kVyb] = over(spring_r, p.resonator_mass_kg, inverse_resonator_mass_) - g;
  if (forces != nullptr) {
    forces->fx = fx;
    forces->fy = fy;
    forces->loaded_balls = loaded;
    forces->max_ball_load = max_load_t;
  }
}

template <typename T>
void BearingDynamics<T>::StaticContact(const KinematicFrame& f, const T& dx, const T& dy, T* fx,
                                       T* fy, Eigen::Matrix<T, 2, 2>* jac, int* loaded_out,
                                       T* max_ball_load) const {
  const T& mu = params_.friction_coefficient;
  *fx = T(0.0);
  *fy = T(0.0);
  jac->setZero();
  int loaded = 0;
  if (max_ball_load != nullptr) *max_ball_load = T(0.0);
  const T& k = derived_.contact_constant;
  for (int j = 0; j < f.num_balls; ++j) {
    if (!f.may_load[j]) continue;
    const double c = f.cos_theta[j];
    const double s = f.sin_theta[j];
    const T delta_geom = dx * c + dy * s - params_.radial_clearance_m;
    T q, dq;  // load and dQ/dδ_geom
    if (setup_.film_model == FilmModel::kExact) {
      // Same fixed point as BallLoad, no damping.
      const T& q_ref = derived_.reference_ball_load_n;
      const T q_floor = 0.01 * q_ref;
      T h = derived_.film_thickness_m;
      q = T(0.0);
      dq = T(0.0);
      for (int it = 0; it < 6; ++it) {
        const T delta = delta_geom + h;
        if (!(ScalarValue(delta) > 0.0)) {
          q = T(0.0);
          break;
        }
        q = k * delta * sqrt(delta);
        const T kh = 1.5 * k * sqrt(delta);
        const bool floored = !(ScalarValue(q) > ScalarValue(q_floor));
        const T q_eff = floored ? q_floor : q;
        h = derived_.film_thickness_m * pow(q_eff / q_ref, -derived_.film_exponent);
        // dQ/dδ_g = k_H / (1 + k_H e h / Q) on the unfloored branch.
        dq = floored ? kh : kh / (1.0 + kh * derived_.film_exponent * h / q);
      }
    } else {
      const T delta =
          delta_geom + (setup_.film_model == FilmModel::kOff ? T(0.0) : derived_.film_thickness_m);
      if (!(ScalarValue(delta) > 0.0)) continue;
      q = k * delta * sqrt(delta);
      dq = 1.5 * k * sqrt(delta);
    }
    if (!(ScalarValue(q) > 0.0)) continue;
    ++loaded;
    if (max_ball_load != nullptr && ScalarValue(q) > ScalarValue(*max_ball_load))
      *max_ball_load = q;
    const T ux = c - mu * s;  // f_x per unit load
    const T uy = s + mu * c;  // f_y per unit load
    *fx += q * ux;
    *fy += q * uy;
    (*jac)(0, 0) += dq * ux * c;
    (*jac)(0, 1) += dq * ux * s;
    (*jac)(1, 0) += dq * uy * c;
    (*jac)(1, 1) += dq * uy * s;
  }
  if (loaded_out != nullptr) *loaded_out = loaded;
}

template <typename T>
T BearingDynamics<T>::SensorAcceleration(const StateVector<T>& dxdt) const {
  return setup_.sensor == SensorOutput::kResonatorAcceleration ? dxdt[kVyb] : dxdt[kVyp];
}

// ---------------------------------------------------------------------------------------------
// Static equilibrium and derived constants

namespace {

template <typename T>
struct EquilibriumSolution {
  T dx = T(0.0), dy = T(0.0), fx = T(0.0), fy = T(0.0);
  int iterations = 0;
  int loaded = 0;
};

// Solves for the relative ring displacement Δ at rest. See PrepareModel's comment for the
// equations.
template <typename T>
bool SolveEquilibrium(const ModelSetup& setup, const BearingDynamics<T>& dyn,
                      const KinematicFrame& frame, EquilibriumSolution<T>* sol,
                      std::string* error) {
  const ModelParameters<T>& p = dyn.params();
  const double g = dyn.gravity_m_s2();
  const T compliance = 1.0 / p.shaft_stiffness_n_per_m + 1.0 / p.pedestal_stiffness_n_per_m;
  const bool target_bearing = setup.load_mode == LoadMode::kBearingLoad;
  const T& load = p.radial_load_n;
  const double film =
      setup.film_model == FilmModel::kOff ? 0.0 : ScalarValue(dyn.derived().film_thickness_m);
  T dx(0.0), dy(0.0);
  if (target_bearing && ScalarValue(load) > 0.0) {
    const double qmax = 5.0 * ScalarValue(load) / setup.geometry.num_balls;
    dy = T(-(ScalarValue(p.radial_clearance_m) - film +
             std::cbrt(std::pow(qmax / ScalarValue(dyn.derived().contact_constant), 2.0))));
  }
  auto residual = [&](const T& ddx, const T& ddy, Eigen::Matrix<T, 2, 1>* r,
                      Eigen::Matrix<T, 2, 2>* jac, T* fx, T* fy, int* loaded) {
    Eigen::Matrix<T, 2, 2> jf;
    dyn.StaticContact(frame, ddx, ddy, fx, fy, &jf, loaded);
    (*r)[0] = ddx + *fx * compliance;
    (*jac)(0, 0) = 1.0 + jf(0, 0) * compliance;
    (*jac)(0, 1) = jf(0, 1) * compliance;
    if (target_bearing) {
      (*r)[1] = *fy + load;
      (*jac)(1, 0) = jf(1, 0);
      (*jac)(1, 1) = jf(1, 1);
    } else {
      (*r)[1] = ddy + (load + p.shaft_mass_kg * g) / p.shaft_stiffness_n_per_m + *fy * compliance -
                (p.pedestal_mass_kg + p.resonator_mass_kg) * g / p.pedestal_stiffness_n_per_m;
      (*jac)(1, 0) = jf(1, 0) * compliance;
      (*jac)(1, 1) = 1.0 + jf(1, 1) * compliance;
    }
  };
  // Scales that make the two residual components comparable for the convergence test.
  const double len_scale = std::max(1e-9, ScalarValue(p.radial_clearance_m) + 1e-6);
  const double force_scale = std::max(1.0, ScalarValue(load));
  auto norm = [&](const Eigen::Matrix<T, 2, 1>& r) {
    const double a = ScalarValue(r[0]) / len_scale;
    const double b = ScalarValue(r[1]) / (target_bearing ? force_scale : len_scale);
    return std::sqrt(a * a + b * b);
  };
  Eigen::Matrix<T, 2, 1> r;
  Eigen::Matrix<T, 2, 2> jac;
  T fx, fy;
  int loaded = 0;
  residual(dx, dy, &r, &jac, &fx, &fy, &loaded);
  double current = norm(r);
  int extra = 0;  // iterations after value convergence, so Jet derivatives converge as well
  int it = 0;
  for (; it < 200; ++it) {
    if (current < 1e-13) {
      if (++extra > 2) break;
    }
    if (target_bearing && std::fabs(ScalarValue(jac(1, 1))) < 1e-300) {
      // No ball touches yet: lower the shaft by one clearance and try again.
      dy -= T(ScalarValue(p.radial_clearance_m) + 1e-6);
      residual(dx, dy, &r, &jac, &fx, &fy, &loaded);
      current = norm(r);
      continue;
    }
    const T det = jac(0, 0) * jac(1, 1) - jac(0, 1) * jac(1, 0);
    Eigen::Matrix<T, 2, 1> step;
    step[0] = (jac(1, 1) * r[0] - jac(0, 1) * r[1]) / det;
    step[1] = (jac(0, 0) * r[1] - jac(1, 0) * r[0]) / det;
    double lambda = 1.0;
    for (int ls = 0; ls < 40; ++ls) {
      const T ndx = dx - lambda * step[0];
      const T ndy = dy - lambda * step[1];
      Eigen::Matrix<T, 2, 1> nr;
      Eigen::Matrix<T, 2, 2> njac;
      T nfx, nfy;
      int nloaded = 0;
      residual(ndx, ndy, &nr, &njac, &nfx, &nfy, &nloaded);
      const double n = norm(nr);
      if (n < current || current < 1e-13 || ls == 39) {
        dx = ndx;
        dy = ndy;
        r = nr;
        jac = njac;
        fx = nfx;
        fy = nfy;
        loaded = nloaded;
        current = n;
        break;
      }
      lambda *= 0.5;
    }
  }
  if (!(current < 1e-9) || !std::isfinite(current)) {
    std::ostringstream m;
    m << "static equilibrium not found (residual " << current << " after " << it
      << " Newton iterations); check the load, clearance and stiffness values";
    if (error) *error = m.str();
    return false;
  }
  sol->dx = dx;
  sol->dy = dy;
  sol->fx = fx;
  sol->fy = fy;
  sol->iterations = it;
  sol->loaded = loaded;
  return true;
}

}  // namespace

template <typename T>
bool PrepareModel(const ModelSetup& setup, const ModelParameters<T>& params, double t0,
                  PreparedModel<T>* prepared, std::string* error) {
  std::string why;
  if (!setup.IsValid(&why) || !params.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  // The static problem ignores the defect (the start-up transient is discarded anyway).
  ModelSetup healthy = setup;
  healthy.defect.location = DefectLocation::kNone;
  healthy.slip_jitter_rad = 0.0;
  BallKinematics kin(healthy, 0.0);
  KinematicFrame frame;
  kin.Evaluate(t0, &frame);

  typename BearingDynamics<T>::Derived derived;
  derived.contact_constant = params.contact_stiffness_n_per_m1_5;
  derived.film_thickness_m = T(0.0);
  derived.film_exponent = FilmLoadExponent(setup.film_formula);
  const double omega_exc = DampingExcitation(setup);
  const double u = setup.entrainment_speed_m_s > 0.0
                       ? setup.entrainment_speed_m_s
                       : KinematicEntrainmentSpeed(setup.geometry, setup.shaft_rpm);
  // Pass 0: dry (film off); passes 1, 2: film and damping from the previous pass's largest ball
  // load.
  ModelSetup pass_setup = setup;
  EquilibriumSolution<T> sol;
  for (int pass = 0; pass < 3; ++pass) {
    pass_setup.film_model = pass == 0 ? FilmModel::kOff : setup.film_model;
    BearingDynamics<T> dyn(pass_setup, params, derived);
    if (!SolveEquilibrium(pass_setup, dyn, frame, &sol, error)) return false;
    if (pass == 2) break;
    // Largest ball load of this solution.
    T q_max(0.0), fx_unused, fy_unused;
    Eigen::Matrix<T, 2, 2> jac_unused;
    dyn.StaticContact(frame, sol.dx, sol.dy, &fx_unused, &fy_unused, &jac_unused, nullptr, &q_max);
    const T q_ref = ScalarValue(q_max) > 1.0 ? q_max : T(1.0);
    derived.reference_ball_load_n = q_ref;
    const T& kb = params.contact_stiffness_n_per_m1_5;
    T k_tangent = 1.5 * pow(kb, 2.0 / 3.0) * pow(q_ref, 1.0 / 3.0);
    if (setup.film_model != FilmModel::kOff) {
      const double q_ref_v = ScalarValue(q_ref);
      const BallStiffness bs =
          ComputeBallStiffness(setup.geometry, setup.lubricant, u, q_ref_v, setup.film_formula);
      const double h_v = bs.film_inner_m + bs.film_outer_m;
      // h(Q_ref) = h(value) (Q_ref/value)^{-e}: exact in value, exact first derivative.
      const T h = h_v * pow(q_ref / q_ref_v, -derived.film_exponent);
      derived.film_thickness_m = h;
      if (setup.film_model == FilmModel::kReferenceLoad) {
        // Series Hertz–film tangent stiffness, 1/k = 1/k_H + e h / Q, as an equivalent constant.
        const T k_series = 1.0 / (1.0 / k_tangent + derived.film_exponent * h / q_ref);
        derived.contact_constant = pow(k_series / (1.5 * pow(q_ref, 1.0 / 3.0)), 1.5);
        k_tangent = k_series;
      } else {
        derived.contact_constant = kb;
      }
    }
    // c = (η/ω) k_t with the tangent stiffness k_t = 1.5 K δ^{1/2} of the contact law in use: the
    // damping force D δ^{1/2} δ̇ vanishes at first touch, so the contact force never jumps.
    derived.contact_damping_n_s_per_m = params.contact_loss_factor / omega_exc * k_tangent;
    derived.damping_coefficient =
        params.contact_loss_factor / omega_exc * 1.5 * derived.contact_constant;
  }
  BearingDynamics<T> dyn(setup, params, derived);
  const ModelParameters<T>& p = params;
  const double g = setup.gravity ? kStandardGravity : 0.0;
  StateVector<T> x = StateVector<T>::Zero();
  x[kXs] = -sol.fx / p.shaft_stiffness_n_per_m;
  x[kXp] = sol.fx / p.pedestal_stiffness_n_per_m;
  x[kYp] = (sol.fy - (p.pedestal_mass_kg + p.resonator_mass_kg) * g) / p.pedestal_stiffness_n_per_m;
  x[kYb] = x[kYp] - p.resonator_mass_kg * g / p.resonator_stiffness_n_per_m;
  x[kYs] = x[kYp] + sol.dy;
  const T w = setup.load_mode == LoadMode::kBearingLoad
                  ? -p.shaft_stiffness_n_per_m * x[kYs] - sol.fy - p.shaft_mass_kg * g
                  : p.radial_load_n;
  derived.shaft_force_n = w;
  prepared->derived = derived;
  prepared->initial_state = x;
  prepared->bearing_load_n = -sol.fy;
  prepared->bearing_force_magnitude_n = sqrt(sol.fx * sol.fx + sol.fy * sol.fy + 1e-300);
  prepared->shaft_force_n = w;
  prepared->max_ball_load_n = derived.reference_ball_load_n;
  prepared->loaded_balls = sol.loaded;
  prepared->newton_iterations = sol.iterations;
  return true;
}

template struct ModelParameters<double>;
template struct ModelParameters<Jet>;
template struct ModelParameters<Jet4>;
template struct ModelParameters<Jet6>;
template class BearingDynamics<double>;
template class BearingDynamics<Jet>;
template class BearingDynamics<Jet4>;
template class BearingDynamics<Jet6>;
template bool PrepareModel<double>(const ModelSetup&, const ModelParameters<double>&, double,
                                   PreparedModel<double>*, std::string*);
template bool PrepareModel<Jet>(const ModelSetup&, const ModelParameters<Jet>&, double,
                                 PreparedModel<Jet>*, std::string*);
template bool PrepareModel<Jet4>(const ModelSetup&, const ModelParameters<Jet4>&, double,
                                 PreparedModel<Jet4>*, std::string*);
template bool PrepareModel<Jet6>(const ModelSetup&, const ModelParameters<Jet6>&, double,
                                 PreparedModel<Jet6>*, std::string*);

}  // namespace bearingcal
