#include "data/file_util.h"

#include <fcntl.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace bearingcal {

bool WriteFileAtomic(const std::string& path, const std::string& contents, std::string* error) {
  if (const std::string problem = OutputFileProblem(path); !problem.empty()) {
    if (error) *error = "cannot write " + QuotePath(path) + ": " + problem;
    return false;
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    if (error) *error = "cannot write " + QuotePath(path) + ": " + std::strerror(errno);
    return false;
  }
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool flushed = std::fflush(f) == 0;
  const int saved = errno;
  const bool closed = std::fclose(f) == 0;
  if (written != contents.size() || !flushed || !closed) {
    std::remove(tmp.c_str());
    if (error) *error = "cannot write " + QuotePath(path) + ": " + std::strerror(saved ? saved : EIO);
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    if (error) *error = "cannot write " + QuotePath(path) + ": " + std::strerror(e);
    return false;
  }
  return true;
}

bool EnsureDirectory(const std::string& dir, std::string* error) {
  const std::string context = "cannot create directory " + QuotePath(dir) + ": ";
  if (const std::string problem = PathNameProblem(dir); !problem.empty()) {
    if (error) *error = context + problem;
    return false;
  }
  struct stat st;
  if (stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      if (error) *error = context + "it exists and is " + FileTypeName(st.st_mode) + ", not a directory";
      return false;
    }
    if (access(dir.c_str(), W_OK | X_OK) != 0) {
      if (error) *error = "cannot write into directory " + QuotePath(dir) + ": " + std::strerror(errno);
      return false;
    }
    return true;
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir, ec)) {
    if (error) *error = context + (ec ? ec.message() : std::string("it is not a directory"));
    return false;
  }
  return true;
}

std::string FileExtension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  std::string out = ext.empty() ? ext : ext.substr(1);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return out;
}

std::string PrintablePath(const std::string& path) {
  std::string out;
  out.reserve(path.size());
  for (const char ch : path) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

std::string QuotePath(const std::string& path) { return "'" + PrintablePath(path) + "'"; }

std::string PathNameProblem(const std::string& path) {
  if (path.empty()) return "the path is empty";
  for (const char ch : path) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      return std::string("the path contains a control character (") +
             (c == '\n' ? "\\n, a line break" : c == '\t' ? "\\t" : c == '\r' ? "\\r" : buf) +
             "); such names are refused (rename the file)";
    }
  }
  size_t start = 0;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    if (end - start > NAME_MAX) {
      return "a component of the path is " + std::to_string(end - start) +
             " bytes long, over the limit of " + std::to_string(NAME_MAX) +
             " bytes per file name (NAME_MAX)";
    }
    start = end + 1;
  }
  if (path.size() >= PATH_MAX) {
    return "the path is " + std::to_string(path.size()) + " bytes long, over the limit of " +
           std::to_string(PATH_MAX - 1) + " bytes (PATH_MAX)";
  }
  return "";
}

std::string FileTypeName(unsigned mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "a special file";
}

std::string InputFileProblem(const std::string& path, bool* missing) {
  if (missing) *missing = false;
  if (std::string problem = PathNameProblem(path); !problem.empty()) return problem;
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT) {
      if (missing) *missing = true;
      return std::strerror(e);  // "No such file or directory"
    }
    return std::strerror(e);
  }
  if (S_ISDIR(st.st_mode)) return "it is a directory, not a file";
  if (!S_ISREG(st.st_mode)) {
    return "it is " + FileTypeName(st.st_mode) + ", not a regular file (never opened)";
  }
  // Non-blocking, so that a regular file swapped for a FIFO since stat() cannot block us.
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return std::strerror(errno);
  struct stat opened;
  const bool regular = fstat(fd, &opened) == 0 && S_ISREG(opened.st_mode);
  close(fd);
  if (!regular) return "it is not a regular file (never read)";
  return "";
}

std::string OutputDirectoryProblem(const std::string& dir) {
  if (std::string problem = PathNameProblem(dir); !problem.empty()) return problem;
  struct stat st;
  if (stat(dir.c_str(), &st) != 0) return "";  // missing: EnsureDirectory creates it or says why
  if (!S_ISDIR(st.st_mode)) return "it exists and is " + FileTypeName(st.st_mode) + ", not a directory";
  if (access(dir.c_str(), W_OK | X_OK) != 0) {
    return std::string("cannot write into it: ") + std::strerror(errno);
  }
  return "";
}

std::string OutputFileProblem(const std::string& path) {
  if (std::string problem = PathNameProblem(path); !problem.empty()) return problem;
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return "";  // missing: the writer creates it or says why
  if (S_ISDIR(st.st_mode)) return "it is a directory, not a file";
  if (!S_ISREG(st.st_mode)) {
    return "it exists and is " + FileTypeName(st.st_mode) + ", not a regular file (never replaced)";
  }
  return "";
}

}  // namespace bearingcal
