#include "data/mat_io.h"

#include <fcntl.h>
#include <matio.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <vector>

namespace bearingcal {
namespace {

// MAT Level 5 data-element types that may appear at the top level of a file.
constexpr uint32_t kMiMatrix = 14;
constexpr uint32_t kMiCompressed = 15;
constexpr size_t kMat5HeaderBytes = 128;
constexpr size_t kMaxMatlabNameLength = 63;  // MATLAB namelengthmax
constexpr size_t kMaxNamesInMessage = 20;

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

std::string Quoted(const std::string& text) { return "'" + text + "'"; }

std::string ErrnoText(int errnum) { return std::strerror(errnum); }

std::string DimsText(const std::vector<size_t>& dims) {
  std::string text;
  for (size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) text += "x";
    text += std::to_string(dims[i]);
  }
  return text.empty() ? "0x0" : text;
}

// Number of elements, or false on overflow.
bool ElementCount(const std::vector<size_t>& dims, size_t* count) {
  size_t n = 1;
  for (size_t d : dims) {
    if (d != 0 && n > std::numeric_limits<size_t>::max() / d) return false;
    n *= d;
  }
  *count = dims.empty() ? 0 : n;
  return true;
}

// ---------------------------------------------------------------------------------------------
// matio logging and locking.

std::mutex& MatioMutex() {
  static std::mutex* mutex = new std::mutex();
  return *mutex;
}

struct MatioLogEntry {
  int level;
  std::string message;
};

thread_local std::vector<MatioLogEntry>* t_matio_log = nullptr;

void CaptureMatioLog(int log_level, char* message) {
  if (t_matio_log == nullptr || message == nullptr) return;  // never print matio's messages
  if (t_matio_log->size() >= 16) return;
  std::string text(message);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  t_matio_log->push_back({log_level, text});
}

// Holds the matio lock for its lifetime and captures what matio logs meanwhile.
class MatioSession {
 public:
  MatioSession() : lock_(MatioMutex()) {
    t_matio_log = &log_;
    Mat_LogInitFunc("bearingcal", &CaptureMatioLog);
  }
  ~MatioSession() { t_matio_log = nullptr; }
  MatioSession(const MatioSession&) = delete;
  MatioSession& operator=(const MatioSession&) = delete;

  void Clear() { log_.clear(); }
  // True if matio reported an error (not merely a warning) since construction or Clear().
  bool HasErrors() const {
    return std::any_of(log_.begin(), log_.end(), [](const MatioLogEntry& e) {
      return (e.level & (MATIO_LOG_LEVEL_ERROR | MATIO_LOG_LEVEL_CRITICAL)) != 0;
    });
  }
  // " (matio: <first message>)", or "" if matio said nothing.
  std::string Detail() const {
    if (log_.empty()) return "";
    return " (matio: " + log_.front().message + ")";
  }

 private:
  std::lock_guard<std::mutex> lock_;
  std::vector<MatioLogEntry> log_;
};

struct MatCloser {
  void operator()(mat_t* mat) const {
    if (mat != nullptr) Mat_Close(mat);
  }
};
using MatFile = std::unique_ptr<mat_t, MatCloser>;

struct MatVarFreer {
  void operator()(matvar_t* var) const {
    if (var != nullptr) Mat_VarFree(var);
  }
};
using MatVar = std::unique_ptr<matvar_t, MatVarFreer>;

struct FileCloser {
  void operator()(FILE* file) const {
    if (file != nullptr) std::fclose(file);
  }
};
using File = std::unique_ptr<FILE, FileCloser>;

// ---------------------------------------------------------------------------------------------
// Level 5 structure check: every top-level data element must lie inside the file.

uint32_t DecodeU32(const unsigned char* bytes, bool big_endian) {
  if (big_endian) {
    return (uint32_t{bytes[0]} << 24) | (uint32_t{bytes[1]} << 16) | (uint32_t{bytes[2]} << 8) |
           uint32_t{bytes[3]};
  }
  return (uint32_t{bytes[3]} << 24) | (uint32_t{bytes[2]} << 16) | (uint32_t{bytes[1]} << 8) |
         uint32_t{bytes[0]};
}

bool ReadAt(FILE* file, uint64_t offset, size_t size, unsigned char* buffer) {
  if (fseeko(file, static_cast<off_t>(offset), SEEK_SET) != 0) return false;
  return std::fread(buffer, 1, size, file) == size;
}

// The name of an uncompressed miMATRIX element from the first bytes of its data (after its tag):
// array flags, dimensions, then the name (possibly in the 8-byte small-element format).
std::string Mat5ElementName(const unsigned char* data, size_t size, bool big_endian) {
  if (size < 24) return "";
  const uint32_t dims_bytes = DecodeU32(data + 20, big_endian);
  if ((DecodeU32(data + 16, big_endian) >> 16) != 0) return "";  // dims never small-format
  const uint64_t name_tag = 24 + ((uint64_t{dims_bytes} + 7) / 8) * 8;
  if (name_tag + 8 > size) return "";
  const uint32_t type = DecodeU32(data + name_tag, big_endian);
  uint64_t begin = 0;
  uint64_t length = 0;
  if ((type >> 16) != 0) {
    length = type >> 16;
    begin = name_tag + 4;
    if (length > 4) return "";
  } else {
    length = DecodeU32(data + name_tag + 4, big_endian);
    begin = name_tag + 8;
  }
  if (length == 0 || length > kMaxMatlabNameLength || begin + length > size) return "";
  std::string name(reinterpret_cast<const char*>(data + begin), static_cast<size_t>(length));
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return "";
  }
  return name;
}

// Checks the start of a miMATRIX element's data — its array-flags, dimensions and name
// subelements — against the element's size, so that matio never allocates from a damaged length
// (a dimensions tag claiming 4 GiB in a 4 KiB file, or dimensions whose product no data could
// fill). `data` holds the first `available` bytes of the element's `element_bytes`.
bool CheckMat5Matrix(const unsigned char* data, size_t available, uint64_t element_bytes,
                     bool big_endian, std::string* problem) {
  if (element_bytes == 0) return true;  // an empty element (MATLAB writes them for [] in cells)
  if (available < 16 || element_bytes < 16) {
    *problem = "it is too short for its array flags";
    return false;
  }
  if (DecodeU32(data, big_endian) != 6 || DecodeU32(data + 4, big_endian) != 8) {
    *problem = "its array flags are damaged (not an 8-byte miUINT32 subelement)";
    return false;
  }
  const uint32_t class_id = DecodeU32(data + 8, big_endian) & 0xFF;
  if (available < 24 || element_bytes < 24) {
    *problem = "it is too short for its dimensions";
    return false;
  }
  const uint32_t tag = DecodeU32(data + 16, big_endian);
  const bool small = (tag >> 16) != 0;
  const uint32_t type = small ? (tag & 0xFFFF) : tag;
  const uint64_t dims_bytes = small ? (tag >> 16) : DecodeU32(data + 20, big_endian);
  const uint64_t dims_start = small ? 20 : 24;
  if (type != 5 || dims_bytes < 8 || dims_bytes % 4 != 0 ||
      dims_start + dims_bytes > element_bytes) {
    *problem = "its dimensions subelement is damaged (" + std::to_string(dims_bytes) +
               " bytes of type " + std::to_string(type) + " in a " +
               std::to_string(element_bytes) + "-byte variable)";
    return false;
  }
  if (dims_start + dims_bytes > available) {
    *problem = "it has more than " + std::to_string((available - dims_start) / 4) + " dimensions";
    return false;
  }
  uint64_t elements = 1;
  for (uint64_t k = 0; k < dims_bytes / 4; ++k) {
    const uint32_t d = DecodeU32(data + dims_start + 4 * k, big_endian);
    if (d > static_cast<uint32_t>(std::numeric_limits<int32_t>::max())) {
      *problem = "it has a negative dimension";
      return false;
    }
    elements = d == 0 ? 0 : (elements > (uint64_t{1} << 40) / d ? (uint64_t{1} << 40) : elements * d);
  }
  // The name: small format (≤ 4 bytes in the tag) or miINT8 with its length inside the element.
  const uint64_t name_tag = dims_start + (dims_bytes + 7) / 8 * 8;
  if (name_tag + 8 > element_bytes) {
    *problem = "it is too short for its name";
    return false;
  }
  if (name_tag + 8 <= available) {
    const uint32_t ntag = DecodeU32(data + name_tag, big_endian);
    const bool nsmall = (ntag >> 16) != 0;
    const uint64_t nbytes = nsmall ? (ntag >> 16) : DecodeU32(data + name_tag + 4, big_endian);
    const uint32_t ntype = nsmall ? (ntag & 0xFFFF) : ntag;
    if ((ntype != 1 && ntype != 2) || (nsmall && nbytes > 4) ||
        (!nsmall && name_tag + 8 + nbytes > element_bytes)) {
      *problem = "its name subelement is damaged (" + std::to_string(nbytes) + " bytes of type " +
                 std::to_string(ntype) + " in a " + std::to_string(element_bytes) +
                 "-byte variable)";
      return false;
    }
  }
  // Numeric and char arrays store at least one byte per element (sparse arrays store less and
  // are not read as data; cells and structs hold further elements).
  const bool dense = class_id == 4 || (class_id >= 6 && class_id <= 15);
  if (dense && elements > element_bytes) {
    *problem = "its dimensions claim " + std::to_string(elements) +
               " elements, more than its " + std::to_string(element_bytes) + " bytes can hold";
    return false;
  }
  return true;
}

// Inflates the first bytes of a miCOMPRESSED element's data into `out` (at most out_size bytes).
// Returns the number of bytes obtained (0 if the stream is damaged from the start).
size_t InflateStart(const unsigned char* in, size_t in_size, unsigned char* out, size_t out_size) {
  z_stream z;
  std::memset(&z, 0, sizeof z);
  if (inflateInit(&z) != Z_OK) return 0;
  z.next_in = const_cast<unsigned char*>(in);
  z.avail_in = static_cast<uInt>(in_size);
  z.next_out = out;
  z.avail_out = static_cast<uInt>(out_size);
  const int rc = inflate(&z, Z_SYNC_FLUSH);
  const size_t got = out_size - z.avail_out;
  inflateEnd(&z);
  return rc == Z_OK || rc == Z_STREAM_END || rc == Z_BUF_ERROR ? got : 0;
}

std::string Ordinal(size_t n) {
  const size_t mod100 = n % 100;
  const char* suffix = "th";
  if (mod100 < 11 || mod100 > 13) {
    if (n % 10 == 1) suffix = "st";
    if (n % 10 == 2) suffix = "nd";
    if (n % 10 == 3) suffix = "rd";
  }
  return std::to_string(n) + suffix;
}

// Walks the top-level data elements of a Level 5 file. On success *num_elements is the number of
// variables stored. On failure *problem says what is wrong (without naming the file).
bool ScanMat5Elements(const std::string& path, size_t* num_elements, std::string* problem) {
  File file(std::fopen(path.c_str(), "rb"));
  if (file == nullptr) {
    *problem = ErrnoText(errno);
    return false;
  }
  struct stat st;
  if (fstat(fileno(file.get()), &st) != 0) {
    *problem = ErrnoText(errno);
    return false;
  }
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  unsigned char header[kMat5HeaderBytes];
  if (size < kMat5HeaderBytes || !ReadAt(file.get(), 0, kMat5HeaderBytes, header)) {
    *problem = "it is shorter than the 128-byte MAT-file header";
    return false;
  }
  bool big_endian = false;
  if (header[126] == 'I' && header[127] == 'M') {
    big_endian = false;
  } else if (header[126] == 'M' && header[127] == 'I') {
    big_endian = true;
  } else {
    *problem = "its MAT-file header has no valid endian indicator";
    return false;
  }

  uint64_t pos = kMat5HeaderBytes;
  size_t count = 0;
  while (pos < size) {
    const uint64_t remaining = size - pos;
    if (remaining < 8) {
      *problem = "the file is truncated: it ends " + std::to_string(remaining) +
                 " bytes into the tag of the " + Ordinal(count + 1) + " variable (byte " +
                 std::to_string(pos) + ")";
      return false;
    }
    unsigned char tag[8];
    if (!ReadAt(file.get(), pos, 8, tag)) {
      *problem = "read error at byte " + std::to_string(pos) + ": " + ErrnoText(errno);
      return false;
    }
    const uint32_t type = DecodeU32(tag, big_endian);
    const uint32_t nbytes = DecodeU32(tag + 4, big_endian);
    if (type != kMiMatrix && type != kMiCompressed) {
      *problem = "the file is damaged: the " + Ordinal(count + 1) + " data element (byte " +
                 std::to_string(pos) + ") has type " + std::to_string(type) +
                 ", not a variable (miMATRIX or miCOMPRESSED)";
      return false;
    }
    const uint64_t end = pos + 8 + uint64_t{nbytes};
    if (end > size) {
      std::string what = "the " + Ordinal(count + 1) + " variable";
      if (type == kMiMatrix) {
        unsigned char start[256];
        const size_t available = static_cast<size_t>(
            std::min<uint64_t>({sizeof(start), remaining - 8, uint64_t{nbytes}}));
        if (available > 0 && ReadAt(file.get(), pos + 8, available, start)) {
          const std::string name = Mat5ElementName(start, available, big_endian);
          if (!name.empty()) what += " (" + Quoted(name) + ")";
        }
      } else {
        what += " (compressed)";
      }
      *problem = "the file is truncated: it has " + std::to_string(size) + " bytes, but " + what +
                 ", stored from byte " + std::to_string(pos) + ", needs " +
                 std::to_string(end - size) + " more bytes (an interrupted download or copy?)";
      return false;
    }
    // The element's own header, before matio reads it.
    std::string why;
    if (type == kMiMatrix) {
      unsigned char start[256];
      const size_t available = static_cast<size_t>(std::min<uint64_t>(sizeof start, nbytes));
      if (available > 0 && !ReadAt(file.get(), pos + 8, available, start)) {
        *problem = "read error at byte " + std::to_string(pos + 8) + ": " + ErrnoText(errno);
        return false;
      }
      if (!CheckMat5Matrix(start, available, nbytes, big_endian, &why)) {
        const std::string name = Mat5ElementName(start, available, big_endian);
        *problem = "the file is damaged: the " + Ordinal(count + 1) + " variable" +
                   (name.empty() ? "" : " (" + Quoted(name) + ")") + ", stored from byte " +
                   std::to_string(pos) + ": " + why;
        return false;
      }
    } else {
      // Compressed: inflate its start and check the miMATRIX inside. zlib expands at most
      // ~1032:1, so a claimed size beyond that is damage, not data.
      std::vector<unsigned char> in(static_cast<size_t>(std::min<uint64_t>(nbytes, 65536)));
      unsigned char inner[264];
      if (!in.empty() && !ReadAt(file.get(), pos + 8, in.size(), in.data())) {
        *problem = "read error at byte " + std::to_string(pos + 8) + ": " + ErrnoText(errno);
        return false;
      }
      const size_t got = InflateStart(in.data(), in.size(), inner, sizeof inner);
      const uint64_t inner_bytes = got >= 8 ? DecodeU32(inner + 4, big_endian) : 0;
      if (got < 8 || DecodeU32(inner, big_endian) != kMiMatrix) {
        why = "its compressed data do not inflate to a variable";
      } else if (inner_bytes > 1100 * uint64_t{nbytes} + 1024) {
        why = "it claims " + std::to_string(inner_bytes) + " bytes, more than its " +
              std::to_string(nbytes) + " compressed bytes can hold";
      } else {
        CheckMat5Matrix(inner + 8, got - 8, inner_bytes, big_endian, &why);
      }
      if (!why.empty()) {
        *problem = "the file is damaged: the " + Ordinal(count + 1) +
                   " variable (compressed), stored from byte " + std::to_string(pos) + ": " + why;
        return false;
      }
    }
    ++count;
    pos = end;
  }
  *num_elements = count;
  return true;
}

// A file that is neither Level 5 ('IM'/'MI' at bytes 126–127) nor v7.3 (HDF5, its signature at
// byte 512) is taken by matio for a Level 4 file, whose variables carry no magic: matio then
// trusts their sizes (fuzzing found a 6.7 KiB file it took 3.7 s to refuse, and longer under
// sanitizers). Every Level 4 variable header — type MOPT, rows, columns, imaginary flag, name
// length — must describe data inside the file before matio opens it.
bool CheckMatKind(const std::string& path, uint64_t size, std::string* problem) {
  File file(std::fopen(path.c_str(), "rb"));
  if (file == nullptr) {
    *problem = ErrnoText(errno);
    return false;
  }
  unsigned char head[kMat5HeaderBytes];
  if (size >= kMat5HeaderBytes && ReadAt(file.get(), 0, kMat5HeaderBytes, head) &&
      ((head[126] == 'I' && head[127] == 'M') || (head[126] == 'M' && head[127] == 'I'))) {
    return true;  // Level 5: ScanMat5Elements checks it
  }
  static const unsigned char kHdf5[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1A, '\n'};
  unsigned char sig[8];
  if (size >= 520 && ReadAt(file.get(), 512, 8, sig) && std::memcmp(sig, kHdf5, 8) == 0) {
    return true;  // v7.3: HDF5 checks its own structure
  }
  uint64_t pos = 0;
  int count = 0;
  while (pos < size) {
    unsigned char h[20];
    if (size - pos < 20 || !ReadAt(file.get(), pos, 20, h)) {
      *problem = "not a MATLAB MAT file (no valid MAT-file header)";
      return false;
    }
    uint32_t type = DecodeU32(h, false);
    bool big = false;
    if (type > 4999) {
      type = DecodeU32(h, true);
      big = true;
    }
    const uint32_t m = type / 1000, o = type / 100 % 10, p = type / 10 % 10, t = type % 10;
    const uint64_t rows = DecodeU32(h + 4, big), cols = DecodeU32(h + 8, big);
    const uint32_t imag = DecodeU32(h + 12, big), name_length = DecodeU32(h + 16, big);
    static const uint64_t kBytes[6] = {8, 4, 4, 2, 2, 1};
    const uint64_t data = (m <= 4 && o == 0 && p <= 5 && t <= 2 && imag <= 1)
                              ? rows * cols * kBytes[p] * (imag + 1)
                              : std::numeric_limits<uint64_t>::max();
    if (data == std::numeric_limits<uint64_t>::max() || name_length == 0 ||
        name_length > 4096 || rows > size || cols > size || data > size - pos ||
        pos + 20 + name_length + data > size) {
      *problem = count == 0 ? "not a MATLAB MAT file (no valid MAT-file header)"
                            : "the file is damaged: its " + Ordinal(count + 1) +
                                  " Level 4 variable (byte " + std::to_string(pos) +
                                  ") does not fit in the file";
      return false;
    }
    pos += 20 + name_length + data;
    ++count;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Opening for reading.

// Checks that `path` is a readable regular file, opens it with matio and, for Level 5 files,
// checks its structure. *num_elements is the number of variables for Level 5 files, or
// SIZE_MAX if unknown (v4, v7.3). On failure *problem says why (without the file name).
MatFile OpenMatForReading(const std::string& path, MatioSession* session, size_t* num_elements,
                          std::string* problem) {
  *num_elements = std::numeric_limits<size_t>::max();
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    *problem = ErrnoText(errno);
    return nullptr;
  }
  if (S_ISDIR(st.st_mode)) {
    *problem = "it is a directory, not a MAT file";
    return nullptr;
  }
  if (access(path.c_str(), R_OK) != 0) {
    *problem = ErrnoText(errno);
    return nullptr;
  }
  if (st.st_size == 0) {
    *problem = "the file is empty (0 bytes), not a MAT file";
    return nullptr;
  }
  if (!CheckMatKind(path, static_cast<uint64_t>(st.st_size), problem)) return nullptr;
  session->Clear();
  MatFile mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (mat == nullptr) {
    *problem = "not a MATLAB MAT file (no valid MAT-file header)";
    return nullptr;
  }
  if (Mat_GetVersion(mat.get()) == MAT_FT_MAT5) {
    size_t count = 0;
    if (!ScanMat5Elements(path, &count, problem)) return nullptr;
    *num_elements = count;
  }
  return mat;
}

std::string ClassName(const matvar_t& var) {
  if (var.isLogical) return "logical";
  switch (var.class_type) {
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_FUNCTION:
      return "function";
    case MAT_C_OPAQUE:
      return "opaque";
    case MAT_C_EMPTY:
      return "empty";
  }
  return "unknown";
}

bool IsNumericClass(const matvar_t& var) {
  if (var.isLogical) return false;
  switch (var.class_type) {
    case MAT_C_DOUBLE:
    case MAT_C_SINGLE:
    case MAT_C_INT8:
    case MAT_C_UINT8:
    case MAT_C_INT16:
    case MAT_C_UINT16:
    case MAT_C_INT32:
    case MAT_C_UINT32:
    case MAT_C_INT64:
    case MAT_C_UINT64:
      return true;
    default:
      return false;
  }
}

MatVariableInfo InfoOf(const matvar_t& var) {
  MatVariableInfo info;
  info.name = var.name != nullptr ? var.name : "";
  if (var.dims != nullptr && var.rank > 0) info.dims.assign(var.dims, var.dims + var.rank);
  info.class_name = ClassName(var);
  info.is_numeric = IsNumericClass(var);
  info.is_complex = var.isComplex != 0;
  return info;
}

// Reads the info of every variable from the start of the file. False if matio stops early
// (fewer than `expected` variables, when known) or reports an error.
bool ListOpen(mat_t* mat, MatioSession* session, size_t expected,
              std::vector<MatVariableInfo>* vars, std::string* problem) {
  vars->clear();
  session->Clear();
  if (Mat_Rewind(mat) != 0) {
    *problem = "cannot rewind the file" + session->Detail();
    return false;
  }
  while (true) {
    MatVar var(Mat_VarReadNextInfo(mat));
    if (var == nullptr) break;
    vars->push_back(InfoOf(*var));
  }
  const bool known = expected != std::numeric_limits<size_t>::max();
  if ((known && vars->size() != expected) || session->HasErrors()) {
    *problem = "the file is damaged: only " + std::to_string(vars->size()) +
               (known ? " of " + std::to_string(expected) : std::string()) +
               " variables could be read" + session->Detail();
    return false;
  }
  return true;
}

template <typename T>
void ConvertToDouble(const void* data, size_t count, std::vector<double>* out) {
  const T* begin = static_cast<const T*>(data);
  out->assign(begin, begin + count);
}

bool ConvertData(const matvar_t& var, size_t count, std::vector<double>* out) {
  switch (var.class_type) {
    case MAT_C_DOUBLE:
      ConvertToDouble<double>(var.data, count, out);
      return true;
    case MAT_C_SINGLE:
      ConvertToDouble<float>(var.data, count, out);
      return true;
    case MAT_C_INT8:
      ConvertToDouble<int8_t>(var.data, count, out);
      return true;
    case MAT_C_UINT8:
      ConvertToDouble<uint8_t>(var.data, count, out);
      return true;
    case MAT_C_INT16:
      ConvertToDouble<int16_t>(var.data, count, out);
      return true;
    case MAT_C_UINT16:
      ConvertToDouble<uint16_t>(var.data, count, out);
      return true;
    case MAT_C_INT32:
      ConvertToDouble<int32_t>(var.data, count, out);
      return true;
    case MAT_C_UINT32:
      ConvertToDouble<uint32_t>(var.data, count, out);
      return true;
    case MAT_C_INT64:
      ConvertToDouble<int64_t>(var.data, count, out);
      return true;
    case MAT_C_UINT64:
      ConvertToDouble<uint64_t>(var.data, count, out);
      return true;
    default:
      return false;
  }
}

// ---------------------------------------------------------------------------------------------
// Writing.

std::string ParentDirectory(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Flushes a closed file's data to disk (fsync works on a read-only descriptor).
bool SyncFile(const std::string& path, std::string* problem) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    *problem = ErrnoText(errno);
    return false;
  }
  const bool ok = fsync(fd) == 0;
  if (!ok) *problem = ErrnoText(errno);
  close(fd);
  return ok;
}

void SyncDirectoryBestEffort(const std::string& directory) {
  const int fd = open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  fsync(fd);
  close(fd);
}

// A variable to write, without a copy of its values.
struct VariableView {
  std::string name;
  const double* values;
  size_t size;
  bool is_scalar;
};

// Writes the already validated variables to `temp_path` with matio.
bool WriteVariablesWithMatio(const std::string& temp_path,
                             const std::vector<VariableView>& variables, std::string* problem) {
  MatioSession session;
  mat_t* mat = Mat_CreateVer(temp_path.c_str(), nullptr, MAT_FT_MAT5);
  if (mat == nullptr) {
    *problem = "matio cannot create the file" + session.Detail();
    return false;
  }
  bool ok = true;
  for (const VariableView& variable : variables) {
    size_t dims[2] = {variable.size, 1};
    // MAT_F_DONT_COPY_DATA: matio writes straight from our buffer and Mat_VarFree leaves it.
    MatVar var(Mat_VarCreate(variable.name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                             const_cast<double*>(variable.values), MAT_F_DONT_COPY_DATA));
    if (var == nullptr) {
      *problem = "matio cannot create variable " + Quoted(variable.name) + session.Detail();
      ok = false;
      break;
    }
    if (Mat_VarWrite(mat, var.get(), MAT_COMPRESSION_NONE) != 0 || session.HasErrors()) {
      *problem = "writing variable " + Quoted(variable.name) + " failed" + session.Detail();
      ok = false;
      break;
    }
  }
  if (Mat_Close(mat) != 0 && ok) {
    *problem = "closing the file failed (disk full?)" + session.Detail();
    ok = false;
  }
  return ok;
}

}  // namespace

bool IsValidMatlabName(const std::string& name) {
  static const std::set<std::string>* const kKeywords = new std::set<std::string>{
      "break",      "case",   "catch",    "classdef", "continue", "else",      "elseif",
      "end",        "for",    "function", "global",   "if",       "otherwise", "parfor",
      "persistent", "return", "spmd",     "switch",   "try",      "while"};
  if (name.empty() || name.size() > kMaxMatlabNameLength) return false;
  if (!std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x80 || !(std::isalnum(u) || c == '_')) return false;
  }
  return kKeywords->count(name) == 0;
}

bool ListMatVariables(const std::string& path, std::vector<MatVariableInfo>* vars,
                      std::string* error) {
  const std::string context = "cannot list the variables of " + Quoted(path) + ": ";
  if (vars == nullptr) return Fail(error, context + "no output vector given");
  MatioSession session;
  size_t expected = 0;
  std::string problem;
  MatFile mat = OpenMatForReading(path, &session, &expected, &problem);
  if (mat == nullptr) return Fail(error, context + problem);
  std::vector<MatVariableInfo> listed;
  if (!ListOpen(mat.get(), &session, expected, &listed, &problem)) {
    return Fail(error, context + problem);
  }
  *vars = std::move(listed);
  return true;
}

bool ReadMatVector(const std::string& path, const std::string& variable,
                   std::vector<double>* values, std::string* error) {
  return ReadMatVectorRange(path, variable, 0, 0, values, nullptr, error);
}

bool ReadMatVectorRange(const std::string& path, const std::string& variable, size_t first,
                        size_t count_wanted, std::vector<double>* values, size_t* total,
                        std::string* error) {
  const std::string context =
      "cannot read variable " + Quoted(variable) + " from " + Quoted(path) + ": ";
  if (values == nullptr) return Fail(error, context + "no output vector given");
  MatioSession session;
  size_t expected = 0;
  std::string problem;
  MatFile mat = OpenMatForReading(path, &session, &expected, &problem);
  if (mat == nullptr) return Fail(error, context + problem);

  session.Clear();
  MatVar info(variable.empty() ? nullptr : Mat_VarReadInfo(mat.get(), variable.c_str()));
  if (info == nullptr) {
    std::vector<MatVariableInfo> listed;
    if (!ListOpen(mat.get(), &session, expected, &listed, &problem)) {
      return Fail(error, context + problem);
    }
    for (const MatVariableInfo& v : listed) {
      if (v.name == variable) {
        return Fail(error, context + "its header cannot be read" + session.Detail());
      }
    }
    std::string message = context + "no such variable; the file has ";
    if (listed.empty()) message += "no variables";
    for (size_t i = 0; i < listed.size() && i < kMaxNamesInMessage; ++i) {
      if (i > 0) message += ", ";
      message +=
          listed[i].name + " (" + DimsText(listed[i].dims) + " " + listed[i].class_name + ")";
    }
    if (listed.size() > kMaxNamesInMessage) {
      message += " and " + std::to_string(listed.size() - kMaxNamesInMessage) + " more";
    }
    return Fail(error, message);
  }

  const MatVariableInfo meta = InfoOf(*info);
  const std::string shape = DimsText(meta.dims) + " " + meta.class_name;
  if (!meta.is_numeric) {
    return Fail(error, context + "it is a " + shape + " variable, not a numeric array");
  }
  if (meta.is_complex) {
    return Fail(error, context + "it is complex (" + shape + "); only real data are supported");
  }
  size_t count = 0;
  if (!ElementCount(meta.dims, &count)) {
    return Fail(error, context + "its dimensions " + DimsText(meta.dims) + " overflow");
  }
  if (count == 0) return Fail(error, context + "it is empty (" + shape + ")");
  if (first >= count) {
    return Fail(error, context + "it has " + std::to_string(count) + " elements; sample " +
                           std::to_string(first) + " is beyond its end");
  }
  const size_t wanted = count_wanted == 0 ? count - first : std::min(count_wanted, count - first);
  if (total != nullptr) *total = count;
  // A part of a double vector: read just that part, so that a long record can be read block by
  // block in bounded memory.
  const bool is_vector = meta.dims.size() == 2 && (meta.dims[0] == 1 || meta.dims[1] == 1);
  if ((first > 0 || wanted < count) && is_vector && info->class_type == MAT_C_DOUBLE) {
    std::vector<double> part(wanted);
    if (first + wanted > static_cast<size_t>(std::numeric_limits<int>::max())) {
      return Fail(error, context + "the part asked for is beyond 2^31 elements");
    }
    // Linear indexing reads the part in one go (Mat_VarReadData's hyperslab path is ~100× slower
    // for a long column: 5.5 s against 0.06 s for 2^22 doubles).
    session.Clear();
    if (Mat_VarReadDataLinear(mat.get(), info.get(), part.data(), static_cast<int>(first), 1,
                              static_cast<int>(wanted)) != 0 ||
        session.HasErrors()) {
      return Fail(error, context + "elements " + std::to_string(first) + "…" +
                             std::to_string(first + wanted) + " cannot be read" +
                             session.Detail());
    }
    *values = std::move(part);
    return true;
  }
  info.reset();

  session.Clear();
  MatVar var(Mat_VarRead(mat.get(), variable.c_str()));
  if (var == nullptr || session.HasErrors()) {
    return Fail(error, context + "its data cannot be read" + session.Detail());
  }
  // Defence in depth: the data must be as large as the dimensions say.
  const MatVariableInfo read_meta = InfoOf(*var);
  size_t read_count = 0;
  const size_t element_size = Mat_SizeOfClass(var->class_type);
  if (var->data == nullptr || read_meta.dims != meta.dims || read_meta.is_complex ||
      !ElementCount(read_meta.dims, &read_count) || read_count != count || element_size == 0 ||
      static_cast<size_t>(var->data_size) != element_size || var->nbytes / element_size < count) {
    return Fail(error, context + "its data are truncated or inconsistent: " +
                           std::to_string(var->nbytes) + " bytes for " + std::to_string(count) +
                           " elements of " + meta.class_name + session.Detail());
  }
  std::vector<double> converted;
  if (!ConvertData(*var, count, &converted)) {
    return Fail(error, context + "unsupported class " + meta.class_name);
  }
  if (first > 0 || wanted < count) {
    converted = std::vector<double>(converted.begin() + static_cast<long>(first),
                                    converted.begin() + static_cast<long>(first + wanted));
  }
  *values = std::move(converted);
  return true;
}

bool ReadMatScalar(const std::string& path, const std::string& variable, double* value,
                   std::string* error) {
  if (value == nullptr) {
    return Fail(error, "cannot read variable " + Quoted(variable) + " from " + Quoted(path) +
                           ": no output given");
  }
  std::vector<double> values;
  if (!ReadMatVector(path, variable, &values, error)) return false;
  if (values.size() != 1) {
    return Fail(error, "cannot read variable " + Quoted(variable) + " from " + Quoted(path) +
                           ": expected a scalar, found " + std::to_string(values.size()) +
                           " elements");
  }
  *value = values[0];
  return true;
}

namespace {

// Validates and writes `variables` atomically to `path`.
bool WriteViews(const std::string& path, const std::vector<VariableView>& variables,
                std::string* error) {
  const std::string context = "cannot write " + Quoted(path) + ": ";
  if (path.empty()) return Fail(error, "cannot write a MAT file: empty path");
  std::set<std::string> seen;
  for (const VariableView& variable : variables) {
    if (!IsValidMatlabName(variable.name)) {
      return Fail(error, context + Quoted(variable.name) +
                             " is not a valid MATLAB variable name (a letter, then letters, "
                             "digits or '_', at most 63 characters, not a keyword)");
    }
    if (!seen.insert(variable.name).second) {
      return Fail(error, context + "variable " + Quoted(variable.name) + " is given twice");
    }
    if (variable.is_scalar && variable.size != 1) {
      return Fail(error, context + "scalar variable " + Quoted(variable.name) + " has " +
                             std::to_string(variable.size) + " values, expected 1");
    }
    if (variable.size == 0) {
      return Fail(error, context + "variable " + Quoted(variable.name) + " has no values");
    }
  }

  const std::string temp_path = path + ".tmp." + std::to_string(getpid());
  // Create the temporary file ourselves first, for an exact reason if that is impossible.
  const int fd = open(temp_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int saved = errno;
    return Fail(error, context + "cannot create temporary file " + Quoted(temp_path) + ": " +
                           ErrnoText(saved));
  }
  close(fd);

  std::string problem;
  bool ok = WriteVariablesWithMatio(temp_path, variables, &problem);
  if (ok) {
    // Check what landed on disk: every variable complete, none missing.
    size_t count = 0;
    if (!ScanMat5Elements(temp_path, &count, &problem)) {
      problem = "the written file does not check out: " + problem +
                " (was the write cut short? is the disk full, or a file-size limit set, ulimit -f?)";
      ok = false;
    } else if (count != variables.size()) {
      problem = "the written file holds " + std::to_string(count) + " of " +
                std::to_string(variables.size()) + " variables: the write was cut short (is " +
                "the disk full, or a file-size limit set, ulimit -f?)";
      ok = false;
    }
  }
  if (ok && !SyncFile(temp_path, &problem)) {
    problem = "cannot flush " + Quoted(temp_path) + " to disk: " + problem;
    ok = false;
  }
  if (ok && std::rename(temp_path.c_str(), path.c_str()) != 0) {
    problem = "cannot rename " + Quoted(temp_path) + " to it: " + ErrnoText(errno);
    ok = false;
  }
  if (!ok) {
    unlink(temp_path.c_str());
    return Fail(error, context + problem);
  }
  SyncDirectoryBestEffort(ParentDirectory(path));
  return true;
}

}  // namespace

bool WriteMatFile(const std::string& path, const std::vector<MatVariable>& variables,
                  std::string* error) {
  std::vector<VariableView> views;
  views.reserve(variables.size());
  for (const MatVariable& v : variables) {
    views.push_back({v.name, v.values.data(), v.values.size(), v.is_scalar});
  }
  return WriteViews(path, views, error);
}

std::string CwruVariablePrefix(const std::string& name) {
  if (name.empty()) return "";
  const bool all_digits = std::all_of(name.begin(), name.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
  std::string prefix = "X";
  if (all_digits && name.size() < 3) prefix += std::string(3 - name.size(), '0');
  prefix += name;
  return IsValidMatlabName(prefix) ? prefix : "";
}

bool WriteCwruStyleMat(const std::string& path, const std::string& name,
                       const std::vector<double>& drive_end, double rpm, std::string* error) {
  return WriteCwruStyleMat(path, name, drive_end, {}, rpm, error);
}

bool WriteCwruStyleMat(const std::string& path, const std::string& name,
                       const std::vector<double>& drive_end,
                       const std::vector<CwruChannel>& extra_channels, double rpm,
                       std::string* error) {
  return WriteCwruStyleMat(path, name, drive_end, extra_channels, rpm, 0.0, error);
}

// fs_hz = 0: no rate variable (the CWRU layout proper).
bool WriteCwruStyleMat(const std::string& path, const std::string& name,
                       const std::vector<double>& drive_end,
                       const std::vector<CwruChannel>& extra_channels, double rpm, double fs_hz,
                       std::string* error) {
  const std::string context = "cannot write " + Quoted(path) + ": ";
  const std::string prefix = CwruVariablePrefix(name);
  if (prefix.empty()) {
    return Fail(error, context + "record name " + Quoted(name) +
                           " must be non-empty letters, digits or '_' (e.g. \"sim\" or \"131\")");
  }
  if (!std::isfinite(rpm)) {
    return Fail(error, context + "rpm is not finite (" + std::to_string(rpm) + ")");
  }
  std::vector<VariableView> views;
  views.reserve(extra_channels.size() + 3);
  views.push_back({prefix + kCwruDriveEndSuffix, drive_end.data(), drive_end.size(), false});
  for (const CwruChannel& channel : extra_channels) {
    views.push_back({prefix + channel.first, channel.second.data(), channel.second.size(), false});
  }
  views.push_back({prefix + kCwruRpmSuffix, &rpm, 1, true});
  if (fs_hz != 0.0) {
    if (!(std::isfinite(fs_hz) && fs_hz > 0.0)) {
      return Fail(error, context + "fs_hz = " + std::to_string(fs_hz) + " is not a positive rate");
    }
    views.push_back({prefix + kCwruRateSuffix, &fs_hz, 1, true});
  }
  return WriteViews(path, views, error);
}

}  // namespace bearingcal
