// `bearingcal frequencies`: the fault frequencies of a bearing at a speed.
#include "app/commands.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "data/file_util.h"
#include "model/bearing.h"
#include "nlohmann/json.hpp"
#include "reports/run_json.h"
#include "workflows/run_config.h"

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {

using nlohmann::json;

int RunFrequencies(const FrequenciesArgs& args, std::ostream& out, std::ostream& err) {
  if (args.bearing.empty()) {
    return Fail(err, kExitBadInput,
                "frequencies: --bearing=FILE is required (e.g. "
                "--bearing=configs/bearings/skf6205.yaml)");
  }
  if (!(args.rpm > 0.0) || !std::isfinite(args.rpm) || args.rpm > 1e5) {
    std::ostringstream m;
    m << "frequencies: --rpm must be a positive shaft speed below 100000 rpm (got " << args.rpm
      << ")";
    return Fail(err, kExitBadInput, m.str());
  }
  BearingGeometry g;
  std::string error;
  if (!LoadBearingFile(args.bearing, &g, &error)) return Fail(err, kExitBadInput, error);
  if (!args.json.empty() && !ParentWritable(args.json, &error)) {
    return Fail(err, kExitWriteFailure, error);
  }
  const FaultFrequencies f = ComputeFaultFrequencies(g, args.rpm);
  const double fr = args.rpm / 60.0;
  out << g.name << " at " << args.rpm << " rpm (shaft " << std::fixed << std::setprecision(3) << fr
      << " Hz)\n";
  out << "  frequency       Hz   x shaft\n";
  auto row = [&](const char* name, double hz) {
    out << "  " << std::left << std::setw(6) << name << std::right << std::setw(14)
        << std::setprecision(3) << hz << std::setw(10) << std::setprecision(5) << hz / fr << "\n";
  };
  row("BPFO", f.bpfo_hz);
  row("BPFI", f.bpfi_hz);
  row("BSF", f.bsf_hz);
  row("2xBSF", 2.0 * f.bsf_hz);
  row("FTF", f.ftf_hz);
  if (!args.json.empty()) {
    json j = FrequenciesJson(f);
    j["bearing"] = g.name;
    j["rpm"] = args.rpm;
    j["shaft_hz"] = fr;
    j["tool_version"] = BEARINGCAL_VERSION;
    if (!WriteFileAtomic(args.json, j.dump(2) + "\n", &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
  }
  return kExitOk;
}

}  // namespace bearingcal
