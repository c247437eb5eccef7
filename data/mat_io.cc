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

#include "base/error.h"

namespace bearingcal {
namespace {

// MAT Level 5 data-element types that may appear at the top level of a file.
constexpr uint32_t kMiMatrix = 14;
constexpr uint32_t kMiCompressed = 15;
constexpr size_t kMat5HeaderBytes = 128;
constexpr size_t kMaxMatlabNameLength = 63;  // MATLAB namelengthmax
constexpr size_t kMaxNamesInMessage = 20;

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

// ---------------------------------------------------------------------------------------------
// Decoding Level 5 tags.

uint32_t DecodeU32(const unsigned char* bytes, bool big_endian) {
  if (big_endian) {
    return (uint32_t{bytes[0]} << 24) | (uint32_t{bytes[1]} << 16) | (uint32_t{bytes[2]} << 8) |
           uint32_t{bytes[3]};
  }
  return (uint32_t{bytes[3]} << 24) | (uint32_t{bytes[2]} << 16) | (uint32_t{bytes[1]} << 8) |
         uint32_t{bytes[0]};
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

// ---------------------------------------------------------------------------------------------
// The whole-structure check (docs/errors.md, "Resource limits").
//
// matio trusts the sizes a file states: it mallocs a name, a dimensions array or a data buffer of
// the stated length and, when the file ends sooner, zero-fills the rest (1.5.23's read helper
// memsets the whole buffer after a short fread). A 52-byte file that states a 512 MiB name thus
// costs 512 MiB and 1.5 s. So nothing reaches matio before every length in it has been checked
// against the bytes that hold it: Level 5 variables recursively, down to every cell and field;
// Level 4 files matio never sees at all (ParseMat4 and ReadMat4 below read them).

// Limits of the check; a file beyond them is refused with a message that names the limit.
constexpr size_t kMaxMatNodes = 4096;   // variables, cells and fields in one file, all levels
constexpr int kMaxMatDepth = 16;        // nesting of cells and structs
constexpr uint64_t kMaxInflation = 8;   // a compressed variable inflates to ≤ 8× its bytes + 4 KiB

// Bytes of an element, read at absolute offsets that never decrease between calls that matter
// (the walk goes forward), from the file or from a compressed element's inflated stream.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual bool Read(uint64_t offset, size_t size, unsigned char* out) = 0;
};

bool PreadAll(int fd, uint64_t offset, size_t size, unsigned char* out) {
  size_t done = 0;
  while (done < size) {
    const ssize_t got = pread(fd, out + done, size - done, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    done += static_cast<size_t>(got);
  }
  return true;
}

class FileSource : public ByteSource {
 public:
  explicit FileSource(int fd) : fd_(fd) {}
  bool Read(uint64_t offset, size_t size, unsigned char* out) override {
    return PreadAll(fd_, offset, size, out);
  }

 private:
  int fd_;
};

// The inflated data of a miCOMPRESSED element (`in_size` bytes from `in_offset` of the file),
// forward only: a skipped stretch is inflated into a scratch buffer, never kept.
class InflateSource : public ByteSource {
 public:
  InflateSource(int fd, uint64_t in_offset, uint64_t in_size)
      : fd_(fd), in_offset_(in_offset), in_left_(in_size) {
    std::memset(&z_, 0, sizeof z_);
    initialized_ = inflateInit(&z_) == Z_OK;
    ok_ = initialized_;
  }
  // The stream is ended whatever happened since (a data error clears ok_, not initialized_: the
  // campaign's leak of 21 KiB per damaged compressed variable).
  ~InflateSource() override {
    if (initialized_) inflateEnd(&z_);
  }
  InflateSource(const InflateSource&) = delete;
  InflateSource& operator=(const InflateSource&) = delete;

  bool Read(uint64_t offset, size_t size, unsigned char* out) override {
    if (!ok_ || offset < pos_) return false;
    unsigned char scratch[16384];
    while (pos_ < offset) {
      if (!Produce(scratch, static_cast<size_t>(std::min<uint64_t>(sizeof scratch, offset - pos_)))) {
        return false;
      }
    }
    return Produce(out, size);
  }

 private:
  bool Produce(unsigned char* out, size_t size) {
    z_.next_out = out;
    z_.avail_out = static_cast<uInt>(size);
    while (z_.avail_out > 0) {
      if (ended_) return false;
      if (z_.avail_in == 0) {
        if (in_left_ == 0) return false;
        const size_t n = static_cast<size_t>(std::min<uint64_t>(sizeof in_, in_left_));
        if (!PreadAll(fd_, in_offset_, n, in_)) return false;
        in_offset_ += n;
        in_left_ -= n;
        z_.next_in = in_;
        z_.avail_in = static_cast<uInt>(n);
      }
      const int rc = inflate(&z_, Z_NO_FLUSH);
      if (rc == Z_STREAM_END) {
        ended_ = true;
      } else if (rc != Z_OK) {
        ok_ = false;
        return false;
      }
    }
    pos_ += size;
    return true;
  }

  int fd_;
  uint64_t in_offset_;
  uint64_t in_left_;
  z_stream z_;
  bool initialized_ = false;
  bool ok_ = false;
  bool ended_ = false;
  uint64_t pos_ = 0;
  unsigned char in_[16384];
};

// Bytes per element of a Level 5 data type that can hold array data (0: not such a type).
uint64_t Mat5TypeBytes(uint32_t type) {
  switch (type) {
    case 1: case 2: case 16: return 1;  // miINT8, miUINT8, miUTF8
    case 3: case 4: case 17: return 2;  // miINT16, miUINT16, miUTF16
    case 5: case 6: case 7: case 18: return 4;  // miINT32, miUINT32, miSINGLE, miUTF32
    case 9: case 12: case 13: return 8;  // miDOUBLE, miINT64, miUINT64
    default: return 0;
  }
}

struct Mat5Sub {
  uint32_t type = 0;
  uint64_t data = 0;   // absolute offset of its data
  uint64_t bytes = 0;  // its data bytes, as stated
  uint64_t next = 0;   // absolute offset of the next subelement
};

struct Mat5Walk {
  ByteSource* source = nullptr;
  bool big_endian = false;
  uint64_t max_elements = 0;  // of any array: the bytes that store the top-level variable
  size_t nodes = 0;
  std::string why;
};

bool Damaged(Mat5Walk* walk, const std::string& why) {
  walk->why = why;
  return false;
}

// The subelement tag at `at` (regular or 8-byte small format). Its data may still lie beyond `end`.
bool ReadSub(Mat5Walk* walk, uint64_t at, uint64_t end, const char* what, Mat5Sub* sub) {
  if (at + 8 > end) return Damaged(walk, std::string("it is too short for its ") + what);
  unsigned char tag[8];
  if (!walk->source->Read(at, 8, tag)) {
    return Damaged(walk, std::string("its ") + what + " cannot be read (damaged compressed data?)");
  }
  const uint32_t word = DecodeU32(tag, walk->big_endian);
  if ((word >> 16) != 0) {
    sub->type = word & 0xFFFF;
    sub->bytes = word >> 16;
    sub->data = at + 4;
    sub->next = at + 8;
    if (sub->bytes > 4) {
      return Damaged(walk, std::string("its ") + what + " subelement is damaged (" +
                               std::to_string(sub->bytes) + " bytes in a 4-byte small element)");
    }
  } else {
    sub->type = word;
    sub->bytes = DecodeU32(tag + 4, walk->big_endian);
    sub->data = at + 8;
    sub->next = at + 8 + (sub->bytes + 7) / 8 * 8;
  }
  return true;
}

std::string SubText(const Mat5Sub& sub, uint64_t element_bytes) {
  return std::to_string(sub.bytes) + " bytes of type " + std::to_string(sub.type) + " in a " +
         std::to_string(element_bytes) + "-byte variable";
}

bool CheckMat5Array(Mat5Walk* walk, uint64_t begin, uint64_t end, int depth);

// `count` miMATRIX subelements from `at` (the cells of a cell array, the fields of a struct).
bool CheckMat5Children(Mat5Walk* walk, uint64_t at, uint64_t end, uint64_t count, int depth,
                       const char* what) {
  if (count > (end - std::min(at, end)) / 8) {
    return Damaged(walk, "its dimensions claim " + std::to_string(count) + " " + what +
                             ", more than its " + std::to_string(end - std::min(at, end)) +
                             " remaining bytes can hold");
  }
  for (uint64_t k = 0; k < count; ++k) {
    Mat5Sub child;
    if (!ReadSub(walk, at, end, what, &child)) return false;
    if (child.type != kMiMatrix || child.data + child.bytes > end) {
      return Damaged(walk, "its " + Ordinal(static_cast<size_t>(k + 1)) + " of " +
                               std::to_string(count) + " " + what + " is damaged (" +
                               SubText(child, end - at) + ")");
    }
    if (!CheckMat5Array(walk, child.data, child.data + child.bytes, depth + 1)) return false;
    at = child.data + child.bytes;  // elements inside a miMATRIX are 8-byte multiples
  }
  return true;
}

// Checks the miMATRIX element whose data are the bytes [begin, end): array flags, dimensions,
// name, and then by class its data subelements or, recursively, its cells and fields.
bool CheckMat5Array(Mat5Walk* walk, uint64_t begin, uint64_t end, int depth) {
  const uint64_t n = end - begin;
  if (n == 0) return true;  // an empty element (MATLAB writes them for [] in cells)
  if (++walk->nodes > kMaxMatNodes) {
    return Damaged(walk, "it holds more than " + std::to_string(kMaxMatNodes) +
                             " variables, cells and fields, the reader's limit");
  }
  if (depth > kMaxMatDepth) {
    return Damaged(walk, "its cells or structs nest deeper than " + std::to_string(kMaxMatDepth) +
                             " levels, the reader's limit");
  }
  Mat5Sub flags;
  if (n < 16) return Damaged(walk, "it is too short for its array flags");
  if (!ReadSub(walk, begin, end, "array flags", &flags)) return false;
  if (flags.type != 6 || flags.bytes != 8 || flags.data + 8 > end) {
    return Damaged(walk, "its array flags are damaged (not an 8-byte miUINT32 subelement)");
  }
  unsigned char f[8];
  if (!walk->source->Read(flags.data, 8, f)) return Damaged(walk, "its array flags cannot be read");
  const uint32_t class_id = DecodeU32(f, walk->big_endian) & 0xFF;
  const bool complex = (DecodeU32(f, walk->big_endian) & 0x0800) != 0;

  Mat5Sub dims;
  if (n < 24) return Damaged(walk, "it is too short for its dimensions");
  if (!ReadSub(walk, flags.next, end, "dimensions", &dims)) return false;
  if (dims.type != 5 || dims.bytes < 8 || dims.bytes % 4 != 0 || dims.data + dims.bytes > end) {
    return Damaged(walk, "its dimensions subelement is damaged (" + SubText(dims, n) + ")");
  }
  uint64_t elements = 1;
  const uint64_t cap = uint64_t{1} << 40;
  for (uint64_t k = 0; k < dims.bytes / 4; k += 64) {
    unsigned char d[256];
    const size_t chunk = static_cast<size_t>(std::min<uint64_t>(64, dims.bytes / 4 - k));
    if (!walk->source->Read(dims.data + 4 * k, 4 * chunk, d)) {
      return Damaged(walk, "its dimensions cannot be read");
    }
    for (size_t i = 0; i < chunk; ++i) {
      const uint32_t v = DecodeU32(d + 4 * i, walk->big_endian);
      if (v > static_cast<uint32_t>(std::numeric_limits<int32_t>::max())) {
        return Damaged(walk, "it has a negative dimension");
      }
      elements = v == 0 ? 0 : (elements > cap / v ? cap : elements * v);
    }
  }
  Mat5Sub name;
  if (!ReadSub(walk, dims.next, end, "name", &name)) return false;
  if ((name.type != 1 && name.type != 2) || name.data + name.bytes > end) {
    return Damaged(walk, "its name subelement is damaged (" + SubText(name, n) + ")");
  }
  const uint64_t after_name = std::min(name.next, end);

  switch (class_id) {
    case 1:  // cell
      return CheckMat5Children(walk, after_name, end, elements, depth, "cells");
    case 2:    // struct
    case 3: {  // object: its class name first
      uint64_t at = after_name;
      if (class_id == 3) {
        Mat5Sub class_name;
        if (!ReadSub(walk, at, end, "class name", &class_name)) return false;
        if (class_name.type != 1 || class_name.data + class_name.bytes > end) {
          return Damaged(walk, "its class name is damaged (" + SubText(class_name, n) + ")");
        }
        at = std::min(class_name.next, end);
      }
      Mat5Sub length;
      if (!ReadSub(walk, at, end, "field-name length", &length)) return false;
      if (length.type != 5 || length.bytes != 4 || length.data + 4 > end) {
        return Damaged(walk, "its field-name length is damaged (" + SubText(length, n) + ")");
      }
      unsigned char l[4];
      if (!walk->source->Read(length.data, 4, l)) return Damaged(walk, "its fields cannot be read");
      const uint64_t field_name_bytes = DecodeU32(l, walk->big_endian);
      Mat5Sub names;
      if (!ReadSub(walk, length.next, end, "field names", &names)) return false;
      if (names.type != 1 || names.data + names.bytes > end || field_name_bytes > 4096 ||
          (field_name_bytes == 0 ? names.bytes != 0 : names.bytes % field_name_bytes != 0)) {
        return Damaged(walk, "its field names are damaged (" + SubText(names, n) + ", " +
                                 std::to_string(field_name_bytes) + " bytes a name)");
      }
      const uint64_t fields = field_name_bytes == 0 ? 0 : names.bytes / field_name_bytes;
      const uint64_t children = fields == 0 ? 0 : (elements > cap / fields ? cap : elements * fields);
      return CheckMat5Children(walk, std::min(names.next, end), end, children, depth, "fields");
    }
    case 5: {  // sparse: row indices, column starts, values (not read as data here)
      uint64_t at = after_name;
      const char* parts[2] = {"row indices", "column starts"};
      for (const char* part : parts) {
        Mat5Sub sub;
        if (!ReadSub(walk, at, end, part, &sub)) return false;
        if (Mat5TypeBytes(sub.type) == 0 || sub.data + sub.bytes > end) {
          return Damaged(walk, std::string("its ") + part + " are damaged (" + SubText(sub, n) + ")");
        }
        at = std::min(sub.next, end);
      }
      return true;
    }
    case 4:  // char
    case 6: case 7: case 8: case 9: case 10: case 11: case 12: case 13: case 14: case 15: {
      if (elements > walk->max_elements) {
        return Damaged(walk, "its dimensions claim " + std::to_string(elements) +
                                 " elements, more than its " + std::to_string(walk->max_elements) +
                                 " bytes can hold");
      }
      uint64_t at = after_name;
      for (int part = 0; part < (complex ? 2 : 1); ++part) {
        if (elements == 0 && at + 8 > end) return true;  // an empty array may stop here
        const char* what = part == 0 ? "data" : "imaginary part";
        Mat5Sub sub;
        if (!ReadSub(walk, at, end, what, &sub)) return false;
        const uint64_t size = Mat5TypeBytes(sub.type);
        if (size == 0 || sub.data + sub.bytes > end) {
          return Damaged(walk, std::string("its ") + what + " subelement is damaged (" +
                                   SubText(sub, n) + ")");
        }
        if (sub.bytes / size < elements) {
          return Damaged(walk, "its dimensions claim " + std::to_string(elements) +
                                   " elements, more than its " + std::to_string(sub.bytes) +
                                   " bytes of " + what + " hold");
        }
        at = std::min(sub.next, end);
      }
      return true;
    }
    default:
      return Damaged(walk, "its MATLAB class (id " + std::to_string(class_id) +
                               ") is not one this reader takes (numeric, logical, char, cell, "
                               "struct, object, sparse)");
  }
}

struct FdCloser {
  explicit FdCloser(int fd) : fd(fd) {}
  ~FdCloser() {
    if (fd >= 0) close(fd);
  }
  FdCloser(const FdCloser&) = delete;
  FdCloser& operator=(const FdCloser&) = delete;
  int fd;
};

// Walks the data elements of a Level 5 file, each checked whole (CheckMat5Array). On success
// *num_elements is the number of variables stored. On failure *problem says what is wrong
// (without naming the file).
bool ScanMat5Elements(const std::string& path, size_t* num_elements, std::string* problem) {
  FdCloser file(open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (file.fd < 0) {
    *problem = ErrnoText(errno);
    return false;
  }
  struct stat st;
  if (fstat(file.fd, &st) != 0) {
    *problem = ErrnoText(errno);
    return false;
  }
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  unsigned char header[kMat5HeaderBytes];
  if (size < kMat5HeaderBytes || !PreadAll(file.fd, 0, kMat5HeaderBytes, header)) {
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

  FileSource file_source(file.fd);
  size_t nodes = 0;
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
    if (!PreadAll(file.fd, pos, 8, tag)) {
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
    unsigned char start[256];
    const size_t available =
        static_cast<size_t>(std::min<uint64_t>({sizeof(start), remaining - 8, uint64_t{nbytes}}));
    const bool have_start =
        type == kMiMatrix && available > 0 && PreadAll(file.fd, pos + 8, available, start);
    const std::string name = have_start ? Mat5ElementName(start, available, big_endian) : "";
    if (end > size) {
      std::string what = "the " + Ordinal(count + 1) + " variable";
      if (type == kMiMatrix) {
        if (!name.empty()) what += " (" + Quoted(name) + ")";
      } else {
        what += " (compressed)";
      }
      *problem = "the file is truncated: it has " + std::to_string(size) + " bytes, but " + what +
                 ", stored from byte " + std::to_string(pos) + ", needs " +
                 std::to_string(end - size) + " more bytes (an interrupted download or copy?)";
      return false;
    }
    Mat5Walk walk;
    walk.big_endian = big_endian;
    walk.nodes = nodes;
    walk.max_elements = nbytes;
    bool ok = true;
    std::string what;
    if (type == kMiMatrix) {
      walk.source = &file_source;
      ok = CheckMat5Array(&walk, pos + 8, end, 0);
      what = name.empty() ? "" : " (" + Quoted(name) + ")";
    } else {
      // Compressed: the inflated stream holds one miMATRIX element, checked as it inflates.
      what = " (compressed)";
      InflateSource inflated(file.fd, pos + 8, nbytes);
      walk.source = &inflated;
      unsigned char inner[8];
      if (!inflated.Read(0, 8, inner) || DecodeU32(inner, big_endian) != kMiMatrix) {
        ok = Damaged(&walk, "its compressed data do not inflate to a variable");
      } else {
        const uint64_t inner_bytes = DecodeU32(inner + 4, big_endian);
        if (inner_bytes > kMaxInflation * nbytes + 4096) {
          ok = Damaged(&walk, "it claims " + std::to_string(inner_bytes) + " bytes, more than " +
                                  std::to_string(kMaxInflation) + " times its " +
                                  std::to_string(nbytes) +
                                  " compressed bytes (the reader's limit; save it uncompressed)");
        } else {
          ok = CheckMat5Array(&walk, 8, 8 + inner_bytes, 0);
        }
      }
    }
    if (!ok) {
      *problem = "the file is damaged: the " + Ordinal(count + 1) + " variable" + what +
                 ", stored from byte " + std::to_string(pos) + ": " + walk.why;
      return false;
    }
    nodes = std::max(walk.nodes, nodes + 1);
    if (nodes > kMaxMatNodes) {
      *problem = "the file holds more than " + std::to_string(kMaxMatNodes) +
                 " variables, cells and fields, the reader's limit";
      return false;
    }
    ++count;
    pos = end;
  }
  *num_elements = count;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Level 4, read here (matio never sees a Level 4 file).
//
// A variable: a 20-byte header — type MOPT, rows, columns, imaginary flag, name length, each a
// 32-bit integer in the byte order that M names (0 little, 1 big endian) — then the name
// (NUL-terminated), then rows × columns elements of type P (real part, then imaginary part).

struct Mat4Var {
  std::string name;
  uint64_t rows = 0;
  uint64_t cols = 0;
  uint32_t p = 0;  // 0 double, 1 single, 2 int32, 3 int16, 4 uint16, 5 uint8
  uint32_t t = 0;  // 0 numeric, 1 text, 2 sparse
  bool imaginary = false;
  bool big_endian = false;
  uint64_t data = 0;  // offset of the real part
};

constexpr uint64_t kMat4TypeBytes[6] = {8, 4, 4, 2, 2, 1};
constexpr uint32_t kMat4MaxNameBytes = 64;  // 63 characters (MATLAB namelengthmax) and a NUL

// Parses every Level 4 variable header of the file and checks that it lies inside the file.
// `why_not_5` (may be empty) says why the file is not Level 5 / v7.3, for the message.
bool ParseMat4(int fd, uint64_t size, const std::string& why_not_5, std::vector<Mat4Var>* vars,
               std::string* problem) {
  vars->clear();
  uint64_t pos = 0;
  const auto bad = [&](const std::string& why) {
    if (vars->empty()) {
      *problem = "not a MATLAB MAT file (no valid MAT-file header: " +
                 (why_not_5.empty() ? std::string() : why_not_5 + "; ") +
                 "read as Level 4, the header at byte 0 " + why + ")";
    } else {
      *problem = "the file is damaged: its " + Ordinal(vars->size() + 1) +
                 " Level 4 variable (byte " + std::to_string(pos) + ") " + why;
    }
    return false;
  };
  while (pos < size) {
    if (vars->size() >= kMaxMatNodes) {
      return bad("is one more than the reader's limit of " + std::to_string(kMaxMatNodes) +
                 " variables");
    }
    unsigned char h[20];
    if (size - pos < 20) {
      return bad("is cut short: " + std::to_string(size - pos) + " of its 20 bytes are there");
    }
    if (!PreadAll(fd, pos, 20, h)) return bad("cannot be read: " + ErrnoText(errno));
    // matio's rule for the type word: as stored if that is ≤ 4052, else byte-swapped.
    const uint32_t little = DecodeU32(h, false), big = DecodeU32(h, true);
    const bool stored_big = little > 4052;
    const uint32_t type = stored_big ? big : little;
    if (type > 4052) return bad("has no Level 4 type word (MOPT) in either byte order");
    const uint32_t m = type / 1000, o = type / 100 % 10, p = type / 10 % 10, t = type % 10;
    if (m > 1) return bad("names a VAX or Cray number format (M = " + std::to_string(m) + ")");
    if ((m == 1) != stored_big) {
      // matio would read the rest in the order M names, i.e. the wrong one: a name length of
      // 0x20 becomes 512 MiB.
      return bad(std::string("has type ") + std::to_string(type) + " stored " +
                 (stored_big ? "big" : "little") + "-endian, but its M digit says " +
                 (m == 1 ? "big" : "little") + "-endian");
    }
    if (o != 0 || p > 5 || t > 2) {
      return bad("has the invalid type " + std::to_string(type) +
                 " (O must be 0, P at most 5, T at most 2)");
    }
    Mat4Var var;
    var.p = p;
    var.t = t;
    var.big_endian = stored_big;
    const uint32_t rows = DecodeU32(h + 4, stored_big), cols = DecodeU32(h + 8, stored_big);
    const uint32_t imag = DecodeU32(h + 12, stored_big), name_bytes = DecodeU32(h + 16, stored_big);
    if (rows > static_cast<uint32_t>(std::numeric_limits<int32_t>::max()) ||
        cols > static_cast<uint32_t>(std::numeric_limits<int32_t>::max())) {
      return bad("has a negative dimension");
    }
    if (imag > 1) return bad("has the imaginary flag " + std::to_string(imag) + " (not 0 or 1)");
    if (name_bytes == 0 || name_bytes > kMat4MaxNameBytes) {
      return bad("has a name of " + std::to_string(name_bytes) + " bytes (1 to " +
                 std::to_string(kMat4MaxNameBytes) + " with its NUL)");
    }
    if (name_bytes > size - pos - 20) {
      return bad("has a name of " + std::to_string(name_bytes) + " bytes, past the end of the file");
    }
    char name[kMat4MaxNameBytes];
    if (!PreadAll(fd, pos + 20, name_bytes, reinterpret_cast<unsigned char*>(name))) {
      return bad("cannot be read: " + ErrnoText(errno));
    }
    if (name[name_bytes - 1] != '\0' || name[0] == '\0') {
      return bad("has a name that is empty or not NUL-terminated");
    }
    var.name.assign(name);
    var.rows = rows;
    var.cols = cols;
    var.imaginary = imag == 1;
    var.data = pos + 20 + name_bytes;
    const uint64_t left = size - var.data;
    const uint64_t elements = var.rows * var.cols;  // < 2^62
    if (elements > left || elements * kMat4TypeBytes[p] * (imag + 1) > left) {
      return bad("('" + var.name + "', " + std::to_string(rows) + "x" + std::to_string(cols) +
                 ") needs " + std::to_string(elements) + " elements of " +
                 std::to_string(kMat4TypeBytes[p]) + " bytes" + (imag ? " twice" : "") +
                 ", more than the " + std::to_string(left) + " bytes left in the file");
    }
    pos = var.data + elements * kMat4TypeBytes[p] * (imag + 1);
    vars->push_back(std::move(var));
  }
  return true;
}

MatVariableInfo InfoOf4(const Mat4Var& var) {
  MatVariableInfo info;
  info.name = var.name;
  info.dims = {static_cast<size_t>(var.rows), static_cast<size_t>(var.cols)};
  info.class_name = var.t == 1 ? "char" : var.t == 2 ? "sparse" : "double";  // as matio says
  info.is_numeric = var.t == 0;
  info.is_complex = var.imaginary;
  return info;
}

// Reads elements first … first + count − 1 of a real numeric Level 4 variable as doubles.
bool ReadMat4(int fd, const Mat4Var& var, size_t first, size_t count, std::vector<double>* out,
              std::string* problem) {
  const uint64_t bytes = kMat4TypeBytes[var.p];
  std::vector<double> values(count);
  unsigned char buffer[65536];
  size_t done = 0;
  while (done < count) {
    const size_t n = std::min<size_t>(count - done, sizeof buffer / bytes);
    if (!PreadAll(fd, var.data + (first + done) * bytes, n * bytes, buffer)) {
      *problem = "its data cannot be read: " + ErrnoText(errno);
      return false;
    }
    for (size_t i = 0; i < n; ++i) {
      const unsigned char* b = buffer + i * bytes;
      uint64_t u = 0;
      for (uint64_t k = 0; k < bytes; ++k) {
        u |= uint64_t{b[var.big_endian ? bytes - 1 - k : k]} << (8 * k);
      }
      double v = 0.0;
      switch (var.p) {
        case 0: std::memcpy(&v, &u, 8); break;
        case 1: {
          const uint32_t w = static_cast<uint32_t>(u);
          float x;
          std::memcpy(&x, &w, 4);
          v = x;
          break;
        }
        case 2: v = static_cast<int32_t>(static_cast<uint32_t>(u)); break;
        case 3: v = static_cast<int16_t>(static_cast<uint16_t>(u)); break;
        case 4: v = static_cast<uint16_t>(u); break;
        default: v = static_cast<uint8_t>(u); break;
      }
      values[done + i] = v;
    }
    done += n;
  }
  *out = std::move(values);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Opening for reading.

enum class MatKind { kLevel4, kLevel5, kV73 };

// What Mat_Open (matio 1.5.23) takes the file for: Level 5 or v7.3 if bytes 126–127 are 'IM' or
// 'MI' and the version at 124–125 (in that byte order) is 0x0100 or 0x0200; Level 4 otherwise,
// whatever else the header looks like. *why_not_5 says why, for a Level 4 file with a header.
MatKind ClassifyMat(int fd, uint64_t size, std::string* why_not_5) {
  unsigned char head[kMat5HeaderBytes];
  if (size < kMat5HeaderBytes || !PreadAll(fd, 0, kMat5HeaderBytes, head)) return MatKind::kLevel4;
  const bool im = head[126] == 'I' && head[127] == 'M';
  const bool mi = head[126] == 'M' && head[127] == 'I';
  if (!im && !mi) return MatKind::kLevel4;
  // 'IM' as stored means the file has this machine's byte order (on the little-endian
  // machines this code runs on, little endian).
  const uint16_t version = im ? static_cast<uint16_t>(head[124] | (head[125] << 8))
                              : static_cast<uint16_t>((head[124] << 8) | head[125]);
  if (version == 0x0100) return MatKind::kLevel5;
  if (version == 0x0200) return MatKind::kV73;
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", static_cast<unsigned>(version));
  *why_not_5 = std::string("its Level 5 header has the version ") + text +
               ", not 0x0100 (v5–v7) or 0x0200 (v7.3)";
  return MatKind::kLevel4;
}

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "ClassifyMat mirrors matio on a little-endian machine");

// A file checked and ready to read: Level 4 (its variables parsed here) or Level 5 / v7.3
// (opened with matio after the check).
struct OpenedMat {
  MatKind kind = MatKind::kLevel4;
  int fd = -1;  // Level 4: the file, open until destruction
  std::vector<Mat4Var> vars4;
  MatFile mat;
  size_t num_elements = std::numeric_limits<size_t>::max();  // Level 5; SIZE_MAX if unknown
  OpenedMat() = default;
  OpenedMat(const OpenedMat&) = delete;
  OpenedMat& operator=(const OpenedMat&) = delete;
  ~OpenedMat() {
    if (fd >= 0) close(fd);
  }
};

// Checks that `path` is a readable regular file, classifies it as matio does and checks its
// whole structure; then parses it (Level 4) or opens it with matio (Level 5, v7.3). False with
// *problem (without the file name) if anything is wrong.
bool OpenMatForReading(const std::string& path, MatioSession* session, OpenedMat* opened,
                       std::string* problem) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    *problem = ErrnoText(errno);
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    *problem = "it is a directory, not a MAT file";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *problem = "it is not a regular file (a device, FIFO or socket), not a MAT file";
    return false;
  }
  if (access(path.c_str(), R_OK) != 0) {
    *problem = ErrnoText(errno);
    return false;
  }
  opened->fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (opened->fd < 0 || fstat(opened->fd, &st) != 0) {
    *problem = ErrnoText(errno);
    return false;
  }
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (size == 0) {
    *problem = "the file is empty (0 bytes), not a MAT file";
    return false;
  }
  std::string why_not_5;
  opened->kind = ClassifyMat(opened->fd, size, &why_not_5);
  if (opened->kind == MatKind::kLevel4) {
    return ParseMat4(opened->fd, size, why_not_5, &opened->vars4, problem);
  }
  if (opened->kind == MatKind::kV73) {
    static const unsigned char kHdf5[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1A, '\n'};
    unsigned char sig[8];
    if (size < 520 || !PreadAll(opened->fd, 512, 8, sig) || std::memcmp(sig, kHdf5, 8) != 0) {
      *problem = "not a MATLAB MAT file (no valid MAT-file header: it says v7.3, but there is no "
                 "HDF5 signature at byte 512)";
      return false;
    }
  } else {
    size_t count = 0;
    if (!ScanMat5Elements(path, &count, problem)) return false;
    opened->num_elements = count;
  }
  close(opened->fd);
  opened->fd = -1;
  session->Clear();
  opened->mat.reset(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (opened->mat == nullptr) {
    *problem = "not a MATLAB MAT file (no valid MAT-file header)" + session->Detail();
    return false;
  }
  const mat_ft want = opened->kind == MatKind::kV73 ? MAT_FT_MAT73 : MAT_FT_MAT5;
  if (Mat_GetVersion(opened->mat.get()) != want) {  // the file changed since it was checked?
    *problem = "matio takes it for another MAT version than it was checked as";
    opened->mat.reset();
    return false;
  }
  return true;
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
  OpenedMat opened;
  std::string problem;
  if (!OpenMatForReading(path, &session, &opened, &problem)) return Fail(error, context + problem);
  std::vector<MatVariableInfo> listed;
  if (opened.kind == MatKind::kLevel4) {
    for (const Mat4Var& var : opened.vars4) listed.push_back(InfoOf4(var));
  } else if (!ListOpen(opened.mat.get(), &session, opened.num_elements, &listed, &problem)) {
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
  OpenedMat opened;
  std::string problem;
  if (!OpenMatForReading(path, &session, &opened, &problem)) return Fail(error, context + problem);
  mat_t* const mat = opened.mat.get();

  const Mat4Var* var4 = nullptr;
  MatVar info;
  if (opened.kind == MatKind::kLevel4) {
    for (const Mat4Var& v : opened.vars4) {
      if (v.name == variable) {
        var4 = &v;
        break;
      }
    }
  } else {
    session.Clear();
    info.reset(variable.empty() ? nullptr : Mat_VarReadInfo(mat, variable.c_str()));
  }
  if (info == nullptr && var4 == nullptr) {
    std::vector<MatVariableInfo> listed;
    if (opened.kind == MatKind::kLevel4) {
      for (const Mat4Var& v : opened.vars4) listed.push_back(InfoOf4(v));
    } else if (!ListOpen(mat, &session, opened.num_elements, &listed, &problem)) {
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

  const MatVariableInfo meta = var4 != nullptr ? InfoOf4(*var4) : InfoOf(*info);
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
  if (var4 != nullptr) {  // Level 4: read here, that part alone
    std::vector<double> part;
    if (!ReadMat4(opened.fd, *var4, first, wanted, &part, &problem)) {
      return Fail(error, context + problem);
    }
    *values = std::move(part);
    return true;
  }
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
    if (Mat_VarReadDataLinear(mat, info.get(), part.data(), static_cast<int>(first), 1,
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
  MatVar var(Mat_VarRead(mat, variable.c_str()));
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

// ---------------------------------------------------------------------------------------------
// CwruMatStreamWriter: the bytes matio's Mat_VarWrite (MAT_FT_MAT5, MAT_COMPRESSION_NONE) writes
// for a real double n x 1 array, in native byte order as matio's header declares: the miMATRIX
// tag, array flags (mxDOUBLE_CLASS), dimensions (int32 n, 1), the name as miINT8 padded to 8
// bytes (every name here has more than 4 characters, so never the small element form) and the
// values as miDOUBLE. tests/stream_output_test.cc holds it to WriteCwruStyleMat's bytes.

namespace {

constexpr uint32_t kMiInt8 = 1;
constexpr uint32_t kMiInt32 = 5;
constexpr uint32_t kMiUint32 = 6;
constexpr uint32_t kMiDouble = 9;
constexpr uint32_t kMxDoubleClass = 6;

void PutU32(uint32_t value, std::string* out) {
  char bytes[4];
  std::memcpy(bytes, &value, 4);
  out->append(bytes, 4);
}

// Everything of a double column variable of `rows` values but the values.
std::string DoubleVariableHead(const std::string& name, size_t rows) {
  const size_t padded_name = (name.size() + 7) / 8 * 8;
  const uint64_t bytes = 16 + 16 + 8 + padded_name + 8 + 8 * uint64_t{rows};
  std::string head;
  PutU32(kMiMatrix, &head);
  PutU32(static_cast<uint32_t>(bytes), &head);
  PutU32(kMiUint32, &head);
  PutU32(8, &head);
  PutU32(kMxDoubleClass, &head);
  PutU32(0, &head);
  PutU32(kMiInt32, &head);
  PutU32(8, &head);
  PutU32(static_cast<uint32_t>(rows), &head);
  PutU32(1, &head);
  PutU32(kMiInt8, &head);
  PutU32(static_cast<uint32_t>(name.size()), &head);
  head += name;
  head.append(padded_name - name.size(), '\0');
  PutU32(kMiDouble, &head);
  PutU32(static_cast<uint32_t>(8 * rows), &head);
  return head;
}

// The most values of one double variable: its element's size must fit the tag's uint32.
constexpr size_t kMaxStreamedSamples = (size_t{0xFFFFFFFF} - 16 - 16 - 8 - 64 - 8) / 8;

}  // namespace

CwruMatStreamWriter::~CwruMatStreamWriter() { Abandon(); }

void CwruMatStreamWriter::Abandon() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  if (open_) unlink(temp_path_.c_str());
  open_ = false;
}

bool CwruMatStreamWriter::Failed(const std::string& problem, std::string* error) {
  Abandon();
  return Fail(error, "cannot write " + Quoted(path_) + ": " + problem);
}

bool CwruMatStreamWriter::Open(const std::string& path, const std::string& name, size_t samples,
                               double rpm, double fs_hz, std::string* error) {
  Abandon();
  path_ = path;
  const std::string context = "cannot write " + Quoted(path) + ": ";
  if (path.empty()) return Fail(error, "cannot write a MAT file: empty path");
  prefix_ = CwruVariablePrefix(name);
  if (prefix_.empty()) {
    return Fail(error, context + "record name " + Quoted(name) +
                           " must be non-empty letters, digits or '_' (e.g. \"sim\" or \"131\")");
  }
  if (!std::isfinite(rpm)) {
    return Fail(error, context + "rpm is not finite (" + std::to_string(rpm) + ")");
  }
  if (fs_hz != 0.0 && !(std::isfinite(fs_hz) && fs_hz > 0.0)) {
    return Fail(error, context + "fs_hz = " + std::to_string(fs_hz) + " is not a positive rate");
  }
  for (const char* suffix : {kCwruDriveEndSuffix, kCwruRpmSuffix, kCwruRateSuffix}) {
    if (!IsValidMatlabName(prefix_ + suffix)) {
      return Fail(error, context + Quoted(prefix_ + suffix) +
                             " is not a valid MATLAB variable name (a letter, then letters, "
                             "digits or '_', at most 63 characters, not a keyword)");
    }
  }
  const std::string variable = prefix_ + kCwruDriveEndSuffix;
  if (samples == 0) return Fail(error, context + "variable " + Quoted(variable) + " has no values");
  if (samples > kMaxStreamedSamples) {
    return Fail(error, context + "variable " + Quoted(variable) + " of " +
                           std::to_string(samples) + " values is beyond the 4 GiB a Level 5 "
                           "variable can hold (at most " + std::to_string(kMaxStreamedSamples) +
                           "); write CSV or a shorter record");
  }
  expected_ = samples;
  written_ = 0;
  rpm_ = rpm;
  fs_hz_ = fs_hz;
  temp_path_ = path + ".tmp." + std::to_string(getpid());
  // Create the temporary file ourselves first, for an exact reason if that is impossible.
  const int fd = open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int saved = errno;
    return Fail(error, context + "cannot create temporary file " + Quoted(temp_path_) + ": " +
                           ErrnoText(saved));
  }
  close(fd);
  open_ = true;
  {
    // matio writes the 128-byte header (its text, platform, date, version and byte order).
    MatioSession session;
    mat_t* mat = Mat_CreateVer(temp_path_.c_str(), nullptr, MAT_FT_MAT5);
    if (mat == nullptr) return Failed("matio cannot create the file" + session.Detail(), error);
    if (Mat_Close(mat) != 0) {
      return Failed("closing the file failed (disk full?)" + session.Detail(), error);
    }
  }
  file_ = std::fopen(temp_path_.c_str(), "ab");
  if (file_ == nullptr) {
    return Failed("cannot open " + Quoted(temp_path_) + ": " + ErrnoText(errno), error);
  }
  const std::string head = DoubleVariableHead(variable, samples);
  if (std::fwrite(head.data(), 1, head.size(), file_) != head.size()) {
    return Failed("writing " + Quoted(temp_path_) + " failed: " + ErrnoText(errno), error);
  }
  return true;
}

bool CwruMatStreamWriter::Append(const double* samples, size_t count, std::string* error) {
  if (!open_ || file_ == nullptr) {
    return Fail(error, "cannot write " + Quoted(path_) + ": the writer is not open");
  }
  if (count > expected_ - written_) {
    return Failed("more than the " + std::to_string(expected_) + " samples stated", error);
  }
  if (std::fwrite(samples, sizeof(double), count, file_) != count) {
    return Failed("writing " + Quoted(temp_path_) + " failed: " + ErrnoText(errno), error);
  }
  written_ += count;
  return true;
}

bool CwruMatStreamWriter::Commit(std::string* error) {
  if (!open_ || file_ == nullptr) {
    return Fail(error, "cannot write " + Quoted(path_) + ": the writer is not open");
  }
  if (written_ != expected_) {
    return Failed(std::to_string(written_) + " of the " + std::to_string(expected_) +
                      " samples stated were given",
                  error);
  }
  std::string tail = DoubleVariableHead(prefix_ + kCwruRpmSuffix, 1);
  tail.append(reinterpret_cast<const char*>(&rpm_), sizeof(double));
  size_t variables = 2;
  if (fs_hz_ != 0.0) {
    tail += DoubleVariableHead(prefix_ + kCwruRateSuffix, 1);
    tail.append(reinterpret_cast<const char*>(&fs_hz_), sizeof(double));
    ++variables;
  }
  if (std::fwrite(tail.data(), 1, tail.size(), file_) != tail.size() ||
      std::fflush(file_) != 0) {
    return Failed("writing " + Quoted(temp_path_) + " failed: " + ErrnoText(errno), error);
  }
  std::FILE* file = file_;
  file_ = nullptr;
  if (std::fclose(file) != 0) {
    return Failed("closing the file failed (disk full?): " + ErrnoText(errno), error);
  }
  std::string problem;
  size_t count = 0;
  if (!ScanMat5Elements(temp_path_, &count, &problem)) {
    return Failed("the written file does not check out: " + problem +
                      " (was the write cut short? is the disk full, or a file-size limit set, "
                      "ulimit -f?)",
                  error);
  }
  if (count != variables) {
    return Failed("the written file holds " + std::to_string(count) + " of " +
                      std::to_string(variables) + " variables: the write was cut short (is " +
                      "the disk full, or a file-size limit set, ulimit -f?)",
                  error);
  }
  if (!SyncFile(temp_path_, &problem)) {
    return Failed("cannot flush " + Quoted(temp_path_) + " to disk: " + problem, error);
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    return Failed("cannot rename " + Quoted(temp_path_) + " to it: " + ErrnoText(errno), error);
  }
  open_ = false;
  SyncDirectoryBestEffort(ParentDirectory(path_));
  return true;
}

}  // namespace bearingcal
