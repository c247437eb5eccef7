// The renderings of a diagnosis (workflows/diagnosis.h): the JSON report of `bearingcal diagnose
// --json`, the terminal table and the gnuplot script of the SES plot.
#ifndef BEARINGCAL_REPORTS_DIAGNOSIS_REPORT_H_
#define BEARINGCAL_REPORTS_DIAGNOSIS_REPORT_H_

#include <string>

#include "nlohmann/json.hpp"
#include "workflows/diagnosis.h"

namespace bearingcal {

// The JSON report: record, fs_hz, rpm, band_hz, band_method, fault, confidence,
// fault_frequencies_hz, peaks, sidebands, evidence, explanation and provenance.
nlohmann::json DiagnosisJson(const DiagnoseResult& result);
// A readable table for the terminal.
std::string DiagnosisTable(const DiagnoseResult& result);
// The SES with fault-frequency markers and harmonics, as a gnuplot script (plot commands only).
std::string DiagnosisPlotScript(const DiagnoseResult& result);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_DIAGNOSIS_REPORT_H_
