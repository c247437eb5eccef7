// `bearingcal simulate`: a run config simulated, the signal written as CSV or .mat.
#include "app/commands.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include "data/csv_io.h"
#include "data/file_util.h"
#include "data/mat_io.h"
#include "data/recording.h"
#include "model/bearing.h"
#include "model/simulator.h"
#include "nlohmann/json.hpp"
#include "reports/run_json.h"
#include "workflows/run_config.h"
#include "workflows/simulation_output.h"

namespace bearingcal {

using nlohmann::json;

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
  // The signal is streamed to its file as it is made (workflows/simulation_output.h).
  SimulationOutputOptions output;
  output.path = args.out;
  output.mat_name = args.mat_name;
  SimulationOutput written;
  SimulationOutputFailure failure = SimulationOutputFailure::kNone;
  if (!SimulateToFile(run, output, &written, &failure, &error)) {
    if (failure == SimulationOutputFailure::kModel) {
      return Fail(err, kExitModelFailure, args.config + ": " + error);
    }
    return Fail(err, kExitWriteFailure, error);
  }
  const SimulationResult<double>& result = written.result;
  const double wall_s = written.wall_s;
  if (!result.step.warning.empty()) err << "bearingcal: warning: " << result.step.warning << "\n";
  const size_t n = written.samples;
  const double rms = written.rms, peak = written.peak;
  const FaultFrequencies f = ComputeFaultFrequencies(run.setup.geometry, run.setup.shaft_rpm);
  const PreparedModel<double>& pm = result.prepared;
  if (!args.json.empty()) {
    const SimulationFacts facts{args.config, args.out,
                                ext == "mat" ? "g" : (run.output_in_g ? "g" : "m/s^2"), rms, peak,
                                wall_s, n};
    const json j = SimulationJson(run, result, facts);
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

}  // namespace bearingcal
