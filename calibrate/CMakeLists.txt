# Calibration: the Ceres problem on envelope features, multi-start, covariance.
# Depends on model, signal and data; knows nothing of configs or the command line.
add_library(bearingcal_calibrate
  parameters.cc
  features.cc
  calibration.cc
  uncertainty.cc
  gap_attribution.cc
)
add_library(bearingcal::calibrate ALIAS bearingcal_calibrate)
target_include_directories(bearingcal_calibrate PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/bearingcal>)
target_link_libraries(bearingcal_calibrate PUBLIC bearingcal::model bearingcal::signal
                      bearingcal::data Ceres::ceres)
find_package(Threads REQUIRED)
target_link_libraries(bearingcal_calibrate PRIVATE Threads::Threads)
