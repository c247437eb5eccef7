// report.json of a calibration or a twin, from its typed results (docs/report.schema.json): the
// parameters with their uncertainty, the fit, the amplitude gap, the starts and the records; for
// a calibration job also the record override, the slip-jitter profile and the validation records,
// for a twin its truth and what was recovered. The one place the schema is made.
#ifndef BEARINGCAL_REPORTS_CALIBRATION_JSON_H_
#define BEARINGCAL_REPORTS_CALIBRATION_JSON_H_

#include <vector>

#include "calibrate/calibration.h"
#include "nlohmann/json.hpp"
#include "workflows/calibration_config.h"
#include "workflows/calibration_job.h"

namespace bearingcal {

// A record's gap attribution by mechanism (records[].gap_attribution; null if not computed):
// method, nominal and calibrated gap, each mechanism's share and its spread, the draws.
nlohmann::json GapAttributionJson(const GapAttribution& attribution);

// report.json of a calibration: parameters, fit, amplitude_gap, gap_rms_db, starts, records.
nlohmann::json CalibrationReportJson(const CalibrationConfig& config,
                                     const std::vector<CalibrationRecord>& records,
                                     const CalibrationResult& result);


// The whole report.json of `bearingcal calibrate`.
nlohmann::json CalibrationJobJson(const CalibrationJob& job);

// report.json of a calibration refused as inadequate (a record inconsistent with the model's
// defect, CalibrationJob::adequacy): status "inadequate", and per record its fundamental's
// prominence over the floor, the threshold and the reason. No fit, so no gap is reported.
nlohmann::json InadequacyJson(const CalibrationJob& job);

// The whole report.json of `bearingcal twin`.
nlohmann::json TwinJobJson(const TwinJob& job);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_CALIBRATION_JSON_H_
