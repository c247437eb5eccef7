// What a config file is, and whether it is valid, without running anything (`bearingcal check`):
// a bearing file names its balls, a rig file its shaft (neither names a bearing or a rig), a batch
// manifest its items, a model comparison its variants, a calibration config its model; anything
// else is read as a run config.
#ifndef BEARINGCAL_WORKFLOWS_CONFIG_CHECK_H_
#define BEARINGCAL_WORKFLOWS_CONFIG_CHECK_H_

#include <map>
#include <string>

namespace bearingcal {

enum class ConfigKind { kBearing, kRig, kBatchManifest, kComparison, kCalibration, kRun };

struct ConfigCheck {
  ConfigKind kind = ConfigKind::kRun;
  std::string name;                       // bearing or rig name (bearing, rig, run)
  int balls = 0;                          // bearing
  std::map<std::string, int> item_kinds;  // batch manifest: kind -> items
  int items = 0;                          // batch manifest: items; comparison: variants
  int free_parameters = 0, records = 0;   // calibration config
  bool twin = false;                      // calibration config: a twin section
  double rpm = 0;                         // run config
};

// Loads `path` by its kind with that kind's full validation; false with every problem found.
bool CheckConfigFile(const std::string& path, ConfigCheck* out, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_CONFIG_CHECK_H_
