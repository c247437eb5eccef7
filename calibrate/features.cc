// Measured and simulated features (calibrate/calibration.h; the steps in calibrate/features.h):
// SES line levels and band shape.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <type_traits>

#include "calibrate/features.h"
#include "base/error.h"
#include "model/scalar.h"
#include "signal/fft.h"
#include "signal/quality.h"
#include "signal/spectrum.h"

namespace bearingcal {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

}  // namespace

namespace features {

template <typename T>
T Db(const T& power) {
  using std::log10;
  return 10.0 * log10(power + kTinyPower);
}

// Power of the main lobe of harmonic n: Σ a_k² over |f_k − n f| ≤ w bins.
template <typename T>
T LinePower(const EnvelopeSpectrum<T>& ses, double hz, double half_width_bins) {
  const double df = ses.resolution_hz;
  const long lo = std::max(1L, static_cast<long>(std::ceil(hz / df - half_width_bins)));
  const long hi = std::min(static_cast<long>(ses.amplitude.size()) - 1,
                           static_cast<long>(std::floor(hz / df + half_width_bins)));
  T sum(0.0);
  for (long k = lo; k <= hi; ++k) sum += ses.amplitude[k] * ses.amplitude[k];
  return sum;
}

// The SES floor near `hz`, as the power a line window of (2w + 1) bins holds there: median of a²
// over hz ± 10 Hz outside the line window, times 2w + 1.
double FloorPower(const EnvelopeSpectrum<double>& ses, double hz, double half_width_bins) {
  const double df = ses.resolution_hz;
  std::vector<double> v;
  const long centre = std::lround(hz / df);
  const long reach = std::max(8L, static_cast<long>(std::ceil(10.0 / df)));
  const long guard = static_cast<long>(std::ceil(half_width_bins)) + 1;
  for (long k = std::max(1L, centre - reach);
       k <= std::min(static_cast<long>(ses.amplitude.size()) - 1, centre + reach); ++k) {
    if (std::abs(k - centre) <= guard) continue;
    v.push_back(ses.amplitude[k] * ses.amplitude[k]);
  }
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2] * (2.0 * std::floor(half_width_bins) + 1.0);
}

// Raw powers of one segment: P_n of harmonics 1 … K in the band, then P_1 of the fundamental in
// each of the J sub-bands. With `floors`, also the SES floor under each (double only).
template <typename T>
bool SegmentPowers(const std::vector<T>& x, double fs_hz, const EnvelopeOptions& envelope,
                   const std::vector<double>& shape_edges_hz, const FeatureOptions& o,
                   double fault_hz, std::vector<T>* powers, std::vector<double>* floors,
                   std::string* error) {
  // The spectra are kept per thread (as the envelope's workspace is, signal/envelope.h), so that
  // an evaluation of a segment allocates no new SES arrays.
  thread_local EnvelopeSpectrum<T> ses, sj;
  if (!ComputeEnvelopeSpectrum(x, fs_hz, envelope, &ses, error)) return false;
  powers->clear();
  if (floors != nullptr) floors->clear();
  const auto floor_of = [&](const EnvelopeSpectrum<T>& s, double hz) {
    if constexpr (std::is_same_v<T, double>) {
      floors->push_back(FloorPower(s, hz, o.line_half_width_bins));
    }
  };
  for (int n = 1; n <= o.harmonics; ++n) {
    powers->push_back(LinePower(ses, n * fault_hz, o.line_half_width_bins));
    if (floors != nullptr) floor_of(ses, n * fault_hz);
  }
  for (size_t j = 0; j + 1 < shape_edges_hz.size(); j += 2) {
    EnvelopeOptions e = envelope;
    e.band_lo_hz = shape_edges_hz[j];
    e.band_hi_hz = shape_edges_hz[j + 1];
    e.max_frequency_hz = std::min(0.5 * fs_hz, 2.0 * fault_hz);
    if (!ComputeEnvelopeSpectrum(x, fs_hz, e, &sj, error)) return false;
    powers->push_back(LinePower(sj, fault_hz, o.line_half_width_bins));
    if (floors != nullptr) floor_of(sj, fault_hz);
  }
  return true;
}

// Features from powers: line levels 10 log10(P_n + F_n), then the shape levels minus their mean.
// F: the measured floors (added to the simulation's noise-free powers), or zeros.
template <typename T>
std::vector<T> PowersToFeatures(const std::vector<T>& p, const std::vector<double>& floor, int K) {
  std::vector<T> f;
  for (size_t i = 0; i < p.size(); ++i) f.push_back(Db(T(p[i] + floor[i])));
  if (p.size() > static_cast<size_t>(K)) {
    T mean(0.0);
    for (size_t i = K; i < f.size(); ++i) mean += f[i];
    mean /= static_cast<double>(f.size() - K);
    for (size_t i = K; i < f.size(); ++i) f[i] -= mean;
  }
  return f;
}

template <typename T>
std::vector<T> SpectrumBandPowers(const std::vector<T>& x, double fs_hz,
                                  const std::vector<double>& edges_hz) {
  using Channels = ScalarChannels<T>;
  const int n = static_cast<int>(x.size());
  const RealFft& fft = CachedRealFft(n);
  const std::vector<double>& w = CachedWindow(WindowKind::kHann, n);
  // Scratch kept per thread: every sample of it is written before it is read.
  thread_local std::vector<double> in;
  thread_local std::vector<std::vector<std::complex<double>>> spectra;
  in.resize(n);
  spectra.resize(Channels::kCount);
  for (int c = 0; c < Channels::kCount; ++c) {
    for (int j = 0; j < n; ++j) in[j] = w[j] * Channels::Get(x[j], c);
    spectra[c].resize(n / 2 + 1);
    fft.Forward(in.data(), spectra[c].data());
  }
  const double df = fs_hz / n;
  std::vector<T> powers;
  for (size_t b = 0; b + 1 < edges_hz.size(); b += 2) {
    const long lo = std::max(1L, static_cast<long>(std::ceil(edges_hz[b] / df - 1e-9)));
    const long hi = std::min(static_cast<long>(n / 2), static_cast<long>(std::ceil(edges_hz[b + 1] / df - 1e-9)));
    T sum(0.0);
    for (long k = lo; k < hi; ++k) {
      T re(0.0), im(0.0);
      for (int c = 0; c < Channels::kCount; ++c) {
        Channels::Set(c, spectra[c][k].real(), &re);
        Channels::Set(c, spectra[c][k].imag(), &im);
      }
      sum += re * re + im * im;
    }
    powers.push_back(sum);
  }
  return powers;
}

template <typename T>
std::vector<T> CenteredDb(const std::vector<T>& powers) {
  std::vector<T> f;
  T mean(0.0);
  for (const T& p : powers) {
    f.push_back(Db(p));
    mean += f.back();
  }
  if (!f.empty()) mean /= static_cast<double>(f.size());
  for (T& v : f) v -= mean;
  return f;
}

// The harmonic sum Σ_n a(n f) (a interpolated linearly) is largest at the tracked fundamental.
double TrackFundamental(const EnvelopeSpectrum<double>& ses, double nominal_hz, int harmonics,
                        double slip) {
  const double df = ses.resolution_hz;
  const auto at = [&](double hz) {
    const double k = hz / df;
    const size_t k0 = static_cast<size_t>(std::floor(k));
    if (k0 + 1 >= ses.amplitude.size()) return 0.0;
    const double f = k - k0;
    return (1 - f) * ses.amplitude[k0] + f * ses.amplitude[k0 + 1];
  };
  double best = -1, best_hz = nominal_hz;
  const double step = df / (4.0 * harmonics);
  for (double f = nominal_hz * (1 - slip); f <= nominal_hz * (1 + slip); f += step) {
    double sum = 0;
    for (int n = 1; n <= harmonics; ++n) sum += at(n * f);
    if (sum > best) {
      best = sum;
      best_hz = f;
    }
  }
  return best_hz;
}

template double Db<double>(const double&);
template Jet Db<Jet>(const Jet&);
template Jet4 Db<Jet4>(const Jet4&);
template Jet6 Db<Jet6>(const Jet6&);
template double LinePower<double>(const EnvelopeSpectrum<double>&, double, double);
template Jet LinePower<Jet>(
    const EnvelopeSpectrum<Jet>&, double, double);
template Jet4 LinePower<Jet4>(
    const EnvelopeSpectrum<Jet4>&, double, double);
template Jet6 LinePower<Jet6>(
    const EnvelopeSpectrum<Jet6>&, double, double);
template bool SegmentPowers<double>(const std::vector<double>&, double, const EnvelopeOptions&,
                                    const std::vector<double>&, const FeatureOptions&, double,
                                    std::vector<double>*, std::vector<double>*, std::string*);
template bool SegmentPowers<Jet>(
    const std::vector<Jet>&, double, const EnvelopeOptions&,
    const std::vector<double>&, const FeatureOptions&, double,
    std::vector<Jet>*, std::vector<double>*, std::string*);
template bool SegmentPowers<Jet4>(
    const std::vector<Jet4>&, double, const EnvelopeOptions&,
    const std::vector<double>&, const FeatureOptions&, double,
    std::vector<Jet4>*, std::vector<double>*, std::string*);
template bool SegmentPowers<Jet6>(
    const std::vector<Jet6>&, double, const EnvelopeOptions&,
    const std::vector<double>&, const FeatureOptions&, double,
    std::vector<Jet6>*, std::vector<double>*, std::string*);
template std::vector<double> SpectrumBandPowers<double>(const std::vector<double>&, double,
                                                        const std::vector<double>&);
template std::vector<Jet> SpectrumBandPowers<Jet>(const std::vector<Jet>&, double,
                                                  const std::vector<double>&);
template std::vector<Jet4> SpectrumBandPowers<Jet4>(const std::vector<Jet4>&, double,
                                                  const std::vector<double>&);
template std::vector<Jet6> SpectrumBandPowers<Jet6>(const std::vector<Jet6>&, double,
                                                  const std::vector<double>&);
template std::vector<double> CenteredDb<double>(const std::vector<double>&);
template std::vector<Jet> CenteredDb<Jet>(const std::vector<Jet>&);
template std::vector<Jet4> CenteredDb<Jet4>(const std::vector<Jet4>&);
template std::vector<Jet6> CenteredDb<Jet6>(const std::vector<Jet6>&);
template std::vector<double> PowersToFeatures<double>(const std::vector<double>&,
                                                      const std::vector<double>&, int);
template std::vector<Jet> PowersToFeatures<Jet>(
    const std::vector<Jet>&, const std::vector<double>&, int);
template std::vector<Jet4> PowersToFeatures<Jet4>(
    const std::vector<Jet4>&, const std::vector<double>&, int);
template std::vector<Jet6> PowersToFeatures<Jet6>(
    const std::vector<Jet6>&, const std::vector<double>&, int);

}  // namespace features

using features::CenteredDb;
using features::PowersToFeatures;
using features::SpectrumBandPowers;
using features::SegmentPowers;
using features::TrackFundamental;

bool FeatureOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  if (family != "bpfo" && family != "bpfi" && family != "bsf2") {
    m << "calibration.family = '" << family << "': must be bpfo, bpfi or bsf2";
  } else if (harmonics < 1 || harmonics > 20) {
    m << "calibration.harmonics = " << harmonics << ": must lie in [1, 20]";
  } else if (!(segment_s >= 0.2 && segment_s <= 10.0)) {
    m << "calibration.segment_s = " << segment_s << ": must lie in [0.2, 10] s";
  } else if (shape_bands < 0 || shape_bands == 1 || shape_bands > 64) {
    m << "calibration.shape_bands = " << shape_bands << ": must be 0 or lie in [2, 64]";
  } else if (realisations < 1 || realisations > 16) {
    m << "calibration.model_realisations = " << realisations << ": must lie in [1, 16]";
  } else if (!(floor_db > 0.0 && floor_db < 20.0)) {
    m << "calibration.noise_floor_db = " << floor_db << ": must lie in (0, 20) dB";
  } else if (!(slip_tolerance > 0.0 && slip_tolerance < 0.1)) {
    m << "calibration.slip_tolerance = " << slip_tolerance << ": must lie in (0, 0.1)";
  } else if (!(min_line_prominence_db >= 0.0 && min_line_prominence_db <= 60.0)) {
    m << "calibration.min_line_prominence_db = " << min_line_prominence_db
      << ": must lie in [0, 60] dB (0: no adequacy check)";
  } else if (psd_bands < 0 || psd_bands == 1 || psd_bands > 64) {
    m << "calibration.psd_bands = " << psd_bands << ": must be 0 or lie in [2, 64]";
  } else if (psd_bands > 0 && !(psd_lo_hz > 0 && psd_hi_hz > psd_lo_hz)) {
    m << "calibration.psd_range_hz = [" << psd_lo_hz << ", " << psd_hi_hz
      << "]: psd_bands needs a range 0 < lo < hi in Hz, e.g. psd_range_hz: [2000, 4500]";
  } else {
    return true;
  }
  return Fail(error, m.str());
}

namespace {

// MeasureFeatures, stage 1: segments with a dropout or clipping are left out (listed in
// m->rejected_segments); the rest are joined end to end in *x (a clean record is used as it is).
bool DropBadSegments(const std::string& where, const FeatureOptions& o, MeasuredFeatures* mp,
                     std::vector<double>* xp, std::string* error) {
  MeasuredFeatures& m = *mp;
  std::vector<double>& x = *xp;
  const std::vector<SignalIssue> issues = FindSignalIssues(x, m.fs_hz, QualityOptions());
  std::vector<std::string> reasons(m.segments_total);
  for (const SignalIssue& issue : issues) {
    const size_t first = issue.begin / m.segment_samples;
    const size_t last = (issue.end - 1) / m.segment_samples;
    for (size_t s = first; s <= last && s < reasons.size(); ++s) {
      if (!reasons[s].empty()) reasons[s] += ", ";
      char text[96];
      std::snprintf(text, sizeof text, "%s at %.4f–%.4f s", issue.kind.c_str(),
                    issue.begin / m.fs_hz, issue.end / m.fs_hz);
      reasons[s] += text;
    }
  }
  std::vector<double> kept;
  for (int s = 0; s < m.segments_total; ++s) {
    if (reasons[s].empty()) {
      kept.insert(kept.end(), x.begin() + static_cast<long>(s) * m.segment_samples,
                  x.begin() + static_cast<long>(s + 1) * m.segment_samples);
    } else {
      m.rejected_segments.push_back({s, s * o.segment_s, (s + 1) * o.segment_s, reasons[s]});
    }
  }
  m.segments = m.segments_total - static_cast<int>(m.rejected_segments.size());
  if (m.segments < 2) {
    return Fail(error, where + std::to_string(m.rejected_segments.size()) + " of " +
                    std::to_string(m.segments_total) + " segments of " + Num(o.segment_s) +
                    " s hold a dropout or clipping (first: segment " +
                    std::to_string(m.rejected_segments.front().index) + ", " +
                    m.rejected_segments.front().reason +
                    "); a fit needs two clean segments: use a cleaner stretch of the record or "
                    "shorter calibration.segment_s");
  }
  if (!m.rejected_segments.empty()) x = std::move(kept);
  return true;
}

// Stage 2: the band, chosen on the whole record and frozen, and the envelope options of every
// segment in it (up to top_hz, the highest harmonic with its slip window).
bool FreezeBand(const std::string& where, const std::vector<double>& x, double fs_hz,
                double top_hz, const FeatureOptions& o, MeasuredFeatures* mp, std::string* error) {
  MeasuredFeatures& m = *mp;
  std::string method, why;
  double lo = 0, hi = 0;
  if (!ParseBandSpec(o.band, &method, &lo, &hi, &why)) return Fail(error, where + why);
  bool ok = false;
  if (method == "protrugram") {
    // Demodulation bands lie above the fault harmonics themselves (top_hz) and below the
    // simulator's anti-alias passband edge (0.8 of Nyquist), where measured and simulated
    // spectra are both unfiltered.
    ProtrugramOptions po;
    po.envelope_max_hz = std::max(500.0, top_hz);
    po.bandwidth_hz = std::max(po.envelope_max_hz, 0.1 * fs_hz);
    po.min_hz = po.envelope_max_hz;
    po.max_hz = 0.8 * 0.5 * fs_hz;
    ok = SelectBandProtrugram(x, m.fs_hz, po, &m.band, &why);
  } else if (method == "kurtogram") {
    ok = SelectBandKurtogram(x, m.fs_hz, KurtogramOptions(), &m.band, &why);
  } else {
    ok = FixedBand(lo, hi, m.fs_hz, &m.band, &why);
  }
  if (!ok) return Fail(error, where + "band selection: " + why);
  m.envelope.band_lo_hz = m.band.lo_hz;
  m.envelope.band_hi_hz = m.band.hi_hz;
  m.envelope.max_frequency_hz = std::min(0.5 * m.fs_hz, top_hz);
  m.envelope.window = WindowKind::kHann;
  m.envelope.squared = true;
  return true;
}

// Stage 3: the fundamental tracked on the whole record's SES, and the shape sub-bands.
bool TrackAndShape(const std::string& where, const std::vector<double>& x, double fault_hz,
                   const FeatureOptions& o, MeasuredFeatures* mp, std::string* error) {
  MeasuredFeatures& m = *mp;
  std::string why;
  EnvelopeSpectrum<double> whole;
  if (!ComputeEnvelopeSpectrum(x, m.fs_hz, m.envelope, &whole, &why)) {
    return Fail(error, where + "envelope: " + why);
  }
  m.tracked_fault_hz = TrackFundamental(whole, fault_hz, o.harmonics, o.slip_tolerance);
  if (o.psd_bands >= 2) {
    if (!(o.psd_hi_hz <= 0.8 * 0.5 * m.fs_hz)) {
      return Fail(error, where + "calibration.psd_range_hz reaches " + Num(o.psd_hi_hz) +
                      " Hz, above 0.8 of the Nyquist frequency of a " + Num(m.fs_hz) +
                      " Hz record (" + Num(0.4 * m.fs_hz) + " Hz), where the simulator's "
                      "anti-alias filter acts; lower its upper end");
    }
    const double width = (o.psd_hi_hz - o.psd_lo_hz) / o.psd_bands;
    for (int j = 0; j < o.psd_bands; ++j) {
      m.psd_edges_hz.push_back(o.psd_lo_hz + j * width);
      m.psd_edges_hz.push_back(o.psd_lo_hz + (j + 1) * width);
    }
  }
  if (o.shape_bands >= 2) {
    // J sub-bands of width W = max(B/J, 3 f) (an SES line at f needs a band wider than f),
    // centres evenly spaced across the band: overlapping when 3 f > B/J.
    const double B = m.band.hi_hz - m.band.lo_hz;
    const double W = std::min(B, std::max(B / o.shape_bands, 3.0 * fault_hz));
    for (int j = 0; j < o.shape_bands; ++j) {
      const double lo = m.band.lo_hz + (B - W) * j / (o.shape_bands - 1);
      m.shape_edges_hz.push_back(lo);
      m.shape_edges_hz.push_back(lo + W);
    }
  }
  return true;
}

// Stage 4: the features of every clean segment, their mean and spread (the measured powers
// include the floor already), and the mean SES.
bool SegmentStatistics(const std::string& where, const std::vector<double>& x,
                       const FeatureOptions& o, MeasuredFeatures* mp, std::string* error) {
  MeasuredFeatures& m = *mp;
  std::string why;
  const size_t ns = o.harmonics + (o.shape_bands >= 2 ? o.shape_bands : 0);
  const size_t nf = ns + m.psd_edges_hz.size() / 2;
  std::vector<double> sum(nf, 0.0), sum2(nf, 0.0), floor_sum(nf, 0.0), p, fl;
  for (int s = 0; s < m.segments; ++s) {
    const std::vector<double> seg(x.begin() + static_cast<long>(s) * m.segment_samples,
                                  x.begin() + static_cast<long>(s + 1) * m.segment_samples);
    if (!SegmentPowers(seg, m.fs_hz, m.envelope, m.shape_edges_hz, o, m.tracked_fault_hz, &p, &fl,
                       &why)) {
      return Fail(error, where + "segment " + std::to_string(s) + ": " + why);
    }
    std::vector<double> f = PowersToFeatures(p, std::vector<double>(ns, 0.0), o.harmonics);
    const std::vector<double> bands = SpectrumBandPowers(seg, m.fs_hz, m.psd_edges_hz);
    for (double b : bands) m.psd_mean_power += b / (static_cast<double>(bands.size()) * m.segments);
    const std::vector<double> psd = CenteredDb(bands);
    f.insert(f.end(), psd.begin(), psd.end());
    fl.resize(nf, 0.0);
    EnvelopeSpectrum<double> seg_ses;
    if (ComputeEnvelopeSpectrum(seg, m.fs_hz, m.envelope, &seg_ses, &why)) {
      if (m.ses_mean.empty()) {
        m.ses_frequency_hz = seg_ses.frequency_hz;
        m.ses_mean.assign(seg_ses.amplitude.size(), 0.0);
      }
      for (size_t k = 0; k < m.ses_mean.size() && k < seg_ses.amplitude.size(); ++k) {
        m.ses_mean[k] += seg_ses.amplitude[k] / m.segments;
      }
    }
    m.segment_features.push_back(f);
    for (size_t i = 0; i < nf; ++i) {
      sum[i] += f[i];
      sum2[i] += f[i] * f[i];
      floor_sum[i] += fl[i];
    }
  }
  const double S = m.segments;
  for (size_t i = 0; i < nf; ++i) {
    const double mean = sum[i] / S;
    const double var = std::max(0.0, (sum2[i] - S * mean * mean) / (S - 1.0));
    // The simulated segment is a realisation too (slip jitter, cage wander): its feature scatters
    // as a measured segment's does, so the residual's variance is s²/S (the measured mean) + s²/R
    // (the mean of R model realisations, FeatureOptions::realisations).
    const double sigma =
        std::max(std::sqrt(var * (1.0 / std::max(1, o.realisations) + 1.0 / S)), o.floor_db);
    if (static_cast<int>(i) < o.harmonics) {
      m.floor_power.push_back(floor_sum[i] / S);
      m.line_db.push_back(mean);
      m.line_sigma_db.push_back(sigma);
    } else if (i < ns) {
      m.floor_power.push_back(floor_sum[i] / S);
      m.shape_db.push_back(mean);
      m.shape_sigma_db.push_back(sigma);
    } else {
      m.psd_db.push_back(mean);
      m.psd_sigma_db.push_back(sigma);
    }
  }
  return true;
}

}  // namespace

bool MeasureFeatures(const Recording& recording, double fault_hz, const FeatureOptions& o,
                     MeasuredFeatures* out, std::string* error) {
  if (!o.IsValid(error)) return false;
  const std::string where = "record " + recording.record + " (" + recording.source + "): ";
  MeasuredFeatures m;
  m.record = recording.record;
  m.source = recording.source;
  m.sha256 = recording.sha256;
  m.fs_hz = recording.fs_hz;
  m.rpm = recording.rpm;
  m.nominal_fault_hz = fault_hz;
  std::vector<double> x = recording.InMetersPerSecondSquared();
  m.segment_samples = static_cast<int>(std::lround(o.segment_s * recording.fs_hz));
  m.segments_total = static_cast<int>(x.size() / m.segment_samples);
  if (m.segments_total < 2) {
    return Fail(error, where + "it holds " + std::to_string(x.size()) + " samples, fewer than two " +
                    "segments of calibration.segment_s = " + Num(o.segment_s) +
                    " s; the spread of the features needs at least two");
  }
  if (!DropBadSegments(where, o, &m, &x, error)) return false;
  const double top_hz = (o.harmonics + 1.0) * fault_hz * (1.0 + o.slip_tolerance);
  if (!(top_hz < 0.4 * recording.fs_hz)) {
    return Fail(error, where + "harmonic " + std::to_string(o.harmonics) + " of the " + o.family +
                    " family (" + Num(o.harmonics * fault_hz) + " Hz, with the next harmonic "
                    "and the slip window " + Num(top_hz) + " Hz) is beyond what a " +
                    Num(recording.fs_hz) + " Hz record can show (0.4·fs = " +
                    Num(0.4 * recording.fs_hz) + " Hz); lower calibration.harmonics");
  }
  if (!FreezeBand(where, x, m.fs_hz, top_hz, o, &m, error)) return false;
  if (!TrackAndShape(where, x, fault_hz, o, &m, error)) return false;
  if (!SegmentStatistics(where, x, o, &m, error)) return false;
  *out = std::move(m);
  return true;
}

Adequacy CheckAdequacy(const MeasuredFeatures& m, const FeatureOptions& o) {
  Adequacy a;
  if (m.line_db.empty() || m.floor_power.empty()) return a;
  a.prominence_db = m.line_db[0] - features::Db(m.floor_power[0]);
  if (o.min_line_prominence_db > 0 && a.prominence_db < o.min_line_prominence_db) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(1) << "record " << m.record << " is inconsistent with the "
      << "model's defect: its " << o.family << " fundamental (" << std::setprecision(2)
      << m.tracked_fault_hz << " Hz) stands " << std::setprecision(1) << a.prominence_db
      << " dB above the SES floor in the band " << std::setprecision(0) << m.band.lo_hz << "-"
      << m.band.hi_hz << " Hz, where a local defect of the model's kind makes it stand at least "
      << o.min_line_prominence_db << " dB clear; no parameter of this model explains such a record "
      << "(check the record's diagnosis; calibration.min_line_prominence_db: 0 fits it anyway)";
    a.adequate = false;
    a.reason = s.str();
  }
  return a;
}

template <typename T>
bool SimulatedFeatures(const std::vector<T>& x, const MeasuredFeatures& m,
                       const FeatureOptions& options, double fault_hz, std::vector<T>* features,
                       std::string* error, const T& psd_background) {
  if (static_cast<int>(x.size()) != m.segment_samples) {
    return Fail(error, "simulated segment has " + std::to_string(x.size()) + " samples, the measured " +
                    std::to_string(m.segment_samples));
  }
  std::vector<T> p;
  if (!SegmentPowers<T>(x, m.fs_hz, m.envelope, m.shape_edges_hz, options, fault_hz, &p, nullptr,
                        error)) {
    return false;
  }
  *features = PowersToFeatures(p, m.floor_power, options.harmonics);
  if (!m.psd_edges_hz.empty()) {
    std::vector<T> bands = SpectrumBandPowers(x, m.fs_hz, m.psd_edges_hz);
    for (T& b : bands) b += psd_background * m.psd_mean_power;
    const std::vector<T> psd = CenteredDb(bands);
    features->insert(features->end(), psd.begin(), psd.end());
  }
  return true;
}

template bool SimulatedFeatures<double>(const std::vector<double>&, const MeasuredFeatures&,
                                        const FeatureOptions&, double, std::vector<double>*,
                                        std::string*, const double&);
template bool SimulatedFeatures<Jet>(const std::vector<Jet>&, const MeasuredFeatures&,
                                     const FeatureOptions&, double, std::vector<Jet>*,
                                     std::string*, const Jet&);
template bool SimulatedFeatures<Jet4>(const std::vector<Jet4>&, const MeasuredFeatures&,
                                     const FeatureOptions&, double, std::vector<Jet4>*,
                                     std::string*, const Jet4&);
template bool SimulatedFeatures<Jet6>(const std::vector<Jet6>&, const MeasuredFeatures&,
                                     const FeatureOptions&, double, std::vector<Jet6>*,
                                     std::string*, const Jet6&);

}  // namespace bearingcal
