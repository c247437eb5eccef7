#include "workflows/calibration_config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/error.h"
#include "calibrate/gap_attribution.h"
#include "base/strings.h"
#include "data/file_util.h"
#include "data/recording.h"
#include "data/yaml_config.h"

namespace bearingcal {

namespace {

// model: the run config, with its bearing and rig (not this file itself, not a calibration
// config).
void ReadModel(YamlMap& top, const std::string& path, CalibrationConfig* config,
               ConfigErrors& errors) {
  std::string model_path;
  std::error_code ec;
  YamlMap model_top;
  std::string ignored;
  if (!top.GetPath("model", &model_path, &errors, true)) {
  } else if (std::filesystem::weakly_canonical(model_path, ec) ==
                 std::filesystem::weakly_canonical(path, ec)) {
    errors.Add(top.Where("model") + ": model: names this calibration config itself (an "
               "include cycle); name a run config, e.g. model: ../runs/cwru_131_outer_007.yaml");
  } else if (YamlMap::LoadFile(model_path, &model_top, &ignored) && model_top.Has("model")) {
    errors.Add(top.Where("model") + ": model: '" + model_path + "' is a calibration config (it "
               "has its own 'model:'), not a run config; includes are one level deep");
  } else {
    std::string why;
    if (!LoadRunConfig(model_path, &config->model, &why)) {
      errors.Add(top.Where("model") + ": the model run config cannot be used:\n" + why);
    }
  }
}

// records: or validation_records: a list of {path, channel, radial_load_n, defect_length_in}.
void ReadRecords(YamlMap& top, const char* key, std::vector<RecordSpec>* out,
                 ConfigErrors& errors) {
  std::vector<YamlMap> records;
  if (!top.GetMapList(key, &records, &errors, false)) return;
  for (YamlMap& r : records) {
    RecordSpec spec;
    if (r.GetPath("path", &spec.path, &errors, true,
                  {{"BEARINGCAL_DATA_DIR", BEARINGCAL_DEFAULT_DATA_DIR}})) {
      // Never std::filesystem::exists: it throws on a name over 255 bytes.
      bool missing = false;
      const std::string problem = InputFileProblem(spec.path, &missing);
      if (missing) {
        errors.Add(r.Where("path") + ": record file " + QuotePath(spec.path) +
                   " does not exist (set BEARINGCAL_DATA_DIR or fix the path)");
      } else if (!problem.empty()) {
        errors.Add(r.Where("path") + ": record file " + QuotePath(spec.path) +
                   " cannot be read: " + problem);
      }
    }
    r.GetChoice("channel", {"DE", "FE", "BA"}, &spec.channel, &errors, false);
    r.GetInRange("radial_load_n", &spec.radial_load_n, 0.0, 1e6, true, "N", &errors, false);
    double length_in = 0.0;
    if (r.GetInRange("defect_length_in", &length_in, 0.0, 1.0, true, "in", &errors, false,
                     "the record's defect length, e.g. 0.021 for CWRU 234")) {
      spec.defect_length_m = length_in * 0.0254;
    }
    r.CheckUnknownKeys(&errors);
    out->push_back(spec);
  }
}

// calibration: the features and the solver's options, each checked against its range.
void ReadSolveOptions(YamlMap& cal, CalibrationConfig* config, ConfigErrors& errors) {
  FeatureOptions& f = config->features;
  SolveOptions& s = config->solve;
  cal.GetChoice("family", {"bpfo", "bpfi", "bsf2"}, &f.family, &errors, false);
  cal.Get("harmonics", &f.harmonics, &errors, false);
  cal.Get("band", &f.band, &errors, false);
  cal.GetInRange("segment_s", &f.segment_s, 0.2, 10.0, false, "s", &errors, false);
  cal.Get("shape_bands", &f.shape_bands, &errors, false);
  cal.Get("psd_bands", &f.psd_bands, &errors, false);
  cal.Get("min_line_prominence_db", &f.min_line_prominence_db, &errors, false);
  std::vector<double> psd_range;
  if (cal.Get("psd_range_hz", &psd_range, &errors, false)) {
    if (psd_range.size() != 2) {
      errors.Add(cal.Where("psd_range_hz") + ": calibration.psd_range_hz must be [lo, hi] in Hz, "
                 "e.g. psd_range_hz: [2000, 4500]");
    } else {
      f.psd_lo_hz = psd_range[0];
      f.psd_hi_hz = psd_range[1];
    }
  }
  cal.GetInRange("noise_floor_db", &f.floor_db, 0.0, 20.0, true, "dB", &errors, false);
  cal.Get("model_realisations", &f.realisations, &errors, false);
  if (f.realisations < 1 || f.realisations > 16) {
    errors.Add(cal.Where("model_realisations") +
               ": calibration.model_realisations must lie in [1, 16] (realisations of the model's "
               "cage-speed wander and slip jitter averaged per evaluation)");
  }
  cal.GetInRange("slip_tolerance", &f.slip_tolerance, 0.0, 0.1, true, "", &errors, false);
  std::string derivatives = "autodiff";
  cal.GetChoice("derivatives", {"autodiff", "central"}, &derivatives, &errors, false);
  s.autodiff = derivatives == "autodiff";
  cal.Get("starts", &s.starts, &errors, false);
  cal.Get("start_iterations", &s.start_iterations, &errors, false);
  cal.Get("refine", &s.refine, &errors, false);
  cal.Get("max_iterations", &s.max_iterations, &errors, false);
  int seed = 1;
  if (cal.Get("seed", &seed, &errors, false)) s.seed = static_cast<unsigned>(seed);
  cal.Get("threads", &s.num_threads, &errors, false);
  cal.GetInRange("max_record_s", &config->max_record_s, 1.0, 3600.0, false, "s", &errors, false);
  cal.Get("line_search_iterations", &s.line_search_iterations, &errors, false);
  cal.Get("bootstrap", &s.bootstrap, &errors, false);
  cal.Get("attribution_draws", &s.attribution_draws, &errors, false);
  if (s.attribution_draws < 0 || s.attribution_draws > 1000) {
    errors.Add(cal.Where("attribution_draws") +
               ": calibration.attribution_draws must lie in [0, 1000] (0: no uncertainty of "
               "the gap's attribution)");
  }
  std::string scaling = "measured";
  cal.GetChoice("noise_scaling", {"measured", "estimated"}, &scaling, &errors, false);
  s.noise_scaling = scaling == "estimated" ? NoiseScaling::kEstimated : NoiseScaling::kMeasured;
  cal.Get("profile_points", &s.profile_points, &errors, false);
  cal.Get("profile_iterations", &s.profile_iterations, &errors, false);
  if (s.profile_points < 3 || s.profile_points > 200) {
    errors.Add(cal.Where("profile_points") + ": calibration.profile_points must lie in [3, 200]");
  }
  if (s.profile_iterations < 1) {
    errors.Add(cal.Where("profile_iterations") + ": calibration.profile_iterations must be at least 1");
  }
  std::string profile;
  if (cal.Get("profile", &profile, &errors, false,
              "names of free parameters, separated by commas: profile: resonator_damping_ratio")) {
    std::string name;
    for (char c : profile + ",") {
      if (c == ',' || c == ' ') {
        if (!name.empty()) s.profile.push_back(name);
        name.clear();
      } else {
        name += c;
      }
    }
  }
  cal.Get("bootstrap_iterations", &s.bootstrap_iterations, &errors, false);
  if (s.bootstrap < 0 || s.bootstrap > 10000) {
    errors.Add(cal.Where("bootstrap") + ": calibration.bootstrap must lie in [0, 10000]");
  }
  if (s.bootstrap_iterations < 1) {
    errors.Add(cal.Where("bootstrap_iterations") + ": calibration.bootstrap_iterations must be at least 1");
  }
  if (s.line_search_iterations < 1 || s.line_search_iterations > 100) {
    errors.Add(cal.Where("line_search_iterations") +
               ": calibration.line_search_iterations must lie in [1, 100]");
  }
  std::vector<double> sd_percent;
  if (cal.Get("cage_speed_sd_grid_percent", &sd_percent, &errors, false)) {
    for (double v : sd_percent) {
      if (!(v >= 0.0 && v <= 10.0)) {
        errors.Add(cal.Where("cage_speed_sd_grid_percent") +
                   ": calibration.cage_speed_sd_grid_percent values must lie in [0, 10] %");
      }
      config->cage_speed_sd_grid.push_back(0.01 * v);
    }
  }
  cal.Get("cage_speed_sd_per_record", &config->cage_speed_sd_per_record, &errors, false);
  if (config->cage_speed_sd_per_record && config->cage_speed_sd_grid.size() < 2) {
    errors.Add(cal.Where("cage_speed_sd_per_record") +
               ": calibration.cage_speed_sd_per_record needs a cage_speed_sd_grid_percent of at "
               "least two values to choose each record's spread from");
  }
  std::string mean_slip = "model";
  cal.GetChoice("mean_slip", {"model", "record"}, &mean_slip, &errors, false,
                "model (the run config's slip.cage_slip_percent) or record (each record's own, "
                "from its tracked fault frequency)");
  config->mean_slip_from_record = mean_slip == "record";
  if (cal.Get("slip_jitter_grid_rad", &config->slip_jitter_grid, &errors, false)) {
    for (double v : config->slip_jitter_grid) {
      if (!(v >= 0.0 && v <= 0.5)) {
        errors.Add(cal.Where("slip_jitter_grid_rad") +
                   ": calibration.slip_jitter_grid_rad values must lie in [0, 0.5] rad");
      }
    }
  }
  std::string grid_search = "full";
  cal.GetChoice("grid_search", {"full", "continuation"}, &grid_search, &errors, false,
                "full (every grid point gets the whole search) or continuation (the first point "
                "gets it, each later one a run from the best fit so far)");
  config->grid_continuation = grid_search == "continuation";
  if (config->grid_continuation && config->cage_speed_sd_grid.size() < 2 &&
      config->slip_jitter_grid.size() < 2) {
    errors.Add(cal.Where("grid_search") +
               ": calibration.grid_search: continuation needs a cage_speed_sd_grid_percent or "
               "slip_jitter_grid_rad of at least two values to continue along");
  }
  if (s.starts < 0 || s.starts > 1000) errors.Add(cal.Where("starts") + ": calibration.starts must lie in [0, 1000]");
  if (s.refine < 1) errors.Add(cal.Where("refine") + ": calibration.refine must be at least 1");
  if (s.max_iterations < 1) errors.Add(cal.Where("max_iterations") + ": calibration.max_iterations must be at least 1");
  if (s.start_iterations < 1) errors.Add(cal.Where("start_iterations") + ": calibration.start_iterations must be at least 1");
  if (s.num_threads < 1 || s.num_threads > 256) errors.Add(cal.Where("threads") + ": calibration.threads must lie in [1, 256]");
  std::string why;
  if (!f.IsValid(&why)) errors.Add(cal.Where() + ": " + why);
}

// A path-mode parameter needs the model's sensor to be the path with that mode, and a frequency's
// upper bound below the output's Nyquist frequency (the simulator refuses a mode above it).
void CheckPathModeParameter(const FreeParameter& fp, const std::string& where,
                            const RunConfig& model, ConfigErrors& errors) {
  int mode = 0, quantity = 0;
  if (!PathModeParameter(fp.id, &mode, &quantity)) return;
  if (model.setup.sensor != SensorOutput::kTransferPath || mode >= model.setup.path_modes) {
    errors.Add(where + ": parameter '" + fp.name + "' frees path mode " +
               std::to_string(mode + 1) + ", but the model has " +
               std::to_string(model.setup.path_modes) +
               " path modes; give the run config's sensor output: path with path_modes, or "
               "remove the parameter");
    return;
  }
  const SimulationOptions& o = model.simulation;
  const double nyquist_hz = 0.5 * o.output_fs_hz;
  if (quantity == 0 && !(fp.upper < nyquist_hz)) {
    errors.Add(where + ": parameter '" + fp.name + "': upper bound " + Fixed(fp.upper, 0) +
               " Hz lies at or above the Nyquist frequency " + Fixed(nyquist_hz, 0) +
               " Hz of the " + Fixed(o.output_fs_hz, 0) + " Hz output; lower it below that");
  }
  if (quantity == 1 && !(fp.upper < 1.0)) {
    errors.Add(where + ": parameter '" + fp.name + "': upper bound " + Fixed(fp.upper, 3) +
               " must be below 1 (an underdamped mode; structural modes: 0.002-0.1)");
  }
}

// A parameter's prior: {median, factor} (log-normal) or {mean, sd} (normal), and its source.
void ReadPrior(YamlMap& p, ParameterSpec* spec, ConfigErrors& errors) {
  YamlMap prior;
  if (!p.GetMap("prior", &prior, &errors, false)) return;
  const bool lognormal = prior.Has("median") || prior.Has("factor");
  spec->prior_kind = lognormal ? "lognormal" : "normal";
  if (lognormal) {
    prior.Get("median", &spec->prior_center, &errors, true, "the prior's median, e.g. 500");
    prior.GetInRange("factor", &spec->prior_spread, 1.0, 1e6, true, "", &errors, true,
                     "one standard deviation as a factor, e.g. 1.5 (median x/÷ 1.5)");
  } else {
    prior.Get("mean", &spec->prior_center, &errors, true,
              "the prior's mean (or median and factor for a log-normal)");
    prior.GetInRange("sd", &spec->prior_spread, 0.0, 1e12, true, "", &errors, true,
                     "its standard deviation, > 0");
  }
  prior.Get("source", &spec->prior_source, &errors, false,
            "where the figure comes from, e.g. a handbook or the rig's drawing");
  prior.CheckUnknownKeys(&errors);
}

// calibration.parameters: the free parameters with bounds, and the profiled names among them.
void ReadParameters(YamlMap& cal, CalibrationConfig* config, ConfigErrors& errors) {
  SolveOptions& s = config->solve;
  std::string why;
  std::vector<YamlMap> params;
  if (cal.GetMapList("parameters", &params, &errors, true)) {
    if (params.empty()) errors.Add(cal.Where("parameters") + ": calibration.parameters is empty; free at least one");
    for (YamlMap& p : params) {
      ParameterSpec spec;
      spec.where = p.Where();
      p.Get("name", &spec.name, &errors, true, "one of " + ParameterNames());
      spec.has_initial = p.Get("initial", &spec.initial, &errors, false);
      p.Get("lower", &spec.lower, &errors, true);
      p.Get("upper", &spec.upper, &errors, true);
      ReadPrior(p, &spec, errors);
      p.GetChoice("mechanism", MechanismNames(), &spec.mechanism, &errors, false);
      p.CheckUnknownKeys(&errors);
      if (!spec.name.empty()) {
        if (!spec.has_initial && spec.name != "resonator_frequency_hz") {
          errors.Add(spec.where + ": parameter '" + spec.name +
                     "' needs 'initial' (only resonator_frequency_hz defaults, to the band centre)");
        }
        FreeParameter fp;
        const double initial = spec.has_initial ? spec.initial : 0.5 * (spec.lower + spec.upper);
        if (!MakeFreeParameter(spec.name, initial, spec.lower, spec.upper, spec.where, &fp, &why)) {
          errors.Add(why);
        } else {
          CheckPathModeParameter(fp, spec.where, config->model, errors);
          if (fp.id == ParameterId::kPsdBackground && config->features.psd_bands < 2) {
            errors.Add(spec.where + ": parameter 'psd_background' is the spectrum feature's "
                       "background, but calibration.psd_bands is not set; give psd_bands and "
                       "psd_range_hz, or drop the parameter");
          }
          if (!ApplyParameterPrior(spec, &fp, &why)) errors.Add(why);
        }
      }
      config->parameters.push_back(spec);
    }
  }
  for (const std::string& name : s.profile) {
    bool free = false;
    for (const ParameterSpec& p : config->parameters) free = free || p.name == name;
    if (!free) {
      errors.Add(cal.Where("profile") + ": calibration.profile names '" + name +
                 "', which is not a free parameter of calibration.parameters");
    }
  }
}

// twin: the twin experiment's conditions and its truth for every free parameter.
void ReadTwin(YamlMap& top, CalibrationConfig* config, ConfigErrors& errors) {
  YamlMap twin;
  if (top.GetMap("twin", &twin, &errors, false)) {
    TwinSpec& t = config->twin;
    t.present = true;
    twin.GetInRange("duration_s", &t.duration_s, 1.0, 600.0, false, "s", &errors, false);
    twin.GetInRange("noise_rms_fraction", &t.noise_rms_fraction, 0.0, 10.0, false, "", &errors, false);
    twin.GetInRange("slip_jitter_rad", &t.slip_jitter_rad, 0.0, 0.5, false, "rad", &errors, false);
    twin.GetInRange("start_offset", &t.start_offset, 0.0, 0.9, false, "", &errors, false);
    int seed = 7;
    if (twin.Get("seed", &seed, &errors, false)) t.seed = static_cast<unsigned>(seed);
    YamlMap truth;
    if (twin.GetMap("truth", &truth, &errors, true)) {
      for (const std::string& key : truth.Keys()) {
        double v = 0;
        if (truth.Get(key, &v, &errors, true)) t.truth[key] = v;
        bool free = false;
        for (const ParameterSpec& p : config->parameters) free = free || p.name == key;
        if (!free) {
          errors.Add(truth.Where(key) + ": twin.truth." + key +
                     " is not a free parameter of calibration.parameters");
        }
      }
    }
    twin.CheckUnknownKeys(&errors);
  }
}

}  // namespace

bool LoadCalibrationConfig(const std::string& path, CalibrationConfig* config, std::string* error) {
  *config = CalibrationConfig();
  config->path = path;
  YamlMap top;
  if (!YamlMap::LoadFile(path, &top, error)) return false;
  {
    // The text the report keeps, read once here (LoadFile has checked that it is a readable
    // regular file of at most kMaxConfigBytes).
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    config->text = text.str();
  }
  ConfigErrors errors;
  ReadModel(top, path, config, errors);
  ReadRecords(top, "records", &config->records, errors);
  ReadRecords(top, "validation_records", &config->validation_records, errors);
  YamlMap cal;
  if (top.GetMap("calibration", &cal, &errors, true)) {
    ReadSolveOptions(cal, config, errors);
    ReadParameters(cal, config, errors);
    cal.CheckUnknownKeys(&errors);
  }
  ReadTwin(top, config, errors);
  top.CheckUnknownKeys(&errors);
  if (!errors.empty()) {
    if (error != nullptr) *error = errors.ToString();
    return false;
  }
  return true;
}

// The prior of `spec` on fp, in its solver variable; false for one outside the bounds or of the
// wrong kind for the parameter's scale.
bool ApplyParameterPrior(const ParameterSpec& spec, FreeParameter* fp, std::string* error) {
  if (spec.prior_kind.empty()) return true;
  const std::string at = spec.where + ": parameter '" + spec.name + "': prior ";
  if (!(spec.prior_center >= fp->lower && spec.prior_center <= fp->upper)) {
    return Fail(error, at + (spec.prior_kind == "lognormal" ? "median " : "mean ") +
                           Fixed(spec.prior_center, 6) + " lies outside the bounds [" +
                           Fixed(fp->lower, 6) + ", " + Fixed(fp->upper, 6) +
                           "]; move it inside or widen the bounds");
  }
  if (spec.prior_kind == "lognormal" && !fp->log_scale) {
    return Fail(error, at + "{median, factor} is log-normal, for a positive parameter with "
                            "positive bounds; give {mean, sd}");
  }
  if (spec.prior_kind == "normal" && fp->log_scale) {
    return Fail(error, at + "{mean, sd} is for a linear parameter; " + spec.name +
                           " is solved on a log scale: give {median, factor}");
  }
  fp->has_prior = true;
  fp->prior_center = spec.prior_center;
  fp->prior_z_sd = spec.prior_kind == "lognormal" ? std::log(spec.prior_spread)
                                                  : spec.prior_spread / (fp->upper - fp->lower);
  return true;
}

bool MakeFreeParameters(const CalibrationConfig& c, double band_centre_hz,
                        std::vector<FreeParameter>* free, std::string* error) {
  free->clear();
  for (const ParameterSpec& p : c.parameters) {
    FreeParameter fp;
    double initial = p.initial;
    if (!p.has_initial) initial = std::clamp(band_centre_hz, p.lower, p.upper);
    if (!MakeFreeParameter(p.name, initial, p.lower, p.upper, p.where, &fp, error)) return false;
    if (!ApplyParameterPrior(p, &fp, error)) return false;
    fp.mechanism = p.mechanism;
    free->push_back(fp);
  }
  return CheckParameterSet(*free, error);
}

bool PrepareRecords(const CalibrationConfig& c, const std::vector<RecordSpec>& specs,
                    std::vector<CalibrationRecord>* out, std::string* error) {
  for (const RecordSpec& spec : specs) {
    ReadOptions ro;
    ro.channel = spec.channel;
    ro.max_duration_s = c.max_record_s;  // the start of a long record only: bounded memory
    Recording rec;
    if (!ReadRecording(spec.path, ro, &rec, error)) return false;
    ModelParameters<double> base = c.model.params;
    if (spec.radial_load_n > 0) base.radial_load_n = spec.radial_load_n;
    ModelSetup setup = c.model.setup;
    if (spec.defect_length_m > 0) {
      setup.defect.length_m = spec.defect_length_m;
      std::string why;
      if (!setup.IsValid(&why)) {
        *error = c.path + ": record " + spec.path + ": defect_length_in: " + why;
        return false;
      }
    }
    CalibrationRecord r;
    if (!PrepareRecord(rec, setup, base, c.model.simulation, c.features, &r, error)) {
      *error = c.path + ": " + *error;
      return false;
    }
    if (c.mean_slip_from_record) {
      ModelSetup kinematic = r.setup;
      kinematic.cage_slip = 0.0;
      r.setup.cage_slip =
          MeanSlipFromFault(kinematic, c.features.family, r.features.tracked_fault_hz);
      if (!r.setup.IsValid(error)) {
        *error = c.path + ": record " + r.name + ": the mean slip from its tracked " +
                 c.features.family + " line: " + *error;
        return false;
      }
    }
    r.features.record_total_s = static_cast<double>(rec.total_samples) / rec.fs_hz;
    out->push_back(std::move(r));
  }
  return true;
}

}  // namespace bearingcal
