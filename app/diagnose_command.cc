// `bearingcal diagnose` and `bearingcal envelope`: a recording read and diagnosed (workflows/diagnosis.h), the verdict or the SES written.
#include "app/commands.h"

#include <cmath>
#include <vector>

#include "data/csv_io.h"
#include "data/file_util.h"
#include "data/recording.h"
#include "nlohmann/json.hpp"
#include "reports/diagnosis_report.h"
#include "reports/gnuplot.h"
#include "signal/band_selection.h"
#include "workflows/diagnosis.h"
#include "workflows/run_config.h"

namespace bearingcal {

using nlohmann::json;

namespace {

// Reads the recording and bearing and runs the diagnosis; returns an exit code.
int LoadAndDiagnose(const char* command, const DiagnoseArgs& args, DiagnoseResult* result,
                    std::ostream& err) {
  if (args.record.empty()) {
    return Fail(err, kExitBadInput, std::string(command) + ": --record=FILE is required");
  }
  if (args.bearing.empty()) {
    return Fail(err, kExitBadInput,
                std::string(command) +
                    ": --bearing=FILE is required (configs/bearings/skf6205.yaml for the CWRU "
                    "drive end, skf6203.yaml for the fan end)");
  }
  if (args.fs_hz < 0.0 || args.rpm < 0.0 || !std::isfinite(args.fs_hz) ||
      !std::isfinite(args.rpm)) {
    return Fail(err, kExitBadInput, std::string(command) + ": --fs_hz and --rpm must be positive");
  }
  if (args.channel != "DE" && args.channel != "FE" && args.channel != "BA" &&
      FileExtension(args.record) == "mat") {
    return Fail(err, kExitBadInput,
                std::string(command) + ": --channel must be DE, FE or BA (got '" + args.channel +
                    "')");
  }
  std::string error;
  BearingGeometry bearing;
  if (!LoadBearingFile(args.bearing, &bearing, &error)) return Fail(err, kExitBadInput, error);
  ReadOptions ro;
  ro.channel = args.channel;
  ro.fs_hz = args.fs_hz;
  ro.rpm = args.rpm;
  DiagnoseOptions options;
  options.band = args.band;
  options.prewhiten = args.prewhiten;
  // A long record is read and analysed block by block (bounded memory).
  if (!LoadAndDiagnoseRecording(args.record, ro, bearing, options, result, &error)) {
    return Fail(err, kExitBadInput, error);
  }
  return kExitOk;
}

}  // namespace

int RunDiagnose(const DiagnoseArgs& args, std::ostream& out, std::ostream& err) {
  std::string error;
  for (const std::string* path : {&args.json, &args.plot}) {
    if (!path->empty() && !ParentWritable(*path, &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
  }
  if (!args.plot.empty() && FileExtension(args.plot) != "svg") {
    return Fail(err, kExitBadInput, "diagnose: --plot must name an .svg file (got '" +
                                        args.plot + "')");
  }
  DiagnoseResult result;
  if (const int code = LoadAndDiagnose("diagnose", args, &result, err); code != kExitOk) {
    return code;
  }
  if (!args.plot.empty() && !RenderGnuplot(DiagnosisPlotScript(result), args.plot, &error)) {
    return Fail(err, kExitWriteFailure, "diagnose: plot: " + error);
  }
  if (!args.json.empty() &&
      !WriteFileAtomic(args.json, DiagnosisJson(result).dump(2) + "\n", &error)) {
    if (!args.plot.empty()) std::remove(args.plot.c_str());
    return Fail(err, kExitWriteFailure, error);
  }
  out << DiagnosisTable(result);
  return kExitOk;
}

int RunEnvelope(const DiagnoseArgs& args, std::ostream& out, std::ostream& err) {
  if (args.csv.empty()) return Fail(err, kExitBadInput, "envelope: --csv=FILE is required");
  std::string error;
  if (!ParentWritable(args.csv, &error)) return Fail(err, kExitWriteFailure, error);
  DiagnoseResult result;
  if (const int code = LoadAndDiagnose("envelope", args, &result, err); code != kExitOk) {
    return code;
  }
  CsvTable table;
  table.header = {"frequency_hz", "amplitude", "amplitude_db"};
  std::vector<double> db(result.ses.amplitude.size());
  for (size_t k = 0; k < db.size(); ++k) db[k] = ToDb(result.ses.amplitude[k]);
  table.columns = {result.ses.frequency_hz, result.ses.amplitude, db};
  if (!WriteCsv(args.csv, table, &error)) return Fail(err, kExitWriteFailure, error);
  out << "wrote the squared envelope spectrum of record " << result.record << " (band "
      << std::lround(result.band.lo_hz) << "-" << std::lround(result.band.hi_hz) << " Hz, "
      << result.band.method << ", " << result.ses.amplitude.size() << " bins of "
      << result.ses.resolution_hz << " Hz) to " << args.csv << "\n";
  return kExitOk;
}

}  // namespace bearingcal
