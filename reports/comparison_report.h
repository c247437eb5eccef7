// The report of a model comparison (workflows/model_comparison.h): compare.json (one entry per
// variant, in the comparison's order) and compare.md (a table ranked by the out-of-sample gap,
// then by AIC).
#ifndef BEARINGCAL_REPORTS_COMPARISON_REPORT_H_
#define BEARINGCAL_REPORTS_COMPARISON_REPORT_H_

#include <string>
#include <vector>

#include "nlohmann/json.hpp"
#include "workflows/model_comparison.h"

namespace bearingcal {

nlohmann::json ComparisonJson(const Comparison& comparison,
                              const std::vector<VariantResult>& results);

// The ranking: variants with an out-of-sample gap first, smallest first; then the others by AIC;
// variants that were not fitted (inadequate, failed) last. Indices into `results`.
std::vector<size_t> RankVariants(const std::vector<VariantResult>& results);

std::string ComparisonMarkdown(const Comparison& comparison,
                               const std::vector<VariantResult>& results);

}  // namespace bearingcal

#endif  // BEARINGCAL_REPORTS_COMPARISON_REPORT_H_
