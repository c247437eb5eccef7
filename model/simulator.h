// Runs the bearing model in time: step choice, integration, anti-alias filtering, decimation.
//
// Pipeline (docs/model.md §8, decision 7):
//   1. PrepareModel: static equilibrium, film and contact damping at the reference load.
//   2. Step: integer fractions of the output period T_out = 1/f_out. The coarse step T_out/M_c is
//      the largest with h·ω_max ≤ max_h_omega (M_c ≥ 2), where ω_max is the largest |λ| of the
//      model linearised at equilibrium with the contact stiffness doubled (dynamic ball loads reach
//      several times the static ones and k_H ∝ Q^{1/3}). The fine step T_out/M_f, M_f a multiple of
//      M_c, makes a defect transit span at least min_transit_steps steps. With dual_rate (the
//      default) the fine step is used only in the output periods within one period of a defect edge
//      — the ball angles depend on time only, so those periods are known before integrating — and
//      the coarse step elsewhere; without it, the fine step throughout. Either way the grid is
//      fixed in advance, so it serves ceres::Jet too. A requested step is used throughout, and
//      refused if RK4 is unstable for it (|R(hλ)| > 1 for an eigenvalue λ of that linearisation),
//      with the step that would do.
//   3. Fixed-step RK4 (any scalar type; time in double) or adaptive Dormand–Prince 5(4) with
//   breakpoints
//      at the defect edges (double only), from the equilibrium, for transient_s + duration_s.
//   4. The sensor acceleration on the filter grid T_out/M_c (the first RK4 stage of the steps that
//      start on it, so it costs nothing), low-passed and decimated to f_out; the transient is
//      dropped.
// A run that diverges, produces a non-finite value or leaves the model's validity (ring
// displacement beyond a ball radius) returns false with a message, never NaN samples.
//
// Example:
//   ModelSetup setup;  setup.geometry = Skf6205();  setup.shaft_rpm = 1772;
//   ModelParameters<double> params;  SimulationOptions options;  SimulationResult<double> result;
//   std::string error;
//   if (!Simulate(setup, params, options, &result, &error)) { /* report error */ }
#ifndef BEARINGCAL_MODEL_SIMULATOR_H_
#define BEARINGCAL_MODEL_SIMULATOR_H_

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "model/dynamics.h"
#include "model/scalar.h"

namespace bearingcal {

enum class IntegratorKind { kRk4, kDormandPrince };

struct SimulationOptions {
  double output_fs_hz = 12000.0;
  double duration_s = 1.0;
  // Simulated before the first output sample and dropped; rounded up to a whole output period.
  double transient_s = 0.1;
  // Fixed step; 0 chooses it. Must divide the output period.
  double step_s = 0.0;
  double max_h_omega = 0.5;
  int min_transit_steps = 20;
  // Fine steps only near defect edges (see above); false integrates with the fine step throughout.
  bool dual_rate = true;
  IntegratorKind integrator = IntegratorKind::kRk4;
  double dp_rtol = 1e-8;
  double dp_atol = 1e-13;
  double dp_max_step_s = 5e-6;
  double antialias_passband_fraction = 0.8;
  double antialias_attenuation_db = 70.0;
  // Keep the bearing force −f_y and the number of loaded balls at every step after the transient.
  bool record_contact_force = false;
  // Keep the bearing force f_y at every point it drives the transfer path (the filter grid), for
  // ReplayPath: a path-only calibration then integrates the bearing once.
  bool record_path_force = false;

  bool IsValid(std::string* error) const;
};

struct StepChoice {
  double step_s = 0.0;                // fine step T_out / M_f
  int steps_per_sample = 0;           // M_f
  double coarse_step_s = 0.0;         // T_out / M_c (= step_s without dual rate)
  int coarse_steps_per_sample = 0;    // M_c, also the filter grid's samples per output period
  double fine_period_fraction = 1.0;  // share of output periods integrated with the fine step
  double omega_max_rad_s = 0.0;       // fastest mode of the linearisation (contact doubled)
  double fastest_mode_hz = 0.0;
  double max_stable_step_s = 0.0;  // RK4 stability limit for that linearisation
  double transit_s = 0.0;          // 0 without a defect
  double transit_steps = 0.0;
  std::string limited_by;  // "stiffness" or "defect transit" or "requested"
  std::string warning;     // e.g. a requested step that under-resolves the defect
};

// Chooses (or checks a requested) integration step for a prepared model.
bool ChooseStep(const ModelSetup& setup, const ModelParameters<double>& params,
                const PreparedModel<double>& prepared, const SimulationOptions& options,
                StepChoice* choice, std::string* error);

template <typename T>
struct SimulationResult {
  std::vector<T> acceleration;  // sensor signal at output_fs_hz, m/s²
  double output_fs_hz = 0.0;
  StepChoice step;
  PreparedModel<T> prepared;
  // record_contact_force: −f_y, loaded balls and time (from the first output sample) at each step.
  std::vector<double> contact_force_n;
  std::vector<int> loaded_balls;
  std::vector<double> contact_force_time_s;
  // record_path_force (a transfer-path sensor): f_y, N, at each push onto the path, in order.
  std::vector<double> path_force_n;
  long rhs_evaluations = 0;
  long integration_steps = 0;
};

template <typename T>
bool Simulate(const ModelSetup& setup, const ModelParameters<T>& params,
              const SimulationOptions& options, SimulationResult<T>* result, std::string* error);

// Receives output samples (m/s², at output_fs_hz, after the transient) in order, a block at a
// time; false with a message stops the run.
using SampleSink = std::function<bool(const double* samples, size_t count, std::string* error)>;

// Simulate in double with the output samples given to `sink` as they are made, in blocks of at
// most 65536, instead of kept: result->acceleration stays empty, everything else is set as by
// Simulate, and the samples are Simulate's to the bit. The sink may already have had samples
// when the run fails (divergence: Simulate's message); the caller discards them. A sink's false
// ends the run with the sink's message (with the Dormand–Prince integrator, at its end).
bool SimulateStreaming(const ModelSetup& setup, const ModelParameters<double>& params,
                       const SimulationOptions& options, const SampleSink& sink,
                       SimulationResult<double>* result, std::string* error);

// The transfer path's signal for `params`' path modes, driven by the bearing force of an earlier
// simulation (`bearing`, run with record_path_force and the same setup, options and non-path
// parameters), filtered and decimated as Simulate does. The path is one-way (model/transfer_path.h):
// the bearing's motion does not depend on the path modes, so this is Simulate's signal without
// the bearing's integration, to the bit in double; with Jet path modes it carries their exact
// derivatives. result->acceleration, output_fs_hz and step are set (prepared and the counts are
// not). False with a message for a setup without the path, a bearing run without its recorded
// force, invalid path modes or a mode at or above Nyquist.
template <typename T>
bool ReplayPath(const SimulationResult<double>& bearing, const ModelSetup& setup,
                const ModelParameters<T>& params, const SimulationOptions& options,
                SimulationResult<T>* result, std::string* error);

// The value parts of a parameter set.
template <typename T>
ModelParameters<double> ParameterValues(const ModelParameters<T>& params);

extern template bool Simulate<double>(const ModelSetup&, const ModelParameters<double>&,
                                      const SimulationOptions&, SimulationResult<double>*,
                                      std::string*);
extern template bool Simulate<Jet>(const ModelSetup&,
                                                     const ModelParameters<Jet>&,
                                                     const SimulationOptions&,
                                                     SimulationResult<Jet>*,
                                                     std::string*);
extern template bool Simulate<Jet4>(const ModelSetup&,
                                                     const ModelParameters<Jet4>&,
                                                     const SimulationOptions&,
                                                     SimulationResult<Jet4>*,
                                                     std::string*);
extern template bool Simulate<Jet6>(const ModelSetup&,
                                                     const ModelParameters<Jet6>&,
                                                     const SimulationOptions&,
                                                     SimulationResult<Jet6>*,
                                                     std::string*);
extern template bool ReplayPath<double>(const SimulationResult<double>&, const ModelSetup&,
                                        const ModelParameters<double>&, const SimulationOptions&,
                                        SimulationResult<double>*, std::string*);
extern template bool ReplayPath<Jet>(const SimulationResult<double>&, const ModelSetup&,
                                     const ModelParameters<Jet>&, const SimulationOptions&,
                                     SimulationResult<Jet>*, std::string*);
extern template bool ReplayPath<Jet4>(const SimulationResult<double>&, const ModelSetup&,
                                     const ModelParameters<Jet4>&, const SimulationOptions&,
                                     SimulationResult<Jet4>*, std::string*);
extern template bool ReplayPath<Jet6>(const SimulationResult<double>&, const ModelSetup&,
                                     const ModelParameters<Jet6>&, const SimulationOptions&,
                                     SimulationResult<Jet6>*, std::string*);

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_SIMULATOR_H_
