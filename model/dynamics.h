// The 5-DOF lubricated ball-bearing model: equations of motion, contact law, static equilibrium.
//
// Degrees of freedom (docs/model.md §5, decision 1; y vertical, positive up):
//   shaft + inner ring (x_s, y_s), pedestal + outer ring (x_p, y_p), unit resonator y_b on the
//   pedestal in y. State X = [x_s, y_s, x_p, y_p, y_b, ẋ_s, ẏ_s, ẋ_p, ẏ_p, ẏ_b].
//
//   m_s ẍ_s + c_s ẋ_s + k_s x_s + f_x                            = 0
//   m_s ÿ_s + c_s ẏ_s + k_s y_s + f_y                            = −W − m_s g
//   m_p ẍ_p + c_p ẋ_p + k_p x_p − f_x                            = 0
//   m_p ÿ_p + c_p ẏ_p + k_p y_p + c_r(ẏ_p − ẏ_b) + k_r(y_p − y_b) − f_y = −m_p g
//   m_r ÿ_b + c_r(ẏ_b − ẏ_p) + k_r(y_b − y_p)                    = −m_r g
//
// Contact of ball j at angle θ_j (f is the force the shaft exerts on the pedestal):
//   δ_j = (x_s − x_p) cos θ_j + (y_s − y_p) sin θ_j − c + h_film − H_r s_j(t)
//   Q_j = max(0, K δ_j^{3/2} + (η/ω_exc) k_t(δ_j) δ̇_j)  if δ_j > 0, else 0
//         with k_t = 1.5 K δ^{1/2} the tangent contact stiffness (Hertz + loss-factor damping, §6;
//         C_da = (η/ω_exc) k_t is the §6 rule applied at the current rather than a fixed
//         stiffness [INF], so the damping force vanishes at first touch and the force never jumps)
//   F_t,j = μ Q_j                                                    (sliding friction, load zone)
//   f_x = Σ Q_j cos θ_j − F_t,j sin θ_j,   f_y = Σ Q_j sin θ_j + F_t,j cos θ_j
// with δ̇_j = (ẋ_s − ẋ_p) cos θ_j + (ẏ_s − ẏ_p) sin θ_j, the approach rate of the rings along the
// ball line [INF: the kinematic terms of dδ/dt are left out, so the defect edge does not act as a
// damper]. The friction acts on the shaft against its rotation: the inner race leads the balls in
// the load zone, as it does when it drives the cage against drag [INF, docs/model.md §5, §7].
//
// The oil film (docs/model.md §3.4, decision 4) enters δ with a plus sign (it consumes clearance):
//   kReferenceLoad  h_film = h_i + h_o at a reference ball load Q_ref (the largest static ball
//   load);
//                   K is the series Hertz–film constant K_eff = [k_ball(Q_ref)/(1.5
//                   Q_ref^{1/3})]^{3/2}.
//   kExact          h_film = h_ref (Q_j/Q_ref)^{−e} solved per ball by fixed-point iteration,
//                   K the dry Hertz constant (the film compliance then comes from dh/dQ exactly).
//   kOff            no film.
//
// Ball angles depend on time only (KinematicFrame); the model's scalar T may be double or
// ceres::Jet (the physics knows nothing of the solver). Branches are taken on the value part only.
#ifndef BEARINGCAL_MODEL_DYNAMICS_H_
#define BEARINGCAL_MODEL_DYNAMICS_H_

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "model/scalar.h"
#include "model/bearing.h"
#include "model/defect.h"
#include "model/ehl.h"
#include "model/transfer_path.h"

namespace bearingcal {

constexpr int kNumStates = 10;
constexpr int kMaxBalls = 40;
template <typename T>
using StateVector = Eigen::Matrix<T, kNumStates, 1>;

// Index of each state in StateVector.
enum StateIndex { kXs = 0, kYs, kXp, kYp, kYb, kVxs, kVys, kVxp, kVyp, kVyb };

// The scalar-valued physical parameters: the ones calibration may differentiate.
template <typename T>
struct ModelParameters {
  T shaft_mass_kg = T(3.2638);
  T shaft_stiffness_n_per_m = T(7.42e7);
  T shaft_damping_n_s_per_m = T(1376.8);
  T pedestal_mass_kg = T(6.638);
  T pedestal_stiffness_n_per_m = T(1.51e7);
  T pedestal_damping_n_s_per_m = T(2210.7);
  T resonator_mass_kg = T(1.0);
  T resonator_stiffness_n_per_m = T(8.8826e9);
  T resonator_damping_n_s_per_m = T(9424.8);
  // K_b of one ball between both races (dry Hertz), N/m^1.5.
  T contact_stiffness_n_per_m1_5 = T(9.3e9);
  // Gap between a ball and the races when the rings are concentric (half the diametral clearance).
  T radial_clearance_m = T(5e-6);
  // η of C_da = (η/ω_exc)·k_ball(Q_ref).
  T contact_loss_factor = T(0.05);
  T friction_coefficient = T(0.01);
  // H_r: how far a ball centre drops into the defect (against the outer race for ball defects).
  T defect_depth_m = T(0.0);
  // LoadMode::kBearingLoad: the load the bearing carries at static equilibrium;
  // LoadMode::kShaftForce: the external downward force W on the shaft. N.
  T radial_load_n = T(500.0);
  // The modes of the transfer path to the sensor (model/transfer_path.h); the first
  // ModelSetup::path_modes are used when the sensor is SensorOutput::kTransferPath.
  std::array<PathMode<T>, kMaxPathModes> path_modes{};

  template <typename U>
  ModelParameters<U> Cast() const;
  // Positive masses and stiffnesses, non-negative damping, clearance, friction and depth; path
  // modes with f > 0, 0 < ζ < 1 and m > 0.
  bool IsValid(std::string* error) const;
};

enum class FilmModel { kOff, kReferenceLoad, kExact };
enum class LoadMode { kBearingLoad, kShaftForce };
// What the simulated sensor reads: the unit resonator's acceleration ÿ_b (the paper's), the
// pedestal's ÿ_p, or the transfer path's response to the bearing force f_y on the housing.
enum class SensorOutput { kResonatorAcceleration, kPedestalAcceleration, kTransferPath };

// Everything about the model that is not differentiated: geometry, speed, lubricant, defect,
// switches. Filled from a run config.
struct ModelSetup {
  BearingGeometry geometry;
  double shaft_rpm = 1772.0;
  Lubricant lubricant;
  FilmModel film_model = FilmModel::kReferenceLoad;
  FilmFormula film_formula = FilmFormula::kMinimum;
  // Entrainment speed for the film; <= 0 means the kinematic value u = ω_s(D² − d²)/(4D).
  double entrainment_speed_m_s = 0.0;
  DefectSpec defect;
  LoadMode load_mode = LoadMode::kBearingLoad;
  bool gravity = true;
  // Excitation frequency ω_exc of the loss-factor damping, rad/s; <= 0 means 2π·BPFO.
  double damping_excitation_rad_s = 0.0;
  // Restrict contact to the lower half θ ∈ [π, 2π] as well as δ > 0 (S2's explicit mask).
  bool load_zone_mask = false;
  // Slip jitter: each ball's angle gets a uniform random offset in [−φ, φ], drawn anew once per
  // cage revolution as the ball passes the top (unloaded) position. 0 disables it.
  double slip_jitter_rad = 0.0;
  // Slip of the cage as a process (docs/model.md §12.2): the cage turns at
  //   ω_c(t) = ω_c,kin (1 − s̄)(1 + ε(t)),
  // s̄ the mean slip (a fraction: 0.003 is 0.3 %, which lowers BPFO by 0.3 %) and ε a stationary
  // Ornstein–Uhlenbeck process of standard deviation cage_speed_sd and correlation time
  // cage_speed_correlation_s, drawn from `seed`. Every ball follows the cage (the jitter above
  // adds a per-ball offset). 0, 0: the kinematic cage speed.
  double cage_slip = 0.0;
  double cage_speed_sd = 0.0;
  double cage_speed_correlation_s = 0.1;
  uint64_t seed = 1;
  // Angle of ball 1 at t = 0, rad.
  double initial_cage_angle_rad = 0.0;
  SensorOutput sensor = SensorOutput::kResonatorAcceleration;
  // The number of path modes (ModelParameters::path_modes) the kTransferPath sensor sums, in
  // [1, kMaxPathModes] for that sensor, 0 for the others.
  int path_modes = 0;

  bool IsValid(std::string* error) const;
};

// The fault frequencies of the model's mean kinematics: with the cage slip s̄ the cage turns at
// FTF (1 − s̄), so BPFO = Z FTF (1 − s̄) and BPFI = Z (f_s − FTF (1 − s̄)); BSF is unchanged.
FaultFrequencies SlippedFaultFrequencies(const ModelSetup& setup);

// The mean slip s̄ that puts the model's `family` fundamental ("bpfo" or "bpfi") at
// `observed_hz` (the other families: 0).
double MeanSlipFromFault(const ModelSetup& setup, const std::string& family, double observed_hz);

// Ball angles and defect drops at one instant. Depends on time only, so it is computed once per
// time and shared by every scalar type.
struct KinematicFrame {
  double time_s = 0.0;
  int num_balls = 0;
  std::array<double, kMaxBalls> cos_theta{};
  std::array<double, kMaxBalls> sin_theta{};
  // s_j(t) ∈ [0, 1] times the depth ratio (ball defects striking the inner race); 0 if clear.
  std::array<double, kMaxBalls> defect_drop{};
  // Whether the angular load-zone mask lets ball j carry load (all true without the mask).
  std::array<bool, kMaxBalls> may_load{};
  // BallKinematics::Evaluate's anchor: the cage phase at which it last took cos and sin of the
  // cage angle into this frame, and their values; later evaluations within a few hundredths of a
  // radian rotate them instead (NaN: none yet).
  double anchor_phase_rad = std::numeric_limits<double>::quiet_NaN();
  double anchor_cos = 1.0;
  double anchor_sin = 0.0;
};

// Ball angles θ_j(t) = θ_0 + 2π(j−1)/Z + ω_c t + ψ_j(n) and the defect drop of each ball.
class BallKinematics {
 public:
  // `horizon_s` bounds the times that will be asked for (for the jitter table).
  BallKinematics(const ModelSetup& setup, double horizon_s);
  void Evaluate(double t, KinematicFrame* frame) const;
  // The same by the direct per-ball formula (the kernel before issue 13), kept as the reference
  // Evaluate is tested against bit for bit and benchmarked against (BM_SimulateKernel).
  void EvaluateReference(double t, KinematicFrame* frame) const;
  // Times in [t0, t1] at which a ball meets or leaves a defect edge or a profile corner, sorted.
  std::vector<double> DefectBreakpoints(double t0, double t1) const;
  // The mean cage speed ω_c,kin (1 − s̄), rad/s.
  double cage_rad_s() const { return cage_rad_s_; }
  // The cage's angle advanced since t = 0, rad: ω_c t, or the integral of the slip process.
  double CagePhase(double t) const;

 private:
  // The time at which g(t) = CagePhase(t) − rate·t reaches `value` (g increasing; rate < 0 for a
  // decreasing one is not used), by the piecewise-linear table; clamped to its span.
  double TimeAtPhase(double value, double rate) const;
  // Times in [t0, t1] at which g(t) + phase0 = edge + 2πm for some integer m.
  void PhaseCrossings(double rate, double phase0, const std::vector<double>& edges, double t0,
                      double t1, std::vector<double>* out) const;
  ModelSetup setup_;
  DefectGeometry defect_;
  double cage_rad_s_ = 0.0;
  double shaft_rad_s_ = 0.0;
  double spin_rad_s_ = 0.0;
  int revolutions_ = 0;
  // Per revolution n and ball j (index n·Z + j): cos, sin and value of 2π j/Z + ψ_j(n).
  std::vector<double> offset_cos_, offset_sin_, offset_rad_;
  std::array<double, kMaxBalls> ball_fraction_{};  // j / Z
  double inverse_spacing_ = 0.0;                   // Z / 2π
  // The slip process: CagePhase at t = k·phase_step_s_ (empty without it).
  double phase_step_s_ = 0.0;
  std::vector<double> phase_table_;
};

// Contact forces of one evaluation, for reporting.
template <typename T>
struct ContactForces {
  T fx = T(0.0);
  T fy = T(0.0);
  int loaded_balls = 0;
  T max_ball_load = T(0.0);
};

// The right-hand side dX/dt of the equations above for one parameter set.
template <typename T>
class BearingDynamics {
 public:
  // Film, effective contact constant and contact damping coefficient are set by the caller
  // (PrepareModel) once the reference load is known.
  struct Derived {
    T contact_constant = T(0.0);  // K used in the contact law, N/m^1.5
    T film_thickness_m = T(0.0);  // h_film at the reference load
    T reference_ball_load_n = T(1.0);
    double film_exponent = 0.073;  // e of h ∝ Q^−e (kExact)
    // C_da = (η/ω_exc)·k_t(Q_ref) at the reference load, N s/m (reported).
    T contact_damping_n_s_per_m = T(0.0);
    // D = (η/ω_exc)·1.5 K, so the damping force is D δ^{1/2} δ̇ = (η/ω_exc) k_t(δ) δ̇, N s/m^1.5.
    T damping_coefficient = T(0.0);
    T shaft_force_n = T(0.0);  // W, downward on the shaft
  };

  BearingDynamics(const ModelSetup& setup, const ModelParameters<T>& params,
                  const Derived& derived);

  void Derivatives(const KinematicFrame& frame, const StateVector<T>& x, StateVector<T>* dxdt,
                   ContactForces<T>* forces = nullptr) const;
  // The same as first written (it divides by the masses where Derivatives multiplies by their
  // reciprocals), kept as the reference Derivatives is tested (to 1e-15 relative) and benchmarked
  // (BM_SimulateKernel) against.
  void DerivativesReference(const KinematicFrame& frame, const StateVector<T>& x,
                            StateVector<T>* dxdt, ContactForces<T>* forces = nullptr) const;
  // Bearing force f(Δ) for relative ring displacement Δ = (x_s − x_p, y_s − y_p) at rest, and its
  // Jacobian ∂f/∂Δ (columns Δx, Δy). Velocities zero, no contact damping.
  void StaticContact(const KinematicFrame& frame, const T& dx, const T& dy, T* fx, T* fy,
                     Eigen::Matrix<T, 2, 2>* jacobian, int* loaded = nullptr,
                     T* max_ball_load = nullptr) const;
  // The sensor signal from the state and its derivative.
  T SensorAcceleration(const StateVector<T>& dxdt) const;

  const ModelParameters<T>& params() const { return params_; }
  const Derived& derived() const { return derived_; }
  double gravity_m_s2() const { return gravity_; }

 private:
  // Q_j for a geometric overlap δ_geom (film not included) and approach rate.
  T BallLoad(const T& delta_geom, const T& rate) const;
  // Derivatives (kReciprocal) and DerivativesReference: one body, the masses' reciprocals or the
  // masses.
  template <bool kReciprocal>
  void DerivativesImpl(const KinematicFrame& frame, const StateVector<T>& x, StateVector<T>* dxdt,
                       ContactForces<T>* forces) const;
  ModelSetup setup_;
  ModelParameters<T> params_;
  Derived derived_;
  double gravity_ = 0.0;
  double film_reach_m_ = 0.0;
  T inverse_shaft_mass_, inverse_pedestal_mass_, inverse_resonator_mass_;
};

// The model ready to integrate: derived constants and the static equilibrium state.
template <typename T>
struct PreparedModel {
  typename BearingDynamics<T>::Derived derived;
  StateVector<T> initial_state = StateVector<T>::Zero();
  T bearing_load_n = T(0.0);  // −f_y at static equilibrium (vertical load the bearing carries)
  T bearing_force_magnitude_n = T(0.0);
  T shaft_force_n = T(0.0);  // W
  T max_ball_load_n = T(0.0);
  int loaded_balls = 0;
  int newton_iterations = 0;
};

// Solves the static equilibrium (no defect, velocities zero) at the frame of time t0, sets the film
// and damping from the resulting reference load (twice, so the film and the load agree), and
// returns the initial state. False with *error if the equilibrium cannot be found (e.g. a
// bearing load that a clearance larger than the reach of the shaft cannot carry).
template <typename T>
bool PrepareModel(const ModelSetup& setup, const ModelParameters<T>& params, double t0,
                  PreparedModel<T>* prepared, std::string* error);

// ω_exc used for the loss-factor damping.
double DampingExcitation(const ModelSetup& setup);

extern template struct ModelParameters<double>;
extern template class BearingDynamics<double>;
extern template class BearingDynamics<Jet>;
extern template class BearingDynamics<Jet4>;
extern template class BearingDynamics<Jet6>;
extern template bool PrepareModel<double>(const ModelSetup&, const ModelParameters<double>&, double,
                                          PreparedModel<double>*, std::string*);
extern template bool PrepareModel<Jet>(
    const ModelSetup&, const ModelParameters<Jet>&, double,
    PreparedModel<Jet>*, std::string*);
extern template bool PrepareModel<Jet4>(
    const ModelSetup&, const ModelParameters<Jet4>&, double,
    PreparedModel<Jet4>*, std::string*);
extern template bool PrepareModel<Jet6>(
    const ModelSetup&, const ModelParameters<Jet6>&, double,
    PreparedModel<Jet6>*, std::string*);

template <typename T>
template <typename U>
ModelParameters<U> ModelParameters<T>::Cast() const {
  ModelParameters<U> out;
  out.shaft_mass_kg = U(shaft_mass_kg);
  out.shaft_stiffness_n_per_m = U(shaft_stiffness_n_per_m);
  out.shaft_damping_n_s_per_m = U(shaft_damping_n_s_per_m);
  out.pedestal_mass_kg = U(pedestal_mass_kg);
  out.pedestal_stiffness_n_per_m = U(pedestal_stiffness_n_per_m);
  out.pedestal_damping_n_s_per_m = U(pedestal_damping_n_s_per_m);
  out.resonator_mass_kg = U(resonator_mass_kg);
  out.resonator_stiffness_n_per_m = U(resonator_stiffness_n_per_m);
  out.resonator_damping_n_s_per_m = U(resonator_damping_n_s_per_m);
  out.contact_stiffness_n_per_m1_5 = U(contact_stiffness_n_per_m1_5);
  out.radial_clearance_m = U(radial_clearance_m);
  out.contact_loss_factor = U(contact_loss_factor);
  out.friction_coefficient = U(friction_coefficient);
  out.defect_depth_m = U(defect_depth_m);
  out.radial_load_n = U(radial_load_n);
  for (int k = 0; k < kMaxPathModes; ++k) {
    out.path_modes[k].frequency_hz = U(path_modes[k].frequency_hz);
    out.path_modes[k].damping_ratio = U(path_modes[k].damping_ratio);
    out.path_modes[k].modal_mass_kg = U(path_modes[k].modal_mass_kg);
    out.path_modes[k].sign = path_modes[k].sign;
  }
  return out;
}

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_DYNAMICS_H_
