// Shared by the fuzz targets: a private scratch folder and writing an input to a file in it (the
// readers under test take paths, as the tool does).
#ifndef BEARINGCAL_FUZZ_FUZZ_UTIL_H_
#define BEARINGCAL_FUZZ_FUZZ_UTIL_H_

#include <errno.h>  // program_invocation_short_name (GNU)
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "data/recording.h"

namespace bearingcal {

// /tmp/bearingcal-<program name> (e.g. bearingcal-fuzz_mat), created on first use. The name is
// fixed so that paths in messages, and with them the coverage features, are the same on every run
// (FUZZ_RUNS with FUZZ_SEED is then repeatable); one fuzzer of a kind at a time.
inline const std::string& FuzzDir() {
  static const std::string dir = [] {
    const std::string d = (std::filesystem::temp_directory_path() /
                           ("bearingcal-" + std::string(program_invocation_short_name)))
                              .string();
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes bytes to FuzzDir()/name and returns the path.
inline std::string WriteFuzzFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = FuzzDir() + "/" + name;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

// What every reader must do with any input: a success holds finite samples at a positive rate; a
// refusal says why. Anything else aborts (libFuzzer reports it).
inline void CheckReadOutcome(bool ok, const Recording& rec, const std::string& error) {
  if (ok) {
    if (!(rec.fs_hz > 0) || rec.samples.empty()) std::abort();
    for (double v : rec.samples) {
      if (!std::isfinite(v)) std::abort();
    }
  } else if (error.empty()) {
    std::abort();
  }
}

}  // namespace bearingcal

#endif  // BEARINGCAL_FUZZ_FUZZ_UTIL_H_
