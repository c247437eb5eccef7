#include "app/commands.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <vector>

#include "workflows/run_config.h"
#include "reports/diagnosis_report.h"
#include "workflows/diagnosis.h"
#include "data/recording.h"
#include "reports/gnuplot.h"
#include "signal/band_selection.h"
#include "signal/spectrum.h"
#include "studies/studies.h"
#include "studies/vibration_studies.h"
#include "data/csv_io.h"
#include "data/file_util.h"
#include "data/mat_io.h"
#include "model/bearing.h"
#include "model/simulator.h"
#include "nlohmann/json.hpp"

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {
namespace {

using nlohmann::json;

bool ParentWritable(const std::string& path, std::string* error) {
  namespace fs = std::filesystem;
  // Never a directory, FIFO or device at the output path, nor a name that cannot be.
  if (const std::string problem = OutputFileProblem(path); !problem.empty()) {
    *error = "cannot write " + QuotePath(path) + ": " + problem;
    return false;
  }
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    *error = "cannot write '" + path + "': " +
             (fs::exists(parent, ec) ? "'" + parent.string() + "' is a file, not a directory"
                                     : "directory '" + parent.string() +
                                           "' does not exist (create it first)");
    return false;
  }
  if (access(parent.c_str(), W_OK | X_OK) != 0) {  // found now, not after minutes of work
    *error = "cannot write '" + path + "': directory '" + parent.string() +
             "' cannot be written into: " + std::strerror(errno);
    return false;
  }
  return true;
}

json FrequenciesJson(const FaultFrequencies& f) {
  return json{
      {"bpfo_hz", f.bpfo_hz}, {"bpfi_hz", f.bpfi_hz}, {"bsf_hz", f.bsf_hz}, {"ftf_hz", f.ftf_hz}};
}

}  // namespace

int RunFrequencies(const FrequenciesArgs& args, std::ostream& out, std::ostream& err) {
  if (args.bearing.empty()) {
    return Fail(err, kExitBadInput,
                "frequencies: --bearing=FILE is required (e.g. "
                "--bearing=configs/bearings/skf6205.yaml)");
  }
  if (!(args.rpm > 0.0) || !std::isfinite(args.rpm) || args.rpm > 1e5) {
    std::ostringstream m;
    m << "frequencies: --rpm must be a positive shaft speed below 100000 rpm (got " << args.rpm
      << ")";
    return Fail(err, kExitBadInput, m.str());
  }
  BearingGeometry g;
  std::string error;
  if (!LoadBearingFile(args.bearing, &g, &error)) return Fail(err, kExitBadInput, error);
  if (!args.json.empty() && !ParentWritable(args.json, &error)) {
    return Fail(err, kExitWriteFailure, error);
  }
  const FaultFrequencies f = ComputeFaultFrequencies(g, args.rpm);
  const double fr = args.rpm / 60.0;
  out << g.name << " at " << args.rpm << " rpm (shaft " << std::fixed << std::setprecision(3) << fr
      << " Hz)\n";
  out << "  frequency       Hz   x shaft\n";
  auto row = [&](const char* name, double hz) {
    out << "  " << std::left << std::setw(6) << name << std::right << std::setw(14)
        << std::setprecision(3) << hz << std::setw(10) << std::setprecision(5) << hz / fr << "\n";
  };
  row("BPFO", f.bpfo_hz);
  row("BPFI", f.bpfi_hz);
  row("BSF", f.bsf_hz);
  row("2xBSF", 2.0 * f.bsf_hz);
  row("FTF", f.ftf_hz);
  if (!args.json.empty()) {
    json j = FrequenciesJson(f);
    j["bearing"] = g.name;
    j["rpm"] = args.rpm;
    j["shaft_hz"] = fr;
    j["tool_version"] = BEARINGCAL_VERSION;
    if (!WriteFileAtomic(args.json, j.dump(2) + "\n", &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
  }
  return kExitOk;
}

int RunSimulate(const SimulateArgs& args, std::ostream& out, std::ostream& err) {
  if (args.config.empty()) {
    return Fail(err, kExitBadInput,
                "simulate: --config=FILE is required (e.g. "
                "--config=configs/runs/cwru_131_outer_007.yaml)");
  }
  if (args.out.empty()) {
    return Fail(err, kExitBadInput, "simulate: --out=FILE.csv or --out=FILE.mat is required");
  }
  std::string error;
  // The outputs first: a hostile --out (a FIFO, /dev/zero, an over-long name) is refused as an
  // output (exit 4) whatever its extension.
  for (const std::string* path : {&args.out, &args.json}) {
    if (!path->empty() && !OutputFileProblem(*path).empty() && !ParentWritable(*path, &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
  }
  const std::string ext = FileExtension(args.out);
  if (ext != "csv" && ext != "mat") {
    return Fail(err, kExitBadInput,
                "simulate: --out must end in .csv or .mat (got '" + args.out + "')");
  }
  if (ext == "mat" && !IsValidMatlabName(CwruVariablePrefix(args.mat_name) + "_DE_time")) {
    return Fail(
        err, kExitBadInput,
        "simulate: --mat_name='" + args.mat_name + "' does not make a MATLAB variable name");
  }
  if (!ParentWritable(args.out, &error) ||
      (!args.json.empty() && !ParentWritable(args.json, &error))) {
    return Fail(err, kExitWriteFailure, error);
  }
  RunConfig run;
  if (!LoadRunConfig(args.config, &run, &error)) return Fail(err, kExitBadInput, error);
  if (args.duration_s != 0.0) {
    if (!(args.duration_s > 0.0 && args.duration_s <= 3600.0)) {
      return Fail(err, kExitBadInput, "simulate: --duration_s must lie in (0, 3600] s");
    }
    run.simulation.duration_s = args.duration_s;
  }
  const auto start = std::chrono::steady_clock::now();
  SimulationResult<double> result;
  if (!Simulate(run.setup, run.params, run.simulation, &result, &error)) {
    return Fail(err, kExitModelFailure, args.config + ": " + error);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result.step.warning.empty()) err << "bearingcal: warning: " << result.step.warning << "\n";

  const size_t n = result.acceleration.size();
  const double scale = run.output_in_g ? 1.0 / kStandardGravity : 1.0;
  std::vector<double> signal(n), time(n);
  double sum_sq = 0.0, peak = 0.0;
  for (size_t i = 0; i < n; ++i) {
    signal[i] = result.acceleration[i] * scale;
    time[i] = static_cast<double>(i) / result.output_fs_hz;
    sum_sq += signal[i] * signal[i];
    peak = std::max(peak, std::fabs(signal[i]));
  }
  const double rms = std::sqrt(sum_sq / n);
  if (ext == "csv") {
    CsvTable table;
    table.header = {"time_s", run.output_in_g ? "accel_g" : "accel_m_s2"};
    table.columns = {time, signal};
    if (!WriteCsv(args.out, table, &error)) return Fail(err, kExitWriteFailure, error);
  } else {
    // The CWRU layout stores g.
    std::vector<double> in_g(n);
    for (size_t i = 0; i < n; ++i) in_g[i] = result.acceleration[i] / kStandardGravity;
    if (!WriteCwruStyleMat(args.out, args.mat_name, in_g, {}, run.setup.shaft_rpm,
                           result.output_fs_hz, &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
  }
  const FaultFrequencies f = ComputeFaultFrequencies(run.setup.geometry, run.setup.shaft_rpm);
  const PreparedModel<double>& pm = result.prepared;
  if (!args.json.empty()) {
    json j = FrequenciesJson(f);
    j["tool_version"] = BEARINGCAL_VERSION;
    j["config"] = args.config;
    j["bearing"] = run.setup.geometry.name;
    j["rig"] = run.rig_name;
    j["rpm"] = run.setup.shaft_rpm;
    j["output"] = args.out;
    j["output_unit"] = ext == "mat" ? "g" : (run.output_in_g ? "g" : "m/s^2");
    j["sensor"] =
        run.setup.sensor == SensorOutput::kResonatorAcceleration ? "resonator" : "pedestal";
    j["bearing_load_n"] = pm.bearing_load_n;
    j["shaft_force_n"] = pm.shaft_force_n;
    j["load_mode"] = run.setup.load_mode == LoadMode::kBearingLoad ? "bearing_load" : "shaft_force";
    j["max_ball_load_n"] = pm.max_ball_load_n;
    j["loaded_balls_static"] = pm.loaded_balls;
    j["contact_stiffness_n_per_m1_5"] = run.params.contact_stiffness_n_per_m1_5;
    j["effective_contact_constant_n_per_m1_5"] = pm.derived.contact_constant;
    j["film_thickness_m"] = pm.derived.film_thickness_m;
    j["contact_damping_n_s_per_m"] = pm.derived.contact_damping_n_s_per_m;
    j["defect_depth_m"] = run.params.defect_depth_m;
    j["step_s"] = result.step.step_s;
    j["coarse_step_s"] = result.step.coarse_step_s;
    j["fine_period_fraction"] = result.step.fine_period_fraction;
    j["step_limited_by"] = result.step.limited_by;
    j["fastest_mode_hz"] = result.step.fastest_mode_hz;
    j["max_stable_step_s"] = result.step.max_stable_step_s;
    j["defect_transit_s"] = result.step.transit_s;
    j["output_fs_hz"] = result.output_fs_hz;
    j["samples"] = n;
    j["duration_s"] = static_cast<double>(n) / result.output_fs_hz;
    j["rms"] = rms;
    j["peak"] = peak;
    j["integration_steps"] = result.integration_steps;
    j["wall_s"] = wall_s;
    if (!result.step.warning.empty()) j["warning"] = result.step.warning;
    if (!WriteFileAtomic(args.json, j.dump(2) + "\n", &error)) {
      std::remove(args.out.c_str());  // nothing half-done: the signal goes too
      return Fail(err, kExitWriteFailure, error);
    }
  }
  out << "simulated " << std::fixed << std::setprecision(3)
      << static_cast<double>(n) / result.output_fs_hz << " s of " << run.setup.geometry.name
      << " at " << std::setprecision(0) << run.setup.shaft_rpm << " rpm in " << std::setprecision(3)
      << wall_s << " s\n"
      << "  bearing load " << std::setprecision(1) << pm.bearing_load_n << " N (shaft force "
      << pm.shaft_force_n << " N), BPFO " << std::setprecision(2) << f.bpfo_hz << " Hz\n"
      << "  step " << std::scientific << std::setprecision(3) << result.step.step_s << " s (coarse "
      << result.step.coarse_step_s << " s), output " << std::fixed << std::setprecision(0)
      << result.output_fs_hz << " Hz, " << n << " samples, RMS " << std::setprecision(4) << rms
      << (run.output_in_g ? " g" : " m/s^2") << "\n"
      << "  wrote " << args.out << (args.json.empty() ? "" : " and " + args.json) << "\n";
  return kExitOk;
}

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
  ro.max_samples = options.block_samples;
  Recording rec;
  if (!ReadRecording(args.record, ro, &rec, &error)) return Fail(err, kExitBadInput, error);
  const int blocks = rec.total_samples > rec.samples.size()
                         ? static_cast<int>(rec.total_samples / rec.samples.size())
                         : 1;
  const BlockReader next = [&](int k, std::vector<double>* samples, std::string* why) {
    ReadOptions part = ro;
    part.first_sample = static_cast<size_t>(k) * options.block_samples;
    part.hash = false;  // block 0 has it
    Recording block;
    if (!ReadRecording(args.record, part, &block, why)) return false;
    *samples = std::move(block.samples);
    return true;
  };
  if (!DiagnoseRecordingInBlocks(rec, blocks, next, bearing, options, result, &error)) {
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

int RunStudy(const StudyArgs& args, std::ostream& out, std::ostream& err) {
  // "1800,2000, 2200" → {1800, 2000, 2200}. False with a message naming the flag.
  auto parse_list = [](const std::string& text, const std::string& flag, std::vector<double>* out,
                       std::string* error) {
    out->clear();
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
      const size_t a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
      const std::string trimmed = a == std::string::npos ? "" : item.substr(a, b - a + 1);
      char* end = nullptr;
      const double v = std::strtod(trimmed.c_str(), &end);
      if (trimmed.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
        *error = "study: --" + flag + "='" + text + "': '" + trimmed +
                 "' is not a number; give a comma-separated list, e.g. --" + flag +
                 (flag == "rpms" ? "=1800,2000,2200,2400" : "=500,1000,1500");
        return false;
      }
      out->push_back(v);
    }
    if (out->empty()) {
      *error = "study: --" + flag + " is empty; give a comma-separated list or leave it out";
      return false;
    }
    return true;
  };
  std::string names;
  for (const auto& s : ModelStudyNames()) names += (names.empty() ? "" : ", ") + s;
  for (const auto& s : VibrationStudyNames()) names += ", " + s;
  if (args.name.empty()) {
    return Fail(err, kExitBadInput, "study: --name is required, one of: " + names);
  }
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "study: --out_dir=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "study: cannot write to --out_dir=" + QuotePath(args.out_dir) + ": " + problem);
  }
  const std::vector<std::string> model_names = ModelStudyNames();
  if (!IsVibrationStudy(args.name) &&
      std::find(model_names.begin(), model_names.end(), args.name) == model_names.end()) {
    return Fail(err, kExitBadInput, "unknown study '" + args.name + "'; valid names: " + names);
  }
  std::string error;
  if (IsVibrationStudy(args.name)) {
    if (!args.bearing.empty()) {
      return Fail(err, kExitBadInput,
                  "study " + args.name +
                      ": --bearing applies to the model studies; the vibration studies take the "
                      "bearing from the run config (--config=FILE)");
    }
    VibrationStudyOptions options;
    options.config = args.config;
    options.plot = args.plot;
    options.friction_coefficient = args.friction;
    if (args.duration_s != 0.0) options.duration_s = args.duration_s;
    if (args.harmonics != 0) options.harmonics = args.harmonics;
    if (!args.rpms.empty() && !parse_list(args.rpms, "rpms", &options.speeds_rpm, &error)) {
      return Fail(err, kExitBadInput, error);
    }
    if (!args.loads_n.empty() &&
        !parse_list(args.loads_n, "loads_n", &options.loads_n, &error)) {
      return Fail(err, kExitBadInput, error);
    }
    if (!args.band.empty()) {
      std::string method, why;
      double lo = 0, hi = 0;
      if (!ParseBandSpec(args.band, &method, &lo, &hi, &why) || method != "fixed") {
        return Fail(err, kExitBadInput,
                    "study " + args.name + ": --band='" + args.band +
                        "': the studies demodulate every condition in one fixed band; give "
                        "--band=LO:HI in Hz, or leave it out for the rig's resonator band" +
                        (why.empty() ? "" : " (" + why + ")"));
      }
      options.band_lo_hz = lo;
      options.band_hi_hz = hi;
    }
    VibrationStudyResult result;
    StudyFailure failure = StudyFailure::kNone;
    if (!RunVibrationStudy(args.name, options, args.out_dir, &result, &error, &failure)) {
      const int code = failure == StudyFailure::kBadInput       ? kExitBadInput
                       : failure == StudyFailure::kModelFailure ? kExitModelFailure
                                                                : kExitWriteFailure;
      return Fail(err, code, error);
    }
    out << result.output.summary_markdown;
    for (const auto& f : result.output.files_written) out << "wrote " << f << "\n";
    return kExitOk;
  }
  if (!args.config.empty() || args.duration_s != 0.0 || !args.rpms.empty() ||
      !args.loads_n.empty() || args.friction != kDefaultStudyFrictionCoefficient ||
      args.harmonics != 0 || !args.band.empty()) {
    return Fail(err, kExitBadInput,
                "study " + args.name +
                    ": --config, --duration_s, --rpms, --loads_n, --friction, --harmonics and "
                    "--band apply to the vibration studies (" +
                    names.substr(names.find(VibrationStudyNames().front())) + ")");
  }
  ModelStudyOptions options;
  if (!args.bearing.empty() && !LoadBearingFile(args.bearing, &options.bearing, &error)) {
    return Fail(err, kExitBadInput, error);
  }
  options.plot = args.plot;
  StudyOutput output;
  if (!RunModelStudy(args.name, options, args.out_dir, &output, &error)) {
    const bool bad_name = error.find("unknown study") != std::string::npos ||
                          error.find("valid") != std::string::npos;
    return Fail(err, bad_name ? kExitBadInput : kExitWriteFailure, error);
  }
  out << output.summary_markdown;
  for (const auto& f : output.files_written) out << "wrote " << f << "\n";
  return kExitOk;
}

int Fail(std::ostream& err, int code, const std::string& message) {
  // The last line of defence against a hostile name in a message: control characters other
  // than line breaks and tabs (ESC above all) are escaped, so that no message drives the
  // terminal. Paths are escaped where they enter (QuotePath), line breaks included.
  std::string shown;
  shown.reserve(message.size());
  for (const char ch : message) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      shown += buf;
    } else {
      shown += ch;
    }
  }
  err << "bearingcal: " << shown << "\n";
  return code;
}

}  // namespace bearingcal
