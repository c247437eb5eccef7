#include "reports/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace bearingcal {
namespace {

constexpr char kInstallHint[] =
    "install it with `apt-get install gnuplot-nox` (Debian/Ubuntu), or set BEARINGCAL_GNUPLOT to "
    "the gnuplot executable";

struct ProcessResult {
  int spawn_errno = 0;   // non-zero: the program could not be started
  int exit_status = -1;  // exit status if it exited normally
  int signal = 0;        // the signal that ended it, if any
  std::string output;    // stdout and stderr, interleaved
};

// Runs argv[0] (looked up on PATH) with stdin from /dev/null, capturing stdout and stderr.
ProcessResult RunProcess(const std::vector<std::string>& args) {
  ProcessResult result;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    result.spawn_errno = errno;
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);

  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    result.spawn_errno = rc;
    return result;
  }
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      result.output.append(buffer, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      result.spawn_errno = errno;
      return result;
    }
  }
  if (WIFEXITED(status)) {
    result.exit_status = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
  }
  return result;
}

std::string TrimTrailing(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

// A program that could not be started, or the shell convention 127 for "command not found".
bool NotFound(const ProcessResult& r) { return r.spawn_errno != 0 || r.exit_status == 127; }

std::string NotFoundMessage(const ProcessResult& r) {
  std::ostringstream msg;
  msg << "gnuplot not found: cannot run '" << GnuplotExecutable() << "'";
  if (r.spawn_errno != 0) msg << " (" << std::strerror(r.spawn_errno) << ")";
  msg << "; " << kInstallHint;
  return msg.str();
}

bool IsPrefixOf(const std::string& word, const char* full) {
  return !word.empty() && std::string(full).compare(0, word.size(), word) == 0;
}

// The first `set terminal` / `set output` command (any abbreviation) in the script, or "".
// Commands are split at newlines and ';' (a ';' inside a string can only cause a false alarm on
// a text that itself looks like "set output", which is harmless).
std::string FindTerminalOrOutputCommand(const std::string& script) {
  std::string command;
  std::istringstream lines(script);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream commands(line);
    while (std::getline(commands, command, ';')) {
      std::istringstream words(command);
      std::string first, second;
      words >> first >> second;
      if (first != "set" && first != "se") continue;
      if (IsPrefixOf(second, "terminal") || IsPrefixOf(second, "output")) {
        return TrimTrailing(command.substr(command.find_first_not_of(" \t")));
      }
    }
  }
  return "";
}

// Replaces the temporary script's name in gnuplot's messages by "script" and quotes the script
// lines the messages refer to.
std::string ExplainGnuplotMessage(const std::string& raw, const std::string& script_path,
                                  const std::string& script) {
  std::string text = raw;
  const std::string quoted_path = "\"" + script_path + "\"";
  for (size_t pos = text.find(quoted_path); pos != std::string::npos;
       pos = text.find(quoted_path, pos)) {
    text.replace(pos, quoted_path.size(), "script");
  }
  // Drop blank lines, keep the rest (gnuplot echoes the bad command with a caret under it).
  std::ostringstream cleaned;
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (TrimTrailing(line).empty()) continue;
    if (!first) cleaned << "\n";
    cleaned << TrimTrailing(line);
    first = false;
  }
  std::string out = cleaned.str();

  std::vector<std::string> script_lines;
  std::istringstream script_in(script);
  while (std::getline(script_in, line)) script_lines.push_back(line);
  const std::string marker = "script line ";
  const size_t pos = out.find(marker);
  if (pos != std::string::npos) {
    const int n = std::atoi(out.c_str() + pos + marker.size());
    if (n >= 1 && n <= static_cast<int>(script_lines.size())) {
      out += "\n[script line " + std::to_string(n) + ": \"" + script_lines[n - 1] + "\"]";
    }
  }
  return out;
}

void SetError(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
}

}  // namespace

std::string GnuplotExecutable() {
  const char* env = std::getenv("BEARINGCAL_GNUPLOT");
  if (env != nullptr && env[0] != '\0') return env;
  return "gnuplot";
}

bool GnuplotAvailable(std::string* version) {
  const ProcessResult r = RunProcess({GnuplotExecutable(), "--version"});
  if (NotFound(r) || r.exit_status != 0) return false;
  if (version != nullptr) *version = TrimTrailing(r.output);
  return true;
}

bool RenderGnuplot(const std::string& script, const std::string& output_path, std::string* error) {
  if (output_path.empty()) {
    SetError(error, "RenderGnuplot: empty output path");
    return false;
  }
  const std::string offending = FindTerminalOrOutputCommand(script);
  if (!offending.empty()) {
    SetError(error, "the plot script must not set the terminal or the output (found \"" +
                        offending + "\"); RenderGnuplot sets them itself (" + kGnuplotSvgTerminal +
                        ", output " + output_path + ")");
    return false;
  }

  // The script, in a private temporary file.
  const char* tmpdir = std::getenv("TMPDIR");
  std::string script_path = std::string(tmpdir != nullptr && tmpdir[0] != '\0' ? tmpdir : "/tmp") +
                            "/bearingcal-plot-XXXXXX.gp";
  const int script_fd = mkstemps(script_path.data(), 3);
  if (script_fd < 0) {
    SetError(error,
             "cannot create a temporary plot script " + script_path + ": " + std::strerror(errno));
    return false;
  }
  const std::string text = script.empty() || script.back() == '\n' ? script : script + "\n";
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = write(script_fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<size_t>(n);
  }
  const bool script_ok = written == text.size() && close(script_fd) == 0;
  if (!script_ok) {
    SetError(error,
             "cannot write the temporary plot script " + script_path + ": " + std::strerror(errno));
    unlink(script_path.c_str());
    return false;
  }

  // The output, drawn under a temporary name next to the final one.
  std::string temp_output = output_path + ".tmp-XXXXXX";
  const int out_fd = mkstemp(temp_output.data());
  if (out_fd < 0) {
    SetError(error, "cannot write " + output_path + " (creating the temporary " + temp_output +
                        " failed: " + std::strerror(errno) + ")");
    unlink(script_path.c_str());
    return false;
  }
  close(out_fd);
  fchmodat(AT_FDCWD, temp_output.c_str(), 0644, 0);  // mkstemp makes it 0600; an SVG is public.

  const std::string preamble = std::string("set encoding utf8; ") + kGnuplotSvgTerminal +
                               "; set output " + GnuplotQuote(temp_output);
  const ProcessResult r = RunProcess({GnuplotExecutable(), "-e", preamble, script_path});

  bool ok = false;
  if (NotFound(r)) {
    SetError(error, NotFoundMessage(r));
  } else if (r.signal != 0) {
    SetError(error, "gnuplot was killed by signal " + std::to_string(r.signal) +
                        " while rendering " + output_path);
  } else if (r.exit_status != 0) {
    SetError(error, "gnuplot rejected the plot script (exit status " +
                        std::to_string(r.exit_status) +
                        "): " + ExplainGnuplotMessage(r.output, script_path, script));
  } else {
    struct stat st;
    if (stat(temp_output.c_str(), &st) != 0 || st.st_size == 0) {
      SetError(error, "gnuplot ran but drew nothing for " + output_path +
                          " (does the script contain a plot/splot command?)");
    } else if (std::rename(temp_output.c_str(), output_path.c_str()) != 0) {
      SetError(error,
               "cannot rename " + temp_output + " to " + output_path + ": " + std::strerror(errno));
    } else {
      ok = true;
    }
  }
  unlink(script_path.c_str());
  if (!ok) unlink(temp_output.c_str());
  return ok;
}

std::string GnuplotQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

}  // namespace bearingcal
