#include "model/simulator.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <type_traits>

#include "Eigen/Eigenvalues"
#include "model/scalar.h"
#include "model/decimator.h"
#include "model/integrators.h"

namespace bearingcal {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Eigenvalues of the model linearised at the static state, with the contact part scaled.
std::vector<std::complex<double>> LinearisedEigenvalues(const ModelSetup& setup,
                                                        const ModelParameters<double>& params,
                                                        const PreparedModel<double>& prepared,
                                                        double contact_scale) {
  ModelSetup healthy = setup;
  healthy.defect.location = DefectLocation::kNone;
  healthy.slip_jitter_rad = 0.0;
  BallKinematics kin(healthy, 0.0);
  KinematicFrame frame;
  kin.Evaluate(0.0, &frame);
  auto jacobian = [&](const BearingDynamics<double>::Derived& derived) {
    BearingDynamics<double> dyn(healthy, params, derived);
    Eigen::Matrix<double, kNumStates, kNumStates> a;
    const StateVector<double>& x0 = prepared.initial_state;
    for (int i = 0; i < kNumStates; ++i) {
      const double scale = i < 5 ? 1e-9 : 1e-6;
      StateVector<double> xp = x0, xm = x0, fp, fm;
      xp[i] += scale;
      xm[i] -= scale;
      dyn.Derivatives(frame, xp, &fp);
      dyn.Derivatives(frame, xm, &fm);
      a.col(i) = (fp - fm) / (2.0 * scale);
    }
    return a;
  };
  BearingDynamics<double>::Derived structure_only = prepared.derived;
  structure_only.contact_constant = 0.0;
  structure_only.contact_damping_n_s_per_m = 0.0;
  structure_only.damping_coefficient = 0.0;
  const auto a_full = jacobian(prepared.derived);
  const auto a_struct = jacobian(structure_only);
  const Eigen::Matrix<double, kNumStates, kNumStates> a =
      a_struct + contact_scale * (a_full - a_struct);
  Eigen::EigenSolver<Eigen::Matrix<double, kNumStates, kNumStates>> solver(a, false);
  std::vector<std::complex<double>> out;
  for (int i = 0; i < kNumStates; ++i) out.push_back(solver.eigenvalues()[i]);
  return out;
}

bool ValidState(const StateVector<double>& x, double limit_m) {
  for (int i = 0; i < kNumStates; ++i) {
    if (!std::isfinite(x[i])) return false;
  }
  return std::fabs(x[kXs] - x[kXp]) < limit_m && std::fabs(x[kYs] - x[kYp]) < limit_m;
}

template <typename T>
bool ValidState(const StateVector<T>& x, double limit_m) {
  StateVector<double> v;
  for (int i = 0; i < kNumStates; ++i) {
    v[i] = ScalarValue(x[i]);
    if (!std::isfinite(x[i].v.sum())) return false;
  }
  return ValidState(v, limit_m);
}

std::string DivergenceMessage(double t, const StepChoice& step) {
  std::ostringstream m;
  m << "simulation diverged or left the model's validity at t = " << t
    << " s (non-finite state, or rings displaced by more than a ball radius); step " << step.step_s
    << " s, stability limit " << step.max_stable_step_s
    << " s. Check stiffness, damping and mass values, or use a smaller step";
  return m.str();
}

}  // namespace

bool SimulationOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  if (!(output_fs_hz >= 100.0 && output_fs_hz <= 1e6)) {
    m << "output_fs_hz must lie in [100, 1e6] Hz (got " << output_fs_hz << ")";
  } else if (!(duration_s > 0.0 && duration_s <= 3600.0)) {
    m << "duration_s must lie in (0, 3600] s (got " << duration_s << ")";
  } else if (!(transient_s >= 0.0 && transient_s <= 60.0)) {
    m << "transient_s must lie in [0, 60] s (got " << transient_s << ")";
  } else if (!(step_s >= 0.0 && step_s < 1.0 / output_fs_hz + 1e-18)) {
    m << "step_s must be 0 (automatic) or a positive fraction of the output period "
      << 1.0 / output_fs_hz << " s (got " << step_s << ")";
  } else if (!(max_h_omega > 0.0 && max_h_omega <= 2.8)) {
    m << "max_h_omega must lie in (0, 2.8] (got " << max_h_omega << ")";
  } else if (min_transit_steps < 1) {
    m << "min_transit_steps must be at least 1";
  } else if (!(antialias_passband_fraction > 0.1 && antialias_passband_fraction < 0.99)) {
    m << "antialias_passband_fraction must lie in (0.1, 0.99)";
  } else if (!(antialias_attenuation_db >= 30.0 && antialias_attenuation_db <= 150.0)) {
    m << "antialias_attenuation_db must lie in [30, 150]";
  } else {
    return true;
  }
  if (error) *error = m.str();
  return false;
}

bool ChooseStep(const ModelSetup& setup, const ModelParameters<double>& params,
                const PreparedModel<double>& prepared, const SimulationOptions& options,
                StepChoice* choice, std::string* error) {
  const double t_out = 1.0 / options.output_fs_hz;
  const auto eig = LinearisedEigenvalues(setup, params, prepared, 2.0);
  double omega_max = 0.0;
  for (const auto& l : eig) omega_max = std::max(omega_max, std::abs(l));
  choice->omega_max_rad_s = omega_max;
  choice->fastest_mode_hz = omega_max / (2.0 * kPi);
  choice->max_stable_step_s = Rk4MaxStableStep(eig);
  choice->transit_s = setup.defect.location == DefectLocation::kNone
                          ? 0.0
                          : DefectTransitTime(setup.defect, setup.geometry, setup.shaft_rpm);
  int m_stiff = 1;
  if (omega_max > 0.0) {
    m_stiff = static_cast<int>(std::ceil(t_out * omega_max / options.max_h_omega - 1e-9));
  }
  int m_transit = 1;
  if (choice->transit_s > 0.0) {
    m_transit =
        static_cast<int>(std::ceil(t_out * options.min_transit_steps / choice->transit_s - 1e-9));
  }
  // The filter grid needs at least two samples per output period.
  const int m_coarse = std::max(2, m_stiff);
  const int m_needed = std::max(m_coarse, m_transit);
  const std::string limited_by = m_transit > m_coarse ? "defect transit" : "stiffness";
  const double recommended = t_out / m_needed;
  if (options.step_s > 0.0) {
    const double ratio = t_out / options.step_s;
    const int m = static_cast<int>(std::lround(ratio));
 if (m < 1 || std::fabs(ratio - m) > 1e-6 * ratio) {
      std::ostringstream msg;
      msg.precision(12);
      msg << "integration step " << options.step_s << " s does not divide the output period "
          << t_out << " s (1/" << options.output_fs_hz << " Hz); use 1/(" << options.output_fs_hz
          << "·M) s, e.g. " << recommended << " s (M = " << m_needed << ")";
      if (error) *error = msg.str();
      return false;
    }
    if (options.step_s > choice->max_stable_step_s) {
      std::ostringstream msg;
      msg.precision(12);
      msg << "simulation.step_s: integration step " << options.step_s << " s is unstable: the fastest mode of the "
          << "linearised model is " << choice->fastest_mode_hz << " Hz (|λ| = " << omega_max
          << " rad/s, contact stiffness doubled for dynamic loads), so h·|λ| = "
          << options.step_s * omega_max << " and RK4 amplifies it every step (stable only for h ≤ "
          << choice->max_stable_step_s << " s). Use step_s: " << recommended
          << " (the output period / " << m_needed << ", limited by " << limited_by
          << "), or 0 to choose it automatically";
      if (error) *error = msg.str();
      return false;
    }
    if (m < 2) {
      std::ostringstream msg;
      msg << "integration step " << options.step_s << " s equals the output period; the "
          << "anti-alias filter needs at least two steps per output sample: use " << recommended
          << " s or 0";
      if (error) *error = msg.str();
      return false;
    }
    choice->step_s = t_out / m;
    choice->steps_per_sample = m;
    choice->coarse_step_s = choice->step_s;
    choice->coarse_steps_per_sample = m;
    choice->limited_by = "requested";
    if (m < m_needed) {
      std::ostringstream w;
      w << "requested step " << choice->step_s << " s is coarser than the recommended "
        << recommended << " s (" << limited_by << "): results may not be converged";
      choice->warning = w.str();
    }
  } else {
    const bool dual = options.dual_rate && m_transit > m_coarse;
    const int mc = dual ? m_coarse : m_needed;
    const int mf = dual ? mc * ((m_transit + mc - 1) / mc) : m_needed;
    choice->step_s = t_out / mf;
    choice->steps_per_sample = mf;
    choice->coarse_step_s = t_out / mc;
    choice->coarse_steps_per_sample = mc;
    choice->limited_by = limited_by;
  }
  choice->transit_steps = choice->transit_s > 0.0 ? choice->transit_s / choice->step_s : 0.0;
  return true;
}

template <typename T>
ModelParameters<double> ParameterValues(const ModelParameters<T>& p) {
  ModelParameters<double> v;
  v.shaft_mass_kg = ScalarValue(p.shaft_mass_kg);
  v.shaft_stiffness_n_per_m = ScalarValue(p.shaft_stiffness_n_per_m);
  v.shaft_damping_n_s_per_m = ScalarValue(p.shaft_damping_n_s_per_m);
  v.pedestal_mass_kg = ScalarValue(p.pedestal_mass_kg);
  v.pedestal_stiffness_n_per_m = ScalarValue(p.pedestal_stiffness_n_per_m);
  v.pedestal_damping_n_s_per_m = ScalarValue(p.pedestal_damping_n_s_per_m);
  v.resonator_mass_kg = ScalarValue(p.resonator_mass_kg);
  v.resonator_stiffness_n_per_m = ScalarValue(p.resonator_stiffness_n_per_m);
  v.resonator_damping_n_s_per_m = ScalarValue(p.resonator_damping_n_s_per_m);
  v.contact_stiffness_n_per_m1_5 = ScalarValue(p.contact_stiffness_n_per_m1_5);
  v.radial_clearance_m = ScalarValue(p.radial_clearance_m);
  v.contact_loss_factor = ScalarValue(p.contact_loss_factor);
  v.friction_coefficient = ScalarValue(p.friction_coefficient);
  v.defect_depth_m = ScalarValue(p.defect_depth_m);
  v.radial_load_n = ScalarValue(p.radial_load_n);
  for (int k = 0; k < kMaxPathModes; ++k) {
    v.path_modes[k].frequency_hz = ScalarValue(p.path_modes[k].frequency_hz);
    v.path_modes[k].damping_ratio = ScalarValue(p.path_modes[k].damping_ratio);
    v.path_modes[k].modal_mass_kg = ScalarValue(p.path_modes[k].modal_mass_kg);
    v.path_modes[k].sign = p.path_modes[k].sign;
  }
  return v;
}

namespace {
// A path mode at or above the output's Nyquist frequency is refused (one between the anti-alias
// passband edge and Nyquist is filtered out of the signal but still shapes it below).
template <typename T>
bool PathModesBelowNyquist(const ModelSetup& setup, const ModelParameters<T>& params,
                           const SimulationOptions& options, std::string* error) {
  const double nyquist_hz = 0.5 * options.output_fs_hz;
  for (int k = 0; k < setup.path_modes; ++k) {
    const double f = ScalarValue(params.path_modes[k].frequency_hz);
    if (!(f < nyquist_hz)) {
      std::ostringstream m;
      m << "path mode " << k + 1 << " at " << f << " Hz lies at or above the Nyquist frequency "
        << nyquist_hz << " Hz of the " << options.output_fs_hz
        << " Hz output; lower the mode or raise the output rate";
      if (error) *error = m.str();
      return false;
    }
  }
  return true;
}
}  // namespace

namespace {

// Simulate's body. With a sink (double only) the output samples go to it in blocks of
// kSinkBlockSamples instead of into result->acceleration.
constexpr size_t kSinkBlockSamples = size_t{1} << 16;

template <typename T>
bool SimulateInto(const ModelSetup& setup, const ModelParameters<T>& params,
                  const SimulationOptions& options, const SampleSink* sink,
                  SimulationResult<T>* result, std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = "simulation options: " + why;
    return false;
  }
  if (options.integrator == IntegratorKind::kDormandPrince && !std::is_same<T, double>::value) {
    if (error) *error = "the adaptive Dormand–Prince integrator is for double only; use rk4";
    return false;
  }
  *result = SimulationResult<T>();
  if (!PrepareModel(setup, params, 0.0, &result->prepared, error)) return false;
  // Step choice on values.
  const ModelParameters<double> values = ParameterValues(params);
  if constexpr (std::is_same<T, double>::value) {
    if (!ChooseStep(setup, values, result->prepared, options, &result->step, error)) return false;
  } else {
    PreparedModel<double> prepared_v;
    if (!PrepareModel(setup, values, 0.0, &prepared_v, error)) return false;
    if (!ChooseStep(setup, values, prepared_v, options, &result->step, error)) return false;
  }

  const int mc = result->step.coarse_steps_per_sample;  // filter grid per output period
  const int mf = result->step.steps_per_sample;
  const int stride = mf / mc;
  const double t_out = 1.0 / options.output_fs_hz;
  const long transient_samples = static_cast<long>(std::ceil(options.transient_s / t_out - 1e-9));
  const long samples = static_cast<long>(std::llround(options.duration_s * options.output_fs_hz));
  if (samples < 1) {
    if (error) *error = "duration_s is shorter than one output sample";
    return false;
  }
  const long first_center = transient_samples * mc;
  FirDecimator<T> decimator(DesignAntiAliasFilter(mc, options.antialias_passband_fraction,
                                                  options.antialias_attenuation_db),
                            mc, first_center);
  const long last_index = first_center + (samples - 1) * mc + decimator.delay();
  const long periods = last_index / mc + 1;
  const double horizon = (periods + 1) * t_out;
  BallKinematics kin(setup, horizon);
  BearingDynamics<T> dyn(setup, params, result->prepared.derived);
  // The transfer path: its modes driven by the bearing force f_y on the housing, sampled on the
  // filter grid. A mode between the anti-alias passband edge and Nyquist is filtered out of the
  // signal itself but still shapes the response below it (its stiffness line); one at or above
  // the output's Nyquist frequency is refused.
  const bool path = setup.sensor == SensorOutput::kTransferPath;
  if (path && !PathModesBelowNyquist(setup, params, options, error)) return false;
  ModalPath<T> modal(params.path_modes.data(), path ? setup.path_modes : 0, t_out / mc);
  result->output_fs_hz = options.output_fs_hz;
  // Each output sample goes through emit: into result->acceleration, or to the sink in blocks.
  std::vector<double> block;
  long emitted = 0;
  bool sink_failed = false;
  std::string sink_error;
  const auto flush = [&]() {
    if (!sink_failed && !block.empty() && !(*sink)(block.data(), block.size(), &sink_error)) {
      sink_failed = true;
    }
    block.clear();
    return !sink_failed;
  };
  const auto emit = [&](const T& a) {
    ++emitted;
    if constexpr (std::is_same<T, double>::value) {
      if (sink != nullptr) {
        block.push_back(a);
        return block.size() < kSinkBlockSamples || flush();
      }
    }
    result->acceleration.push_back(a);
    return true;
  };
  if (sink != nullptr) {
    block.reserve(kSinkBlockSamples);
  } else {
    result->acceleration.reserve(samples);
  }
  const double limit = 0.5 * setup.geometry.ball_diameter_m;
  const double t_first = transient_samples * t_out;

  // Which output periods get the fine step: those within one period of a defect edge.
  std::vector<char> fine(periods, stride > 1 ? 0 : 1);
  if (stride > 1) {
    for (double b : kin.DefectBreakpoints(0.0, horizon)) {
      const long k = static_cast<long>(std::floor(b / t_out));
      for (long q = k - 1; q <= k + 1; ++q) {
        if (q >= 0 && q < periods) fine[q] = 1;
      }
    }
  }
  long fine_periods = 0;
  for (char f : fine) fine_periods += f;
  result->step.fine_period_fraction = static_cast<double>(fine_periods) / periods;

  StateVector<T> x = result->prepared.initial_state;
  StateVector<T> k1;
  if (options.integrator == IntegratorKind::kRk4) {
    KinematicFrame frames[3];
    KinematicFrame* frame_a = &frames[0];
    KinematicFrame* frame_mid = &frames[1];
    KinematicFrame* frame_b = &frames[2];
    kin.Evaluate(0.0, frame_a);
    double t = 0.0;
    double h = t_out / mc;
    ContactForces<T> forces;
    bool want_forces = false;
    auto system = [&](double tt, const StateVector<T>& xs, StateVector<T>* d) {
      const double rel = tt - t;
      const KinematicFrame* fr = rel < 0.25 * h ? frame_a : (rel < 0.75 * h ? frame_mid : frame_b);
      dyn.Derivatives(*fr, xs, d, (want_forces && fr == frame_a) ? &forces : nullptr);
    };
    long steps = 0;
    for (long k = 0; k < periods; ++k) {
      const int n_steps = fine[k] ? mf : mc;
      const int push_every = fine[k] ? stride : 1;
      h = t_out / n_steps;
      const double t_period = k * t_out;
      for (int s = 0; s < n_steps; ++s) {
        t = t_period + s * h;
        kin.Evaluate(t + 0.5 * h, frame_mid);
        kin.Evaluate(t + h, frame_b);
        const bool record = options.record_contact_force && k >= transient_samples;
        want_forces = path || record;
        Rk4Step(system, t, h, &x, &k1);
        ++steps;
        if (record) {
          result->contact_force_n.push_back(-ScalarValue(forces.fy));
          result->loaded_balls.push_back(forces.loaded_balls);
          result->contact_force_time_s.push_back(t - t_first);
        }
        if (s % push_every == 0 && path && options.record_path_force) {
          result->path_force_n.push_back(ScalarValue(forces.fy));
        }
        if (s % push_every == 0 &&
            decimator.Push(path ? modal.Push(forces.fy) : dyn.SensorAcceleration(k1))) {
          const bool sunk = emit(decimator.output());
          if (!ValidState(x, limit)) {
            if (error) *error = DivergenceMessage(t, result->step);
            return false;
          }
          if (!sunk) {
            if (error) *error = sink_error;
            return false;
          }
        }
        std::swap(frame_a, frame_b);
      }
    }
    result->integration_steps = steps;
    result->rhs_evaluations = 4 * steps;
  } else {
    if constexpr (std::is_same<T, double>::value) {
      const double h = t_out / mc;
      std::vector<double> out_times(last_index + 1);
      for (long n = 0; n <= last_index; ++n) out_times[n] = n * h;
      KinematicFrame frame;
      long evaluations = 0;
      auto system = [&](double tt, const StateVector<double>& xs, StateVector<double>* d) {
        kin.Evaluate(tt, &frame);
        dyn.Derivatives(frame, xs, d);
        ++evaluations;
      };
      bool diverged = false;
      double diverged_at = 0.0;
      long n_out = 0;
      auto observer = [&](double tt, const StateVector<double>& xs) {
        StateVector<double> d;
        ContactForces<double> forces;
        kin.Evaluate(tt, &frame);
        dyn.Derivatives(frame, xs, &d, &forces);
        ++evaluations;
        if (options.record_contact_force && n_out >= first_center) {
          result->contact_force_n.push_back(-forces.fy);
          result->loaded_balls.push_back(forces.loaded_balls);
          result->contact_force_time_s.push_back(tt - t_first);
        }
        ++n_out;
        if (path && options.record_path_force) result->path_force_n.push_back(forces.fy);
        if (decimator.Push(path ? modal.Push(forces.fy) : dyn.SensorAcceleration(d))) {
          emit(decimator.output());  // a sink's failure is reported after the run
          if (!diverged && !ValidState(xs, limit)) {
            diverged = true;
            diverged_at = tt;
          }
        }
      };
      DormandPrinceOptions dp;
      dp.rtol = options.dp_rtol;
      dp.atol = options.dp_atol;
      dp.max_step = std::min(options.dp_max_step_s, result->step.max_stable_step_s);
      dp.initial_step = std::min(1e-6, dp.max_step);
      const std::vector<double> breaks = kin.DefectBreakpoints(0.0, last_index * h);
      const DormandPrinceSummary summary =
          IntegrateDormandPrince(system, 0.0, last_index * h, &x, out_times, observer, breaks, dp);
      if (!summary.success || diverged) {
        if (error) {
          *error = diverged ? DivergenceMessage(diverged_at, result->step)
                            : "Dormand–Prince integration failed: " + summary.message;
        }
        return false;
      }
      result->integration_steps = summary.accepted_steps;
      result->rhs_evaluations = evaluations;
    }
  }
  if (emitted != samples) {
    if (error) *error = "internal: decimator produced the wrong number of samples";
    return false;
  }
  if (sink != nullptr && !flush()) {
    if (error) *error = sink_error;
    return false;
  }
  return true;
}

}  // namespace

template <typename T>
bool Simulate(const ModelSetup& setup, const ModelParameters<T>& params,
              const SimulationOptions& options, SimulationResult<T>* result, std::string* error) {
  return SimulateInto(setup, params, options, nullptr, result, error);
}

bool SimulateStreaming(const ModelSetup& setup, const ModelParameters<double>& params,
                       const SimulationOptions& options, const SampleSink& sink,
                       SimulationResult<double>* result, std::string* error) {
  if (!sink) {
    if (error) *error = "internal: SimulateStreaming without a sink";
    return false;
  }
  return SimulateInto(setup, params, options, &sink, result, error);
}

template <typename T>
bool ReplayPath(const SimulationResult<double>& bearing, const ModelSetup& setup,
                const ModelParameters<T>& params, const SimulationOptions& options,
                SimulationResult<T>* result, std::string* error) {
  const auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (setup.sensor != SensorOutput::kTransferPath) {
    return fail("internal: ReplayPath needs the transfer-path sensor");
  }
  const int mc = bearing.step.coarse_steps_per_sample;
  if (mc < 2 || bearing.path_force_n.empty()) {
    return fail("internal: ReplayPath needs a path simulation run with record_path_force");
  }
  if (!params.IsValid(error)) return false;
  if (!PathModesBelowNyquist(setup, params, options, error)) return false;
  const double t_out = 1.0 / options.output_fs_hz;
  const long transient_samples = static_cast<long>(std::ceil(options.transient_s / t_out - 1e-9));
  const long samples = static_cast<long>(std::llround(options.duration_s * options.output_fs_hz));
  *result = SimulationResult<T>();
  result->output_fs_hz = options.output_fs_hz;
  result->step = bearing.step;
  FirDecimator<T> decimator(DesignAntiAliasFilter(mc, options.antialias_passband_fraction,
                                                  options.antialias_attenuation_db),
                            mc, transient_samples * mc);
  ModalPath<T> modal(params.path_modes.data(), setup.path_modes, t_out / mc);
  result->acceleration.reserve(samples);
  for (double f : bearing.path_force_n) {
    if (decimator.Push(modal.Push(T(f)))) result->acceleration.push_back(decimator.output());
  }
  if (static_cast<long>(result->acceleration.size()) != samples) {
    return fail("internal: the replayed path produced " +
                std::to_string(result->acceleration.size()) + " samples, not " +
                std::to_string(samples) + " (a bearing run with other options?)");
  }
  for (const T& a : result->acceleration) {
    if (!std::isfinite(ScalarValue(a))) return fail("the transfer path's signal is not finite");
  }
  return true;
}

template bool ReplayPath<double>(const SimulationResult<double>&, const ModelSetup&,
                                 const ModelParameters<double>&, const SimulationOptions&,
                                 SimulationResult<double>*, std::string*);
template bool ReplayPath<Jet>(const SimulationResult<double>&, const ModelSetup&,
                              const ModelParameters<Jet>&, const SimulationOptions&,
                              SimulationResult<Jet>*, std::string*);
template bool ReplayPath<Jet4>(const SimulationResult<double>&, const ModelSetup&,
                              const ModelParameters<Jet4>&, const SimulationOptions&,
                              SimulationResult<Jet4>*, std::string*);
template bool ReplayPath<Jet6>(const SimulationResult<double>&, const ModelSetup&,
                              const ModelParameters<Jet6>&, const SimulationOptions&,
                              SimulationResult<Jet6>*, std::string*);
template ModelParameters<double> ParameterValues<double>(const ModelParameters<double>&);
template ModelParameters<double> ParameterValues<Jet>(const ModelParameters<Jet>&);
template ModelParameters<double> ParameterValues<Jet4>(const ModelParameters<Jet4>&);
template ModelParameters<double> ParameterValues<Jet6>(const ModelParameters<Jet6>&);
template bool Simulate<double>(const ModelSetup&, const ModelParameters<double>&,
                               const SimulationOptions&, SimulationResult<double>*, std::string*);
template bool Simulate<Jet>(const ModelSetup&, const ModelParameters<Jet>&,
                             const SimulationOptions&, SimulationResult<Jet>*, std::string*);
template bool Simulate<Jet4>(const ModelSetup&, const ModelParameters<Jet4>&,
                             const SimulationOptions&, SimulationResult<Jet4>*, std::string*);
template bool Simulate<Jet6>(const ModelSetup&, const ModelParameters<Jet6>&,
                             const SimulationOptions&, SimulationResult<Jet6>*, std::string*);

}  // namespace bearingcal
