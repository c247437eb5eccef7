// libFuzzer target: every YAML config loader on arbitrary text: a bearing file, a rig file, a run
// config, a calibration config and a batch manifest (data/yaml_config.h, workflows/run_config.h,
// workflows/calibration_config.h, workflows/batch_manifest.h). Each loader must accept or refuse with a message; none
// may crash, throw, hang or leak.
//
// Layout: the input is written to <scratch>/input/config.yaml, beside copies of the shipped
// configs/bearings, configs/rigs and configs/runs, so that the includes of the shipped configs
// (bearing: ../bearings/skf6205.yaml, model: ../runs/cwru_131_outer_007.yaml) resolve and the
// fuzzer reaches the checks behind them.
//
// Speed (fuzz_yaml ran at ~200 inputs/s; what made it slow is in the report of issue 16): most of
// an input's time went to parsing it, once per loader, and to ASan's allocator under yaml-cpp's
// many small allocations. So:
//   * the text is first given to YamlMap::LoadString. Every loader begins with
//     YamlMap::LoadFile(path), which reads the file's bytes and hands them to the same LoadText
//     as LoadString does; a text that LoadString refuses is refused by every loader with that
//     message and nothing else happens in them. Such a text is not written or given to the
//     loaders again (it must still be refused with a message). One loader in kCrossCheckEvery
//     inputs still reads the refused file, and its message must be LoadString's;
//   * ASan's quarantine (freed memory held back to catch a use after free) is 32 MB instead of
//     256 MB: one input frees well under 1 MB, so a use after free within an input, or the next
//     few hundred, is still caught, and the allocator no longer walks through 256 MB of fresh
//     pages (page faults were a quarter of the time);
//   * ASan records no stack for each allocation (malloc_context_size=0; the default unwinds 30
//     frames into its stack depot on every malloc and free, a fifth of the time under yaml-cpp's
//     small allocations). Every error is still caught, with the stack where it happens; the
//     allocation's and free's stacks come back when a finding is rerun with
//     ASAN_OPTIONS=malloc_context_size=30, which scripts/fuzz.sh does for every finding.
//   ASAN_OPTIONS overrides both;
//   * EditDistance (the "did you mean" of every unknown key) stops once it exceeds the best
//     candidate and allocates nothing (it was a tenth of the time: fuzzed texts are mostly
//     unknown keys, and each loader suggests against all its keys).
#include <cstdlib>
#include <filesystem>

#include "workflows/batch_manifest.h"
#include "workflows/calibration_config.h"
#include "workflows/run_config.h"
#include "data/yaml_config.h"
#include "fuzz/fuzz_util.h"

extern "C" const char* __asan_default_options() { return "quarantine_size_mb=32:malloc_context_size=0"; }

namespace {

constexpr unsigned kCrossCheckEvery = 16;

const std::string& InputPath() {
  static const std::string path = bearingcal::FuzzDir() + "/input/config.yaml";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  const fs::path src = fs::path(BEARINGCAL_SOURCE_DIR) / "configs";
  const fs::path dir = bearingcal::FuzzDir();
  std::error_code ec;
  fs::create_directories(dir / "input", ec);
  for (const char* part : {"bearings", "rigs", "runs"}) {
    fs::create_directories(dir / part, ec);
    fs::copy(src / part, dir / part,
             fs::copy_options::overwrite_existing | fs::copy_options::recursive, ec);
    if (ec) {
      std::fprintf(stderr, "fuzz_yaml: cannot copy %s: %s\n", (src / part).c_str(),
                   ec.message().c_str());
      std::abort();
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bearingcal;
  return RunFuzzInput([&] {
    static unsigned count = 0;
    ++count;
    const std::string& path = InputPath();
    // The probe and the five loaders read one text, and the loaders' includes (the shipped run
    // config, bearing and rig) again and again: parsed once per input here. The scope frees the
    // trees before the input ends, so libFuzzer sees as many frees as mallocs and does not
    // start a leak check for it.
    YamlParseCacheScope parse_once;
    std::string error;
    {
      const std::string text(reinterpret_cast<const char*>(data), size);
      YamlMap probe;
      if (!YamlMap::LoadString(text, path, &probe, &error)) {
        if (error.empty()) std::abort();
        if (count % kCrossCheckEvery != 0) return;
        // The same bytes through a loader's file path: the same refusal.
        WriteFuzzFile("input/config.yaml", data, size);
        std::string again;
        BearingGeometry geometry;
        if (LoadBearingFile(path, &geometry, &again) || again != error) {
          std::fprintf(stderr, "fuzz_yaml: LoadString refused the text with\n%s\nbut "
                       "LoadBearingFile %s\n%s\n", error.c_str(),
                       again.empty() ? "accepted it" : "refused it with", again.c_str());
          std::abort();
        }
        return;
      }
    }
    WriteFuzzFile("input/config.yaml", data, size);
    const auto check = [&](bool ok) {
      if (!ok && error.empty()) std::abort();
      error.clear();
    };
    error.clear();
    BearingGeometry geometry;
    check(LoadBearingFile(path, &geometry, &error));
    RunConfig rig;
    check(LoadRigFile(path, &rig, &error));
    RunConfig run;
    check(LoadRunConfig(path, &run, &error));
    CalibrationConfig calibration;
    check(LoadCalibrationConfig(path, &calibration, &error));
    BatchManifest manifest;
    check(LoadBatchManifest(path, &manifest, &error));
  });
}
