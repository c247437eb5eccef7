# The command-line front end: the subcommands over workflows/ and reports/ (app_lib, so that
# cli tests call them without a process); gflags are defined only in main.cc.
add_library(bearingcal_app_lib
  calibrate_command.cc
  commands.cc
  frequencies_command.cc
  simulate_command.cc
  diagnose_command.cc
  study_command.cc
  compare_command.cc
  batch_command.cc
)
add_library(bearingcal::app_lib ALIAS bearingcal_app_lib)
target_include_directories(bearingcal_app_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(bearingcal_app_lib PRIVATE gflags)
target_link_libraries(bearingcal_app_lib PUBLIC bearingcal::model bearingcal::data bearingcal::signal bearingcal::calibrate
                      bearingcal::workflows bearingcal::reports bearingcal::studies
                      nlohmann_json::nlohmann_json)
target_compile_definitions(bearingcal_app_lib PRIVATE
  BEARINGCAL_VERSION="${PROJECT_VERSION}"
  BEARINGCAL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  BEARINGCAL_DEFAULT_DATA_DIR="${BEARINGCAL_DEFAULT_DATA_DIR}")

add_executable(bearingcal main.cc)
target_link_libraries(bearingcal PRIVATE bearingcal::app_lib gflags)
