# Envelope analysis: FFTW transforms, spectra, band selection, fault-frequency analysis.
# Depends on nothing of ours. The pipeline is templated so simulated ceres::Jet signals pass
# through the same code as measured ones (the FFT runs on the value and each derivative channel).
add_library(bearingcal_signal
  fft.cc
  spectrum.cc
  envelope.cc
  band_selection.cc
  fault_analysis.cc
  quality.cc
)
add_library(bearingcal::signal ALIAS bearingcal_signal)
target_include_directories(bearingcal_signal PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/bearingcal>)
target_link_libraries(bearingcal_signal PUBLIC Eigen3::Eigen Ceres::ceres PkgConfig::FFTW3)
