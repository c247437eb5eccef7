// Hostile paths at every place a path enters `bearingcal` (issue 16, "No exception escapes"):
// records (`diagnose --record`, a calibration config's records[].path, `calibrate --record`),
// includes (`bearing:`, `rig:`, `model:`), the config itself, batch manifests and their items'
// files, `report --in`, and the outputs (`--json`, `--out`, `--plot`, `--csv`, `--out_dir`,
// `report --out`). Each class of hostile path
//   - a component over 255 bytes (std::filesystem::exists threw "File name too long" on it),
//   - a whole path over PATH_MAX,
//   - a line break or an ESC in the name,
//   - a directory (a regular file where a directory is wanted),
//   - a FIFO (opening one for reading blocks: the run must not hang),
//   - /dev/zero (must not be read forever, nor replaced by an output),
//   - a file that cannot be read (a directory that cannot be written into, for outputs), run
//     as `nobody` in the child, since root reads everything,
// must end with exit code 2 (4 for outputs), a message that names the path with its control
// characters escaped and says why, no signal (no core dump) and no hang. Also the fuzz input
// that crashed `check` and `calibrate`, and main's catch-all (exit code 7).
//
// Each run is the built binary (BEARINGCAL_EXE), forked and exec'd with an argument vector (so
// names with line breaks need no shell), with a 30 s limit, no core files and its stdout and
// stderr in files.
#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "data/file_util.h"
#include "gtest/gtest.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

constexpr uid_t kNobody = 65534;

std::string SourceDir() {
  const char* env = getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}
std::string Config(const std::string& relative) { return SourceDir() + "/configs/" + relative; }
std::string DataDir() {
  const char* env = getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A YAML double-quoted scalar holding `s` exactly (control characters as \xNN escapes).
std::string YamlQuoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

struct RunResult {
  bool started = false;
  bool timed_out = false;
  int exit_code = -1;  // when it exited
  int signal = 0;      // when it was killed
  std::string out, err, command;
};

std::ostream& operator<<(std::ostream& os, const RunResult& r) {
  os << r.command << "\n";
  if (r.timed_out) os << "TIMED OUT (killed after 30 s)\n";
  if (r.signal != 0) os << "killed by signal " << r.signal << "\n";
  return os << "exit " << r.exit_code << "\n--- stdout\n"
            << r.out << "--- stderr\n"
            << PrintablePath(r.err) << "\n";
}

class HostilePathsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "hostile.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    root_ = pattern;
    // `nobody` must reach the files of the unreadable-file cases.
    fs::permissions(root_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                               fs::perms::others_read | fs::perms::others_exec);
    work_ = root_ / "work";
    fs::create_directories(work_);
    fs::permissions(work_, fs::perms::all);  // `nobody`'s runs write their outputs here
    fs::create_directories(root_ / "in");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  // Runs `bearingcal args...` in work_, as `nobody` if asked; env entries are NAME=VALUE.
  RunResult Run(const std::vector<std::string>& args, bool as_nobody = false,
                const std::vector<std::string>& env = {}) {
    RunResult r;
    r.command = "bearingcal";
    for (const auto& a : args) r.command += " " + PrintablePath(a.size() > 200 ? a.substr(0, 200) + "..." : a);
    const fs::path out = root_ / "stdout.txt";
    const fs::path err = root_ / "stderr.txt";
    std::vector<std::string> argv_s = {BEARINGCAL_EXE};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid < 0) return r;
    if (pid == 0) {
      const int fo = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int fe = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int fi = open("/dev/null", O_RDONLY);
      if (fo < 0 || fe < 0 || fi < 0 || dup2(fi, 0) < 0 || dup2(fo, 1) < 0 || dup2(fe, 2) < 0) {
        _exit(125);
      }
      if (chdir(work_.c_str()) != 0) _exit(125);
      struct rlimit no_core = {0, 0};
      setrlimit(RLIMIT_CORE, &no_core);
      for (const auto& e : env) putenv(strdup(e.c_str()));
      if (as_nobody && (setgroups(0, nullptr) != 0 || setgid(kNobody) != 0 || setuid(kNobody) != 0)) {
        _exit(126);
      }
      execv(argv[0], argv.data());
      _exit(127);
    }
    r.started = true;
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (waitpid(pid, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        r.timed_out = true;
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    r.out = ReadFile(out);
    r.err = ReadFile(err);
    return r;
  }

  // Whether this process can run a child as `nobody` (root with CAP_SETUID, and `nobody`
  // reaching the binary); the unreadable-file cases are skipped otherwise.
  bool CanDropToNobody(std::string* why) {
    if (geteuid() != 0) {
      *why = "not root: the unreadable file is tested as this user";
      return true;
    }
    const RunResult r = Run({"--help"}, /*as_nobody=*/true);
    if (r.exit_code == 0) return true;
    *why = r.exit_code == 126 ? "setuid(nobody) is not permitted here"
                              : "nobody cannot run " + std::string(BEARINGCAL_EXE);
    return false;
  }

  // A hostile path: its name for messages, the path, and the words the error must contain.
  struct Hostile {
    std::string name;
    std::string path;
    std::string reason;
    bool as_nobody = false;
  };

  // The input classes, with extension `ext` (".mat", ".yaml"); `content` for the files that
  // exist (the control-character names and the unreadable file).
  std::vector<Hostile> Inputs(const std::string& ext, const std::string& content) {
    const fs::path in = root_ / "in";
    std::vector<Hostile> h;
    h.push_back({"a component over 255 bytes", (in / (std::string(300, 'a') + ext)).string(),
                 "over the limit of 255 bytes"});
    std::string deep = in.string();
    while (deep.size() < 4200) deep += "/" + std::string(200, 'd');
    h.push_back({"a path over PATH_MAX", deep + "/x" + ext, "PATH_MAX"});
    const std::string newline = (in / ("line\nbreak" + ext)).string();
    std::ofstream(newline) << content;
    h.push_back({"a line break in the name", newline, "control character"});
    const std::string esc = (in / ("esc\x1b[2Jape" + ext)).string();
    std::ofstream(esc) << content;
    h.push_back({"an ESC in the name", esc, "control character"});
    const std::string dir = (in / ("adir" + ext)).string();
    fs::create_directories(dir);
    h.push_back({"a directory", dir, "directory"});
    const std::string fifo = (in / ("fifo" + ext)).string();
    if (!fs::exists(fifo)) {
      EXPECT_EQ(mkfifo(fifo.c_str(), 0644), 0);
    }
    h.push_back({"a FIFO", fifo, "FIFO"});
    h.push_back({"/dev/zero", "/dev/zero", "character device"});
    const std::string secret = (in / ("secret" + ext)).string();
    std::ofstream(secret) << content;
    fs::permissions(secret, fs::perms::none);
    h.push_back({"a file without read permission", secret, "Permission denied", true});
    return h;
  }

  // The output-file classes, with extension `ext`.
  std::vector<Hostile> OutputFiles(const std::string& ext) {
    const fs::path out = root_ / "outputs";
    fs::create_directories(out);
    std::vector<Hostile> h;
    h.push_back({"a component over 255 bytes", (out / (std::string(300, 'o') + ext)).string(),
                 "over the limit of 255 bytes"});
    std::string deep = out.string();
    while (deep.size() < 4200) deep += "/" + std::string(200, 'd');
    h.push_back({"a path over PATH_MAX", deep + "/x" + ext, "PATH_MAX"});
    h.push_back({"a line break in the name", (out / ("line\nbreak" + ext)).string(),
                 "control character"});
    h.push_back({"an ESC in the name", (out / ("esc\x1b[2Jape" + ext)).string(),
                 "control character"});
    const std::string dir = (out / ("adir" + ext)).string();
    fs::create_directories(dir);
    h.push_back({"a directory", dir, "directory"});
    const std::string fifo = (out / ("fifo" + ext)).string();
    if (!fs::exists(fifo)) {
      EXPECT_EQ(mkfifo(fifo.c_str(), 0644), 0);
    }
    h.push_back({"a FIFO", fifo, "FIFO"});
    h.push_back({"/dev/zero", "/dev/zero", "character device"});
    const fs::path locked = root_ / "locked";
    fs::create_directories(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec |
                                fs::perms::group_read | fs::perms::group_exec |
                                fs::perms::others_read | fs::perms::others_exec);
    h.push_back({"a directory that cannot be written into", (locked / ("x" + ext)).string(),
                 "Permission denied", true});
    return h;
  }

  // The output-directory classes.
  std::vector<Hostile> OutputDirs() {
    const fs::path out = root_ / "outdirs";
    fs::create_directories(out);
    std::vector<Hostile> h;
    h.push_back({"a component over 255 bytes", (out / std::string(300, 'o')).string(),
                 "over the limit of 255 bytes"});
    std::string deep = out.string();
    while (deep.size() < 4200) deep += "/" + std::string(200, 'd');
    h.push_back({"a path over PATH_MAX", deep, "PATH_MAX"});
    h.push_back({"a line break in the name", (out / "line\nbreak").string(), "control character"});
    h.push_back({"an ESC in the name", (out / "esc\x1b[2Jape").string(), "control character"});
    const std::string file = (out / "afile").string();
    std::ofstream(file) << "x";
    h.push_back({"a regular file", file, "a regular file, not a directory"});
    const std::string fifo = (out / "fifo").string();
    if (!fs::exists(fifo)) {
      EXPECT_EQ(mkfifo(fifo.c_str(), 0644), 0);
    }
    h.push_back({"a FIFO", fifo, "FIFO"});
    h.push_back({"/dev/zero", "/dev/zero", "character device"});
    const fs::path locked = root_ / "locked_dir";
    fs::create_directories(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec |
                                fs::perms::group_read | fs::perms::group_exec |
                                fs::perms::others_read | fs::perms::others_exec);
    h.push_back({"a directory that cannot be written into", locked.string(), "Permission denied",
                 true});
    return h;
  }

  // Runs `make_args(path)` for every class and checks the refusal: `code`, the path (its first
  // 50 printable characters: config messages shorten long values) and the reason in stderr, no
  // raw ESC, no signal, no hang.
  template <typename MakeArgs>
  void ExpectAllRefused(const std::vector<Hostile>& classes, int code, MakeArgs make_args) {
    std::string why_not;
    const bool can_drop = CanDropToNobody(&why_not);
    for (const Hostile& h : classes) {
      SCOPED_TRACE(h.name);
      if (h.as_nobody && !can_drop) {
        std::cout << "[  SKIPPED ] " << h.name << ": " << why_not << "\n";
        continue;
      }
      const RunResult r = Run(make_args(h.path), h.as_nobody && geteuid() == 0);
      ASSERT_TRUE(r.started);
      EXPECT_FALSE(r.timed_out) << r;
      EXPECT_EQ(r.signal, 0) << r;
      EXPECT_EQ(r.exit_code, code) << r;
      const std::string shown = PrintablePath(h.path).substr(0, 50);
      EXPECT_NE(r.err.find(shown), std::string::npos) << "no '" << shown << "' in\n" << r;
      EXPECT_NE(r.err.find(h.reason), std::string::npos) << "no '" << h.reason << "' in\n" << r;
      EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << "a raw ESC in\n" << r;
    }
  }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = work_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  // A calibration config of record 131 whose records are `record_yaml` (a YAML path scalar).
  std::string CalibrationWithRecord(const std::string& record_yaml) {
    return "model: " + YamlQuoted(Config("runs/cwru_131_outer_007.yaml")) +
           "\nrecords:\n  - {path: " + record_yaml +
           ", channel: DE}\ncalibration:\n  parameters:\n"
           "    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.5}\n";
  }

  fs::path root_, work_;
};

const std::string kBearing = "--bearing=";

// --- records ---------------------------------------------------------------------------------

TEST_F(HostilePathsTest, DiagnoseRecord) {
  ExpectAllRefused(Inputs(".mat", "MATLAB 5.0 MAT-file"), 2, [](const std::string& p) {
    return std::vector<std::string>{"diagnose", "--record=" + p,
                                    kBearing + Config("bearings/skf6205.yaml")};
  });
}

// A record's sidecar ("<file>.yaml") is found by its name: a FIFO, a device or an unreadable
// file under that name is refused, never opened.
TEST_F(HostilePathsTest, RecordSidecar) {
  const std::string csv = Write("rec.csv", "time_s,accel_g\n0,0.1\n0.001,0.2\n0.002,0.1\n");
  ASSERT_EQ(mkfifo((csv + ".yaml").c_str(), 0644), 0);
  RunResult r = Run({"diagnose", "--record=" + csv, kBearing + Config("bearings/skf6205.yaml"),
                     "--rpm=1772"});
  EXPECT_FALSE(r.timed_out) << r;
  EXPECT_EQ(r.signal, 0) << r;
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.err.find("cannot read the sidecar of '" + csv + "'"), std::string::npos) << r;
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r;
  fs::remove(csv + ".yaml");
  fs::create_symlink("/dev/zero", csv + ".yaml");
  r = Run({"diagnose", "--record=" + csv, kBearing + Config("bearings/skf6205.yaml"),
           "--rpm=1772"});
  EXPECT_FALSE(r.timed_out) << r;
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.err.find("character device"), std::string::npos) << r;
}

TEST_F(HostilePathsTest, CalibrationConfigRecordPath) {
  int n = 0;
  ExpectAllRefused(Inputs(".mat", "MATLAB 5.0 MAT-file"), 2, [&](const std::string& p) {
    const std::string config =
        Write("cal" + std::to_string(n++) + ".yaml", CalibrationWithRecord(YamlQuoted(p)));
    return std::vector<std::string>{"calibrate", "--config=" + config, "--out_dir=out"};
  });
  n = 0;
  ExpectAllRefused(Inputs(".mat", "MATLAB 5.0 MAT-file"), 2, [&](const std::string& p) {
    const std::string config =
        Write("chk" + std::to_string(n++) + ".yaml", CalibrationWithRecord(YamlQuoted(p)));
    return std::vector<std::string>{"check", "--config=" + config};
  });
  EXPECT_FALSE(fs::exists(work_ / "out"));
}

TEST_F(HostilePathsTest, CalibrateRecordOverride) {
  ExpectAllRefused(Inputs(".mat", "MATLAB 5.0 MAT-file"), 2, [](const std::string& p) {
    return std::vector<std::string>{"calibrate",
                                    "--config=" + Config("calibrations/calibrate_131.yaml"),
                                    "--record=" + p, "--out_dir=out"};
  });
  EXPECT_FALSE(fs::exists(work_ / "out"));
}

// --- configs and their includes ---------------------------------------------------------------

TEST_F(HostilePathsTest, ConfigItself) {
  ExpectAllRefused(Inputs(".yaml", "balls: 9\n"), 2, [](const std::string& p) {
    return std::vector<std::string>{"check", "--config=" + p};
  });
  ExpectAllRefused(Inputs(".yaml", "balls: 9\n"), 2, [](const std::string& p) {
    return std::vector<std::string>{"simulate", "--config=" + p, "--out=o.csv"};
  });
  ExpectAllRefused(Inputs(".yaml", "balls: 9\n"), 2, [](const std::string& p) {
    return std::vector<std::string>{"frequencies", kBearing + p, "--rpm=1772"};
  });
}

TEST_F(HostilePathsTest, Includes) {
  const std::string bearing = YamlQuoted(Config("bearings/skf6205.yaml"));
  const std::string rig = YamlQuoted(Config("rigs/sawalhi_3k3.yaml"));
  const std::string run = ReadFile(Config("runs/cwru_131_outer_007.yaml"));
  int n = 0;
  for (const char* key : {"bearing", "rig"}) {
    SCOPED_TRACE(key);
    ExpectAllRefused(Inputs(".yaml", "name: x\n"), 2, [&](const std::string& p) {
      // The shipped run config with its bearing or rig include replaced by the hostile path.
      std::string text = "bearing: " + (std::string(key) == "bearing" ? YamlQuoted(p) : bearing) +
                         "\nrig: " + (std::string(key) == "rig" ? YamlQuoted(p) : rig) + "\n";
      std::istringstream lines(run);
      for (std::string line; std::getline(lines, line);) {
        if (line.rfind("bearing:", 0) != 0 && line.rfind("rig:", 0) != 0) text += line + "\n";
      }
      const std::string config = Write("run" + std::to_string(n++) + ".yaml", text);
      return std::vector<std::string>{"check", "--config=" + config};
    });
  }
  ExpectAllRefused(Inputs(".yaml", "name: x\n"), 2, [&](const std::string& p) {
    const std::string config = Write(
        "cal" + std::to_string(n++) + ".yaml",
        "model: " + YamlQuoted(p) + "\nrecords:\n  - {path: " +
            YamlQuoted(DataDir() + "/131.mat") +
            "}\ncalibration:\n  parameters:\n"
            "    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.5}\n");
    return std::vector<std::string>{"check", "--config=" + config};
  });
}

// --- batch manifests ---------------------------------------------------------------------------

TEST_F(HostilePathsTest, BatchManifest) {
  ExpectAllRefused(Inputs(".yaml", "items: []\n"), 2, [](const std::string& p) {
    return std::vector<std::string>{"batch", "--manifest=" + p, "--out_dir=out"};
  });
  ExpectAllRefused(Inputs(".yaml", "items: []\n"), 2, [](const std::string& p) {
    return std::vector<std::string>{"summary", "--manifest=" + p, "--out_dir=."};
  });
  EXPECT_FALSE(fs::exists(work_ / "out"));
}

TEST_F(HostilePathsTest, BatchItemFiles) {
  int n = 0;
  const auto manifest = [&](const std::string& item) {
    return Write("m" + std::to_string(n++) + ".yaml", "items:\n  - " + item + "\n");
  };
  const std::string bearing = YamlQuoted(Config("bearings/skf6205.yaml"));
  ExpectAllRefused(Inputs(".yaml", "model: x\n"), 2, [&](const std::string& p) {
    return std::vector<std::string>{
        "batch", "--manifest=" + manifest("{name: a, kind: calibrate, config: " + YamlQuoted(p) + "}"),
        "--out_dir=out"};
  });
  ExpectAllRefused(Inputs(".mat", "MATLAB 5.0 MAT-file"), 2, [&](const std::string& p) {
    return std::vector<std::string>{
        "batch",
        "--manifest=" + manifest("{name: d, kind: diagnose, record: " + YamlQuoted(p) +
                                 ", bearing: " + bearing + "}"),
        "--out_dir=out"};
  });
  ExpectAllRefused(Inputs(".yaml", "balls: 9\n"), 2, [&](const std::string& p) {
    return std::vector<std::string>{
        "check",
        "--config=" + manifest("{name: d, kind: diagnose, record: " +
                               YamlQuoted(DataDir() + "/130.mat") + ", bearing: " +
                               YamlQuoted(p) + "}")};
  });
  EXPECT_FALSE(fs::exists(work_ / "out"));
}

TEST_F(HostilePathsTest, ReportInput) {
  ExpectAllRefused(Inputs(".json", "{}"), 2, [](const std::string& p) {
    return std::vector<std::string>{"report", "--in=" + p, "--out=out"};
  });
}

// --- outputs -----------------------------------------------------------------------------------

TEST_F(HostilePathsTest, OutputFiles) {
  const std::string bearing = kBearing + Config("bearings/skf6205.yaml");
  const std::string run = "--config=" + Config("runs/cwru_131_outer_007.yaml");
  const std::string record = "--record=" + DataDir() + "/130.mat";
  ExpectAllRefused(OutputFiles(".json"), 4, [&](const std::string& p) {
    return std::vector<std::string>{"frequencies", bearing, "--rpm=1772", "--json=" + p};
  });
  ExpectAllRefused(OutputFiles(".csv"), 4, [&](const std::string& p) {
    return std::vector<std::string>{"simulate", run, "--duration_s=0.05", "--out=" + p};
  });
  ExpectAllRefused(OutputFiles(".mat"), 4, [&](const std::string& p) {
    return std::vector<std::string>{"simulate", run, "--duration_s=0.05", "--out=" + p};
  });
  ExpectAllRefused(OutputFiles(".json"), 4, [&](const std::string& p) {
    return std::vector<std::string>{"simulate", run, "--duration_s=0.05", "--out=o.csv",
                                    "--json=" + p};
  });
  ExpectAllRefused(OutputFiles(".json"), 4, [&](const std::string& p) {
    return std::vector<std::string>{"diagnose", record, bearing, "--json=" + p};
  });
  ExpectAllRefused(OutputFiles(".svg"), 4, [&](const std::string& p) {
    return std::vector<std::string>{"diagnose", record, bearing, "--plot=" + p};
  });
  ExpectAllRefused(OutputFiles(".csv"), 4, [&](const std::string& p) {
    return std::vector<std::string>{"envelope", record, bearing, "--csv=" + p};
  });
  EXPECT_FALSE(fs::exists(work_ / "o.csv"));
}

TEST_F(HostilePathsTest, OutputDirectories) {
  const std::string manifest = Write("m.yaml", "items:\n  - {name: a, kind: twin, config: t.yaml}\n");
  const std::string report = Write("report.json", "{\"parameters\": [], \"fit\": {}}");
  ExpectAllRefused(OutputDirs(), 4, [&](const std::string& p) {
    return std::vector<std::string>{"calibrate",
                                    "--config=" + Config("calibrations/calibrate_131.yaml"),
                                    "--out_dir=" + p};
  });
  ExpectAllRefused(OutputDirs(), 4, [&](const std::string& p) {
    return std::vector<std::string>{"twin", "--config=" + Config("calibrations/twin_131.yaml"),
                                    "--out_dir=" + p};
  });
  ExpectAllRefused(OutputDirs(), 4, [&](const std::string& p) {
    return std::vector<std::string>{"study", "--name=film_vs_load", "--nosvg", "--out_dir=" + p};
  });
  ExpectAllRefused(OutputDirs(), 4, [&](const std::string& p) {
    return std::vector<std::string>{"batch", "--manifest=" + manifest, "--out_dir=" + p};
  });
  ExpectAllRefused(OutputDirs(), 4, [&](const std::string& p) {
    return std::vector<std::string>{"report", "--in=" + report, "--out=" + p};
  });
}

// --- the fuzz finding and the catch-all --------------------------------------------------------

TEST_F(HostilePathsTest, YamlFuzzCrashInput) {
  // A calibration config (without its `model:`) whose validation_records[1].path has a
  // component of 427 bytes: the fuzz target, and calibrate, aborted on std::filesystem::exists's
  // exception (exit 134, core dump). `check` reads it as a run config (it has no `model:`), so
  // the same text with a `model:` line is checked too: that is the crash of `check`. Its path is
  // a double-quoted scalar that runs over several lines inside a flow mapping, which the loader
  // now refuses before yaml-cpp sees it (a flow collection left open across lines made yaml-cpp
  // 0.7 loop: the yaml-timeout-* regression inputs). So the same config with that mapping
  // joined onto one line (the same value: YAML folds the line breaks into spaces) is what
  // reaches the path check.
  const std::string input =
      SourceDir() + "/tests/fuzz_regressions/fuzz_yaml/yaml-crash-9f2984c6aec1.yaml";
  ASSERT_TRUE(fs::exists(input));
  const std::string text = ReadFile(input);
  std::string joined;
  {
    std::istringstream lines(text);
    std::string line;
    bool open = false;
    while (std::getline(lines, line)) {
      if (open) {
        const size_t first = line.find_first_not_of(' ');
        joined += " " + (first == std::string::npos ? std::string() : line.substr(first));
      } else {
        if (!joined.empty()) joined += "\n";
        joined += line;
      }
      // The mapping opens at `- {path: "armonics: 5` and closes after `133.mat", channel: DE}`
      // (the quoted value holds further { } of its own).
      if (line.find("{path: \"armonics") != std::string::npos) open = true;
      if (open && line.find("133.mat\", channel: DE}") != std::string::npos) open = false;
    }
    joined += "\n";
  }
  ASSERT_NE(joined, text);
  const std::string model = "model: " + YamlQuoted(Config("runs/cwru_131_outer_007.yaml")) + "\n";
  const std::string with_model = Write("with_model.yaml", model + text);
  const std::string one_line = Write("one_line.yaml", model + joined);
  const std::string kOpenFlow = "a '[' or '{' on this line is not closed on it";
  const std::string kLongName =
      "key 'validation_records[1].path' = 'armonics: 5 band: protrugram";
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  for (const Case& c : std::vector<Case>{
           {{"check", "--config=" + input}, kOpenFlow},
           {{"calibrate", "--config=" + input, "--out_dir=out"}, kOpenFlow},
           {{"check", "--config=" + with_model}, kOpenFlow},
           {{"check", "--config=" + one_line}, kLongName},
           {{"calibrate", "--config=" + one_line, "--out_dir=out"}, kLongName}}) {
    const RunResult r = Run(c.args);
    EXPECT_FALSE(r.timed_out) << r;
    EXPECT_EQ(r.signal, 0) << r;
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r;
    if (c.expected == kLongName) {
      EXPECT_NE(r.err.find("a component of the path is 427 bytes long, over the limit of 255 "
                           "bytes per file name (NAME_MAX)"),
                std::string::npos)
          << r;
    }
  }
  EXPECT_FALSE(fs::exists(work_ / "out"));
}

TEST_F(HostilePathsTest, TheCatchAllTurnsAnExceptionIntoExitCode7) {
  for (const char* kind : {"boom", "unknown"}) {
    SCOPED_TRACE(kind);
    const RunResult r = Run({"check", "--config=x.yaml"}, false,
                            {std::string("BEARINGCAL_TEST_THROW=") + kind});
    EXPECT_EQ(r.signal, 0) << r;
    EXPECT_EQ(r.exit_code, 7) << r;
    EXPECT_NE(r.err.find("bearingcal check: internal error: unexpected exception"),
              std::string::npos)
        << r;
  }
}

}  // namespace
}  // namespace bearingcal
