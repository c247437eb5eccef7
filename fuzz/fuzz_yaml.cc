// libFuzzer target: every YAML config loader on arbitrary text: a bearing file, a run config,
// a calibration config and a batch manifest (data/yaml_config.h, app/config_loader.h,
// app/calibrate_command.h, app/batch.h). The shipped bearing and rig files are copied beside the
// input so that includes can resolve and the fuzzer reaches the checks behind them. Each loader
// must accept or refuse with a message; none may crash, throw, hang or leak.
#include <cstdlib>
#include <filesystem>

#include "app/batch.h"
#include "app/calibrate_command.h"
#include "app/config_loader.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  const fs::path src = fs::path(BEARINGCAL_SOURCE_DIR) / "configs";
  const fs::path dir = bearingcal::FuzzDir();
  std::error_code ec;
  fs::create_directories(dir / "bearings", ec);
  fs::create_directories(dir / "rigs", ec);
  fs::copy_file(src / "bearings/skf6205.yaml", dir / "bearings/skf6205.yaml",
                fs::copy_options::overwrite_existing, ec);
  fs::copy_file(src / "rigs/sawalhi_3k3.yaml", dir / "rigs/sawalhi_3k3.yaml",
                fs::copy_options::overwrite_existing, ec);
  fs::copy_file(src / "runs/cwru_131_outer_007.yaml", dir / "model.yaml",
                fs::copy_options::overwrite_existing, ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bearingcal;
  const std::string path = WriteFuzzFile("runs.yaml", data, size);
  std::string error;
  const auto check = [&](bool ok) {
    if (!ok && error.empty()) std::abort();
    error.clear();
  };
  BearingGeometry geometry;
  check(LoadBearingFile(path, &geometry, &error));
  RunConfig run;
  check(LoadRunConfig(path, &run, &error));
  CalibrationConfig calibration;
  check(LoadCalibrationConfig(path, &calibration, &error));
  BatchManifest manifest;
  check(LoadBatchManifest(path, &manifest, &error));
  return 0;
}
