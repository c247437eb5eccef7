// Small file helpers shared by every writer: atomic replacement and directory creation.
//
// WriteFileAtomic writes to "<path>.tmp.<pid>" in the same directory and renames it over `path`,
// so a reader (or a killed run) never sees a half-written file; the temporary is removed on any
// failure.
//
// Example:
//   std::string error;
//   if (!WriteFileAtomic("out/summary.json", json_text, &error)) { report error }
#ifndef BEARINGCAL_DATA_FILE_UTIL_H_
#define BEARINGCAL_DATA_FILE_UTIL_H_

#include <string>

namespace bearingcal {

bool WriteFileAtomic(const std::string& path, const std::string& contents, std::string* error);

// Creates `dir` and its parents if missing. False with a message naming the directory otherwise.
bool EnsureDirectory(const std::string& dir, std::string* error);

// The lower-cased extension of `path` without the dot ("csv", "mat"), or "".
std::string FileExtension(const std::string& path);

// --- Hostile paths --------------------------------------------------------------------------
// Every path a user gives (a record, a config and its includes, a manifest and its items, an
// output) goes through these before it is opened. None of them throws; none of them opens a
// FIFO or a device (opening a FIFO for reading blocks until a writer comes; /dev/zero never
// ends).

// `path` with control characters and DEL written as C escapes (\n, \t, \r, \x1b, \x7f) and
// backslashes doubled, so that a hostile file name can neither break a message's line nor drive
// the terminal. PrintablePath("a\nb") is the 4 characters a, \, n, b.
std::string PrintablePath(const std::string& path);
// PrintablePath in single quotes: 'a\nb'.
std::string QuotePath(const std::string& path);

// Why `path` cannot be a file name at all, or "": empty; a control character in it (refused
// everywhere: such a name is a mistake or an attack, and cannot be shown or typed back); a
// component over NAME_MAX (255) bytes; the whole over PATH_MAX - 1 (4095) bytes.
std::string PathNameProblem(const std::string& path);

// Why `path` cannot be read as an input file, or "" if it can: PathNameProblem; "No such file or
// directory" (and *missing = true); a directory, FIFO, socket or device, which is never opened; or the
// reason open(2) gives (e.g. "Permission denied"). A regular file is opened (non-blocking) and
// closed again to learn whether it can be read.
std::string InputFileProblem(const std::string& path, bool* missing = nullptr);

// Why `path` cannot be written as an output file, or "": PathNameProblem, or it exists and is
// not a regular file (a directory, FIFO, socket or device is never replaced: a writer renames a
// temporary over its output, and doing so over /dev/zero as root would replace the device). A
// missing file, or a missing directory on the way, is not a problem here: the writer says so.
std::string OutputFileProblem(const std::string& path);

// Why `dir` cannot be an output directory, or "", without creating anything (EnsureDirectory
// creates it later, once the inputs have been read): PathNameProblem; it exists and is not a
// directory (a regular file, FIFO or device); it is a directory this process cannot write into.
std::string OutputDirectoryProblem(const std::string& dir);

// The name of a file's type for messages: "a directory", "a FIFO (named pipe)", ...
std::string FileTypeName(unsigned mode);

}  // namespace bearingcal

#endif  // BEARINGCAL_DATA_FILE_UTIL_H_
