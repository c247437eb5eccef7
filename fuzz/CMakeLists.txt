# libFuzzer targets for the readers and config loaders (BEARINGCAL_FUZZ=ON, clang only; the whole
# build then carries -fsanitize=fuzzer-no-link,address,undefined: scripts/sanitize.sh sets it up).
# scripts/fuzz.sh makes the seed corpora from the real files and runs each target.
foreach(target fuzz_mat fuzz_csv fuzz_yaml)
  add_executable(${target} ${target}.cc)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE BEARINGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_link_libraries(fuzz_mat PRIVATE bearingcal::data)
target_link_libraries(fuzz_csv PRIVATE bearingcal::data)
target_link_libraries(fuzz_yaml PRIVATE bearingcal::workflows)

# Seed maker: small cuts of the real records as .mat (CWRU layout) and CSV with sidecar.
add_executable(make_fuzz_seeds make_fuzz_seeds.cc)
target_link_libraries(make_fuzz_seeds PRIVATE bearingcal::data)
