#include "workflows/calibration_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <utility>

#include "data/recording.h"
#include "model/simulator.h"

namespace bearingcal {
namespace {

bool Failed(JobFailure::Kind kind, std::string message, JobFailure* failure) {
  failure->kind = kind;
  failure->message = std::move(message);
  return false;
}

// Every fitted record must show the line the model's defect makes (CheckAdequacy).
bool CheckRecordsAdequate(CalibrationJob* job, JobFailure* failure) {
  job->adequacy.clear();
  std::string reasons;
  for (const CalibrationRecord& r : job->records) {
    job->adequacy.push_back(CheckAdequacy(r.features, job->config.features));
    if (!job->adequacy.back().adequate) {
      reasons += (reasons.empty() ? "" : "; ") + job->adequacy.back().reason;
    }
  }
  if (reasons.empty()) return true;
  return Failed(JobFailure::Kind::kInadequate, job->config.path + ": " + reasons, failure);
}


}  // namespace

bool PrepareCalibrationJob(const CalibrationConfig& config, const RecordOverride& override_record,
                           CalibrationJob* job, JobFailure* failure) {
  *job = CalibrationJob();
  job->config = config;
  job->record_override = override_record;
  CalibrationConfig& c = job->config;
  if (!override_record.path.empty()) {
    RecordSpec spec = c.records.empty() ? RecordSpec{} : c.records.front();
    spec.path = override_record.path;
    if (!override_record.channel.empty()) spec.channel = override_record.channel;
    c.records = {spec};
    job->record_override.channel = spec.channel;
  }
  if (c.records.empty()) {
    return Failed(JobFailure::Kind::kBadInput,
                  c.path + ": calibrate needs 'records' (a list of {path})", failure);
  }
  std::string error;
  if (!PrepareRecords(c, c.records, &job->records, &error) ||
      !PrepareRecords(c, c.validation_records, &job->validation, &error)) {
    return Failed(JobFailure::Kind::kBadInput, error, failure);
  }
  const BandSelection& band = job->records.front().features.band;
  if (!MakeFreeParameters(c, 0.5 * (band.lo_hz + band.hi_hz), &job->free, &error)) {
    return Failed(JobFailure::Kind::kBadInput, error, failure);
  }
  return CheckRecordsAdequate(job, failure);
}

namespace {
void AddTime(const std::string& name, double seconds,
             std::vector<std::pair<std::string, double>>* times) {
  for (auto& [n, s] : *times) {
    if (n == name) {
      s += seconds;
      return;
    }
  }
  times->emplace_back(name, seconds);
}

// One full calibration of the job, counted in its timing.
bool TimedCalibrate(const std::vector<CalibrationRecord>& records,
                    const std::vector<FreeParameter>& free, const FeatureOptions& features,
                    const SolveOptions& solve, CalibrationResult* result, std::string* error,
                    JobTiming* timing) {
  const bool ok = Calibrate(records, free, features, solve, result, error);
  ++timing->fits;
  timing->model_jacobians += result->model_jacobians;
  for (const auto& [name, s] : result->stage_wall_s) AddTime(name, s, &timing->stage_wall_s);
  return ok;
}

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The gap attribution by mechanism of `records` (fits[i] is records[i]'s) at the job's fit, with
// its spread from the fit's covariance; a record where it fails gets none and a warning.
void AttributeGaps(CalibrationJob& job, const std::vector<CalibrationRecord>& records,
                   std::vector<RecordFit>* fits) {
  std::vector<double> fitted;
  for (const ParameterEstimate& e : job.result.parameters) fitted.push_back(e.value);
  AttributionOptions ao;
  ao.draws = job.config.solve.attribution_draws;
  ao.seed = job.config.solve.seed;
  ao.threads = job.config.solve.num_threads;
  for (size_t i = 0; i < records.size() && i < fits->size(); ++i) {
    std::string why;
    RecordFit& f = (*fits)[i];
    if (!AttributeRecordGap(records[i], job.free, job.config.features, fitted,
                            job.result.uncertainty, ao, &f.gap_attribution, &why)) {
      f.gap_attribution = GapAttribution();
      job.result.uncertainty.warnings.push_back(
          "record " + records[i].name + ": no attribution of the gap by mechanism: " + why);
    }
  }
}
}  // namespace

namespace {
// CalibrationConfig::cage_speed_sd_per_record: one pass over the fitted records; for each, every
// other value of the grid, with the other records' spreads held, refitted from the best fit so
// far (no multi-start, no scans: one full run); a value that lowers the joint cost is kept. The
// kept result carries the original search's starts, scans and initial cost, and the configured
// initial values.
// One full run from the given start: no scans, no multi-start, no bootstrap, profiles or draws.
SolveOptions WarmOptions(const SolveOptions& solve) {
  SolveOptions warm = solve;
  warm.attribution_draws = 0;
  warm.starts = 0;
  warm.refine = 1;
  warm.resonator_scan_points = 0;
  warm.profile.clear();
  warm.bootstrap = 0;
  return warm;
}

// The free parameters starting at `result`'s values.
std::vector<FreeParameter> StartingAt(std::vector<FreeParameter> free,
                                      const CalibrationResult& result) {
  for (size_t i = 0; i < free.size() && i < result.parameters.size(); ++i) {
    free[i].initial = result.parameters[i].value;
  }
  return free;
}

// A warm refit kept as the job's result carries the original search's starts, scans and initial
// cost, and the configured initial values.
void KeepSearchRecord(const CalibrationResult& search, const std::vector<FreeParameter>& free,
                      CalibrationResult* out) {
  out->starts = search.starts;
  out->frequency_scans = search.frequency_scans;
  out->resonator_scan = search.resonator_scan;
  out->resonator_scan_best_hz = search.resonator_scan_best_hz;
  out->cost_initial = search.cost_initial;
  for (size_t i = 0; i < out->parameters.size() && i < free.size(); ++i) {
    const FreeParameter& f = free[i];
    out->parameters[i].spec.initial = f.initial;
    if (i < out->uncertainty.parameters.size()) {
      const double span = f.SolverUpper() - f.SolverLower();
      out->uncertainty.parameters[i].not_moved =
          std::abs(f.ToSolver(out->parameters[i].value) - f.ToSolver(f.initial)) < 1e-6 * span;
    }
  }
}

bool RefineRecordSpreads(CalibrationJob* job, std::string* error) {
  const CalibrationConfig& c = job->config;
  const SolveOptions warm = WarmOptions(c.solve);
  const CalibrationResult search = job->result;
  for (size_t r = 0; r < job->records.size(); ++r) {
    const double held = job->records[r].setup.cage_speed_sd;
    for (double sd : c.cage_speed_sd_grid) {
      if (sd == held) continue;
      std::vector<CalibrationRecord> at = job->records;
      at[r].setup.cage_speed_sd = sd;
      CalibrationResult res;
      if (!TimedCalibrate(at, StartingAt(job->free, job->result), c.features, warm, &res, error,
                          &job->timing)) {
        return false;
      }
      RecordSpreadPoint point{job->records[r].name, sd, res.cost_final, res.converged, false};
      if (res.cost_final < job->result.cost_final) {
        point.kept = true;
        job->records[r].setup.cage_speed_sd = sd;
        job->result = std::move(res);
      }
      job->spread_profile.push_back(point);
    }
  }
  // What the original search found stays in the report, with the configured starts.
  KeepSearchRecord(search, job->free, &job->result);
  return true;
}
}  // namespace

bool RunCalibrationJob(CalibrationJob* job, const JitterProgress& progress, JobFailure* failure) {
  const CalibrationConfig& c = job->config;
  std::string error;
  job->jitter_profile.clear();
  job->timing = JobTiming();
  const auto t0 = std::chrono::steady_clock::now();
  if (c.slip_jitter_grid.empty() && c.cage_speed_sd_grid.empty()) {
    if (!TimedCalibrate(job->records, job->free, c.features, c.solve, &job->result, &error,
                        &job->timing)) {
      return Failed(JobFailure::Kind::kModelFailure, error, failure);
    }
    AddTime("fit", Since(t0), &job->timing.phase_wall_s);
  } else {
    // Slip jitter and the cage-speed spread are random, not differentiable: they are profiled on
    // a grid, a fit at each value (pair), and the best fit (lowest final cost) kept. Each fit is
    // the whole search, or (grid_search: continuation) the first is and each later one a run
    // from the best fit so far.
    const ModelSetup& model = job->records.front().setup;
    const std::vector<double> jitters =
        c.slip_jitter_grid.empty() ? std::vector<double>{model.slip_jitter_rad} : c.slip_jitter_grid;
    const std::vector<double> spreads =
        c.cage_speed_sd_grid.empty() ? std::vector<double>{model.cage_speed_sd} : c.cage_speed_sd_grid;
    bool have = false, kept_warm = false;
    SlipJitterPoint best;
    CalibrationResult first;  // the first point's whole search
    for (double jitter : jitters) {
      for (double sd : spreads) {
        const bool warm = c.grid_continuation && have;
        std::vector<CalibrationRecord> at = job->records;
        for (CalibrationRecord& r : at) {
          r.setup.slip_jitter_rad = jitter;
          r.setup.cage_speed_sd = sd;
        }
        CalibrationResult r;
        SolveOptions solve = warm ? WarmOptions(c.solve) : c.solve;
        solve.attribution_draws = 0;  // the spread is drawn once, for the best point (below)
        if (!TimedCalibrate(at, warm ? StartingAt(job->free, job->result) : job->free, c.features,
                            solve, &r, &error, &job->timing)) {
          return Failed(JobFailure::Kind::kModelFailure, error, failure);
        }
        if (c.grid_continuation && !have) first = r;
        double gap = 0;
        for (const RecordFit& f : r.records) gap += f.gap_rms_calibrated_db * f.gap_rms_calibrated_db;
        gap = std::sqrt(gap / r.records.size());
        const SlipJitterPoint point{jitter, sd, r.cost_final, r.converged, gap, r.cost_initial, warm};
        job->jitter_profile.push_back(point);
        if (progress) progress(point);
        if (!have || r.cost_final < job->result.cost_final) {
          job->result = std::move(r);
          best = point;
          kept_warm = warm;
          have = true;
        }
      }
    }
    if (kept_warm) KeepSearchRecord(first, job->free, &job->result);
    AddTime("spread_grid", Since(t0), &job->timing.phase_wall_s);
    for (std::vector<CalibrationRecord>* set : {&job->records, &job->validation}) {
      for (CalibrationRecord& r : *set) {
        r.setup.slip_jitter_rad = best.slip_jitter_rad;
        r.setup.cage_speed_sd = best.cage_speed_sd;
      }
    }
    if (c.cage_speed_sd_per_record && job->records.size() > 1) {
      const auto t1 = std::chrono::steady_clock::now();
      if (!RefineRecordSpreads(job, &error)) {
        return Failed(JobFailure::Kind::kModelFailure, error, failure);
      }
      AddTime("spread_per_record", Since(t1), &job->timing.phase_wall_s);
    }
    if (c.solve.attribution_draws > 0) {
      const auto t1 = std::chrono::steady_clock::now();
      AttributeGaps(*job, job->records, &job->result.records);
      AddTime("gap_attribution", Since(t1), &job->timing.phase_wall_s);
    }
  }
  // The validation records, predicted with the fitted parameters.
  job->validation_fits.clear();
  const auto t_validation = std::chrono::steady_clock::now();
  if (!job->validation.empty()) {
    std::vector<double> fitted;
    for (const ParameterEstimate& e : job->result.parameters) fitted.push_back(e.value);
    double sn = 0, sc = 0;
    int count = 0;
    for (const CalibrationRecord& r : job->validation) {
      RecordFit f = EvaluateFit(r, job->free, c.features, fitted);
      for (size_t k = 0; k < f.measured_db.size(); ++k) {
        const double nom = k < f.nominal_db.size() ? f.nominal_db[k] : NAN;
        const double cal = k < f.calibrated_db.size() ? f.calibrated_db[k] : NAN;
        sn += (f.measured_db[k] - nom) * (f.measured_db[k] - nom);
        sc += (f.measured_db[k] - cal) * (f.measured_db[k] - cal);
        ++count;
      }
      job->validation_fits.push_back(std::move(f));
    }
    AttributeGaps(*job, job->validation, &job->validation_fits);
    job->validation_gap_rms_nominal_db = std::sqrt(sn / count);
    job->validation_gap_rms_predicted_db = std::sqrt(sc / count);
    AddTime("validation", Since(t_validation), &job->timing.phase_wall_s);
  }
  job->timing.wall_s = Since(t0);
  return true;
}

bool PrepareTwinJob(const CalibrationConfig& config, const std::string& source, TwinJob* job,
                    JobFailure* failure) {
  *job = TwinJob();
  job->config = config;
  const CalibrationConfig& c = job->config;
  const auto bad = [&](const std::string& message) {
    return Failed(JobFailure::Kind::kBadInput, message, failure);
  };
  if (!c.twin.present) return bad(source + ": twin needs a 'twin' section with 'truth'");
  for (const ParameterSpec& p : c.parameters) {
    if (c.twin.truth.count(p.name) == 0) {
      return bad(source + ": twin.truth has no value for the free parameter '" + p.name + "'");
    }
  }
  std::string error;
  // Truth as a free-parameter set (initial = truth).
  std::vector<FreeParameter> truth_set;
  for (const ParameterSpec& p : c.parameters) {
    FreeParameter fp;
    if (!MakeFreeParameter(p.name, c.twin.truth.at(p.name), p.lower, p.upper,
                           p.where + " (twin.truth)", &fp, &error)) {
      return bad(error);
    }
    truth_set.push_back(fp);
  }
  if (!CheckParameterSet(truth_set, &error)) return bad(error);
  // The "measured" record: the model at the truth, with slip jitter and white noise.
  for (const FreeParameter& p : truth_set) job->truth.push_back(p.initial);
  ModelParameters<double> truth_params;
  double gain = 1.0;
  ApplyParameters(truth_set, job->truth.data(), c.model.params,
                  c.model.params.contact_stiffness_n_per_m1_5, &truth_params, &gain);
  ModelSetup setup = c.model.setup;
  setup.slip_jitter_rad = c.twin.slip_jitter_rad;
  setup.seed = c.twin.seed;
  SimulationOptions sim = c.model.simulation;
  sim.duration_s = c.twin.duration_s;
  SimulationResult<double> measured;
  if (!Simulate(setup, truth_params, sim, &measured, &error)) {
    return Failed(JobFailure::Kind::kModelFailure, "twin: the model at the truth fails: " + error,
                  failure);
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
  rec.source = source;
  rec.channel = "DE";
  rec.unit = SignalUnit::kMetersPerSecondSquared;
  rec.fs_hz = measured.output_fs_hz;
  rec.rpm = setup.shaft_rpm;
  rec.samples = measured.acceleration;
  for (double& a : rec.samples) a += noise(rng);
  job->fs_hz = rec.fs_hz;
  CalibrationRecord record;
  if (!PrepareRecord(rec, c.model.setup, c.model.params, c.model.simulation, c.features, &record,
                     &error)) {
    return bad("twin: " + error);
  }
  job->records = {record};
  // Perturbed start: truth·(1 ± offset), alternating signs, inside the bounds.
  for (size_t i = 0; i < truth_set.size(); ++i) {
    const double sign = i % 2 == 0 ? 1.0 : -1.0;
    double start = truth_set[i].initial * (1.0 + sign * c.twin.start_offset);
    start = std::clamp(start, truth_set[i].lower, truth_set[i].upper);
    FreeParameter fp;
    if (!MakeFreeParameter(truth_set[i].name, start, truth_set[i].lower, truth_set[i].upper,
                           c.parameters[i].where, &fp, &error) ||
        !ApplyParameterPrior(c.parameters[i], &fp, &error)) {
      return bad(error);
    }
    fp.mechanism = c.parameters[i].mechanism;
    job->free.push_back(fp);
  }
  return true;
}

bool RunTwinJob(TwinJob* job, JobFailure* failure) {
  const CalibrationConfig& c = job->config;
  std::string error;
  if (!Calibrate(job->records, job->free, c.features, c.solve, &job->result, &error)) {
    return Failed(JobFailure::Kind::kModelFailure, error, failure);
  }
  job->parameters.clear();
  for (size_t i = 0; i < job->result.parameters.size(); ++i) {
    const ParameterEstimate& e = job->result.parameters[i];
    TwinParameter p;
    p.name = e.spec.name;
    p.truth = job->truth[i];
    p.start = e.spec.initial;
    p.recovered = e.value;
    p.std_error = e.std_error;
    p.relative_error = (e.value - p.truth) / p.truth;
    p.truth_in_ci95 = e.ci95_low <= p.truth && p.truth <= e.ci95_high;
    p.identified = std::isfinite(e.std_error) && e.std_error < 0.25 * std::fabs(e.value);
    job->parameters.push_back(p);
  }
  return true;
}

}  // namespace bearingcal
