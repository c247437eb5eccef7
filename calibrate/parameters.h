// The calibratable parameters of the model: their names, units, the solver's scaling, and how a
// vector of solver variables becomes a ModelParameters<T>.
//
// Names (the run config's `calibration.parameters[].name`), units, and the model field each sets:
//   resonator_frequency_hz   Hz      f_r = √(k_r/m_r)/2π, m_r fixed: k_r = m_r (2π f_r)²
//   resonator_damping_ratio  –       ζ_r = c_r/(2√(k_r m_r)): c_r = 2 ζ_r √(k_r m_r)
//   resonator_stiffness      N/m     k_r directly (with m_r free too, only k_r/m_r is identified)
//   resonator_mass           kg      m_r
//   resonator_damping        N·s/m   c_r directly
//   shaft_stiffness          N/m     k_s            shaft_damping       N·s/m   c_s
//   pedestal_stiffness       N/m     k_p            pedestal_damping    N·s/m   c_p
//   contact_stiffness        N/m^1.5 K_b            contact_stiffness_scale  –   K_b = s·K_b(config)
//   radial_clearance         m       c_r of the clearance (may be ≤ 0: preload)
//   contact_loss_factor      –       η of the loss-factor contact damping
//   friction_coefficient     –       μ of the sliding friction
//   defect_depth             m       H_r, the effective depth a ball drops into the defect
//   radial_load              N       the load of LoadMode (bearing load or shaft force)
//   sensor_gain              –       a factor on the simulated acceleration (not physics: the
//                                    report says so when it is freed)
//   path_mode<k>_frequency_hz Hz     f_k of transfer-path mode k = 1…4 (sensor output: path)
//   path_mode<k>_damping_ratio –     ζ_k of that mode
//   path_mode<k>_mass_kg     kg      m_k, its effective modal mass at the sensor
//   pedestal_mass            kg      m_p, the pedestal's (outer ring and housing) effective mass
//   psd_background           –       a white measurement background in the spectrum feature's
//                                    simulated bands, as a fraction of the record's mean band
//                                    power (not physics; nominal 0; needs psd_bands)
// When both resonator_frequency_hz and resonator_stiffness (or damping ratio and damping) are
// free, the configuration is refused: they set the same field.
//
// Scaling. Every parameter that must be positive is solved for as z = ln(value) with bounds
// [ln lower, ln upper]: steps are relative, and a parameter spanning decades is as easy as one
// spanning a factor of two. radial_clearance (and friction_coefficient, contact_loss_factor when
// their lower bound is 0) are solved for linearly as z = value/scale, scale = upper − lower.
#ifndef BEARINGCAL_CALIBRATE_PARAMETERS_H_
#define BEARINGCAL_CALIBRATE_PARAMETERS_H_

#include <cmath>
#include <string>
#include <vector>

#include "model/dynamics.h"
#include "model/scalar.h"

namespace bearingcal {

enum class ParameterId {
  kResonatorFrequency,
  kResonatorDampingRatio,
  kResonatorStiffness,
  kResonatorMass,
  kResonatorDamping,
  kShaftStiffness,
  kShaftDamping,
  kPedestalStiffness,
  kPedestalDamping,
  kContactStiffness,
  kContactStiffnessScale,
  kRadialClearance,
  kContactLossFactor,
  kFrictionCoefficient,
  kDefectDepth,
  kRadialLoad,
  kSensorGain,
  // The modes of the transfer path (sensor output: path; model/transfer_path.h), in this order.
  kPathMode1Frequency,
  kPathMode1DampingRatio,
  kPathMode1Mass,
  kPathMode2Frequency,
  kPathMode2DampingRatio,
  kPathMode2Mass,
  kPathMode3Frequency,
  kPathMode3DampingRatio,
  kPathMode3Mass,
  kPathMode4Frequency,
  kPathMode4DampingRatio,
  kPathMode4Mass,
  kPedestalMass,
  kPsdBackground,
};

// For a path-mode parameter: its mode (0-based) and quantity (0 frequency, 1 damping ratio,
// 2 modal mass); false for the others.
bool PathModeParameter(ParameterId id, int* mode, int* quantity);

struct ParameterInfo {
  ParameterId id;
  const char* name;
  const char* unit;
  bool must_be_positive;  // log-scaled when the bounds are positive
  const char* description;
};

// Every parameter, in the order above.
const std::vector<ParameterInfo>& AllParameters();
// nullptr for an unknown name.
const ParameterInfo* FindParameter(const std::string& name);
// "resonator_frequency_hz, resonator_damping_ratio, …" for messages.
std::string ParameterNames();

// One free parameter of a calibration, in physical units.
struct FreeParameter {
  ParameterId id = ParameterId::kResonatorFrequency;
  std::string name, unit;
  double initial = 0, lower = 0, upper = 0;
  bool log_scale = true;
  // A prior (docs/model.md §12.4), Gaussian in the solver variable z: for a log-scaled parameter a
  // log-normal of median prior_center and factor e^prior_z_sd (one standard deviation), for a
  // linear one a normal of mean prior_center and sd prior_z_sd·(upper − lower). The calibration
  // adds (z − ToSolver(prior_center))/prior_z_sd to its residuals: a MAP estimate.
  bool has_prior = false;
  double prior_center = 0, prior_z_sd = 0;
  // The mechanism the gap attribution counts it under (calibrate/gap_attribution.h: one of
  // MechanismNames()); empty: MechanismOf(id).
  std::string mechanism;

  double PriorZ() const { return ToSolver(prior_center); }

  double ToSolver(double value) const {
    return log_scale ? std::log(value) : value / (upper - lower);
  }
  double FromSolver(double z) const { return log_scale ? std::exp(z) : z * (upper - lower); }
  // d value / d z at z.
  double Derivative(double z) const { return log_scale ? std::exp(z) : (upper - lower); }
  double SolverLower() const { return ToSolver(lower); }
  double SolverUpper() const { return ToSolver(upper); }
};

// Makes a FreeParameter from its name and physical values; false with a message naming `where`
// (e.g. "calib.yaml: calibration.parameters[2]") if the name is unknown (with the list), the
// bounds are not finite or not lower < upper, the initial value lies outside them, or a
// positive parameter has a bound ≤ 0.
bool MakeFreeParameter(const std::string& name, double initial, double lower, double upper,
                       const std::string& where, FreeParameter* out, std::string* error);
// Whether two parameters set the same model field (resonator_frequency_hz and resonator_stiffness,
// resonator_damping_ratio and resonator_damping, contact_stiffness and its scale).
bool SharesField(ParameterId a, ParameterId b);
// False if two parameters set the same model field (see the header comment) or one is given twice.
bool CheckParameterSet(const std::vector<FreeParameter>& free, std::string* error);

// The value a parameter has in `p` (the config's value when it is not free).
double CurrentValue(ParameterId id, const ModelParameters<double>& p, double contact_stiffness_base);

// Sets the free parameters' fields of *out (a copy of `base` cast to T) from the physical values
// `values` (one per free parameter). *sensor_gain is 1 unless sensor_gain is free.
// contact_stiffness_base: the K_b that contact_stiffness_scale multiplies.
template <typename T>
void ApplyParameters(const std::vector<FreeParameter>& free, const T* values,
                     const ModelParameters<double>& base, double contact_stiffness_base,
                     ModelParameters<T>* out, T* sensor_gain);

extern template void ApplyParameters<double>(const std::vector<FreeParameter>&, const double*,
                                             const ModelParameters<double>&, double,
                                             ModelParameters<double>*, double*);
extern template void ApplyParameters<Jet>(
    const std::vector<FreeParameter>&, const Jet*,
    const ModelParameters<double>&, double, ModelParameters<Jet>*,
    Jet*);
extern template void ApplyParameters<Jet4>(
    const std::vector<FreeParameter>&, const Jet4*,
    const ModelParameters<double>&, double, ModelParameters<Jet4>*,
    Jet4*);
extern template void ApplyParameters<Jet6>(
    const std::vector<FreeParameter>&, const Jet6*,
    const ModelParameters<double>&, double, ModelParameters<Jet6>*,
    Jet6*);

}  // namespace bearingcal

#endif  // BEARINGCAL_CALIBRATE_PARAMETERS_H_
