// Reading and writing MATLAB MAT files (the format of the CWRU bearing records).
//
// Reading accepts Level 5 (MATLAB v5–v7, compressed or not) and v7.3 (HDF5), both through
// matio, and Level 4 (v4), read by this module itself in either byte order (matio never sees a
// Level 4 file). Writing produces uncompressed Level 5 files (MAT_FT_MAT5), which MATLAB, Octave,
// scipy.io.loadmat and this reader all open.
//
// The CWRU layout (one record, e.g. 130.mat):
//
//   X130_DE_time   121991x1 double   drive-end accelerometer, g
//   X130_FE_time   121991x1 double   fan-end accelerometer, g
//   X130_BA_time   121991x1 double   base accelerometer, g (absent in some records)
//   X130RPM        1x1      double   measured shaft speed, rpm (absent in some records)
//
// The record number is zero-padded to three digits (X097_DE_time). The sampling rate is not in
// the file. Our simulator writes the same layout under a name of its own (Xsim_DE_time, XsimRPM).
//
// Safety: a file that is cut short (an interrupted download or copy) is rejected as a whole with
// an error that says so, even when the variable asked for happens to lie in the intact part.
// Resource budget (docs/errors.md, "Resource limits"): a file is classified as matio's Mat_Open
// would classify it, and its whole structure is checked before matio sees it — every Level 5
// variable, cell and field (flags, dimensions, name, data extent; compressed ones as they
// inflate) and every Level 4 header against the bytes that hold it — so a small file cannot make
// matio allocate from a size it merely states. Limits: at most 4096 variables, cells and fields
// in a file, nesting at most 16 deep, at most one array element per stored (compressed) byte, a
// compressed variable inflating to at most 8x its bytes + 4 KiB; memory while reading one
// variable stays within 24x the file's size (an uncompressed double variable: 2x). A file
// beyond a limit is refused, naming it.
// Writers never leave a half-written file at the destination: they write
// "<path>.tmp.<pid>", flush it to disk and rename it over `path`; on any failure the temporary
// file is removed and `path` is untouched.
//
// Errors: every function returns false and sets *error (if `error` is not null) to one line that
// names the file and, where there is one, the variable. matio's own log output is captured, never
// printed; where it helps, its text is appended to our message ("(matio: ...)").
//
// Thread safety: matio is not thread-safe; all calls into it from this module are serialised by
// one mutex, so these functions may be called from any thread. Two concurrent writes to the same
// `path` from one process share the temporary name and must not be made. This module installs
// its own matio log function (Mat_LogInitFunc) on each call; other code should not rely on
// matio's default logger.
//
// Example:
//   std::vector<double> de;
//   std::string error;
//   if (!ReadMatVector("../shared/data/cwru/130.mat", "X130_DE_time", &de, &error)) {
//     std::cerr << error << "\n";  // e.g. "cannot read variable 'X130_DE_time' from '...'"
//   }
//   double rpm = 0.0;
//   ReadMatScalar("../shared/data/cwru/130.mat", "X130RPM", &rpm, &error);  // 1796
//   WriteCwruStyleMat("out/sim.mat", "sim", de, rpm, &error);  // Xsim_DE_time, XsimRPM
//   WriteCwruStyleMat("out/sim.mat", "sim", de, {}, rpm, 12000.0, &error);  // and Xsim_fs_hz
#ifndef BEARINGCAL_DATA_MAT_IO_H_
#define BEARINGCAL_DATA_MAT_IO_H_

#include <cstddef>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace bearingcal {

// What ListMatVariables reports about one variable (its data are not read).
struct MatVariableInfo {
  std::string name;
  std::vector<size_t> dims;  // MATLAB size(), e.g. {121991, 1}
  // MATLAB class(): "double", "single", "int8" ... "uint64", "logical", "char", "struct",
  // "cell", "sparse", "object", "function", "opaque" or "unknown".
  std::string class_name;
  bool is_numeric = false;  // a full (not sparse) numeric array; logical and char are not numeric
  bool is_complex = false;
};

// Lists the variables of a MAT file in file order. False + *error naming the file if it does not
// exist, cannot be opened, is not a MAT file, or is truncated or damaged.
bool ListMatVariables(const std::string& path, std::vector<MatVariableInfo>* vars,
                      std::string* error);

// Reads a real numeric variable of any numeric class (double, single, int8 ... uint64; int64
// values beyond 2^53 are rounded), converted to double and flattened in column-major (MATLAB)
// order: a 121991x1 vector gives 121991 values. Errors name the file and the variable: missing
// (the message lists the variables that exist), not numeric (struct, cell, char, logical,
// sparse), complex, empty, truncated or unreadable data. *values is left unchanged on failure.
bool ReadMatVector(const std::string& path, const std::string& variable,
                   std::vector<double>* values, std::string* error);

// As ReadMatVector, elements first … first + count − 1 only (count = 0: to the end; a count
// beyond the end is cut to it); *total (if not null) gets the variable's element count. A real
// double vector is read as that part alone (Mat_VarReadDataLinear), without loading the rest, so a long
// record can be read block by block in bounded memory; other classes are read whole and cut.
// first beyond the end is an error naming both.
bool ReadMatVectorRange(const std::string& path, const std::string& variable, size_t first,
                        size_t count, std::vector<double>* values, size_t* total,
                        std::string* error);

// As ReadMatVector, for a variable that must hold exactly one element (e.g. X130RPM).
bool ReadMatScalar(const std::string& path, const std::string& variable, double* value,
                   std::string* error);

// One variable to write: a double column vector (values.size() x 1) or, with is_scalar, a 1x1
// double (values must then hold exactly one value).
struct MatVariable {
  std::string name;
  std::vector<double> values;
  bool is_scalar = false;
};

// True if `name` is a valid MATLAB variable name (MATLAB isvarname): a letter, then letters,
// digits or underscores, at most 63 characters, not a keyword such as "end".
bool IsValidMatlabName(const std::string& name);

// Writes the variables, in the order given, to an uncompressed Level 5 MAT file, atomically
// (see the top of this file); an existing file at `path` is replaced. Errors (nothing is written):
// an invalid or duplicate name, an empty vector, a scalar without exactly one value, a directory
// that does not exist or is not writable, a failed write (e.g. disk full).
bool WriteMatFile(const std::string& path, const std::vector<MatVariable>& variables,
                  std::string* error);

// Variable-name suffixes of the CWRU layout.
inline constexpr char kCwruDriveEndSuffix[] = "_DE_time";
inline constexpr char kCwruFanEndSuffix[] = "_FE_time";
inline constexpr char kCwruBaseSuffix[] = "_BA_time";
inline constexpr char kCwruRpmSuffix[] = "RPM";
// Not in the CWRU files (their rate is in the catalogue); simulate's files carry it.
inline constexpr char kCwruRateSuffix[] = "_fs_hz";

// The variable-name prefix of a record: "X" + name, with an all-digit name zero-padded to three
// digits: "130" -> "X130", "7" -> "X007", "1234" -> "X1234", "sim" -> "Xsim". Empty if `name`
// is empty or the result would not be a valid MATLAB name (e.g. "a b", "-1").
std::string CwruVariablePrefix(const std::string& name);

// An extra channel of a CWRU-style file: suffix (e.g. kCwruFanEndSuffix) and samples.
using CwruChannel = std::pair<std::string, std::vector<double>>;

// Writes a MAT file in the CWRU layout: <prefix>_DE_time (drive_end.size() x 1, samples as
// given), then each extra channel as <prefix><suffix> (column vector), then <prefix>RPM (1x1),
// where <prefix> = CwruVariablePrefix(name). rpm must be finite. Atomic, as WriteMatFile.
bool WriteCwruStyleMat(const std::string& path, const std::string& name,
                       const std::vector<double>& drive_end, double rpm, std::string* error);
bool WriteCwruStyleMat(const std::string& path, const std::string& name,
                       const std::vector<double>& drive_end,
                       const std::vector<CwruChannel>& extra_channels, double rpm,
                       std::string* error);
// The same with the sampling rate as a last scalar <prefix>_fs_hz (1x1, Hz; finite and > 0), which
// ReadRecording takes as the rate (source "file"), so the file is self-describing.
bool WriteCwruStyleMat(const std::string& path, const std::string& name,
                       const std::vector<double>& drive_end,
                       const std::vector<CwruChannel>& extra_channels, double rpm, double fs_hz,
                       std::string* error);

// WriteCwruStyleMat(path, name, drive_end, {}, rpm, fs_hz) for a signal given block by block, so
// that it need not be held: the same file to the byte (but the date in the header's text, which
// matio writes here too), atomic the same way. Open states the number of samples (the size is
// written first; at most 536 870 903 samples, the Level 5 limit of 4 GiB a variable); Append
// gives them in order; Commit, after exactly that many, writes <prefix>RPM and (fs_hz != 0)
// <prefix>_fs_hz, checks the file as WriteViews does, flushes it and renames it over `path`. On
// any failure, on Abandon and on destruction before Commit the temporary file is removed and
// `path` is untouched; after a failure every call fails. The refusals are WriteCwruStyleMat's.
//
//   CwruMatStreamWriter w;
//   if (!w.Open("out/sim.mat", "sim", n, 1772.0, 48000.0, &error)) ...
//   while (...) if (!w.Append(block.data(), block.size(), &error)) ...
//   if (!w.Commit(&error)) ...
class CwruMatStreamWriter {
 public:
  CwruMatStreamWriter() = default;
  ~CwruMatStreamWriter();
  CwruMatStreamWriter(const CwruMatStreamWriter&) = delete;
  CwruMatStreamWriter& operator=(const CwruMatStreamWriter&) = delete;

  bool Open(const std::string& path, const std::string& name, size_t samples, double rpm,
            double fs_hz, std::string* error);
  bool Append(const double* samples, size_t count, std::string* error);
  bool Commit(std::string* error);
  void Abandon();

 private:
  bool Failed(const std::string& problem, std::string* error);

  std::string path_, temp_path_, prefix_;
  std::FILE* file_ = nullptr;
  size_t expected_ = 0, written_ = 0;
  double rpm_ = 0.0, fs_hz_ = 0.0;
  bool open_ = false;
};

}  // namespace bearingcal

#endif  // BEARINGCAL_DATA_MAT_IO_H_
