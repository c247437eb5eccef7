#include "app/calibrate_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

#include "app/batch.h"
#include "app/commands.h"
#include "data/file_util.h"
#include "data/recording.h"
#include "data/yaml_config.h"
#include "model/bearing.h"
#include "reports/calibration_report.h"

namespace bearingcal {
namespace {

using nlohmann::json;

std::string Fmt(double v, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

}  // namespace

bool LoadCalibrationConfig(const std::string& path, CalibrationConfig* config, std::string* error) {
  *config = CalibrationConfig();
  config->path = path;
  YamlMap top;
  if (!YamlMap::LoadFile(path, &top, error)) return false;
  ConfigErrors errors;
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
  const auto read_records = [&](const char* key, std::vector<RecordSpec>* out) {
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
      r.CheckUnknownKeys(&errors);
      out->push_back(spec);
    }
  };
  read_records("records", &config->records);
  read_records("validation_records", &config->validation_records);
  YamlMap cal;
  FeatureOptions& f = config->features;
  SolveOptions& s = config->solve;
  if (top.GetMap("calibration", &cal, &errors, true)) {
    cal.GetChoice("family", {"bpfo", "bpfi", "bsf2"}, &f.family, &errors, false);
    cal.Get("harmonics", &f.harmonics, &errors, false);
    cal.Get("band", &f.band, &errors, false);
    cal.GetInRange("segment_s", &f.segment_s, 0.2, 10.0, false, "s", &errors, false);
    cal.Get("shape_bands", &f.shape_bands, &errors, false);
    cal.GetInRange("noise_floor_db", &f.floor_db, 0.0, 20.0, true, "dB", &errors, false);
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
    if (cal.Get("slip_jitter_grid_rad", &config->slip_jitter_grid, &errors, false)) {
      for (double v : config->slip_jitter_grid) {
        if (!(v >= 0.0 && v <= 0.5)) {
          errors.Add(cal.Where("slip_jitter_grid_rad") +
                     ": calibration.slip_jitter_grid_rad values must lie in [0, 0.5] rad");
        }
      }
    }
    if (s.starts < 0 || s.starts > 1000) errors.Add(cal.Where("starts") + ": calibration.starts must lie in [0, 1000]");
    if (s.refine < 1) errors.Add(cal.Where("refine") + ": calibration.refine must be at least 1");
    if (s.max_iterations < 1) errors.Add(cal.Where("max_iterations") + ": calibration.max_iterations must be at least 1");
    if (s.start_iterations < 1) errors.Add(cal.Where("start_iterations") + ": calibration.start_iterations must be at least 1");
    if (s.num_threads < 1 || s.num_threads > 256) errors.Add(cal.Where("threads") + ": calibration.threads must lie in [1, 256]");
    std::string why;
    if (!f.IsValid(&why)) errors.Add(cal.Where() + ": " + why);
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
    cal.CheckUnknownKeys(&errors);
  }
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
  top.CheckUnknownKeys(&errors);
  if (!errors.empty()) {
    if (error != nullptr) *error = errors.ToString();
    return false;
  }
  return true;
}

namespace {

// The free parameters, with resonator_frequency_hz defaulting to the band centre of `band_hz`.
bool MakeFree(const CalibrationConfig& c, double band_centre_hz, std::vector<FreeParameter>* free,
              std::string* error) {
  free->clear();
  for (const ParameterSpec& p : c.parameters) {
    FreeParameter fp;
    double initial = p.initial;
    if (!p.has_initial) initial = std::clamp(band_centre_hz, p.lower, p.upper);
    if (!MakeFreeParameter(p.name, initial, p.lower, p.upper, p.where, &fp, error)) return false;
    free->push_back(fp);
  }
  return CheckParameterSet(*free, error);
}

// Reads and analyses the records of `specs` (each with its own radial load, if given).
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
    CalibrationRecord r;
    if (!PrepareRecord(rec, c.model.setup, base, c.model.simulation, c.features, &r, error)) {
      *error = c.path + ": " + *error;
      return false;
    }
    r.features.record_total_s = static_cast<double>(rec.total_samples) / rec.fs_hz;
    out->push_back(std::move(r));
  }
  return true;
}

void PrintResult(const CalibrationResult& r, std::ostream& out) {
  out << "fit: " << r.termination << " after " << r.iterations << " iterations ("
      << r.residual_evaluations << " residual, " << r.jacobian_evaluations
      << " Jacobian evaluations), cost " << Fmt(r.cost_initial) << " -> " << Fmt(r.cost_final)
      << ", " << Fmt(r.wall_s, 3) << " s\n\n";
  out << "  parameter                      value        std error    95 % interval\n";
  for (const ParameterEstimate& e : r.parameters) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-28s %12.5g %12.4g   [%.5g, %.5g] %s%s\n",
                  e.spec.name.c_str(), e.value, e.std_error, e.ci95_low, e.ci95_high,
                  e.spec.unit.c_str(), e.at_bound ? "  (at a bound)" : "");
    out << line;
  }
  const UncertaintyReport& u = r.uncertainty;
  out << "\n  chi2 " << Fmt(u.chi2) << " for " << u.dof << " degrees of freedom (reduced "
      << Fmt(u.reduced_chi2, 3) << ")\n";
  for (const std::string& w : u.warnings) out << "  warning: " << w << "\n";
  for (const Direction& d : u.directions) {
    if (!d.determined) {
      out << "  not determined: " << d.combination << " (free to ±" << Fmt(d.half_width, 3)
          << " in log units at 1 sigma)\n";
    }
  }
  for (const auto& [i, j] : u.strongly_correlated) {
    out << "  strongly correlated: " << r.parameters[i].spec.name << " and "
        << r.parameters[j].spec.name << " (" << Fmt(u.correlation[i][j], 3) << ")\n";
  }
  out << "\n  record  harmonic  measured dB  nominal dB  calibrated dB\n";
  for (const RecordFit& f : r.records) {
    for (size_t k = 0; k < f.measured_db.size(); ++k) {
      char line[160];
      std::snprintf(line, sizeof line, "  %-7s %8zu %12.2f %11.2f %14.2f\n", f.name.c_str(), k + 1,
                    f.measured_db[k], k < f.nominal_db.size() ? f.nominal_db[k] : NAN,
                    k < f.calibrated_db.size() ? f.calibrated_db[k] : NAN);
      out << line;
    }
    out << "  " << f.name << ": gap RMS " << Fmt(f.gap_rms_nominal_db, 3) << " dB nominal, "
        << Fmt(f.gap_rms_calibrated_db, 3) << " dB calibrated\n";
    if (!f.attribution_db.empty()) {
      out << "  change of harmonic 1 from nominal, each parameter alone:";
      for (size_t j = 0; j < f.attribution_db.size() && j < r.parameters.size(); ++j) {
        out << " " << r.parameters[j].spec.name << " " << Fmt(f.attribution_db[j][0], 3) << " dB;";
      }
      out << " interaction " << Fmt(f.interaction_db[0], 3) << " dB\n";
    }
  }
}

// report.json, then report.md and report.html made from it (as `bearingcal report` would).
bool WriteReport(const std::string& out_dir, const json& report, std::ostream& err,
                 std::string* error) {
  if (!WriteFileAtomic(out_dir + "/report.json", report.dump(2) + "\n", error)) return false;
  std::string note;
  if (!WriteCalibrationReports(report, out_dir, &note, error)) return false;
  if (!note.empty()) err << "bearingcal: " << note << "\n";
  return true;
}

}  // namespace

json CalibrationReportJson(const CalibrationConfig& config,
                           const std::vector<CalibrationRecord>& records,
                           const CalibrationResult& r) {
  json params = json::array();
  bool gain_free = false;
  const UncertaintyReport& u = r.uncertainty;
  for (size_t i = 0; i < r.parameters.size(); ++i) {
    const ParameterEstimate& e = r.parameters[i];
    gain_free = gain_free || e.spec.id == ParameterId::kSensorGain;
    json flags = json::array();
    if (i < u.parameters.size()) {
      const ParameterUncertainty& pu = u.parameters[i];
      if (pu.at_bound) flags.push_back("at_bound");
      if (pu.not_moved) flags.push_back("not_moved");
      if (pu.not_pinned) flags.push_back("not_pinned");
      if (pu.dead) flags.push_back("dead");
    }
    params.push_back({{"name", e.spec.name},
                      {"relative_error",
                       i < u.parameters.size() ? json(u.parameters[i].relative_error) : json(nullptr)},
                      {"std_error_scaled",
                       i < u.parameters.size() ? json(u.parameters[i].std_error_scaled) : json(nullptr)},
                      {"flags", flags},
                      {"unit", e.spec.unit},
                      {"free", true},
                      {"initial", e.spec.initial},
                      {"lower", e.spec.lower},
                      {"upper", e.spec.upper},
                      {"value", e.value},
                      {"std_error", e.std_error},
                      {"ci95_low", e.ci95_low},
                      {"ci95_high", e.ci95_high},
                      {"bootstrap_std", e.bootstrap_std},
                      {"bootstrap_ci95", {e.bootstrap_low, e.bootstrap_high}},
                      {"at_bound", e.at_bound}});
  }
  if (!records.empty()) {
    for (const ParameterInfo& info : AllParameters()) {
      // Fixed ones only; a field a free parameter sets (k_r when f_r is free) is not fixed.
      bool covered = false;
      for (const ParameterEstimate& e : r.parameters) covered = covered || SharesField(e.spec.id, info.id);
      if (covered) continue;
      const double v = CurrentValue(info.id, records.front().base,
                                    records.front().contact_stiffness_base);
      params.push_back({{"name", info.name}, {"unit", info.unit}, {"free", false},
                        {"initial", v}, {"value", v}, {"std_error", nullptr},
                        {"ci95_low", nullptr}, {"ci95_high", nullptr}});
    }
  }
  json gap = json::array(), recs = json::array();
  double sn = 0, sc = 0;
  int count = 0;
  for (size_t i = 0; i < r.records.size(); ++i) {
    const RecordFit& f = r.records[i];
    for (size_t k = 0; k < f.measured_db.size(); ++k) {
      const double nom = k < f.nominal_db.size() ? f.nominal_db[k] : NAN;
      const double cal = k < f.calibrated_db.size() ? f.calibrated_db[k] : NAN;
      gap.push_back({{"record", f.name}, {"harmonic", k + 1}, {"measured_db", f.measured_db[k]},
                     {"sigma_db", f.sigma_db[k]}, {"nominal_db", nom}, {"calibrated_db", cal},
                     {"residual_db", f.measured_db[k] - cal},
                     {"residual_sigma", (f.measured_db[k] - cal) / f.sigma_db[k]}});
      sn += (f.measured_db[k] - nom) * (f.measured_db[k] - nom);
      sc += (f.measured_db[k] - cal) * (f.measured_db[k] - cal);
      ++count;
    }
    json attribution = json::array();
    for (size_t j = 0; j < f.attribution_db.size() && j < r.parameters.size(); ++j) {
      attribution.push_back({{"parameter", r.parameters[j].spec.name},
                             {"line_change_db", f.attribution_db[j]}});
    }
    json rec = {{"name", f.name},
                {"ses", {{"frequency_hz", f.ses_frequency_hz},
                         {"measured", f.ses_measured},
                         {"nominal", f.ses_nominal},
                         {"calibrated", f.ses_calibrated},
                         {"fault_hz_measured", f.fault_hz_measured},
                         {"fault_hz_model", f.fault_hz_model}}},
                {"attribution", attribution},
                {"interaction_db", f.interaction_db},
                {"gap_rms_nominal_db", f.gap_rms_nominal_db},
                {"gap_rms_calibrated_db", f.gap_rms_calibrated_db},
                {"shape_measured_db", f.shape_measured_db},
                {"shape_nominal_db", f.shape_nominal_db},
                {"shape_calibrated_db", f.shape_calibrated_db}};
    if (i < records.size()) {
      const MeasuredFeatures& m = records[i].features;
      rec["source"] = m.source;
      rec["sha256"] = m.sha256;
      rec["rpm"] = m.rpm;
      rec["fs_hz"] = m.fs_hz;
      rec["band_hz"] = {m.band.lo_hz, m.band.hi_hz};
      rec["band_method"] = m.band.method;
      rec["segments"] = m.segments;
      rec["segments_total"] = m.segments_total;
      rec["record_s"] = m.record_total_s;  // the whole record; segments come from its start
      json rejected = json::array();
      for (const MeasuredFeatures::RejectedSegment& s : m.rejected_segments) {
        rejected.push_back({{"segment", s.index}, {"start_s", s.start_s}, {"end_s", s.end_s},
                            {"reason", s.reason}});
      }
      rec["rejected_segments"] = rejected;
      rec["nominal_fault_hz"] = m.nominal_fault_hz;
      rec["tracked_fault_hz"] = m.tracked_fault_hz;
      rec["radial_load_n"] = records[i].base.radial_load_n;
    }
    recs.push_back(rec);
  }
  json starts = json::array();
  for (const StartOutcome& s : r.starts) {
    starts.push_back({{"start", s.start}, {"final", s.final}, {"cost", s.ok ? json(s.cost) : json(nullptr)},
                      {"termination", s.termination}, {"iterations", s.iterations}});
  }
  json report = {
      {"tool_version", BEARINGCAL_VERSION},
      {"config", config.path},
      {"config_text", [&] {
         std::ifstream in(config.path);
         std::ostringstream text;
         text << in.rdbuf();
         return text.str();
       }()},
      {"model_config", config.model.path},
      {"parameters", params},
      {"fit",
       {{"termination", r.termination},
        {"converged", r.converged},
        {"iterations", r.iterations},
        {"residual_evaluations", r.residual_evaluations},
        {"jacobian_evaluations", r.jacobian_evaluations},
        {"cost_initial", r.cost_initial},
        {"cost_final", r.cost_final},
        {"num_residuals", r.num_residuals},
        {"num_parameters", r.parameters.size()},
        {"derivatives", config.solve.autodiff ? "autodiff" : "central"},
        {"seed", config.solve.seed},
        {"wall_s", r.wall_s},
        {"failed_evaluations", r.failed_evaluations},
        {"failure_messages", r.failure_messages},
        {"trace", r.trace}}},
      {"resonator_scan", [&] {
         json a = json::array();
         for (const auto& [f, cost] : r.resonator_scan) {
           a.push_back({{"frequency_hz", f}, {"cost", std::isfinite(cost) ? json(cost) : json(nullptr)}});
         }
         return a;
       }()},
      {"amplitude_gap", gap},
      {"gap_rms_db",
       {{"nominal", count ? std::sqrt(sn / count) : NAN},
        {"calibrated", count ? std::sqrt(sc / count) : NAN}}},
      {"records", recs},
      {"starts", starts},
      {"profiles", [&] {
         json a = json::array();
         for (const ProfileLikelihood& p : r.profiles) {
           json costs = json::array();
           for (double c : p.costs) costs.push_back(std::isfinite(c) ? json(c) : json(nullptr));
           a.push_back({{"name", p.name}, {"values", p.values}, {"costs", costs},
                        {"ci95_low", p.low}, {"ci95_high", p.high},
                        {"low_open", p.low_open}, {"high_open", p.high_open}});
         }
         return a;
       }()},
      {"bootstrap", {{"resamples", r.bootstrap_values.size()},
                     {"iterations", config.solve.bootstrap_iterations},
                     {"values", r.bootstrap_values}}},
      {"covariance", {{"ok", r.covariance_ok}, {"message", r.covariance_message},
                      {"correlation", r.correlation}}},
      {"features",
       {{"family", config.features.family},
        {"harmonics", config.features.harmonics},
        {"shape_bands", config.features.shape_bands},
        {"segment_s", config.features.segment_s},
        {"noise_floor_db", config.features.floor_db}}},
  };
  {
    json pairs = json::array(), dirs = json::array();
    for (const auto& [i, j] : u.strongly_correlated) {
      pairs.push_back({{"a", r.parameters[i].spec.name}, {"b", r.parameters[j].spec.name},
                       {"correlation", u.correlation[i][j]}});
    }
    for (const Direction& d : u.directions) {
      dirs.push_back({{"singular_value", d.singular_value}, {"half_width", d.half_width},
                      {"combination", d.combination}, {"determined", d.determined},
                      {"components", d.components}});
    }
    report["uncertainty"] = {{"m", u.m}, {"n", u.n}, {"dof", u.dof}, {"chi2", u.chi2},
                             {"reduced_chi2", u.reduced_chi2}, {"scaling", u.scaling},
                             {"covariance_ok", u.covariance_ok},
                             {"covariance_message", u.covariance_message},
                             {"strongly_correlated", pairs},
                             {"singular_values", u.singular_values},
                             {"directions", dirs},
                             {"determined_combination", u.determined_combination},
                             {"warnings", u.warnings}};
  }
  if (gain_free) {
    report["notes"] = {"sensor_gain is free: part of the amplitude gap is absorbed by a gain "
                       "factor on the simulated signal, not by physical parameters"};
  }
  return report;
}

int RunCalibrate(const CalibrateArgs& args, std::ostream& out, std::ostream& err) {
  if (args.config.empty()) return Fail(err, kExitBadInput, "calibrate: --config=FILE is required");
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "calibrate: --out_dir=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "calibrate: cannot write to --out_dir=" + QuotePath(args.out_dir) + ": " + problem);
  }
  CalibrationConfig c;
  std::string error;
  if (!LoadCalibrationConfig(args.config, &c, &error)) return Fail(err, kExitBadInput, error);
  if (!args.record.empty()) {
    RecordSpec spec = c.records.empty() ? RecordSpec{} : c.records.front();
    spec.path = args.record;
    if (!args.channel.empty()) spec.channel = args.channel;
    c.records = {spec};
  } else if (!args.channel.empty()) {
    return Fail(err, kExitBadInput, "calibrate: --channel applies only with --record=FILE");
  }
  if (c.records.empty()) {
    return Fail(err, kExitBadInput, args.config + ": calibrate needs 'records' (a list of {path})");
  }
  std::vector<CalibrationRecord> records, validation;
  if (!PrepareRecords(c, c.records, &records, &error) ||
      !PrepareRecords(c, c.validation_records, &validation, &error)) {
    return Fail(err, kExitBadInput, error);
  }
  std::vector<FreeParameter> free;
  const BandSelection& band = records.front().features.band;
  if (!MakeFree(c, 0.5 * (band.lo_hz + band.hi_hz), &free, &error)) {
    return Fail(err, kExitBadInput, error);
  }
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  CalibrationResult result;
  json profile = json::array();
  if (c.slip_jitter_grid.empty()) {
    if (!Calibrate(records, free, c.features, c.solve, &result, &error)) {
      return Fail(err, kExitModelFailure, error);
    }
  } else {
    // Slip jitter is random, not differentiable: it is profiled on a grid, a full fit at each
    // value, and the best fit (lowest final cost) kept.
    bool have = false;
    double best_jitter = 0;
    for (double jitter : c.slip_jitter_grid) {
      std::vector<CalibrationRecord> at = records;
      for (CalibrationRecord& r : at) r.setup.slip_jitter_rad = jitter;
      CalibrationResult r;
      if (!Calibrate(at, free, c.features, c.solve, &r, &error)) {
        return Fail(err, kExitModelFailure, error);
      }
      double gap = 0;
      for (const RecordFit& f : r.records) gap += f.gap_rms_calibrated_db * f.gap_rms_calibrated_db;
      gap = std::sqrt(gap / r.records.size());
      profile.push_back({{"slip_jitter_rad", jitter}, {"cost_final", r.cost_final},
                         {"converged", r.converged}, {"gap_rms_calibrated_db", gap}});
      if (!args.quiet) {
        out << "slip jitter " << jitter << " rad: cost " << Fmt(r.cost_final) << ", gap RMS "
            << Fmt(gap, 3) << " dB\n";
      }
      if (!have || r.cost_final < result.cost_final) {
        result = std::move(r);
        best_jitter = jitter;
        have = true;
      }
    }
    for (CalibrationRecord& r : records) r.setup.slip_jitter_rad = best_jitter;
    for (CalibrationRecord& r : validation) r.setup.slip_jitter_rad = best_jitter;
  }
  json report = CalibrationReportJson(c, records, result);
  if (!args.record.empty()) report["record_override"] = {{"path", args.record}, {"channel", c.records.front().channel}};
  if (!profile.empty()) {
    report["slip_jitter_profile"] = profile;
    report["slip_jitter_rad"] = records.front().setup.slip_jitter_rad;
  }
  if (!validation.empty()) {
    std::vector<double> fitted;
    for (const ParameterEstimate& e : result.parameters) fitted.push_back(e.value);
    json v = json::array(), gaps = json::array();
    double sn = 0, sc = 0;
    int count = 0;
    CalibrationResult shown;
    for (const CalibrationRecord& r : validation) {
      const RecordFit f = EvaluateFit(r, free, c.features, fitted);
      shown.records.push_back(f);
      for (size_t k = 0; k < f.measured_db.size(); ++k) {
        const double nom = k < f.nominal_db.size() ? f.nominal_db[k] : NAN;
        const double cal = k < f.calibrated_db.size() ? f.calibrated_db[k] : NAN;
        gaps.push_back({{"record", f.name}, {"harmonic", k + 1}, {"measured_db", f.measured_db[k]},
                        {"sigma_db", f.sigma_db[k]}, {"nominal_db", nom}, {"predicted_db", cal}});
        sn += (f.measured_db[k] - nom) * (f.measured_db[k] - nom);
        sc += (f.measured_db[k] - cal) * (f.measured_db[k] - cal);
        ++count;
      }
      v.push_back({{"name", f.name}, {"band_hz", {r.features.band.lo_hz, r.features.band.hi_hz}},
                   {"gap_rms_nominal_db", f.gap_rms_nominal_db},
                   {"gap_rms_predicted_db", f.gap_rms_calibrated_db}});
    }
    report["validation"] = {{"records", v}, {"amplitude_gap", gaps},
                            {"gap_rms_db", {{"nominal", std::sqrt(sn / count)},
                                            {"predicted", std::sqrt(sc / count)}}}};
    if (!args.quiet) {
      out << "validation (not fitted; predicted with the fitted parameters):\n";
      for (const RecordFit& f : shown.records) {
        out << "  " << f.name << ": gap RMS " << Fmt(f.gap_rms_nominal_db, 3) << " dB nominal, "
            << Fmt(f.gap_rms_calibrated_db, 3) << " dB predicted\n";
      }
    }
  }
  if (!WriteReport(args.out_dir, report, err, &error)) return Fail(err, kExitWriteFailure, error);
  if (!args.quiet) PrintResult(result, out);
  out << "wrote " << args.out_dir << "/report.json, report.md, report.html\n";
  if (!result.converged) {
    err << "bearingcal: calibrate: the fit did not converge (" << result.termination
        << "); the report holds where it stopped\n";
    return kExitNotConverged;
  }
  return kExitOk;
}

int RunTwin(const CalibrateArgs& args, std::ostream& out, std::ostream& err) {
  if (args.config.empty()) return Fail(err, kExitBadInput, "twin: --config=FILE is required");
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "twin: --out_dir=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "twin: cannot write to --out_dir=" + QuotePath(args.out_dir) + ": " + problem);
  }
  CalibrationConfig c;
  std::string error;
  if (!LoadCalibrationConfig(args.config, &c, &error)) return Fail(err, kExitBadInput, error);
  if (!c.twin.present) {
    return Fail(err, kExitBadInput, args.config + ": twin needs a 'twin' section with 'truth'");
  }
  for (const ParameterSpec& p : c.parameters) {
    if (c.twin.truth.count(p.name) == 0) {
      return Fail(err, kExitBadInput,
                  args.config + ": twin.truth has no value for the free parameter '" + p.name + "'");
    }
  }
  // Truth as a free-parameter set (initial = truth).
  std::vector<FreeParameter> truth_set;
  for (const ParameterSpec& p : c.parameters) {
    FreeParameter fp;
    if (!MakeFreeParameter(p.name, c.twin.truth[p.name], p.lower, p.upper, p.where + " (twin.truth)",
                           &fp, &error)) {
      return Fail(err, kExitBadInput, error);
    }
    truth_set.push_back(fp);
  }
  if (!CheckParameterSet(truth_set, &error)) return Fail(err, kExitBadInput, error);
  // The "measured" record: the model at the truth, with slip jitter and white noise.
  std::vector<double> truth_values;
  for (const FreeParameter& p : truth_set) truth_values.push_back(p.initial);
  ModelParameters<double> truth_params;
  double gain = 1.0;
  ApplyParameters(truth_set, truth_values.data(), c.model.params,
                  c.model.params.contact_stiffness_n_per_m1_5, &truth_params, &gain);
  ModelSetup setup = c.model.setup;
  setup.slip_jitter_rad = c.twin.slip_jitter_rad;
  setup.seed = c.twin.seed;
  SimulationOptions sim = c.model.simulation;
  sim.duration_s = c.twin.duration_s;
  SimulationResult<double> measured;
  if (!Simulate(setup, truth_params, sim, &measured, &error)) {
    return Fail(err, kExitModelFailure, "twin: the model at the truth fails: " + error);
  }
  double rms = 0;
  for (double& a : measured.acceleration) {
    a *= gain;
    rms += a * a;
  }
  rms = std::sqrt(rms / measured.acceleration.size());
  std::mt19937 rng(c.twin.seed);
  std::normal_distribution<double> noise(0.0, c.twin.noise_rms_fraction * rms);
  Recording rec;
  rec.record = "twin";
  rec.source = args.config;
  rec.channel = "DE";
  rec.unit = SignalUnit::kMetersPerSecondSquared;
  rec.fs_hz = measured.output_fs_hz;
  rec.rpm = setup.shaft_rpm;
  rec.samples = measured.acceleration;
  for (double& a : rec.samples) a += noise(rng);
  CalibrationRecord record;
  if (!PrepareRecord(rec, c.model.setup, c.model.params, c.model.simulation, c.features, &record,
                     &error)) {
    return Fail(err, kExitBadInput, "twin: " + error);
  }
  // Perturbed start: truth·(1 ± offset), alternating signs, inside the bounds.
  std::vector<FreeParameter> free;
  for (size_t i = 0; i < truth_set.size(); ++i) {
    const double sign = i % 2 == 0 ? 1.0 : -1.0;
    double start = truth_set[i].initial * (1.0 + sign * c.twin.start_offset);
    start = std::clamp(start, truth_set[i].lower, truth_set[i].upper);
    FreeParameter fp;
    if (!MakeFreeParameter(truth_set[i].name, start, truth_set[i].lower, truth_set[i].upper,
                           c.parameters[i].where, &fp, &error)) {
      return Fail(err, kExitBadInput, error);
    }
    free.push_back(fp);
  }
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  CalibrationResult result;
  const std::vector<CalibrationRecord> records = {record};
  if (!Calibrate(records, free, c.features, c.solve, &result, &error)) {
    return Fail(err, kExitModelFailure, error);
  }
  json report = CalibrationReportJson(c, records, result);
  json twin = json::array();
  if (!args.quiet) {
    out << "twin: " << c.twin.duration_s << " s at " << rec.fs_hz << " Hz, noise "
        << c.twin.noise_rms_fraction << " x RMS, slip jitter " << c.twin.slip_jitter_rad
        << " rad, start " << c.twin.start_offset * 100 << " % off\n\n";
    out << "  parameter                      true        recovered    std error   error %   in 95 %\n";
  }
  for (size_t i = 0; i < result.parameters.size(); ++i) {
    const ParameterEstimate& e = result.parameters[i];
    const double t = truth_values[i];
    const double rel = (e.value - t) / t;
    const bool inside = e.ci95_low <= t && t <= e.ci95_high;
    const bool identified = std::isfinite(e.std_error) && e.std_error < 0.25 * std::fabs(e.value);
    twin.push_back({{"name", e.spec.name}, {"true", t}, {"start", e.spec.initial},
                    {"recovered", e.value}, {"std_error", e.std_error},
                    {"relative_error", rel}, {"truth_in_ci95", inside},
                    {"identified", identified}});
    if (!args.quiet) {
      char line[256];
      std::snprintf(line, sizeof line, "  %-28s %12.5g %12.5g %12.4g %8.2f   %s%s\n",
                    e.spec.name.c_str(), t, e.value, e.std_error, 100 * rel, inside ? "yes" : "no",
                    identified ? "" : "  (not identified: std error > 25 %)");
      out << line;
    }
  }
  report["twin"] = {{"duration_s", c.twin.duration_s},
                    {"noise_rms_fraction", c.twin.noise_rms_fraction},
                    {"slip_jitter_rad", c.twin.slip_jitter_rad},
                    {"seed", c.twin.seed},
                    {"start_offset", c.twin.start_offset},
                    {"parameters", twin}};
  if (!WriteReport(args.out_dir, report, err, &error)) return Fail(err, kExitWriteFailure, error);
  if (!args.quiet) {
    out << "\n";
    PrintResult(result, out);
  }
  out << "wrote " << args.out_dir << "/report.json, report.md, report.html\n";
  if (!result.converged) {
    err << "bearingcal: twin: the fit did not converge (" << result.termination << ")\n";
    return kExitNotConverged;
  }
  return kExitOk;
}

int RunCheck(const std::string& config, std::ostream& out, std::ostream& err) {
  if (config.empty()) return Fail(err, kExitBadInput, "check: --config=FILE is required");
  YamlMap top;
  std::string error;
  if (!YamlMap::LoadFile(config, &top, &error)) return Fail(err, kExitBadInput, error);
  // A bearing file names its balls, a rig file its shaft (and neither names a bearing or rig).
  if (top.Has("balls") && !top.Has("bearing")) {
    BearingGeometry g;
    if (!LoadBearingFile(config, &g, &error)) return Fail(err, kExitBadInput, error);
    out << config << ": a valid bearing file (" << g.name << ", " << g.num_balls << " balls)\n";
    return kExitOk;
  }
  if (top.Has("shaft") && !top.Has("rig")) {
    RunConfig rig;
    if (!LoadRigFile(config, &rig, &error)) return Fail(err, kExitBadInput, error);
    out << config << ": a valid rig file" << (rig.rig_name.empty() ? "" : " (" + rig.rig_name + ")")
        << "\n";
    return kExitOk;
  }
  if (top.Has("items")) {
    BatchManifest manifest;
    if (!LoadBatchManifest(config, &manifest, &error)) return Fail(err, kExitBadInput, error);
    std::map<std::string, int> kinds;
    for (const BatchItem& item : manifest.items) ++kinds[item.kind];
    out << config << ": a valid batch manifest (" << manifest.items.size() << " items:";
    bool first = true;
    for (const auto& [kind, n] : kinds) {
      out << (first ? " " : ", ") << n << " " << kind;
      first = false;
    }
    out << ")\n";
    return kExitOk;
  }
  if (top.Has("model")) {
    CalibrationConfig c;
    if (!LoadCalibrationConfig(config, &c, &error)) return Fail(err, kExitBadInput, error);
    out << config << ": a valid calibration config (" << c.parameters.size()
        << " free parameters, " << c.records.size() << " records"
        << (c.twin.present ? ", a twin section" : "") << ")\n";
    return kExitOk;
  }
  RunConfig run;
  if (!LoadRunConfig(config, &run, &error)) return Fail(err, kExitBadInput, error);
  out << config << ": a valid run config (" << run.setup.geometry.name << ", "
      << run.setup.shaft_rpm << " rpm)\n";
  return kExitOk;
}

int RunReport(const ReportArgs& args, std::ostream& out, std::ostream& err) {
  if (args.in.empty()) return Fail(err, kExitBadInput, "report: --in=DIR/report.json is required");
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "report: --out=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "report: cannot write to --out=" + QuotePath(args.out_dir) + ": " + problem);
  }
  if (const std::string problem = InputFileProblem(args.in); !problem.empty()) {
    return Fail(err, kExitBadInput, "report: cannot read " + QuotePath(args.in) + ": " + problem);
  }
  std::ifstream in(args.in);
  if (!in) return Fail(err, kExitBadInput, "report: cannot open '" + args.in + "'");
  json report;
  try {
    report = json::parse(in);
  } catch (const std::exception& e) {
    return Fail(err, kExitBadInput, "report: '" + args.in + "' is not valid JSON: " + e.what());
  }
  std::string error, note;
  if (!report.is_object() || !report.contains("parameters") || !report.contains("fit")) {
    return Fail(err, kExitBadInput,
                "report: '" + args.in + "' is not a bearingcal calibration report (no 'parameters' "
                "or 'fit'); give the report.json that calibrate or twin wrote");
  }
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  try {
    if (!WriteCalibrationReports(report, args.out_dir, &note, &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
  } catch (const json::exception& e) {  // a hand-edited report.json: a value of the wrong type
    return Fail(err, kExitBadInput, "report: '" + args.in + "' is not a bearingcal calibration "
                                    "report as calibrate or twin writes it: " + e.what());
  }
  if (!note.empty()) err << "bearingcal: " << note << "\n";
  out << "wrote " << args.out_dir << "/report.md, report.html\n";
  return kExitOk;
}

}  // namespace bearingcal
