#include "signal/fault_analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <vector>

#include "base/error.h"

namespace bearingcal {
namespace {

// The named constants of the header's rules.
constexpr double kMinHalfWidthBins = 2.0;   // rule 3: a peak and both its neighbours
constexpr double kCentreBins = 1.5;         // rules 6–7: frequency uncertainty of a found peak
constexpr double kConsistencyBins = 1.0;    // rule 6: frequency error per peak, bins
constexpr double kConsistencyRel = 0.0005;  // rule 6: relative slack between two peaks' slips
constexpr double kLineGuardRel = 0.001;     // rule 2: mains frequency tolerance
constexpr double kDefaultFloorMinHz = 10.0;     // rule 5
constexpr double kDefaultFloorFraction = 0.25;  // rule 5
constexpr size_t kMinFloorBins = 16;            // rule 5
constexpr size_t kMinSpectrumBins = 16;
constexpr double kMaxSnrDb = 200.0;
constexpr double kMaxNoneConfidence = 0.49;  // rule 9: "none" stays below 0.5
constexpr int kLatticeDenominator = 3;       // rule 9: the leader's lattice m·f/q, q ≤ 3

enum FamilyIndex { kBpfo = 0, kBpfi = 1, kBsf2 = 2, kFtf = 3, kNumFamilies = 4 };
constexpr const char* kFamilyLabel[kNumFamilies] = {"BPFO", "BPFI", "2xBSF", "FTF"};

struct Line {
  int family;
  int order;
  double hz;
};

struct Mask {
  double lo_hz, hi_hz;
  std::string label;  // "3× shaft", "7/2× shaft", "2× mains", "bpfo 3/2" (after "at ")
};

// What one analysis pass yields for every family, before the verdict.
struct FamilyResults {
  std::vector<PeakFinding> peaks[kNumFamilies];
  std::vector<SidebandFinding> sidebands[kNumFamilies];
  FamilyEvidence evidence[kNumFamilies];
};

// One window search (rule 4) with its floor and SNR (rule 5).
struct WindowResult {
  bool searched = false;  // the window held at least one unmasked bin
  bool peak = false;      // a local maximum was found
  double hz = 0, amplitude = 0, floor = 0, snr_db = 0;
};

struct Track {
  bool tracked = false;
  bool established = false;
  double slip = 0;
  double fundamental_hz = 0;
};

std::string Fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

void AddNote(std::string* note, const std::string& text) {
  if (!note->empty()) *note += "; ";
  *note += text;
}

// 20 log10(a/b) for a, b > 0.
double ToDbRatio(double a, double b) { return 20.0 * std::log10(a / b); }

double SnrDb(double peak, double floor) {
  if (!(floor > 0)) return peak > 0 ? kMaxSnrDb : 0.0;
  if (!(peak > 0)) return -kMaxSnrDb;
  return std::clamp(20.0 * std::log10(peak / floor), -kMaxSnrDb, kMaxSnrDb);
}

class Analyzer {
 public:
  // `explained`: further masks, the lattice of a leading family (rule 9), for a second pass.
  Analyzer(const SpectrumView& ses, const FaultFrequencySet& f, const AnalysisOptions& o,
           const std::vector<Mask>& explained = {})
      : a_(ses.amplitude), n_(ses.size), df_(ses.resolution_hz), o_(o), explained_(explained) {
    nominal_[kBpfo] = f.bpfo_hz;
    nominal_[kBpfi] = f.bpfi_hz;
    nominal_[kBsf2] = 2.0 * f.bsf_hz;
    nominal_[kFtf] = f.ftf_hz;
    shaft_hz_ = f.shaft_hz;
    end_hz_ = static_cast<double>(n_ - 1) * df_;
    BuildMasks();
  }

  void Run(FamilyResults* out) const;
  double nominal(int family) const { return nominal_[family]; }
  double end_hz() const { return end_hz_; }
  double df() const { return df_; }
  double TrackHalfWidth(double hz) const {
    return std::max(kMinHalfWidthBins * df_, kCentreBins * df_ + o_.track_tolerance * hz);
  }

 private:
  void BuildMasks();
  int OrdersBelowEnd(int family) const {
    return static_cast<int>(std::min<double>(o_.harmonics, std::floor(end_hz_ / nominal_[family])));
  }
  std::vector<Line> OtherLines(const Track* tracks) const;
  bool ShapeWindow(int family, int order, double centre, const std::vector<Line>& lines,
                   double* lo, double* hi, std::string* note) const;
  const Mask* MaskAt(double hz) const;
  WindowResult Search(double centre, double lo, double hi) const;
  double Floor(double centre, size_t ex_lo, size_t ex_hi) const;
  double Strength(double snr_db) const {
    const double x = (snr_db - o_.evidence_zero_snr_db) /
                     (o_.evidence_full_snr_db - o_.evidence_zero_snr_db);
    return std::clamp(x, 0.0, 1.0);
  }
  double CoincidenceHz(double hz) const {
    return std::max(kMinHalfWidthBins * df_, o_.track_tolerance * hz);
  }
  const double* a_;
  size_t n_;
  double df_;
  const AnalysisOptions& o_;
  std::vector<Mask> explained_;
  double nominal_[kNumFamilies];
  double shaft_hz_ = 0, end_hz_ = 0;
  std::vector<Mask> masks_;
  std::vector<int> mask_of_bin_;  // index into masks_, −1 if unmasked
};

void Analyzer::BuildMasks() {
  // Harmonics k·base/divisor, k = 1, 2, … (k not a multiple of divisor when divisor > 1: those are
  // the integer orders, added first).
  const auto add = [this](double base_hz, int divisor, double rel, const char* kind) {
    const double step = base_hz / divisor;
    for (int k = 1; k * step <= end_hz_ + base_hz; ++k) {
      if (divisor > 1 && k % divisor == 0) continue;
      const double c = k * step;
      const double g = std::max(kMinHalfWidthBins * df_, rel * c);
      const std::string order =
          divisor > 1 ? std::to_string(k) + "/" + std::to_string(divisor) : std::to_string(k);
      masks_.push_back({c - g, c + g, order + "× " + kind});
    }
  };
  add(shaft_hz_, 1, o_.shaft_speed_tolerance, "shaft");
  if (o_.line_frequency_hz > 0) add(o_.line_frequency_hz, 1, kLineGuardRel, "mains");
  if (o_.mask_half_shaft_orders) add(shaft_hz_, 2, o_.shaft_speed_tolerance, "shaft");
  masks_.insert(masks_.end(), explained_.begin(), explained_.end());
  mask_of_bin_.assign(n_, -1);
  for (size_t m = 0; m < masks_.size(); ++m) {
    const double lo = std::max(0.0, std::ceil(masks_[m].lo_hz / df_ - 1e-9));
    const double hi = std::min(static_cast<double>(n_ - 1), std::floor(masks_[m].hi_hz / df_ + 1e-9));
    for (double k = lo; k <= hi; k += 1.0) {
      if (mask_of_bin_[static_cast<size_t>(k)] < 0) {
        mask_of_bin_[static_cast<size_t>(k)] = static_cast<int>(m);
      }
    }
  }
}

const Mask* Analyzer::MaskAt(double hz) const {
  for (const Mask& m : masks_) {
    if (hz >= m.lo_hz && hz <= m.hi_hz) return &m;
  }
  return nullptr;
}

std::vector<Line> Analyzer::OtherLines(const Track* tracks) const {
  std::vector<Line> lines;
  for (int fam = 0; fam < kNumFamilies; ++fam) {
    const double f = (tracks != nullptr && tracks[fam].tracked) ? tracks[fam].fundamental_hz
                                                                : nominal_[fam];
    const int orders = fam == kFtf ? o_.harmonics
                                   : std::max(o_.harmonics, static_cast<int>(end_hz_ / f) + 1);
    for (int m = 1; m <= orders && m * f <= end_hz_ + f; ++m) lines.push_back({fam, m, m * f});
  }
  return lines;
}

// Rule 3: cuts [lo, hi] at the midpoint to any other family's line inside it; false if a line
// coincides with `centre` and has priority (lower order, or equal order and an earlier family).
// Sidebands pass order = INT_MAX, so every harmonic has priority over them.
bool Analyzer::ShapeWindow(int family, int order, double centre, const std::vector<Line>& lines,
                           double* lo, double* hi, std::string* note) const {
  const double coincide = CoincidenceHz(centre);
  for (const Line& l : lines) {
    if (l.family == family || l.hz <= *lo || l.hz >= *hi) continue;
    const std::string name = std::string(kFaultFamilies[l.family]) + "×" + std::to_string(l.order);
    if (std::fabs(l.hz - centre) <= coincide) {
      // Both families may claim the line; rule 9's explaining away decides whose it is.
      AddNote(note, "coincides with " + name);
      continue;
    }
    const double mid = 0.5 * (l.hz + centre);
    if (l.hz < centre) {
      *lo = std::max(*lo, mid);
    } else {
      *hi = std::min(*hi, mid);
    }
    AddNote(note, "cut by " + name);
  }
  return true;
}

double Analyzer::Floor(double centre, size_t ex_lo, size_t ex_hi) const {
  double w = o_.floor_window_hz > 0
                 ? o_.floor_window_hz
                 : std::max(kDefaultFloorMinHz, kDefaultFloorFraction * centre);
  std::vector<double> values;
  for (;;) {
    values.clear();
    const double klo = std::max(1.0, std::ceil((centre - w) / df_));
    const double khi = std::min(static_cast<double>(n_ - 1), std::floor((centre + w) / df_));
    for (double kd = klo; kd <= khi; kd += 1.0) {
      const size_t k = static_cast<size_t>(kd);
      if (k >= ex_lo && k <= ex_hi) continue;
      values.push_back(a_[k]);
    }
    const bool whole = klo <= 1.0 && khi >= static_cast<double>(n_ - 1);
    if (values.size() >= kMinFloorBins || whole) break;
    w *= 2.0;
  }
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  double median = values[mid];
  if (values.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(values.begin(), values.begin() + mid));
  }
  return median;
}

WindowResult Analyzer::Search(double centre, double lo, double hi) const {
  WindowResult r;
  const double klo = std::max(1.0, std::ceil(lo / df_ - 1e-9));
  const double khi = std::min(static_cast<double>(n_ - 1), std::floor(hi / df_ + 1e-9));
  if (klo > khi) return r;
  const size_t k_lo = static_cast<size_t>(klo), k_hi = static_cast<size_t>(khi);
  size_t best = 0, best_any = 0;
  bool have_any = false;
  for (size_t k = k_lo; k <= k_hi; ++k) {
    if (mask_of_bin_[k] >= 0) continue;
    if (!have_any || a_[k] > a_[best_any]) best_any = k;
    have_any = true;
    const bool local = a_[k] >= a_[k - 1] && (k + 1 >= n_ || a_[k] >= a_[k + 1]);
    if (local && (!r.peak || a_[k] > a_[best])) {
      best = k;
      r.peak = true;
    }
  }
  if (!have_any) return r;
  r.searched = true;
  if (!r.peak) best = best_any;
  double delta = 0.0, height = a_[best];
  if (r.peak && best >= 1 && best + 1 < n_) {
    const double am = a_[best - 1], b = a_[best], ap = a_[best + 1];
    const double denom = am - 2.0 * b + ap;
    if (denom < 0.0) {
      delta = std::clamp(0.5 * (am - ap) / denom, -0.5, 0.5);
      height = b - 0.25 * (am - ap) * delta;
    }
  }
  r.hz = (static_cast<double>(best) + delta) * df_;
  r.amplitude = height;
  r.floor = Floor(centre, k_lo, k_hi);
  r.snr_db = SnrDb(height, r.floor);
  return r;
}

void Analyzer::Run(FamilyResults* out) const {
  const double tol = o_.slip_tolerance;
  // --- first pass (rules 3–5) ---
  std::vector<PeakFinding> pass1[kNumFamilies];
  std::vector<bool> found1[kNumFamilies];
  const std::vector<Line> nominal_lines = OtherLines(nullptr);
  for (int fam = 0; fam < kNumFamilies; ++fam) {
    const double f = nominal_[fam];
    for (int n = 1; n <= OrdersBelowEnd(fam); ++n) {
      PeakFinding p;
      p.family = kFaultFamilies[fam];
      p.order = n;
      p.expected_hz = n * f;
      const double half = std::max(tol * p.expected_hz, kMinHalfWidthBins * df_);
      double lo = p.expected_hz - half, hi = p.expected_hz + half;
      bool ok = ShapeWindow(fam, n, p.expected_hz, nominal_lines, &lo, &hi, &p.note);
      WindowResult w;
      if (ok) w = Search(p.expected_hz, lo, hi);
      p.found_hz = w.hz;
      p.amplitude = w.amplitude;
      p.snr_db = w.snr_db;
      p.found = ok && w.peak && w.snr_db >= o_.snr_threshold_db;
      if (ok && !w.searched) AddNote(&p.note, "window masked");
      if (ok && w.searched && !p.found) AddNote(&p.note, w.peak ? "below threshold" : "no peak");
      pass1[fam].push_back(p);
      found1[fam].push_back(p.found);
    }
  }

  // --- tracks (rule 6) ---
  Track tracks[kNumFamilies];
  for (int fam = 0; fam < kNumFamilies; ++fam) {
    const double f = nominal_[fam];
    const std::vector<PeakFinding>& ps = pass1[fam];
    double best_strength = -1.0;
    size_t best_members = 0;
    std::vector<size_t> best_cluster;
    for (size_t i = 0; i < ps.size(); ++i) {
      if (!ps[i].found) continue;
      const double si = ps[i].found_hz / ps[i].expected_hz - 1.0;
      std::vector<size_t> cluster;
      double strength = 0.0;
      for (size_t j = 0; j < ps.size(); ++j) {
        if (!ps[j].found) continue;
        const double sj = ps[j].found_hz / ps[j].expected_hz - 1.0;
        const double agree =
            kConsistencyBins * df_ * (1.0 / (ps[i].order * f) + 1.0 / (ps[j].order * f)) +
            kConsistencyRel;
        if (std::fabs(si - sj) <= agree) {
          cluster.push_back(j);
          strength += Strength(ps[j].snr_db);
        }
      }
      if (strength > best_strength + 1e-12 ||
          (std::fabs(strength - best_strength) <= 1e-12 && cluster.size() > best_members)) {
        best_strength = strength;
        best_members = cluster.size();
        best_cluster = cluster;
      }
    }
    if (best_cluster.empty()) continue;
    double sw = 0.0, sws = 0.0;
    for (size_t j : best_cluster) {
      const double w = ps[j].order * std::max(Strength(ps[j].snr_db), 0.05);
      sw += w;
      sws += w * (ps[j].found_hz / ps[j].expected_hz - 1.0);
    }
    tracks[fam].tracked = true;
    tracks[fam].established = best_cluster.size() >= 2;
    tracks[fam].slip = sws / sw;
    tracks[fam].fundamental_hz = f * (1.0 + tracks[fam].slip);
  }

  // --- second pass along the tracks (rule 6) ---
  const std::vector<Line> tracked_lines = OtherLines(tracks);
  std::vector<PeakFinding> final_peaks[kNumFamilies];
  for (int fam = 0; fam < kNumFamilies; ++fam) {
    if (!tracks[fam].tracked) {
      final_peaks[fam] = pass1[fam];
      continue;
    }
    const double thr =
        tracks[fam].established ? o_.tracked_snr_threshold_db : o_.snr_threshold_db;
    for (size_t i = 0; i < pass1[fam].size(); ++i) {
      const PeakFinding& first = pass1[fam][i];
      PeakFinding p;
      p.family = first.family;
      p.order = first.order;
      p.expected_hz = first.expected_hz;
      const double centre = p.order * tracks[fam].fundamental_hz;
      const double half = TrackHalfWidth(centre);
      double lo = centre - half, hi = centre + half;
      bool ok = ShapeWindow(fam, p.order, centre, tracked_lines, &lo, &hi, &p.note);
      const Mask* at = MaskAt(centre);
      if (at != nullptr) {
        AddNote(&p.note, "at " + at->label);
        ok = false;
      }
      WindowResult w;
      if (ok || at != nullptr) w = Search(centre, lo, hi);
      p.found_hz = w.hz;
      p.amplitude = w.amplitude;
      p.snr_db = w.snr_db;
      p.found = ok && w.peak && w.snr_db >= thr;
      if (ok && !w.searched) AddNote(&p.note, "window masked");
      if (ok && w.searched && !p.found) {
        AddNote(&p.note, w.peak ? "below threshold" : "no peak");
      }
      if (!p.found && found1[fam][i] && std::fabs(first.found_hz - p.found_hz) > df_) {
        AddNote(&p.note, "off track: " + Fmt("%.1f dB", first.snr_db) + " at " +
                             Fmt("%.2f Hz", first.found_hz) + " in the slip window");
      }
      final_peaks[fam].push_back(p);
    }
  }

  // --- sidebands (rule 7) ---
  double sideband_strength[kNumFamilies] = {0, 0, 0, 0};
  int sidebands_found[kNumFamilies] = {0, 0, 0, 0};
  int sidebands_checked[kNumFamilies] = {0, 0, 0, 0};
  for (int fam : {static_cast<int>(kBpfi), static_cast<int>(kBsf2)}) {
    const bool shaft = fam == kBpfi;
    const double spacing_nominal = shaft ? shaft_hz_ : nominal_[kFtf];
    const double spacing = shaft ? shaft_hz_
                                 : (tracks[kFtf].tracked ? tracks[kFtf].fundamental_hz
                                                         : nominal_[kFtf]);
    const double spacing_rel =
        shaft ? o_.shaft_speed_tolerance : (tracks[kFtf].tracked ? o_.track_tolerance : tol);
    const int harmonics =
        std::min(o_.sideband_harmonics, static_cast<int>(final_peaks[fam].size()));
    for (int h = 1; h <= harmonics; ++h) {
      const PeakFinding& c = final_peaks[fam][h - 1];
      double centre, centre_uncertainty;
      if (c.found) {
        centre = c.found_hz;
        centre_uncertainty = kCentreBins * df_;
      } else if (tracks[fam].tracked) {
        centre = h * tracks[fam].fundamental_hz;
        centre_uncertainty = TrackHalfWidth(centre);
      } else {
        centre = c.expected_hz;
        centre_uncertainty = tol * centre;
      }
      for (int j = -o_.sideband_orders; j <= o_.sideband_orders; ++j) {
        if (j == 0) continue;
        SidebandFinding s;
        s.family = kFaultFamilies[fam];
        s.harmonic = h;
        s.offset = j;
        s.spacing = shaft ? "shaft" : "cage";
        s.expected_hz = c.expected_hz + j * spacing_nominal;
        const double sc = centre + j * spacing;
        if (!(s.expected_hz > df_) || !(sc > df_) || sc >= end_hz_) continue;
        const double half = std::max(kMinHalfWidthBins * df_,
                                     centre_uncertainty + std::abs(j) * spacing * spacing_rel);
        double lo = sc - half, hi = sc + half;
        bool ok = ShapeWindow(fam, std::numeric_limits<int>::max(), sc, tracked_lines, &lo, &hi,
                              &s.note);
        const Mask* at = MaskAt(sc);
        if (at != nullptr) {
          AddNote(&s.note, "at " + at->label);
          ok = false;
        }
        const WindowResult w = Search(sc, lo, hi);
        s.found_hz = w.hz;
        s.amplitude = w.amplitude;
        s.snr_db = w.snr_db;
        s.found = ok && tracks[fam].tracked && w.peak && w.snr_db >= o_.tracked_snr_threshold_db;
        if (!tracks[fam].tracked) {
          AddNote(&s.note, std::string("no ") + kFaultFamilies[fam] + " track: not counted");
        } else if (ok && !s.found) {
          AddNote(&s.note, w.peak ? "below threshold" : "no peak");
        }
        ++sidebands_checked[fam];
        if (s.found) {
          ++sidebands_found[fam];
          sideband_strength[fam] += Strength(s.snr_db);
        }
        out->sidebands[fam].push_back(s);
      }
    }
  }

  // --- evidence (rule 8) ---
  FamilyEvidence ev[kNumFamilies];
  double harmonic_evidence[kNumFamilies];
  for (int fam = 0; fam < kNumFamilies; ++fam) {
    FamilyEvidence& e = ev[fam];
    e.family = kFaultFamilies[fam];
    e.harmonics_checked = static_cast<int>(final_peaks[fam].size());
    double sum_strength = 0.0, sum_snr = 0.0;
    for (const PeakFinding& p : final_peaks[fam]) {
      if (!p.found) continue;
      ++e.harmonics_found;
      sum_strength += Strength(p.snr_db);
      sum_snr += p.snr_db;
      e.amplitude_sum += p.amplitude;
    }
    if (e.harmonics_found == 1) sum_strength *= o_.isolated_harmonic_factor;
    harmonic_evidence[fam] = sum_strength;
    e.mean_snr_db = e.harmonics_found > 0 ? sum_snr / e.harmonics_found : 0.0;
    e.sidebands_found = sidebands_found[fam];
    e.sidebands_checked = sidebands_checked[fam];
    e.tracked = tracks[fam].tracked;
    e.slip = tracks[fam].slip;
    e.fundamental_hz = tracks[fam].fundamental_hz;
  }
  ev[kBpfi].support = std::min(1.0, sideband_strength[kBpfi] / o_.support_full_evidence);
  ev[kBsf2].support = std::min(
      1.0, (sideband_strength[kBsf2] + harmonic_evidence[kFtf]) / o_.support_full_evidence);
  const double m = o_.unsupported_factor;
  ev[kBpfo].score = harmonic_evidence[kBpfo];
  ev[kBpfi].score = harmonic_evidence[kBpfi] * (m + (1.0 - m) * ev[kBpfi].support);
  ev[kBsf2].score = harmonic_evidence[kBsf2] * (m + (1.0 - m) * ev[kBsf2].support);
  ev[kFtf].score = harmonic_evidence[kFtf];

  for (int fam = 0; fam < kNumFamilies; ++fam) {
    out->peaks[fam] = std::move(final_peaks[fam]);
    out->evidence[fam] = ev[fam];
  }
}

// Rule 9's lattice of a leading family with track fundamental f: m·f/q for q = 1 … kLatticeDenominator,
// every m (each point once, at its lowest q), each ± the tracked window.
std::vector<Mask> LeaderLattice(const Analyzer& an, int family, double f) {
  std::vector<Mask> masks;
  for (int q = 1; q <= kLatticeDenominator; ++q) {
    for (int m = 1; m * f / q <= an.end_hz() + f; ++m) {
      bool lower = false;
      for (int d = 1; d < q; ++d) lower = lower || (m * d) % q == 0;
      if (lower) continue;  // m/q reduces to a smaller denominator, already in the lattice
      const double c = m * f / q;
      const double g = an.TrackHalfWidth(c);
      const std::string order = q == 1 ? std::to_string(m) : std::to_string(m) + "/" + std::to_string(q);
      masks.push_back({c - g, c + g, std::string(kFaultFamilies[family]) + " " + order + "×"});
    }
  }
  return masks;
}

// Rule 9: the candidates' weight in the competition for the verdict.
double CompetitorWeight(const FamilyEvidence& e, double min_evidence) {
  return e.amplitude_sum * std::clamp(e.score / min_evidence, 0.0, 1.0);
}

void Decide(const SpectrumView& ses, const FaultFrequencySet& f, const AnalysisOptions& o,
            FaultDiagnosis* out) {
  const Analyzer first(ses, f, o);
  FamilyResults r;
  first.Run(&r);
  const int candidates[] = {kBpfo, kBpfi, kBsf2};
  // The leader: the largest summed harmonic amplitude among the families with a score of at least
  // min_evidence; if none has it, the highest score (a "none" verdict, for the explanation).
  int lead = -1;
  for (int fam : candidates) {
    if (r.evidence[fam].score < o.min_evidence) continue;
    if (lead < 0 || r.evidence[fam].amplitude_sum > r.evidence[lead].amplitude_sum) lead = fam;
  }
  bool diagnosed = lead >= 0;
  if (!diagnosed) {
    lead = kBpfo;
    for (int fam : candidates) {
      if (r.evidence[fam].score > r.evidence[lead].score) lead = fam;
    }
  }
  // Explaining away: with an established track, the other families are analysed again with the
  // leader's lattice masked, and their results replace the first ones.
  int explained_lines = 0;
  if (diagnosed && r.evidence[lead].tracked) {
    const std::vector<Mask> lattice = LeaderLattice(first, lead, r.evidence[lead].fundamental_hz);
    const Analyzer second(ses, f, o, lattice);
    FamilyResults r2;
    second.Run(&r2);
    for (int fam = 0; fam < kNumFamilies; ++fam) {
      if (fam == lead) continue;
      for (size_t i = 0; i < r.peaks[fam].size() && i < r2.peaks[fam].size(); ++i) {
        const PeakFinding& before = r.peaks[fam][i];
        if (!before.found) continue;
        for (const Mask& m : lattice) {
          if (before.found_hz >= m.lo_hz && before.found_hz <= m.hi_hz) {
            ++explained_lines;
            AddNote(&r2.peaks[fam][i].note, "the line at " + Fmt("%.2f Hz", before.found_hz) +
                                                " is " + m.label + ", explained away");
            break;
          }
        }
      }
      r.peaks[fam] = std::move(r2.peaks[fam]);
      r.sidebands[fam] = std::move(r2.sidebands[fam]);
      r.evidence[fam] = r2.evidence[fam];
    }
  }
  int second = -1;
  double second_weight = 0.0;
  for (int fam : candidates) {
    if (fam == lead) continue;
    const double w = CompetitorWeight(r.evidence[fam], o.min_evidence);
    if (second < 0 || w > second_weight) {
      second = fam;
      second_weight = w;
    }
  }
  const FamilyEvidence& le = r.evidence[lead];
  const double s_lead = le.score;
  const double strength = 1.0 - std::exp(-s_lead / o.evidence_scale);
  const double lead_weight = diagnosed ? le.amplitude_sum : CompetitorWeight(le, o.min_evidence);
  double margin = 1.0;
  if (!(lead_weight > 0.0)) {
    margin = 0.0;
  } else if (second_weight > 0.0) {
    margin = std::clamp((lead_weight / second_weight - 1.0) / (o.clear_ratio - 1.0), 0.0, 1.0);
  }
  // A leader that does not outweigh the runner-up is no diagnosis: the evidence conflicts.
  const bool conflicting = diagnosed && margin <= 0.0;
  if (conflicting) diagnosed = false;
  FaultDiagnosis d;
  d.fault = diagnosed ? FaultForFamily(kFaultFamilies[lead]) : "none";
  d.confidence = strength * margin;
  if (!diagnosed) d.confidence = std::min(d.confidence, kMaxNoneConfidence);

  // --- explanation ---
  std::ostringstream x;
  const auto family_phrase = [&](const FamilyEvidence& e, int fam) {
    std::ostringstream s;
    s << kFamilyLabel[fam];
    if (e.tracked) {
      s << " at " << Fmt("%.2f", e.fundamental_hz) << " Hz (" << Fmt("%+.2f", 100.0 * e.slip)
        << " % from " << Fmt("%.2f", first.nominal(fam)) << " Hz)";
    }
    s << " with " << e.harmonics_found << " of " << e.harmonics_checked << " harmonics"
      << (e.harmonics_found > 0 ? ", mean " + Fmt("%.1f", e.mean_snr_db) + " dB" : "");
    return s.str();
  };
  if (diagnosed) {
    static const char* const kName[] = {"Outer-race fault", "Inner-race fault", "Ball fault"};
    x << kName[lead] << ": " << family_phrase(le, lead);
    if (lead == kBpfi) {
      x << (le.sidebands_found > 0
                ? ", and " + std::to_string(le.sidebands_found) + " of " +
                      std::to_string(le.sidebands_checked) +
                      " shaft-rate sidebands (load-zone modulation)"
                : ", but no shaft-rate sidebands, which an inner-race fault under a fixed load "
                  "usually shows");
    } else if (lead == kBsf2) {
      x << ", " << le.sidebands_found << " of " << le.sidebands_checked
        << " cage-rate sidebands and " << r.evidence[kFtf].harmonics_found << " FTF harmonics";
    }
    x << " (score " << Fmt("%.2f", s_lead) << ").";
    if (explained_lines > 0) {
      x << " " << explained_lines << (explained_lines > 1 ? " lines" : " line")
        << " of other families " << (explained_lines > 1 ? "lie" : "lies") << " on its lattice (multiples of " << kFamilyLabel[lead]
        << "/1, /2, /3) and " << (explained_lines > 1 ? "are" : "is") << " attributed to it.";
    }
    const FamilyEvidence& se = r.evidence[second];
    if (margin >= 1.0) {
      x << " No other fault family comes close";
      if (second_weight > 0) {
        x << " (next: " << kFamilyLabel[second] << ", lines " << Fmt("%.1f", ToDbRatio(lead_weight, second_weight))
          << " dB weaker)";
      }
      x << ".";
    } else {
      x << " " << kFamilyLabel[second] << " is nearly as strong (score " << Fmt("%.2f", se.score)
        << ", lines " << Fmt("%.1f", ToDbRatio(lead_weight, second_weight))
        << " dB weaker), so the call is uncertain.";
    }
  } else if (conflicting) {
    const FamilyEvidence& se = r.evidence[second];
    x << "Conflicting evidence: " << family_phrase(le, lead) << " (score " << Fmt("%.2f", s_lead)
      << ") does not outweigh " << kFamilyLabel[second] << " (score " << Fmt("%.2f", se.score)
      << ", lines " << Fmt("%.1f", ToDbRatio(second_weight, lead_weight))
      << " dB stronger), so no fault is diagnosed.";
  } else if (s_lead <= 0.0) {
    x << "No fault family shows harmonics above the local floor: the envelope spectrum indicates "
         "no bearing fault.";
  } else {
    x << "No fault family reaches the evidence minimum " << Fmt("%.2f", o.min_evidence)
      << "; the strongest hint is " << family_phrase(le, lead) << " (score "
      << Fmt("%.2f", s_lead) << "), too little for a diagnosis.";
  }
  d.explanation = x.str();
  for (int fam = 0; fam < kNumFamilies; ++fam) {
    d.peaks.insert(d.peaks.end(), r.peaks[fam].begin(), r.peaks[fam].end());
    d.sidebands.insert(d.sidebands.end(), r.sidebands[fam].begin(), r.sidebands[fam].end());
    d.evidence.push_back(r.evidence[fam]);
  }
  *out = std::move(d);
}

}  // namespace

const char* FaultForFamily(const std::string& family) {
  if (family == "bpfo") return "outer_race";
  if (family == "bpfi") return "inner_race";
  if (family == "bsf2") return "ball";
  return "none";
}

bool FaultFrequencySet::IsValid(std::string* error) const {
  const struct {
    const char* name;
    double value;
  } fields[] = {{"f.bpfo_hz", bpfo_hz},
                {"f.bpfi_hz", bpfi_hz},
                {"f.bsf_hz", bsf_hz},
                {"f.ftf_hz", ftf_hz},
                {"f.shaft_hz", shaft_hz}};
  for (const auto& field : fields) {
    if (!(field.value > 0.0) || !std::isfinite(field.value)) {
      std::ostringstream m;
      m << field.name << " = " << field.value << ": must be a positive, finite frequency (Hz)";
      return Fail(error, m.str());
    }
  }
  return true;
}

bool AnalysisOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!(slip_tolerance > 0.0 && slip_tolerance < 0.5)) {
    m << "options.slip_tolerance = " << slip_tolerance
      << ": must lie in (0, 0.5) (a relative window, default 0.02 = ±2 %)";
  } else if (harmonics < 1 || harmonics > 100) {
    m << "options.harmonics = " << harmonics << ": must lie in [1, 100] (default 5)";
  } else if (sideband_orders < 0 || sideband_orders > 10) {
    m << "options.sideband_orders = " << sideband_orders << ": must lie in [0, 10] (default 2)";
  } else if (sideband_harmonics < 0 || sideband_harmonics > 100) {
    m << "options.sideband_harmonics = " << sideband_harmonics
      << ": must lie in [0, 100] (default 3)";
  } else if (!(floor_window_hz >= 0.0) || !finite(floor_window_hz)) {
    m << "options.floor_window_hz = " << floor_window_hz
      << ": must be finite and ≥ 0 Hz (0: the default window)";
  } else if (!(snr_threshold_db >= 0.0 && snr_threshold_db <= 100.0)) {
    m << "options.snr_threshold_db = " << snr_threshold_db << ": must lie in [0, 100] dB";
  } else if (!(tracked_snr_threshold_db >= 0.0 && tracked_snr_threshold_db <= snr_threshold_db)) {
    m << "options.tracked_snr_threshold_db = " << tracked_snr_threshold_db
      << ": must lie in [0, options.snr_threshold_db = " << snr_threshold_db << "] dB";
  } else if (!(track_tolerance > 0.0 && track_tolerance <= slip_tolerance)) {
    m << "options.track_tolerance = " << track_tolerance
      << ": must lie in (0, options.slip_tolerance = " << slip_tolerance << "]";
  } else if (!(shaft_speed_tolerance >= 0.0 && shaft_speed_tolerance < 0.05)) {
    m << "options.shaft_speed_tolerance = " << shaft_speed_tolerance << ": must lie in [0, 0.05)";
  } else if (!(line_frequency_hz >= 0.0) || !finite(line_frequency_hz)) {
    m << "options.line_frequency_hz = " << line_frequency_hz
      << ": must be finite and ≥ 0 Hz (0: no mains masking)";
  } else if (!finite(evidence_zero_snr_db)) {
    m << "options.evidence_zero_snr_db = " << evidence_zero_snr_db << ": must be finite";
  } else if (!(evidence_full_snr_db > evidence_zero_snr_db) || !finite(evidence_full_snr_db)) {
    m << "options.evidence_full_snr_db = " << evidence_full_snr_db
      << ": must be finite and above options.evidence_zero_snr_db = " << evidence_zero_snr_db;
  } else if (!(isolated_harmonic_factor >= 0.0 && isolated_harmonic_factor <= 1.0)) {
    m << "options.isolated_harmonic_factor = " << isolated_harmonic_factor
      << ": must lie in [0, 1]";
  } else if (!(unsupported_factor >= 0.0 && unsupported_factor <= 1.0)) {
    m << "options.unsupported_factor = " << unsupported_factor << ": must lie in [0, 1]";
  } else if (!(support_full_evidence > 0.0) || !finite(support_full_evidence)) {
    m << "options.support_full_evidence = " << support_full_evidence
      << ": must be positive and finite";
  } else if (!(min_evidence > 0.0) || !finite(min_evidence)) {
    m << "options.min_evidence = " << min_evidence << ": must be positive and finite";
  } else if (!(evidence_scale > 0.0) || !finite(evidence_scale)) {
    m << "options.evidence_scale = " << evidence_scale << ": must be positive and finite";
  } else if (!(clear_ratio > 1.0) || !finite(clear_ratio)) {
    m << "options.clear_ratio = " << clear_ratio << ": must be finite and above 1";
  } else {
    return true;
  }
  return Fail(error, m.str());
}

bool AnalyzeFaultFrequencies(const SpectrumView& ses, const FaultFrequencySet& f,
                             const AnalysisOptions& options, FaultDiagnosis* out,
                             std::string* error) {
  if (out == nullptr) return Fail(error, "AnalyzeFaultFrequencies: out is null");
  if (!options.IsValid(error)) return false;
  std::ostringstream m;
  if (ses.amplitude == nullptr) return Fail(error, "ses.amplitude is null");
  if (ses.size < kMinSpectrumBins) {
    m << "ses.size = " << ses.size << ": the spectrum needs at least " << kMinSpectrumBins
      << " bins";
    return Fail(error, m.str());
  }
  if (!(ses.resolution_hz > 0.0) || !std::isfinite(ses.resolution_hz)) {
    m << "ses.resolution_hz = " << ses.resolution_hz << ": must be positive and finite (Hz/bin)";
    return Fail(error, m.str());
  }
  for (size_t k = 0; k < ses.size; ++k) {
    const double v = ses.amplitude[k];
    if (!std::isfinite(v)) {
      m << "ses.amplitude[" << k << "] = " << v << ": amplitudes must be finite";
      return Fail(error, m.str());
    }
    if (v < 0.0) {
      m << "ses.amplitude[" << k << "] = " << v
        << " is negative: SES amplitudes are magnitudes (≥ 0)";
      return Fail(error, m.str());
    }
  }
  if (!f.IsValid(error)) return false;
  const double end_hz = static_cast<double>(ses.size - 1) * ses.resolution_hz;
  const struct {
    const char* name;
    double hz;
  } fundamentals[] = {{"f.bpfo_hz", f.bpfo_hz},
                      {"f.bpfi_hz", f.bpfi_hz},
                      {"2·f.bsf_hz", 2.0 * f.bsf_hz},
                      {"f.ftf_hz", f.ftf_hz}};
  for (const auto& fund : fundamentals) {
    if (!(fund.hz < end_hz)) {
      m << fund.name << " = " << fund.hz << " Hz is not below the spectrum's end " << end_hz
        << " Hz ((ses.size − 1)·ses.resolution_hz)";
      return Fail(error, m.str());
    }
  }
  if (ses.resolution_hz > 0.25 * f.ftf_hz) {
    m << "ses.resolution_hz = " << ses.resolution_hz
      << " Hz is too coarse: cage-rate sidebands need at most f.ftf_hz/4 = " << 0.25 * f.ftf_hz
      << " Hz";
    return Fail(error, m.str());
  }
  Decide(ses, f, options, out);
  return true;
}

}  // namespace bearingcal
