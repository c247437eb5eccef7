// One evaluation of the calibration residual ("res"), its Jacobian ("jac") or neither ("none") on
// the first record of a calibration config, for instruction counts with callgrind, which are
// repeatable where wall-clock times on a shared machine are not:
//   scripts/count_calibration_instructions.sh configs/calibrations/calibrate_131_six.yaml
// The cost of an evaluation is the count of its mode minus that of "none" (reading the record,
// choosing the band, measuring its features).
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "workflows/calibration_config.h"
using namespace bearingcal;  // NOLINT: a one-function tool

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: evaluate_once CALIBRATION_CONFIG none|res|jac\n");
    return 2;
  }
  CalibrationConfig c;
  std::string e;
  ReadOptions ro;
  Recording rec;
  CalibrationRecord r;
  if (!LoadCalibrationConfig(argv[1], &c, &e) || c.records.empty() ||
      !ReadRecording(c.records[0].path, ro, &rec, &e) ||
      !PrepareRecord(rec, c.model.setup, c.model.params, c.model.simulation, c.features, &r, &e)) {
    std::fprintf(stderr, "evaluate_once: %s\n", e.empty() ? "the config has no records" : e.c_str());
    return 2;
  }
  const double band_centre = 0.5 * (r.features.band.lo_hz + r.features.band.hi_hz);
  std::vector<FreeParameter> free;
  std::vector<double> at;
  for (const ParameterSpec& p : c.parameters) {
    FreeParameter fp;
    const double initial = p.has_initial ? p.initial : std::clamp(band_centre, p.lower, p.upper);
    if (!MakeFreeParameter(p.name, initial, p.lower, p.upper, p.where, &fp, &e)) {
      std::fprintf(stderr, "evaluate_once: %s\n", e.c_str());
      return 2;
    }
    free.push_back(fp);
    at.push_back(fp.initial);
  }
  std::vector<double> res, jac;
  const std::string mode = argv[2];
  if (mode != "none" && mode != "res" && mode != "jac") {
    std::fprintf(stderr, "evaluate_once: mode must be none, res or jac\n");
    return 2;
  }
  if (mode != "none" &&
      !EvaluateRecord(r, free, c.features, at, &res, mode == "jac" ? &jac : nullptr, &e)) {
    std::fprintf(stderr, "evaluate_once: %s\n", e.c_str());
    return 3;
  }
  return 0;
}
