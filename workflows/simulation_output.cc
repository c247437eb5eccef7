#include "workflows/simulation_output.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "base/error.h"
#include "data/csv_io.h"
#include "data/file_util.h"
#include "data/mat_io.h"
#include "model/bearing.h"

namespace bearingcal {

bool SimulateToFile(const RunConfig& run, const SimulationOutputOptions& options,
                    SimulationOutput* out, SimulationOutputFailure* failure, std::string* error) {
  *failure = SimulationOutputFailure::kWrite;
  *out = SimulationOutput();
  const std::string ext = FileExtension(options.path);
  if (ext != "csv" && ext != "mat") {
    return Fail(error, "cannot write '" + options.path + "': a signal file ends in .csv or .mat");
  }
  const SimulationOptions& sim = run.simulation;
  const double fs = sim.output_fs_hz;
  // As Simulate counts them; it checks that it made exactly that many.
  const long samples = static_cast<long>(std::llround(sim.duration_s * fs));
  const double scale = run.output_in_g ? 1.0 / kStandardGravity : 1.0;
  const auto start = std::chrono::steady_clock::now();

  std::string why;
  if (!sim.IsValid(nullptr) || samples < 1) {  // Simulate's refusal, with nothing opened
    const SampleSink none = [](const double*, size_t, std::string*) { return true; };
    if (!SimulateStreaming(run.setup, run.params, sim, none, &out->result, &why)) {
      *failure = SimulationOutputFailure::kModel;
      return Fail(error, why);
    }
  }
  // The temporary file is made before the run, so that an unwritable path fails at once.
  CsvStreamWriter csv;
  CwruMatStreamWriter mat;
  if (ext == "csv") {
    if (!csv.Open(options.path, {"time_s", run.output_in_g ? "accel_g" : "accel_m_s2"}, 2, error)) {
      return false;
    }
  } else if (!mat.Open(options.path, options.mat_name, static_cast<size_t>(samples),
                       run.setup.shaft_rpm, fs, error)) {
    return false;
  }

  double sum_sq = 0.0, peak = 0.0;
  size_t written = 0;
  bool write_failed = false;
  std::string write_error;
  std::vector<double> time, signal;
  const SampleSink sink = [&](const double* a, size_t n, std::string* why) {
    signal.resize(n);
    for (size_t i = 0; i < n; ++i) {
      signal[i] = a[i] * scale;
      sum_sq += signal[i] * signal[i];
      peak = std::max(peak, std::fabs(signal[i]));
    }
    bool ok = true;
    if (ext == "csv") {
      time.resize(n);
      for (size_t i = 0; i < n; ++i) time[i] = static_cast<double>(written + i) / fs;
      const double* columns[2] = {time.data(), signal.data()};
      ok = csv.AppendRows(columns, n, &write_error);
    } else {
      for (size_t i = 0; i < n; ++i) signal[i] = a[i] / kStandardGravity;  // the CWRU layout is in g
      ok = mat.Append(signal.data(), n, &write_error);
    }
    written += n;
    if (!ok) {
      write_failed = true;
      *why = write_error;
    }
    return ok;
  };
  if (!SimulateStreaming(run.setup, run.params, sim, sink, &out->result, &why)) {
    csv.Abandon();
    mat.Abandon();
    if (!write_failed) *failure = SimulationOutputFailure::kModel;
    return Fail(error, write_failed ? write_error : why);
  }
  if (!(ext == "csv" ? csv.Commit(error) : mat.Commit(error))) return false;
  out->samples = written;
  out->rms = std::sqrt(sum_sq / static_cast<double>(written));
  out->peak = peak;
  out->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  *failure = SimulationOutputFailure::kNone;
  return true;
}

}  // namespace bearingcal
