// libFuzzer target: the CSV recording reader with its YAML sidecar (data/recording.h,
// data/csv_io.h). The input is split at its first NUL byte: before it the CSV, after it (if any)
// the sidecar "input.csv.yaml". Success must give finite samples and a positive rate; a refusal
// must give a message; nothing may crash, throw or leak.
#include <cstring>
#include <filesystem>

#include "data/recording.h"
#include "fuzz/fuzz_util.h"

// No allocation stack per malloc (as in fuzz_yaml.cc, whose comment says why): every error is
// still caught; scripts/fuzz.sh reruns a finding with the stacks. ASAN_OPTIONS overrides it.
extern "C" const char* __asan_default_options() { return "malloc_context_size=0"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bearingcal;
  return RunFuzzInput([&] {
    const uint8_t* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
    const size_t csv_size = nul != nullptr ? static_cast<size_t>(nul - data) : size;
    const std::string path = WriteFuzzFile("input.csv", data, csv_size);
    const std::string sidecar = path + ".yaml";
    if (nul != nullptr) {
      WriteFuzzFile("input.csv.yaml", nul + 1, size - csv_size - 1);
    } else {
      std::error_code ec;
      std::filesystem::remove(sidecar, ec);
    }
    ReadOptions options;
    Recording rec;
    std::string error;
    CheckReadOutcome(ReadRecording(path, options, &rec, &error), rec, error);
  });
}
