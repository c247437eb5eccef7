# What a program does with the physics, above calibrate/: run configs, calibration configs and
# the preparation of their records, the diagnosis pipeline, batch manifests. Typed inputs and
# results; no flags, no printing, no exit codes (docs/architecture.md).
add_library(bearingcal_workflows
  run_config.cc
  calibration_config.cc
  calibration_job.cc
  diagnosis.cc
  batch_manifest.cc
  batch_runner.cc
  config_check.cc
  model_comparison.cc
  simulation_output.cc
)
add_library(bearingcal::workflows ALIAS bearingcal_workflows)
target_include_directories(bearingcal_workflows PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(bearingcal_workflows PUBLIC bearingcal::model bearingcal::data
                      bearingcal::signal bearingcal::calibrate)
target_compile_definitions(bearingcal_workflows PRIVATE
  BEARINGCAL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  BEARINGCAL_DEFAULT_DATA_DIR="${BEARINGCAL_DEFAULT_DATA_DIR}")
