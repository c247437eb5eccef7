#include "reports/batch_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "base/strings.h"
#include "data/file_util.h"
#include "data/json_file.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Num(const json& v) {
  if (!v.is_number()) return "";
  const double d = v.get<double>();
  if (!std::isfinite(d)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", d);
  return buf;
}

std::string Basename(const std::string& path) { return fs::path(path).filename().string(); }

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string MdCell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c == '\n' ? ' ' : c);
  return out;
}

// summary.csv and summary.md (with `stem`) for `rows`, written atomically.
}  // namespace




SummaryRow ReadRow(const BatchItem& item, const std::string& out_dir) {
  SummaryRow row;
  row.item = item.name;
  row.kind = item.kind;
  row.record = item.record.empty() ? "" : Basename(item.record);
  const std::string dir = out_dir + "/" + item.name;
  json status;
  if (!ReadJsonFile(dir + "/item.json", &status) || !status.is_object()) return row;
  row.status = status.value("status", "unknown");
  row.exit_code = std::to_string(status.value("exit_code", -1));
  row.wall_s = Fixed(status.value("wall_s", 0.0), 1);
  row.error = status.value("error", "");
  if (item.kind == "calibrate" || item.kind == "twin") {
    json report;
    if (!ReadJsonFile(dir + "/report.json", &report) || !report.is_object()) return row;
    if (report.contains("records") && report["records"].is_array()) {
      std::vector<std::string> names;
      for (const json& r : report["records"]) {
        names.push_back(r.contains("source") && r["source"].is_string()
                            ? Basename(r["source"].get<std::string>())
                            : (item.kind == "twin" ? "twin" : r.value("name", "")));
      }
      row.record = Join(names, "+");
    }
    if (report.contains("gap_rms_db") && report["gap_rms_db"].is_object()) {
      row.gap_before = Num(report["gap_rms_db"].value("nominal", json()));
      row.gap_after = Num(report["gap_rms_db"].value("calibrated", json()));
    }
    if (report.contains("fit") && report["fit"].is_object()) {
      row.result = report["fit"].value("termination", "");
    }
    if (report.value("status", "") == "inadequate") row.result = "inadequate";
    if (report.contains("parameters") && report["parameters"].is_array()) {
      for (const json& p : report["parameters"]) {
        if (!p.is_object() || !p.value("free", false)) continue;
        row.parameters.push_back({p.value("name", "?"),
                                  {Num(p.value("value", json())), Num(p.value("ci95_low", json())),
                                   Num(p.value("ci95_high", json()))}});
      }
    }
  } else if (item.kind == "diagnose") {
    json d;
    if (ReadJsonFile(dir + "/diagnosis.json", &d) && d.is_object()) {
      row.result = d.value("fault", "") + " " + Num(d.value("confidence", json()));
    }
  } else if (item.kind == "simulate") {
    json s;
    if (ReadJsonFile(dir + "/simulation.json", &s) && s.is_object()) {
      row.record = "signal.mat";
      row.result = "rms " + Num(s.value("rms", json())) + " m/s^2, " +
                   Num(s.value("duration_s", json())) + " s";
    }
  }
  return row;
}

bool WriteSummary(const std::vector<SummaryRow>& rows, const std::string& manifest,
                  const std::string& out_dir, const std::string& stem, std::string* error) {
  std::vector<std::string> names;  // parameters, in order of first appearance
  for (const SummaryRow& r : rows) {
    for (const auto& [name, values] : r.parameters) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  std::ostringstream csv;
  csv << "item,kind,status,exit_code,record,result,gap_before_db,gap_after_db";
  for (const std::string& n : names) csv << "," << n << "," << n << "_ci95_low," << n << "_ci95_high";
  csv << ",wall_s,error\n";
  std::map<std::string, int> counts;
  for (const SummaryRow& r : rows) {
    ++counts[r.status];
    csv << CsvField(r.item) << "," << r.kind << "," << r.status << "," << r.exit_code << ","
        << CsvField(r.record) << "," << CsvField(r.result) << "," << r.gap_before << ","
        << r.gap_after;
    for (const std::string& n : names) {
      const auto it = std::find_if(r.parameters.begin(), r.parameters.end(),
                                   [&](const auto& p) { return p.first == n; });
      if (it == r.parameters.end()) {
        csv << ",,,";
      } else {
        csv << "," << it->second[0] << "," << it->second[1] << "," << it->second[2];
      }
    }
    csv << "," << r.wall_s << "," << CsvField(r.error) << "\n";
  }
  std::ostringstream md;
  md << "# Batch summary\n\nManifest: `" << manifest << "`. " << rows.size() << " items:";
  bool first = true;
  for (const char* s : {"ok", "not_converged", "failed", "pending"}) {
    if (counts[s] == 0) continue;
    md << (first ? " " : ", ") << counts[s] << " " << s;
    first = false;
  }
  md << ".\n\nGap: RMS over the harmonics of the measured minus the simulated line level, dB, "
        "with the nominal (before) and the calibrated (after) parameters. Parameters: value "
        "[95 % interval].\n\n";
  md << "| item | kind | status | record | result | gap before → after (dB) | parameters | wall (s) |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const SummaryRow& r : rows) {
    std::vector<std::string> params;
    for (const auto& [name, v] : r.parameters) {
      params.push_back(name + " = " + v[0] + (v[1].empty() ? "" : " [" + v[1] + ", " + v[2] + "]"));
    }
    const std::string gap = r.gap_before.empty() ? "" : r.gap_before + " → " + r.gap_after;
    md << "| " << MdCell(r.item) << " | " << r.kind << " | " << r.status << " | "
       << MdCell(r.record) << " | " << MdCell(r.result) << " | " << gap << " | "
       << MdCell(Join(params, "; ")) << " | " << r.wall_s << " |\n";
  }
  bool any_failed = false;
  for (const SummaryRow& r : rows) {
    if (r.status != "failed" && r.status != "not_converged") continue;
    if (!any_failed) md << "\n## Items that failed or did not converge\n\n";
    any_failed = true;
    md << "- **" << r.item << "** (" << r.status << ", exit " << r.exit_code << "): "
       << (r.error.empty() ? "see its stderr.txt" : r.error) << "\n";
  }
  return WriteFileAtomic(out_dir + "/" + stem + ".csv", csv.str(), error) &&
         WriteFileAtomic(out_dir + "/" + stem + ".md", md.str(), error);
}

}  // namespace bearingcal
