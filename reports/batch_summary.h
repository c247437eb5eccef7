// The summary of a batch (`bearingcal batch` and `bearingcal summary`): one row per manifest item
// read back from its folder (item.json, and report.json of a calibration or twin), and
// summary.csv and summary.md made from the rows.
#ifndef BEARINGCAL_REPORTS_BATCH_SUMMARY_H_
#define BEARINGCAL_REPORTS_BATCH_SUMMARY_H_

#include <string>
#include <utility>
#include <vector>

#include "nlohmann/json.hpp"
#include "workflows/batch_manifest.h"

namespace bearingcal {

struct SummaryRow {
  std::string item, kind, status = "pending", exit_code, record, result, gap_before, gap_after,
                                  wall_s, error;
  // name -> value, ci95_low, ci95_high (free parameters of a calibration or twin)
  std::vector<std::pair<std::string, std::vector<std::string>>> parameters;
};

// The row of `item` from out_dir/<name>/ (status "pending" when the item has no folder yet).
SummaryRow ReadRow(const BatchItem& item, const std::string& out_dir);

// out_dir/<stem>.csv and out_dir/<stem>.md for `rows`, written atomically.
bool WriteSummary(const std::vector<SummaryRow>& rows, const std::string& manifest,
                  const std::string& out_dir, const std::string& stem, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_BATCH_SUMMARY_H_
