#include "workflows/model_comparison.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "base/error.h"
#include "data/yaml_config.h"
#include "workflows/calibration_config.h"
#include "workflows/calibration_job.h"

namespace bearingcal {
namespace {

bool VariantName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-' &&
        c != '+') {
      return false;
    }
  }
  return true;
}

VariantResult Evaluate(const ComparisonVariant& v, const CalibrationConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  VariantResult r;
  r.name = v.name;
  r.config = v.config;
  for (const RecordSpec& s : config.records) r.records.push_back(s.path);
  for (const RecordSpec& s : config.validation_records) r.validation.push_back(s.path);
  r.validation_gap_rms_db = std::numeric_limits<double>::quiet_NaN();
  CalibrationJob job;
  JobFailure failure;
  const bool ok = PrepareCalibrationJob(config, {}, &job, &failure) &&
                  RunCalibrationJob(&job, nullptr, &failure);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!ok) {
    r.status = failure.kind == JobFailure::Kind::kInadequate ? "inadequate" : "failed";
    r.message = failure.message;
    return r;
  }
  const CalibrationResult& c = job.result;
  r.status = c.converged ? "converged" : "not_converged";
  r.message = c.termination;
  r.free_parameters = static_cast<int>(c.parameters.size());
  r.residuals = c.uncertainty.m;
  r.cost = c.cost_final;
  r.chi2 = c.uncertainty.chi2;
  r.reduced_chi2 = c.uncertainty.reduced_chi2;
  InformationCriteria(r.chi2, r.free_parameters, r.residuals, &r.aic, &r.bic);
  for (const ParameterEstimate& e : c.parameters) {
    if (e.at_bound) r.at_bound.push_back(e.spec.name);
  }
  double sum = 0;
  for (const RecordFit& f : c.records) sum += f.gap_rms_calibrated_db * f.gap_rms_calibrated_db;
  r.fitted_gap_rms_db = c.records.empty() ? 0.0 : std::sqrt(sum / c.records.size());
  if (!job.validation_fits.empty()) r.validation_gap_rms_db = job.validation_gap_rms_predicted_db;
  return r;
}

}  // namespace

void InformationCriteria(double chi2, int k, int m, double* aic, double* bic) {
  *aic = chi2 + 2.0 * k;
  *bic = chi2 + k * std::log(static_cast<double>(std::max(m, 1)));
}

bool LoadComparison(const std::string& path, Comparison* out, std::string* error) {
  YamlMap top;
  if (!YamlMap::LoadFile(path, &top, error)) return false;
  ConfigErrors errors;
  Comparison c;
  c.path = path;
  std::vector<YamlMap> entries;
  std::set<std::string> names;
  if (top.GetMapList("variants", &entries, &errors, true) && entries.size() < 2) {
    errors.Add(top.Where("variants") + ": a comparison needs at least two variants (got " +
               std::to_string(entries.size()) + ")");
  }
  for (YamlMap& e : entries) {
    ComparisonVariant v;
    v.where = e.Where("");
    e.Get("name", &v.name, &errors, true, "the variant's name, e.g. name: path+slip");
    if (e.GetPath("config", &v.config, &errors, true)) {
      CalibrationConfig config;
      std::string why;
      if (!LoadCalibrationConfig(v.config, &config, &why)) {
        errors.Add(e.Where("config") + ": variant '" + v.name + "': " + why);
      }
    }
    e.CheckUnknownKeys(&errors);
    if (!v.name.empty() && !VariantName(v.name)) {
      errors.Add(e.Where("name") + ": variant name '" + v.name +
                 "' must be 1-64 letters, digits, '.', '_', '+' or '-'");
    } else if (!v.name.empty() && !names.insert(v.name).second) {
      errors.Add(e.Where("name") + ": variant name '" + v.name + "' is used twice");
    }
    c.variants.push_back(v);
  }
  top.CheckUnknownKeys(&errors);
  if (!errors.empty()) return Fail(error, errors.ToString());
  *out = c;
  return true;
}

bool RunComparison(const Comparison& comparison,
                   const std::function<void(const VariantResult&)>& progress,
                   std::vector<VariantResult>* results, std::string* error) {
  results->clear();
  for (const ComparisonVariant& v : comparison.variants) {
    CalibrationConfig config;
    if (!LoadCalibrationConfig(v.config, &config, error)) return false;
    results->push_back(Evaluate(v, config));
    if (progress) progress(results->back());
  }
  return true;
}

}  // namespace bearingcal
