// libFuzzer target: the .mat recording reader (data/recording.h, data/mat_io.h via matio) on
// arbitrary bytes, for each channel. It must return true or false with a message, never crash,
// leak, throw or read out of bounds (ASan, UBSan); a success must hold finite samples and a positive rate.
#include "data/recording.h"
#include "fuzz/fuzz_util.h"

// No allocation stack per malloc (as in fuzz_yaml.cc, whose comment says why): every error is
// still caught; scripts/fuzz.sh reruns a finding with the stacks. ASAN_OPTIONS overrides it.
extern "C" const char* __asan_default_options() { return "malloc_context_size=0"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bearingcal;
  return RunFuzzInput([&] {
    const std::string path = WriteFuzzFile("input.mat", data, size);
    for (const char* channel : {"DE", "FE", "BA"}) {
      ReadOptions options;
      options.channel = channel;
      Recording rec;
      std::string error;
      CheckReadOutcome(ReadRecording(path, options, &rec, &error), rec, error);
    }
  });
}
