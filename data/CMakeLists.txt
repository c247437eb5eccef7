# Readers and writers of measurements and config files. Depends on nothing of ours.
add_library(bearingcal_data
  yaml_config.cc
  mat_io.cc
  csv_io.cc
  file_util.cc
  json_file.cc
  recording.cc
  sha256.cc
)
add_library(bearingcal::data ALIAS bearingcal_data)
target_include_directories(bearingcal_data PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/bearingcal>)
find_package(ZLIB REQUIRED)
target_link_libraries(bearingcal_data PUBLIC yaml-cpp PkgConfig::MATIO nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB)
# The shipped CWRU catalogue (record → rate, bearing, fault, size, load, position).
target_compile_definitions(bearingcal_data PRIVATE
  BEARINGCAL_CATALOG_PATH="${PROJECT_SOURCE_DIR}/data/cwru_catalog.tsv")
install(FILES cwru_catalog.tsv DESTINATION share/bearingcal)
