#include "workflows/config_check.h"

#include "data/yaml_config.h"
#include "workflows/batch_manifest.h"
#include "workflows/calibration_config.h"
#include "workflows/model_comparison.h"
#include "workflows/run_config.h"

namespace bearingcal {

bool CheckConfigFile(const std::string& path, ConfigCheck* out, std::string* error) {
  YamlMap top;
  if (!YamlMap::LoadFile(path, &top, error)) return false;
  ConfigCheck c;
  if (top.Has("balls") && !top.Has("bearing")) {
    BearingGeometry g;
    if (!LoadBearingFile(path, &g, error)) return false;
    c.kind = ConfigKind::kBearing;
    c.name = g.name;
    c.balls = g.num_balls;
  } else if (top.Has("shaft") && !top.Has("rig")) {
    RunConfig rig;
    if (!LoadRigFile(path, &rig, error)) return false;
    c.kind = ConfigKind::kRig;
    c.name = rig.rig_name;
  } else if (top.Has("items")) {
    BatchManifest manifest;
    if (!LoadBatchManifest(path, &manifest, error)) return false;
    c.kind = ConfigKind::kBatchManifest;
    c.items = static_cast<int>(manifest.items.size());
    for (const BatchItem& item : manifest.items) ++c.item_kinds[item.kind];
  } else if (top.Has("variants")) {
    Comparison comparison;
    if (!LoadComparison(path, &comparison, error)) return false;
    c.kind = ConfigKind::kComparison;
    c.items = static_cast<int>(comparison.variants.size());
  } else if (top.Has("model")) {
    CalibrationConfig config;
    if (!LoadCalibrationConfig(path, &config, error)) return false;
    c.kind = ConfigKind::kCalibration;
    c.free_parameters = static_cast<int>(config.parameters.size());
    c.records = static_cast<int>(config.records.size());
    c.twin = config.twin.present;
  } else {
    RunConfig run;
    if (!LoadRunConfig(path, &run, error)) return false;
    c.kind = ConfigKind::kRun;
    c.name = run.setup.geometry.name;
    c.rpm = run.setup.shaft_rpm;
  }
  *out = c;
  return true;
}

}  // namespace bearingcal
