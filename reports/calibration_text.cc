#include "reports/calibration_text.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

namespace bearingcal {
namespace {

std::string Fmt(double v, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

}  // namespace

std::string CalibrationResultText(const CalibrationResult& r) {
  std::ostringstream out;
  out << "fit: " << r.termination << " after " << r.iterations << " iterations ("
      << r.residual_evaluations << " residual, " << r.jacobian_evaluations
      << " Jacobian evaluations; " << r.model_jacobians << " model Jacobians in all), cost " << Fmt(r.cost_initial) << " -> " << Fmt(r.cost_final)
      << ", " << Fmt(r.wall_s, 3) << " s\n";
  if (!r.stage_wall_s.empty()) {
    out << "  time by stage:";
    for (size_t k = 0; k < r.stage_wall_s.size(); ++k) {
      out << (k ? ", " : " ") << r.stage_wall_s[k].first << " " << Fmt(r.stage_wall_s[k].second, 2)
          << " s";
    }
    out << "\n";
  }
  out << "\n";
  out << "  parameter                      value        std error    95 % interval\n";
  for (const ParameterEstimate& e : r.parameters) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-28s %12.5g %12.4g   [%.5g, %.5g] %s%s\n",
                  e.spec.name.c_str(), e.value, e.std_error, e.ci95_low, e.ci95_high,
                  e.spec.unit.c_str(), e.at_bound ? "  (at a bound)" : "");
    out << line;
  }
  const UncertaintyReport& u = r.uncertainty;
  out << "\n  chi2 " << Fmt(u.chi2) << " for " << u.dof << " degrees of freedom (reduced "
      << Fmt(u.reduced_chi2, 3) << ")\n";
  for (const std::string& w : u.warnings) out << "  warning: " << w << "\n";
  for (const Direction& d : u.directions) {
    if (!d.determined) {
      out << "  not determined: " << d.combination << " (free to ±" << Fmt(d.half_width, 3)
          << " in log units at 1 sigma)\n";
    }
  }
  for (const auto& [i, j] : u.strongly_correlated) {
    out << "  strongly correlated: " << r.parameters[i].spec.name << " and "
        << r.parameters[j].spec.name << " (" << Fmt(u.correlation[i][j], 3) << ")\n";
  }
  out << "\n  record  harmonic  measured dB  nominal dB  calibrated dB\n";
  for (const RecordFit& f : r.records) {
    for (size_t k = 0; k < f.measured_db.size(); ++k) {
      char line[160];
      std::snprintf(line, sizeof line, "  %-7s %8zu %12.2f %11.2f %14.2f\n", f.name.c_str(), k + 1,
                    f.measured_db[k], k < f.nominal_db.size() ? f.nominal_db[k] : NAN,
                    k < f.calibrated_db.size() ? f.calibrated_db[k] : NAN);
      out << line;
    }
    out << "  " << f.name << ": gap RMS " << Fmt(f.gap_rms_nominal_db, 3) << " dB nominal, "
        << Fmt(f.gap_rms_calibrated_db, 3) << " dB calibrated\n";
    if (!f.attribution_db.empty()) {
      out << "  change of harmonic 1 from nominal, each parameter alone:";
      for (size_t j = 0; j < f.attribution_db.size() && j < r.parameters.size(); ++j) {
        out << " " << r.parameters[j].spec.name << " " << Fmt(f.attribution_db[j][0], 3) << " dB;";
      }
      out << " interaction " << Fmt(f.interaction_db[0], 3) << " dB\n";
    }
    out << GapExplainedText(f.gap_attribution);
  }
  return out.str();
}

std::string GapExplainedText(const GapAttribution& a) {
  if (a.method.empty()) return "";
  std::ostringstream out;
  out << "    gap explained: nominal " << Fmt(a.nominal_gap_db, 3) << " dB";
  for (const MechanismShare& m : a.shares) {
    out << "; " << m.mechanism << " " << Fmt(m.share_db, 3);
    if (std::isfinite(m.share_sd_db)) out << " ± " << Fmt(m.share_sd_db, 2);
  }
  out << " -> " << Fmt(a.calibrated_gap_db, 3);
  if (std::isfinite(a.calibrated_gap_sd_db)) out << " ± " << Fmt(a.calibrated_gap_sd_db, 2);
  out << " dB\n";
  return out.str();
}

std::string JitterPointText(const SlipJitterPoint& p) {
  std::ostringstream out;
  out << "slip jitter " << p.slip_jitter_rad << " rad, cage speed sd " << 100 * p.cage_speed_sd
      << " %: cost " << Fmt(p.cost_final) << ", gap RMS "
      << Fmt(p.gap_rms_calibrated_db, 3) << " dB\n";
  return out.str();
}

std::string ValidationText(const CalibrationJob& job) {
  if (job.validation_fits.empty()) return "";
  std::ostringstream out;
  out << "validation (not fitted; predicted with the fitted parameters):\n";
  for (const RecordFit& f : job.validation_fits) {
    out << "  " << f.name << ": gap RMS " << Fmt(f.gap_rms_nominal_db, 3) << " dB nominal, "
        << Fmt(f.gap_rms_calibrated_db, 3) << " dB predicted\n"
        << GapExplainedText(f.gap_attribution);
  }
  return out.str();
}

std::string JobTimingText(const JobTiming& timing) {
  if (timing.fits <= 1) return "";
  const auto list = [](const std::vector<std::pair<std::string, double>>& v) {
    std::ostringstream o;
    for (size_t k = 0; k < v.size(); ++k) {
      o << (k ? ", " : "") << v[k].first << " " << Fmt(v[k].second, 3) << " s";
    }
    return o.str();
  };
  std::ostringstream out;
  out << "job: " << timing.fits << " fits, " << timing.model_jacobians << " model Jacobians, "
      << Fmt(timing.wall_s, 4) << " s (" << list(timing.phase_wall_s) << ")\n"
      << "  stages summed over the fits: " << list(timing.stage_wall_s) << "\n";
  return out.str();
}

std::string TwinText(const TwinJob& job) {
  const CalibrationConfig& c = job.config;
  std::ostringstream out;
  out << "twin: " << c.twin.duration_s << " s at " << job.fs_hz << " Hz, noise "
      << c.twin.noise_rms_fraction << " x RMS, slip jitter " << c.twin.slip_jitter_rad
      << " rad, start " << c.twin.start_offset * 100 << " % off\n\n";
  out << "  parameter                      true        recovered    std error   error %   in 95 %\n";
  for (const TwinParameter& p : job.parameters) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-28s %12.5g %12.5g %12.4g %8.2f   %s%s\n",
                  p.name.c_str(), p.truth, p.recovered, p.std_error, 100 * p.relative_error,
                  p.truth_in_ci95 ? "yes" : "no",
                  p.identified ? "" : "  (not identified: std error > 25 %)");
    out << line;
  }
  return out.str();
}

}  // namespace bearingcal
