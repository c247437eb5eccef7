// The seed paper's oil-film and stiffness studies (its Figures 7–10), recomputed from the
// project's Hertz (model/contact.h) and Hamrock–Dowson EHL (model/ehl.h) formulas and written as
// a CSV table, an SVG plot and a Markdown summary that compares the result with the paper's claim.
//
// Studies (ModelStudyNames()):
//   film_vs_load        paper Fig. 7: film thickness and film stiffness against load
//   stiffness_vs_load   paper Fig. 8: comprehensive stiffness against load
//   film_vs_speed       paper Fig. 9 (text also cites Fig. 10): film thickness and film stiffness
//                       against entrainment speed
//   stiffness_vs_speed  paper Fig. 10: comprehensive stiffness against entrainment speed
//
// The paper's conditions (seed paper §4.3.2–4.3.3), which are the defaults here:
//   Figs 7–8: SKF 6205, LGMT3 oil, η₀ = 0.05 Pa·s, α = 2.2e-8 m²/N, u_b = 3 m/s, "radial load F"
//             from 100 to 2000 N (the range is stated with Fig. 8).
//   Figs 9–10: η₀ = 0.05 Pa·s, α = 2.2e-8 m²/N, F = 1500 N, u_b varied (range not stated in the
//             text; 0.5–10 m/s here, which contains the paper's 3 m/s).
//   The abstract says oils "with different viscosities" were compared but the text names only
//   η₀ = 0.05 Pa·s, so the default set is that oil plus half and double its viscosity (0.025 and
//   0.1 Pa·s, same α), labelled as our brackets in every output.
//
// Load axis. The paper calls it "radial load F" but evaluates its single-contact formulas (film,
// Eq. 9; film stiffness, Eq. 24; series stiffness, Eq. 26) with it and never shares F among the
// balls, so F is read as the load Q of one ball contact (the same Q at the inner and the outer
// race). Every row also gives stribeck_bearing_load_n = Z·Q/5, the radial bearing load whose most
// loaded ball carries Q by Stribeck's rule (Q_max = 5F_r/Z). Relative trends do not depend on the
// reading (every quantity is a power of Q); absolute values do: if F were the bearing load, Q =
// 5F/9 would make the films 4.4 % thicker and the stiffnesses 18 % lower.
//
// Per row (docs/model.md §3): h_min and h_c (Hamrock–Dowson 1977) at both races; film stiffness
// k_f = Q/(e·h) with e = 0.073 for h_min or 0.067 for h_c (options.formula); Hertz tangent
// stiffness k_H = 1.5 K_c^(2/3) Q^(1/3); ball stiffness Hertz-only (1/k_H,i + 1/k_H,o)⁻¹ and
// comprehensive (1/k_H,i + 1/k_f,i + 1/k_H,o + 1/k_f,o)⁻¹, and their ratio.
//
// Files, in out_dir (created if needed): <name>.csv, <name>.svg (if options.plot), <name>.md. The
// CSV has one header line and one row per (lubricant, point), lubricants in option order; its
// columns (SI units in the names; films in µm):
//   eta0_pa_s, alpha_p_m2_per_n, entrainment_speed_m_s, ball_load_n, stribeck_bearing_load_n,
//   h_min_inner_um, h_min_outer_um, h_c_inner_um, h_c_outer_um,
//   film_stiffness_inner_n_per_m, film_stiffness_outer_n_per_m,
//   hertz_stiffness_inner_n_per_m, hertz_stiffness_outer_n_per_m,
//   ball_stiffness_hertz_only_n_per_m, ball_stiffness_comprehensive_n_per_m,
//   comprehensive_over_hertz_only
// All four studies write these columns; they differ in the swept variable, the plot and the
// summary. All files are staged under temporary names and renamed only when every one of them
// has been written, so a failed run leaves none of the study's files behind (and an earlier
// complete set is left as it was).
//
// What the formulas give (6205, f = 0.52, u = 3 m/s, η₀ = 0.05 Pa·s, h_min): h_min,i = 0.404 µm
// at 100 N, 0.3595 µm at 500 N, 0.325 µm at 2000 N (h ∝ Q^−0.073); k_f ∝ Q^1.073; the comprehensive
// stiffness rises +84 % from 100 to 600 N and +19 % from 1200 to 2000 N (it follows Hertz,
// ∝ Q^(1/3); the film lowers it by ≤ 2 %); h ∝ u^0.68, so k_f falls with speed, against the
// paper's Fig. 9–10 claim. See docs/paper-claims.md.
//
// Regenerate from the command line: bearingcal study --name=film_vs_load --out_dir=out/studies
//
// Example:
//   ModelStudyOptions options;            // the paper's conditions
//   options.plot = GnuplotAvailable(nullptr);
//   StudyOutput out;
//   std::string error;
//   if (!RunModelStudy("stiffness_vs_load", options, "out/studies", &out, &error)) {
//     std::cerr << error << "\n";
//   } else {
//     std::cout << out.summary_markdown;   // also in out/studies/stiffness_vs_load.md
//   }
#ifndef BEARINGCAL_STUDIES_STUDIES_H_
#define BEARINGCAL_STUDIES_STUDIES_H_

#include <string>
#include <vector>

#include "model/bearing.h"
#include "model/ehl.h"

namespace bearingcal {

// film_vs_load, film_vs_speed, stiffness_vs_load, stiffness_vs_speed.
std::vector<std::string> ModelStudyNames();

// The default lubricant set: the paper's oil (η₀ = 0.05 Pa·s) first, then our brackets 0.025 and
// 0.1 Pa·s; α_p = 2.2e-8 m²/N for all.
std::vector<Lubricant> PaperStudyLubricants();

struct ModelStudyOptions {
  BearingGeometry bearing = Skf6205();
  std::vector<Lubricant> lubricants = PaperStudyLubricants();
  double entrainment_speed_m_s = 3.0;  // u for the load studies (paper Figs 7–8)
  double load_n = 1500.0;              // ball load Q for the speed studies (paper Figs 9–10)
  double load_min_n = 100.0;           // load sweep (paper Fig. 8: 100–2000 N)
  double load_max_n = 2000.0;
  double speed_min_m_s = 0.5;  // speed sweep (not stated by the paper)
  double speed_max_m_s = 10.0;
  int points = 20;  // evenly spaced, both ends included (100, 200, …, 2000 N; 0.5, 1.0, …, 10 m/s)
  FilmFormula formula = FilmFormula::kMinimum;  // which film the film stiffness uses
  bool plot = true;                             // write <name>.svg (needs gnuplot)
  // How to make the files again, at the foot of the page (the CLI gives its command); empty: none.
  std::string regenerate;

  // False, with a message naming the option, for an invalid bearing or lubricant, no lubricant,
  // non-positive or non-finite loads/speeds, min ≥ max, or points < 2 or > 10000.
  bool IsValid(std::string* error) const;
};

struct StudyOutput {
  std::vector<std::string> files_written;  // out_dir/<name>.csv, [.svg,] .md
  std::string summary_markdown;            // the content of <name>.md
};

// Runs the study `name` and writes its files to out_dir (see the file comment). Returns false
// with *error (if not null) and writes nothing when: the name is unknown (the message lists the
// valid names); the options are invalid; a plot is requested and gnuplot cannot be run (the
// message says to `apt-get install gnuplot-nox` or to turn plotting off); out_dir cannot be
// created or written (the message names the path and the reason); gnuplot fails.
bool RunModelStudy(const std::string& name, const ModelStudyOptions& options,
                   const std::string& out_dir, StudyOutput* output, std::string* error);

// --- Shared by the study families (this file's model studies and studies/vibration_studies.h) -------

// Before computing anything: with `plot`, that gnuplot can be run (else the message says to
// `apt-get install gnuplot-nox` or to turn plotting off); that out_dir is non-empty and exists or
// can be created. False with *error ("study <name>: …", naming the path and the reason).
bool PrepareStudyOutput(const std::string& name, const std::string& out_dir, bool plot,
                        std::string* error);

// A study's output files, written all-or-nothing: each is staged under a temporary name
// (<final>.tmp-XXXXXX) next to its final path, and Commit renames them all into place. Staged
// files that are not committed are removed when the set is destroyed, so a study that fails at
// any point leaves none of its files behind (and an earlier complete set as it was).
//
//   StagedStudyFiles files;
//   if (!files.Add(base + ".csv", csv, &error) || !files.AddPlot(base + ".svg", script, &error) ||
//       !files.Add(base + ".md", md, &error) || !files.Commit(&error)) return Fail(error);
class StagedStudyFiles {
 public:
  StagedStudyFiles() = default;
  StagedStudyFiles(const StagedStudyFiles&) = delete;
  StagedStudyFiles& operator=(const StagedStudyFiles&) = delete;
  ~StagedStudyFiles();

  // Stages `content` for final_path. False with *error naming final_path and the reason.
  bool Add(const std::string& final_path, const std::string& content, std::string* error);
  // Renders a gnuplot script (reports/gnuplot.h: no `set terminal`/`set output`) to an SVG staged
  // for final_path. False with gnuplot's message.
  bool AddPlot(const std::string& final_path, const std::string& gnuplot_script,
               std::string* error);
  // Renames every staged file onto its final path, in the order added.
  bool Commit(std::string* error);

 private:
  void Discard();
  struct File {
    std::string staged, final_path;
  };
  std::vector<File> files_;
};

// Number formatting for summaries and plot scripts.
std::string StudyNum(double v, int significant = 4);  // 4 significant digits: 0.3595, 1.51e+07
std::string StudyFixed(double v, int decimals);       // fixed decimals
std::string StudyPercent(double ratio);               // 1.844 → "+84.4 %", 0.804 → "−19.6 %"
// Least-squares slope of log y against log x (the exponent of a power law); x, y > 0.
double StudyLogLogSlope(const std::vector<double>& x, const std::vector<double>& y);
// 1, 2 or 5 times a power of ten, the nearest at or above `step` (axis tic spacing).
double StudyNiceStep(double step);

}  // namespace bearingcal

#endif  // BEARINGCAL_STUDIES_STUDIES_H_
