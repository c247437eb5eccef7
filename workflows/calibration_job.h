// The calibration job and the twin experiment: what `bearingcal calibrate` and `bearingcal twin`
// do between loading the config and writing the report, as library calls with typed results
// (reports/calibration_json.h turns them into report.json; app/calibrate_command.cc prints and
// maps failures to exit codes).
//
// Each runs in two steps, so that a program can make its output folder between them (after every
// check of the input, before the long fit):
//   PrepareCalibrationJob: the records (read, band, measured features), the validation records,
//     the free parameters (resonator_frequency_hz defaulting to the band centre);
//   RunCalibrationJob: the fit (calibrate/calibration.h), or one fit per slip-jitter value of
//     calibration.slip_jitter_grid (and cage-speed spread) with the lowest final cost kept (slip
//     is random, not differentiable); with cage_speed_sd_per_record, then each record's own
//     spread from the grid (one pass of warm refits, spread_profile); then the validation records
//     predicted with the fitted parameters.
//   PrepareTwinJob: the truth as a parameter set, the "measured" record simulated at the truth with
//     the twin's slip jitter and white noise, and the perturbed start truth·(1 ± start_offset)
//     with alternating signs, inside the bounds;
//   RunTwinJob: the fit, and per parameter the recovered value against the truth.
//
// Example:
//   CalibrationConfig config;
//   LoadCalibrationConfig("configs/calibrations/calibrate_131.yaml", &config, &error);
//   CalibrationJob job;
//   JobFailure failure;
//   if (!PrepareCalibrationJob(config, {}, &job, &failure) ||
//       !RunCalibrationJob(&job, nullptr, &failure)) { ... failure.message ... }
//   // job.result.parameters, job.validation_fits, ...
#ifndef BEARINGCAL_WORKFLOWS_CALIBRATION_JOB_H_
#define BEARINGCAL_WORKFLOWS_CALIBRATION_JOB_H_

#include <functional>
#include <string>
#include <vector>

#include "calibrate/calibration.h"
#include "workflows/calibration_config.h"

namespace bearingcal {

// Why a job could not be run: the input (config, records, parameters) or the model (it cannot be
// simulated as configured, or the solver could not start).
struct JobFailure {
  // kInadequate: a record is inconsistent with the model's defect (CheckAdequacy); the job's
  // `adequacy` says which and why.
  enum class Kind { kBadInput, kModelFailure, kInadequate };
  Kind kind = Kind::kBadInput;
  std::string message;
};

// Fit this recording instead of the config's records. channel: the config's first record's
// unless given; its radial load is kept.
struct RecordOverride {
  std::string path;
  std::string channel;
};

// One point of the slip-jitter profile: a full fit at that jitter.
struct SlipJitterPoint {
  double slip_jitter_rad = 0.0;
  double cage_speed_sd = 0.0;  // the cage-speed spread of the point (a fraction)
  double cost_final = 0.0;
  bool converged = false;
  double gap_rms_calibrated_db = 0.0;  // RMS over the fitted records' calibrated gaps
  // The cost where the point's fit started: the configured start's for a whole search, the best
  // fit so far's (at this point's values) for a continuation run.
  double cost_start = 0.0;
  bool continued = false;  // grid_search: continuation, a run from the best fit so far
};

// One refit of the per-record cage-speed spread (CalibrationConfig::cage_speed_sd_per_record):
// `record`'s spread set to `cage_speed_sd`, the others' held, the joint fit warm-started.
struct RecordSpreadPoint {
  std::string record;
  double cage_speed_sd = 0.0;
  double cost_final = 0.0;
  bool converged = false;
  bool kept = false;  // it lowered the joint cost, and the record keeps this spread
};

// What a calibration job spent, over all of its fits (CalibrationJob::timing).
struct JobTiming {
  int fits = 0;                // full calibrations (Calibrate calls)
  long model_jacobians = 0;    // summed over them
  double wall_s = 0;           // RunCalibrationJob, start to end
  // Each stage's wall time (CalibrationResult::stage_wall_s) summed over the fits, first-seen order.
  std::vector<std::pair<std::string, double>> stage_wall_s;
  // The job's own phases, which add up to about wall_s: "fit" (a job without a grid), "spread_grid"
  // (a full fit per grid point), "spread_per_record" (the warm refits of each record's spread),
  // "gap_attribution" (of the kept fit, after a grid), "validation" (the predicted records).
  std::vector<std::pair<std::string, double>> phase_wall_s;
};

struct CalibrationJob {
  CalibrationConfig config;                   // as run (records replaced by an override)
  RecordOverride record_override;             // path empty: none
  std::vector<CalibrationRecord> records;     // fitted; slip jitter set to the value kept
  std::vector<CalibrationRecord> validation;  // predicted, not fitted
  std::vector<FreeParameter> free;
  CalibrationResult result;
  std::vector<SlipJitterPoint> jitter_profile;  // empty unless config.slip_jitter_grid
  std::vector<RecordSpreadPoint> spread_profile;  // empty unless config.cage_speed_sd_per_record
  // The adequacy of each fitted record (calibrate/features.h), in the order of `records`.
  std::vector<Adequacy> adequacy;
  std::vector<RecordFit> validation_fits;       // one per validation record
  double validation_gap_rms_nominal_db = 0.0;   // over every validation line
  double validation_gap_rms_predicted_db = 0.0;
  // The whole job's cost (RunCalibrationJob): every full calibration it ran (one, or one per
  // point of the spread/jitter grid plus the per-record refits), their stages summed, and the wall
  // time from the first fit to the last prediction. `result` keeps the kept fit's own figures.
  JobTiming timing;
};

// Called after each point of the slip-jitter profile (may be empty).
using JitterProgress = std::function<void(const SlipJitterPoint&)>;

bool PrepareCalibrationJob(const CalibrationConfig& config, const RecordOverride& override_record,
                           CalibrationJob* job, JobFailure* failure);
bool RunCalibrationJob(CalibrationJob* job, const JitterProgress& progress, JobFailure* failure);

// One free parameter of a twin: the truth, where the fit started and what it recovered.
struct TwinParameter {
  std::string name;
  double truth = 0.0, start = 0.0, recovered = 0.0, std_error = 0.0;
  double relative_error = 0.0;  // (recovered − truth) / truth
  bool truth_in_ci95 = false;
  bool identified = false;  // a finite standard error under 25 % of the value
};

struct TwinJob {
  CalibrationConfig config;
  std::vector<double> truth;                // per free parameter, in config order
  std::vector<CalibrationRecord> records;   // the one simulated "measured" record
  std::vector<FreeParameter> free;          // starting at the perturbed start
  double fs_hz = 0.0;                       // of the simulated record
  CalibrationResult result;
  std::vector<TwinParameter> parameters;    // after RunTwinJob
};

// `source` names the twin's record in reports (the config path as the user gave it).
bool PrepareTwinJob(const CalibrationConfig& config, const std::string& source, TwinJob* job,
                 JobFailure* failure);
bool RunTwinJob(TwinJob* job, JobFailure* failure);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_CALIBRATION_JOB_H_
