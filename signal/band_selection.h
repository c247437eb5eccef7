// Choice of the demodulation band for envelope analysis: the Protrugram, the fast kurtogram, or a
// band given by the user. Each selector returns the band and the score of every candidate band
// (for plotting).
//
// Protrugram (Barszcz & Jabłoński, "A novel method for the optimal band selection for vibration
// signal demodulation and comparison with the Kurtogram", MSSP 25 (2011) 431–451). A band of
// fixed width B is slid along the spectrum in steps Δ; for each position the squared envelope of
// the band-passed signal is formed and its spectrum taken; the score is the kurtosis of the
// envelope-spectrum *amplitudes* over [envelope_min_hz, envelope_max_hz]:
//   s = |DFT{ w · (e − ē) }|,  e = |z|²,  z the analytic band-passed signal,
//   score = (1/J) Σ_j (s_j − s̄)⁴ / ((1/J) Σ_j (s_j − s̄)²)²      (Pearson's kurtosis, not excess)
// A spectrum of a few discrete lines (a fault frequency and its harmonics) among a floor has a
// high kurtosis; a noise floor alone has ≈ 3.2 (Rayleigh-distributed amplitudes), a flat-line
// spectrum less. Unlike the kurtogram it scores the *periodicity* of the envelope, not its
// impulsiveness, so a few random impacts do not win and a weak cyclic fault in strong noise can.
// The band with the highest score wins (ties: the lower band).
//   Bandwidth: the paper fixes B from the fault frequencies sought — the band must pass the
//   carrier with the fault sidebands, so a few times the highest fault frequency. Here B = 0
//   defaults to max(envelope_max_hz, fs/40): the squared envelope of a band of width B holds
//   modulation frequencies below B only, so to score the envelope spectrum up to envelope_max_hz
//   (set to several times the highest fault frequency, e.g. ≥ 3× it) the band must be at least
//   that wide; fs/40 is the half-power width 2ζ·f_n of a 5 %-damped resonance at fs/4, and keeps
//   the number of bands ≤ 80.
//   Step: Δ = 0 defaults to B/4 (the paper steps by a fraction of B so that a resonance is not
//   split between two neighbouring bands).
//   Implementation (exact, circular): one real FFT X of the record (truncated to the largest
//   7-smooth length ≤ N, at most a few per cent of it, so every FFT is fast); per band the bins of
//   X in [lo, hi] are copied into a complex array of M ≥ 2K points (K bins in the band, M a fast
//   size), which is the band's analytic signal moved to base band and decimated to the rate M·df
//   (df = fs/N); an inverse FFT gives z, then e = |z|², mean removed, a periodic Hann window w, a
//   real FFT of M points; the envelope resolution is df, the same as a full-length SES. Bins
//   closer to 0 Hz than 2·df (the window's main lobe) are not scored.
//
// Fast kurtogram (Antoni, "Fast computation of the kurtogram for the detection of transient
// faults", MSSP 21 (2007) 108–124; spectral kurtosis: Antoni, MSSP 20 (2006) 282–307). The
// spectral kurtosis of the complex envelope c of each band of a 1/3-binary tree filter bank:
//   SK = ⟨|c − c̄|⁴⟩ / ⟨|c − c̄|²⟩² − 2      (0 for Gaussian noise, −1 for a pure tone, large for
//                                             impulses; level 0 is the real signal, so − 3)
// Filters as in the paper and its reference MATLAB code (Fast_Kurtogram.m): the low-pass prototype
// b = fir1(16, 0.4) (17-tap Hamming-windowed sinc, cutoff 0.4 of Nyquist, unit DC gain); the
// quasi-analytic half-band pair h0[n] = b[n]·e^{iπn/4} (passes [0, fs/4]) and
// h1[k] = (−1)^{k+1} h0[15 − k] (16 taps, passes [fs/4, fs/2]); the 1/3-band filters
// g_j[n] = b3[n]·e^{i2π(1/12 + j/6)n}, j = 0, 1, 2, b3 = fir1(24, 0.8/3). Each node is filtered by
// h0 and h1 and decimated by 2 (the h1 output multiplied by (−1)^m so that it again occupies
// [0, rate/2]); each binary node of depth k ≤ L − 2 (and the raw signal) is also filtered by
// g0, g1, g2 and decimated by 3. Level k (k = 0, 1, 1.6, 2, 2.6, …, L; the fractional levels are
// k + log2(3) − 1) has 2^k bands of width fs·2^−(k+1); band i of a row spans
// [i·bw, (i+1)·bw]. As in the reference code the first 16 samples of each node (the filters'
// start-up) are left out of its statistics, the mean is removed first, and every FIR starts from
// rest. The band with the largest SK wins (ties: the lower level, then the lower frequency); its
// band is [fc − bw/2, fc + bw/2].
//   Deviations from Fast_Kurtogram.m: none in the filters or the statistics. The map keeps the
//   raw SK values (the MATLAB display clips negative values to 0). Internally each quasi-analytic
//   FIR is applied as demodulation by its centre frequency, the real prototype, decimation and a
//   rotation i^m of the decimated output (exactly equal to the modulated filter up to a constant
//   phase factor of the whole node, which no |c| statistic sees).
//   Levels: 0 defaults to floor(log2 N) − 7, at most 8; the reference code allows at most
//   log2(N) − 7 levels, i.e. ≥ 128 samples in the deepest band (at 12 kHz, level 8 means bands of
//   23.4 Hz; a 10 s record at 12 kHz gets 8).
//
// Cost (N samples; measured figures are in the README):
//   Protrugram: one real FFT of N points plus, per band, two FFTs of M ≈ 2N·B/fs points; with the
//   default step B/4 there are ≈ 2fs/B bands, so the total is ≈ 4N·log M besides the first FFT:
//   O(N log N), independent of B to first order.
//   Fast kurtogram: every level of the tree handles N samples in all, so the cost is
//   O(N · levels); with the default levels (log2 N − 7, capped at 8) it is O(N log N) up to
//   N = 2^15 and O(N) beyond.
//
// Example:
//   BandSelection band;
//   std::string error;
//   ProtrugramOptions po;
//   po.envelope_max_hz = 5.5 * bpfi_hz;
//   if (!SelectBandProtrugram(x, 12000.0, po, &band, &error)) { /* report error */ }
//   // band.lo_hz, band.hi_hz → EnvelopeOptions::band_lo_hz / band_hi_hz
//   SelectBandKurtogram(x, 12000.0, KurtogramOptions(), &band, &error);   // band.method "kurtogram"
//   std::string method; double lo, hi;
//   ParseBandSpec("2000:4000", &method, &lo, &hi, &error);                // method "fixed"
//   FixedBand(lo, hi, 12000.0, &band, &error);
#ifndef BEARINGCAL_SIGNAL_BAND_SELECTION_H_
#define BEARINGCAL_SIGNAL_BAND_SELECTION_H_

#include <memory>
#include <string>
#include <vector>

namespace bearingcal {

// Scores of every candidate band, for plotting: score[r][i] belongs to the band centred at
// center_hz[r][i] with width bandwidth_hz[r]. Rows are in increasing level (kurtogram) order;
// the Protrugram has one row.
struct BandScoreMap {
  std::vector<double> bandwidth_hz;  // one per row
  std::vector<double> level;         // Antoni's level of each row: 0, 1, 1.585, 2, …; Protrugram 0
  std::vector<std::vector<double>> center_hz;
  std::vector<std::vector<double>> score;
  // "kurtosis of envelope-spectrum amplitudes" or "spectral kurtosis"; empty for a fixed band.
  std::string score_name;
};

struct BandSelection {
  double lo_hz = 0.0, hi_hz = 0.0;  // the band, Hz
  double score = 0.0;               // its score (0 for a fixed band)
  std::string method;               // "protrugram", "kurtogram" or "fixed"
  int level = 0;                    // the row of `map` that holds the band (kurtogram)
  BandScoreMap map;                 // empty for a fixed band
};

struct ProtrugramOptions {
  // Width B of the sliding band, Hz. 0: max(envelope_max_hz, fs/40) (see the top of this file).
  double bandwidth_hz = 0.0;
  // Step of the band's lower edge, Hz. 0: bandwidth/4.
  double step_hz = 0.0;
  // Envelope-spectrum range whose amplitude kurtosis is the score, Hz: several times the highest
  // fault frequency of interest. The upper limit is clamped to the bandwidth (an envelope of a
  // band B holds nothing above B).
  double envelope_max_hz = 500.0;
  double envelope_min_hz = 0.0;
  // Search range: bands lie within [min_hz, max_hz]; (0, 0) means [0, fs/2].
  double min_hz = 0.0, max_hz = 0.0;
  // False, with a message naming the field, if a value is not finite, negative, inverted or beyond
  // the Nyquist frequency fs_hz/2.
  bool IsValid(double fs_hz, std::string* error) const;
};

struct KurtogramOptions {
  // Depth L of the 1/3-binary tree: rows 0, 1, 1.6, 2, 2.6, …, L − 1, L − 0.4, L (2L rows).
  // 0: floor(log2 N) − 7, at most 8. At most log2(N) − 7 (≥ 128 samples in the deepest band).
  int levels = 0;
  // False, with a message naming `levels`, if it is negative or too deep for n samples.
  bool IsValid(int n, std::string* error) const;
};

// The scratch of the two selectors: the kurtogram's filter bank and node buffers, the record's
// single-precision copy, the Protrugram's spectrum and band arrays. Made once and passed to every
// call (the last argument), it grows to the largest record it has seen and keeps that: a second
// call on a record of the same length, with the same *out, allocates nothing on the heap
// (tests/allocation_test.cc). Without one (nullptr, the default) a call uses a workspace of the
// calling thread (thread_local, kept until the thread exits). Not for concurrent calls: one per
// thread. The results are the same bits with any workspace.
class BandSelectionWorkspace {
 public:
  BandSelectionWorkspace();
  ~BandSelectionWorkspace();
  BandSelectionWorkspace(BandSelectionWorkspace&&) noexcept;
  BandSelectionWorkspace& operator=(BandSelectionWorkspace&&) noexcept;
  BandSelectionWorkspace(const BandSelectionWorkspace&) = delete;
  BandSelectionWorkspace& operator=(const BandSelectionWorkspace&) = delete;

  struct Buffers;  // defined in band_selection.cc
  Buffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

// Protrugram band selection on x sampled at fs_hz. Fails with a message if x is empty or holds a
// non-finite value, fs_hz is not positive, the options are invalid, or the record is too short
// for the bandwidth (fewer than 16 FFT bins per band or 8 scored envelope bins).
bool SelectBandProtrugram(const std::vector<double>& x, double fs_hz,
                          const ProtrugramOptions& options, BandSelection* out, std::string* error,
                          BandSelectionWorkspace* workspace = nullptr);

// Fast-kurtogram band selection on x sampled at fs_hz. Fails with a message if x is empty or
// holds a non-finite value, fs_hz is not positive, or the record is too short (< 256 samples for
// one level).
bool SelectBandKurtogram(const std::vector<double>& x, double fs_hz,
                         const KurtogramOptions& options, BandSelection* out, std::string* error,
                         BandSelectionWorkspace* workspace = nullptr);

// The band [lo_hz, hi_hz] as given; checks 0 ≤ lo < hi ≤ fs/2. The map is empty, method "fixed".
bool FixedBand(double lo_hz, double hi_hz, double fs_hz, BandSelection* out, std::string* error);

// Parses "protrugram", "kurtogram" (case-insensitive, surrounding blanks ignored) or "LO:HI" in
// Hz, e.g. "2000:4000" → method "fixed", lo 2000, hi 4000. LO:HI must be two finite numbers with
// 0 ≤ LO < HI; the Nyquist limit is FixedBand's to check. lo_hz and hi_hz are set to 0 for the
// named methods.
bool ParseBandSpec(const std::string& spec, std::string* method, double* lo_hz, double* hi_hz,
                   std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_SIGNAL_BAND_SELECTION_H_
