// `bearingcal calibrate`, `twin`, `report` and `check`: the subcommands over the calibration
// workflow (workflows/calibration_config.h has the config and its keys).
#ifndef BEARINGCAL_APP_CALIBRATE_COMMAND_H_
#define BEARINGCAL_APP_CALIBRATE_COMMAND_H_

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "workflows/calibration_config.h"
#include "calibrate/calibration.h"
#include "nlohmann/json.hpp"

namespace bearingcal {

struct CalibrateArgs {
  std::string config, out_dir;
  bool quiet = false;
  // calibrate only: fit this recording instead of the config's records (channel: the config's
  // first record's unless given; its radial_load_n is kept). The report names the override.
  std::string record, channel;
  // Threads of the fit, overriding calibration.threads (0: the config's); no number depends on
  // it. `batch` passes its share of the cores to each item this way.
  int threads = 0;
};

// Exit codes as app/commands.h, plus kExitNotConverged (5) when the fit ends without converging.
inline constexpr int kExitNotConverged = 5;
// A record is inconsistent with the model's defect (the adequacy rule): report.json says which
// and why, with status "inadequate", and nothing is fitted.
inline constexpr int kExitInadequate = 8;
int RunCalibrate(const CalibrateArgs& args, std::ostream& out, std::ostream& err);
int RunTwin(const CalibrateArgs& args, std::ostream& out, std::ostream& err);

// `bearingcal report --in=DIR/report.json --out_dir=DIR`: report.md and report.html from the
// JSON alone.
struct ReportArgs {
  std::string in, out_dir;
};
int RunReport(const ReportArgs& args, std::ostream& out, std::ostream& err);

// `bearingcal check --config=FILE`: validates a run config, a calibration config (one with a
// top-level `model:`), a bearing or rig file, or a batch manifest (top-level `items:`) without
// simulating anything: every problem with file, line and key.
int RunCheck(const std::string& config, std::ostream& out, std::ostream& err);

}  // namespace bearingcal

#endif  // BEARINGCAL_APP_CALIBRATE_COMMAND_H_
