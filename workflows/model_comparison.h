// Model comparison (`bearingcal compare`, issue 12): named variants of the model, each a
// calibration config (the paper's resonator; + the transfer path; + slip; + the EDM pit; ...),
// fitted on their records and judged side by side by cost, reduced χ², AIC and BIC, and first of
// all by the gap on the records they were not fitted to (each config's validation_records).
//
// A comparison file (YAML; paths relative to it):
//
//   variants:
//     - {name: resonator, config: calibrate_130_132_predict.yaml}
//     - {name: path+slip, config: calibrate_130_132_predict_path.yaml}
//
// Information criteria. The residuals are whitened by their measured σ, so −2 ln L = χ² + const
// for every variant fitted to the same records: AIC = χ² + 2k, BIC = χ² + k ln m, k the free
// parameters and m the residuals. They compare variants only on the same records and features
// (the report says when the variants' m differ); with a reduced χ² far above 1 their differences
// are not significant, and the out-of-sample gap is the figure to believe.
#ifndef BEARINGCAL_WORKFLOWS_MODEL_COMPARISON_H_
#define BEARINGCAL_WORKFLOWS_MODEL_COMPARISON_H_

#include <functional>
#include <string>
#include <vector>

namespace bearingcal {

struct ComparisonVariant {
  std::string name;    // letters, digits and . _ + - (a file name part)
  std::string config;  // absolute path of its calibration config
  std::string where;   // "FILE:LINE:COL" of its entry
};

struct Comparison {
  std::string path;
  std::vector<ComparisonVariant> variants;
};

// Reads and validates a comparison file: unknown keys, a missing name or config, a config that
// does not exist or does not load, duplicate names, fewer than two variants; every problem at once.
bool LoadComparison(const std::string& path, Comparison* comparison, std::string* error);

struct VariantResult {
  std::string name, config;
  // "converged", "not_converged", "inadequate" (a record inconsistent with the model's defect,
  // nothing fitted) or "failed" (the model could not be run as configured); message says why.
  std::string status, message;
  int free_parameters = 0, residuals = 0;
  double cost = 0, chi2 = 0, reduced_chi2 = 0, aic = 0, bic = 0;
  std::vector<std::string> at_bound;       // free parameters that ended at a bound
  std::vector<std::string> records;         // fitted
  std::vector<std::string> validation;      // predicted, not fitted
  double fitted_gap_rms_db = 0;             // RMS over the fitted records' calibrated gaps
  double validation_gap_rms_db = 0;         // over the validation lines; NaN without any
  double wall_s = 0;
};

// AIC = χ² + 2k and BIC = χ² + k ln m.
void InformationCriteria(double chi2, int k, int m, double* aic, double* bic);

// Fits every variant in turn (each on its config's threads); `progress` (may be empty) hears
// each result as it ends. False only for a variant whose config no longer loads.
bool RunComparison(const Comparison& comparison,
                   const std::function<void(const VariantResult&)>& progress,
                   std::vector<VariantResult>* results, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_MODEL_COMPARISON_H_
