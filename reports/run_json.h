// The JSON summaries of `frequencies --json` and `simulate --json` (simulation.json, which a
// batch's simulate item leaves beside its signal), built from the typed results.
#ifndef BEARINGCAL_REPORTS_RUN_JSON_H_
#define BEARINGCAL_REPORTS_RUN_JSON_H_

#include <string>

#include "model/bearing.h"
#include "model/simulator.h"
#include "nlohmann/json.hpp"
#include "workflows/run_config.h"

namespace bearingcal {

// {"bpfo_hz", "bpfi_hz", "bsf_hz", "ftf_hz"}.
nlohmann::json FrequenciesJson(const FaultFrequencies& f);

// The facts of a simulation that the run config and the result do not hold.
struct SimulationFacts {
  std::string config;       // the run config's path
  std::string output;       // the signal file written
  std::string output_unit;  // "g" or "m/s^2"
  double rms = 0, peak = 0;  // of the written signal, in output_unit
  double wall_s = 0;
  size_t samples = 0;  // of the written signal; 0: result.acceleration.size()
};

// simulation.json: the fault frequencies, the run (bearing, rig, speed, load, sensor), the
// derived contact and film constants, the step and its limits, the output's size, RMS and peak,
// the wall time and the step's warning if any.
nlohmann::json SimulationJson(const RunConfig& run, const SimulationResult<double>& result,
                              const SimulationFacts& facts);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_RUN_JSON_H_
