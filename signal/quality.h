// Signal quality: stretches of a record that are not vibration — dropouts (the acquisition held
// one value: a run of identical samples, usually zeros) and clipping (the signal sat at the
// converter's limit: consecutive samples at the record's extreme). Envelope features of such a
// stretch are wrong (a dropout removes impacts, clipping adds broadband harmonics), so the
// calibration leaves the segments that hold one out (calibrate/features.cc) and says so.
//
// Rules, for a record x[0 … N−1] at fs Hz:
//   dropout   a run of ≥ max(min_run, ⌈dropout_min_s·fs⌉) consecutive samples of the same value
//             (exact equality). A vibration record with any noise never repeats a value 24 times
//             (2 ms at 12 kHz); ADC quantisation of a quiet channel could, so the run is long.
//   clipping  a run of ≥ clip_min_run consecutive samples with |x| ≥ clip_level·max|x| (the
//             record's own extreme: a clipped record has many samples there; an unclipped one
//             reaches its peak at a single sample, since consecutive samples of a resonance
//             sampled at ≥ 4 points per period are never all within 0.1 % of the peak).
// Checked on every shared CWRU record: none has either (tests/quality_test.cc).
//
// Example:
//   std::vector<SignalIssue> issues = FindSignalIssues(x, 12000.0, QualityOptions());
//   for (const SignalIssue& s : issues) std::cout << s.kind << " at " << s.begin / 12000.0 << " s\n";
#ifndef BEARINGCAL_SIGNAL_QUALITY_H_
#define BEARINGCAL_SIGNAL_QUALITY_H_

#include <cstddef>
#include <string>
#include <vector>

namespace bearingcal {

struct QualityOptions {
  double dropout_min_s = 0.002;  // least duration of a run of one value
  int min_run = 8;               // and at least this many samples
  double clip_level = 0.999;     // fraction of max|x| that counts as "at the limit"
  int clip_min_run = 3;          // consecutive samples there
};

struct SignalIssue {
  std::string kind;        // "dropout" or "clipping"
  size_t begin = 0, end = 0;  // samples [begin, end)
};

// The issues of x, in order of their start. Non-finite samples are the readers' business (they
// refuse them) and are not looked for here.
std::vector<SignalIssue> FindSignalIssues(const std::vector<double>& x, double fs_hz,
                                          const QualityOptions& options);

}  // namespace bearingcal

#endif  // BEARINGCAL_SIGNAL_QUALITY_H_
