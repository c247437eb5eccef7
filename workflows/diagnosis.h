// Envelope diagnosis of one recording: band selection, squared envelope spectrum, fault-frequency
// analysis (its JSON, table and plot are in reports/diagnosis_report.h).
//
// Pipeline (Randall & Antoni, MSSP 25 (2011) 485–520; Smith & Randall, MSSP 64–65 (2015)):
//   1. optional cepstrum pre-whitening;
//   2. the band: Protrugram (default), fast kurtogram, or a fixed LO:HI;
//   3. the squared envelope spectrum (SES) of that band, mean removed;
//   4. the BPFO, BPFI, 2×BSF and FTF families with their sidebands, and a verdict.
// The same signal/ functions serve simulated signals in calibration, so measured and simulated
// spectra are formed identically.
//
// Example:
//   Recording rec;  ReadRecording("130.mat", ReadOptions(), &rec, &error);
//   DiagnoseResult result;
//   DiagnoseRecording(rec, Skf6205(), DiagnoseOptions(), &result, &error);
//   // result.diagnosis.fault == "outer_race"
#ifndef BEARINGCAL_WORKFLOWS_DIAGNOSIS_H_
#define BEARINGCAL_WORKFLOWS_DIAGNOSIS_H_

#include <functional>
#include <string>
#include <vector>

#include "data/recording.h"
#include "model/bearing.h"
#include "signal/band_selection.h"
#include "signal/envelope.h"
#include "signal/fault_analysis.h"

namespace bearingcal {

struct DiagnoseOptions {
  std::string band = "protrugram";  // "protrugram", "kurtogram" or "LO:HI" in Hz
  bool prewhiten = false;
  WindowKind window = WindowKind::kHann;
  // Highest fault-family order analysed and shown; the SES is kept up to a little beyond it.
  int harmonics = 5;
  AnalysisOptions analysis;
  // Records longer than this many samples are analysed in blocks of it (LoadAndDiagnoseRecording
  // reads them block by block, so memory stays bounded: 10 minutes at 48 kHz in under 300 MB,
  // scripts/measure_memory.sh): the band is chosen on the first block and the SES is the mean of
  // the blocks' SES (resolution fs/block_samples; a last partial block is left out). 2^21
  // samples: 43.7 s at 48 kHz, 175 s at 12 kHz; every shared CWRU record is one block.
  size_t block_samples = size_t{1} << 21;
  bool IsValid(std::string* error) const;
};

struct DiagnoseResult {
  std::string record, source, channel, sha256;
  double fs_hz = 0.0, rpm = 0.0, duration_s = 0.0;
  std::string rpm_source, rate_source;
  std::string unit;  // of the samples: "g" or "m/s^2" (the SES is in unit²)
  FaultFrequencies frequencies;
  BandSelection band;
  EnvelopeSpectrum<double> ses;
  FaultDiagnosis diagnosis;
  int blocks = 1;                 // SES blocks averaged (DiagnoseOptions::block_samples)
  size_t analysed_samples = 0;    // blocks × block length (the whole record when one block)
  size_t total_samples = 0;       // the channel's length in the file
  double wall_s = 0.0;
};

// Supplies block k (k = 1 … blocks − 1; block 0 is the recording itself) of a long record, in
// the recording's unit; false with a message if it cannot be read.
using BlockReader = std::function<bool(int k, std::vector<double>* samples, std::string* error)>;

// Fails with a message if the speed is unknown (rpm <= 0), the fault frequencies exceed what the
// record's rate can show, or a stage fails.
bool DiagnoseRecording(const Recording& recording, const BearingGeometry& bearing,
                       const DiagnoseOptions& options, DiagnoseResult* result, std::string* error);
// The same for a record of `blocks` blocks of recording.samples.size() samples each: `recording`
// is block 0, next_block supplies the others; the SES is their mean.
bool DiagnoseRecordingInBlocks(const Recording& recording, int blocks, const BlockReader& next_block,
                               const BearingGeometry& bearing, const DiagnoseOptions& options,
                               DiagnoseResult* result, std::string* error);

// Reads the record at `path` (read_options as ReadRecording's, its part limits replaced by
// options.block_samples) and diagnoses it: a record longer than one block in blocks, each read
// when its turn comes (RecordingReader: a CSV is checked once). Errors name the file.
bool LoadAndDiagnoseRecording(const std::string& path, const ReadOptions& read_options,
                              const BearingGeometry& bearing, const DiagnoseOptions& options,
                              DiagnoseResult* result, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_DIAGNOSIS_H_
