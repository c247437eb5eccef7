# Google Benchmark targets; build Release (the default) before reading their figures.
add_executable(bench_model bench_model.cc)
target_link_libraries(bench_model PRIVATE bearingcal::model benchmark::benchmark)

add_executable(bench_signal bench_signal.cc)
target_link_libraries(bench_signal PRIVATE bearingcal::workflows benchmark::benchmark)
target_compile_definitions(bench_signal PRIVATE
  BEARINGCAL_DEFAULT_DATA_DIR="${BEARINGCAL_DEFAULT_DATA_DIR}")

add_executable(bench_calibrate bench_calibrate.cc)
target_link_libraries(bench_calibrate PRIVATE bearingcal::workflows benchmark::benchmark)
target_compile_definitions(bench_calibrate PRIVATE
  BEARINGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BEARINGCAL_EXE="$<TARGET_FILE:bearingcal>")
add_dependencies(bench_calibrate bearingcal)  # BM_Batch8 runs the command

# One calibration evaluation, for instruction counts (scripts/count_calibration_instructions.sh).
add_executable(evaluate_once evaluate_once.cc)
target_link_libraries(evaluate_once PRIVATE bearingcal::workflows)

# Cost against record length and jointly fitted records (scripts/growth_table.sh, docs/growth.md).
add_executable(bench_growth bench_growth.cc)
target_link_libraries(bench_growth PRIVATE bearingcal::workflows benchmark::benchmark)
target_compile_definitions(bench_growth PRIVATE
  BEARINGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BEARINGCAL_DEFAULT_DATA_DIR="${BEARINGCAL_DEFAULT_DATA_DIR}")
