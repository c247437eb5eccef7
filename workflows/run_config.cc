#include "workflows/run_config.h"

#include <cmath>
#include <filesystem>
#include <algorithm>
#include <limits>
#include <sstream>

#include "base/strings.h"
#include "data/yaml_config.h"
#include "model/contact.h"
#include "model/defect.h"

namespace bearingcal {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

#ifndef BEARINGCAL_CONFIG_DIR
#define BEARINGCAL_CONFIG_DIR "configs"
#endif

// The spelling of a length key actually present (clearance_um, ...), for messages.
std::string LengthKey(const YamlMap& m, const std::string& stem) {
  for (const char* unit : {"_m", "_mm", "_um", "_in"}) {
    if (m.Has(stem + unit)) return stem + unit;
  }
  return "";
}

// "FILE:LINE:COL: key 'a.b' ..." for a cross-field problem found after the key was read.
std::string At(const YamlMap& m, const std::string& key) {
  return m.Where(key) + ": key '" + m.FullKey(key) + "'";
}

void ReadBearing(YamlMap& m, BearingGeometry* g, ConfigErrors* errors) {
  *g = BearingGeometry();
  m.Get("name", &g->name, errors, true, "e.g. name: SKF 6205-2RS JEM");
  if (m.Get("balls", &g->num_balls, errors, true,
            "the number of rolling elements, e.g. balls: 9") &&
      (g->num_balls < 3 || g->num_balls > kMaxBalls)) {
    errors->Add(m.Where("balls") + ": key '" + m.FullKey("balls") +
                "' = " + std::to_string(g->num_balls) + " is unphysical: give 3 to " +
                std::to_string(kMaxBalls) + " balls");
  }
  m.GetLength("ball_diameter", &g->ball_diameter_m, 0.0, 0.5, true, errors, true,
              "e.g. ball_diameter_in: 0.3126");
  m.GetLength("pitch_diameter", &g->pitch_diameter_m, 0.0, 5.0, true, errors, true,
              "e.g. pitch_diameter_in: 1.537");
  double angle_deg = 0.0;
  if (m.GetInRange("contact_angle_deg", &angle_deg, 0.0, 45.0, false, "deg", errors, false)) {
    g->contact_angle_rad = angle_deg * kDegToRad;
  }
  m.GetInRange("inner_conformity", &g->inner_conformity, 0.5, 0.99, true, "", errors, false,
               "groove radius / ball diameter, typically 0.515-0.53");
  m.GetInRange("outer_conformity", &g->outer_conformity, 0.5, 0.99, true, "", errors, false,
               "groove radius / ball diameter, typically 0.515-0.53");
  double e = g->ball_material.youngs_modulus_pa;
  double nu = g->ball_material.poisson_ratio;
  m.GetInRange("youngs_modulus_pa", &e, 0.0, 1e13, true, "Pa", errors, false);
  m.GetInRange("poisson_ratio", &nu, 0.0, 0.49, false, "", errors, false);
  g->ball_material = {e, nu};
  g->race_material = {e, nu};
  m.CheckUnknownKeys(errors);
  if (errors->empty()) {
    std::string why;
    if (!g->IsValid(&why)) errors->Add(m.Where() + ": bearing '" + g->name + "': " + why);
  }
}

// A bearing or rig: a path to a file, or an inline map.
bool OpenPart(YamlMap& top, const std::string& key, YamlMap* part, std::string* part_path,
              ConfigErrors* errors) {
  if (!top.Has(key)) {
    errors->Add(top.Where() + ": missing required key '" + key + "' (a path such as " + key +
                ": ../" + key + "s/<name>.yaml, or an inline map)");
    return false;
  }
  std::string path;
  YamlMap probe;
  ConfigErrors quiet;
  if (top.GetMap(key, &probe, &quiet, true)) {
    *part = probe;
    part_path->clear();
    return true;
  }
  if (!top.GetPath(key, &path, errors, true)) return false;
  std::error_code ec;
  if (std::filesystem::weakly_canonical(path, ec) ==
      std::filesystem::weakly_canonical(top.file(), ec)) {
    errors->Add(top.Where(key) + ": " + key + ": names this run config itself (an include "
                "cycle); name a " + key + " file, e.g. " + key + ": ../" + key + "s/<name>.yaml");
    return false;
  }
  std::string why;
  if (!YamlMap::LoadFile(path, part, &why)) {
    errors->Add(top.Where(key) + ": " + key + " file cannot be used: " + why);
    return false;
  }
  // Includes are one level deep: a bearing or rig file includes nothing, so a chain of run
  // configs (a cycle among them included) is refused here as the wrong kind of file.
  for (const char* run_key : {"bearing", "rig", "operating", "model"}) {
    if (part->Has(run_key)) {
      errors->Add(top.Where(key) + ": " + key + " file '" + path + "' is a run or calibration " +
                  "config (it has '" + run_key + ":'), not a " + key + " file; includes are " +
                  "one level deep");
      return false;
    }
  }
  *part_path = path;
  return true;
}

void ReadRig(YamlMap& rig, RunConfig* c, ConfigErrors* errors) {
  ModelParameters<double>& p = c->params;
  rig.Get("name", &c->rig_name, errors, false);
  YamlMap shaft, pedestal, resonator;
  if (rig.GetMap("shaft", &shaft, errors, true)) {
    shaft.GetInRange("mass_kg", &p.shaft_mass_kg, 0.0, 1e5, true, "kg", errors, true);
    shaft.GetInRange("stiffness_n_per_m", &p.shaft_stiffness_n_per_m, 0.0, 1e13, true, "N/m",
                     errors, true);
    shaft.GetInRange("damping_n_s_per_m", &p.shaft_damping_n_s_per_m, 0.0, 1e9, false, "N s/m",
                     errors, true);
    shaft.CheckUnknownKeys(errors);
  }
  if (rig.GetMap("pedestal", &pedestal, errors, true)) {
    pedestal.GetInRange("mass_kg", &p.pedestal_mass_kg, 0.0, 1e5, true, "kg", errors, true);
    pedestal.GetInRange("stiffness_n_per_m", &p.pedestal_stiffness_n_per_m, 0.0, 1e13, true, "N/m",
                        errors, true);
    pedestal.GetInRange("damping_n_s_per_m", &p.pedestal_damping_n_s_per_m, 0.0, 1e9, false,
                        "N s/m", errors, true);
    pedestal.CheckUnknownKeys(errors);
  }
  if (rig.GetMap("resonator", &resonator, errors, true)) {
    resonator.GetInRange("mass_kg", &p.resonator_mass_kg, 0.0, 1e4, true, "kg", errors, true);
    const bool by_frequency = resonator.Has("frequency_hz") || resonator.Has("damping_ratio");
    const bool by_constants =
        resonator.Has("stiffness_n_per_m") || resonator.Has("damping_n_s_per_m");
    if (by_frequency && by_constants) {
      errors->Add(resonator.Where() +
                  ": give the resonator either as frequency_hz + "
                  "damping_ratio or as stiffness_n_per_m + damping_n_s_per_m, not both");
    } else if (by_constants) {
      resonator.GetInRange("stiffness_n_per_m", &p.resonator_stiffness_n_per_m, 0.0, 1e14, true,
                           "N/m", errors, true);
      resonator.GetInRange("damping_n_s_per_m", &p.resonator_damping_n_s_per_m, 0.0, 1e9, false,
                           "N s/m", errors, true);
    } else {
      double f_hz = 0.0, zeta = 0.0;
      const bool f_ok = resonator.GetInRange("frequency_hz", &f_hz, 0.0, 1e6, true, "Hz", errors,
                                             true, "e.g. frequency_hz: 3300");
      const bool z_ok = resonator.GetInRange("damping_ratio", &zeta, 0.0, 2.0, false, "", errors,
                                             true, "e.g. damping_ratio: 0.05");
      if (f_ok && z_ok) {
        const double k = p.resonator_mass_kg * std::pow(2.0 * kPi * f_hz, 2);
        p.resonator_stiffness_n_per_m = k;
        p.resonator_damping_n_s_per_m = 2.0 * zeta * std::sqrt(k * p.resonator_mass_kg);
      }
    }
    resonator.CheckUnknownKeys(errors);
  }
  rig.CheckUnknownKeys(errors);
}

// operating:
void ReadOperating(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap op;
  if (top.GetMap("operating", &op, errors, true)) {
    op.GetInRange("speed_rpm", &s.shaft_rpm, 0.0, 1e5, true, "rpm", errors, true,
                  "e.g. speed_rpm: 1772");
    const bool bearing = op.Has("bearing_load_n");
    const bool shaft = op.Has("shaft_force_n");
    if (bearing && shaft) {
      errors->Add(op.Where("shaft_force_n") +
                  ": give bearing_load_n (the load the bearing carries) or shaft_force_n (the "
                  "force on the shaft), not both");
      double unused = 0.0;
      op.Get("bearing_load_n", &unused, nullptr, false);
      op.Get("shaft_force_n", &unused, nullptr, false);
    } else if (shaft) {
      s.load_mode = LoadMode::kShaftForce;
      op.GetInRange("shaft_force_n", &p.radial_load_n, 0.0, 1e7, false, "N", errors, true);
    } else {
      s.load_mode = LoadMode::kBearingLoad;
      op.GetInRange("bearing_load_n", &p.radial_load_n, 0.0, 1e7, false, "N", errors, true,
                    "the radial load the bearing carries at static equilibrium, e.g. "
                    "bearing_load_n: 500 (or shaft_force_n)");
    }
    op.Get("gravity", &s.gravity, errors, false);
    op.CheckUnknownKeys(errors);
  }
}

// lubricant:
void ReadLubricant(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap lub;
  if (top.GetMap("lubricant", &lub, errors, false)) {
    lub.GetInRange("viscosity_pa_s", &s.lubricant.viscosity_pa_s, 0.0, 100.0, true, "Pa s", errors,
                   true);
    lub.GetInRange("pressure_viscosity_m2_per_n", &s.lubricant.pressure_viscosity_m2_per_n, 0.0,
                   1e-6, true, "m^2/N", errors, true);
    lub.CheckUnknownKeys(errors);
  }
}

// film:
void ReadFilm(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap film;
  if (top.GetMap("film", &film, errors, false)) {
    std::string model = "reference_load", formula = "minimum";
    film.GetChoice("model", {"off", "reference_load", "exact"}, &model, errors, false);
    film.GetChoice("formula", {"minimum", "central"}, &formula, errors, false);
    s.film_model = model == "off"
                       ? FilmModel::kOff
                       : (model == "exact" ? FilmModel::kExact : FilmModel::kReferenceLoad);
    s.film_formula = formula == "central" ? FilmFormula::kCentral : FilmFormula::kMinimum;
    film.GetInRange("entrainment_speed_m_s", &s.entrainment_speed_m_s, 0.0, 200.0, true, "m/s",
                    errors, false, "omit it for the kinematic value");
    film.CheckUnknownKeys(errors);
  }
}

// defect:
void ReadDefect(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap defect;
  if (top.GetMap("defect", &defect, errors, false)) {
    std::string location = "none", profile = "sine_entry";
    defect.GetChoice("location", {"none", "outer_race", "inner_race", "ball"}, &location, errors,
                     true);
    s.defect.location = location == "outer_race"   ? DefectLocation::kOuterRace
                        : location == "inner_race" ? DefectLocation::kInnerRace
                        : location == "ball"       ? DefectLocation::kBall
                                                   : DefectLocation::kNone;
    const bool needed = s.defect.location != DefectLocation::kNone;
    defect.GetChoice("profile", {"rectangular", "half_sine", "sine_entry", "edm_pit"}, &profile,
                     errors, false,
                     "sine_entry (the paper's), rectangular, half_sine, or edm_pit (the ball "
                     "centre's path over a rectangular pit, docs/model.md §12.5)");
    s.defect.profile = profile == "rectangular" ? DefectProfile::kRectangular
                       : profile == "half_sine" ? DefectProfile::kHalfSine
                       : profile == "edm_pit"   ? DefectProfile::kEdmPit
                                                : DefectProfile::kSineEntryFlatExit;
    const bool length_ok =
        defect.GetLength("length", &s.defect.length_m, 0.0, 0.1, true, errors, needed,
                         "the circumferential size, e.g. length_in: 0.007");
    defect.GetLength("depth", &s.defect.depth_m, 0.0, 0.05, true, errors, false);
    double angle_deg = 270.0;
    if (defect.GetInRange("angle_deg", &angle_deg, -360.0, 360.0, false, "deg", errors, false)) {
      s.defect.angle_rad = angle_deg * kDegToRad;
    } else if (s.defect.location == DefectLocation::kBall ||
               s.defect.location == DefectLocation::kInnerRace) {
      s.defect.angle_rad = s.defect.location == DefectLocation::kBall ? 0.0 : 1.5 * kPi;
    }
    defect.GetInRange("entry_fraction", &s.defect.entry_fraction, 0.0, 0.5, true, "", errors,
                      false);
    defect.Get("race_curvature", &s.defect.race_curvature, errors, false);
    double depth_m = 0.0;
    if (defect.GetLength("effective_depth", &depth_m, 0.0, 0.01, false, errors, false)) {
      p.defect_depth_m = depth_m;
      c->defect_depth_from_geometry = false;
    }
    if (needed && length_ok && s.geometry.IsValid(nullptr)) {
      std::string why;
      if (!s.defect.IsValid(s.geometry, &why)) {
        errors->Add(At(defect, LengthKey(defect, "length")) + ": " + why);
      }
    }
    defect.CheckUnknownKeys(errors);
  }
}

// contact:
void ReadContact(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap contact;
  if (top.GetMap("contact", &contact, errors, false)) {
    if (contact.GetInRange("stiffness_n_per_m1_5", &p.contact_stiffness_n_per_m1_5, 0.0, 1e13, true,
                           "N/m^1.5", errors, false)) {
      c->contact_stiffness_from_geometry = false;
    }
    if (contact.GetLength("clearance", &p.radial_clearance_m, 0.0, 1e-3, false, errors, false) &&
        p.radial_clearance_m >= 0.5 * ball_d) {
      std::ostringstream m;
      m << At(contact, LengthKey(contact, "clearance")) << ": radial clearance "
        << p.radial_clearance_m * 1e6 << " um is larger than the ball radius ("
        << 0.5 * ball_d * 1e3 << " mm): use the gap between ball and races, typically 0-20 um";
      errors->Add(m.str());
    }
    contact.GetInRange("loss_factor", &p.contact_loss_factor, 0.0, 2.0, false, "", errors, false);
    std::string excitation = "bpfo";
    contact.GetChoice("damping_excitation", {"bpfo", "shaft"}, &excitation, errors, false);
    if (excitation == "shaft") s.damping_excitation_rad_s = ShaftAngularSpeed(s.shaft_rpm);
    contact.GetInRange("friction_coefficient", &p.friction_coefficient, 0.0, 0.5, false, "", errors,
                       false);
    contact.Get("load_zone_mask", &s.load_zone_mask, errors, false);
    contact.CheckUnknownKeys(errors);
  }
}

// slip:
void ReadSlip(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap slip;
  if (top.GetMap("slip", &slip, errors, false)) {
    slip.GetInRange("jitter_rad", &s.slip_jitter_rad, 0.0, 0.2, false, "rad", errors, false,
                    "typically 0.01-0.02 rad (1-2 % slip)");
    double slip_percent = 0.0, sd_percent = 0.0;
    if (slip.GetInRange("cage_slip_percent", &slip_percent, -5.0, 20.0, true, "%", errors, false,
                        "the mean slip of the cage: 0.3 lowers BPFO by 0.3 %")) {
      s.cage_slip = 0.01 * slip_percent;
    }
    if (slip.GetInRange("cage_speed_sd_percent", &sd_percent, 0.0, 10.0, false, "%", errors,
                        false, "the spread of the cage speed about its mean, typically 0.5-2")) {
      s.cage_speed_sd = 0.01 * sd_percent;
    }
    slip.GetInRange("cage_speed_correlation_s", &s.cage_speed_correlation_s, 1e-3, 100.0, false,
                    "s", errors, false, "how long the cage speed stays off its mean, e.g. 0.1");
    int seed = 1;
    if (slip.Get("seed", &seed, errors, false)) {
      if (seed < 0) {
        errors->Add(At(slip, "seed") + " = " + std::to_string(seed) +
                    " must be a non-negative integer");
      } else {
        s.seed = static_cast<uint64_t>(seed);
      }
    }
    slip.CheckUnknownKeys(errors);
  }
}

// sensor:
void ReadSensor(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap sensor;
  if (top.GetMap("sensor", &sensor, errors, false)) {
    std::string output = "resonator", unit = "m_s2";
    sensor.GetChoice("output", {"resonator", "pedestal", "path"}, &output, errors, false,
                     "resonator (the paper's unit resonator), pedestal, or path (the modes of "
                     "path_modes driven by the bearing force)");
    sensor.GetChoice("unit", {"m_s2", "g"}, &unit, errors, false);
    s.sensor = output == "pedestal" ? SensorOutput::kPedestalAcceleration
               : output == "path"   ? SensorOutput::kTransferPath
                                    : SensorOutput::kResonatorAcceleration;
    c->output_in_g = unit == "g";
    std::vector<YamlMap> modes;
    const bool listed = sensor.GetMapList("path_modes", &modes, errors, false) || !modes.empty();
    if (s.sensor == SensorOutput::kTransferPath) {
      if (modes.empty() || static_cast<int>(modes.size()) > kMaxPathModes) {
        errors->Add(At(sensor, listed ? "path_modes" : "output") + ": output: path needs 1 to " +
                    std::to_string(kMaxPathModes) + " path_modes (got " +
                    std::to_string(modes.size()) +
                    "), e.g. path_modes: [{frequency_hz: 2850, damping_ratio: 0.02, "
                    "modal_mass_kg: 1.0}]");
      }
    } else if (!modes.empty()) {
      errors->Add(At(sensor, "path_modes") + ": path_modes apply to output: path only (the " +
                  output + " sensor reads the 5-DOF model directly); set output: path or remove them");
    }
    for (size_t k = 0; k < modes.size() && static_cast<int>(k) < kMaxPathModes; ++k) {
      PathMode<double>& m = p.path_modes[k];
      modes[k].GetInRange("frequency_hz", &m.frequency_hz, 1.0, 1e6, true, "Hz", errors, true,
                          "the mode's natural frequency, below the output's Nyquist frequency");
      modes[k].GetInRange("damping_ratio", &m.damping_ratio, 0.0, 0.5, true, "", errors, true,
                          "structural modes: 0.002-0.1");
      modes[k].GetInRange("modal_mass_kg", &m.modal_mass_kg, 0.0, 1e4, true, "kg", errors, true,
                          "the effective modal mass at the sensor");
      // The sign of the modal constant (docs/model.md §12.1): +1 for every mode of a point FRF;
      // a transfer FRF's modes may take either, and opposite signs cancel above the modes.
      int sign = 1;
      if (modes[k].Get("sign", &sign, errors, false,
                       "+1 or -1, the sign of the mode's modal constant (default +1)")) {
        if (sign != 1 && sign != -1) {
          errors->Add(At(modes[k], "sign") + " = " + std::to_string(sign) +
                      " must be +1 or -1 (the sign of the mode's modal constant: +1 for a point "
                      "FRF, either for a transfer FRF); e.g. sign: -1, or remove it for +1");
        } else {
          m.sign = sign;
        }
      }
      modes[k].CheckUnknownKeys(errors);
    }
    if (s.sensor == SensorOutput::kTransferPath) {
      s.path_modes = std::min(static_cast<int>(modes.size()), kMaxPathModes);
    }
    sensor.CheckUnknownKeys(errors);
  }
}

// simulation:
void ReadSimulation(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  [[maybe_unused]] ModelSetup& s = c->setup;
  [[maybe_unused]] ModelParameters<double>& p = c->params;
  [[maybe_unused]] const double ball_d = s.geometry.ball_diameter_m > 0.0 ? s.geometry.ball_diameter_m : kInf;
  YamlMap sim;
  SimulationOptions& o = c->simulation;
  if (top.GetMap("simulation", &sim, errors, false)) {
    sim.GetInRange("output_fs_hz", &o.output_fs_hz, 100.0, 1e6, false, "Hz", errors, false);
    sim.GetInRange("duration_s", &o.duration_s, 0.0, 3600.0, true, "s", errors, false);
    sim.GetInRange("transient_s", &o.transient_s, 0.0, 60.0, false, "s", errors, false);
    if (sim.GetInRange("step_s", &o.step_s, 0.0, 1.0, false, "s", errors, false,
                       "0 chooses the step; otherwise 1/(output_fs_hz * M)") &&
        o.step_s > 0.0) {
      // The step must divide the output period: 1/(f_out·M) with M ≥ 2.
      const double ratio = 1.0 / (o.output_fs_hz * o.step_s);
      const long m = std::lround(ratio);
      if (m < 1 || std::fabs(ratio - m) > 1e-6 * ratio) {
        std::ostringstream msg;
        msg.precision(12);
        const long m_lo =
            std::max(2L, static_cast<long>(std::ceil(ratio)));  // M = 1 is refused later
        msg << At(sim, "step_s") << " = " << o.step_s << " s must divide the output period 1/"
            << o.output_fs_hz << " Hz into M steps: use 1/(" << o.output_fs_hz << "·M) s, e.g. "
            << 1.0 / (o.output_fs_hz * m_lo) << " (M = " << m_lo << "), or 0 to choose it";
        errors->Add(msg.str());
      }
    }
    sim.GetInRange("max_h_omega", &o.max_h_omega, 0.0, 2.8, true, "", errors, false);
    if (sim.Get("min_transit_steps", &o.min_transit_steps, errors, false) &&
        o.min_transit_steps < 1) {
      errors->Add(At(sim, "min_transit_steps") + " must be at least 1 (default 20)");
    }
    sim.Get("dual_rate", &o.dual_rate, errors, false);
    std::string integrator = "rk4";
    sim.GetChoice("integrator", {"rk4", "dormand_prince"}, &integrator, errors, false);
    o.integrator =
        integrator == "dormand_prince" ? IntegratorKind::kDormandPrince : IntegratorKind::kRk4;
    sim.CheckUnknownKeys(errors);
  }
}

// Each path mode below the output's Nyquist frequency (the simulator refuses it too).
void CheckPathModesAgainstOutput(YamlMap& top, const RunConfig& c, ConfigErrors* errors) {
  if (c.setup.sensor != SensorOutput::kTransferPath) return;
  YamlMap sensor;
  std::vector<YamlMap> modes;
  if (!top.GetMap("sensor", &sensor, nullptr, false) ||
      !sensor.GetMapList("path_modes", &modes, nullptr, false)) {
    return;
  }
  const SimulationOptions& o = c.simulation;
  const double nyquist_hz = 0.5 * o.output_fs_hz;
  for (int k = 0; k < c.setup.path_modes && k < static_cast<int>(modes.size()); ++k) {
    const double f = c.params.path_modes[k].frequency_hz;
    if (!(f < nyquist_hz)) {
      errors->Add(At(modes[k], "frequency_hz") + " = " + Fixed(f, 0) +
                  " Hz lies at or above the Nyquist frequency " + Fixed(nyquist_hz, 0) +
                  " Hz of the " + Fixed(o.output_fs_hz, 0) +
                  " Hz output; lower it or raise simulation.output_fs_hz");
    }
  }
}

// A run config's sections after its bearing and rig, in the order of their messages.
void ReadRun(YamlMap& top, RunConfig* c, ConfigErrors* errors) {
  ReadOperating(top, c, errors);
  ReadLubricant(top, c, errors);
  ReadFilm(top, c, errors);
  ReadDefect(top, c, errors);
  ReadContact(top, c, errors);
  ReadSlip(top, c, errors);
  ReadSensor(top, c, errors);
  ReadSimulation(top, c, errors);
  CheckPathModesAgainstOutput(top, *c, errors);
}

}  // namespace

std::string DefaultConfigDir() { return BEARINGCAL_CONFIG_DIR; }

bool LoadBearingFile(const std::string& path, BearingGeometry* geometry, std::string* error) {
  YamlMap m;
  if (!YamlMap::LoadFile(path, &m, error)) return false;
  ConfigErrors errors;
  ReadBearing(m, geometry, &errors);
  if (!errors.empty()) {
    if (error) *error = errors.ToString();
    return false;
  }
  return true;
}

bool LoadRigFile(const std::string& path, RunConfig* config, std::string* error) {
  YamlMap m;
  if (!YamlMap::LoadFile(path, &m, error)) return false;
  ConfigErrors errors;
  ReadRig(m, config, &errors);
  if (!errors.empty()) {
    if (error) *error = errors.ToString();
    return false;
  }
  return true;
}

bool LoadRunConfig(const std::string& path, RunConfig* config, std::string* error) {
  *config = RunConfig();
  config->path = path;
  YamlMap top;
  if (!YamlMap::LoadFile(path, &top, error)) return false;
  ConfigErrors errors;
  YamlMap bearing, rig;
  if (OpenPart(top, "bearing", &bearing, &config->bearing_path, &errors)) {
    ReadBearing(bearing, &config->setup.geometry, &errors);
  }
  if (OpenPart(top, "rig", &rig, &config->rig_path, &errors)) {
    ReadRig(rig, config, &errors);
  }
  ReadRun(top, config, &errors);
  top.CheckUnknownKeys(&errors);
  if (!errors.empty()) {
    if (error) *error = errors.ToString();
    return false;
  }
  // Derived defaults, stated in docs/configs.md.
  if (config->contact_stiffness_from_geometry) {
    config->params.contact_stiffness_n_per_m1_5 =
        ComputeContactStiffness(config->setup.geometry).combined_n_per_m1_5;
  }
  if (config->defect_depth_from_geometry) {
    config->params.defect_depth_m =
        config->setup.defect.location == DefectLocation::kNone
            ? 0.0
            : ComputeDefectGeometry(config->setup.defect, config->setup.geometry).effective_depth_m;
  }
  std::string why;
  if (!config->setup.IsValid(&why) || !config->params.IsValid(&why) ||
      !config->simulation.IsValid(&why)) {
    if (error) *error = path + ": " + why;
    return false;
  }
  return true;
}

}  // namespace bearingcal
