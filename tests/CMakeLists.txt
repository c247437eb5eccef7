# Every test binary is discovered by ctest through gtest_discover_tests.
function(bearingcal_add_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BEARINGCAL_DEFAULT_DATA_DIR="${BEARINGCAL_DEFAULT_DATA_DIR}"
    BEARINGCAL_SOURCE_DIR="${BEARINGCAL_SOURCE_DIR}"
    BEARINGCAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "BEARINGCAL_SOURCE_DIR=${BEARINGCAL_SOURCE_DIR}")
endfunction()

bearingcal_add_test(bearing_test bearingcal::model)
bearingcal_add_test(contact_test bearingcal::model)
bearingcal_add_test(ehl_test bearingcal::model)
bearingcal_add_test(integrators_test bearingcal::model)
bearingcal_add_test(defect_test bearingcal::model)
bearingcal_add_test(dynamics_test bearingcal::model)
bearingcal_add_test(simulator_test bearingcal::model)
bearingcal_add_test(decimator_test bearingcal::model)
bearingcal_add_test(kernel_test bearingcal::model)
bearingcal_add_test(jet_test bearingcal::model)
bearingcal_add_test(yaml_config_test bearingcal::data)
bearingcal_add_test(mat_io_test bearingcal::data)
bearingcal_add_test(csv_io_test bearingcal::data)
bearingcal_add_test(recording_test bearingcal::data)
bearingcal_add_test(sha256_test bearingcal::data)
bearingcal_add_test(fft_test bearingcal::signal)
bearingcal_add_test(envelope_test bearingcal::signal)
bearingcal_add_test(band_selection_test bearingcal::signal)
bearingcal_add_test(fault_analysis_test bearingcal::signal)
bearingcal_add_test(quality_test bearingcal::signal bearingcal::data)
bearingcal_add_test(config_loader_test bearingcal::workflows)
bearingcal_add_test(studies_test bearingcal::studies)
bearingcal_add_test(vibration_studies_test bearingcal::studies)
bearingcal_add_test(cli_test bearingcal::data nlohmann_json::nlohmann_json)
bearingcal_add_test(batch_manifest_test bearingcal::workflows bearingcal::reports)
bearingcal_add_test(calibrate_test bearingcal::workflows)
bearingcal_add_test(uncertainty_test bearingcal::calibrate)
bearingcal_add_test(gap_attribution_test bearingcal::calibrate)
bearingcal_add_test(parallel_test bearingcal::calibrate)
bearingcal_add_test(calibration_report_test bearingcal::reports)
bearingcal_add_test(run_json_test bearingcal::reports)
bearingcal_add_test(transfer_path_test bearingcal::workflows)
bearingcal_add_test(slip_test bearingcal::workflows)
bearingcal_add_test(model_comparison_test bearingcal::reports)
bearingcal_add_test(diagnose_test bearingcal::workflows bearingcal::reports)
# No heap allocation in the kernels' steady state (issue 13): this binary replaces operator new and
# malloc with counting versions, so it stays a binary of its own.
bearingcal_add_test(allocation_test bearingcal::signal bearingcal::model PkgConfig::FFTW3)
add_dependencies(cli_test bearingcal)
target_compile_definitions(cli_test PRIVATE BEARINGCAL_EXE="$<TARGET_FILE:bearingcal>")

# The HTML report in a headless chromium (scripts/install_deps.sh installs it).
add_test(NAME browser_report_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:bearingcal>
                 ${PROJECT_SOURCE_DIR})

# report.json against docs/report.schema.json (python3-jsonschema, installed by install_deps).
add_test(NAME report_schema_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/schema_test.sh $<TARGET_FILE:bearingcal>
                 ${PROJECT_SOURCE_DIR} ${BEARINGCAL_DEFAULT_DATA_DIR})

# `bearingcal batch`: SIGTERM and restart, a broken item, --jobs and --shard reproducibility.
add_test(NAME batch_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh $<TARGET_FILE:bearingcal>
                 ${PROJECT_SOURCE_DIR} ${BEARINGCAL_DEFAULT_DATA_DIR})

# The angular-contact bearing file is read through the config loader (tests/bearing_test.cc).
target_link_libraries(bearing_test PRIVATE bearingcal::workflows)  # LoadBearingFile

# Closed-form checks of the absolute response level (issue 16).
bearingcal_add_test(absolute_level_test bearingcal::model)

# The calibration features against closed forms, and one converged fit of a real record (issue 16).
bearingcal_add_test(features_test bearingcal::calibrate)
bearingcal_add_test(calibrate_real_test bearingcal::workflows bearingcal::reports)

# Hostile paths at every place a path enters the CLI, the YAML fuzz crash, main's catch-all
# (issue 16): runs the built binary, as cli_test does.
bearingcal_add_test(hostile_paths_test bearingcal::data)
add_dependencies(hostile_paths_test bearingcal)
target_compile_definitions(hostile_paths_test PRIVATE BEARINGCAL_EXE="$<TARGET_FILE:bearingcal>")

# The readers' resource budget (issue 16): read_probe reads one input as `diagnose --record`
# does (or a config); reader_budget_test runs it on a few hundred hostile inputs as child
# processes and checks each one's time and peak memory (wait4 rusage).
add_executable(read_probe read_probe.cc)
target_link_libraries(read_probe PRIVATE bearingcal::workflows)
find_package(ZLIB REQUIRED)
bearingcal_add_test(reader_budget_test bearingcal::data ZLIB::ZLIB)
add_dependencies(reader_budget_test read_probe)
target_compile_definitions(reader_budget_test PRIVATE
  BEARINGCAL_READ_PROBE="$<TARGET_FILE:read_probe>")

# report.json of the twin and of calibrate_131.yaml against tests/golden/ (issue 11: the
# architecture step changes no number).
bearingcal_add_test(report_golden_test bearingcal::workflows bearingcal::reports)

# Bounded memory (issue 13): simulate's signal streamed to .mat and CSV is the in-memory file to
# the byte and a failing run leaves nothing; CSV records read in blocks.
bearingcal_add_test(stream_output_test bearingcal::workflows)
