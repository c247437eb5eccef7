// The calibration's feature arithmetic (calibrate/features.cc), exposed so that it can be tested on
// its own: the same code builds the measured and the simulated features, so a symmetric bug (a
// wrong harmonic, bin or level) cancels in every twin fit and only a test against closed forms
// catches it (tests/features_test.cc).
//
// The public entry points are FeatureOptions, MeasuredFeatures, MeasureFeatures and
// SimulatedFeatures; the namespace `features` holds the steps they are made of. Definitions and the
// explicit instantiations for double and Jet are in features.cc.
#ifndef BEARINGCAL_CALIBRATE_FEATURES_H_
#define BEARINGCAL_CALIBRATE_FEATURES_H_

#include <string>
#include <vector>

#include "ceres/jet_fwd.h"
#include "data/recording.h"
#include "model/scalar.h"
#include "signal/band_selection.h"
#include "signal/envelope.h"

namespace bearingcal {

struct FeatureOptions {
  std::string family = "bpfo";  // "bpfo", "bpfi", "bsf2"
  int harmonics = 5;            // K
  std::string band = "protrugram";  // "protrugram", "kurtogram" or "LO:HI"
  double segment_s = 1.0;
  int shape_bands = 8;          // J; 0: no shape residuals
  double line_half_width_bins = 2.0;
  double floor_db = 0.25;
  double slip_tolerance = 0.02;
  // The record's spectrum around the demodulation band (docs/model.md §12.1): the power of the
  // signal itself (Hann periodogram of each segment) in L = psd_bands equal bands across
  // [psd_lo_hz, psd_hi_hz], in dB about their mean. It is what pins the transfer path's mode
  // frequencies and damping; 0: none.
  int psd_bands = 0;
  double psd_lo_hz = 0, psd_hi_hz = 0;
  // The adequacy rule (CheckAdequacy): the family's fundamental must stand this far above the
  // SES floor under it for the model's defect to apply to the record; 0 turns the rule off.
  double min_line_prominence_db = 10.0;
  // Realisations of the model's random processes (cage-speed wander, slip jitter) whose features
  // are averaged, R: the measured features are a mean over S segments, each its own realisation,
  // so one model realisation carries its own offset into the fit (a bias when it is the same at
  // every evaluation). σ² = s²(1/S + 1/R). 1: one realisation (σ² = s²(1 + 1/S)).
  int realisations = 1;
  bool IsValid(std::string* error) const;
};

// Features of one measured record.
struct MeasuredFeatures {
  std::string record;
  std::string source, sha256;  // the file and its SHA-256
  double fs_hz = 0, rpm = 0;
  BandSelection band;
  EnvelopeOptions envelope;       // the frozen band and options, for measured and simulated
  int segment_samples = 0;
  int segments = 0;
  double nominal_fault_hz = 0;    // the family's fundamental from the geometry at rpm
  double tracked_fault_hz = 0;    // as found on the record
  std::vector<double> line_db, line_sigma_db;    // K
  std::vector<double> shape_db, shape_sigma_db;  // J
  std::vector<double> shape_edges_hz;            // 2J: lo, hi of each sub-band
  std::vector<double> psd_db, psd_sigma_db;      // L: the spectrum's band levels about their mean
  std::vector<double> psd_edges_hz;              // 2L
  // The mean absolute band power of the spectrum's bands over the segments ((m/s²)² per band):
  // the unit of the psd_background parameter (a white measurement background added to the
  // simulated bands, as a fraction of this).
  double psd_mean_power = 0;
  // Mean SES floor power under each feature's line window: added to the simulated (noise-free)
  // powers, so that measured and simulated features both read line + floor.
  std::vector<double> floor_power;               // K + J (the spectrum's levels have none)
  // The SES of the band averaged over the segments (amplitudes, (m/s²)²), bins up to the
  // envelope's max_frequency_hz: what the report plots against the simulated ones.
  std::vector<double> ses_frequency_hz, ses_mean;
  // Every segment's features (S × (K + J + L)), for the segment bootstrap.
  std::vector<std::vector<double>> segment_features;
  // Segments left out because they hold a dropout or clipping (signal/quality.h): the band, the
  // tracked fundamental and every feature are taken on the others. `segments` counts the kept.
  struct RejectedSegment {
    int index = 0;             // 0-based, of segments_total
    double start_s = 0, end_s = 0;
    std::string reason;        // "dropout at 3.2010–3.2510 s", …
  };
  int segments_total = 0;
  std::vector<RejectedSegment> rejected_segments;
  // The duration of the whole record in its file, s, when only its start was read (0: unknown).
  double record_total_s = 0;
};

// Analyses a measured record (samples converted to m/s²). `fault_hz` is the family's nominal
// fundamental at the record's speed. Fails with a message if the record is shorter than two
// segments, the band cannot be chosen, or the family's lines are not found on the record.
bool MeasureFeatures(const Recording& recording, double fault_hz, const FeatureOptions& options,
                     MeasuredFeatures* out, std::string* error);

// Whether the model's defect applies to a record (docs/model.md §12.3): a local defect of the
// model's kind makes the family's fundamental stand clear of the SES floor in the band. A record
// whose fundamental does not (CWRU 198: the benchmark's "partly diagnosable") is inconsistent
// with the model's defect, and a fit to it would report a gap no parameter explains.
struct Adequacy {
  bool adequate = true;
  double prominence_db = 0;  // line_db[0] − Db(floor_power[0]): the fundamental over its floor
  std::string reason;        // why not, in words, when not adequate
};
Adequacy CheckAdequacy(const MeasuredFeatures& m, const FeatureOptions& options);

// The features (line levels, then shape, then the spectrum's band levels) of a simulated segment `x` (m/s², the record's rate)
// whose fault fundamental is `fault_hz`, in the frozen band of `m`. T = double or Jet (model/scalar.h).
// `psd_background`: a white background added to each simulated spectrum band before its level is
// taken, as a fraction of m.psd_mean_power (the psd_background parameter; 0: none). The measured
// bands hold the record's background (other machinery, the sensor's noise); the model's do not,
// and without it a background flattens the measured humps against the model's.
template <typename T>
bool SimulatedFeatures(const std::vector<T>& x, const MeasuredFeatures& m,
                       const FeatureOptions& options, double fault_hz, std::vector<T>* features,
                       std::string* error, const T& psd_background = T(0.0));

namespace features {

// (m/s²)²: added before log10 so that an empty band reads a finite level.
inline constexpr double kTinyPower = 1e-30;

// 10 log10(power + kTinyPower): a level in dB re 1 (m/s²)².
template <typename T>
T Db(const T& power);

// Power of the main lobe of the line at `hz` in `ses`: Σ a_k² over the bins k ≥ 1 with
// |k δ − hz| ≤ half_width_bins·δ (δ = ses.resolution_hz), within the spectrum. A line of
// amplitude b on a bin of a Hann-windowed SES reads 1.5 b² (bins k, k ± 1 at b, b/2, b/2).
template <typename T>
T LinePower(const EnvelopeSpectrum<T>& ses, double hz, double half_width_bins);

// The SES floor near `hz`, as the power a line window of (2⌊w⌋ + 1) bins holds there: the median
// (the upper one of an even count) of a_k² over the bins within max(8, ⌈10 Hz/δ⌉) of the bin
// nearest `hz`, leaving out those within ⌈w⌉ + 1 of it, times 2⌊w⌋ + 1. 0 if no bin is left.
double FloorPower(const EnvelopeSpectrum<double>& ses, double hz, double half_width_bins);

// Raw powers of one segment `x`: P_n = LinePower at n·fault_hz, n = 1 … options.harmonics, in the
// SES of `envelope`; then, for each sub-band (shape_edges_hz: lo, hi, lo, hi, …), the
// fundamental's LinePower in the SES of that sub-band (max_frequency_hz = min(fs/2, 2 fault_hz)).
// With `floors` (T = double only), also FloorPower under each. False with the envelope's message.
template <typename T>
bool SegmentPowers(const std::vector<T>& x, double fs_hz, const EnvelopeOptions& envelope,
                   const std::vector<double>& shape_edges_hz, const FeatureOptions& options,
                   double fault_hz, std::vector<T>* powers, std::vector<double>* floors,
                   std::string* error);

// Features from powers: Db(p_i + floor_i) for every i, then the entries from index K on (the
// shape levels) minus their mean. `floor` must be as long as `p`.
template <typename T>
std::vector<T> PowersToFeatures(const std::vector<T>& p, const std::vector<double>& floor, int K);

// The power of x (Hann-windowed periodogram, Σ |X_k|² over the bins of each band) in each band
// of `edges_hz` (lo, hi, lo, hi, …; bin k at k fs/n belongs to [lo, hi)). T = double or Jet.
template <typename T>
std::vector<T> SpectrumBandPowers(const std::vector<T>& x, double fs_hz,
                                  const std::vector<double>& edges_hz);

// Db of each power, minus their mean: a shape in dB.
template <typename T>
std::vector<T> CenteredDb(const std::vector<T>& powers);

// The fundamental f in nominal_hz·[1 − slip, 1 + slip] (steps of δ/(4 harmonics)) that maximises
// Σ_{n=1…harmonics} a(n f), a interpolated linearly between bins.
double TrackFundamental(const EnvelopeSpectrum<double>& ses, double nominal_hz, int harmonics,
                        double slip);

extern template double Db<double>(const double&);
extern template Jet Db<Jet>(const Jet&);
extern template Jet4 Db<Jet4>(const Jet4&);
extern template Jet6 Db<Jet6>(const Jet6&);
extern template double LinePower<double>(const EnvelopeSpectrum<double>&, double, double);
extern template Jet LinePower<Jet>(
    const EnvelopeSpectrum<Jet>&, double, double);
extern template Jet4 LinePower<Jet4>(
    const EnvelopeSpectrum<Jet4>&, double, double);
extern template Jet6 LinePower<Jet6>(
    const EnvelopeSpectrum<Jet6>&, double, double);
extern template bool SegmentPowers<double>(const std::vector<double>&, double,
                                           const EnvelopeOptions&, const std::vector<double>&,
                                           const FeatureOptions&, double, std::vector<double>*,
                                           std::vector<double>*, std::string*);
extern template bool SegmentPowers<Jet>(
    const std::vector<Jet>&, double, const EnvelopeOptions&,
    const std::vector<double>&, const FeatureOptions&, double,
    std::vector<Jet>*, std::vector<double>*, std::string*);
extern template bool SegmentPowers<Jet4>(
    const std::vector<Jet4>&, double, const EnvelopeOptions&,
    const std::vector<double>&, const FeatureOptions&, double,
    std::vector<Jet4>*, std::vector<double>*, std::string*);
extern template bool SegmentPowers<Jet6>(
    const std::vector<Jet6>&, double, const EnvelopeOptions&,
    const std::vector<double>&, const FeatureOptions&, double,
    std::vector<Jet6>*, std::vector<double>*, std::string*);
extern template std::vector<double> SpectrumBandPowers<double>(const std::vector<double>&, double,
                                                               const std::vector<double>&);
extern template std::vector<Jet> SpectrumBandPowers<Jet>(const std::vector<Jet>&, double,
                                                         const std::vector<double>&);
extern template std::vector<Jet4> SpectrumBandPowers<Jet4>(const std::vector<Jet4>&, double,
                                                         const std::vector<double>&);
extern template std::vector<Jet6> SpectrumBandPowers<Jet6>(const std::vector<Jet6>&, double,
                                                         const std::vector<double>&);
extern template std::vector<double> CenteredDb<double>(const std::vector<double>&);
extern template std::vector<Jet> CenteredDb<Jet>(const std::vector<Jet>&);
extern template std::vector<Jet4> CenteredDb<Jet4>(const std::vector<Jet4>&);
extern template std::vector<Jet6> CenteredDb<Jet6>(const std::vector<Jet6>&);
extern template std::vector<double> PowersToFeatures<double>(const std::vector<double>&,
                                                             const std::vector<double>&, int);
extern template std::vector<Jet> PowersToFeatures<Jet>(
    const std::vector<Jet>&, const std::vector<double>&, int);
extern template std::vector<Jet4> PowersToFeatures<Jet4>(
    const std::vector<Jet4>&, const std::vector<double>&, int);
extern template std::vector<Jet6> PowersToFeatures<Jet6>(
    const std::vector<Jet6>&, const std::vector<double>&, int);

}  // namespace features
}  // namespace bearingcal

#endif  // BEARINGCAL_CALIBRATE_FEATURES_H_
