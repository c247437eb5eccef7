#include "studies/vibration_studies.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "calibrate/parallel.h"
#include "workflows/run_config.h"
#include "model/bearing.h"
#include "model/simulator.h"
#include "reports/gnuplot.h"
#include "signal/envelope.h"
#include "signal/spectrum.h"

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A level difference one sees on the paper's amplitude plots: "significant", "visible" (12 %).
constexpr double kVisibleDb = 1.0;
// "Rapid from 500 to 1400 N, gentle after" (Fig. 23): the mean slope below the knee at least this
// many times the mean slope above it.
constexpr double kKneeSlopeRatio = 2.0;
constexpr double kKneeLoadN = 1400.0;         // the paper's knee (Figs 23, 26)
constexpr double kHeavyLoadN = 3000.0;        // "beyond 3000 N" (Fig. 26)
constexpr double kBandHalfWidthRel = 0.3;     // default band f_r (1 ± 0.3)
constexpr double kAntiAliasPassband = 0.8;    // of Nyquist: the simulator's flat passband
constexpr int kMinSearchBins = 3;
constexpr int kMaxConditions = 500;

enum class Axis { kSpeed, kLoad };

struct StudyDefinition {
  const char* name;
  Axis axis;
  bool friction;  // μ = 0 and μ > 0 (true) or μ = 0 only
  const char* figure;
  const char* title;
  std::vector<double> speeds_rpm;
  std::vector<double> loads_n;
};

std::vector<double> Steps(double lo, double hi, double step) {
  std::vector<double> out;
  for (double x = lo; x <= hi + 1e-9; x += step) out.push_back(x);
  return out;
}

const std::vector<StudyDefinition>& Studies() {
  static const std::vector<StudyDefinition> studies = {
      {"bpfo_vs_speed", Axis::kSpeed, false, "Figs 20–22",
       "BPFO envelope amplitude against shaft speed at 500 and 1500 N, no friction",
       {1800, 2000, 2200, 2400}, {500, 1500}},
      {"bpfo_vs_load", Axis::kLoad, false, "Fig. 23",
       "BPFO envelope amplitude against bearing load at 1772 rpm, no friction", {1772},
       Steps(500, 3000, 100)},
      {"friction_vs_speed", Axis::kSpeed, true, "Figs 24–25",
       "BPFO envelope amplitude with and without sliding friction against shaft speed at 1500 N",
       {1800, 2000, 2200, 2400}, {1500}},
      {"friction_vs_load", Axis::kLoad, true, "Fig. 26",
       "BPFO envelope amplitude with and without sliding friction against bearing load at "
       "1772 rpm",
       {1772}, Steps(500, 4000, 250)},
  };
  return studies;
}

const StudyDefinition* FindStudy(const std::string& name) {
  for (const StudyDefinition& d : Studies()) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// --- The grid ------------------------------------------------------------------------------------

// A curve of the plot: fixed "other" variable and μ, the axis varying.
struct Series {
  std::string label;
  double other = 0;  // load (speed axis) or speed (load axis)
  double mu = 0;
  std::vector<size_t> rows;  // indices into the conditions, in axis order
};

struct Grid {
  std::vector<double> axis;  // rpm or N, sorted
  std::vector<Series> series;
  std::vector<VibrationCondition> conditions;
};

Grid MakeGrid(const StudyDefinition& def, const VibrationStudyOptions& o) {
  std::vector<double> speeds = o.speeds_rpm.empty() ? def.speeds_rpm : o.speeds_rpm;
  std::vector<double> loads = o.loads_n.empty() ? def.loads_n : o.loads_n;
  std::sort(speeds.begin(), speeds.end());
  std::sort(loads.begin(), loads.end());
  const bool speed_axis = def.axis == Axis::kSpeed;
  Grid g;
  g.axis = speed_axis ? speeds : loads;
  const std::vector<double>& others = speed_axis ? loads : speeds;
  std::vector<double> mus = {0.0};
  if (def.friction) mus.push_back(o.friction_coefficient);
  for (double other : others) {
    for (double mu : mus) {
      Series s;
      s.other = other;
      s.mu = mu;
      const std::string other_label =
          speed_axis ? StudyNum(other) + " N" : StudyNum(other) + " rpm";
      const std::string mu_label = "μ = " + StudyNum(mu);
      if (!def.friction) {
        s.label = other_label;
      } else {
        s.label = others.size() > 1 ? other_label + ", " + mu_label : mu_label;
      }
      for (double x : g.axis) {
        VibrationCondition c;
        c.series = s.label;
        c.rpm = speed_axis ? x : other;
        c.load_n = speed_axis ? other : x;
        c.friction_coefficient = mu;
        s.rows.push_back(g.conditions.size());
        g.conditions.push_back(c);
      }
      g.series.push_back(s);
    }
  }
  return g;
}

// --- One condition -------------------------------------------------------------------------------

struct Analysis {
  double band_lo_hz = 0, band_hi_hz = 0;
  int harmonics = 3;
  double slip_tolerance = 0.01;
};

bool RunCondition(const RunConfig& base, const VibrationStudyOptions& o, const Analysis& a,
                  VibrationCondition* c, double* resolution_hz, std::string* error) {
  RunConfig run = base;
  const double base_rpm = base.setup.shaft_rpm;
  run.setup.shaft_rpm = c->rpm;
  if (o.scale_entrainment_with_speed && run.setup.entrainment_speed_m_s > 0.0 && base_rpm > 0.0) {
    run.setup.entrainment_speed_m_s *= c->rpm / base_rpm;
  }
  // `damping_excitation: shaft` was set from the config's speed; 0 (BPFO) follows by itself.
  if (run.setup.damping_excitation_rad_s > 0.0 && base_rpm > 0.0) {
    run.setup.damping_excitation_rad_s *= c->rpm / base_rpm;
  }
  run.params.radial_load_n = c->load_n;
  run.params.friction_coefficient = c->friction_coefficient;
  run.simulation.duration_s = o.duration_s;

  SimulationResult<double> result;
  std::string why;
  if (!Simulate(run.setup, run.params, run.simulation, &result, &why)) {
    *error = why;
    return false;
  }
  const std::vector<double>& x = result.acceleration;
  const double fs = result.output_fs_hz;
  const double n = static_cast<double>(x.size());
  double mean = 0;
  for (double v : x) mean += v / n;
  double m2 = 0, m4 = 0, peak = 0, sum_sq = 0;
  for (double v : x) {
    const double d = v - mean;
    m2 += d * d / n;
    m4 += d * d * d * d / n;
    sum_sq += v * v;
    peak = std::max(peak, std::fabs(v));
  }
  c->rms_m_s2 = std::sqrt(sum_sq / n);
  c->peak_m_s2 = peak;
  c->kurtosis = m2 > 0 ? m4 / (m2 * m2) : 0.0;

  const FaultFrequencies f = ComputeFaultFrequencies(run.setup.geometry, c->rpm);
  c->bpfo_hz = f.bpfo_hz;
  EnvelopeOptions eo;
  eo.band_lo_hz = a.band_lo_hz;
  eo.band_hi_hz = a.band_hi_hz;
  eo.squared = false;  // |z|: amplitudes in the signal's unit
  eo.window = WindowKind::kFlatTop;
  eo.max_frequency_hz =
      std::min(0.5 * fs, (a.harmonics + 1) * f.bpfo_hz * (1.0 + a.slip_tolerance));
  EnvelopeSpectrum<double> env;
  if (!ComputeEnvelopeSpectrum(x, fs, eo, &env, &why)) {
    *error = "envelope: " + why;
    return false;
  }
  *resolution_hz = env.resolution_hz;
  const double df = env.resolution_hz;
  const int last = static_cast<int>(env.amplitude.size()) - 1;
  c->harmonic_hz.assign(a.harmonics, 0.0);
  c->amplitude_m_s2.assign(a.harmonics, 0.0);
  c->amplitude_db.assign(a.harmonics, 0.0);
  for (int k = 1; k <= a.harmonics; ++k) {
    const double centre = k * f.bpfo_hz;
    const double half = std::max(kMinSearchBins * df, a.slip_tolerance * centre);
    const int lo = std::max(1, static_cast<int>(std::ceil((centre - half) / df)));
    const int hi = std::min(last, static_cast<int>(std::floor((centre + half) / df)));
    int best = lo;
    for (int i = lo; i <= hi; ++i) {
      if (env.amplitude[i] > env.amplitude[best]) best = i;
    }
    double shift = 0.0;
    if (best > 0 && best < last) {
      const double l = env.amplitude[best - 1], m = env.amplitude[best],
                   r = env.amplitude[best + 1];
      const double denom = l - 2 * m + r;
      if (denom < 0) shift = std::clamp(0.5 * (l - r) / denom, -0.5, 0.5);
    }
    c->harmonic_hz[k - 1] = (best + shift) * df;
    c->amplitude_m_s2[k - 1] = env.amplitude[best];
    c->amplitude_db[k - 1] = ToDb(env.amplitude[best], 1.0);
  }
  const PreparedModel<double>& pm = result.prepared;
  c->bearing_load_n = pm.bearing_load_n;
  c->shaft_force_n = pm.shaft_force_n;
  c->max_ball_load_n = pm.max_ball_load_n;
  c->loaded_balls = pm.loaded_balls;
  c->contact_constant_n_per_m1_5 = pm.derived.contact_constant;
  c->contact_damping_n_s_per_m = pm.derived.contact_damping_n_s_per_m;
  c->entrainment_speed_m_s = run.setup.entrainment_speed_m_s > 0.0
                                 ? run.setup.entrainment_speed_m_s
                                 : KinematicEntrainmentSpeed(run.setup.geometry, c->rpm);
  c->step_s = result.step.step_s;
  return true;
}

std::string ConditionName(const VibrationCondition& c) {
  return StudyNum(c.rpm) + " rpm, " + StudyNum(c.load_n) + " N, μ = " +
         StudyNum(c.friction_coefficient);
}

// --- Series arithmetic ---------------------------------------------------------------------------

double AxisValue(const StudyDefinition& def, const VibrationCondition& c) {
  return def.axis == Axis::kSpeed ? c.rpm : c.load_n;
}

// Amplitude of harmonic k (0-based) along a series.
std::vector<double> Amplitudes(const Grid& g, const Series& s, int k) {
  std::vector<double> a;
  for (size_t i : s.rows) a.push_back(g.conditions[i].amplitude_m_s2[k]);
  return a;
}

bool StrictlyRising(const std::vector<double>& y) {
  for (size_t i = 1; i < y.size(); ++i) {
    if (!(y[i] > y[i - 1])) return false;
  }
  return y.size() >= 2;
}

int FallingSteps(const std::vector<double>& y) {
  int n = 0;
  for (size_t i = 1; i < y.size(); ++i) n += y[i] <= y[i - 1];
  return n;
}

// Piecewise-linear y(x) on the sorted grid; x within [x.front(), x.back()].
double Interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  for (size_t i = 1; i < x.size(); ++i) {
    if (at <= x[i] + 1e-9) {
      const double t = (at - x[i - 1]) / (x[i] - x[i - 1]);
      return y[i - 1] + t * (y[i] - y[i - 1]);
    }
  }
  return y.back();
}

bool Covers(const std::vector<double>& x, double at) {
  return !x.empty() && at >= x.front() - 1e-9 && at <= x.back() + 1e-9;
}

std::string Db(double ratio) {
  const double d = 20.0 * std::log10(ratio);
  return (d >= 0 ? "+" : "−") + StudyFixed(std::fabs(d), 2) + " dB";
}

std::string Amp(double a) { return StudyNum(a, 4) + " m/s²"; }

// The frictionless series with the same other variable as s (friction studies).
const Series* Frictionless(const Grid& g, const Series& s) {
  for (const Series& t : g.series) {
    if (t.mu == 0.0 && t.other == s.other) return &t;
  }
  return nullptr;
}

// --- CSV -----------------------------------------------------------------------------------------

std::string Csv(const std::string& name, const VibrationStudyResult& r, int harmonics,
                double duration_s) {
  std::ostringstream s;
  s << "study,series,rpm,bearing_load_n,shaft_force_n,friction_coefficient,bpfo_hz";
  for (int k = 1; k <= harmonics; ++k) {
    s << ",h" << k << "_hz,h" << k << "_amplitude_m_s2,h" << k << "_db";
  }
  s << ",rms_m_s2,peak_m_s2,kurtosis,max_ball_load_n,loaded_balls,contact_constant_n_per_m1_5,"
       "contact_damping_n_s_per_m,"
       "entrainment_speed_m_s,band_lo_hz,band_hi_hz,resolution_hz,duration_s,step_s\n";
  s << std::setprecision(7);
  for (const VibrationCondition& c : r.conditions) {
    s << name << ",\"" << c.series << "\"," << c.rpm << "," << c.bearing_load_n << ","
      << c.shaft_force_n << "," << c.friction_coefficient << "," << c.bpfo_hz;
    for (int k = 0; k < harmonics; ++k) {
      s << "," << c.harmonic_hz[k] << "," << c.amplitude_m_s2[k] << "," << c.amplitude_db[k];
    }
    s << "," << c.rms_m_s2 << "," << c.peak_m_s2 << "," << c.kurtosis << "," << c.max_ball_load_n
      << "," << c.loaded_balls << "," << c.contact_constant_n_per_m1_5 << ","
      << c.contact_damping_n_s_per_m << ","
      << c.entrainment_speed_m_s << "," << r.band_lo_hz << "," << r.band_hi_hz << ","
      << r.resolution_hz << "," << duration_s << "," << c.step_s << "\n";
  }
  return s.str();
}

// --- Plot ----------------------------------------------------------------------------------------

std::string PlotScript(const StudyDefinition& def, const Grid& g, const VibrationStudyResult& r,
                       int harmonics) {
  const bool speed_axis = def.axis == Axis::kSpeed;
  std::ostringstream s;
  s << std::setprecision(7);
  // One data block per series: x, then the amplitude of each harmonic.
  for (size_t j = 0; j < g.series.size(); ++j) {
    s << "$s" << j << " << EOD\n";
    for (size_t i : g.series[j].rows) {
      const VibrationCondition& c = g.conditions[i];
      s << AxisValue(def, c);
      for (int k = 0; k < harmonics; ++k) s << " " << c.amplitude_m_s2[k];
      s << "\n";
    }
    s << "EOD\n";
  }
  // Friction studies: the level difference with − without friction, per harmonic.
  std::vector<size_t> friction_series;
  if (def.friction) {
    for (size_t j = 0; j < g.series.size(); ++j) {
      const Series* base = Frictionless(g, g.series[j]);
      if (g.series[j].mu == 0.0 || base == nullptr) continue;
      friction_series.push_back(j);
      s << "$d" << j << " << EOD\n";
      for (size_t i = 0; i < g.series[j].rows.size(); ++i) {
        const VibrationCondition& c = g.conditions[g.series[j].rows[i]];
        const VibrationCondition& b = g.conditions[base->rows[i]];
        s << AxisValue(def, c);
        for (int k = 0; k < harmonics; ++k) s << " " << c.amplitude_db[k] - b.amplitude_db[k];
        s << "\n";
      }
      s << "EOD\n";
    }
  }
  const int panels = harmonics + (friction_series.empty() ? 0 : 1);
  const int cols = panels == 1 ? 1 : 2;
  const int rows = (panels + cols - 1) / cols;
  const std::string xlabel = speed_axis ? "shaft speed [rpm]" : "bearing load [N]";
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  std::string title = def.name;  // no '_': the enhanced SVG terminal would make it a subscript
  std::replace(title.begin(), title.end(), '_', ' ');
  s << "set multiplot layout " << rows << "," << cols << " title "
    << GnuplotQuote(title + " (paper " + def.figure + "): envelope spectrum at k·BPFO, band " +
                    StudyNum(r.band_lo_hz) + "–" + StudyNum(r.band_hi_hz) + " Hz")
    << "\n";
  const double span = g.axis.back() - g.axis.front();
  s << "set grid\nset key bottom right font ',9'\nset xlabel " << GnuplotQuote(xlabel) << "\n";
  if (span > 0) s << "set xtics " << StudyNiceStep(span / 5) << "\n";
  for (int k = 0; k < harmonics; ++k) {
    s << "set title " << GnuplotQuote(k == 0 ? std::string("BPFO") : std::to_string(k + 1) + "×BPFO")
      << "\nset ylabel 'envelope amplitude [m/s²]'\nplot ";
    for (size_t j = 0; j < g.series.size(); ++j) {
      s << (j ? ", " : "") << "$s" << j << " using 1:" << k + 2
        << " with linespoints pt 7 ps 0.6 lc rgb '" << colors[j % 6] << "'"
        << (g.series[j].mu > 0 ? " dt 2" : "") << " title " << GnuplotQuote(g.series[j].label);
    }
    s << "\n";
  }
  if (!friction_series.empty()) {
    s << "set title 'with − without friction'\nset ylabel 'level difference [dB]'\nplot ";
    bool first = true;
    for (size_t j : friction_series) {
      for (int k = 0; k < harmonics; ++k) {
        s << (first ? "" : ", ") << "$d" << j << " using 1:" << k + 2
          << " with linespoints pt 7 ps 0.6 lc rgb '" << colors[k % 6] << "' title "
          << GnuplotQuote((k == 0 ? std::string("BPFO") : std::to_string(k + 1) + "×BPFO") +
                          (friction_series.size() > 1 ? ", " + g.series[j].label : ""));
        first = false;
      }
    }
    s << "\n";
  }
  s << "unset multiplot\n";
  return s.str();
}

// --- Summary -------------------------------------------------------------------------------------

struct Verdict {
  std::string claim, ours, verdict;
};

std::string HarmonicName(int k) { return k == 0 ? "BPFO" : std::to_string(k + 1) + "×BPFO"; }

// "1800→2400 rpm: 0.51 → 1.12 m/s² (×2.20, +6.84 dB; ∝ rpm^2.9)".
std::string SeriesTrend(const StudyDefinition& def, const Grid& g, const Series& s, int k) {
  const std::vector<double> a = Amplitudes(g, s, k);
  const std::string unit = def.axis == Axis::kSpeed ? " rpm" : " N";
  std::string out = StudyNum(g.axis.front()) + "→" + StudyNum(g.axis.back()) + unit + ": " +
                    Amp(a.front()) + " → " + Amp(a.back()) + " (×" +
                    StudyNum(a.back() / a.front(), 3) + ", " + Db(a.back() / a.front());
  bool positive = true;
  for (double v : a) positive = positive && v > 0;
  if (positive && g.axis.size() >= 2) {
    out += "; ∝ " + std::string(def.axis == Axis::kSpeed ? "rpm" : "F") + "^" +
           StudyFixed(StudyLogLogSlope(g.axis, a), 2);
  }
  return out + ")";
}

// Mean slopes of harmonic 1 below and above `knee` within [lo, hi] (interpolated).
struct KneeSlopes {
  bool ok = false;
  double below = 0, above = 0, lo = 0, hi = 0;
};

KneeSlopes Knee(const Grid& g, const Series& s, double knee, double hi_limit) {
  KneeSlopes r;
  const std::vector<double> a = Amplitudes(g, s, 0);
  const double lo = g.axis.front(), hi = std::min(g.axis.back(), hi_limit);
  if (!(lo < knee && knee < hi)) return r;
  r.ok = true;
  r.lo = lo;
  r.hi = hi;
  const double at_lo = Interpolate(g.axis, a, lo), at_knee = Interpolate(g.axis, a, knee),
               at_hi = Interpolate(g.axis, a, hi);
  r.below = (at_knee - at_lo) / (knee - lo);
  r.above = (at_hi - at_knee) / (hi - knee);
  return r;
}

std::string KneeText(const KneeSlopes& k) {
  return "mean slope " + StudyNum(k.lo) + "–" + StudyNum(kKneeLoadN) + " N " +
         StudyNum(k.below * 1000, 3) + " (m/s²)/kN, " + StudyNum(kKneeLoadN) + "–" +
         StudyNum(k.hi) + " N " + StudyNum(k.above * 1000, 3) + " (m/s²)/kN (ratio " +
         StudyNum(k.above != 0 ? k.below / k.above : 0, 3) + "; a knee needs ≥ " +
         StudyNum(kKneeSlopeRatio) + ")";
}

std::string KneeVerdict(const KneeSlopes& k) {
  if (k.below <= 0) return "contradicted (no rise below the knee)";
  if (k.above <= 0) return "partly: rises below 1400 N, not above";
  if (k.below >= kKneeSlopeRatio * k.above) return "reproduced";
  if (k.below > k.above) return "partly: concave (flattening), but no distinct knee at 1400 N";
  return "contradicted (it rises faster above 1400 N)";
}

std::string Summary(const StudyDefinition& def, const VibrationStudyOptions& o, const Grid& g,
                    const VibrationStudyResult& r, const RunConfig& base,
                    const std::vector<std::string>& files) {
  const bool speed_axis = def.axis == Axis::kSpeed;
  const int H = o.harmonics;
  std::ostringstream s;
  s << "# " << def.name << ": " << def.title << " (paper " << def.figure << ")\n\n";
  s << "## Conditions\n\n";
  s << "* Base run: `" << r.config << "` (" << base.setup.geometry.name << ", "
    << (base.rig_name.empty() ? std::string("rig inline") : base.rig_name) << ", defect "
    << StudyNum(base.setup.defect.length_m / 0.0254 * 1e3, 3) << " mil long, drop H_r = "
    << StudyNum(base.params.defect_depth_m * 1e6, 3) << " µm); overridden per condition: speed, "
    << (base.setup.load_mode == LoadMode::kBearingLoad ? "bearing load" : "shaft force")
    << ", friction coefficient μ, duration " << StudyNum(o.duration_s) << " s.\n";
  s << "* Grid: " << (speed_axis ? "speeds " : "loads ");
  for (size_t i = 0; i < g.axis.size(); ++i) s << (i ? ", " : "") << StudyNum(g.axis[i]);
  s << (speed_axis ? " rpm" : " N") << "; series:";
  for (const Series& se : g.series) s << " " << se.label << ";";
  s << " " << g.conditions.size() << " simulations in " << StudyFixed(r.wall_s, 1) << " s.\n";
  if (def.friction) {
    s << "* With friction: μ = " << StudyNum(o.friction_coefficient)
      << " (the paper gives none; docs/model.md §5: EHL traction 0.001–0.05; the top of the range, "
         "friction's largest plausible effect). Without: μ = 0.\n";
  } else {
    s << "* No sliding friction (μ = 0, the paper's \"Ff = 0\").\n";
  }
  s << "* Measured: the envelope spectrum (spectrum of |z|, not squared; m/s²) of the "
    << (base.setup.sensor == SensorOutput::kResonatorAcceleration ? "resonator" : "pedestal")
    << " acceleration, one band " << StudyNum(r.band_lo_hz) << "–" << StudyNum(r.band_hi_hz)
    << " Hz for every condition"
    << (o.band_lo_hz > 0 || o.band_hi_hz > 0 ? " (given)"
                                             : " (the rig's resonator frequency ±30 %)")
    << ", flat-top window, resolution " << StudyNum(r.resolution_hz, 3)
    << " Hz; harmonic k is the largest bin within k·BPFO ±" << StudyNum(100 * o.slip_tolerance)
    << " %. dB re 1 m/s².\n";
  if (o.scale_entrainment_with_speed && base.setup.entrainment_speed_m_s > 0 && speed_axis) {
    s << "* Film entrainment speed scaled with the shaft speed: the config's "
      << StudyNum(base.setup.entrainment_speed_m_s) << " m/s at "
      << StudyNum(base.setup.shaft_rpm) << " rpm.\n";
  }
  s << "\n## Results\n\n| series | " << (speed_axis ? "rpm" : "load [N]");
  for (int k = 0; k < H; ++k) s << " | " << HarmonicName(k) << " [m/s²] | [dB]";
  s << " | RMS [m/s²] | kurtosis | max ball load [N] |\n|";
  for (int k = 0; k < 2 * H + 5; ++k) s << "---|";
  s << "\n";
  for (const Series& se : g.series) {
    for (size_t i : se.rows) {
      const VibrationCondition& c = g.conditions[i];
      s << "| " << se.label << " | " << StudyNum(AxisValue(def, c));
      for (int k = 0; k < H; ++k) {
        s << " | " << StudyNum(c.amplitude_m_s2[k], 4) << " | " << StudyFixed(c.amplitude_db[k], 2);
      }
      s << " | " << StudyNum(c.rms_m_s2, 4) << " | " << StudyFixed(c.kurtosis, 2) << " | "
        << StudyNum(c.max_ball_load_n, 4) << " |\n";
    }
  }
  s << "\n## Trend\n\n";
  for (const Series& se : g.series) {
    for (int k = 0; k < H; ++k) {
      const std::vector<double> a = Amplitudes(g, se, k);
      s << "* " << se.label << ", " << HarmonicName(k) << ": " << SeriesTrend(def, g, se, k)
        << (StrictlyRising(a) ? ", rising at every step"
                              : ", not monotonic (" + std::to_string(FallingSteps(a)) +
                                    " falling steps)")
        << ".\n";
    }
  }
  std::vector<Verdict> v;
  // Friction: level difference with − without per harmonic, over the grid.
  struct FrictionEffect {
    double min_db = 1e300, max_db = -1e300;
    std::vector<double> h1_db;  // along the first friction series
  };
  std::vector<FrictionEffect> effect(H);
  bool have_friction = false;
  if (def.friction) {
    for (const Series& se : g.series) {
      const Series* b = Frictionless(g, se);
      if (se.mu == 0 || b == nullptr) continue;
      const bool first = !have_friction;
      have_friction = true;
      for (size_t i = 0; i < se.rows.size(); ++i) {
        for (int k = 0; k < H; ++k) {
          const double d = g.conditions[se.rows[i]].amplitude_db[k] -
                           g.conditions[b->rows[i]].amplitude_db[k];
          effect[k].min_db = std::min(effect[k].min_db, d);
          effect[k].max_db = std::max(effect[k].max_db, d);
          if (first && k == 0) effect[0].h1_db.push_back(d);
        }
      }
    }
    if (have_friction) {
      s << "* Friction (μ = " << StudyNum(o.friction_coefficient) << " − μ = 0):";
      for (int k = 0; k < H; ++k) {
        s << " " << HarmonicName(k) << " " << StudyFixed(effect[k].min_db, 4) << " to "
          << StudyFixed(effect[k].max_db, 4) << " dB;";
      }
      s << " the tangential force is horizontal at the defect and the sensor vertical: friction "
           "only tilts the load zone (an O(μ²) loss of load at the defect) and acts through the "
           "small asymmetry of the passage (studies/vibration_studies.h).\n";
    }
  }
  s << "\n";

  const std::string axis_unit = speed_axis ? " rpm" : " N";
  if (speed_axis) {
    // Rising with speed, all series and harmonics.
    int rising = 0, total = 0;
    bool h1_all = true;
    std::string numbers;
    for (const Series& se : g.series) {
      for (int k = 0; k < H; ++k) {
        const bool up = StrictlyRising(Amplitudes(g, se, k));
        rising += up;
        ++total;
        if (k == 0) h1_all = h1_all && up;
      }
      numbers += (numbers.empty() ? "" : "; ") + se.label + " BPFO " + SeriesTrend(def, g, se, 0);
    }
    v.push_back({def.friction ? "\"the vibration response of the bearing would increase whether "
                                "there is friction force or not under different rotation "
                                "speeds\" (§6.4, Fig. 25)"
                              : "\"the amplitude of the faulty characteristic frequency and the "
                                "harmonic frequencies are enhanced with the increasing of "
                                "rotation speed\" (§6.1, Figs 20–21; at 1500 N, Fig. 22)",
                 numbers + "; " + std::to_string(rising) + " of " + std::to_string(total) +
                     " (series, harmonic) curves rise at every step",
                 rising == total ? "reproduced"
                 : h1_all        ? "partly: BPFO rises, not every harmonic"
                                 : "contradicted"});
    if (!def.friction) {
      // Curvature of the first series (500 N by default): increments per rpm.
      const Series& se = g.series.front();
      const std::vector<double> a = Amplitudes(g, se, 0);
      std::string inc;
      bool accelerating = g.axis.size() >= 3, up = true;
      double previous = -1e300;
      for (size_t i = 1; i < a.size(); ++i) {
        const double slope = (a[i] - a[i - 1]) / (g.axis[i] - g.axis[i - 1]) * 100.0;
        inc += (inc.empty() ? "" : ", ") + StudyNum(g.axis[i - 1]) + "→" + StudyNum(g.axis[i]) +
               " " + (slope >= 0 ? "+" : "") + StudyNum(slope, 3);
        accelerating = accelerating && slope > previous;
        up = up && slope > 0;
        previous = slope;
      }
      v.push_back({"\"the change of vibration amplitude would be slow at lower speed and "
                   "significantly enhanced when the speed is at higher speed\" (§6.1, Fig. 21)",
                   se.label + ", BPFO, change per 100 rpm [m/s²]: " + inc,
                   !up             ? "contradicted (not rising)"
                   : accelerating  ? "reproduced (the increments grow)"
                                   : "partly: rising, but the increments do not grow"});
      if (g.series.size() >= 2) {
        const Series& lo = g.series.front();
        const Series& hi = g.series.back();
        double min_ratio = 1e300, max_ratio = 0, max_shift_hz = 0;
        for (size_t i = 0; i < lo.rows.size(); ++i) {
          const VibrationCondition& a_lo = g.conditions[lo.rows[i]];
          const VibrationCondition& a_hi = g.conditions[hi.rows[i]];
          for (int k = 0; k < H; ++k) {
            const double ratio = a_hi.amplitude_m_s2[k] / a_lo.amplitude_m_s2[k];
            min_ratio = std::min(min_ratio, ratio);
            max_ratio = std::max(max_ratio, ratio);
          }
          max_shift_hz =
              std::max(max_shift_hz, std::fabs(a_hi.harmonic_hz[0] - a_lo.harmonic_hz[0]));
        }
        v.push_back({"\"with the increasing of radial load … the amplitude of vibration "
                     "response is significantly increasing. And the amplitudes of 2 × fBPFO and "
                     "3 × fBPFO are also increased\" (§6.2, Fig. 22 vs Fig. 20)",
                     hi.label + " over " + lo.label + ", every speed and harmonic: ×" +
                         StudyNum(min_ratio, 3) + " to ×" + StudyNum(max_ratio, 3) + " (" +
                         Db(min_ratio) + " to " + Db(max_ratio) + ")",
                     min_ratio <= 1.0 ? "contradicted"
                     : 20 * std::log10(min_ratio) >= kVisibleDb
                         ? "reproduced"
                         : "partly: higher, but by less than " + StudyNum(kVisibleDb) +
                               " dB somewhere"});
        v.push_back({"\"the characteristic frequency of the faulty outer ring at the same speed "
                     "is slightly changed\" by the load (§6.2)",
                     "found BPFO line moves by at most " + StudyNum(max_shift_hz, 3) +
                         " Hz between " + lo.label + " and " + hi.label + " (resolution " +
                         StudyNum(r.resolution_hz, 3) +
                         " Hz); the model's BPFO is kinematic (no load-dependent slip)",
                     max_shift_hz <= 1.5 * r.resolution_hz ? "reproduced (unchanged)"
                                                           : "contradicted"});
      }
      // Harmonic roll-off.
      int ordered = 0;
      for (const VibrationCondition& c : g.conditions) {
        bool falls = true;
        for (int k = 1; k < H; ++k) falls = falls && c.amplitude_m_s2[k] < c.amplitude_m_s2[k - 1];
        ordered += falls;
      }
      if (H >= 2) {
        v.push_back({"\"the increasing of the harmonic frequencies may result in the vibration "
                     "amplitudes decrease\" (§6.2; §6.1)",
                     "amplitude falls with the order at " + std::to_string(ordered) + " of " +
                         std::to_string(g.conditions.size()) + " conditions",
                     ordered == static_cast<int>(g.conditions.size()) ? "reproduced"
                     : ordered > 0                                      ? "partly"
                                                                        : "contradicted"});
      }
    }
  } else {
    const Series& se = g.series.front();  // μ = 0
    const std::vector<double> a = Amplitudes(g, se, 0);
    const int falling = FallingSteps(a);
    std::string numbers = se.label + " BPFO " + SeriesTrend(def, g, se, 0);
    bool all_rise = falling == 0;
    if (def.friction) {
      for (const Series& t : g.series) {
        if (&t == &se) continue;
        numbers += "; " + t.label + " " + SeriesTrend(def, g, t, 0);
        all_rise = all_rise && FallingSteps(Amplitudes(g, t, 0)) == 0;
      }
    }
    v.push_back(
        {def.friction ? "\"the amplitude of the vibration response of the bearing would be "
                        "basically increasing regardless of whether considering the friction "
                        "force or not under different radial loads\" (§6.4, Fig. 26)"
                      : "\"with the increasing of radial load, the amplitude of the "
                        "characteristic frequency of the faulty outer ring … would increase\" "
                        "(§6.2, Fig. 23)",
         numbers + (all_rise ? "; rising at every step"
                             : "; " + std::to_string(falling) + " falling steps (μ = 0)"),
         all_rise ? "reproduced"
         : a.back() > a.front() ? "partly: rising overall, not at every step"
                                : "contradicted"});
    const KneeSlopes knee = Knee(g, se, kKneeLoadN, def.friction ? kHeavyLoadN : 1e300);
    if (knee.ok) {
      v.push_back({def.friction ? "\"during the radial load from 1400 N to 3000 N, the amplitude "
                                  "of vibration response would be changed gently\" (§6.4, "
                                  "Fig. 26)"
                                : "\"during the radial load from 500 N to 1400 N, the amplitude "
                                  "of characteristic frequency would change rapidly … but it "
                                  "appears to be relatively gentle and slow after 1400 N\" "
                                  "(§6.2, Fig. 23)",
                   se.label + ", BPFO: " + KneeText(knee), KneeVerdict(knee)});
    } else {
      v.push_back({"rapid rise 500–1400 N, gentle after (Figs 23, 26)",
                   "the load range does not straddle 1400 N", "not checked"});
    }
  }
  if (def.friction && have_friction) {
    const double h1_lo = effect[0].min_db, h1_hi = effect[0].max_db;
    const std::string sign = h1_lo > 0   ? "higher at every condition"
                             : h1_hi < 0 ? "lower at every condition"
                                         : "higher at some conditions, lower at others";
    v.push_back({"\"the vibration amplitude of the fault characteristic frequency … under the "
                 "friction force is intuitively slightly higher than that under the "
                 "frictionless force\" (§6.4, Fig. 25; conclusion 3)",
                 "BPFO with μ = " + StudyNum(o.friction_coefficient) + " is " + sign + ": " +
                     StudyFixed(h1_lo, 4) + " to " + StudyFixed(h1_hi, 4) + " dB",
                 h1_lo > 0   ? (h1_hi < kVisibleDb ? "direction reproduced; the size is far "
                                                     "below anything visible on a plot"
                                                   : "reproduced")
                 : h1_hi < 0 ? "contradicted (friction lowers it)"
                             : "not reproduced (no consistent sign)"});
    double max_abs = 0;
    std::string per;
    for (int k = 0; k < H; ++k) {
      max_abs = std::max({max_abs, std::fabs(effect[k].min_db), std::fabs(effect[k].max_db)});
      per += (per.empty() ? "" : ", ") + HarmonicName(k) + " " + StudyFixed(effect[k].min_db, 3) +
             " to " + StudyFixed(effect[k].max_db, 3) + " dB";
    }
    v.push_back({"\"the amplitude of vibration response would significantly increase. The "
                 "amplitudes of the second and third frequencies are also basically "
                 "strengthened\"; friction \"is an important factor affecting the amplitude\" "
                 "(§6.3–6.4, Fig. 24 vs Fig. 22)",
                 per + " (\"significant\" taken as ≥ " + StudyNum(kVisibleDb) +
                     " dB); the tangential force μQ is horizontal at the defect, the sensor "
                     "vertical: it only tilts the load zone by ≈ μ",
                 max_abs >= kVisibleDb ? "reproduced" : "contradicted (a negligible effect)"});
    if (!speed_axis) {
      // Does the friction curve pull away beyond 3000 N?
      const Series* fric = nullptr;
      for (const Series& t : g.series) {
        if (t.mu > 0 && fric == nullptr) fric = &t;
      }
      const Series* none = fric != nullptr ? Frictionless(g, *fric) : nullptr;
      if (fric != nullptr && none != nullptr && g.axis.back() > kHeavyLoadN + 1e-9 &&
          Covers(g.axis, kHeavyLoadN)) {
        const std::vector<double>& d = effect[0].h1_db;
        const double at_heavy = Interpolate(g.axis, d, kHeavyLoadN);
        const double at_top = d.back();
        const std::vector<double> af = Amplitudes(g, *fric, 0), an = Amplitudes(g, *none, 0);
        const double slope_f = (af.back() - Interpolate(g.axis, af, kHeavyLoadN)) /
                               (g.axis.back() - kHeavyLoadN);
        const double slope_n = (an.back() - Interpolate(g.axis, an, kHeavyLoadN)) /
                               (g.axis.back() - kHeavyLoadN);
        v.push_back({"\"the amplitude of the fault characteristic frequency at this speed under "
                     "friction force would increase more quickly than that under no friction "
                     "when the radial force is beyond 3000 N\" (§6.4, Fig. 26)",
                     "BPFO slope " + StudyNum(kHeavyLoadN) + "–" + StudyNum(g.axis.back()) +
                         " N: with friction " + StudyNum(slope_f * 1000, 4) +
                         " (m/s²)/kN, without " + StudyNum(slope_n * 1000, 4) +
                         " (m/s²)/kN; the gap goes from " + StudyFixed(at_heavy, 4) + " dB to " +
                         StudyFixed(at_top, 4) + " dB",
                     at_top - at_heavy >= kVisibleDb ? "reproduced"
                     : slope_f > slope_n ? "direction only; the divergence is negligible"
                                         : "contradicted"});
      } else {
        v.push_back({"friction's curve rises faster beyond 3000 N (Fig. 26)",
                     "the load range does not extend beyond 3000 N", "not checked"});
      }
    }
  }
  s << "## Paper claims\n\n| paper says | the model gives | verdict |\n|---|---|---|\n";
  for (const Verdict& x : v) s << "| " << x.claim << " | " << x.ours << " | **" << x.verdict << "** |\n";
  s << "\n## Files\n\n";
  for (const std::string& f : files) s << "* `" << f << "`\n";
  s << "\n";
  if (!o.regenerate.empty()) s << "Regenerate: `" << o.regenerate << "`. ";
  s << "The CSV columns are described in studies/vibration_studies.h.\n";
  return s.str();
}

bool Fail(StudyFailure kind, const std::string& message, StudyFailure* failure,
          std::string* error) {
  if (failure != nullptr) *failure = kind;
  if (error != nullptr) *error = message;
  return false;
}

}  // namespace

std::vector<std::string> VibrationStudyNames() {
  std::vector<std::string> names;
  for (const StudyDefinition& d : Studies()) names.push_back(d.name);
  return names;
}

bool IsVibrationStudy(const std::string& name) { return FindStudy(name) != nullptr; }

std::string DefaultVibrationStudyConfig() {
  return (std::filesystem::path(DefaultConfigDir()) / "runs" / "cwru_198_outer_014.yaml").string();
}

bool VibrationStudyOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(friction_coefficient > 0.0 && friction_coefficient <= 0.5)) {
    m << "friction_coefficient must lie in (0, 0.5] (got " << friction_coefficient
      << "); it is μ of the \"with friction\" runs, default " << kDefaultStudyFrictionCoefficient
      << " (docs/model.md §5: 0.001-0.05)";
  } else if (!(duration_s > 0.0 && duration_s <= 60.0)) {
    m << "duration_s must lie in (0, 60] s (got " << duration_s
      << "); 1-2 s resolves the harmonics (0.5-1 Hz)";
  } else if (harmonics < 1 || harmonics > 10) {
    m << "harmonics must lie in [1, 10] (got " << harmonics << "; the paper shows 3)";
  } else if (!(slip_tolerance > 0.0 && slip_tolerance <= 0.1)) {
    m << "slip_tolerance must lie in (0, 0.1] (got " << slip_tolerance << "; default 0.01)";
  } else if (!finite(band_lo_hz) || !finite(band_hi_hz) || band_lo_hz < 0 || band_hi_hz < 0 ||
             ((band_lo_hz > 0 || band_hi_hz > 0) && !(band_lo_hz < band_hi_hz))) {
    m << "band: give both band_lo_hz < band_hi_hz (got " << band_lo_hz << " to " << band_hi_hz
      << " Hz), or neither for the rig's resonator band";
  } else if (threads < 0 || threads > 64) {
    m << "threads must lie in [0, 64] (got " << threads << "; 0 uses every core)";
  } else {
    for (double v : speeds_rpm) {
      if (!(v > 0.0 && v <= 20000.0)) {
        m << "speeds_rpm: " << v << " rpm is outside (0, 20000]";
        break;
      }
    }
    for (double v : loads_n) {
      if (m.str().empty() && !(v > 0.0 && v <= 1e6)) {
        m << "loads_n: " << v << " N is outside (0, 1e6]";
        break;
      }
    }
    auto duplicates = [](std::vector<double> x) {
      std::sort(x.begin(), x.end());
      return std::adjacent_find(x.begin(), x.end()) != x.end();
    };
    if (m.str().empty() && duplicates(speeds_rpm)) m << "speeds_rpm: a speed is given twice";
    if (m.str().empty() && duplicates(loads_n)) m << "loads_n: a load is given twice";
    const size_t n = std::max<size_t>(1, speeds_rpm.size()) * std::max<size_t>(1, loads_n.size());
    if (m.str().empty() && n > kMaxConditions) {
      m << "speeds_rpm × loads_n make " << n << " conditions; at most " << kMaxConditions;
    }
    if (m.str().empty()) return true;
  }
  if (error != nullptr) *error = m.str();
  return false;
}

bool RunVibrationStudy(const std::string& name, const VibrationStudyOptions& options,
                       const std::string& out_dir, VibrationStudyResult* result,
                       std::string* error, StudyFailure* failure) {
  const auto start = std::chrono::steady_clock::now();
  if (failure != nullptr) *failure = StudyFailure::kNone;
  const StudyDefinition* def = FindStudy(name);
  if (def == nullptr) {
    return Fail(StudyFailure::kBadInput,
                "unknown study '" + name + "'; valid names: " + JoinNames(VibrationStudyNames()),
                failure, error);
  }
  std::string why;
  if (!options.IsValid(&why)) return Fail(StudyFailure::kBadInput, "study " + name + ": " + why, failure, error);
  const Grid grid_check = MakeGrid(*def, options);
  if (grid_check.axis.size() < 2) {
    return Fail(StudyFailure::kBadInput,
                "study " + name + ": give at least two " +
                    (def->axis == Axis::kSpeed ? "speeds (speeds_rpm)" : "loads (loads_n)") +
                    " for a trend",
                failure, error);
  }
  const std::string config = options.config.empty() ? DefaultVibrationStudyConfig() : options.config;
  RunConfig base;
  if (!LoadRunConfig(config, &base, &why)) {
    return Fail(StudyFailure::kBadInput, "study " + name + ": config " + config + ": " + why,
                failure, error);
  }
  if (base.setup.defect.location == DefectLocation::kNone) {
    return Fail(StudyFailure::kBadInput,
                "study " + name + ": config " + config +
                    " has no defect; the studies need an outer-race defect (e.g. "
                    "configs/runs/cwru_198_outer_014.yaml)",
                failure, error);
  }

  // The band, fixed for the study.
  Analysis a;
  a.harmonics = options.harmonics;
  a.slip_tolerance = options.slip_tolerance;
  const double fs = base.simulation.output_fs_hz;
  double max_bpfo = 0;
  for (const VibrationCondition& c : grid_check.conditions) {
    max_bpfo = std::max(max_bpfo, ComputeFaultFrequencies(base.setup.geometry, c.rpm).bpfo_hz);
  }
  const double floor_hz = (a.harmonics + 1) * max_bpfo * (1.0 + a.slip_tolerance);
  const double ceiling_hz = kAntiAliasPassband * 0.5 * fs;
  if (options.band_lo_hz > 0 || options.band_hi_hz > 0) {
    a.band_lo_hz = options.band_lo_hz;
    a.band_hi_hz = options.band_hi_hz;
    if (a.band_hi_hz > 0.5 * fs) {
      return Fail(StudyFailure::kBadInput,
                  "study " + name + ": band " + StudyNum(a.band_lo_hz) + "–" +
                      StudyNum(a.band_hi_hz) + " Hz reaches beyond the Nyquist frequency " +
                      StudyNum(0.5 * fs) + " Hz of the config's output rate; lower band_hi_hz",
                  failure, error);
    }
  } else {
    const double f_r = std::sqrt(base.params.resonator_stiffness_n_per_m /
                                 base.params.resonator_mass_kg) /
                       (2 * kPi);
    a.band_lo_hz = std::max(floor_hz, f_r * (1 - kBandHalfWidthRel));
    a.band_hi_hz = std::min(ceiling_hz, f_r * (1 + kBandHalfWidthRel));
    if (!(a.band_hi_hz > a.band_lo_hz + 2 * max_bpfo)) {
      return Fail(StudyFailure::kBadInput,
                  "study " + name + ": the resonator band " + StudyNum(f_r) +
                      " Hz ±30 % does not fit between the fault harmonics (" + StudyNum(floor_hz) +
                      " Hz) and the anti-alias passband edge (" + StudyNum(ceiling_hz) +
                      " Hz) of the config; give option band_lo_hz and option band_hi_hz",
                  failure, error);
    }
  }
  if (!PrepareStudyOutput(name, out_dir, options.plot, &why)) {
    return Fail(StudyFailure::kWriteFailure, why, failure, error);
  }

  // Simulate every condition, in parallel.
  Grid grid = grid_check;
  const size_t n = grid.conditions.size();
  std::vector<std::string> errors(n);
  std::vector<double> resolution(n, 0.0);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int workers = options.threads > 0 ? options.threads : static_cast<int>(cores);
  ParallelFor(n, workers, [&](size_t i) {
    // An exception becomes this condition's error (the study reports which condition failed).
    try {
      if (!RunCondition(base, options, a, &grid.conditions[i], &resolution[i], &errors[i]) &&
          errors[i].empty()) {
        errors[i] = "failed";
      }
    } catch (const std::exception& e) {
      errors[i] = std::string("internal error: ") + e.what();
    } catch (...) {
      errors[i] = "internal error: an exception of unknown type";
    }
  });
  for (size_t i = 0; i < n; ++i) {
    if (!errors[i].empty()) {
      return Fail(StudyFailure::kModelFailure,
                  "study " + name + ": condition " + ConditionName(grid.conditions[i]) + " (" +
                      config + "): " + errors[i],
                  failure, error);
    }
  }

  VibrationStudyResult local;
  VibrationStudyResult& r = result != nullptr ? *result : local;
  r = VibrationStudyResult();
  r.conditions = grid.conditions;
  r.band_lo_hz = a.band_lo_hz;
  r.band_hi_hz = a.band_hi_hz;
  r.resolution_hz = *std::max_element(resolution.begin(), resolution.end());
  r.config = config;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::string base_path = (std::filesystem::path(out_dir) / name).string();
  std::vector<std::string> finals = {base_path + ".csv"};
  if (options.plot) finals.push_back(base_path + ".svg");
  finals.push_back(base_path + ".md");
  const std::string summary = Summary(*def, options, grid, r, base, finals);
  StagedStudyFiles staged;
  if (!staged.Add(base_path + ".csv", Csv(name, r, options.harmonics, options.duration_s), &why) ||
      (options.plot &&
       !staged.AddPlot(base_path + ".svg", PlotScript(*def, grid, r, options.harmonics), &why)) ||
      !staged.Add(base_path + ".md", summary, &why) || !staged.Commit(&why)) {
    r = VibrationStudyResult();
    return Fail(StudyFailure::kWriteFailure, "study " + name + ": " + why, failure, error);
  }
  r.output.files_written = finals;
  r.output.summary_markdown = summary;
  return true;
}

}  // namespace bearingcal
