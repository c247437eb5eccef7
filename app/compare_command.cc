#include "app/compare_command.h"

#include <cmath>

#include "app/commands.h"
#include "base/strings.h"
#include "data/file_util.h"
#include "reports/comparison_report.h"
#include "workflows/model_comparison.h"

namespace bearingcal {

int RunCompare(const CompareArgs& args, std::ostream& out, std::ostream& err) {
  if (args.config.empty()) return Fail(err, kExitBadInput, "compare: --config=FILE is required");
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "compare: --out_dir=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "compare: cannot write to --out_dir=" + QuotePath(args.out_dir) + ": " + problem);
  }
  Comparison comparison;
  std::string error;
  if (!LoadComparison(args.config, &comparison, &error)) return Fail(err, kExitBadInput, error);
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  const auto progress = [&](const VariantResult& r) {
    if (args.quiet) return;
    out << "compare: " << r.name << ": " << r.status;
    if (r.status == "converged" || r.status == "not_converged") {
      out << ", reduced chi2 " << Fixed(r.reduced_chi2, 1) << ", AIC " << Fixed(r.aic, 1)
          << ", fitted gap " << Fixed(r.fitted_gap_rms_db, 2) << " dB";
      if (std::isfinite(r.validation_gap_rms_db)) {
        out << ", out-of-sample gap " << Fixed(r.validation_gap_rms_db, 2) << " dB";
      }
    }
    out << " (" << Fixed(r.wall_s, 1) << " s)\n";
  };
  std::vector<VariantResult> results;
  if (!RunComparison(comparison, progress, &results, &error)) {
    return Fail(err, kExitBadInput, error);
  }
  const std::string json_path = args.out_dir + "/compare.json";
  const std::string md_path = args.out_dir + "/compare.md";
  if (!WriteFileAtomic(json_path, ComparisonJson(comparison, results).dump(2) + "\n", &error) ||
      !WriteFileAtomic(md_path, ComparisonMarkdown(comparison, results), &error)) {
    return Fail(err, kExitWriteFailure, error);
  }
  out << "wrote " << json_path << ", " << md_path << "\n";
  return kExitOk;
}

}  // namespace bearingcal
