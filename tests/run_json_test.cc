// simulation.json and the frequencies JSON (reports/run_json.h): the fields come from the typed
// run and result they name, the fault frequencies are CWRU's published ones.
#include "reports/run_json.h"

#include <cstdlib>
#include <string>

#include "gtest/gtest.h"

namespace bearingcal {
namespace {

std::string SourceDir() {
  const char* env = std::getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}

TEST(RunJsonTest, FrequenciesAreCwrusPublishedMultiplesOfTheShaftRate) {
  // CWRU's 6205-2RS JEM SKF defect frequencies, in multiples of the shaft rate: BPFO 3.5848,
  // BPFI 5.4152, BSF 4.7135 (here BSF is once per ball turn: 2.357), FTF 0.39828.
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(SourceDir() + "/configs/runs/cwru_131_outer_007.yaml", &run, &error))
      << error;
  const double fr = run.setup.shaft_rpm / 60.0;
  const nlohmann::json j =
      FrequenciesJson(ComputeFaultFrequencies(run.setup.geometry, run.setup.shaft_rpm));
  EXPECT_NEAR(j["bpfo_hz"].get<double>() / fr, 3.5848, 2e-3);
  EXPECT_NEAR(j["bpfi_hz"].get<double>() / fr, 5.4152, 2e-3);
  EXPECT_NEAR(j["ftf_hz"].get<double>() / fr, 0.39828, 2e-4);
  EXPECT_NEAR(2 * j["bsf_hz"].get<double>() / fr, 4.7135, 3e-3);
}

TEST(RunJsonTest, SimulationJsonNamesEachFactFromItsSource) {
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(SourceDir() + "/configs/runs/cwru_131_outer_007.yaml", &run, &error))
      << error;
  run.simulation.duration_s = 0.05;
  SimulationResult<double> result;
  ASSERT_TRUE(Simulate(run.setup, run.params, run.simulation, &result, &error)) << error;
  const SimulationFacts facts{"run.yaml", "out.mat", "g", 0.25, 1.5, 0.125};
  const nlohmann::json j = SimulationJson(run, result, facts);
  EXPECT_EQ(j["config"], "run.yaml");
  EXPECT_EQ(j["output"], "out.mat");
  EXPECT_EQ(j["output_unit"], "g");
  EXPECT_EQ(j["rms"], 0.25);
  EXPECT_EQ(j["peak"], 1.5);
  EXPECT_EQ(j["wall_s"], 0.125);
  EXPECT_EQ(j["rpm"], 1772.0);
  EXPECT_EQ(j["bearing"], run.setup.geometry.name);
  EXPECT_EQ(j["load_mode"], "bearing_load");
  // The run's 500 N is the bearing's load; the shaft force differs from it by the rotor's share.
  EXPECT_NEAR(j["bearing_load_n"].get<double>(), 500.0, 1e-9);
  EXPECT_EQ(j["shaft_force_n"], result.prepared.shaft_force_n);
  EXPECT_EQ(j["output_fs_hz"], 12000.0);
  EXPECT_EQ(j["samples"], 600u);  // 0.05 s at 12 kHz
  EXPECT_NEAR(j["duration_s"].get<double>(), 0.05, 1e-12);
  EXPECT_EQ(j["step_s"], result.step.step_s);
  EXPECT_EQ(j["integration_steps"], result.integration_steps);
  EXPECT_GT(j["film_thickness_m"].get<double>(), 1e-8);  // an EHL film of tenths of a micron
  EXPECT_LT(j["film_thickness_m"].get<double>(), 2e-6);
  EXPECT_EQ(j.contains("warning"), !result.step.warning.empty());
  EXPECT_NEAR(j["bpfo_hz"].get<double>(), 3.5848 * 1772.0 / 60.0, 0.06);
}

}  // namespace
}  // namespace bearingcal
