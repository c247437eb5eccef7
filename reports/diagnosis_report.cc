#include "reports/diagnosis_report.h"

#include <iomanip>
#include <sstream>

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {

nlohmann::json DiagnosisJson(const DiagnoseResult& r) {
  using nlohmann::json;
  json peaks = json::array();
  for (const PeakFinding& p : r.diagnosis.peaks) {
    peaks.push_back({{"family", p.family},
                     {"order", p.order},
                     {"expected_hz", p.expected_hz},
                     {"found_hz", p.found_hz},
                     {"amplitude", p.amplitude},
                     {"snr_db", p.snr_db},
                     {"found", p.found}});
  }
  json sidebands = json::array();
  for (const SidebandFinding& s : r.diagnosis.sidebands) {
    sidebands.push_back({{"family", s.family},
                         {"harmonic", s.harmonic},
                         {"offset", s.offset},
                         {"spacing", s.spacing},
                         {"expected_hz", s.expected_hz},
                         {"found_hz", s.found_hz},
                         {"amplitude", s.amplitude},
                         {"snr_db", s.snr_db},
                         {"found", s.found}});
  }
  json evidence = json::array();
  for (const FamilyEvidence& e : r.diagnosis.evidence) {
    evidence.push_back({{"family", e.family},
                        {"score", e.score},
                        {"harmonics_found", e.harmonics_found},
                        {"sidebands_found", e.sidebands_found},
                        {"mean_snr_db", e.mean_snr_db}});
  }
  return json{{"tool_version", BEARINGCAL_VERSION},
              {"record", r.record},
              {"source", r.source},
              {"sha256", r.sha256},
              {"channel", r.channel},
              {"fs_hz", r.fs_hz},
              {"fs_source", r.rate_source},
              {"rpm", r.rpm},
              {"rpm_source", r.rpm_source},
              {"unit", r.unit},
              {"duration_s", r.duration_s},
              {"blocks", r.blocks},
              {"analysed_s", static_cast<double>(r.analysed_samples) / r.fs_hz},
              {"band_hz", {r.band.lo_hz, r.band.hi_hz}},
              {"band_method", r.band.method},
              {"band_score", r.band.score},
              {"ses_resolution_hz", r.ses.resolution_hz},
              {"fault", r.diagnosis.fault},
              {"confidence", r.diagnosis.confidence},
              {"explanation", r.diagnosis.explanation},
              {"fault_frequencies_hz",
               {{"bpfo", r.frequencies.bpfo_hz},
                {"bpfi", r.frequencies.bpfi_hz},
                {"bsf", r.frequencies.bsf_hz},
                {"ftf", r.frequencies.ftf_hz},
                {"shaft", r.rpm / 60.0}}},
              {"peaks", peaks},
              {"sidebands", sidebands},
              {"evidence", evidence},
              {"wall_s", r.wall_s}};
}

std::string DiagnosisTable(const DiagnoseResult& r) {
  std::ostringstream os;
  os << std::fixed;
  os << "record " << r.record << " (" << r.source << "), channel " << r.channel << ", "
     << std::setprecision(0) << r.fs_hz << " Hz, " << std::setprecision(2) << r.duration_s
     << " s, " << std::setprecision(1) << r.rpm << " rpm\n";
  os << "band " << std::setprecision(0) << r.band.lo_hz << "-" << r.band.hi_hz << " Hz ("
     << r.band.method << "), SES resolution " << std::setprecision(3) << r.ses.resolution_hz
     << " Hz\n";
  if (r.blocks > 1) {
    os << "long record: the SES is the mean of " << r.blocks << " blocks of "
       << std::setprecision(1) << static_cast<double>(r.analysed_samples) / r.blocks / r.fs_hz
       << " s (" << static_cast<double>(r.analysed_samples) / r.fs_hz << " s of "
       << r.duration_s << " s), the band chosen on the first\n";
  }
  os << "fault frequencies: BPFO " << std::setprecision(2) << r.frequencies.bpfo_hz << ", BPFI "
     << r.frequencies.bpfi_hz << ", 2xBSF " << 2.0 * r.frequencies.bsf_hz << ", FTF "
     << r.frequencies.ftf_hz << ", shaft " << r.rpm / 60.0 << " Hz\n\n";
  os << "  family order  expected Hz     found Hz   amplitude   SNR dB\n";
  for (const PeakFinding& p : r.diagnosis.peaks) {
    os << "  " << std::left << std::setw(6) << p.family << std::right << std::setw(6) << p.order
       << std::setw(12) << std::setprecision(2) << p.expected_hz << std::setw(13)
       << p.found_hz << std::setw(12) << std::scientific << std::setprecision(3) << p.amplitude
       << std::fixed << std::setw(9) << std::setprecision(1) << p.snr_db
       << (p.found ? "  *" : "") << "\n";
  }
  os << "\nverdict: " << r.diagnosis.fault << " (confidence " << std::setprecision(2)
     << r.diagnosis.confidence << ")\n";
  if (!r.diagnosis.explanation.empty()) os << r.diagnosis.explanation << "\n";
  return os.str();
}

std::string DiagnosisPlotScript(const DiagnoseResult& r) {
  // As a diagnostics engineer reads an SES: the spectrum in the fault-frequency range; the
  // diagnosed family's harmonics at the positions the track found (n·f*, labelled 1×, 2×, …), its
  // found peaks marked; the other families faint at their nominal positions; shaft harmonics as
  // ticks along the bottom; for an inner-race verdict the shaft-rate sidebands found.
  std::ostringstream s;
  s.precision(10);
  const double top = r.ses.frequency_hz.empty() ? 0.0 : r.ses.frequency_hz.back();
  const std::string lead_family = r.diagnosis.fault == "outer_race"   ? "bpfo"
                                  : r.diagnosis.fault == "inner_race" ? "bpfi"
                                  : r.diagnosis.fault == "ball"       ? "bsf2"
                                                                       : "";
  s << "$ses << EOD\n";
  for (size_t k = 1; k < r.ses.amplitude.size(); ++k) {
    s << r.ses.frequency_hz[k] << " " << r.ses.amplitude[k] << "\n";
  }
  s << "EOD\n$lead << EOD\n";
  for (const PeakFinding& p : r.diagnosis.peaks) {
    if (p.found && p.family == lead_family) {
      s << p.found_hz << " " << p.amplitude << " " << p.order << "\n";
    }
  }
  s << "EOD\n$other << EOD\n";
  for (const PeakFinding& p : r.diagnosis.peaks) {
    if (p.found && p.family != lead_family) s << p.found_hz << " " << p.amplitude << "\n";
  }
  s << "EOD\n$sidebands << EOD\n";
  for (const SidebandFinding& sb : r.diagnosis.sidebands) {
    if (sb.found && sb.family == lead_family) s << sb.found_hz << " " << sb.amplitude << "\n";
  }
  s << "EOD\n";
  s << "set title \"Squared envelope spectrum, record " << r.record << " (" << r.channel << ", "
    << r.rpm << " rpm), band " << std::lround(r.band.lo_hz) << "-" << std::lround(r.band.hi_hz)
    << " Hz (" << r.band.method << ")\\nverdict: " << r.diagnosis.fault << ", confidence "
    << std::setprecision(2) << r.diagnosis.confidence << "\" noenhanced\n";
  s.precision(10);
  const std::string squared = r.unit == "g" ? "g^2" : "(" + r.unit + ")^2";
  s << "set xlabel 'Frequency [Hz]'\nset ylabel 'SES amplitude [" << squared << "]' noenhanced\n";
  s << "set xrange [0:" << top << "]\nset yrange [0:*]\nset grid ytics\n";
  s << "set key below center maxrows 3 width 2 font ',10'\n";
  struct Family {
    const char* key;
    const char* name;
    double nominal_hz;
    const char* colour;
  };
  const Family families[] = {{"bpfo", "BPFO", r.frequencies.bpfo_hz, "#d62728"},
                             {"bpfi", "BPFI", r.frequencies.bpfi_hz, "#1f77b4"},
                             {"bsf2", "2xBSF", 2.0 * r.frequencies.bsf_hz, "#2ca02c"},
                             {"ftf", "FTF", r.frequencies.ftf_hz, "#9467bd"}};
  const int orders = std::max(1, r.diagnosis.peaks.empty() ? 5 : [&] {
    int n = 0;
    for (const PeakFinding& p : r.diagnosis.peaks) n = std::max(n, p.order);
    return n;
  }());
  int object = 1;
  for (const Family& fam : families) {
    const bool lead = fam.key == lead_family;
    double f = fam.nominal_hz;
    for (const FamilyEvidence& e : r.diagnosis.evidence) {
      if (lead && e.family == fam.key && e.tracked) f = e.fundamental_hz;
    }
    for (int k = 1; k <= orders && k * f <= top; ++k) {
      s << "set arrow " << object++ << " from " << k * f << ", graph 0 to " << k * f
        << ", graph 1 nohead front dashtype " << (lead ? "2 linewidth 1.5" : "3 linewidth 0.8")
        << " linecolor rgb '" << fam.colour << "'\n";
      if (lead) {
        s << "set label " << object++ << " '" << k << "x" << fam.name << "' at " << k * f
          << ", graph 0.97 rotate by 90 right offset -0.6,0 textcolor rgb '" << fam.colour
          << "' font ',9' noenhanced\n";
      }
    }
  }
  // Shaft harmonics: short ticks along the bottom.
  for (int k = 1; k * (r.rpm / 60.0) <= top; ++k) {
    const double x = k * (r.rpm / 60.0);
    s << "set arrow " << object++ << " from " << x << ", graph 0 to " << x
      << ", graph 0.03 nohead front linewidth 1 linecolor rgb '#606060'\n";
  }
  s << "plot $ses using 1:2 with lines linewidth 1 linecolor rgb '#303030' title 'SES', \\\n";
  for (const Family& fam : families) {
    const bool lead = fam.key == lead_family;
    s << "  NaN with lines dashtype " << (lead ? 2 : 3) << " linecolor rgb '" << fam.colour
      << "' title '" << fam.name << (lead ? " harmonics (tracked)" : " (nominal)") << "', \\\n";
  }
  s << "  NaN with lines linecolor rgb '#606060' title 'shaft harmonics (ticks)', \\\n";
  s << "  $other using 1:2 with points pointtype 6 pointsize 0.6 linecolor rgb '#a0a0a0' "
       "title 'other families: lines found', \\\n";
  s << "  $sidebands using 1:2 with points pointtype 9 pointsize 0.9 linecolor rgb '#17becf' "
       "title 'shaft-rate sidebands found', \\\n";
  s << "  $lead using 1:2 with points pointtype 7 pointsize 1.0 linecolor rgb '#ff7f0e' "
       "title '" << (lead_family.empty() ? std::string("diagnosed family") : lead_family)
    << " peaks found'\n";
  return s.str();
}

}  // namespace bearingcal
