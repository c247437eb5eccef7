#include "calibrate/parameters.h"

#include <sstream>

#include "base/error.h"
#include "glog/logging.h"
#include "model/scalar.h"

namespace bearingcal {
namespace {

// The model field a parameter sets (two names that share one are exclusive).
int Field(ParameterId id) {
  switch (id) {
    case ParameterId::kResonatorFrequency:
    case ParameterId::kResonatorStiffness:
      return 0;
    case ParameterId::kResonatorDampingRatio:
    case ParameterId::kResonatorDamping:
      return 1;
    case ParameterId::kContactStiffness:
    case ParameterId::kContactStiffnessScale:
      return 2;
    default:
      return 100 + static_cast<int>(id);
  }
}

}  // namespace

bool PathModeParameter(ParameterId id, int* mode, int* quantity) {
  const int i = static_cast<int>(id) - static_cast<int>(ParameterId::kPathMode1Frequency);
  if (i < 0 || i >= 3 * kMaxPathModes) return false;
  *mode = i / 3;
  *quantity = i % 3;
  return true;
}

const std::vector<ParameterInfo>& AllParameters() {
  static const std::vector<ParameterInfo> kAll = {
      {ParameterId::kResonatorFrequency, "resonator_frequency_hz", "Hz", true,
       "natural frequency of the unit resonator (m_r fixed)"},
      {ParameterId::kResonatorDampingRatio, "resonator_damping_ratio", "1", true,
       "damping ratio of the unit resonator"},
      {ParameterId::kResonatorStiffness, "resonator_stiffness", "N/m", true, "k_r"},
      {ParameterId::kResonatorMass, "resonator_mass", "kg", true, "m_r"},
      {ParameterId::kResonatorDamping, "resonator_damping", "N s/m", true, "c_r"},
      {ParameterId::kShaftStiffness, "shaft_stiffness", "N/m", true, "k_s"},
      {ParameterId::kShaftDamping, "shaft_damping", "N s/m", true, "c_s"},
      {ParameterId::kPedestalStiffness, "pedestal_stiffness", "N/m", true, "k_p"},
      {ParameterId::kPedestalDamping, "pedestal_damping", "N s/m", true, "c_p"},
      {ParameterId::kContactStiffness, "contact_stiffness", "N/m^1.5", true, "K_b"},
      {ParameterId::kContactStiffnessScale, "contact_stiffness_scale", "1", true,
       "factor on the configured K_b"},
      {ParameterId::kRadialClearance, "radial_clearance", "m", false, "radial clearance"},
      {ParameterId::kContactLossFactor, "contact_loss_factor", "1", true,
       "loss factor eta of the contact damping"},
      {ParameterId::kFrictionCoefficient, "friction_coefficient", "1", true,
       "sliding friction coefficient"},
      {ParameterId::kDefectDepth, "defect_depth", "m", true, "effective defect depth H_r"},
      {ParameterId::kRadialLoad, "radial_load", "N", true, "radial load"},
      {ParameterId::kSensorGain, "sensor_gain", "1", true,
       "factor on the simulated acceleration (not physics)"},
      {ParameterId::kPathMode1Frequency, "path_mode1_frequency_hz", "Hz", true,
       "natural frequency of transfer-path mode 1"},
      {ParameterId::kPathMode1DampingRatio, "path_mode1_damping_ratio", "1", true,
       "damping ratio of transfer-path mode 1"},
      {ParameterId::kPathMode1Mass, "path_mode1_mass_kg", "kg", true,
       "effective modal mass of transfer-path mode 1 at the sensor"},
      {ParameterId::kPathMode2Frequency, "path_mode2_frequency_hz", "Hz", true,
       "natural frequency of transfer-path mode 2"},
      {ParameterId::kPathMode2DampingRatio, "path_mode2_damping_ratio", "1", true,
       "damping ratio of transfer-path mode 2"},
      {ParameterId::kPathMode2Mass, "path_mode2_mass_kg", "kg", true,
       "effective modal mass of transfer-path mode 2 at the sensor"},
      {ParameterId::kPathMode3Frequency, "path_mode3_frequency_hz", "Hz", true,
       "natural frequency of transfer-path mode 3"},
      {ParameterId::kPathMode3DampingRatio, "path_mode3_damping_ratio", "1", true,
       "damping ratio of transfer-path mode 3"},
      {ParameterId::kPathMode3Mass, "path_mode3_mass_kg", "kg", true,
       "effective modal mass of transfer-path mode 3 at the sensor"},
      {ParameterId::kPathMode4Frequency, "path_mode4_frequency_hz", "Hz", true,
       "natural frequency of transfer-path mode 4"},
      {ParameterId::kPathMode4DampingRatio, "path_mode4_damping_ratio", "1", true,
       "damping ratio of transfer-path mode 4"},
      {ParameterId::kPathMode4Mass, "path_mode4_mass_kg", "kg", true,
       "effective modal mass of transfer-path mode 4 at the sensor"},
      {ParameterId::kPedestalMass, "pedestal_mass", "kg", true,
       "m_p, the effective mass of the pedestal (outer ring and housing)"},
      {ParameterId::kPsdBackground, "psd_background", "1", true,
       "white background of the spectrum feature, a fraction of the record's mean band power "
       "(not physics)"},
  };
  return kAll;
}

const ParameterInfo* FindParameter(const std::string& name) {
  for (const ParameterInfo& p : AllParameters()) {
    if (name == p.name) return &p;
  }
  return nullptr;
}

std::string ParameterNames() {
  std::string s;
  for (const ParameterInfo& p : AllParameters()) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

bool MakeFreeParameter(const std::string& name, double initial, double lower, double upper,
                       const std::string& where, FreeParameter* out, std::string* error) {
  const ParameterInfo* info = FindParameter(name);
  std::ostringstream m;
  m << where << ": ";
  if (info == nullptr) {
    m << "unknown parameter '" << name << "'; the calibratable parameters are "
      << ParameterNames();
    return Fail(error, m.str());
  }
  if (!std::isfinite(lower) || !std::isfinite(upper) || !(lower < upper)) {
    m << name << ": bounds [" << lower << ", " << upper
      << "] must be finite with lower < upper";
    return Fail(error, m.str());
  }
  if (!std::isfinite(initial) || initial < lower || initial > upper) {
    m << name << ": initial value " << initial << " lies outside its bounds [" << lower << ", "
      << upper << "]; move the initial value or widen the bounds";
    return Fail(error, m.str());
  }
  FreeParameter p;
  p.id = info->id;
  p.name = name;
  p.unit = info->unit;
  p.initial = initial;
  p.lower = lower;
  p.upper = upper;
  p.log_scale = info->must_be_positive && lower > 0.0;
  if (info->must_be_positive && lower < 0.0) {
    m << name << ": lower bound " << lower << " is negative, but " << name
      << " must be ≥ 0 (" << info->unit << ")";
    return Fail(error, m.str());
  }
  if (info->must_be_positive && lower == 0.0 &&
      (p.id != ParameterId::kFrictionCoefficient && p.id != ParameterId::kContactLossFactor)) {
    m << name << ": lower bound 0 is not allowed; " << name
      << " must be positive (it is solved for on a log scale), e.g. lower: " << 0.1 * initial;
    return Fail(error, m.str());
  }
  *out = p;
  return true;
}

bool SharesField(ParameterId a, ParameterId b) { return Field(a) == Field(b); }

bool CheckParameterSet(const std::vector<FreeParameter>& free, std::string* error) {
  for (size_t i = 0; i < free.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (free[i].id == free[j].id) {
        return Fail(error, "parameter '" + free[i].name + "' is listed twice");
      }
      if (Field(free[i].id) == Field(free[j].id)) {
        return Fail(error, "parameters '" + free[j].name + "' and '" + free[i].name +
                        "' set the same model field; free one of them");
      }
    }
  }
  return true;
}

double CurrentValue(ParameterId id, const ModelParameters<double>& p,
                    double contact_stiffness_base) {
  switch (id) {
    case ParameterId::kResonatorFrequency:
      return std::sqrt(p.resonator_stiffness_n_per_m / p.resonator_mass_kg) / (2.0 * M_PI);
    case ParameterId::kResonatorDampingRatio:
      return p.resonator_damping_n_s_per_m /
             (2.0 * std::sqrt(p.resonator_stiffness_n_per_m * p.resonator_mass_kg));
    case ParameterId::kResonatorStiffness:
      return p.resonator_stiffness_n_per_m;
    case ParameterId::kResonatorMass:
      return p.resonator_mass_kg;
    case ParameterId::kResonatorDamping:
      return p.resonator_damping_n_s_per_m;
    case ParameterId::kShaftStiffness:
      return p.shaft_stiffness_n_per_m;
    case ParameterId::kShaftDamping:
      return p.shaft_damping_n_s_per_m;
    case ParameterId::kPedestalStiffness:
      return p.pedestal_stiffness_n_per_m;
    case ParameterId::kPedestalMass:
      return p.pedestal_mass_kg;
    case ParameterId::kPedestalDamping:
      return p.pedestal_damping_n_s_per_m;
    case ParameterId::kContactStiffness:
      return p.contact_stiffness_n_per_m1_5;
    case ParameterId::kContactStiffnessScale:
      return p.contact_stiffness_n_per_m1_5 / contact_stiffness_base;
    case ParameterId::kRadialClearance:
      return p.radial_clearance_m;
    case ParameterId::kContactLossFactor:
      return p.contact_loss_factor;
    case ParameterId::kFrictionCoefficient:
      return p.friction_coefficient;
    case ParameterId::kDefectDepth:
      return p.defect_depth_m;
    case ParameterId::kRadialLoad:
      return p.radial_load_n;
    case ParameterId::kSensorGain:
      return 1.0;
    case ParameterId::kPsdBackground:
      return 0.0;
    default:
      break;
  }
  int mode = 0, quantity = 0;
  if (PathModeParameter(id, &mode, &quantity)) {
    const PathMode<double>& m = p.path_modes[mode];
    return quantity == 0 ? m.frequency_hz : quantity == 1 ? m.damping_ratio : m.modal_mass_kg;
  }
  return 0.0;
}

template <typename T>
void ApplyParameters(const std::vector<FreeParameter>& free, const T* values,
                     const ModelParameters<double>& base, double contact_stiffness_base,
                     ModelParameters<T>* out, T* sensor_gain) {
  using std::sqrt;
  // Invariants of the callers (a bug, not bad input): values for every free parameter, outputs.
  CHECK(values != nullptr || free.empty());
  CHECK(out != nullptr);
  CHECK(sensor_gain != nullptr);
  *out = base.Cast<T>();
  *sensor_gain = T(1.0);
  // Mass first: the frequency and damping ratio are converted with the final m_r and k_r.
  for (size_t i = 0; i < free.size(); ++i) {
    if (free[i].id == ParameterId::kResonatorMass) out->resonator_mass_kg = values[i];
  }
  for (size_t i = 0; i < free.size(); ++i) {
    const T& v = values[i];
    switch (free[i].id) {
      case ParameterId::kResonatorStiffness:
        out->resonator_stiffness_n_per_m = v;
        break;
      case ParameterId::kResonatorFrequency: {
        const T w = 2.0 * M_PI * v;
        out->resonator_stiffness_n_per_m = out->resonator_mass_kg * w * w;
        break;
      }
      default:
        break;
    }
  }
  for (size_t i = 0; i < free.size(); ++i) {
    const T& v = values[i];
    switch (free[i].id) {
      case ParameterId::kResonatorDampingRatio:
        out->resonator_damping_n_s_per_m =
            2.0 * v * sqrt(out->resonator_stiffness_n_per_m * out->resonator_mass_kg);
        break;
      case ParameterId::kResonatorDamping:
        out->resonator_damping_n_s_per_m = v;
        break;
      case ParameterId::kShaftStiffness:
        out->shaft_stiffness_n_per_m = v;
        break;
      case ParameterId::kShaftDamping:
        out->shaft_damping_n_s_per_m = v;
        break;
      case ParameterId::kPedestalStiffness:
        out->pedestal_stiffness_n_per_m = v;
        break;
      case ParameterId::kPedestalMass:
        out->pedestal_mass_kg = v;
        break;
      case ParameterId::kPedestalDamping:
        out->pedestal_damping_n_s_per_m = v;
        break;
      case ParameterId::kContactStiffness:
        out->contact_stiffness_n_per_m1_5 = v;
        break;
      case ParameterId::kContactStiffnessScale:
        out->contact_stiffness_n_per_m1_5 = contact_stiffness_base * v;
        break;
      case ParameterId::kRadialClearance:
        out->radial_clearance_m = v;
        break;
      case ParameterId::kContactLossFactor:
        out->contact_loss_factor = v;
        break;
      case ParameterId::kFrictionCoefficient:
        out->friction_coefficient = v;
        break;
      case ParameterId::kDefectDepth:
        out->defect_depth_m = v;
        break;
      case ParameterId::kRadialLoad:
        out->radial_load_n = v;
        break;
      case ParameterId::kSensorGain:
        *sensor_gain = v;
        break;
      case ParameterId::kPsdBackground:
        break;  // a feature's, not the model's (RecordEvaluator)
      default: {
        int mode = 0, quantity = 0;
        if (PathModeParameter(free[i].id, &mode, &quantity)) {
          PathMode<T>& m = out->path_modes[mode];
          (quantity == 0 ? m.frequency_hz : quantity == 1 ? m.damping_ratio : m.modal_mass_kg) = v;
        }
        break;
      }
    }
  }
}

template void ApplyParameters<double>(const std::vector<FreeParameter>&, const double*,
                                      const ModelParameters<double>&, double,
                                      ModelParameters<double>*, double*);
template void ApplyParameters<Jet>(const std::vector<FreeParameter>&,
                                                     const Jet*,
                                                     const ModelParameters<double>&, double,
                                                     ModelParameters<Jet>*,
                                                     Jet*);
template void ApplyParameters<Jet4>(const std::vector<FreeParameter>&,
                                                     const Jet4*,
                                                     const ModelParameters<double>&, double,
                                                     ModelParameters<Jet4>*,
                                                     Jet4*);
template void ApplyParameters<Jet6>(const std::vector<FreeParameter>&,
                                                     const Jet6*,
                                                     const ModelParameters<double>&, double,
                                                     ModelParameters<Jet6>*,
                                                     Jet6*);

}  // namespace bearingcal
