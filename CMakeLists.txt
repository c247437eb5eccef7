cmake_minimum_required(VERSION 3.18)
project(bearingcal VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the tool and the benchmarks are only meaningful optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BEARINGCAL_BUILD_TESTS "Build the unit tests" ON)
option(BEARINGCAL_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
# libFuzzer targets (fuzz/); needs clang and the build-wide sanitizer flags of scripts/sanitize.sh.
option(BEARINGCAL_FUZZ "Build the libFuzzer targets" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(gflags REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Where tests find the CWRU records: BEARINGCAL_DATA_DIR at run time, this default otherwise.
set(BEARINGCAL_DEFAULT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data/cwru")
set(BEARINGCAL_SOURCE_DIR "${CMAKE_SOURCE_DIR}")

# One library per layer; dependencies point one way:
#   data, model, signal -> calibrate -> reports -> app.
add_subdirectory(model)
add_subdirectory(data)
add_subdirectory(signal)
add_subdirectory(calibrate)
add_subdirectory(workflows)
add_subdirectory(reports)
add_subdirectory(studies)
add_subdirectory(app)

if(BEARINGCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(BEARINGCAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(BEARINGCAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BEARINGCAL_FUZZ needs clang (CXX=clang++); scripts/sanitize.sh sets it up")
  endif()
  add_subdirectory(fuzz)
endif()

# An exported package so another CMake project can find_package(bearingcal) and link
# bearingcal::model, bearingcal::data and bearingcal::signal (headers under include/bearingcal/{model,data,signal}).
include(CMakePackageConfigHelpers)
set_target_properties(bearingcal_model PROPERTIES EXPORT_NAME model)
set_target_properties(bearingcal_data PROPERTIES EXPORT_NAME data)
set_target_properties(bearingcal_signal PROPERTIES EXPORT_NAME signal)
install(TARGETS bearingcal_model bearingcal_data bearingcal_signal EXPORT bearingcalTargets
        ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY model data signal DESTINATION include/bearingcal FILES_MATCHING PATTERN "*.h")
install(EXPORT bearingcalTargets NAMESPACE bearingcal:: DESTINATION lib/cmake/bearingcal)
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/bearingcalConfig.cmake"
     "include(CMakeFindDependencyMacro)\n"
     "find_dependency(Eigen3)\nfind_dependency(Ceres)\nfind_dependency(yaml-cpp)\n"
     "find_dependency(PkgConfig)\npkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)\n"
     "pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)\n"
     "include(\"\${CMAKE_CURRENT_LIST_DIR}/bearingcalTargets.cmake\")\n")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/bearingcalConfigVersion.cmake"
                                 COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/bearingcalConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/bearingcalConfigVersion.cmake"
        DESTINATION lib/cmake/bearingcal)
install(TARGETS bearingcal RUNTIME DESTINATION bin)
