// Loads bearing, rig and run configs (YAML) into the model's structs, strictly: every problem is
// reported with the file, line and key and a fix; unknown keys get a "did you mean"; nothing is
// defaulted silently except what docs/configs.md lists as optional with its default.
//
// A run config names a bearing file and a rig file (paths relative to the run config, with
// ${VAR} expansion) or gives them inline as maps:
//
//   bearing: ../bearings/skf6205.yaml
//   rig: ../rigs/sawalhi_3k3.yaml
//   operating: {speed_rpm: 1772, bearing_load_n: 500}
//   defect: {location: outer_race, length_in: 0.007}
//   contact: {clearance_um: 5, loss_factor: 0.05, friction_coefficient: 0.01}
//   simulation: {output_fs_hz: 12000, duration_s: 1.0}
//
// docs/configs.md describes every key, its unit and its default.
//
// Example:
//   RunConfig run;
//   std::string error;
//   if (!LoadRunConfig("configs/runs/cwru_131_outer_007.yaml", &run, &error)) { print error; exit 2
//   } Simulate(run.setup, run.params, run.simulation, &result, &error);
#ifndef BEARINGCAL_WORKFLOWS_RUN_CONFIG_H_
#define BEARINGCAL_WORKFLOWS_RUN_CONFIG_H_

#include <string>

#include "model/bearing.h"
#include "model/dynamics.h"
#include "model/simulator.h"

namespace bearingcal {

struct RunConfig {
  std::string path;          // the run config file
  std::string bearing_path;  // empty if given inline
  std::string rig_path;      // empty if given inline
  std::string rig_name;
  ModelSetup setup;
  ModelParameters<double> params;
  SimulationOptions simulation;
  // Contact stiffness: computed from the geometry (Hertz, exact ellipticity) unless configured.
  bool contact_stiffness_from_geometry = true;
  // Defect depth H_r: from the geometry (sagitta cap) unless configured.
  bool defect_depth_from_geometry = true;
  // Write the signal in g instead of m/s².
  bool output_in_g = false;
};

// A bearing definition file (configs/bearings/*.yaml).
bool LoadBearingFile(const std::string& path, BearingGeometry* geometry, std::string* error);

// A rig file (configs/rigs/*.yaml) into config->params and config->rig_name.
bool LoadRigFile(const std::string& path, RunConfig* config, std::string* error);

// A run config with its bearing and rig. On failure *error holds every problem, one per line.
bool LoadRunConfig(const std::string& path, RunConfig* config, std::string* error);

// Where the project's shipped configs live (source tree), for defaults and help texts.
std::string DefaultConfigDir();

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_RUN_CONFIG_H_
