// Calibration configs: what to fit, to which records, how; and the preparation of their records.
//
// A calibration config (configs/calibrations/*.yaml; every key in docs/configs.md):
//   model: ../runs/cwru_131_outer_007.yaml  # a run config: bearing, rig, operating point, defect …
//   records:                            # calibrate only; one or more, fitted jointly
//     - path: ${BEARINGCAL_DATA_DIR}/131.mat
//       channel: DE                     # optional (DE)
//       radial_load_n: 500              # optional: this record's load (else the model's)
//       defect_length_in: 0.021         # optional: this record's defect length (else the model's)
//   validation_records:                 # optional, same form: predicted with the fit, not fitted
//   calibration:
//     family: bpfo                      # bpfo | bpfi | bsf2
//     harmonics: 5
//     band: protrugram                  # protrugram | kurtogram | LO:HI
//     segment_s: 1.0
//     shape_bands: 8
//     noise_floor_db: 0.25
//     derivatives: autodiff             # autodiff | central
//     starts: 8                         # Latin-hypercube multi-start points
//     start_iterations: 6
//     refine: 2
//     max_iterations: 30
//     seed: 1
//     threads: 2
//     slip_jitter_grid_rad: [0.01, 0.05]  # optional: profile the (random) slip jitter on a grid
//     parameters:                       # the free ones; everything else stays at the model's
//       - {name: resonator_frequency_hz, lower: 1000, upper: 5900}   # initial: the band centre
//       - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.3}
//   twin:                               # twin only
//     duration_s: 8                     # the synthetic "measured" record
//     noise_rms_fraction: 0.2           # white noise RMS / signal RMS
//     slip_jitter_rad: 0.01
//     seed: 7
//     start_offset: 0.3                 # the fit starts at truth·(1 ± 0.3), signs alternating
//     truth: {resonator_frequency_hz: 3000, resonator_damping_ratio: 0.04}
#ifndef BEARINGCAL_WORKFLOWS_CALIBRATION_CONFIG_H_
#define BEARINGCAL_WORKFLOWS_CALIBRATION_CONFIG_H_

#include <map>
#include <string>
#include <vector>

#include "calibrate/calibration.h"
#include "workflows/run_config.h"

namespace bearingcal {

struct RecordSpec {
  std::string path, channel = "DE";
  double radial_load_n = 0;  // 0: the model's
  // This record's defect length (the CWRU fault diameter), m; 0: the model's. The only change a
  // prediction of another defect size needs (e.g. 234, 0.021 in, from a fit of 130-133).
  double defect_length_m = 0;
};

struct ParameterSpec {
  std::string name;
  bool has_initial = false;
  double initial = 0, lower = 0, upper = 0;
  std::string where;  // "FILE:LINE" of its entry
  // prior: {median, factor} (log-normal, positive parameters) or {mean, sd} (normal); none when
  // prior_kind is empty.
  std::string prior_kind;  // "", "lognormal", "normal"
  double prior_center = 0, prior_spread = 0;  // median and factor, or mean and sd
  std::string prior_source;                    // where the figure comes from (report.json)
  std::string mechanism;  // the gap attribution's mechanism; empty: the parameter's default
};

struct TwinSpec {
  bool present = false;
  double duration_s = 8.0, noise_rms_fraction = 0.2, slip_jitter_rad = 0.01, start_offset = 0.3;
  unsigned seed = 7;
  std::map<std::string, double> truth;
};

struct CalibrationConfig {
  std::string path;
  std::string text;  // the file's bytes as loaded (report.json keeps them as config_text)
  RunConfig model;
  std::vector<RecordSpec> records;
  std::vector<RecordSpec> validation_records;  // predicted with the fit, not fitted
  FeatureOptions features;
  SolveOptions solve;
  std::vector<ParameterSpec> parameters;
  // Slip jitter values to profile (a full fit at each; the best kept); empty: the model's.
  std::vector<double> slip_jitter_grid;
  // Cage-speed spreads (fractions) to profile the same way (calibration.cage_speed_sd_grid_percent);
  // with both grids, every pair is fitted.
  std::vector<double> cage_speed_sd_grid;
  // After the shared grid, each record's own spread from that grid (calibration.
  // cage_speed_sd_per_record): one pass over the records, each value refitted from the best fit
  // with the other records' spreads held, kept where the joint cost falls (RunCalibrationJob).
  // Slip is a property of the running condition: load and speed differ between records.
  bool cage_speed_sd_per_record = false;
  // How the grid's points are fitted (calibration.grid_search): false ("full"), each gets the
  // whole search (scans, multi-start, refine); true ("continuation"), the first point gets it and
  // each later one one full run from the best fit so far, as the per-record refits do.
  bool grid_continuation = false;
  // Each record's mean cage slip taken from its own tracked fault frequency (calibration.mean_slip:
  // record) instead of the run config's.
  bool mean_slip_from_record = false;
  // At most this much of each record is read and analysed (its start), s: bounded memory for
  // long records (calibration.max_record_s).
  double max_record_s = 120.0;
  TwinSpec twin;
};

// Loads and validates a calibration config (every problem reported at once, with file, line and
// key): unknown keys, unknown parameter names, bounds, a record file that does not exist, a
// twin truth for a parameter that is not free. Nothing is simulated.
bool LoadCalibrationConfig(const std::string& path, CalibrationConfig* config, std::string* error);

// Puts the prior of `spec` (if any) on fp, in its solver variable; false with a message naming
// the entry for a prior outside the bounds or of the wrong kind for the parameter's scale
// ({median, factor} for a log-scaled parameter, {mean, sd} for a linear one).
bool ApplyParameterPrior(const ParameterSpec& spec, FreeParameter* fp, std::string* error);

// The free parameters of `config`, each with its bounds; a parameter without an initial value
// starts at band_centre_hz clamped to its bounds (meant for resonator_frequency_hz). Fails with
// the entry's FILE:LINE for an unknown name, bad bounds or a set that cannot be fitted together.
bool MakeFreeParameters(const CalibrationConfig& config, double band_centre_hz,
                        std::vector<FreeParameter>* free, std::string* error);

// Reads and analyses the records of `specs` (each with its own radial load, if given) for
// `config`: at most config.max_record_s of each, its band, measured features and the model's
// segment. Appends to *out.
bool PrepareRecords(const CalibrationConfig& config, const std::vector<RecordSpec>& specs,
                    std::vector<CalibrationRecord>* out, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_CALIBRATION_CONFIG_H_
