#include "signal/quality.h"

#include <algorithm>
#include <cmath>

namespace bearingcal {

std::vector<SignalIssue> FindSignalIssues(const std::vector<double>& x, double fs_hz,
                                          const QualityOptions& o) {
  std::vector<SignalIssue> issues;
  const size_t n = x.size();
  if (n == 0) return issues;
  const size_t dropout_run = std::max<size_t>(
      static_cast<size_t>(std::max(1, o.min_run)),
      static_cast<size_t>(std::ceil(std::max(0.0, o.dropout_min_s) * std::max(0.0, fs_hz))));
  double peak = 0;
  for (double v : x) peak = std::max(peak, std::fabs(v));
  const double clip = o.clip_level * peak;
  const size_t clip_run = static_cast<size_t>(std::max(1, o.clip_min_run));
  // One pass for each rule; runs are maximal.
  for (size_t i = 0; i < n;) {
    size_t j = i + 1;
    while (j < n && x[j] == x[i]) ++j;
    if (j - i >= dropout_run) issues.push_back({"dropout", i, j});
    i = j;
  }
  if (peak > 0) {
    for (size_t i = 0; i < n;) {
      if (std::fabs(x[i]) < clip) {
        ++i;
        continue;
      }
      size_t j = i + 1;
      while (j < n && std::fabs(x[j]) >= clip) ++j;
      if (j - i >= clip_run) issues.push_back({"clipping", i, j});
      i = j;
    }
  }
  std::sort(issues.begin(), issues.end(),
            [](const SignalIssue& a, const SignalIssue& b) { return a.begin < b.begin; });
  return issues;
}

}  // namespace bearingcal
