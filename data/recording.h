// Measured (or simulated) vibration signals as one value type, read from CWRU .mat files, from
// the .mat files `bearingcal simulate` writes, and from CSV files.
//
// CWRU .mat files (MATLAB Level 5, read through data/mat_io.h) hold X<rec>_DE_time,
// X<rec>_FE_time, sometimes X<rec>_BA_time (accelerations in g) and usually X<rec>RPM. <rec> is
// the record number, zero-padded to three digits (X097_DE_time is record 97). ReadRecording:
//   - takes the record number from the variable names, never from the file name (a copy of
//     130.mat renamed 999.mat is still record 130);
//   - picks the channel by suffix: options.channel "DE" (default), "FE" or "BA";
//   - takes the speed from X<rec>RPM when present;
//   - takes the sampling rate, which no CWRU file contains, from the shipped catalogue
//     data/cwru_catalog.tsv (record number -> rate, bearing, fault, size, load, position).
// Files of `bearingcal simulate` have the same layout under another name (Xsim_DE_time in g,
// XsimRPM) and also store their rate (Xsim_fs_hz, Hz). A CWRU-layout file without that variable
// and not in the catalogue needs options.fs_hz or a sidecar file (below); the error says so.
//
// CSV files (read through data/csv_io.h): one or more numeric columns, with or without a header
// line. A column named "time_s" or "t" (case-insensitive) is a time axis, never the signal; it
// gives the rate as (rows - 1) / (t_last - t_first) if its steps are uniform (every step within
// 0.1 % of the mean step; otherwise an error says so and asks for fs_hz). The signal is
// options.column (a header name, or a 1-based column number such as "2"), else the sidecar's
// `column`, else the first column that is not a time axis. Without a header no column is taken
// as time (name the signal column if the first one is time). The unit follows the header name:
// a name ending in "_m_s2" (simulate's accel_m_s2) is m/s², one ending in "_g" (accel_g,
// drive_end_g) is g; otherwise the sidecar's `unit`; otherwise g is assumed (unit_source says
// "assumed").
//
// Sidecar: "<file>.yaml" beside the data file, the full file name plus ".yaml" (rec.csv ->
// rec.csv.yaml, sim.mat -> sim.mat.yaml), read strictly with YamlMap (unknown keys are errors
// with a "did you mean"). Keys, all optional:
//   fs_hz: 12000        sampling rate, Hz
//   rpm: 1772           shaft speed, rpm
//   unit: g             g | m_s2 (must agree with a unit the CSV header states)
//   column: accel_g     CSV only: the signal column, as options.column
//   channel: DE         CSV only: DE | FE | BA, the sensor the column is (Recording::channel;
//                       default: the column's name)
// A .mat file's channel is chosen with options.channel only.
//
// Precedence, reported in rate_source / rpm_source / unit_source:
//   rate:  options.fs_hz > 0 ("flag") > sidecar fs_hz ("sidecar") > X<rec>_fs_hz or the CSV
//          time column ("file", "time column") > catalogue ("catalogue"); none -> error. A sidecar rate that
//          disagrees with the time column by more than 0.1 % is an error.
//   speed: options.rpm > 0 ("flag") > sidecar rpm ("sidecar") > X<rec>RPM ("file") >
//          catalogue ("catalogue", CWRU's nominal speed for the load); none -> 0 ("unknown").
//          A CSV file has only the first two.
//   unit:  .mat: g ("file"), or the sidecar's unit ("sidecar"); CSV: see above.
// The catalogue is read only when the rate (or, failing the file, the speed) must come from it.
//
// Errors: ReadRecording returns false with one line in *error (several for a bad sidecar) that
// names the file and what is wrong: not a MAT file; truncated; no variable of the CWRU layout;
// variables of several records and no options.record;
// no such channel (the message lists the channels the file has); NaN or infinite samples (how
// many, which, and the first index) unless options.allow_non_finite; empty; rate missing (and how
// to give it); a bad sidecar; an unsupported extension. *out is untouched on failure.
//
// Example:
//   ReadOptions options;
//   options.channel = "DE";
//   Recording rec;
//   std::string error;
//   if (!ReadRecording("../shared/data/cwru/130.mat", options, &rec, &error)) {
//     std::cerr << error << "\n";
//   }
//   // rec.record == "130", rec.fs_hz == 12000 (catalogue), rec.rpm == 1796 (file),
//   // rec.samples.size() == 121991, rec.unit == SignalUnit::kG
//   std::vector<double> a = rec.InMetersPerSecondSquared();
//
// Thread safety: the functions keep no state; matio calls are serialised inside data/mat_io.
#ifndef BEARINGCAL_DATA_RECORDING_H_
#define BEARINGCAL_DATA_RECORDING_H_

#include <memory>
#include <string>
#include <vector>

namespace bearingcal {

// Standard gravity, by definition (CGPM 1901): 1 g = 9.80665 m/s².
inline constexpr double kMetersPerSecondSquaredPerG = 9.80665;

enum class SignalUnit { kG, kMetersPerSecondSquared };

// "g" or "m/s^2".
const char* SignalUnitName(SignalUnit unit);

// One measured or simulated acceleration signal and where it came from.
struct Recording {
  std::vector<double> samples;
  double fs_hz = 0;  // sampling rate
  SignalUnit unit = SignalUnit::kG;
  std::string channel;  // "DE", "FE", "BA" or a CSV column name (or number, without a header)
  double rpm = 0;       // shaft speed; 0 if unknown
  std::string source;   // the file path, as given
  // "130" (CWRU record number from the variable names, without the zero padding: X097 -> "97"),
  // "sim" (or whatever name a CWRU-layout file uses), or the CSV file's stem ("rec" for rec.csv).
  std::string record;
  std::string sha256;    // of the whole file, 64 lower-case hex digits
  std::string variable;  // what was read: "X130_DE_time", or the CSV column ("accel_g", "2")
  // How each value was obtained, for reports: rate "flag" | "sidecar" | "file" | "time column" |
  // "catalogue"; speed "flag" | "sidecar" | "file" | "catalogue" | "unknown"; unit "file"
  // (CWRU layout, always g) | "header" | "sidecar" | "assumed".
  std::string rate_source, rpm_source, unit_source;

  // The channel's length in the file, and where `samples` start in it (ReadOptions' part).
  size_t total_samples = 0;
  size_t first_sample = 0;

  // samples.size() / fs_hz; 0 if fs_hz is not positive.
  double duration_s() const;
  // The samples in m/s² (multiplied by 9.80665 if they are in g).
  std::vector<double> InMetersPerSecondSquared() const;
};

// One row of the CWRU catalogue (data/cwru_catalog.tsv; the file's comments define each column).
struct CwruCatalogEntry {
  std::string record;  // "130"; no zero padding
  double fs_hz = 0;
  std::string bearing;   // the faulted bearing: "6205" (drive end) or "6203" (fan end)
  std::string position;  // where the fault is: "DE", "FE", "none"
  std::string fault;     // "normal", "inner_race", "outer_race", "ball"
  double diameter_in = 0;
  int load_hp = 0;
  double rpm = 0;           // measured (verified rows) or CWRU's nominal speed for the load
  std::string or_position;  // "6:00", "3:00", "12:00", or "" (not an outer-race fault)
  std::string sha256;       // of the file as CWRU publishes it; "" where not checked here
  // "verified: records.tsv" or "catalogue [M]: CWRU web table, not verified here".
  std::string provenance;

  bool verified() const { return provenance.rfind("verified", 0) == 0; }
};

// The shipped catalogue: BEARINGCAL_CATALOG_PATH if the library is compiled with that macro,
// else BEARINGCAL_SOURCE_DIR "/data/cwru_catalog.tsv" if it is compiled with that one, else the
// relative path "data/cwru_catalog.tsv" (right only when run from the source root).
std::string DefaultCwruCatalogPath();

// Loads a catalogue file: '#' lines are comments, the first other line a header naming at least
// the columns record, fs_hz, bearing, position, fault, diameter_in, load_hp, rpm, or_position,
// sha256, provenance (any order; others are ignored), then one tab-separated row per record.
// Errors name the file and line: a missing column, a row with the wrong number of fields, a bad
// number, fs_hz not positive, an unknown fault or position, a record given twice, no rows.
// *entries is untouched on failure.
bool LoadCwruCatalog(const std::string& path, std::vector<CwruCatalogEntry>* entries,
                     std::string* error);

// The entry of `record` ("130"; leading zeros are ignored: "097" finds 97), or null.
const CwruCatalogEntry* FindCwruRecord(const std::vector<CwruCatalogEntry>& catalog,
                                       const std::string& record);

struct ReadOptions {
  std::string channel = "DE";  // .mat: DE | FE | BA (case-insensitive); ignored for CSV
  double fs_hz = 0;            // overrides every other source when > 0
  double rpm = 0;              // overrides every other source when > 0
  // CSV: the signal column, a header name or a 1-based column number ("2"); a number wins over
  // a header name that looks like one. Empty: the sidecar's column, else the first column that
  // is not a time axis.
  std::string column;
  // .mat: which record, when a file holds the variables of more than one (e.g. X098_DE_time and
  // X099_DE_time); empty: the file must hold exactly one. "98" and "098" are the same.
  std::string record;
  std::string catalog_path;  // empty: DefaultCwruCatalogPath(); read only when it gives the rate
  bool allow_non_finite = false;  // keep NaN / infinite samples instead of failing
  // A part of the record: samples first_sample … on, at most max_samples of them and at most
  // max_duration_s seconds (0: no limit). A .mat double channel is then read as that part only
  // (bounded memory for long records); a CSV is checked whole in one pass that keeps no
  // values (CsvBlockReader: NaN and bad lines are found with their line, wherever they are) and
  // that part alone is kept. first_sample beyond the end
  // is an error.
  size_t first_sample = 0;
  size_t max_samples = 0;
  double max_duration_s = 0;
  bool hash = true;  // compute Recording::sha256 (of the whole file)
};

// Reads `path` by its extension: ".mat" (CWRU layout, including simulate's) or ".csv" (case-
// insensitive). See the top of this file for every rule and error.
bool ReadRecording(const std::string& path, const ReadOptions& options, Recording* out,
                   std::string* error);

// A record read part by part, as ReadRecording reads each part, with one opening: a CSV is
// checked whole once (ReadRecording checks it at every call: a 1 GB CSV read in 7 parts was
// checked 7 times). Example:
//   RecordingReader reader;  Recording first;
//   ReadOptions ro;  ro.max_samples = 1 << 21;
//   if (!reader.Open(path, ro, &first, &error)) ...       // part 0, with every check and the hash
//   std::vector<double> x;
//   if (!reader.ReadPart(1 << 21, &x, &error)) ...        // samples 2^21 … (at most 2^21 of them)
class RecordingReader {
 public:
  RecordingReader();
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  // ReadRecording(path, options, first, error), keeping what the later parts need.
  bool Open(const std::string& path, const ReadOptions& options, Recording* first,
            std::string* error);
  // The samples from first_sample on (at most the options' max_samples / max_duration_s) of the
  // record opened; errors as ReadRecording's (a first_sample beyond the end is one).
  bool ReadPart(size_t first_sample, std::vector<double>* samples, std::string* error) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace bearingcal

#endif  // BEARINGCAL_DATA_RECORDING_H_
