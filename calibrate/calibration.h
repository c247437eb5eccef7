// Calibration of the model against measured envelope spectra with Ceres.
//
// What is fitted to what (and why):
//   * The measured record is analysed once: its demodulation band is chosen on it (Protrugram by
//     default, or fixed) and frozen; the fault family's fundamental is tracked on the whole
//     record (the measured slip); the record is cut into segments of segment_s (1 s) whose spread
//     gives the noise of each feature.
//   * Features, the same for measured and simulated signals (signal/envelope.h, one code path):
//       - line levels L_n = 10 log10 Σ_{|f_k − n f*| ≤ w} a_k² (dB re 1 (m/s²)²) of the SES of the
//         band, n = 1 … K (K = 5): the power of harmonic n's main lobe, so a line between two
//         bins reads as one on a bin. f* is the tracked fundamental for the record, the model's
//         fault frequency for the simulation ("matched by harmonic order"), w = 2 bins;
//       - band shape S_j: the level of the fundamental's SES line in J = 8 sub-bands evenly
//         spread across the band (width max(B/J, 3 f), overlapping if need be), in dB, minus
//         their mean: where across the band the fault modulation lives. The overall level is in
//         the line levels already; the shape is what places and widens the resonance, so it pins
//         the resonator frequency and damping, which the line levels alone trade against each
//         other. It is taken on the SES, not on the power spectrum, because stationary noise
//         fills a power spectrum but barely an SES line.
//       - Noise: the measured SES floor under each line window (median of the neighbourhood) is
//         added to the simulated, noise-free line power, so both sides read line + floor.
//   * Residuals r = (feature_measured − feature_simulated)/σ, σ = max(s·√(1/S + 1/R), floor_db)
//     with s the segments' standard deviation and S their number: the measured mean has the
//     error s/√S, and the mean of R simulated realisations (FeatureOptions::realisations, 1 by
//     default) scatters as R measured segments do (s/√R);
//     floor_db = 0.25 dB. Whitened so, 2·cost is χ² and the Ceres covariance is the parameters'
//     covariance.
//   * The simulation runs at the record's speed and rate for segment_s after the transient, with
//     the run config's slip jitter and seed (fixed, so the cost is a deterministic function of
//     the parameters; without jitter the model's spectrum is a pure line spectrum that no real
//     record has). Its segment is one realisation (or R, averaged, each with its own seed), so σ
//     includes its scatter (above). A free psd_background adds a white background to the
//     simulated spectrum bands (calibrate/features.h).
//   * Several records are fitted jointly: one residual block per record on the one shared
//     parameter block; Ceres evaluates the blocks on num_threads threads.
//
// Derivatives: automatic differentiation through the templated model and RK4 (the simulation in
// Jet of model/scalar.h: one run of Jet4 for at most kNarrowJetWidth free parameters, of Jet6
// for at most kMidJetWidth, else ⌈free/kJetWidth⌉ runs of Jet 8), the FFTs run per derivative
// channel; or
// central differences (config `derivatives: central`). A simulation that fails (divergence, no
// equilibrium) or yields a non-finite feature makes Evaluate return false: Ceres rejects the step.
// Where only the transfer path (with the gain or the background) is free, the bearing is
// integrated once per record and realisation in double and each evaluation replays its force
// through the path modes (model/simulator.h ReplayPath; SolveOptions::replay_bearing). Each
// residual block remembers its last point, so Ceres' repeated requests for it (line search,
// candidate, accepted step) cost one Jacobian (SolveOptions::evaluation_memo). Each stage's wall
// time is kept (CalibrationResult::stage_wall_s).
//
// Solving: solver variables are scaled (calibrate/parameters.h) and bounded. Start: the
// configured initial values, with the resonator frequency (when free) from a scan of the cost
// over frequencies around the measured band and each free path-mode frequency from a scan over
// its bounds; then a Latin-hypercube multi-start over the bounds
// (seeded, N starts, each a short Levenberg–Marquardt run, in parallel), and a full LM from the
// best `refine` (the configured start among them). Every start's final cost is reported. After
// the analysis at the optimum, each record's gap is attributed to mechanisms
// (calibrate/gap_attribution.h).
#ifndef BEARINGCAL_CALIBRATE_CALIBRATION_H_
#define BEARINGCAL_CALIBRATE_CALIBRATION_H_

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "calibrate/features.h"
#include "calibrate/gap_attribution.h"
#include "calibrate/parameters.h"
#include "calibrate/uncertainty.h"
#include "ceres/cost_function.h"
#include "data/recording.h"
#include "model/simulator.h"
#include "signal/band_selection.h"
#include "signal/envelope.h"
#include "model/scalar.h"

namespace bearingcal {

// One record to fit: its features and the model set up at its operating point.
struct CalibrationRecord {
  std::string name;
  MeasuredFeatures features;
  ModelSetup setup;                // speed from the record
  ModelParameters<double> base;    // the config's parameters (radial load of this record)
  SimulationOptions simulation;    // output rate = the record's; duration = segment_s
  double contact_stiffness_base = 0;
};

// Analyses `recording` (MeasureFeatures) and sets the model up at its operating point: speed and
// rate from the recording, the run config's slip jitter,
// duration segment_s. `setup`, `base`, `simulation`
// come from the run config; contact_stiffness_base is the K_b a contact_stiffness_scale
// multiplies (the config's). Fails with a message if the recording has no speed, or
// MeasureFeatures fails.
bool PrepareRecord(const Recording& recording, const ModelSetup& setup,
                   const ModelParameters<double>& base, const SimulationOptions& simulation,
                   const FeatureOptions& features, CalibrationRecord* out, std::string* error);

struct SolveOptions {
  bool autodiff = true;      // false: central differences
  int starts = 8;            // multi-start points (0: only the configured start)
  int start_iterations = 8;  // LM iterations per multi-start point
  int refine = 2;            // full LM runs from the best starts
  int max_iterations = 50;
  unsigned seed = 1;
  int num_threads = 2;
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-6;
  // Points of the resonator-frequency scan of the start (log-spaced over 0.7·band low … 1.3·band
  // high within the bounds), and of each free path-mode frequency's (over its bounds, one mode
  // after the other); ≤ 1: no scan.
  int resonator_scan_points = 24;
  // Segment bootstrap: refits on B resamples (with replacement) of each record's segments, from
  // the optimum, bootstrap_iterations LM iterations each, seeded (seed, b), in parallel. 0: none.
  int bootstrap = 0;
  int bootstrap_iterations = 10;
  // Draws from the covariance for the uncertainty of each record's gap attribution
  // (calibrate/gap_attribution.h); 0: the shares without their spread.
  int attribution_draws = 16;
  // kMeasured: residuals whitened by the measured noise, covariance (JᵀJ)⁻¹; kEstimated: scaled
  // by σ̂² = 2·cost/(m − n) (calibrate/uncertainty.h). Applies to the reported errors.
  NoiseScaling noise_scaling = NoiseScaling::kMeasured;
  // Profile likelihood of these free parameters (names): profile_points grid points over ±4
  // linearised σ (or the bounds), profile_iterations LM iterations each with the others free.
  std::vector<std::string> profile;
  int profile_points = 9;
  int profile_iterations = 10;
  // Trial steps of Ceres' projected line search when a step leaves the bounds (each one a
  // Jacobian evaluation). Ceres' default is 20; on CWRU 131 with six free parameters 2 reaches
  // the same optimum (cost 3534 vs 3531) with 57 instead of 94 Jacobians, while 1 stops early.
  int line_search_iterations = 2;
  // Each residual block remembers its last successful evaluation, so that the point Ceres
  // evaluates three times per iteration (line search, candidate cost, accepted step) costs one
  // Jacobian. false: every request re-evaluates (for the benchmarks' before/after; the results
  // agree to rounding, ~1e-14 relative, as the Jet and double evaluations round differently).
  bool evaluation_memo = true;
  // Where only the transfer path (with the gain or the spectrum's background) is free, integrate
  // the bearing once per record and realisation and replay its force through the path at each
  // evaluation (the path is one-way). false: every evaluation integrates the bearing (for the
  // benchmarks' before/after; the results agree to ~1e-11 relative).
  bool replay_bearing = true;
  // A fit of at most kNarrowJetWidth (4) free parameters takes its Jacobian in one pass of the
  // narrow Jet (model/scalar.h Jet4), one of at most kMidJetWidth (6) in one pass of Jet6, instead
  // of Jet 8. false: always Jet 8 (for the benchmarks' before/after; the results are bit for bit
  // the same on calibrate_131.yaml).
  bool narrow_jet = true;
  // Fault injection, for tests: the simulated features are NaN at the physical values (of the
  // free parameters, in order) where it returns true, as a model that breaks down there would
  // give. Such evaluations fail like any other (see CalibrationResult::failed_evaluations).
  std::function<bool(const std::vector<double>& values)> inject_nan;
};

struct StartOutcome {
  std::vector<double> start;   // physical values
  std::vector<double> final;   // physical values
  double cost = 0;
  bool ok = false;             // the evaluation at the start succeeded
  std::string termination;
  int iterations = 0;
};

struct ParameterEstimate {
  FreeParameter spec;
  double value = 0;
  double std_error = 0;     // physical units (delta method); NaN if not determined
  double ci95_low = 0, ci95_high = 0;
  bool at_bound = false;
  // Segment bootstrap (NaN without one): standard deviation and 2.5/97.5 % percentiles of the
  // refitted values, physical units.
  double bootstrap_std = std::numeric_limits<double>::quiet_NaN();
  double bootstrap_low = std::numeric_limits<double>::quiet_NaN();
  double bootstrap_high = std::numeric_limits<double>::quiet_NaN();
};

struct ProfileLikelihood {
  std::string name;
  std::vector<double> values, costs;  // physical values of the grid, minimised cost at each
  double low = 0, high = 0;           // where the cost stays within 1.92 of its minimum
  bool low_open = false, high_open = false;  // the interval reaches the grid's end on that side
};

struct RecordFit {
  std::string name;
  std::vector<double> measured_db, nominal_db, calibrated_db, sigma_db;  // line levels, K
  std::vector<double> shape_measured_db, shape_nominal_db, shape_calibrated_db;
  // The spectrum's band levels (FeatureOptions::psd_bands; empty without them).
  std::vector<double> psd_measured_db, psd_nominal_db, psd_calibrated_db;
  double gap_rms_nominal_db = 0, gap_rms_calibrated_db = 0;  // over the K line levels
  // Attribution of the change nominal → calibrated, one parameter at a time: attribution_db[j][k]
  // is the change of line level k when parameter j alone moves from its nominal to its fitted
  // value (the others nominal); interaction_db[k] is what the one-at-a-time moves do not add up to.
  std::vector<std::vector<double>> attribution_db;
  std::vector<double> interaction_db;
  // The RMS gap's change nominal → calibrated by mechanism, order-averaged, with its spread over
  // draws from the fit's covariance (AttributeRecordGap); method empty if it was not computed.
  GapAttribution gap_attribution;
  // SES of the band: measured (mean over segments) and simulated (one segment) at the nominal
  // and the calibrated values, on the measured segments' frequency grid; fault fundamentals.
  std::vector<double> ses_frequency_hz, ses_measured, ses_nominal, ses_calibrated;
  double fault_hz_measured = 0, fault_hz_model = 0;
};

// The start's scan of one path-mode frequency (Calibrate's stage 2): the cost at each frequency
// with the other parameters at the start, and the frequency the fit then starts from (the
// configured start when no point beats it).
struct FrequencyScan {
  std::string parameter;
  std::vector<std::pair<double, double>> points;  // (Hz, cost; ∞ where the model failed)
  double start_hz = 0, best_hz = 0;
};

struct CalibrationResult {
  std::vector<ParameterEstimate> parameters;
  std::vector<StartOutcome> starts;
  std::vector<RecordFit> records;
  std::string termination;
  bool converged = false;
  int iterations = 0;
  int residual_evaluations = 0, jacobian_evaluations = 0;  // Ceres' requests, best full run
  // Jacobians the model computed over the whole calibration (every stage, record and thread;
  // the memo of SolveOptions::evaluation_memo answers the repeated requests without one).
  long model_jacobians = 0;
  double cost_initial = 0, cost_final = 0;
  int num_residuals = 0;
  double wall_s = 0;
  // Wall time of each stage that ran, in order (prepare, start check, frequency scan, multi-start,
  // refine, covariance, bootstrap, profiles, record fits, gap attribution): where a user waits.
  std::vector<std::pair<std::string, double>> stage_wall_s;
  // Flags, χ², the covariance (covariance_ok, its message, the correlations) and the
  // identifiability (uncertainty.h): the one covariance state of the fit.
  UncertaintyReport uncertainty;
  std::vector<double> trace;  // cost after each iteration of the best full run (0: the start)
  std::vector<std::vector<double>> bootstrap_values;  // B × n physical values of the refits
  std::vector<ProfileLikelihood> profiles;
  std::vector<std::pair<double, double>> resonator_scan;  // (f_r Hz, cost) of the start's scan
  double resonator_scan_best_hz = 0;                       // 0 if no scan
  std::vector<FrequencyScan> frequency_scans;              // the path modes', in order
  // Model evaluations that failed (the simulation refused or diverged, or a feature was not
  // finite) over the whole calibration: the solver rejected those steps and starts (Ceres treats
  // a failed evaluation as an infinite cost and shrinks its trust region). The distinct messages,
  // the first 5 in alphabetical order (so the report does not depend on thread timing).
  int failed_evaluations = 0;
  std::vector<std::string> failure_messages;
};

// The warnings of free path modes whose fitted frequency (fitted[i], physical) lies outside the
// spectrum feature's range (features.psd_lo_hz .. psd_hi_hz; none without psd_bands): only the
// SES lines and the band shape see such a mode, which pin its frequency and damping weakly. In
// the four-mode path twins a mode at 1.9 kHz with the range from 2 kHz missed its 95 % interval
// in up to half of 20 runs; with the range from 1.5 kHz the intervals held it in 18-19. Calibrate
// adds them to the report's warnings.
std::vector<std::string> PathModeRangeWarnings(const std::vector<FreeParameter>& free,
                                               const FeatureOptions& features,
                                               const std::vector<double>& fitted);

// Fits `free` to the records. False with a message for a bad setup (no records, no free
// parameters, the nominal model failing on a record); a fit that does not converge still
// returns true with converged = false.
bool Calibrate(const std::vector<CalibrationRecord>& records,
               const std::vector<FreeParameter>& free, const FeatureOptions& features,
               const SolveOptions& options, CalibrationResult* result, std::string* error);

// The residuals of one record at physical values `values` (for tests, benchmarks and reports);
// jacobian (row-major, residuals × free, w.r.t. the solver variables) if not null.
bool EvaluateRecord(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                    const FeatureOptions& features, const std::vector<double>& values,
                    std::vector<double>* residuals, std::vector<double>* jacobian,
                    std::string* error);

// The measured, nominal and calibrated features of one record: `nominal` and `fitted` are
// physical values of `free` (the record's own config values and the fit). A record that is not
// fitted (a validation record) gets its prediction so.
RecordFit EvaluateFit(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                      const FeatureOptions& features, const std::vector<double>& fitted);

// The shares of the record's gap change (EvaluateFit's nominal → `fitted`) by mechanism
// (calibrate/gap_attribution.h). The draws use `uncertainty`'s covariance widened to
// max(1, reduced χ²) times the measured noise (none without a covariance); `options` gives their
// number, seed and threads. False with a message if the model fails at the nominal, the fitted
// or an intermediate point.
bool AttributeRecordGap(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                        const FeatureOptions& features, const std::vector<double>& fitted,
                        const UncertaintyReport& uncertainty, AttributionOptions options,
                        GapAttribution* out, std::string* error);

// The autodiff cost function of one record on one parameter block (the solver variables z of
// `free`), as Calibrate builds it; for ceres::GradientChecker and benchmarks. The arguments must
// outlive it.
std::unique_ptr<ceres::CostFunction> MakeRecordCost(const CalibrationRecord& record,
                                                    const std::vector<FreeParameter>& free,
                                                    const FeatureOptions& features);

}  // namespace bearingcal

#endif  // BEARINGCAL_CALIBRATE_CALIBRATION_H_
