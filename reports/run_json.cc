#include "reports/run_json.h"

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {

using nlohmann::json;

json FrequenciesJson(const FaultFrequencies& f) {
  return json{
      {"bpfo_hz", f.bpfo_hz}, {"bpfi_hz", f.bpfi_hz}, {"bsf_hz", f.bsf_hz}, {"ftf_hz", f.ftf_hz}};
}

json SimulationJson(const RunConfig& run, const SimulationResult<double>& result,
                    const SimulationFacts& facts) {
  const FaultFrequencies f = ComputeFaultFrequencies(run.setup.geometry, run.setup.shaft_rpm);
  const PreparedModel<double>& pm = result.prepared;
  const size_t n = facts.samples != 0 ? facts.samples : result.acceleration.size();
  json j = FrequenciesJson(f);
  j["tool_version"] = BEARINGCAL_VERSION;
  j["config"] = facts.config;
  j["bearing"] = run.setup.geometry.name;
  j["rig"] = run.rig_name;
  j["rpm"] = run.setup.shaft_rpm;
  j["output"] = facts.output;
  j["output_unit"] = facts.output_unit;
  j["sensor"] = run.setup.sensor == SensorOutput::kResonatorAcceleration ? "resonator"
                : run.setup.sensor == SensorOutput::kTransferPath        ? "path"
                                                                          : "pedestal";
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
  j["rms"] = facts.rms;
  j["peak"] = facts.peak;
  j["integration_steps"] = result.integration_steps;
  j["wall_s"] = facts.wall_s;
  if (!result.step.warning.empty()) j["warning"] = result.step.warning;
  return j;
}

}  // namespace bearingcal
