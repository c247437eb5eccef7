#include "studies/studies.h"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "data/file_util.h"
#include "model/contact.h"
#include "reports/gnuplot.h"

namespace bearingcal {
namespace {

constexpr double kPaperViscosity = 0.05;            // Pa·s, LGMT3 (paper §4.3.2)
constexpr double kPaperPressureViscosity = 2.2e-8;  // m²/N
constexpr double kPaperSpeed = 3.0;                 // m/s, Figs 7–8
// "Almost no change" (paper, Fig. 8, 1200→2000 N) is taken to mean a change below this.
constexpr double kAlmostNoChange = 0.05;

enum class Axis { kLoad, kSpeed };

struct StudyDefinition {
  const char* name;
  Axis axis;
  bool film;  // film thickness + film stiffness (true) or ball stiffness (false)
  const char* figure;
  const char* title;
  const char* plot_title;  // shorter, for the SVG
};

constexpr StudyDefinition kStudies[] = {
    {"film_vs_load", Axis::kLoad, true, "Fig. 7",
     "Oil-film thickness and film stiffness against load", "Film thickness and stiffness vs load"},
    {"film_vs_speed", Axis::kSpeed, true, "Fig. 9",
     "Oil-film thickness and film stiffness against entrainment speed",
     "Film thickness and stiffness vs speed"},
    {"stiffness_vs_load", Axis::kLoad, false, "Fig. 8",
     "Comprehensive (Hertz + film) ball stiffness against load", "Ball stiffness vs load"},
    {"stiffness_vs_speed", Axis::kSpeed, false, "Fig. 10",
     "Comprehensive (Hertz + film) ball stiffness against entrainment speed",
     "Ball stiffness vs speed"},
};

// One evaluated point.
struct Row {
  Lubricant lubricant;
  double speed_m_s = 0, load_n = 0;
  BallStiffness minimum, central, chosen;  // h_min based, h_c based, the one options.formula picks
};

Row Evaluate(const ModelStudyOptions& o, const Lubricant& lub, double speed, double load) {
  Row r;
  r.lubricant = lub;
  r.speed_m_s = speed;
  r.load_n = load;
  r.minimum = ComputeBallStiffness(o.bearing, lub, speed, load, FilmFormula::kMinimum);
  r.central = ComputeBallStiffness(o.bearing, lub, speed, load, FilmFormula::kCentral);
  r.chosen = o.formula == FilmFormula::kMinimum ? r.minimum : r.central;
  return r;
}

double Ratio(const BallStiffness& b) { return b.comprehensive_n_per_m / b.hertz_only_n_per_m; }

std::vector<double> Grid(double lo, double hi, int n) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = i == n - 1 ? hi : lo + (hi - lo) * i / (n - 1);
  return x;
}

// 3.39e9 → "3.39e9".
std::string Sci(double v, int decimals = 2) {
  if (v == 0 || !std::isfinite(v)) return StudyNum(v);
  int e = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  std::string mantissa = StudyFixed(v / std::pow(10.0, e), decimals);
  if (mantissa == StudyFixed(10.0, decimals) || mantissa == StudyFixed(-10.0, decimals)) {
    ++e;
    mantissa = StudyFixed(v / std::pow(10.0, e), decimals);
  }
  return mantissa + "e" + std::to_string(e);
}

// Shortest form: 0.05, 2.2e-8.
std::string Compact(double v) {
  std::string s = StudyNum(v, 6);
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exponent = s.substr(e + 1);
  const bool negative = exponent[0] == '-';
  if (exponent[0] == '-' || exponent[0] == '+') exponent.erase(0, 1);
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return s.substr(0, e) + "e" + (negative ? "-" : "") + exponent;
}

std::string Repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

std::string Um(double m) { return StudyFixed(m * 1e6, 3) + " µm"; }

bool IsPaperOil(const Lubricant& l) {
  return std::fabs(l.viscosity_pa_s - kPaperViscosity) < 1e-12 &&
         std::fabs(l.pressure_viscosity_m2_per_n - kPaperPressureViscosity) < 1e-20;
}

std::string LubricantLabel(const Lubricant& l) {
  return "η₀ = " + Compact(l.viscosity_pa_s) +
         " Pa·s, α_p = " + Compact(l.pressure_viscosity_m2_per_n) + " m²/N" +
         (IsPaperOil(l) ? " (paper, LGMT3)" : " (our bracket)");
}

// The paper's oil if present, else the first lubricant.
size_t ReferenceLubricant(const ModelStudyOptions& o) {
  for (size_t i = 0; i < o.lubricants.size(); ++i) {
    if (IsPaperOil(o.lubricants[i])) return i;
  }
  return 0;
}

bool InRange(double x, double lo, double hi) {
  return x >= lo * (1 - 1e-12) && x <= hi * (1 + 1e-12);
}

// --- CSV -----------------------------------------------------------------------------------------

constexpr char kCsvHeader[] =
    "eta0_pa_s,alpha_p_m2_per_n,entrainment_speed_m_s,ball_load_n,stribeck_bearing_load_n,"
    "h_min_inner_um,h_min_outer_um,h_c_inner_um,h_c_outer_um,"
    "film_stiffness_inner_n_per_m,film_stiffness_outer_n_per_m,"
    "hertz_stiffness_inner_n_per_m,hertz_stiffness_outer_n_per_m,"
    "ball_stiffness_hertz_only_n_per_m,ball_stiffness_comprehensive_n_per_m,"
    "comprehensive_over_hertz_only";

std::string Csv(const ModelStudyOptions& o, const std::vector<Row>& rows) {
  std::ostringstream s;
  s << kCsvHeader << "\n" << std::setprecision(7);
  for (const Row& r : rows) {
    s << r.lubricant.viscosity_pa_s << "," << r.lubricant.pressure_viscosity_m2_per_n << ","
      << r.speed_m_s << "," << r.load_n << "," << o.bearing.num_balls * r.load_n / 5.0 << ","
      << r.minimum.film_inner_m * 1e6 << "," << r.minimum.film_outer_m * 1e6 << ","
      << r.central.film_inner_m * 1e6 << "," << r.central.film_outer_m * 1e6 << ","
      << r.chosen.film_stiffness_inner_n_per_m << "," << r.chosen.film_stiffness_outer_n_per_m
      << "," << r.chosen.hertz_inner_n_per_m << "," << r.chosen.hertz_outer_n_per_m << ","
      << r.chosen.hertz_only_n_per_m << "," << r.chosen.comprehensive_n_per_m << ","
      << Ratio(r.chosen) << "\n";
  }
  return s.str();
}

// --- Plot ----------------------------------------------------------------------------------------

std::string PlotScript(const StudyDefinition& def, const ModelStudyOptions& o,
                       const std::vector<Row>& rows) {
  const bool load_axis = def.axis == Axis::kLoad;
  const size_t n_lub = o.lubricants.size();
  const size_t per_lub = rows.size() / n_lub;
  const char* film_name = o.formula == FilmFormula::kMinimum ? "min" : "c";
  std::ostringstream s;
  s << std::setprecision(7);
  // Columns: 1 x, 2 h_i [µm], 3 h_o, 4 k_f,i [N/m], 5 k_f,o, 6 k Hertz-only, 7 k comprehensive,
  // 8 ratio.
  for (size_t l = 0; l < n_lub; ++l) {
    s << "$lub" << l << " << EOD\n";
    for (size_t i = 0; i < per_lub; ++i) {
      const Row& r = rows[l * per_lub + i];
      const BallStiffness& b = r.chosen;
      s << (load_axis ? r.load_n : r.speed_m_s) << " " << b.film_inner_m * 1e6 << " "
        << b.film_outer_m * 1e6 << " " << b.film_stiffness_inner_n_per_m << " "
        << b.film_stiffness_outer_n_per_m << " " << b.hertz_only_n_per_m << " "
        << b.comprehensive_n_per_m << " " << Ratio(b) << "\n";
    }
    s << "EOD\n";
  }
  std::ostringstream cond;
  if (load_axis) {
    cond << o.bearing.name << ", u = " << StudyNum(o.entrainment_speed_m_s) << " m/s";
  } else {
    cond << o.bearing.name << ", Q = " << StudyNum(o.load_n) << " N per ball";
  }
  const std::string xlabel = load_axis ? "ball load Q [N]" : "entrainment speed u [m/s]";
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  auto color = [&](size_t l) { return std::string(colors[l % 6]); };
  auto lub_title = [&](size_t l) {
    return "η_0 = " + StudyNum(o.lubricants[l].viscosity_pa_s) + " Pa·s" +
           (IsPaperOil(o.lubricants[l]) ? " (paper)" : "");
  };

  s << "set multiplot layout 1,2 title " << GnuplotQuote(std::string(def.plot_title) + " — " + cond.str())
    << "\n";
  // Room above the curves for the key; x tics at a round step, about five of them.
  const double x_span = load_axis ? o.load_max_n - o.load_min_n : o.speed_max_m_s - o.speed_min_m_s;
  s << "set grid\nset key top right font ',10'\nset offsets 0, 0, graph 0.45, 0\n"
    << "set xtics " << StudyNiceStep(x_span / 5) << "\nset xlabel " << GnuplotQuote(xlabel) << "\n";
  if (def.film) {
    s << "set title " << GnuplotQuote(std::string("film thickness h_{") + film_name + "}") << "\n";
    s << "set ylabel 'h [µm]'\nplot ";
    for (size_t l = 0; l < n_lub; ++l) {
      s << (l ? ", " : "") << "$lub" << l << " using 1:2 with linespoints pt 7 ps 0.5 lc rgb '"
        << color(l) << "' title " << GnuplotQuote(lub_title(l) + ", inner") << ", $lub" << l
        << " using 1:3 with linespoints pt 6 ps 0.5 dt 2 lc rgb '" << color(l) << "' title "
        << GnuplotQuote(lub_title(l) + ", outer");
    }
    s << "\nset title "
      << GnuplotQuote(std::string("film stiffness k_f = Q/(") +
               (o.formula == FilmFormula::kMinimum ? "0.073" : "0.067") + " h_{" + film_name + "})")
      << "\nset ylabel 'k_f [N/m]'\nset logscale y\nset autoscale yfix\nset format y "
         "'10^{%L}'\nplot ";
    for (size_t l = 0; l < n_lub; ++l) {
      s << (l ? ", " : "") << "$lub" << l << " using 1:4 with linespoints pt 7 ps 0.5 lc rgb '"
        << color(l) << "' title " << GnuplotQuote(lub_title(l) + ", inner") << ", $lub" << l
        << " using 1:5 with linespoints pt 6 ps 0.5 dt 2 lc rgb '" << color(l) << "' title "
        << GnuplotQuote(lub_title(l) + ", outer");
    }
    s << "\n";
  } else {
    s << "set title 'ball stiffness (one ball, both races)'\nset ylabel 'k [N/m]'\n"
      << "set format y '%.2te%T'\nplot $lub0 using 1:6 with lines lw 2 dt 2 lc rgb 'black' "
         "title 'Hertz only'";
    for (size_t l = 0; l < n_lub; ++l) {
      s << ", $lub" << l << " using 1:7 with linespoints pt 7 ps 0.5 lc rgb '" << color(l)
        << "' title " << GnuplotQuote("comprehensive, " + lub_title(l));
    }
    s << "\nset title 'comprehensive / Hertz-only'\nset ylabel 'ratio'\nset format y '%.3f'\n"
      << "plot ";
    for (size_t l = 0; l < n_lub; ++l) {
      s << (l ? ", " : "") << "$lub" << l << " using 1:8 with linespoints pt 7 ps 0.5 lc rgb '"
        << color(l) << "' title " << GnuplotQuote(lub_title(l));
    }
    s << "\n";
  }
  s << "unset multiplot\n";
  return s.str();
}

// --- Summary -------------------------------------------------------------------------------------

std::string Conditions(const StudyDefinition& def, const ModelStudyOptions& o) {
  const BearingGeometry& g = o.bearing;
  std::ostringstream s;
  const double e_prime = EffectiveModulus(g.ball_material, g.race_material);
  s << "## Conditions\n\n";
  s << "* Bearing: " << g.name << " (Z = " << g.num_balls
    << ", d = " << StudyFixed(g.ball_diameter_m * 1e3, 3)
    << " mm, D = " << StudyFixed(g.pitch_diameter_m * 1e3, 3) << " mm, f_i = " << g.inner_conformity
    << ", f_o = " << g.outer_conformity << "), E' = " << Sci(e_prime, 4) << " Pa.\n";
  s << "* Lubricants (α_p is the pressure–viscosity coefficient):\n";
  for (const Lubricant& l : o.lubricants) s << "  * " << LubricantLabel(l) << "\n";
  if (def.axis == Axis::kLoad) {
    s << "* Entrainment speed u = " << StudyNum(o.entrainment_speed_m_s) << " m/s; ball load Q from "
      << StudyNum(o.load_min_n) << " to " << StudyNum(o.load_max_n) << " N in " << o.points
      << " evenly spaced points.\n";
    s << "* Paper (§4.3.2, " << def.figure
      << "): SKF 6205, LGMT3, η₀ = 0.05 Pa·s, α = 2.2e-8 m²/N, u_b = 3 m/s, radial load F "
         "100–2000 N.\n";
  } else {
    s << "* Ball load Q = " << StudyNum(o.load_n) << " N; entrainment speed u from "
      << StudyNum(o.speed_min_m_s) << " to " << StudyNum(o.speed_max_m_s) << " m/s in " << o.points
      << " evenly spaced points.\n";
    s << "* Paper (§4.3.3, " << def.figure
      << "): η₀ = 0.05 Pa·s, α = 2.2e-8 m²/N, radial load F = 1500 N, u_b varied (range not "
         "given in the text).\n";
  }
  s << "* Film formula: Hamrock–Dowson "
    << (o.formula == FilmFormula::kMinimum
            ? "minimum film h_min, film stiffness k_f = Q/(0.073 h_min)"
            : "central film h_c, film stiffness k_f = Q/(0.067 h_c)")
    << "; Hertz tangent stiffness k_H = 1.5 K_c^(2/3) Q^(1/3) (exact ellipticity); comprehensive "
       "ball stiffness (1/k_H,i + 1/k_f,i + 1/k_H,o + 1/k_f,o)⁻¹.\n";
  s << "* Load axis: the paper's \"radial load F\" enters its single-contact formulas (Eqs 9, 24, "
       "26) directly, so it is read as the load Q of one ball contact. The CSV's "
       "stribeck_bearing_load_n = Z·Q/5 is the bearing load whose most loaded ball carries Q. "
       "Relative trends do not depend on this reading.\n";
  if (std::fabs(o.entrainment_speed_m_s - kPaperSpeed) < 1e-12 && def.axis == Axis::kLoad) {
    s << "* The paper's 3 m/s is close to the inner-race surface speed at 1772 rpm (2.89 m/s); "
         "the Hamrock–Dowson kinematic mean speed there is "
      << StudyFixed(KinematicEntrainmentSpeed(g, 1772.0), 3) << " m/s (films ≈ 31 % thinner).\n";
  }
  return s.str() + "\n";
}

struct Verdict {
  std::string claim;  // quoted
  std::string ours;   // with numbers
  std::string verdict;
};

std::string VerdictSection(const std::vector<Verdict>& verdicts) {
  std::ostringstream s;
  s << "## Paper claims\n\n| paper says | the formulas give | verdict |\n|---|---|---|\n";
  for (const Verdict& v : verdicts) {
    s << "| " << v.claim << " | " << v.ours << " | **" << v.verdict << "** |\n";
  }
  return s.str() + "\n";
}

std::string Direction(double change) { return change > 1.0 ? "rises" : "falls"; }

std::string Summary(const StudyDefinition& def, const ModelStudyOptions& o,
                    const std::vector<Row>& rows, const std::vector<std::string>& files) {
  const bool load_axis = def.axis == Axis::kLoad;
  const size_t ref = ReferenceLubricant(o);
  const Lubricant& lub = o.lubricants[ref];
  const size_t per_lub = rows.size() / o.lubricants.size();
  const double x_lo = load_axis ? o.load_min_n : o.speed_min_m_s;
  const double x_hi = load_axis ? o.load_max_n : o.speed_max_m_s;
  auto at = [&](const Lubricant& l, double x) {
    return load_axis ? Evaluate(o, l, o.entrainment_speed_m_s, x) : Evaluate(o, l, x, o.load_n);
  };
  const std::string unit = load_axis ? " N" : " m/s";
  const std::string var = load_axis ? "Q" : "u";

  // Reference-oil series for the power-law fits.
  std::vector<double> x, h_i, h_o, kf_i, k_comp, k_hertz;
  for (size_t i = 0; i < per_lub; ++i) {
    const Row& r = rows[ref * per_lub + i];
    x.push_back(load_axis ? r.load_n : r.speed_m_s);
    h_i.push_back(r.chosen.film_inner_m);
    h_o.push_back(r.chosen.film_outer_m);
    kf_i.push_back(r.chosen.film_stiffness_inner_n_per_m);
    k_comp.push_back(r.chosen.comprehensive_n_per_m);
    k_hertz.push_back(r.chosen.hertz_only_n_per_m);
  }
  const Row lo = at(lub, x_lo), hi = at(lub, x_hi);
  const char* h_name = o.formula == FilmFormula::kMinimum ? "h_min" : "h_c";

  std::ostringstream s;
  s << "# " << def.name << ": " << def.title << " (paper " << def.figure << ")\n\n";
  s << Conditions(def, o);

  // Key numbers at round points of the axis.
  std::vector<double> marks = load_axis ? std::vector<double>{100, 500, 600, 1000, 1200, 1500, 2000}
                                        : std::vector<double>{0.5, 1, 2, 3, 5, 10};
  marks.push_back(x_lo);
  marks.push_back(x_hi);
  std::sort(marks.begin(), marks.end());
  marks.erase(std::unique(marks.begin(), marks.end(),
                          [](double a, double b) { return std::fabs(a - b) < 1e-9 * b; }),
              marks.end());
  s << "## Key numbers (" << LubricantLabel(lub) << ")\n\n";
  s << "| " << var << " [" << (load_axis ? "N" : "m/s")
    << "] | h_min,i [µm] | h_min,o | h_c,i | h_c,o | k_f,i [N/m] | k_f,o | k_H,i | k_H,o | "
       "k_ball Hertz-only | k_ball comprehensive | ratio |\n|"
    << Repeat("---|", 12) << "\n";
  for (double m : marks) {
    if (!InRange(m, x_lo, x_hi)) continue;
    const Row r = at(lub, m);
    const BallStiffness& b = r.chosen;
    s << "| " << StudyNum(m) << " | " << StudyFixed(r.minimum.film_inner_m * 1e6, 3) << " | "
      << StudyFixed(r.minimum.film_outer_m * 1e6, 3) << " | " << StudyFixed(r.central.film_inner_m * 1e6, 3)
      << " | " << StudyFixed(r.central.film_outer_m * 1e6, 3) << " | "
      << Sci(b.film_stiffness_inner_n_per_m) << " | " << Sci(b.film_stiffness_outer_n_per_m)
      << " | " << Sci(b.hertz_inner_n_per_m) << " | " << Sci(b.hertz_outer_n_per_m) << " | "
      << Sci(b.hertz_only_n_per_m) << " | " << Sci(b.comprehensive_n_per_m) << " | "
      << StudyFixed(Ratio(b), 4) << " |\n";
  }
  s << "\n";

  // Trends.
  const double h_change = hi.chosen.film_inner_m / lo.chosen.film_inner_m;
  const double kf_change =
      hi.chosen.film_stiffness_inner_n_per_m / lo.chosen.film_stiffness_inner_n_per_m;
  const double comp_change = hi.chosen.comprehensive_n_per_m / lo.chosen.comprehensive_n_per_m;
  const double hertz_change = hi.chosen.hertz_only_n_per_m / lo.chosen.hertz_only_n_per_m;
  const double outer_over_inner = lo.chosen.film_outer_m / lo.chosen.film_inner_m;
  s << "## Trend (" << LubricantLabel(lub) << ", " << var << " = " << StudyNum(x_lo) << " → "
    << StudyNum(x_hi) << unit << ")\n\n";
  s << "* " << h_name << ",i " << Direction(h_change) << " " << Um(lo.chosen.film_inner_m) << " → "
    << Um(hi.chosen.film_inner_m) << " (" << StudyPercent(h_change) << "); fitted power law " << h_name
    << " ∝ " << var << "^" << StudyFixed(StudyLogLogSlope(x, h_i), 3) << " (outer race: ^"
    << StudyFixed(StudyLogLogSlope(x, h_o), 3) << "). The outer film is " << StudyPercent(outer_over_inner)
    << " thicker than the inner (larger R_x).\n";
  s << "* Film stiffness k_f,i " << Direction(kf_change) << " "
    << Sci(lo.chosen.film_stiffness_inner_n_per_m) << " → "
    << Sci(hi.chosen.film_stiffness_inner_n_per_m) << " N/m (×" << StudyNum(kf_change, 3) << "); k_f ∝ "
    << var << "^" << StudyFixed(StudyLogLogSlope(x, kf_i), 3) << ".\n";
  s << "* Comprehensive ball stiffness " << Direction(comp_change) << " "
    << Sci(lo.chosen.comprehensive_n_per_m) << " → " << Sci(hi.chosen.comprehensive_n_per_m)
    << " N/m (" << StudyPercent(comp_change) << "; ∝ " << var << "^" << StudyFixed(StudyLogLogSlope(x, k_comp), 4)
    << "); Hertz-only " << StudyPercent(hertz_change) << ". The film lowers it by "
    << StudyFixed(100 * (1 - Ratio(lo.chosen)), 2) << " % at " << var << " = " << StudyNum(x_lo) << unit
    << " and " << StudyFixed(100 * (1 - Ratio(hi.chosen)), 2) << " % at " << StudyNum(x_hi) << unit
    << ": it is Hertz-dominated.\n";
  if (o.lubricants.size() > 1) {
    const double x_mid = load_axis ? (InRange(500, x_lo, x_hi) ? 500.0 : x_lo)
                                   : (InRange(3, x_lo, x_hi) ? 3.0 : x_lo);
    const Row base = at(lub, x_mid);
    s << "* Viscosity, at " << var << " = " << StudyNum(x_mid) << unit << ":";
    for (size_t l = 0; l < o.lubricants.size(); ++l) {
      if (l == ref) continue;
      const Row r = at(o.lubricants[l], x_mid);
      s << " η₀ = " << StudyNum(o.lubricants[l].viscosity_pa_s) << " Pa·s gives " << h_name << ",i "
        << Um(r.chosen.film_inner_m) << " ("
        << StudyPercent(r.chosen.film_inner_m / base.chosen.film_inner_m)
        << ") and comprehensive stiffness "
        << StudyPercent(r.chosen.comprehensive_n_per_m / base.chosen.comprehensive_n_per_m) << ";";
    }
    s << " relative to the paper's oil (h ∝ η₀^0.68; stiffness changes are a fraction of a "
         "percent).\n";
  }
  s << "\n";

  // Paper claims.
  std::vector<Verdict> v;
  if (load_axis && def.film) {
    const bool ok = h_change < 1.0 && kf_change > 1.0;
    v.push_back(
        {"\"with the increasing of radial load, the bearing oil film stiffness also would "
         "increase, and the oil film thickness would decrease\" (§4.3.2, Fig. 7)",
         h_name + std::string(",i ") + StudyPercent(h_change) + " and k_f,i ×" + StudyNum(kf_change, 3) +
             " over " + StudyNum(x_lo) + "–" + StudyNum(x_hi) + " N (h ∝ Q^" + StudyFixed(StudyLogLogSlope(x, h_i), 3) +
             ", k_f ∝ Q^" + StudyFixed(StudyLogLogSlope(x, kf_i), 3) + ")",
         ok ? "reproduced" : "contradicted"});
  } else if (load_axis) {
    const bool have = InRange(100, x_lo, x_hi) && InRange(600, x_lo, x_hi) &&
                      InRange(1200, x_lo, x_hi) && InRange(2000, x_lo, x_hi);
    if (have) {
      const double k100 = at(lub, 100).chosen.comprehensive_n_per_m;
      const double k600 = at(lub, 600).chosen.comprehensive_n_per_m;
      const double k1200 = at(lub, 1200).chosen.comprehensive_n_per_m;
      const double k2000 = at(lub, 2000).chosen.comprehensive_n_per_m;
      const std::string numbers =
          "100→600 N " + StudyPercent(k600 / k100) + ", 600→1200 N " + StudyPercent(k1200 / k600) +
          ", 1200→2000 N " + StudyPercent(k2000 / k1200) +
          " (per 100 N: " + StudyFixed(100 * (std::pow(k600 / k100, 0.2) - 1), 1) + " %, " +
          StudyFixed(100 * (std::pow(k1200 / k600, 1.0 / 6) - 1), 1) + " %, " +
          StudyFixed(100 * (std::pow(k2000 / k1200, 1.0 / 8) - 1), 1) + " %); k ∝ Q^" +
          StudyFixed(StudyLogLogSlope(x, k_comp), 3);
      v.push_back(
          {"\"the comprehensive stiffness of the bearing is strengthened with the increase "
           "of radial load\"; 100→600 N \"sharp\", 600→1200 N \"slow\" (§4.3.2, Fig. 8)",
           numbers + ": rising, ever more slowly (Hertz, Q^(1/3))",
           k600 > k100 && k1200 > k600 && k2000 > k1200 ? "reproduced" : "contradicted"});
      const bool flat = k2000 / k1200 - 1 < kAlmostNoChange;
      v.push_back({"\"there is almost no change from 1200 N to 2000 N\" (§4.3.2, Fig. 8)",
                   "1200→2000 N " + StudyPercent(k2000 / k1200) + " (\"almost no change\" taken as < " +
                       StudyFixed(100 * kAlmostNoChange, 0) + " %); Q^(1/3) has no plateau",
                   flat ? "reproduced" : "contradicted"});
    } else {
      v.push_back(
          {"comprehensive stiffness: sharp rise 100→600 N, almost none 1200→2000 N "
           "(Fig. 8)",
           "the load range " + StudyNum(x_lo) + "–" + StudyNum(x_hi) +
               " N does not contain the paper's 100/600/1200/2000 N",
           "not checked"});
    }
    const double film_effect = 1 - std::min(Ratio(lo.chosen), Ratio(hi.chosen));
    v.push_back(
        {"the oil film noticeably changes the comprehensive stiffness (implied by §4.3, "
         "\"Comprehensive Stiffness Affected by Oil Film\")",
         "film lowers the ball stiffness by " + StudyFixed(100 * (1 - Ratio(lo.chosen)), 2) + " % at " +
             StudyNum(x_lo) + " N, " + StudyFixed(100 * (1 - Ratio(hi.chosen)), 2) + " % at " + StudyNum(x_hi) +
             " N; the curve's shape is Hertz's",
         film_effect < kAlmostNoChange ? "contradicted (the effect is a few per cent at most)"
                                       : "reproduced"});
  } else if (def.film) {
    v.push_back(
        {"\"as the entrainment velocity increases, the bearing oil film stiffness would "
         "increase, and the oil film thickness would decrease\" (§4.3.3, Figs 9–10; also "
         "the abstract and conclusion 2)",
         h_name + std::string(",i ") + StudyPercent(h_change) + " (×" + StudyNum(h_change, 3) + ", h ∝ u^" +
             StudyFixed(StudyLogLogSlope(x, h_i), 3) + "), k_f,i ×" + StudyNum(kf_change, 3) + " over " +
             StudyNum(x_lo) + "–" + StudyNum(x_hi) + " m/s",
         h_change > 1.0 && kf_change < 1.0 ? "contradicted (both directions reversed)"
                                           : "reproduced"});
  } else {
    const bool falls = comp_change < 1.0;
    v.push_back(
        {"\"a clear trend of decreasing in the comprehensive stiffness of the bearing with "
         "the entrainment velocity increasing\" (§4.3.3, Fig. 10)",
         "comprehensive " + StudyPercent(comp_change) + " over " + StudyNum(x_lo) + "–" + StudyNum(x_hi) +
             " m/s at Q = " + StudyNum(o.load_n) + " N; Hertz-only unchanged",
         !falls                              ? "contradicted"
         : 1 - comp_change < kAlmostNoChange ? "direction reproduced; the size is not a "
                                               "\"clear trend\""
                                             : "reproduced"});
    v.push_back(
        {"the abstract: with speed \"the oil film stiffness would increase, and … "
         "comprehensive stiffness would decrease\"",
         "under the paper's own series model (Eq. 26) k_H does not depend on u, so a "
         "rising k_f can only raise the comprehensive stiffness; here k_f,i ×" +
             StudyNum(kf_change, 3) + " and the stiffness " + StudyPercent(comp_change),
         "self-contradictory; the formulas side with the stiffness decreasing"});
  }
  if (o.lubricants.size() > 1) {
    // Film ratio to the paper's oil (the same at every point: h ∝ η₀^0.68), and the largest
    // relative stiffness difference anywhere on the grid.
    double h_min_ratio = 1e300, h_max_ratio = 0, k_spread = 0;
    for (size_t l = 0; l < o.lubricants.size(); ++l) {
      for (size_t i = 0; i < per_lub; ++i) {
        const BallStiffness& b = rows[l * per_lub + i].chosen;
        const BallStiffness& base = rows[ref * per_lub + i].chosen;
        h_min_ratio = std::min(h_min_ratio, b.film_inner_m / base.film_inner_m);
        h_max_ratio = std::max(h_max_ratio, b.film_inner_m / base.film_inner_m);
        k_spread = std::max(k_spread,
                            std::fabs(b.comprehensive_n_per_m / base.comprehensive_n_per_m - 1.0));
      }
    }
    v.push_back(
        {"\"lubricating oils with different viscosities have a certain influence on the "
         "bearing oil film thickness and comprehensive stiffness\" (abstract)",
         "η₀ from " + Compact(lub.viscosity_pa_s) + " Pa·s to the others: film ×" +
             StudyNum(h_min_ratio, 3) + " to ×" + StudyNum(h_max_ratio, 3) +
             "; comprehensive stiffness differs by at most " + StudyFixed(100 * k_spread, 2) +
             " % over " + StudyNum(x_lo) + "–" + StudyNum(x_hi) + unit,
         k_spread < kAlmostNoChange ? "reproduced for the film; negligible for the stiffness"
                                    : "reproduced"});
  }
  s << VerdictSection(v);

  s << "## Files\n\n";
  for (const std::string& f : files) s << "* `" << f << "`\n";
  s << "\n";
  if (!o.regenerate.empty()) s << "Regenerate: `" << o.regenerate << "`. ";
  s << "Load axis = ball load Q per contact; the CSV columns are described in studies/studies.h.\n";
  return s.str();
}

const StudyDefinition* FindStudy(const std::string& name) {
  for (const StudyDefinition& d : kStudies) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

std::string JoinNames() {
  std::string out;
  for (const std::string& n : ModelStudyNames()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

// --- Shared by the study families (declared in studies.h) ---------------------------------------

std::string StudyNum(double v, int significant) {
  std::ostringstream s;
  s << std::setprecision(significant) << v;
  return s.str();
}

std::string StudyFixed(double v, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

std::string StudyPercent(double ratio) {
  const double p = 100.0 * (ratio - 1.0);
  return (p >= 0 ? "+" : "−") + StudyFixed(std::fabs(p), 1) + " %";
}

double StudyLogLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

double StudyNiceStep(double step) {
  const double p = std::pow(10.0, std::floor(std::log10(step)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= step * (1 - 1e-9)) return m * p;
  }
  return 10 * p;
}

bool PrepareStudyOutput(const std::string& name, const std::string& out_dir, bool plot,
                        std::string* error) {
  if (plot && !GnuplotAvailable(nullptr)) {
    *error = "study " + name + ": a plot was requested but gnuplot cannot be run ('" +
             GnuplotExecutable() +
             "' not found or not working); install it with `apt-get install gnuplot-nox`, or "
             "turn plotting off (plot = false in the study's options)";
    return false;
  }
  if (out_dir.empty()) {
    *error = "study " + name + ": empty output directory";
    return false;
  }
  // EnsureDirectory never throws (std::filesystem::is_directory without an error_code does, on
  // a name over 255 bytes) and refuses a FIFO, device or over-long name by name.
  std::string why;
  if (!EnsureDirectory(out_dir, &why)) {
    *error = "study " + name + ": " + why;
    return false;
  }
  return true;
}

StagedStudyFiles::~StagedStudyFiles() { Discard(); }

void StagedStudyFiles::Discard() {
  for (const File& f : files_) unlink(f.staged.c_str());
  files_.clear();
}

bool StagedStudyFiles::Add(const std::string& final_path, const std::string& content,
                           std::string* error) {
  std::string temp = final_path + ".tmp-XXXXXX";
  const int fd = mkstemp(temp.data());
  if (fd < 0) {
    *error = "cannot write " + final_path + ": " + std::strerror(errno);
    return false;
  }
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const int write_errno = errno;
  const bool ok = done == content.size() && fchmod(fd, 0644) == 0;
  if (close(fd) != 0 || !ok) {
    *error = "cannot write " + final_path + ": " + std::strerror(ok ? errno : write_errno);
    unlink(temp.c_str());
    return false;
  }
  files_.push_back({temp, final_path});
  return true;
}

bool StagedStudyFiles::AddPlot(const std::string& final_path, const std::string& script,
                               std::string* error) {
  // RenderGnuplot writes atomically to its target; the target is itself a staging name here.
  std::string temp = final_path + ".tmp-XXXXXX";
  const int fd = mkstemp(temp.data());
  if (fd < 0) {
    *error = "cannot write " + final_path + ": " + std::strerror(errno);
    return false;
  }
  close(fd);
  files_.push_back({temp, final_path});
  std::string plot_error;
  if (!RenderGnuplot(script, temp, &plot_error)) {
    *error = "plotting " + final_path + " failed: " + plot_error;
    return false;
  }
  return true;
}

bool StagedStudyFiles::Commit(std::string* error) {
  for (size_t i = 0; i < files_.size(); ++i) {
    if (std::rename(files_[i].staged.c_str(), files_[i].final_path.c_str()) != 0) {
      *error = "cannot rename " + files_[i].staged + " to " + files_[i].final_path + ": " +
               std::strerror(errno);
      files_.erase(files_.begin(), files_.begin() + static_cast<std::ptrdiff_t>(i));
      Discard();
      return false;
    }
  }
  files_.clear();
  return true;
}


std::vector<std::string> ModelStudyNames() {
  std::vector<std::string> names;
  for (const StudyDefinition& d : kStudies) names.push_back(d.name);
  return names;
}

std::vector<Lubricant> PaperStudyLubricants() {
  std::vector<Lubricant> out(3);
  out[0].viscosity_pa_s = kPaperViscosity;
  out[1].viscosity_pa_s = 0.5 * kPaperViscosity;
  out[2].viscosity_pa_s = 2.0 * kPaperViscosity;
  for (Lubricant& l : out) l.pressure_viscosity_m2_per_n = kPaperPressureViscosity;
  return out;
}

bool ModelStudyOptions::IsValid(std::string* error) const {
  std::ostringstream msg;
  std::string sub;
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!bearing.IsValid(&sub)) {
    msg << "bearing: " << sub;
  } else if (lubricants.empty()) {
    msg << "lubricants: give at least one lubricant (the paper's is η₀ = 0.05 Pa·s, α_p = 2.2e-8 "
           "m²/N)";
  } else if (!positive(entrainment_speed_m_s)) {
    msg << "entrainment_speed_m_s must be positive and finite (got " << entrainment_speed_m_s
        << "; the paper uses 3 m/s)";
  } else if (!positive(load_n)) {
    msg << "load_n must be positive and finite (got " << load_n << " N; the paper uses 1500 N)";
  } else if (!positive(load_min_n) || !positive(load_max_n) || !(load_min_n < load_max_n)) {
    msg << "load range must satisfy 0 < load_min_n < load_max_n (got " << load_min_n << " to "
        << load_max_n << " N; the paper uses 100 to 2000 N)";
  } else if (!positive(speed_min_m_s) || !positive(speed_max_m_s) ||
             !(speed_min_m_s < speed_max_m_s)) {
    msg << "speed range must satisfy 0 < speed_min_m_s < speed_max_m_s (got " << speed_min_m_s
        << " to " << speed_max_m_s << " m/s)";
  } else if (points < 2 || points > 10000) {
    msg << "points must be from 2 to 10000 (got " << points << ")";
  } else {
    for (size_t i = 0; i < lubricants.size(); ++i) {
      if (!lubricants[i].IsValid(&sub)) {
        msg << "lubricants[" << i << "]: " << sub;
        break;
      }
    }
    if (msg.str().empty()) return true;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

bool RunModelStudy(const std::string& name, const ModelStudyOptions& options,
                   const std::string& out_dir, StudyOutput* output, std::string* error) {
  std::string local_error;
  std::string& err = error != nullptr ? *error : local_error;
  const StudyDefinition* def = FindStudy(name);
  if (def == nullptr) {
    err = "unknown study '" + name + "'; valid names: " + JoinNames();
    return false;
  }
  if (!options.IsValid(&err)) {
    err = "study " + name + ": " + err;
    return false;
  }
  if (!PrepareStudyOutput(name, out_dir, options.plot, &err)) return false;

  // Compute.
  std::vector<Row> rows;
  const bool load_axis = def->axis == Axis::kLoad;
  const std::vector<double> grid =
      load_axis ? Grid(options.load_min_n, options.load_max_n, options.points)
                : Grid(options.speed_min_m_s, options.speed_max_m_s, options.points);
  for (const Lubricant& lub : options.lubricants) {
    for (double x : grid) {
      rows.push_back(load_axis ? Evaluate(options, lub, options.entrainment_speed_m_s, x)
                               : Evaluate(options, lub, x, options.load_n));
    }
  }

  // Stage every file, then rename them all.
  const std::string base = (std::filesystem::path(out_dir) / name).string();
  std::vector<std::string> finals = {base + ".csv"};
  if (options.plot) finals.push_back(base + ".svg");
  finals.push_back(base + ".md");

  StagedStudyFiles staged;  // removed again unless committed
  const std::string summary = Summary(*def, options, rows, finals);
  if (!staged.Add(base + ".csv", Csv(options, rows), &err) ||
      (options.plot && !staged.AddPlot(base + ".svg", PlotScript(*def, options, rows), &err)) ||
      !staged.Add(base + ".md", summary, &err) || !staged.Commit(&err)) {
    err = "study " + name + ": " + err;
    return false;
  }
  if (output != nullptr) {
    output->files_written = finals;
    output->summary_markdown = summary;
  }
  return true;
}

}  // namespace bearingcal
