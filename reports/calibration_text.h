// The terminal renderings of a calibration and a twin (what `bearingcal calibrate` and `twin`
// print unless --quiet): the fit and its parameter table, uncertainty warnings, the amplitude gap
// per record and harmonic; the slip-jitter profile points, the validation records, the twin's
// truth against what was recovered.
#ifndef BEARINGCAL_REPORTS_CALIBRATION_TEXT_H_
#define BEARINGCAL_REPORTS_CALIBRATION_TEXT_H_

#include <string>

#include "calibrate/calibration.h"
#include "workflows/calibration_job.h"

namespace bearingcal {

// The fit, the parameters with standard errors and 95 % intervals, chi², warnings, directions
// not determined, strong correlations, and the measured/nominal/calibrated line levels.
std::string CalibrationResultText(const CalibrationResult& result);

// One line: the record's gap, nominal → each mechanism's share ± its spread → calibrated; empty
// without an attribution.
std::string GapExplainedText(const GapAttribution& attribution);

// One line per slip-jitter point: "slip jitter J rad: cost C, gap RMS G dB".
std::string JitterPointText(const SlipJitterPoint& point);

// The validation records' gaps, nominal and predicted (empty without validation records).
std::string ValidationText(const CalibrationJob& job);

// The whole job's cost when it ran more than one fit: "job: N fits, W s (phases ...); stages
// summed over the fits: ..." (empty for a job of one fit, whose figures the fit line gives).
std::string JobTimingText(const JobTiming& timing);

// The twin's conditions and its table of true, recovered, standard error, error % and whether
// the truth is inside the 95 % interval.
std::string TwinText(const TwinJob& job);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_CALIBRATION_TEXT_H_
