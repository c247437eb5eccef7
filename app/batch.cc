#include "app/batch.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "app/commands.h"
#include "base/strings.h"
#include "reports/batch_summary.h"
#include "data/file_util.h"
#include "data/sha256.h"
#include "data/yaml_config.h"
#include "nlohmann/json.hpp"

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif
#ifndef BEARINGCAL_DEFAULT_DATA_DIR
#define BEARINGCAL_DEFAULT_DATA_DIR "../shared/data/cwru"
#endif

extern char** environ;

namespace bearingcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

// Numbers in summaries: 6 significant digits, the same bytes for the same double.
std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long total = std::lround(s);
  char buf[64];
  if (total < 60) {
    std::snprintf(buf, sizeof buf, "%ld s", total);
  } else if (total < 3600) {
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", total / 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", total / 3600, total % 3600 / 60);
  }
  return buf;
}

std::string ReadText(const std::string& path) {
  if (!InputFileProblem(path).empty()) return "";  // never a FIFO (blocks) or a device
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The command with {OUT} replaced by `dir`.
std::vector<std::string> Substitute(const std::vector<std::string>& command, const std::string& dir) {
  std::vector<std::string> out;
  for (std::string a : command) {
    const size_t at = a.find("{OUT}");
    if (at != std::string::npos) a.replace(at, 5, dir);
    out.push_back(a);
  }
  return out;
}

// sha256 of the tool version, the command (executable left out) and the item's config text.
std::string Fingerprint(const BatchItem& item, const std::vector<std::string>& command) {
  Sha256 h;
  h.Update(std::string(BEARINGCAL_VERSION) + "\n");
  for (size_t i = 1; i < command.size(); ++i) h.Update(command[i] + "\n");
  if (!item.config.empty()) h.Update(ReadText(item.config));
  return h.HexDigest();
}

// The last `n` non-empty lines of a file, joined by " | ".
std::string LastLines(const std::string& path, size_t n) {
  std::istringstream in(ReadText(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  if (lines.size() > n) lines.erase(lines.begin(), lines.end() - n);
  return Join(lines, " | ");
}

// --- signals ---------------------------------------------------------------------------------

std::atomic<int> g_stop_signal{0};

extern "C" void OnStopSignal(int sig) { g_stop_signal.store(sig); }

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal.store(0);
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &sa, &old_[i]);
  }
  ~StopSignals() {
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }

 private:
  static constexpr int kSignals[3] = {SIGTERM, SIGINT, SIGHUP};
  struct sigaction old_[3];
};

// --- running items ---------------------------------------------------------------------------

struct Running {
  size_t index;  // into the manifest
  pid_t pid;
  Clock::time_point start;
  std::string staging;
  std::vector<std::string> command;  // with {OUT}
};

bool Spawn(const std::vector<std::string>& command, const std::string& staging, pid_t* pid,
           std::string* error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, (staging + "/stdout.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, (staging + "/stderr.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const std::string& a : command) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int rc = posix_spawn(pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    *error = "cannot start '" + command[0] + "': " + std::strerror(rc);
    return false;
  }
  return true;
}

// Moves a finished staging folder to out_dir/<name>, replacing an earlier one.
bool Publish(const std::string& staging, const std::string& final_dir, std::string* error) {
  std::error_code ec;
  if (fs::exists(final_dir, ec)) {
    const std::string old = staging + ".old";
    fs::remove_all(old, ec);
    fs::rename(final_dir, old, ec);
    if (ec) {
      *error = "cannot move '" + final_dir + "' aside: " + ec.message();
      return false;
    }
    fs::remove_all(old, ec);
  }
  fs::rename(staging, final_dir, ec);
  if (ec) {
    *error = "cannot rename '" + staging + "' to '" + final_dir + "': " + ec.message();
    return false;
  }
  return true;
}

// Done items: an item.json with status ok or not_converged and this fingerprint.
bool IsDone(const std::string& final_dir, const std::string& fingerprint, bool* changed) {
  json status;
  *changed = false;
  if (!ReadJsonFile(final_dir + "/item.json", &status) || !status.is_object()) return false;
  const std::string s = status.value("status", "");
  if (s != "ok" && s != "not_converged") return false;
  if (status.value("fingerprint", "") != fingerprint) {
    *changed = true;
    return false;
  }
  return true;
}

class LockFile {
 public:
  ~LockFile() {
    if (fd_ >= 0) close(fd_);
  }
  bool Acquire(const std::string& path, std::string* error) {
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      *error = "cannot open the lock file '" + path + "': " + std::strerror(errno);
      return false;
    }
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      *error = "another batch is running on this out_dir and shard (it holds '" + path +
               "'); wait for it or use another --out_dir";
      return false;
    }
    return true;
  }

 private:
  int fd_ = -1;
};

}  // namespace

std::vector<std::string> ItemCommand(const BatchItem& item, const std::string& executable) {
  std::vector<std::string> c = {executable, item.kind};
  const auto flag = [&](const char* name, const std::string& value) {
    if (!value.empty()) c.push_back(std::string("--") + name + "=" + value);
  };
  const auto number = [&](const char* name, double value) {
    if (value > 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", value);
      flag(name, buf);
    }
  };
  if (item.kind == "calibrate" || item.kind == "twin") {
    flag("config", item.config);
    flag("record", item.record);
    flag("channel", item.channel);
    flag("out_dir", "{OUT}");
    c.push_back("--quiet");
  } else if (item.kind == "simulate") {
    flag("config", item.config);
    number("duration_s", item.duration_s);
    flag("out", "{OUT}/signal.mat");
    flag("json", "{OUT}/simulation.json");
  } else {
    flag("record", item.record);
    flag("bearing", item.bearing);
    flag("channel", item.channel);
    flag("band", item.band);
    number("rpm", item.rpm);
    number("fs_hz", item.fs_hz);
    flag("json", "{OUT}/diagnosis.json");
    flag("plot", "{OUT}/ses.svg");
  }
  return c;
}

int RunBatchSummary(const std::string& manifest_path, const std::string& out_dir, std::ostream& out,
                    std::ostream& err) {
  if (manifest_path.empty()) return Fail(err, kExitBadInput, "summary: --manifest=FILE is required");
  if (out_dir.empty()) return Fail(err, kExitBadInput, "summary: --out_dir=DIR is required");
  if (const std::string problem = PathNameProblem(out_dir); !problem.empty()) {
    return Fail(err, kExitBadInput, "summary: --out_dir=" + QuotePath(out_dir) + ": " + problem);
  }
  BatchManifest manifest;
  std::string error;
  if (!LoadBatchManifest(manifest_path, &manifest, &error)) return Fail(err, kExitBadInput, error);
  std::error_code ec;
  if (!fs::is_directory(out_dir, ec)) {
    return Fail(err, kExitBadInput, "summary: '" + out_dir + "' is not a directory (give the "
                                    "--out_dir the batch or its shards wrote to)");
  }
  std::vector<SummaryRow> rows;
  int pending = 0;
  for (const BatchItem& item : manifest.items) {
    rows.push_back(ReadRow(item, out_dir));
    pending += rows.back().status == "pending";
  }
  if (!WriteSummary(rows, manifest_path, out_dir, "summary", &error)) {
    return Fail(err, kExitWriteFailure, error);
  }
  out << "wrote " << out_dir << "/summary.csv, summary.md (" << rows.size() << " items";
  if (pending > 0) out << ", " << pending << " not run yet";
  out << ")\n";
  return kExitOk;
}

int RunBatch(const BatchArgs& args, std::ostream& out, std::ostream& err) {
  if (args.manifest.empty()) return Fail(err, kExitBadInput, "batch: --manifest=FILE is required");
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "batch: --out_dir=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "batch: cannot write to --out_dir=" + QuotePath(args.out_dir) + ": " + problem);
  }
  if (args.jobs < 1 || args.jobs > 256) {
    return Fail(err, kExitBadInput, "batch: --jobs=" + std::to_string(args.jobs) +
                                        " must lie in [1, 256]");
  }
  std::string error;
  int shard = 1, shards = 1;
  if (!ParseShard(args.shard, &shard, &shards, &error)) return Fail(err, kExitBadInput, "batch: " + error);
  BatchManifest manifest;
  if (!LoadBatchManifest(args.manifest, &manifest, &error)) return Fail(err, kExitBadInput, error);
  if (access(args.executable.c_str(), X_OK) != 0) {
    return Fail(err, kExitBadInput, "batch: cannot run the items: '" + args.executable +
                                        "' is not an executable");
  }
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  std::error_code ec;
  const std::string out_dir = fs::absolute(args.out_dir, ec).lexically_normal().string();
  const std::string staging_root = out_dir + "/.staging";
  if (!EnsureDirectory(staging_root, &error)) return Fail(err, kExitWriteFailure, error);
  const std::string tag =
      shards == 1 ? "" : "-shard-" + std::to_string(shard) + "-of-" + std::to_string(shards);
  LockFile lock;
  if (!lock.Acquire(staging_root + "/lock" + tag, &error)) return Fail(err, kExitBadInput, "batch: " + error);

  const std::vector<size_t> mine = ShardItems(manifest.items.size(), shard, shards);
  // What is done, what is to do; folders that are not ours are refused before any work.
  std::vector<size_t> todo;
  int skipped = 0;
  for (size_t i : mine) {
    const BatchItem& item = manifest.items[i];
    const std::string final_dir = out_dir + "/" + item.name;
    const std::vector<std::string> command = ItemCommand(item, args.executable);
    fs::remove_all(staging_root + "/" + item.name, ec);  // left by a killed run
    fs::remove_all(staging_root + "/" + item.name + ".old", ec);
    bool changed = false;
    if (IsDone(final_dir, Fingerprint(item, command), &changed)) {
      ++skipped;
      continue;
    }
    if (fs::exists(final_dir, ec) && !fs::exists(final_dir + "/item.json", ec)) {
      return Fail(err, kExitBadInput,
                  "batch: '" + final_dir + "' exists but is not a batch item's folder (no "
                  "item.json); move it away or choose another --out_dir");
    }
    if (changed && !args.quiet) {
      err << "batch: " << item.name << ": its entry or config changed since it ran; redoing it\n";
    }
    todo.push_back(i);
  }
  if (!args.quiet) {
    err << "batch: " << mine.size() << " items"
        << (shards > 1 ? " (shard " + std::to_string(shard) + "/" + std::to_string(shards) + " of " +
                             std::to_string(manifest.items.size()) + ")"
                       : "")
        << ", " << skipped << " already done, " << todo.size() << " to run, " << args.jobs
        << " at a time\n";
  }

  StopSignals signals;
  const Clock::time_point batch_start = Clock::now();
  std::vector<Running> running;
  size_t next = 0, finished = 0;
  int failed = 0;
  int write_failures = 0;
  std::map<std::string, std::pair<double, int>> kind_time;  // kind -> (Σ wall s, items)
  const auto finish = [&](const Running& r, int wait_status) {
    const BatchItem& item = manifest.items[r.index];
    const double wall = std::chrono::duration<double>(Clock::now() - r.start).count();
    int code = -1;
    std::string status = "failed", message;
    if (WIFEXITED(wait_status)) {
      code = WEXITSTATUS(wait_status);
      status = code == 0 ? "ok" : (code == 5 ? "not_converged" : "failed");
      if (code != 0) message = LastLines(r.staging + "/stderr.txt", 4);
    } else if (WIFSIGNALED(wait_status)) {
      message = "killed by signal " + std::to_string(WTERMSIG(wait_status)) + "; " +
                LastLines(r.staging + "/stderr.txt", 3);
    }
    if (status != "ok") ++failed;
    std::vector<std::string> shown = Substitute(r.command, out_dir + "/" + item.name);
    json j = {{"name", item.name},
              {"kind", item.kind},
              {"status", status},
              {"exit_code", code},
              {"error", message},
              {"wall_s", wall},
              {"command", shown},
              {"manifest", args.manifest},
              {"manifest_entry", item.where},
              {"fingerprint", Fingerprint(item, r.command)},
              {"tool_version", BEARINGCAL_VERSION}};
    std::string e;
    if (!WriteFileAtomic(r.staging + "/item.json", j.dump(2) + "\n", &e) ||
        !Publish(r.staging, out_dir + "/" + item.name, &e)) {
      err << "bearingcal: batch: " << item.name << ": " << e << "\n";
      ++write_failures;
    }
    ++finished;
    if (!args.quiet) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - batch_start).count();
      // Remaining: the mean wall time of each kind so far (of all kinds for one not seen yet)
      // over the items not finished, shared among the jobs.
      kind_time[item.kind].first += wall;
      kind_time[item.kind].second += 1;
      double all = 0, left_s = 0;
      for (const auto& [k, t] : kind_time) all += t.first;
      const auto mean = [&](const std::string& kind) {
        const auto it = kind_time.find(kind);
        return it != kind_time.end() ? it->second.first / it->second.second : all / finished;
      };
      for (const Running& other : running) left_s += mean(manifest.items[other.index].kind);
      for (size_t k = next; k < todo.size(); ++k) left_s += mean(manifest.items[todo[k]].kind);
      left_s /= args.jobs;
      err << "batch: [" << skipped + finished << "/" << mine.size() << "] " << item.name << " "
          << status << " in " << Fixed(wall, 1) << " s";
      if (status != "ok" && !message.empty()) err << " (" << message << ")";
      err << "; elapsed " << Duration(elapsed);
      if (finished < todo.size()) err << ", about " << Duration(left_s) << " left";
      err << "\n";
    }
  };
  while ((next < todo.size() || !running.empty()) && g_stop_signal.load() == 0) {
    while (running.size() < static_cast<size_t>(args.jobs) && next < todo.size() &&
           g_stop_signal.load() == 0) {
      const size_t i = todo[next++];
      Running r{i, 0, Clock::now(), staging_root + "/" + manifest.items[i].name,
                ItemCommand(manifest.items[i], args.executable)};
      std::string e;
      if (!EnsureDirectory(r.staging, &e)) return Fail(err, kExitWriteFailure, "batch: " + e);
      if (!Spawn(Substitute(r.command, r.staging), r.staging, &r.pid, &e)) {
        std::ofstream(r.staging + "/stderr.txt") << "bearingcal: batch: " << e << "\n";
        finish(r, 127 << 8);  // as a shell reports a command it cannot run
        continue;
      }
      running.push_back(r);
    }
    int wait_status = 0;
    const pid_t pid = waitpid(-1, &wait_status, WNOHANG);
    if (pid > 0) {
      const auto it = std::find_if(running.begin(), running.end(),
                                   [&](const Running& r) { return r.pid == pid; });
      if (it != running.end()) {
        const Running r = *it;
        running.erase(it);
        finish(r, wait_status);
      }
      continue;
    }
    if (pid < 0 && errno != EINTR && running.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int sig = g_stop_signal.load();
  if (sig != 0) {
    for (const Running& r : running) kill(r.pid, SIGTERM);
    for (const Running& r : running) {
      int s = 0;
      while (waitpid(r.pid, &s, 0) < 0 && errno == EINTR) {
      }
      fs::remove_all(r.staging, ec);
    }
  }
  std::vector<SummaryRow> rows;
  for (size_t i : mine) rows.push_back(ReadRow(manifest.items[i], out_dir));
  if (!WriteSummary(rows, args.manifest, out_dir, "summary" + tag, &error)) {
    return Fail(err, kExitWriteFailure, "batch: " + error);
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - batch_start).count();
  if (sig != 0) {
    err << "bearingcal: batch: stopped by signal " << sig << " after " << finished << " of "
        << todo.size() << " items (" << Duration(elapsed) << "); the " << running.size()
        << " running were stopped and left no folder; run the same command again to go on\n";
    return 128 + sig;
  }
  out << "batch: " << mine.size() << " items, " << skipped << " already done, " << finished
      << " run (" << failed << " failed or not converged) in " << Duration(elapsed) << "; wrote "
      << out_dir << "/summary" << tag << ".csv, summary" << tag << ".md\n";
  if (write_failures > 0) return kExitWriteFailure;
  const bool all_ok = std::all_of(rows.begin(), rows.end(),
                                  [](const SummaryRow& r) { return r.status == "ok"; });
  return all_ok ? kExitOk : kExitItemsFailed;
}

}  // namespace bearingcal
