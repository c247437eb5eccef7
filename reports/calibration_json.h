// report.json of a calibration or a twin, from its typed results (docs/report.schema.json): the
// parameters with their uncertainty, the fit, the amplitude gap, the starts and the records.
// app/calibrate_command.cc adds the run's own fields (the slip-jitter profile, validation
// records, the twin's truth) before writing it.
#ifndef BEARINGCAL_REPORTS_CALIBRATION_JSON_H_
#define BEARINGCAL_REPORTS_CALIBRATION_JSON_H_

#include <vector>

#include "calibrate/calibration.h"
#include "nlohmann/json.hpp"
#include "workflows/calibration_config.h"

namespace bearingcal {

// report.json of a calibration: parameters, fit, amplitude_gap, gap_rms_db, starts, records.
nlohmann::json CalibrationReportJson(const CalibrationConfig& config,
                                     const std::vector<CalibrationRecord>& records,
                                     const CalibrationResult& result);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_CALIBRATION_JSON_H_
