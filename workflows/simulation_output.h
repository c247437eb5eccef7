// The signal file of `bearingcal simulate`: a run config simulated and its signal streamed, block
// by block as the model makes it, to CSV or to a CWRU-layout .mat, so that memory does not grow
// with the record's length (a 10-minute 48 kHz run: 28.8 M samples, never held).
//
// The file is the one the in-memory path writes, to the byte (the .mat but the date in its
// header): CSV "time_s,accel_m_s2" (or accel_g with output_in_g) with time i / fs, through
// CsvStreamWriter; .mat X<mat_name>_DE_time in g, X<mat_name>RPM and X<mat_name>_fs_hz, through
// CwruMatStreamWriter (data/). It is atomic: written to "<path>.tmp.<pid>" and renamed at the
// end; when the model fails (divergence mid-run) or a write fails, the temporary file is removed
// and nothing is left at `path`. RMS and peak are taken on the way.
//
// Example:
//   SimulationOutputOptions options;  options.path = "out/sim.mat";
//   SimulationOutput out;  SimulationOutputFailure failure;  std::string error;
//   if (!SimulateToFile(run, options, &out, &failure, &error)) { /* failure: kModel | kWrite */ }
#ifndef BEARINGCAL_WORKFLOWS_SIMULATION_OUTPUT_H_
#define BEARINGCAL_WORKFLOWS_SIMULATION_OUTPUT_H_

#include <cstddef>
#include <string>

#include "model/simulator.h"
#include "workflows/run_config.h"

namespace bearingcal {

struct SimulationOutputOptions {
  std::string path;              // ends in .csv or .mat (case-insensitive)
  std::string mat_name = "sim";  // .mat: the record name of the variables (Xsim_DE_time)
};

enum class SimulationOutputFailure { kNone, kModel, kWrite };

struct SimulationOutput {
  SimulationResult<double> result;  // as Simulate's, but acceleration is empty
  size_t samples = 0;
  // Of the signal in the run's unit (g with output_in_g, else m/s²), as the CSV holds it.
  double rms = 0.0, peak = 0.0;
  double wall_s = 0.0;  // the simulation with its writing
};

// Simulates `run` and writes its signal to options.path (see the top of this file). False with
// a message and *failure: kModel for the model's refusal or failure (Simulate's message), kWrite
// for a path that cannot be written or a write that fails (the writers' messages, naming the
// file), or an extension other than .csv and .mat.
bool SimulateToFile(const RunConfig& run, const SimulationOutputOptions& options,
                    SimulationOutput* out, SimulationOutputFailure* failure, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_SIMULATION_OUTPUT_H_
