#include "reports/calibration_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "base/error.h"
#include "data/file_util.h"
#include "reports/gnuplot.h"

namespace bearingcal {
namespace {

using nlohmann::json;

// A number for a table: NaN/null as "–", otherwise 4 significant digits.
std::string N(const json& v, int digits = 4) {
  if (!v.is_number()) return "–";
  const double x = v.get<double>();
  if (!std::isfinite(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// A table, rendered as markdown or HTML.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::string Markdown() const {
    std::ostringstream s;
    s << "|";
    for (const auto& h : header) s << " " << h << " |";
    s << "\n|";
    for (size_t i = 0; i < header.size(); ++i) s << "---|";
    s << "\n";
    for (const auto& r : rows) {
      s << "|";
      for (const auto& c : r) s << " " << c << " |";
      s << "\n";
    }
    return s.str();
  }
  std::string ToHtml() const {
    std::ostringstream s;
    s << "<table><thead><tr>";
    for (const auto& h : header) s << "<th>" << Html(h) << "</th>";
    s << "</tr></thead><tbody>\n";
    for (const auto& r : rows) {
      s << "<tr>";
      for (const auto& c : r) s << "<td>" << Html(c) << "</td>";
      s << "</tr>\n";
    }
    s << "</tbody></table>\n";
    return s.str();
  }
};

// One section: a title, paragraphs, tables and plot names, in order.
struct Block {
  enum Kind { kText, kTable, kPlot } kind;
  std::string text;
  Table table;
};
struct Section {
  std::string title;
  std::vector<Block> blocks;
  void Text(const std::string& t) { blocks.push_back({Block::kText, t, {}}); }
  void Add(const Table& t) { blocks.push_back({Block::kTable, "", t}); }
  void Plot(const std::string& name) { blocks.push_back({Block::kPlot, name, {}}); }
};

std::string SafeName(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return o;
}

std::vector<Section> BuildSections(const json& r) {
  std::vector<Section> out;
  const json empty = json::object();
  const json& fit = r.value("fit", empty);
  const json& u = r.value("uncertainty", empty);
  {
    Section s{"Summary", {}};
    std::ostringstream t;
    t << "Config " << r.value("config", std::string("?")) << "; bearingcal "
      << r.value("tool_version", std::string("?")) << ". Fit: " << fit.value("termination", std::string("?"))
      << " after " << N(fit.value("iterations", json())) << " iterations, cost "
      << N(fit.value("cost_initial", json())) << " → " << N(fit.value("cost_final", json())) << ", "
      << N(fit.value("wall_s", json()), 3) << " s, derivatives " << fit.value("derivatives", std::string("?"))
      << ", seed " << N(fit.value("seed", json())) << ".";
    if (const json job = r.value("job", empty); job.value("fits", 0) > 1) {
      t << " The job ran " << N(job.value("fits", json())) << " fits in "
        << N(job.value("wall_s", json()), 3) << " s (";
      bool first = true;
      const json phases = job.value("phase_wall_s", json::object());
      for (const auto& [name, sec] : phases.items()) {
        t << (first ? "" : ", ") << name << " " << N(sec, 3) << " s";
        first = false;
      }
      t << ").";
    }
    s.Text(t.str());
    if (!u.empty()) {
      std::ostringstream v;
      v << "Noise scaling: " << u.value("scaling", std::string("?")) << ". m = " << N(u.value("m", json()))
        << " residuals, n = " << N(u.value("n", json())) << " parameters, " << N(u.value("dof", json()))
        << " degrees of freedom, χ² = " << N(u.value("chi2", json())) << ", reduced χ² = "
        << N(u.value("reduced_chi2", json())) << ".";
      s.Text(v.str());
      for (const auto& w : u.value("warnings", json::array())) s.Text("Warning: " + w.get<std::string>());
    }
    if (r.contains("gap_rms_db")) {
      s.Text("Amplitude gap, RMS over the records' line levels: " +
             N(r["gap_rms_db"].value("nominal", json()), 3) + " dB with the nominal parameters, " +
             N(r["gap_rms_db"].value("calibrated", json()), 3) + " dB calibrated.");
    }
    for (const auto& rec : r.value("records", json::array())) {
      if (!rec.contains("sha256")) continue;
      const json band = rec.value("band_hz", json::array());
      const std::string sha = rec.value("sha256", std::string());
      s.Text("Record " + rec.value("name", std::string()) + ": " + rec.value("source", std::string()) +
             (sha.empty() ? std::string(" (simulated)") : ", SHA-256 " + sha) + ", " +
             N(rec.value("rpm", json())) +
             " rpm, " + N(rec.value("fs_hz", json())) + " Hz, " + N(rec.value("segments", json())) +
             " segments, band " + (band.size() == 2 ? N(band[0], 5) + "–" + N(band[1], 5) : "–") +
             " Hz (" + rec.value("band_method", std::string()) + ").");
    }
    for (const auto& note : r.value("notes", json::array())) s.Text("Note: " + note.get<std::string>());
    out.push_back(s);
  }
  {
    Section s{"Parameters", {}};
    Table t{{"parameter", "unit", "free", "start", "value", "std error", "std error (scaled)",
             "relative", "95 % interval", "bounds", "flags"},
            {}};
    for (const auto& p : r.value("parameters", json::array())) {
      std::string flags;
      for (const auto& f : p.value("flags", json::array())) flags += (flags.empty() ? "" : ", ") + f.get<std::string>();
      const bool free = p.value("free", false);
      t.rows.push_back({p.value("name", std::string()), p.value("unit", std::string()), free ? "yes" : "no",
                        N(p.value("initial", json())), N(p.value("value", json())),
                        N(p.value("std_error", json())), N(p.value("std_error_scaled", json())),
                        free ? N(p.value("relative_error", json()), 3) : "–",
                        free ? "[" + N(p.value("ci95_low", json())) + ", " + N(p.value("ci95_high", json())) + "]" : "–",
                        free ? "[" + N(p.value("lower", json())) + ", " + N(p.value("upper", json())) + "]" : "–",
                        flags});
    }
    s.Add(t);
    out.push_back(s);
  }
  {
    Section s{"Envelope spectra", {}};
    s.Text("The squared envelope spectrum of the frozen band: measured (mean over the segments) and "
           "simulated with the nominal and the calibrated parameters, with the measured fault "
           "harmonics marked.");
    for (const auto& rec : r.value("records", json::array())) {
      s.Plot("ses_" + SafeName(rec.value("name", std::string("record"))));
    }
    out.push_back(s);
  }
  {
    Section s{"Amplitude gap", {}};
    s.Text("SES line power of the fault family's harmonics, dB re 1 (m/s²)²: measured (mean of the "
           "segments, σ their spread), simulated with the nominal (config) and the calibrated "
           "parameters; residual = measured − calibrated.");
    Table t{{"record", "harmonic", "measured dB", "σ dB", "nominal dB", "calibrated dB", "residual dB", "residual σ"}, {}};
    for (const auto& g : r.value("amplitude_gap", json::array())) {
      t.rows.push_back({g.value("record", std::string()), N(g.value("harmonic", json())),
                        N(g.value("measured_db", json())), N(g.value("sigma_db", json()), 3),
                        N(g.value("nominal_db", json())), N(g.value("calibrated_db", json())),
                        N(g.value("residual_db", json()), 3), N(g.value("residual_sigma", json()), 3)});
    }
    s.Add(t);
    Table rms{{"record", "band Hz", "gap RMS nominal dB", "gap RMS calibrated dB"}, {}};
    for (const auto& rec : r.value("records", json::array())) {
      const json band = rec.value("band_hz", json::array());
      rms.rows.push_back({rec.value("name", std::string()),
                          band.size() == 2 ? N(band[0], 5) + "–" + N(band[1], 5) : "–",
                          N(rec.value("gap_rms_nominal_db", json()), 3), N(rec.value("gap_rms_calibrated_db", json()), 3)});
      s.Plot("lines_" + SafeName(rec.value("name", std::string("record"))));
    }
    s.Add(rms);
    out.push_back(s);
  }
  {
    Section s{"The gap explained", {}};
    s.Text("The RMS gap of each record's line levels, nominal model → calibrated, and each "
           "mechanism's share of the change (dB; negative closes the gap), order-averaged over "
           "the orders of switching the mechanisms on (Shapley: the shares add up to the change); "
           "± one standard deviation over draws from the fit's covariance, times √(reduced χ²) "
           "when that is above 1. Predicted records were not fitted.");
    std::vector<std::string> mechanisms;
    std::vector<std::pair<std::string, json>> rows;
    const auto attribution_of = [&](const json& rec) {
      const auto it = rec.find("gap_attribution");
      return it != rec.end() && it->is_object() ? *it : empty;
    };
    for (const auto& rec : r.value("records", json::array())) {
      rows.push_back({"fitted", rec});
    }
    const auto validation = r.find("validation");
    const json& v = validation != r.end() && validation->is_object() ? *validation : empty;
    for (const auto& rec : v.value("records", json::array())) {
      rows.push_back({"predicted", rec});
    }
    for (const auto& [role, rec] : rows) {
      for (const auto& m : attribution_of(rec).value("shares", json::array())) {
        const std::string name = m.value("mechanism", std::string());
        if (std::find(mechanisms.begin(), mechanisms.end(), name) == mechanisms.end()) {
          mechanisms.push_back(name);
        }
      }
    }
    Table t{{"record", "role", "nominal gap dB"}, {}};
    for (const auto& m : mechanisms) t.header.push_back(m + " dB");
    t.header.push_back("calibrated gap dB");
    const auto pm = [](const json& v, const json& sd) {
      return N(v, 3) + (sd.is_number() ? " ± " + N(sd, 2) : "");
    };
    for (const auto& [role, rec] : rows) {
      const json a = attribution_of(rec);
      if (a.empty()) continue;
      std::vector<std::string> row = {rec.value("name", std::string()), role,
                                      N(a.value("nominal_gap_db", json()), 3)};
      for (const auto& m : mechanisms) {
        std::string cell = "–";
        for (const auto& sh : a.value("shares", json::array())) {
          if (sh.value("mechanism", std::string()) == m) {
            cell = pm(sh.value("share_db", json()), sh.value("share_sd_db", json()));
          }
        }
        row.push_back(cell);
      }
      row.push_back(pm(a.value("calibrated_gap_db", json()), a.value("calibrated_gap_sd_db", json())));
      t.rows.push_back(row);
    }
    if (t.rows.empty()) {
      s.Text("No attribution by mechanism was computed.");
    } else {
      s.Add(t);
    }
    out.push_back(s);
  }
  {
    Section s{"Attribution", {}};
    s.Text("Change of each line level (dB) when one parameter alone moves from its nominal to its "
           "calibrated value, the others nominal; the interaction is what these do not add up to.");
    for (const auto& rec : r.value("records", json::array())) {
      Table t{{"record " + rec.value("name", std::string()), "harmonic 1", "2", "3", "4", "5"}, {}};
      for (const auto& a : rec.value("attribution", json::array())) {
        std::vector<std::string> row = {a.value("parameter", std::string())};
        for (const auto& v : a.value("line_change_db", json::array())) row.push_back(N(v, 3));
        t.rows.push_back(row);
      }
      std::vector<std::string> row = {"interaction"};
      for (const auto& v : rec.value("interaction_db", json::array())) row.push_back(N(v, 3));
      t.rows.push_back(row);
      t.header.resize(std::max(t.header.size(), row.size()));
      s.Add(t);
    }
    out.push_back(s);
  }
  {
    Section s{"Correlations", {}};
    const json& cov = r.value("covariance", empty);
    const json corr = cov.value("correlation", json::array());
    std::vector<std::string> names;
    for (const auto& p : r.value("parameters", json::array())) {
      if (p.value("free", false)) names.push_back(p.value("name", std::string()));
    }
    if (corr.empty()) {
      s.Text("No correlation matrix: " + cov.value("message", std::string("the covariance was not determined")));
    } else {
      Table t{{""}, {}};
      for (const auto& n : names) t.header.push_back(n);
      for (size_t i = 0; i < corr.size() && i < names.size(); ++i) {
        std::vector<std::string> row = {names[i]};
        for (const auto& v : corr[i]) row.push_back(N(v, 3));
        t.rows.push_back(row);
      }
      s.Add(t);
      s.Plot("correlation");
    }
    std::string pairs;
    for (const auto& p : u.value("strongly_correlated", json::array())) {
      pairs += (pairs.empty() ? "" : "; ") + p.value("a", std::string()) + " and " +
               p.value("b", std::string()) + " (" + N(p.value("correlation", json()), 3) + ")";
    }
    s.Text(pairs.empty() ? "No pair is correlated beyond |ρ| = 0.9." : "Strongly correlated (|ρ| > 0.9): " + pairs + ".");
    out.push_back(s);
  }
  {
    Section s{"Identifiability", {}};
    s.Text("Singular values S of the whitened Jacobian and their directions: the data pin each "
           "combination to ±1/S (in the solver's variables: relative for log-scaled parameters). "
           "The best-determined combination is " + u.value("determined_combination", std::string("–")) + ".");
    Table t{{"S", "±1/S", "combination", "determined"}, {}};
    for (const auto& d : u.value("directions", json::array())) {
      t.rows.push_back({N(d.value("singular_value", json())), N(d.value("half_width", json()), 3),
                        d.value("combination", std::string()), d.value("determined", false) ? "yes" : "NO"});
    }
    s.Add(t);
    out.push_back(s);
  }
  {
    Section s{"Bootstrap", {}};
    const json bs = r.value("bootstrap", json::object());
    const int resamples = bs.value("resamples", 0);
    if (resamples == 0) {
      s.Text("No segment bootstrap (calibration.bootstrap = 0). The linearised errors assume "
             "independent features; spectral bins are correlated, so they can be optimistic.");
    } else {
      s.Text("Segment bootstrap: " + std::to_string(resamples) + " refits, each on the record's "
             "segments resampled with replacement, from the optimum (" +
             std::to_string(bs.value("iterations", 0)) + " iterations each), beside the "
             "linearised errors.");
      Table t{{"parameter", "value", "std error (linearised)", "bootstrap std", "bootstrap 95 %"}, {}};
      for (const auto& p : r.value("parameters", json::array())) {
        if (!p.value("free", false)) continue;
        const json ci = p.value("bootstrap_ci95", json::array());
        t.rows.push_back({p.value("name", std::string()), N(p.value("value", json())),
                          N(p.value("std_error", json())), N(p.value("bootstrap_std", json())),
                          ci.size() == 2 ? "[" + N(ci[0]) + ", " + N(ci[1]) + "]" : "–"});
      }
      s.Add(t);
    }
    out.push_back(s);
  }
  {
    Section s{"Multi-start", {}};
    Table t{{"start", "final", "cost", "termination"}, {}};
    for (const auto& st : r.value("starts", json::array())) {
      std::string a, b;
      for (const auto& v : st.value("start", json::array())) a += (a.empty() ? "" : ", ") + N(v);
      for (const auto& v : st.value("final", json::array())) b += (b.empty() ? "" : ", ") + N(v);
      t.rows.push_back({a, b, N(st.value("cost", json())), st.value("termination", std::string())});
    }
    if (t.rows.empty()) {
      s.Text("No multi-start (calibration.starts = 0).");
    } else {
      s.Add(t);
      s.Plot("starts");
    }
    out.push_back(s);
  }
  {
    Section s{"Convergence", {}};
    const json trace = fit.value("trace", json::array());
    s.Text("Cost of the accepted iterate after each iteration of the best full run (" +
           std::to_string(trace.size()) + " values).");
    if (!trace.empty()) s.Plot("trace");
    out.push_back(s);
  }
  if (!r.value("profiles", json::array()).empty()) {
    Section s{"Profile likelihood", {}};
    s.Text("The cost minimised over the other parameters with one held at each grid value; the "
           "95 % interval is where it stays within 1.92 (Δχ² = 3.84) of its minimum, beside the "
           "linearised one.");
    Table t{{"parameter", "profile 95 %", "linearised 95 %"}, {}};
    for (const auto& p : r["profiles"]) {
      std::string lin = "–";
      for (const auto& q : r.value("parameters", json::array())) {
        if (q.value("name", std::string()) == p.value("name", std::string())) {
          lin = "[" + N(q.value("ci95_low", json())) + ", " + N(q.value("ci95_high", json())) + "]";
        }
      }
      t.rows.push_back({p.value("name", std::string()),
                        std::string(p.value("low_open", false) ? "(beyond) " : "") + "[" +
                            N(p.value("ci95_low", json())) + ", " + N(p.value("ci95_high", json())) + "]" +
                            (p.value("high_open", false) ? " (beyond)" : ""),
                        lin});
      s.Plot("profile_" + SafeName(p.value("name", std::string())));
    }
    s.Add(t);
    out.push_back(s);
  }
  if (r.contains("validation")) {
    Section s{"Validation", {}};
    s.Text("Records predicted with the calibrated parameters, not fitted.");
    Table t{{"record", "gap RMS nominal dB", "gap RMS predicted dB"}, {}};
    for (const auto& v : r["validation"].value("records", json::array())) {
      t.rows.push_back({v.value("name", std::string()), N(v.value("gap_rms_nominal_db", json()), 3),
                        N(v.value("gap_rms_predicted_db", json()), 3)});
    }
    s.Add(t);
    out.push_back(s);
  }
  if (r.contains("slip_jitter_profile")) {
    Section s{"Slip-jitter profile", {}};
    Table t{{"slip jitter rad", "final cost", "gap RMS dB", "converged"}, {}};
    for (const auto& p : r["slip_jitter_profile"]) {
      t.rows.push_back({N(p.value("slip_jitter_rad", json())), N(p.value("cost_final", json())),
                        N(p.value("gap_rms_calibrated_db", json()), 3), p.value("converged", false) ? "yes" : "no"});
    }
    s.Add(t);
    out.push_back(s);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& CalibrationReportSections() {
  static const std::vector<std::string> kSections = {
      "Summary", "Parameters", "Envelope spectra", "Amplitude gap", "The gap explained", "Attribution", "Correlations",
      "Identifiability", "Bootstrap", "Multi-start", "Convergence"};
  return kSections;
}

std::vector<std::pair<std::string, std::string>> CalibrationPlotScripts(const json& r) {
  std::vector<std::pair<std::string, std::string>> plots;
  // Line levels per record: measured (with σ), nominal, calibrated against the harmonic order.
  std::map<std::string, std::ostringstream> data;
  for (const auto& g : r.value("amplitude_gap", json::array())) {
    auto& d = data[g.value("record", std::string("record"))];
    const auto num = [](const json& v) { return v.is_number() ? v.get<double>() : NAN; };
    d << num(g.value("harmonic", json())) << " " << num(g.value("measured_db", json())) << " "
      << num(g.value("sigma_db", json())) << " " << num(g.value("nominal_db", json())) << " "
      << num(g.value("calibrated_db", json())) << "\n";
  }
  for (auto& [name, d] : data) {
    std::ostringstream s;
    s << "$d << EOD\n" << d.str() << "EOD\n"
      << "set title 'Record " << SafeName(name) << ": SES line levels of the fault family' noenhanced\n"
      << "set xlabel 'harmonic order'\nset ylabel 'line power [dB re 1 (m/s^2)^2]' noenhanced\n"
      << "set grid\nset key outside right\nset xtics 1\nset offsets 0.3, 0.3, 0, 0\n"
      << "plot $d using 1:2:3 with yerrorbars pointtype 7 linecolor rgb '#303030' title 'measured', \\\n"
      << "  $d using 1:4 with linespoints dashtype 2 linecolor rgb '#1f77b4' title 'nominal', \\\n"
      << "  $d using 1:5 with linespoints linecolor rgb '#d62728' title 'calibrated'\n";
    plots.push_back({"lines_" + SafeName(name), s.str()});
  }
  // Envelope spectra per record: measured (segment mean), nominal and calibrated, log scale, with
  // the measured fault harmonics marked.
  for (const auto& rec : r.value("records", json::array())) {
    const json ses = rec.value("ses", json::object());
    const json f = ses.value("frequency_hz", json::array());
    const json meas = ses.value("measured", json::array());
    if (f.empty() || meas.size() != f.size()) continue;
    const json nom = ses.value("nominal", json::array()), cal = ses.value("calibrated", json::array());
    std::ostringstream s;
    s << "$s << EOD\n";
    for (size_t k = 1; k < f.size(); ++k) {
      const auto at = [&](const json& a) {
        const double v = k < a.size() && a[k].is_number() ? a[k].get<double>() : NAN;
        return v > 0 ? v : NAN;
      };
      s << f[k].get<double>() << " " << at(meas) << " " << at(nom) << " " << at(cal) << "\n";
    }
    s << "EOD\n";
    const std::string name = SafeName(rec.value("name", std::string("record")));
    s << "set title 'Record " << name << ": squared envelope spectrum of the band' noenhanced\n"
      << "set xlabel 'frequency [Hz]'\nset ylabel 'SES amplitude [(m/s^2)^2]' noenhanced\n"
      << "set logscale y\nset grid\nset key outside right\nset xrange [0:" << f.back().get<double>() << "]\n";
    const double fh = ses.value("fault_hz_measured", json(0.0)).get<double>();
    for (int n = 1; fh > 0 && n * fh < f.back().get<double>(); ++n) {
      s << "set arrow from " << n * fh << ", graph 0 to " << n * fh
        << ", graph 1 nohead dashtype 3 linecolor rgb '#888888'\n";
    }
    s << "plot $s using 1:2 with lines linecolor rgb '#303030' title 'measured (segment mean)', \\\n"
      << "  $s using 1:3 with lines linecolor rgb '#1f77b4' title 'nominal', \\\n"
      << "  $s using 1:4 with lines linecolor rgb '#d62728' title 'calibrated', \\\n"
      << "  NaN with lines dashtype 3 linecolor rgb '#888888' title 'measured fault harmonics'\n";
    plots.push_back({"ses_" + name, s.str()});
  }
  // Correlation heatmap.
  const json corr = r.value("covariance", json::object()).value("correlation", json::array());
  if (!corr.empty()) {
    std::vector<std::string> names;
    for (const auto& p : r.value("parameters", json::array())) {
      if (p.value("free", false)) names.push_back(p.value("name", std::string()));
    }
    std::ostringstream s;
    s << "$c << EOD\n";
    for (size_t i = 0; i < corr.size(); ++i) {
      for (size_t j = 0; j < corr[i].size(); ++j) s << j << " " << i << " " << corr[i][j].get<double>() << "\n";
      s << "\n";
    }
    s << "EOD\nset title 'Correlation of the free parameters'\nset cbrange [-1:1]\n"
      << "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\nset size ratio -1\n"
      << "set xrange [-0.5:" << corr.size() - 0.5 << "]\nset yrange [" << corr.size() - 0.5 << ":-0.5]\n"
      << "set xtics rotate by 30 right noenhanced (";
    for (size_t i = 0; i < names.size(); ++i) s << (i ? ", " : "") << "'" << names[i] << "' " << i;
    s << ")\nset ytics noenhanced (";
    for (size_t i = 0; i < names.size(); ++i) s << (i ? ", " : "") << "'" << names[i] << "' " << i;
    s << ")\nplot $c using 1:2:3 with image pixels notitle, $c using 1:2:(sprintf('%.2f', $3)) with labels notitle\n";
    plots.push_back({"correlation", s.str()});
  }
  // Multi-start costs, sorted.
  std::vector<double> costs;
  for (const auto& st : r.value("starts", json::array())) {
    if (st.value("cost", json()).is_number()) costs.push_back(st["cost"].get<double>());
  }
  if (!costs.empty()) {
    std::sort(costs.begin(), costs.end());
    std::ostringstream s;
    s << "$s << EOD\n";
    for (size_t i = 0; i < costs.size(); ++i) s << i + 1 << " " << costs[i] << "\n";
    s << "EOD\nset title 'Final cost of every multi-start point, sorted'\nset xlabel 'rank'\n"
      << "set ylabel 'cost (half chi^2)' noenhanced\nset logscale y\nset grid\nset boxwidth 0.6\n"
      << "set style fill solid 0.6\nplot $s using 1:2 with boxes linecolor rgb '#1f77b4' notitle\n";
    plots.push_back({"starts", s.str()});
  }
  const json trace = r.value("fit", json::object()).value("trace", json::array());
  if (!trace.empty()) {
    std::ostringstream s;
    s << "$t << EOD\n";
    for (size_t i = 0; i < trace.size(); ++i) s << i << " " << trace[i].get<double>() << "\n";
    s << "EOD\nset title 'Convergence of the best full run'\nset xlabel 'iteration'\n"
      << "set ylabel 'cost (half chi^2)' noenhanced\nset logscale y\nset grid\n"
      << "plot $t using 1:2 with linespoints pointtype 7 linecolor rgb '#d62728' notitle\n";
    plots.push_back({"trace", s.str()});
  }
  for (const auto& p : r.value("profiles", json::array())) {
    const json v = p.value("values", json::array()), c = p.value("costs", json::array());
    double cmin = INFINITY;
    for (const auto& x : c) {
      if (x.is_number()) cmin = std::min(cmin, x.get<double>());
    }
    if (!std::isfinite(cmin)) continue;
    std::ostringstream s;
    s << "$p << EOD\n";
    for (size_t k = 0; k < v.size() && k < c.size(); ++k) {
      if (c[k].is_number()) s << v[k].get<double>() << " " << c[k].get<double>() - cmin << "\n";
    }
    const std::string name = SafeName(p.value("name", std::string()));
    s << "EOD\nset title 'Profile likelihood of " << name << "' noenhanced\n"
      << "set xlabel '" << name << "' noenhanced\nset ylabel 'cost - minimum' noenhanced\nset grid\n"
      << "plot $p using 1:2 with linespoints pointtype 7 linecolor rgb '#1f77b4' title 'profile', "
      << "1.92 with lines dashtype 2 linecolor rgb '#d62728' title '95 % level (1.92)'\n";
    plots.push_back({"profile_" + name, s.str()});
  }
  return plots;
}

std::string CalibrationMarkdown(const json& r, const std::map<std::string, std::string>& plots) {
  std::ostringstream md;
  md << "# Calibration report\n\n";
  for (const Section& s : BuildSections(r)) {
    md << "## " << s.title << "\n\n";
    for (const Block& b : s.blocks) {
      if (b.kind == Block::kText) md << b.text << "\n\n";
      if (b.kind == Block::kTable) md << b.table.Markdown() << "\n";
      if (b.kind == Block::kPlot && plots.count(b.text)) md << "![" << b.text << "](plots/" << b.text << ".svg)\n\n";
    }
  }
  if (plots.empty()) md << "_No plots: gnuplot was not available._\n";
  return md.str();
}

std::string CalibrationHtml(const json& r, const std::map<std::string, std::string>& plots) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<title>Calibration report</title><style>"
       "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;"
       "padding:3px 7px;text-align:right}th{background:#eee}td:first-child{text-align:left}"
       "figure{margin:1em 0}figure svg{max-width:100%;height:auto}"
       "</style></head><body>\n<h1>Calibration report</h1>\n<nav><ul>";
  const std::vector<Section> sections = BuildSections(r);
  for (size_t i = 0; i < sections.size(); ++i) {
    h << "<li><a href=\"#s" << i << "\">" << Html(sections[i].title) << "</a></li>";
  }
  h << "</ul></nav>\n";
  for (size_t i = 0; i < sections.size(); ++i) {
    const Section& s = sections[i];
    h << "<section id=\"s" << i << "\"><h2>" << Html(s.title) << "</h2>\n";
    for (const Block& b : s.blocks) {
      if (b.kind == Block::kText) h << "<p>" << Html(b.text) << "</p>\n";
      if (b.kind == Block::kTable) h << b.table.ToHtml();
      if (b.kind == Block::kPlot) {
        const auto it = plots.find(b.text);
        if (it == plots.end()) continue;
        // The SVG inline, without its XML prolog.
        std::string svg = it->second;
        const size_t start = svg.find("<svg");
        if (start != std::string::npos) svg = svg.substr(start);
        h << "<figure class=\"plot\" id=\"plot-" << Html(b.text) << "\">" << svg << "</figure>\n";
      }
    }
    h << "</section>\n";
  }
  if (plots.empty()) h << "<p><em>No plots: gnuplot was not available.</em></p>\n";
  h << "</body></html>\n";
  return h.str();
}

bool WriteCalibrationReports(const json& r, const std::string& out_dir, std::string* note,
                             std::string* error) {
  if (!r.contains("parameters") || !r.contains("fit")) {
    return Fail(error, "the report has no 'parameters' or 'fit': not a bearingcal calibration report");
  }
  std::map<std::string, std::string> svgs;
  std::string version;
  note->clear();
  if (GnuplotAvailable(&version)) {
    if (!EnsureDirectory(out_dir + "/plots", error)) return false;
    for (const auto& [name, script] : CalibrationPlotScripts(r)) {
      const std::string path = out_dir + "/plots/" + name + ".svg";
      std::string why;
      if (!RenderGnuplot(script, path, &why)) return Fail(error, "plot " + name + ": " + why);
      std::ifstream in(path);
      std::ostringstream text;
      text << in.rdbuf();
      svgs[name] = text.str();
    }
  } else {
    *note = "gnuplot not found: the reports have no plots (apt-get install gnuplot-nox)";
  }
  if (!WriteFileAtomic(out_dir + "/report.md", CalibrationMarkdown(r, svgs), error)) return false;
  return WriteFileAtomic(out_dir + "/report.html", CalibrationHtml(r, svgs), error);
}

}  // namespace bearingcal
