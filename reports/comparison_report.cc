#include "reports/comparison_report.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <sstream>

#include "base/strings.h"

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {
namespace {

using nlohmann::json;

bool Fitted(const VariantResult& r) {
  return r.status == "converged" || r.status == "not_converged";
}

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Cell(double v, int digits) { return std::isfinite(v) ? Fixed(v, digits) : "–"; }

}  // namespace

std::vector<size_t> RankVariants(const std::vector<VariantResult>& results) {
  std::vector<size_t> order(results.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto key = [&](size_t i) {
    const VariantResult& r = results[i];
    const int group = !Fitted(r) ? 2 : std::isfinite(r.validation_gap_rms_db) ? 0 : 1;
    return std::make_tuple(group, group == 0 ? r.validation_gap_rms_db : r.aic, i);
  };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
  return order;
}

json ComparisonJson(const Comparison& comparison, const std::vector<VariantResult>& results) {
  json variants = json::array();
  std::set<int> residual_counts;
  for (const VariantResult& r : results) {
    if (Fitted(r)) residual_counts.insert(r.residuals);
    variants.push_back({{"name", r.name},
                        {"config", r.config},
                        {"status", r.status},
                        {"message", r.message},
                        {"records", r.records},
                        {"validation_records", r.validation},
                        {"free_parameters", r.free_parameters},
                        {"residuals", r.residuals},
                        {"cost", r.cost},
                        {"chi2", r.chi2},
                        {"reduced_chi2", Number(r.reduced_chi2)},
                        {"aic", r.aic},
                        {"bic", r.bic},
                        {"at_bound", r.at_bound},
                        {"fitted_gap_rms_db", r.fitted_gap_rms_db},
                        {"validation_gap_rms_db", Number(r.validation_gap_rms_db)},
                        {"wall_s", r.wall_s}});
  }
  json ranking = json::array();
  for (size_t i : RankVariants(results)) ranking.push_back(results[i].name);
  // Ordered attribution: each variant against the one before it in the file.
  json steps = json::array();
  for (size_t i = 1; i < results.size(); ++i) {
    const VariantResult &a = results[i - 1], &b = results[i];
    if (!Fitted(a) || !Fitted(b)) continue;
    steps.push_back({{"from", a.name},
                     {"to", b.name},
                     {"fitted_gap_change_db", b.fitted_gap_rms_db - a.fitted_gap_rms_db},
                     {"validation_gap_change_db",
                      Number(b.validation_gap_rms_db - a.validation_gap_rms_db)}});
  }
  return {{"tool_version", BEARINGCAL_VERSION},
          {"comparison", comparison.path},
          {"variants", variants},
          {"ranking", ranking},
          {"steps", steps},
          {"same_residuals", residual_counts.size() <= 1}};
}

std::string ComparisonMarkdown(const Comparison& comparison,
                               const std::vector<VariantResult>& results) {
  std::ostringstream s;
  s << "# Model comparison\n\n"
    << "`" << comparison.path << "`: " << results.size()
    << " variants, ranked by the gap on the records they were not fitted to (RMS over the "
       "validation records' SES lines, dB), then by AIC. AIC = χ² + 2k, BIC = χ² + k ln m on "
       "the whitened residuals.\n\n"
    << "| rank | variant | status | k | m | χ² | reduced χ² | AIC | BIC | fitted gap dB | "
       "out-of-sample gap dB | at a bound | wall s |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int rank = 0;
  std::set<int> residual_counts;
  for (size_t i : RankVariants(results)) {
    const VariantResult& r = results[i];
    ++rank;
    if (!Fitted(r)) {
      s << "| " << rank << " | " << r.name << " | " << r.status << " | | | | | | | | | | "
        << Fixed(r.wall_s, 1) << " |\n";
      continue;
    }
    residual_counts.insert(r.residuals);
    s << "| " << rank << " | " << r.name << " | " << r.status << " | " << r.free_parameters
      << " | " << r.residuals << " | " << Cell(r.chi2, 1) << " | " << Cell(r.reduced_chi2, 2)
      << " | " << Cell(r.aic, 1) << " | " << Cell(r.bic, 1) << " | "
      << Cell(r.fitted_gap_rms_db, 2) << " | " << Cell(r.validation_gap_rms_db, 2) << " | "
      << (r.at_bound.empty() ? "none" : Join(r.at_bound, ", ")) << " | " << Fixed(r.wall_s, 1)
      << " |\n";
  }
  s << "\n";
  bool header = false;
  for (size_t i = 1; i < results.size(); ++i) {
    const VariantResult &a = results[i - 1], &b = results[i];
    if (!Fitted(a) || !Fitted(b)) continue;
    if (!header) {
      s << "Step by step, in the file's order (an ordered attribution of the gap when each variant "
           "adds one mechanism to the one before it):\n\n";
      header = true;
    }
    s << "- " << a.name << " → " << b.name << ": fitted gap "
      << Cell(b.fitted_gap_rms_db - a.fitted_gap_rms_db, 2) << " dB, out-of-sample gap "
      << Cell(b.validation_gap_rms_db - a.validation_gap_rms_db, 2) << " dB\n";
  }
  if (header) s << "\n";
  if (residual_counts.size() > 1) {
    s << "The variants have different numbers of residuals (different records or features): "
         "their χ², AIC and BIC do not compare; the out-of-sample gap does.\n\n";
  }
  for (const VariantResult& r : results) {
    if (!Fitted(r)) s << "- " << r.name << " (" << r.status << "): " << r.message << "\n";
  }
  return s.str();
}

}  // namespace bearingcal
