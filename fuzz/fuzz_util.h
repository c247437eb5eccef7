// Shared by the fuzz targets: a private scratch folder and writing an input to a file in it (the
// readers under test take paths, as the tool does).
#ifndef BEARINGCAL_FUZZ_FUZZ_UTIL_H_
#define BEARINGCAL_FUZZ_FUZZ_UTIL_H_

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace bearingcal {

// /tmp/bearingcal-fuzz-<pid>, created on first use.
inline const std::string& FuzzDir() {
  static const std::string dir = [] {
    const std::string d = (std::filesystem::temp_directory_path() /
                           ("bearingcal-fuzz-" + std::to_string(::getpid())))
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

}  // namespace bearingcal

#endif  // BEARINGCAL_FUZZ_FUZZ_UTIL_H_
