// The seed paper's vibration studies (its Figures 20–26): how the amplitude of the outer-race fault
// family (BPFO and its 2× and 3× harmonics) in the envelope spectrum of the simulated response
// changes with shaft speed, bearing load and sliding friction. Each condition is a full run of the
// 5-DOF model (model/simulator.h) analysed with the project's envelope analysis
// (signal/envelope.h), the same chain that is applied to measured records; the result is written
// as a CSV table, an SVG plot and a Markdown summary that compares the trend with the paper's.
//
// Studies (VibrationStudyNames()), with the paper's conditions as defaults (seed paper §6):
//   bpfo_vs_speed      Figs 20–22: 1800, 2000, 2200, 2400 rpm at 500 N and at 1500 N, μ = 0
//                      ("Ff = 0"); one series per load
//   bpfo_vs_load       Fig. 23: 500–3000 N in 100 N steps at 1772 rpm, μ = 0
//   friction_vs_speed  Figs 24–25: 1800–2400 rpm at 1500 N, μ = 0 and μ = friction_coefficient
//   friction_vs_load   Fig. 26: 500–4000 N in 250 N steps at 1772 rpm, μ = 0 and μ > 0 (the paper
//                      describes the trend beyond 3000 N, so the sweep goes past it)
// Every study is the grid speeds × loads × friction coefficients; speeds_rpm and loads_n replace
// the study's default axis and series (empty: the defaults above).
//
// The base run. Every condition starts from one run config (options.config; by default
// configs/runs/cwru_198_outer_014.yaml: SKF 6205, the 0.014 in outer-race defect at the bottom of
// the load zone, the Sawalhi-type rig with its resonator at 3.3 kHz, the bearing-load path of
// docs/model.md §5, slip jitter with a fixed seed) loaded with LoadRunConfig (workflows/run_config.h), and
// overrides only:
//   setup.shaft_rpm            the condition's speed;
//   params.radial_load_n       the condition's load (the load the bearing carries with
//                              `bearing_load_n`, the shaft force with `shaft_force_n`; the CSV
//                              reports both as solved);
//   params.friction_coefficient  μ of the condition (the config's own μ is not used);
//   simulation.duration_s      options.duration_s;
// and, so that the speed is changed consistently: a configured entrainment speed u₀ (the paper's
// 3 m/s at 1772 rpm) becomes u₀·rpm/rpm₀ (scale_entrainment_with_speed; the kinematic default
// follows the speed by itself), and a `damping_excitation: shaft` frequency follows the speed (the
// default, 2π·BPFO, does by itself, so the contact damping C = (η/ω_exc)k_t falls as 1/rpm).
//
// Amplitude measurement. The response (the sensor signal of the config, by default the resonator
// acceleration in m/s²) is demodulated in ONE band for every condition of a study, so that trends
// are not changed by band selection: by default f_r(1 ± 0.3) with f_r = √(k_r/m_r)/2π the rig's
// resonator frequency (2310–4290 Hz for the 3.3 kHz resonator; the coupled resonator mode, 3.55
// kHz at 500 N, lies inside), clipped to lie above (harmonics + 1)·BPFO_max·(1 + slip_tolerance)
// and below the simulator's anti-alias passband edge 0.8·fs/2; band_lo_hz/band_hi_hz replace it.
// The report is the ENVELOPE spectrum — the spectrum of |z|, z the analytic signal of the
// band-passed record (ComputeEnvelopeSpectrum with squared = false) — in m/s², not the squared
// envelope spectrum: its line at k·BPFO is the amplitude of the k-th Fourier component of the
// envelope, in the signal's own unit, so levels of different conditions compare linearly. The
// window is flat-top (amplitudes within 0.2 % wherever the line falls between bins). Harmonic k's
// amplitude is the largest bin within k·BPFO·(1 ± slip_tolerance) (at least ±3 bins), its
// frequency refined by a parabola through three bins; BPFO is the kinematic value at the
// condition's speed (the simulated cage does not slip on average: the jitter is zero-mean). dB are
// 20 log10(A / 1 m/s²).
//
// What the model's equations predict (tests/vibration_studies_test.cc checks each):
//   * Speed: a ball crossing the spall loses ΔQ of its load for a transit time ∝ 1/rpm; the force
//     pulse is shorter than the resonator period, the resonator's share of it grows as the pulse
//     shortens, the impacts come BPFO ∝ rpm times a second, and the loss-factor damping falls as
//     1/rpm: the envelope lines rise with speed.
//   * Load: ΔQ = K[δ^{3/2} − (δ − H_r)^{3/2}] for a ball whose overlap δ exceeds the drop H_r
//     (3.3 µm): ΔQ ≈ 1.5 K δ^{1/2} H_r ∝ Q^{1/3} for δ ≫ H_r; the lines rise with load, ever more
//     slowly.
//   * Friction: F_t = μQ acts along the tangent (−sin θ, cos θ), which is horizontal at the defect
//     (θ = 270°); the sensor is vertical. Friction tilts the load vector by α ≈ μ ΣQ/W, moving the
//     load centre off the defect, which lowers the defect ball's load by O(α²); a first-order term
//     survives only through what is not mirror-symmetric about the vertical (the direction of
//     travel; the spall's ramp entry and step exit). Measured at 1500 N: Δ ≈ −(0.28 μ + 3.6 μ²) dB,
//     −0.023 dB at μ = 0.05: friction lowers the lines, by a fraction of a per cent.
//
// Files, in out_dir (created if needed): <name>.csv, <name>.svg (if options.plot), <name>.md,
// staged and renamed only when all are written (StagedStudyFiles, studies/studies.h). The CSV has one
// header line and one row per condition, in grid order (series, then axis); columns:
//   study, series, rpm, bearing_load_n, shaft_force_n, friction_coefficient, bpfo_hz,
//   h<k>_hz, h<k>_amplitude_m_s2, h<k>_db (k = 1 … harmonics; found frequency, envelope amplitude,
//   dB re 1 m/s²), rms_m_s2, peak_m_s2, kurtosis (of the signal), max_ball_load_n,
//   loaded_balls, contact_constant_n_per_m1_5, contact_damping_n_s_per_m, entrainment_speed_m_s,
//   band_lo_hz, band_hi_hz, resolution_hz, duration_s, step_s
//
// Regenerate from the command line: bearingcal study --name=bpfo_vs_speed --out_dir=out/studies
//
// Example:
//   VibrationStudyOptions options;            // the paper's conditions, the project's 0.014 in run
//   options.plot = GnuplotAvailable(nullptr);
//   VibrationStudyResult result;
//   std::string error;
//   if (!RunVibrationStudy("bpfo_vs_speed", options, "out/studies", &result, &error)) {
//     std::cerr << error << "\n";
//   } else {
//     std::cout << result.output.summary_markdown;  // also out/studies/bpfo_vs_speed.md
//   }
#ifndef BEARINGCAL_STUDIES_VIBRATION_STUDIES_H_
#define BEARINGCAL_STUDIES_VIBRATION_STUDIES_H_

#include <string>
#include <vector>

#include "studies/studies.h"

namespace bearingcal {

// bpfo_vs_speed, bpfo_vs_load, friction_vs_speed, friction_vs_load.
std::vector<std::string> VibrationStudyNames();

// True for a name of VibrationStudyNames().
bool IsVibrationStudy(const std::string& name);

// configs/runs/cwru_198_outer_014.yaml in the shipped config directory.
std::string DefaultVibrationStudyConfig();

// The paper gives no friction coefficient; docs/model.md §5 puts the EHL traction coefficient at
// 0.001–0.05. The studies take the top of that range, which gives friction its largest plausible
// effect (the base config's own 0.01 would give 25 times less, the effect being O(μ²)).
inline constexpr double kDefaultStudyFrictionCoefficient = 0.05;

struct VibrationStudyOptions {
  std::string config;               // base run config; empty: DefaultVibrationStudyConfig()
  // How to make the files again, at the foot of the page (the CLI gives its command); empty: none.
  std::string regenerate;
  std::vector<double> speeds_rpm;   // shaft speeds; empty: the study's default (file comment)
  std::vector<double> loads_n;      // bearing loads; empty: the study's default
  // μ of the "with friction" runs of friction_vs_speed and friction_vs_load (the others use 0),
  // in (0, 0.5].
  double friction_coefficient = kDefaultStudyFrictionCoefficient;
  double duration_s = 2.0;   // simulated per condition (after the config's transient), (0, 60]
  int harmonics = 3;         // BPFO orders measured, [1, 10]
  double slip_tolerance = 0.01;  // half-width of the search window, relative, (0, 0.1]
  // The demodulation band; both 0: derived from the rig's resonator (file comment).
  double band_lo_hz = 0.0;
  double band_hi_hz = 0.0;
  bool scale_entrainment_with_speed = true;
  int threads = 0;    // simulations run in parallel; 0: the hardware's cores; [0, 64]
  bool plot = true;   // write <name>.svg (needs gnuplot)

  // False, with a message naming the option and the fix, for non-finite or out-of-range values,
  // speeds outside (0, 20000] rpm, loads outside (0, 1e6] N, more than 500 conditions, or a band
  // with only one edge given or lo ≥ hi. (The config and the band against the sampling rate are
  // checked when the study runs.)
  bool IsValid(std::string* error) const;
};

// One simulated and analysed condition.
struct VibrationCondition {
  std::string series;  // the plot/legend label: "500 N", "μ = 0.05", …
  double rpm = 0, load_n = 0, friction_coefficient = 0;
  double bearing_load_n = 0, shaft_force_n = 0;  // as solved at static equilibrium
  double bpfo_hz = 0;
  std::vector<double> harmonic_hz;         // found frequency of order k + 1
  std::vector<double> amplitude_m_s2;      // envelope-spectrum amplitude of order k + 1
  std::vector<double> amplitude_db;        // 20 log10(amplitude / 1 m/s²)
  double rms_m_s2 = 0, peak_m_s2 = 0, kurtosis = 0;
  double max_ball_load_n = 0;
  int loaded_balls = 0;
  double contact_constant_n_per_m1_5 = 0;  // K of the contact law as prepared (film included)
  double contact_damping_n_s_per_m = 0, entrainment_speed_m_s = 0, step_s = 0;
};

// Why a study failed: the exit code a front end should give (app/commands.h).
enum class StudyFailure { kNone, kBadInput, kModelFailure, kWriteFailure };

struct VibrationStudyResult {
  StudyOutput output;                         // files written and the summary
  std::vector<VibrationCondition> conditions;  // the CSV's rows
  double band_lo_hz = 0, band_hi_hz = 0, resolution_hz = 0;
  std::string config;  // the base run config used
  double wall_s = 0;
};

// Runs the study `name` and writes its files to out_dir. Returns false with *error (if not null),
// *failure (if not null) and writes nothing when: the name is unknown (the message lists the valid
// names) or the options are invalid or the config cannot be loaded or the band does not fit the
// sampling rate (kBadInput); a condition cannot be simulated (kModelFailure; the message names the
// condition); a plot is requested and gnuplot cannot be run, or out_dir cannot be created or
// written (kWriteFailure).
bool RunVibrationStudy(const std::string& name, const VibrationStudyOptions& options,
                       const std::string& out_dir, VibrationStudyResult* result,
                       std::string* error, StudyFailure* failure = nullptr);

}  // namespace bearingcal

#endif  // BEARINGCAL_STUDIES_VIBRATION_STUDIES_H_
