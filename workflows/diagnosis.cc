#include "workflows/diagnosis.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "signal/spectrum.h"

namespace bearingcal {
namespace {

double HighestFamilyHz(const FaultFrequencies& f) {
  return std::max({f.bpfo_hz, f.bpfi_hz, 2.0 * f.bsf_hz});
}

}  // namespace

bool DiagnoseOptions::IsValid(std::string* error) const {
  if (harmonics < 1 || harmonics > 20) {
    if (error) *error = "harmonics must lie in [1, 20] (default 5)";
    return false;
  }
  std::string method;
  double lo = 0.0, hi = 0.0;
  if (!ParseBandSpec(band, &method, &lo, &hi, error)) return false;
  return analysis.IsValid(error);
}

bool DiagnoseRecording(const Recording& rec, const BearingGeometry& bearing,
                       const DiagnoseOptions& options, DiagnoseResult* out, std::string* error) {
  return DiagnoseRecordingInBlocks(rec, 1, nullptr, bearing, options, out, error);
}

namespace {

// The band of `spec` ("protrugram", "kurtogram" or "fixed:LO:HI") on the signal x of `rec`.
bool SelectBand(const std::vector<double>& x, const Recording& rec, const std::string& spec,
                double ses_max_hz, BandSelection* band, std::string* error) {
  std::string method, why;
  double lo = 0.0, hi = 0.0;
  if (!ParseBandSpec(spec, &method, &lo, &hi, error)) return false;
  bool ok = false;
  if (method == "protrugram") {
    ProtrugramOptions po;
    po.envelope_max_hz = ses_max_hz;
    ok = SelectBandProtrugram(x, rec.fs_hz, po, band, &why);
  } else if (method == "kurtogram") {
    ok = SelectBandKurtogram(x, rec.fs_hz, KurtogramOptions(), band, &why);
  } else {
    ok = FixedBand(lo, hi, rec.fs_hz, band, &why);
  }
  if (!ok && error) *error = rec.source + ": band selection (" + method + "): " + why;
  return ok;
}

}  // namespace

bool DiagnoseRecordingInBlocks(const Recording& rec, int blocks, const BlockReader& next_block,
                               const BearingGeometry& bearing, const DiagnoseOptions& options,
                               DiagnoseResult* out, std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  if (blocks < 1 || (blocks > 1 && !next_block)) {
    if (error) *error = rec.source + ": internal: blocks = " + std::to_string(blocks) + " without a reader";
    return false;
  }
  if (!options.IsValid(error)) return false;
  if (!(rec.rpm > 0.0)) {
    if (error) {
      *error = rec.source + ": the shaft speed is unknown (no X<rec>RPM in the file and no option rpm); "
                            "give option rpm=R";
    }
    return false;
  }
  if (!(rec.fs_hz > 0.0)) {
    if (error) *error = rec.source + ": the sampling rate is unknown; give option fs_hz=F";
    return false;
  }
  *out = DiagnoseResult();
  out->record = rec.record;
  out->source = rec.source;
  out->channel = rec.channel;
  out->sha256 = rec.sha256;
  out->fs_hz = rec.fs_hz;
  out->rpm = rec.rpm;
  out->duration_s = static_cast<double>(std::max(rec.total_samples, rec.samples.size())) / rec.fs_hz;
  out->rpm_source = rec.rpm_source;
  out->rate_source = rec.rate_source;
  out->unit = SignalUnitName(rec.unit);
  out->frequencies = ComputeFaultFrequencies(bearing, rec.rpm);
  const FaultFrequencies& f = out->frequencies;
  const double top = HighestFamilyHz(f);
  const double nyquist = 0.5 * rec.fs_hz;
  if (top * 2.0 >= nyquist) {
    std::ostringstream m;
    m << rec.source << ": at " << rec.rpm << " rpm the fault frequencies (up to " << top
      << " Hz) are too close to the Nyquist frequency " << nyquist << " Hz of a " << rec.fs_hz
      << " Hz record for envelope analysis; check option fs_hz and option rpm";
    if (error) *error = m.str();
    return false;
  }
  // The SES range: the analysed harmonics and their ±2 shaft-rate sidebands.
  const double shaft_hz = rec.rpm / 60.0;
  const double ses_max = std::min(0.5 * nyquist, (options.harmonics + 0.5) * top + 2.5 * shaft_hz);

  // Band selection on the (optionally pre-whitened) signal.
  std::vector<double> x = rec.samples;
  PrewhitenWorkspace prewhiten;  // one scratch for every block
  if (options.prewhiten) CepstrumPrewhiten(x, &x, &prewhiten);
  if (!SelectBand(x, rec, options.band, ses_max, &out->band, error)) return false;
  std::string why;
  EnvelopeOptions eo;
  eo.band_lo_hz = out->band.lo_hz;
  eo.band_hi_hz = out->band.hi_hz;
  eo.window = options.window;
  eo.squared = true;
  eo.max_frequency_hz = ses_max;
  if (!ComputeEnvelopeSpectrum(x, rec.fs_hz, eo, &out->ses, &why)) {
    if (error) *error = rec.source + ": envelope spectrum: " + why;
    return false;
  }
  // The other blocks: the same band and options, their SES averaged with block 0's.
  EnvelopeSpectrum<double> block;
  for (int k = 1; k < blocks; ++k) {
    if (!next_block(k, &x, &why)) {
      if (error) *error = rec.source + ": block " + std::to_string(k) + ": " + why;
      return false;
    }
    if (x.size() != rec.samples.size()) {
      if (error) *error = rec.source + ": block " + std::to_string(k) + " has " +
                          std::to_string(x.size()) + " samples, not " +
                          std::to_string(rec.samples.size());
      return false;
    }
    if (options.prewhiten) CepstrumPrewhiten(x, &x, &prewhiten);
    if (!ComputeEnvelopeSpectrum(x, rec.fs_hz, eo, &block, &why)) {
      if (error) *error = rec.source + ": block " + std::to_string(k) + ": envelope spectrum: " + why;
      return false;
    }
    for (size_t i = 0; i < out->ses.amplitude.size(); ++i) out->ses.amplitude[i] += block.amplitude[i];
  }
  if (blocks > 1) {
    for (double& a : out->ses.amplitude) a /= blocks;
  }
  x.clear();
  x.shrink_to_fit();
  out->blocks = blocks;
  out->analysed_samples = rec.samples.size() * static_cast<size_t>(blocks);
  out->total_samples = std::max(rec.total_samples, out->analysed_samples);
  FaultFrequencySet set;
  set.bpfo_hz = f.bpfo_hz;
  set.bpfi_hz = f.bpfi_hz;
  set.bsf_hz = f.bsf_hz;
  set.ftf_hz = f.ftf_hz;
  set.shaft_hz = shaft_hz;
  AnalysisOptions ao = options.analysis;
  ao.harmonics = options.harmonics;
  const SpectrumView view{out->ses.amplitude.data(), out->ses.amplitude.size(),
                          out->ses.resolution_hz};
  if (!AnalyzeFaultFrequencies(view, set, ao, &out->diagnosis, &why)) {
    if (error) *error = rec.source + ": fault-frequency analysis: " + why;
    return false;
  }
  out->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

bool LoadAndDiagnoseRecording(const std::string& path, const ReadOptions& read_options,
                              const BearingGeometry& bearing, const DiagnoseOptions& options,
                              DiagnoseResult* result, std::string* error) {
  if (!options.IsValid(error)) return false;
  ReadOptions ro = read_options;
  ro.first_sample = 0;
  ro.max_samples = options.block_samples;
  ro.max_duration_s = 0;
  RecordingReader reader;
  Recording rec;
  if (!reader.Open(path, ro, &rec, error)) return false;
  const int blocks = rec.total_samples > rec.samples.size()
                         ? static_cast<int>(rec.total_samples / rec.samples.size())
                         : 1;
  const BlockReader next = [&](int k, std::vector<double>* samples, std::string* why) {
    return reader.ReadPart(static_cast<size_t>(k) * options.block_samples, samples, why);
  };
  return DiagnoseRecordingInBlocks(rec, blocks, next, bearing, options, result, error);
}

}  // namespace bearingcal
