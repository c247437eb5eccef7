#include "workflows/batch_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "base/strings.h"
#include "data/file_util.h"
#include "data/json_file.h"
#include "data/sha256.h"
#include "glog/logging.h"
#include "nlohmann/json.hpp"

extern char** environ;

namespace bearingcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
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
std::string Fingerprint(const std::string& version, const BatchItem& item,
                        const std::vector<std::string>& command) {
  Sha256 h;
  h.Update(version + "\n");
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
  explicit StopSignals(bool install) : installed_(install) {
    g_stop_signal.store(0);
    if (!installed_) return;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &sa, &old_[i]);
  }
  ~StopSignals() {
    if (!installed_) return;
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }

 private:
  static constexpr int kSignals[3] = {SIGTERM, SIGINT, SIGHUP};
  bool installed_;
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

// Done items: an item.json with status ok, not_converged or inadequate and this fingerprint.
bool IsDone(const std::string& final_dir, const std::string& fingerprint, bool* changed) {
  json status;
  *changed = false;
  if (!ReadJsonFile(final_dir + "/item.json", &status) || !status.is_object()) return false;
  const std::string s = status.value("status", "");
  if (s != "ok" && s != "not_converged" && s != "inadequate") return false;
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
               "'); wait for it or choose another option out_dir";
      return false;
    }
    return true;
  }

 private:
  int fd_ = -1;
};

// The state of one batch run: what is to do, what runs, what ended.
class BatchRun {
 public:
  BatchRun(const BatchRunOptions& options, BatchRunResult* result)
      : o_(options), r_(*result), items_(options.manifest.items) {}

  // Finds what is done and what is to do; false (with r_.outcome and r_.error) when nothing may
  // run.
  bool Plan();
  // Runs the items to do, `jobs` at a time, until all ended or a stop signal came.
  void Run();

 private:
  std::vector<std::string> Command(size_t i) const {
    std::vector<std::string> c = o_.command(items_[i]);
    CHECK(!c.empty()) << "the command of batch item " << items_[i].name << " is empty";
    return c;
  }
  std::string StatusOf(int code) const {
    if (o_.status_of) return o_.status_of(code);
    return code == 0 ? "ok" : "failed";
  }
  void Progress(const std::string& line) const {
    if (o_.progress) o_.progress(line);
  }
  bool Refuse(BatchRunResult::Outcome outcome, const std::string& error) {
    r_.outcome = outcome;
    r_.error = error;
    return false;
  }
  void Start();
  void Finish(const Running& run, int wait_status);
  void ReportFinished(const Running& run, const std::string& status, const std::string& message,
                      double wall);
  void StopRunning();

  const BatchRunOptions& o_;
  BatchRunResult& r_;
  const std::vector<BatchItem>& items_;
  std::string staging_root_, tag_;
  LockFile lock_;
  std::vector<size_t> todo_;
  std::vector<Running> running_;
  size_t next_ = 0;
  Clock::time_point start_ = Clock::now();
  std::map<std::string, std::pair<double, int>> kind_time_;  // kind -> (Σ wall s, items)
};

bool BatchRun::Plan() {
  if (o_.jobs < 1 || o_.jobs > 256) {
    return Refuse(BatchRunResult::Outcome::kBadInput,
                  "option jobs=" + std::to_string(o_.jobs) + " must lie in [1, 256]");
  }
  if (o_.shards < 1 || o_.shard < 1 || o_.shard > o_.shards) {
    return Refuse(BatchRunResult::Outcome::kBadInput,
                  "shard " + std::to_string(o_.shard) + " of " + std::to_string(o_.shards) +
                      " does not exist (1 <= shard <= shards)");
  }
  if (!o_.command) return Refuse(BatchRunResult::Outcome::kBadInput, "no item command given");
  if (const std::string problem = OutputDirectoryProblem(o_.out_dir); !problem.empty()) {
    return Refuse(BatchRunResult::Outcome::kWriteFailure,
                  "cannot write to option out_dir=" + QuotePath(o_.out_dir) + ": " + problem);
  }
  std::string error;
  if (!EnsureDirectory(o_.out_dir, &error)) {
    return Refuse(BatchRunResult::Outcome::kWriteFailure, error);
  }
  std::error_code ec;
  r_.out_dir = fs::absolute(o_.out_dir, ec).lexically_normal().string();
  staging_root_ = r_.out_dir + "/.staging";
  if (!EnsureDirectory(staging_root_, &error)) {
    return Refuse(BatchRunResult::Outcome::kWriteFailure, error);
  }
  tag_ = o_.shards == 1 ? "" : "-shard-" + std::to_string(o_.shard) + "-of-" + std::to_string(o_.shards);
  if (!lock_.Acquire(staging_root_ + "/lock" + tag_, &error)) {
    return Refuse(BatchRunResult::Outcome::kBadInput, error);
  }
  r_.shard_items = ShardItems(items_.size(), o_.shard, o_.shards);
  // What is done, what is to do; folders that are not ours are refused before any work.
  for (size_t i : r_.shard_items) {
    const BatchItem& item = items_[i];
    const std::string final_dir = r_.out_dir + "/" + item.name;
    fs::remove_all(staging_root_ + "/" + item.name, ec);  // left by a killed run
    fs::remove_all(staging_root_ + "/" + item.name + ".old", ec);
    bool changed = false;
    if (IsDone(final_dir, Fingerprint(o_.tool_version, item, Command(i)), &changed)) {
      ++r_.skipped;
      continue;
    }
    if (fs::exists(final_dir, ec) && !fs::exists(final_dir + "/item.json", ec)) {
      return Refuse(BatchRunResult::Outcome::kBadInput,
                    "'" + final_dir + "' exists but is not a batch item's folder (no item.json); "
                    "move it away or choose another option out_dir");
    }
    if (changed) Progress(item.name + ": its entry or config changed since it ran; redoing it");
    todo_.push_back(i);
  }
  r_.to_run = todo_.size();
  Progress(std::to_string(r_.shard_items.size()) + " items" +
           (o_.shards > 1 ? " (shard " + std::to_string(o_.shard) + "/" +
                                std::to_string(o_.shards) + " of " +
                                std::to_string(items_.size()) + ")"
                          : "") +
           ", " + std::to_string(r_.skipped) + " already done, " + std::to_string(todo_.size()) +
           " to run, " + std::to_string(o_.jobs) + " at a time");
  return true;
}

void BatchRun::Start() {
  const size_t i = todo_[next_++];
  Running run{i, 0, Clock::now(), staging_root_ + "/" + items_[i].name, Command(i)};
  std::vector<std::string> launch = run.command;
  if (o_.launch_arguments) {
    for (std::string& a : o_.launch_arguments(items_[i])) launch.push_back(std::move(a));
  }
  std::string e;
  if (!EnsureDirectory(run.staging, &e) ||
      !Spawn(Substitute(launch, run.staging), run.staging, &run.pid, &e)) {
    std::ofstream(run.staging + "/stderr.txt") << "bearingcal: batch: " << e << "\n";
    Finish(run, 127 << 8);  // as a shell reports a command it cannot run
    return;
  }
  running_.push_back(run);
}

void BatchRun::Finish(const Running& run, int wait_status) {
  const BatchItem& item = items_[run.index];
  const double wall = SecondsSince(run.start);
  int code = -1;
  std::string status = "failed", message;
  if (WIFEXITED(wait_status)) {
    code = WEXITSTATUS(wait_status);
    status = StatusOf(code);
    if (code != 0) message = LastLines(run.staging + "/stderr.txt", 4);
  } else if (WIFSIGNALED(wait_status)) {
    message = "killed by signal " + std::to_string(WTERMSIG(wait_status)) + "; " +
              LastLines(run.staging + "/stderr.txt", 3);
  }
  if (status != "ok") ++r_.failed;
  const json j = {{"name", item.name},
                  {"kind", item.kind},
                  {"status", status},
                  {"exit_code", code},
                  {"error", message},
                  {"wall_s", wall},
                  {"command", Substitute(run.command, r_.out_dir + "/" + item.name)},
                  {"manifest", o_.manifest.path},
                  {"manifest_entry", item.where},
                  {"fingerprint", Fingerprint(o_.tool_version, item, run.command)},
                  {"tool_version", o_.tool_version}};
  std::string e;
  if (!WriteFileAtomic(run.staging + "/item.json", j.dump(2) + "\n", &e) ||
      !Publish(run.staging, r_.out_dir + "/" + item.name, &e)) {
    if (o_.warning) o_.warning(item.name + ": " + e);
    ++r_.write_failures;
  }
  ++r_.finished;
  ReportFinished(run, status, message, wall);
}

void BatchRun::ReportFinished(const Running& run, const std::string& status,
                              const std::string& message, double wall) {
  if (!o_.progress) return;
  const BatchItem& item = items_[run.index];
  // Remaining: the mean wall time of each kind so far (of all kinds for one not seen yet) over
  // the items not finished, shared among the jobs.
  kind_time_[item.kind].first += wall;
  kind_time_[item.kind].second += 1;
  double all = 0, left_s = 0;
  for (const auto& [k, t] : kind_time_) all += t.first;
  const auto mean = [&](const std::string& kind) {
    const auto it = kind_time_.find(kind);
    return it != kind_time_.end() ? it->second.first / it->second.second : all / r_.finished;
  };
  for (const Running& other : running_) left_s += mean(items_[other.index].kind);
  for (size_t k = next_; k < todo_.size(); ++k) left_s += mean(items_[todo_[k]].kind);
  left_s /= o_.jobs;
  std::string line = "[" + std::to_string(r_.skipped + r_.finished) + "/" +
                     std::to_string(r_.shard_items.size()) + "] " + item.name + " " + status +
                     " in " + Fixed(wall, 1) + " s";
  if (status != "ok" && !message.empty()) line += " (" + message + ")";
  line += "; elapsed " + BatchDuration(SecondsSince(start_));
  if (r_.finished < todo_.size()) line += ", about " + BatchDuration(left_s) + " left";
  Progress(line);
}

void BatchRun::StopRunning() {
  std::error_code ec;
  for (const Running& run : running_) kill(run.pid, SIGTERM);
  for (const Running& run : running_) {
    int s = 0;
    while (waitpid(run.pid, &s, 0) < 0 && errno == EINTR) {
    }
    fs::remove_all(run.staging, ec);
  }
  r_.stopped_running = running_.size();
  running_.clear();
}

void BatchRun::Run() {
  StopSignals signals(o_.handle_signals);
  start_ = Clock::now();
  const auto stopped = [] { return g_stop_signal.load() != 0; };
  while ((next_ < todo_.size() || !running_.empty()) && !stopped()) {
    while (running_.size() < static_cast<size_t>(o_.jobs) && next_ < todo_.size() && !stopped()) {
      Start();
    }
    int wait_status = 0;
    const pid_t pid = waitpid(-1, &wait_status, WNOHANG);
    if (pid > 0) {
      const auto it = std::find_if(running_.begin(), running_.end(),
                                   [&](const Running& run) { return run.pid == pid; });
      if (it != running_.end()) {
        const Running run = *it;
        running_.erase(it);
        Finish(run, wait_status);
      }
      continue;
    }
    if (pid < 0 && errno != EINTR && running_.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r_.stop_signal = g_stop_signal.load();
  if (r_.stop_signal != 0) {
    StopRunning();
    r_.outcome = BatchRunResult::Outcome::kStopped;
  }
  r_.elapsed_s = SecondsSince(start_);
}

}  // namespace

std::string BatchDuration(double s) {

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


BatchRunResult RunBatch(const BatchRunOptions& options) {
  BatchRunResult result;
  BatchRun run(options, &result);
  if (run.Plan()) run.Run();
  return result;
}

}  // namespace bearingcal
