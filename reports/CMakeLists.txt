# Reports: report.json of a calibration and the diagnosis JSON, built from the typed results of
# workflows/ and calibrate/; plots (gnuplot SVG, gnuplot run as an external program) and the
# calibration report (markdown and self-contained HTML made from report.json).
add_library(bearingcal_reports gnuplot.cc calibration_report.cc calibration_json.cc
  calibration_text.cc diagnosis_report.cc batch_summary.cc run_json.cc comparison_report.cc)
add_library(bearingcal::reports ALIAS bearingcal_reports)
target_include_directories(bearingcal_reports PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(bearingcal_reports PUBLIC bearingcal::data bearingcal::workflows
                      nlohmann_json::nlohmann_json)
target_compile_definitions(bearingcal_reports PRIVATE BEARINGCAL_VERSION="${PROJECT_VERSION}")
