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
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>
#include <typeinfo>

#include "data/recording.h"

namespace bearingcal {

// <scratch>/bearingcal-<program name> (e.g. bearingcal-fuzz_mat), created on first use; <scratch>
// is $BEARINGCAL_FUZZ_SCRATCH (scripts/fuzz.sh gives each build folder and each campaign its own,
// so that two runs of the same target do not overwrite each other's files) or the temporary
// folder. The name is fixed so that paths in messages, and with them the coverage features, are
// the same on every run (FUZZ_RUNS with FUZZ_SEED is then repeatable); one fuzzer of a kind per
// scratch folder at a time.
inline const std::string& FuzzDir() {
  static const std::string dir = [] {
    std::error_code ec;
    const char* scratch = std::getenv("BEARINGCAL_FUZZ_SCRATCH");
    const std::filesystem::path base = scratch != nullptr && *scratch != '\0'
                                           ? std::filesystem::path(scratch)
                                           : std::filesystem::temp_directory_path(ec);
    const std::string d =
        (base / ("bearingcal-" + std::string(program_invocation_short_name))).string();
    std::filesystem::create_directories(d, ec);
    if (ec) {
      std::fprintf(stderr, "fuzz: cannot create the scratch folder %s: %s\n", d.c_str(),
                   ec.message().c_str());
      std::abort();
    }
    return d;
  }();
  return dir;
}

// Writes bytes to FuzzDir()/name and returns the path. A write that fails aborts: the target would
// otherwise test a stale or empty file and report nothing.
inline std::string WriteFuzzFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = FuzzDir() + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  const bool ok = f != nullptr && (size == 0 || std::fwrite(data, 1, size, f) == size);
  if (f == nullptr || std::fclose(f) != 0 || !ok) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

// Runs one input through body(). An exception that escapes a reader or loader is a bug (they
// return false with a message): it aborts, naming the exception and its what(), so that libFuzzer
// reports it as a crash and keeps the input, instead of std::terminate's bare message.
template <class Body>
int RunFuzzInput(Body&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: an exception escaped (a bug: readers and loaders return errors): "
                 "%s: %s\n", program_invocation_short_name, typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: an exception of unknown type escaped (a bug: readers and loaders "
                 "return errors)\n", program_invocation_short_name);
    std::abort();
  }
  return 0;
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
