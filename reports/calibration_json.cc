#include "reports/calibration_json.h"

#include <cmath>
#include <limits>
#include <string>

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {

using nlohmann::json;

namespace {
// A number, or null where it is not finite (no draws, a failed evaluation).
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
}  // namespace

json GapAttributionJson(const GapAttribution& a) {
  if (a.method.empty()) return nullptr;
  json shares = json::array();
  for (const MechanismShare& m : a.shares) {
    shares.push_back({{"mechanism", m.mechanism}, {"parameters", m.parameters},
                      {"share_db", Number(m.share_db)}, {"share_sd_db", Number(m.share_sd_db)}});
  }
  return {{"method", a.method},
          {"value", "RMS gap over the line levels, dB"},
          {"nominal_gap_db", Number(a.nominal_gap_db)},
          {"calibrated_gap_db", Number(a.calibrated_gap_db)},
          {"calibrated_gap_sd_db", Number(a.calibrated_gap_sd_db)},
          {"shares", shares},
          {"draws", a.draws},
          {"draws_failed", a.draws_failed},
          {"sd_scale", a.sd_scale},
          {"uncertainty", "standard deviation over draws from the fit's covariance, times sd_scale "
                          "= sqrt(max(1, reduced chi2))"}};
}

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
    if (e.spec.has_prior) {
      // What the data did to the prior: the MAP estimate's distance from the prior's centre and
      // the posterior's spread, both in the prior's standard deviations (solver variable z).
      const double z = e.spec.ToSolver(e.value);
      const double posterior_z_sd = e.std_error / e.spec.Derivative(z);
      const double ratio = posterior_z_sd / e.spec.prior_z_sd;
      const double moved = (z - e.spec.PriorZ()) / e.spec.prior_z_sd;
      std::string verdict = "determined by the data";
      if (!(ratio < 0.9)) verdict = "the prior's: the data add little";
      else if (!(ratio < 0.5)) verdict = "shared by the prior and the data";
      json prior = {{"kind", e.spec.log_scale ? "lognormal" : "normal"},
                    {e.spec.log_scale ? "median" : "mean", e.spec.prior_center},
                    {e.spec.log_scale ? "factor" : "sd",
                     e.spec.log_scale ? std::exp(e.spec.prior_z_sd)
                                      : e.spec.prior_z_sd * (e.spec.upper - e.spec.lower)},
                    {"posterior_to_prior_sd", ratio},
                    {"moved_prior_sds", moved},
                    {"verdict", verdict}};
      for (const ParameterSpec& spec : config.parameters) {
        if (spec.name == e.spec.name && !spec.prior_source.empty()) prior["source"] = spec.prior_source;
      }
      params.back()["prior"] = prior;
    }
  }
  if (!records.empty()) {
    for (const ParameterInfo& info : AllParameters()) {
      // Fixed ones only; a field a free parameter sets (k_r when f_r is free) is not fixed.
      bool covered = false;
      for (const ParameterEstimate& e : r.parameters) covered = covered || SharesField(e.spec.id, info.id);
      if (covered) continue;
      if (info.id == ParameterId::kPsdBackground) continue;  // a feature's nuisance, not the model's
      int mode = 0, quantity = 0;  // the path's modes only where the model has them
      if (PathModeParameter(info.id, &mode, &quantity) &&
          mode >= records.front().setup.path_modes) {
        continue;
      }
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
                {"gap_attribution", GapAttributionJson(f.gap_attribution)},
                {"gap_rms_nominal_db", f.gap_rms_nominal_db},
                {"gap_rms_calibrated_db", f.gap_rms_calibrated_db},
                {"shape_measured_db", f.shape_measured_db},
                {"shape_nominal_db", f.shape_nominal_db},
                {"shape_calibrated_db", f.shape_calibrated_db}};
    if (!f.psd_measured_db.empty()) {
      rec["psd_measured_db"] = f.psd_measured_db;
      rec["psd_nominal_db"] = f.psd_nominal_db;
      rec["psd_calibrated_db"] = f.psd_calibrated_db;
    }
    if (i < records.size()) {
      const MeasuredFeatures& m = records[i].features;
      rec["source"] = m.source;
      rec["sha256"] = m.sha256;
      rec["rpm"] = m.rpm;
      rec["fs_hz"] = m.fs_hz;
      rec["band_hz"] = {m.band.lo_hz, m.band.hi_hz};
      if (records[i].setup.cage_slip != 0.0) rec["cage_slip"] = records[i].setup.cage_slip;
      if (records[i].setup.cage_speed_sd != 0.0) {
        rec["cage_speed_sd"] = records[i].setup.cage_speed_sd;
      }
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
      {"config_text", config.text},
      {"model_config", config.model.path},
      {"parameters", params},
      {"fit",
       {{"termination", r.termination},
        {"converged", r.converged},
        {"iterations", r.iterations},
        {"residual_evaluations", r.residual_evaluations},
        {"jacobian_evaluations", r.jacobian_evaluations},
        {"model_jacobians", r.model_jacobians},
        {"cost_initial", r.cost_initial},
        {"cost_final", r.cost_final},
        {"num_residuals", r.num_residuals},
        {"num_parameters", r.parameters.size()},
        {"derivatives", config.solve.autodiff ? "autodiff" : "central"},
        {"seed", config.solve.seed},
        {"wall_s", r.wall_s},
        {"stage_wall_s", [&] {
           json o = json::object();
           for (const auto& [name, s] : r.stage_wall_s) o[name] = s;
           return o;
         }()},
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
      {"frequency_scans", [&] {
         json a = json::array();
         for (const FrequencyScan& scan : r.frequency_scans) {
           json points = json::array();
           for (const auto& [f, cost] : scan.points) {
             points.push_back({{"frequency_hz", f}, {"cost", std::isfinite(cost) ? json(cost) : json(nullptr)}});
           }
           a.push_back({{"parameter", scan.parameter}, {"start_hz", scan.start_hz},
                        {"best_hz", scan.best_hz}, {"points", points}});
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
      {"covariance", {{"ok", u.covariance_ok}, {"message", u.covariance_message},
                      {"correlation", u.correlation}}},
      {"features",
       {{"family", config.features.family},
        {"harmonics", config.features.harmonics},
        {"shape_bands", config.features.shape_bands},
        {"segment_s", config.features.segment_s},
        {"noise_floor_db", config.features.floor_db}}},
  };
  if (config.features.psd_bands > 0) {
    report["features"]["psd_bands"] = config.features.psd_bands;
    report["features"]["psd_range_hz"] = {config.features.psd_lo_hz, config.features.psd_hi_hz};
  }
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

json InadequacyJson(const CalibrationJob& job) {
  json records = json::array();
  for (size_t i = 0; i < job.records.size() && i < job.adequacy.size(); ++i) {
    const MeasuredFeatures& m = job.records[i].features;
    const Adequacy& a = job.adequacy[i];
    records.push_back({{"name", m.record},
                       {"source", m.source},
                       {"sha256", m.sha256},
                       {"family", job.config.features.family},
                       {"tracked_fault_hz", m.tracked_fault_hz},
                       {"band_hz", {m.band.lo_hz, m.band.hi_hz}},
                       {"prominence_db", a.prominence_db},
                       {"min_prominence_db", job.config.features.min_line_prominence_db},
                       {"adequate", a.adequate},
                       {"reason", a.reason}});
  }
  return {{"status", "inadequate"},
          {"tool_version", BEARINGCAL_VERSION},
          {"config", job.config.path},
          {"config_text", job.config.text},
          {"records", records}};
}

json CalibrationJobJson(const CalibrationJob& job) {
  const CalibrationConfig& c = job.config;
  json report = CalibrationReportJson(c, job.records, job.result);
  if (!job.record_override.path.empty()) {
    report["record_override"] = {{"path", job.record_override.path},
                                 {"channel", job.record_override.channel}};
  }
  {
    const auto times = [](const std::vector<std::pair<std::string, double>>& v) {
      json o = json::object();
      for (const auto& [name, sec] : v) o[name] = sec;
      return o;
    };
    report["job"] = {{"fits", job.timing.fits},
                     {"model_jacobians", job.timing.model_jacobians},
                     {"wall_s", job.timing.wall_s},
                     {"stage_wall_s", times(job.timing.stage_wall_s)},
                     {"phase_wall_s", times(job.timing.phase_wall_s)}};
  }
  if (!job.jitter_profile.empty()) {
    json profile = json::array();
    for (const SlipJitterPoint& p : job.jitter_profile) {
      profile.push_back({{"slip_jitter_rad", p.slip_jitter_rad}, {"cage_speed_sd", p.cage_speed_sd},
                         {"cost_final", p.cost_final},
                         {"converged", p.converged},
                         {"gap_rms_calibrated_db", p.gap_rms_calibrated_db},
                         {"cost_start", p.cost_start}, {"continued", p.continued}});
    }
    report["slip_jitter_profile"] = profile;
    if (!job.spread_profile.empty()) {
      json spread = json::array();
      for (const RecordSpreadPoint& p : job.spread_profile) {
        spread.push_back({{"record", p.record}, {"cage_speed_sd", p.cage_speed_sd},
                          {"cost_final", p.cost_final}, {"converged", p.converged},
                          {"kept", p.kept}});
      }
      report["cage_speed_sd_per_record_profile"] = spread;
    }
    report["slip_jitter_rad"] = job.records.front().setup.slip_jitter_rad;
    report["cage_speed_sd"] = job.records.front().setup.cage_speed_sd;
  }
  if (!job.validation_fits.empty()) {
    json v = json::array(), gaps = json::array();
    for (size_t i = 0; i < job.validation_fits.size(); ++i) {
      const RecordFit& f = job.validation_fits[i];
      const CalibrationRecord& r = job.validation[i];
      for (size_t k = 0; k < f.measured_db.size(); ++k) {
        const double nom = k < f.nominal_db.size() ? f.nominal_db[k] : NAN;
        const double cal = k < f.calibrated_db.size() ? f.calibrated_db[k] : NAN;
        gaps.push_back({{"record", f.name}, {"harmonic", k + 1}, {"measured_db", f.measured_db[k]},
                        {"sigma_db", f.sigma_db[k]}, {"nominal_db", nom}, {"predicted_db", cal}});
      }
      v.push_back({{"name", f.name}, {"band_hz", {r.features.band.lo_hz, r.features.band.hi_hz}},
                   {"gap_rms_nominal_db", f.gap_rms_nominal_db},
                   {"gap_rms_predicted_db", f.gap_rms_calibrated_db},
                   {"gap_attribution", GapAttributionJson(f.gap_attribution)}});
    }
    report["validation"] = {{"records", v}, {"amplitude_gap", gaps},
                            {"gap_rms_db", {{"nominal", job.validation_gap_rms_nominal_db},
                                            {"predicted", job.validation_gap_rms_predicted_db}}}};
  }
  return report;
}

json TwinJobJson(const TwinJob& job) {
  const CalibrationConfig& c = job.config;
  json report = CalibrationReportJson(c, job.records, job.result);
  json twin = json::array();
  for (const TwinParameter& p : job.parameters) {
    twin.push_back({{"name", p.name}, {"true", p.truth}, {"start", p.start},
                    {"recovered", p.recovered}, {"std_error", p.std_error},
                    {"relative_error", p.relative_error}, {"truth_in_ci95", p.truth_in_ci95},
                    {"identified", p.identified}});
  }
  report["twin"] = {{"duration_s", c.twin.duration_s},
                    {"noise_rms_fraction", c.twin.noise_rms_fraction},
                    {"slip_jitter_rad", c.twin.slip_jitter_rad},
                    {"seed", c.twin.seed},
                    {"start_offset", c.twin.start_offset},
                    {"parameters", twin}};
  return report;
}

}  // namespace bearingcal
