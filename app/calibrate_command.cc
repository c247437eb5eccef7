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
#include "reports/calibration_json.h"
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

namespace {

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
  if (!MakeFreeParameters(c, 0.5 * (band.lo_hz + band.hi_hz), &free, &error)) {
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
