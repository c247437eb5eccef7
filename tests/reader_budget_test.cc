// The readers' resource budget (docs/errors.md, "Resource limits"): any input under 1 MiB is read
// or refused within 0.2 s and 64 MB peak memory (Release build). A few hundred hostile small
// files of the class fuzzing found — Level 4 and Level 5 headers with empty, huge or
// inconsistent sizes, names and tags, in both byte orders, cut anywhere; v7.3 headers; the fuzz
// findings — and hostile CSVs, sidecars and YAML configs, generated from a fixed seed. Each is
// read by read_probe (ReadRecording, LoadRunConfig or LoadBearingFile) in a child process whose
// CPU time and peak RSS come from wait4's rusage, and wall time from the clock around it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <matio.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "data/mat_io.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

constexpr double kBudgetSeconds = 0.2;
constexpr long kBudgetKib = 64000000 / 1024;  // 64 MB (ru_maxrss is in KiB)
constexpr size_t kMaxInput = 1 << 20;
constexpr double kWallFactor = 10;  // the wall clock's allowance, see Check
constexpr double kKillSeconds = 20;

struct ProbeResult {
  int exit_code = -1;  // -1: killed by a signal
  int signal = 0;
  double wall_s = 0;
  double cpu_s = 0;
  long max_rss_kib = 0;
  std::string err;
};

std::ostream& operator<<(std::ostream& os, const ProbeResult& r) {
  return os << "exit " << r.exit_code << " signal " << r.signal << ", wall " << r.wall_s
            << " s, cpu " << r.cpu_s << " s, peak RSS " << r.max_rss_kib << " KiB; stderr: "
            << r.err.substr(0, 400);
}

class ReaderBudgetTest : public ::testing::Test {
 protected:
  void SetUp() override {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "the budget is a property of the Release build; sanitizers cost 2-10x";
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
    GTEST_SKIP() << "the budget is a property of the Release build; sanitizers cost 2-10x";
#endif
#endif
    // BEARINGCAL_READ_PROBE in the environment: another probe (e.g. one built from an older
    // tree, to see the inputs fail there).
    const char* probe = std::getenv("BEARINGCAL_READ_PROBE");
    probe_ = probe != nullptr && probe[0] != '\0' ? probe : BEARINGCAL_READ_PROBE;
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && tmp[0] != '\0' ? tmp : "/tmp") +
                          "/bearingcal_reader_budget_test.XXXXXX";
    ASSERT_NE(mkdtemp(pattern.data()), nullptr) << pattern;
    dir_ = pattern;
  }
  void TearDown() override {
    if (std::getenv("BEARINGCAL_KEEP_INPUTS") != nullptr) {  // to look at an input that failed
      std::printf("inputs kept in %s\n", dir_.c_str());
      return;
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  std::string Write(const std::string& name, const std::string& bytes) {
    EXPECT_LT(bytes.size(), kMaxInput) << name;
    std::ofstream(Path(name), std::ios::binary) << bytes;
    return Path(name);
  }

  ProbeResult RunOnce(const std::string& arg) {
    ProbeResult r;
    const std::string err_path = Path("probe.err");
    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid == 0) {
      const int out = open("/dev/null", O_WRONLY);
      const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out >= 0) dup2(out, 1);
      if (err >= 0) dup2(err, 2);
      execl(probe_.c_str(), probe_.c_str(), arg.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    if (pid < 0) {
      ADD_FAILURE() << "fork: " << std::strerror(errno);
      return r;
    }
    int status = 0;
    struct rusage usage;
    std::memset(&usage, 0, sizeof usage);
    // A child that has not exited after kKillSeconds (a reader that blocks) is killed.
    pid_t got = -1;
    bool killed = false;
    while (true) {
      got = wait4(pid, &status, WNOHANG, &usage);
      if (got != 0 && !(got < 0 && errno == EINTR)) break;
      const double so_far =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (so_far > kKillSeconds && !killed) {
        kill(pid, SIGKILL);
        killed = true;
      }
      usleep(1000);
    }
    if (killed) ADD_FAILURE() << arg << ": still running after " << kKillSeconds << " s, killed";
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.cpu_s = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
              usage.ru_stime.tv_usec * 1e-6;
    r.max_rss_kib = usage.ru_maxrss;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    std::ifstream in(err_path);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
    return r;
  }

  // Runs the probe on `arg` and checks the budget: CPU time (user + sys) and peak RSS, the
  // child's own, at 0.2 s and 64 MiB. A run over the budget is repeated (twice at most) and the
  // best run counts: other processes on a shared machine can only add to a child's figures.
  // The wall clock also counts the time the child waited for a core (the CI machine runs
  // several builds at once: at a load of 10 on 2 cores a child's wall clock is 4-5x its CPU
  // time), so it is held to 10x the budget, which still catches a reader that sleeps or blocks
  // (one still running after 20 s is killed), and the runs over 0.2 s are counted and printed.
  // `seconds` and `kib` other than the budget: an input known to exceed it today (see
  // kOverBudgetToday), held to an interim bound so that it cannot get worse unnoticed.
  ProbeResult Check(const std::string& what, const std::string& arg, bool must_read = false,
                    double seconds = kBudgetSeconds, long kib = kBudgetKib) {
    ProbeResult r = RunOnce(arg);
    for (int retry = 0; retry < 2 && (r.cpu_s > seconds || r.max_rss_kib > kib ||
                                      r.wall_s > kWallFactor * seconds);
         ++retry) {
      const ProbeResult again = RunOnce(arg);
      if (again.cpu_s < r.cpu_s) r = again;
    }
    if (r.wall_s > kBudgetSeconds) ++over_wall_;
    if (seconds != kBudgetSeconds || kib != kBudgetKib) {
      std::printf("NOT YET HELD TO THE BUDGET: %s: cpu %.3f s, wall %.3f s, peak RSS %ld KiB\n",
                  what.c_str(), r.cpu_s, r.wall_s, r.max_rss_kib);
      EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << what << ": " << r;
      EXPECT_LE(r.cpu_s, seconds) << what << ": " << r;
      EXPECT_LE(r.max_rss_kib, kib) << what << ": " << r;
      return r;
    }
    ++runs_;
    if (r.cpu_s > max_cpu_s_) slowest_ = what;
    max_cpu_s_ = std::max(max_cpu_s_, r.cpu_s);
    max_rss_kib_ = std::max(max_rss_kib_, r.max_rss_kib);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << what << ": " << r;
    if (must_read) {
      EXPECT_EQ(r.exit_code, 0) << what << ": " << r;
    }
    if (r.exit_code == 1) {
      EXPECT_FALSE(r.err.empty()) << what << ": refused without a message";
    }
    EXPECT_LE(r.cpu_s, kBudgetSeconds) << what << ": " << r;
    EXPECT_LE(r.wall_s, kWallFactor * kBudgetSeconds) << what << ": " << r;
    EXPECT_LE(r.max_rss_kib, kBudgetKib) << what << ": " << r;
    return r;
  }

  void Report(const char* what) const {
    std::printf("%s: %d inputs, the slowest %.3f s CPU (%s), the largest %ld KiB peak RSS; %d "
                "over 0.2 s of wall clock\n",
                what, runs_, max_cpu_s_, slowest_.c_str(), max_rss_kib_, over_wall_);
  }

  std::string probe_;
  std::string dir_;
  int runs_ = 0;
  int over_wall_ = 0;
  std::string slowest_;
  double max_cpu_s_ = 0;
  long max_rss_kib_ = 0;
};

// Inputs of the CSV and YAML readers (not data/mat_io) that exceed the budget today, or reach it
// on a loaded machine (the 1 MB scalars, the 1 MiB of short rows: 0.13-0.25 s), with the
// interim bound they are held to, about 3× what they measure in a Release build (the figures
// are in docs/errors.md, "Resource limits", with what each reader needs); move an input out of
// here when its reader keeps the budget.
struct OverBudget {
  const char* name;
  double seconds;
  long kib;
};
constexpr OverBudget kOverBudgetToday[] = {
    // csv_io / recording: 1 MiB of one-character rows, 520k samples, read (0.15-0.25 s of CPU
    // on a loaded machine): a real read of that many samples, not a refusal.
    {"short_rows", 0.8, 96 * 1024},
};

// The interim bound of `what`, or the budget.
std::pair<double, long> BoundOf(const std::string& what) {
  for (const OverBudget& o : kOverBudgetToday) {
    if (what == o.name) return {o.seconds, o.kib};
  }
  return {kBudgetSeconds, kBudgetKib};
}

// ---------------------------------------------------------------------------------------------
// Generators.

class Hostile {
 public:
  explicit Hostile(uint64_t seed) : rng_(seed) {}

  uint32_t Below(uint32_t n) { return static_cast<uint32_t>(rng_() % n); }
  bool Chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  std::string Bytes(size_t n) {
    std::string s(n, '\0');
    for (char& c : s) c = static_cast<char>(Below(256));
    return s;
  }
  // A size field: empty, small, the file's order of size, or huge.
  uint32_t Size() {
    static const uint32_t kSizes[] = {0,          1,          2,          3,          4,
                                      7,          8,          20,         32,         63,
                                      64,         65,         255,        4096,       65536,
                                      1u << 20,   1u << 29,   0x2c656c69, 0x7FFFFFFF, 0x80000000u,
                                      0xFFFFFFF0u, 0xFFFFFFFFu};
    if (Chance(0.2)) return static_cast<uint32_t>(rng_());
    return kSizes[Below(sizeof kSizes / sizeof kSizes[0])];
  }
  static void Put32(std::string* out, uint32_t v, bool big) {
    for (int k = 0; k < 4; ++k) out->push_back(static_cast<char>((v >> (big ? 24 - 8 * k : 8 * k)) & 0xFF));
  }
  // Cut at a random point, sometimes.
  std::string MaybeCut(std::string s) {
    if (!s.empty() && Chance(0.3)) s.resize(Below(static_cast<uint32_t>(s.size())));
    return s;
  }

  // Level 4 variables: headers of either byte order whose type word may disagree with it (as
  // in the fuzz findings). Most files are laid out exactly as the header reads in the order that
  // makes the type word small (what a check that ignores the M digit would accept); the rest
  // carry random data.
  std::string Mat4() {
    std::string out;
    const int vars = Chance(0.7) ? 1 : 2 + static_cast<int>(Below(2));
    const bool exact = Chance(0.7);
    for (int v = 0; v < vars; ++v) {
      const bool big = Chance(0.5);
      uint32_t m = Chance(0.8) ? Below(2) : Below(10);
      uint32_t o = Chance(0.9) ? 0 : Below(10);
      uint32_t p = Chance(0.9) ? Below(6) : Below(10);
      uint32_t t = Chance(0.9) ? Below(3) : Below(10);
      uint32_t type = Chance(0.9) ? m * 1000 + o * 100 + p * 10 + t : static_cast<uint32_t>(rng_());
      const uint32_t rows = Chance(0.6) ? Below(4) : Size();
      const uint32_t cols = Chance(0.6) ? Below(4) : Size();
      const uint32_t imag = Chance(0.85) ? Below(2) : Size();
      const uint32_t name_bytes = Chance(0.6) ? 1 + Below(40) : Size();
      for (uint32_t x : {type, rows, cols, imag, name_bytes}) Put32(&out, x, big);
      static const uint64_t kBytes[10] = {8, 4, 4, 2, 2, 1, 1, 1, 1, 1};
      const uint64_t data = uint64_t{rows} * cols * kBytes[p] * (imag == 1 ? 2 : 1);
      if (exact && name_bytes <= 64 && data <= 4096) {
        std::string name = name_bytes == 0  ? std::string()
                           : Chance(0.8)    ? std::string(name_bytes - 1, 'x') + '\0'
                                            : Bytes(name_bytes);
        out += name + Bytes(static_cast<size_t>(data));
        continue;
      }
      const size_t written_name = std::min<size_t>(name_bytes, Chance(0.5) ? 64 : Below(100));
      std::string name = Chance(0.5) ? Bytes(written_name) : std::string(written_name, 'x');
      if (!name.empty() && Chance(0.6)) name.back() = '\0';
      out += name;
      out += Bytes(Chance(0.5) ? Below(64) : Below(4096));
    }
    return exact && Chance(0.8) ? out : MaybeCut(out);
  }

  // A 128-byte Level 5 header: the version usually 0x0100, sometimes 0x0200 or anything.
  std::string Mat5Header(bool big) {
    std::string h = "MATLAB 5.0 MAT-file, Platform: hostile, Created by: reader_budget_test";
    h.resize(116, ' ');
    h += Chance(0.8) ? std::string(8, '\0') : Bytes(8);
    uint16_t version = Chance(0.75) ? 0x0100 : Chance(0.5) ? 0x0200 : static_cast<uint16_t>(rng_());
    if (Chance(0.2)) {  // a Level 4 header in its first 20 bytes, as in two fuzz findings
      std::string l4;
      const bool order = Chance(0.5);
      Put32(&l4, Below(2) * 1000 + Below(6) * 10 + Below(3), order);
      for (int k = 0; k < 4; ++k) Put32(&l4, Chance(0.5) ? Below(3) : Size(), order);
      h.replace(0, 20, l4);
      if (Chance(0.7)) version = static_cast<uint16_t>(0x0101 + Below(0xFE00));
    }
    if (big) {
      h.push_back(static_cast<char>(version >> 8));
      h.push_back(static_cast<char>(version & 0xFF));
      h += "MI";
    } else {
      h.push_back(static_cast<char>(version & 0xFF));
      h.push_back(static_cast<char>(version >> 8));
      h += "IM";
    }
    return h;
  }

  // A subelement: tag (regular or small) and data.
  std::string Sub(uint32_t type, const std::string& data, bool big, bool honest_size = true) {
    std::string out;
    if (data.size() <= 4 && Chance(0.4)) {
      Put32(&out, (static_cast<uint32_t>(honest_size ? data.size() : Size()) << 16) | type, big);
      out += data;
      out.resize(8, '\0');
      return out;
    }
    Put32(&out, type, big);
    Put32(&out, honest_size ? static_cast<uint32_t>(data.size()) : Size(), big);
    out += data;
    out.resize((out.size() + 7) / 8 * 8, '\0');
    return out;
  }

  // The data of a miMATRIX element: flags, dims, name, then class-dependent parts.
  std::string Matrix(bool big, int depth, bool force_dishonest = false) {
    // Honest tags: the damage is in the values.
    const bool honest = !force_dishonest && Chance(0.6);
    std::string flags;
    static const uint32_t kClasses[] = {1, 2, 3, 4, 5, 6, 6, 6, 7, 8, 9, 12, 15, 16, 17, 0, 40};
    const uint32_t class_id = kClasses[Below(sizeof kClasses / sizeof kClasses[0])];
    Put32(&flags, class_id | (Chance(0.2) ? 0x0800u : 0u) | (Chance(0.1) ? 0x0200u : 0u), big);
    Put32(&flags, Chance(0.8) ? 0u : Size(), big);
    std::string out = Sub(Chance(0.9) ? 6 : Below(20), flags, big, honest || Chance(0.5));
    std::string dims;
    const int rank = Chance(0.8) ? 2 : static_cast<int>(Below(6));
    std::vector<uint32_t> d;
    for (int k = 0; k < rank; ++k) {
      d.push_back(Chance(0.6) ? Below(5) : Size());
      Put32(&dims, d.back(), big);
    }
    out += Sub(Chance(0.9) ? 5 : Below(20), dims, big, honest || Chance(0.5));
    std::string name = depth == 0 ? std::string("X130_DE_time").substr(0, 1 + Below(12)) : "";
    if (Chance(0.1)) name = Bytes(Below(70));
    out += Sub(Chance(0.9) ? 1 : Below(20), name, big, honest || Chance(0.5));
    uint64_t elements = 1;
    for (uint32_t x : d) elements = std::min<uint64_t>(elements * x, 1u << 20);
    if (d.empty()) elements = 0;
    if (class_id == 1 && depth < 3) {  // cells
      const uint64_t n = std::min<uint64_t>(elements, 3);
      for (uint64_t k = 0; k < n; ++k) {
        std::string child = Chance(0.1) ? std::string() : Matrix(big, depth + 1);
        std::string tag;
        Put32(&tag, Chance(0.9) ? 14 : Below(20), big);
        Put32(&tag, Chance(0.8) ? static_cast<uint32_t>(child.size()) : Size(), big);
        out += tag + child;
      }
    } else if (class_id == 2 && depth < 3) {  // struct
      std::string length;
      const uint32_t field_bytes = Chance(0.7) ? 8 : Size();
      Put32(&length, field_bytes, big);
      out += Sub(5, length, big, honest || Chance(0.5));
      const uint32_t fields = Below(3);
      std::string names;
      for (uint32_t f = 0; f < fields; ++f) names += std::string("f") + char('a' + f) + std::string(6, '\0');
      out += Sub(1, names, big, honest || Chance(0.5));
      for (uint64_t k = 0; k < std::min<uint64_t>(elements, 2) * fields; ++k) {
        std::string child = Matrix(big, depth + 1);
        std::string tag;
        Put32(&tag, 14, big);
        Put32(&tag, Chance(0.85) ? static_cast<uint32_t>(child.size()) : Size(), big);
        out += tag + child;
      }
    } else {
      static const uint32_t kTypes[] = {9, 9, 9, 1, 2, 3, 5, 7, 12, 16, 0, 8, 14, 15, 99};
      const uint32_t type = kTypes[Below(sizeof kTypes / sizeof kTypes[0])];
      const size_t bytes = Chance(0.5) ? std::min<uint64_t>(elements * 8, 4096) : Below(256);
      out += Sub(type, Bytes(bytes), big, honest || Chance(0.5));
      if (Chance(0.2)) out += Sub(9, Bytes(Below(64)), big, honest);
    }
    return out;
  }

  // A sound 1x1 cell or struct around one damaged variable: the damage is a level down.
  std::string Wrapped(bool big) {
    const bool cell = Chance(0.6);
    std::string flags;
    Put32(&flags, cell ? 1 : 2, big);
    Put32(&flags, 0, big);
    std::string out = Sub(6, flags, big);
    std::string dims;
    Put32(&dims, 1, big);
    Put32(&dims, 1, big);
    out += Sub(5, dims, big) + Sub(1, "w", big);
    if (!cell) {
      std::string length;
      Put32(&length, 8, big);
      out += Sub(5, length, big) + Sub(1, std::string("f\0\0\0\0\0\0\0", 8), big);
    }
    const std::string child = Matrix(big, 1, true);
    std::string tag;
    Put32(&tag, 14, big);
    Put32(&tag, static_cast<uint32_t>(child.size()), big);
    return out + tag + child;
  }

  std::string Mat5() {
    const bool big = Chance(0.4);
    std::string out = Mat5Header(big);
    const int elements = 1 + static_cast<int>(Below(3));
    for (int e = 0; e < elements; ++e) {
      const std::string matrix = Chance(0.3) ? Wrapped(big) : Matrix(big, 0);
      const uint32_t kind = Below(10);
      std::string tag;
      if (kind < 6) {  // miMATRIX
        Put32(&tag, 14, big);
        Put32(&tag, Chance(0.7) ? static_cast<uint32_t>(matrix.size()) : Size(), big);
        out += tag + matrix;
      } else if (kind < 9) {  // miCOMPRESSED around an inner miMATRIX whose size may lie
        std::string inner;
        Put32(&inner, Chance(0.9) ? 14 : Below(20), big);
        Put32(&inner, Chance(0.6) ? static_cast<uint32_t>(matrix.size()) : Size(), big);
        inner += matrix;
        uLongf packed_size = compressBound(inner.size());
        std::string packed(packed_size, '\0');
        compress2(reinterpret_cast<Bytef*>(&packed[0]), &packed_size,
                  reinterpret_cast<const Bytef*>(inner.data()), inner.size(), 6);
        packed.resize(packed_size);
        if (Chance(0.2)) packed = Bytes(packed.size());
        Put32(&tag, 15, big);
        Put32(&tag, Chance(0.7) ? static_cast<uint32_t>(packed.size()) : Size(), big);
        out += tag + packed;
      } else {  // another type, or garbage
        Put32(&tag, Below(20), big);
        Put32(&tag, Size(), big);
        out += tag + Bytes(Below(512));
      }
    }
    return MaybeCut(out);
  }

  // A v7.3 header, with or without an HDF5 signature at 512, then garbage.
  std::string Mat73() {
    std::string out = Mat5Header(false);
    out[124] = 0x00;
    out[125] = 0x02;
    out += std::string(512 - 128, '\0');
    if (Chance(0.7)) out += std::string("\x89HDF\r\n\x1a\n", 8);
    out += Chance(0.5) ? std::string(1 + Below(4), '\0') : std::string();
    out += Bytes(Below(4096));
    return out;
  }

 private:
  std::mt19937_64 rng_;
};

std::string SourceDir() {
  const char* env = std::getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && env[0] != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// ---------------------------------------------------------------------------------------------
// .mat

TEST_F(ReaderBudgetTest, HostileMatFilesOfTheFuzzedClass) {
  // The regression inputs first (the four of the fuzz campaign among them).
  int n = 0;
  for (const auto& entry : fs::directory_iterator(SourceDir() + "/tests/fuzz_regressions/fuzz_mat")) {
    const std::string path = Write("regression" + std::to_string(n++) + ".mat",
                                   ReadFile(entry.path().string()));
    const ProbeResult r = Check(entry.path().filename().string(), "--record=" + path);
    EXPECT_EQ(r.exit_code, 1) << entry.path() << ": " << r;
  }
  EXPECT_GE(n, 7);
  Hostile gen(20261217);
  for (int i = 0; i < 100; ++i) {
    const std::string path = Write("l4_" + std::to_string(i) + ".mat", gen.Mat4());
    Check(path, "--record=" + path);
  }
  for (int i = 0; i < 140; ++i) {
    const std::string path = Write("l5_" + std::to_string(i) + ".mat", gen.Mat5());
    Check(path, "--record=" + path);
  }
  for (int i = 0; i < 10; ++i) {
    const std::string path = Write("v73_" + std::to_string(i) + ".mat", gen.Mat73());
    Check(path, "--record=" + path);
  }
  Report(".mat, hostile");
}

// Files that are read, near the 1 MiB limit: a CWRU-style Level 5 file, the same in Level 4 in
// both byte orders, and compressed — the budget covers reading them, not only refusing.
TEST_F(ReaderBudgetTest, RecordsNearOneMebibyteAreReadWithinTheBudget) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> samples(120000);
  for (double& s : samples) s = noise(rng);
  std::string error;
  ASSERT_TRUE(WriteCwruStyleMat(Path("130.mat"), "130", samples, 1797.0, &error)) << error;
  Check("Level 5, 120000 doubles", "--record=" + Path("130.mat"), true);
  for (const bool big : {false, true}) {
    std::string bytes;
    const auto variable = [&](const std::string& name, const std::vector<double>& v) {
      for (uint32_t x : {big ? 1000u : 0u, static_cast<uint32_t>(v.size()), 1u, 0u,
                         static_cast<uint32_t>(name.size() + 1)}) {
        Hostile::Put32(&bytes, x, big);
      }
      bytes += name;
      bytes.push_back('\0');
      for (double d : v) {
        uint64_t u = 0;
        std::memcpy(&u, &d, 8);
        for (int k = 0; k < 8; ++k) bytes.push_back(static_cast<char>((u >> (big ? 56 - 8 * k : 8 * k)) & 0xFF));
      }
    };
    variable("X130_DE_time", samples);
    variable("X130RPM", {1797.0});
    const std::string path = Write(big ? "130_v4_be.mat" : "130_v4_le.mat", bytes);
    Check(path, "--record=" + path, true);
  }
  {
    const std::string path = Path("130_zlib.mat");
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    size_t dims[2] = {samples.size(), 1};
    matvar_t* de = Mat_VarCreate("X130_DE_time", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                                 samples.data(), MAT_F_DONT_COPY_DATA);
    EXPECT_EQ(Mat_VarWrite(mat, de, MAT_COMPRESSION_ZLIB), 0);
    Mat_VarFree(de);
    double rpm = 1797.0;
    size_t one[2] = {1, 1};
    matvar_t* r = Mat_VarCreate("X130RPM", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &rpm, MAT_F_DONT_COPY_DATA);
    EXPECT_EQ(Mat_VarWrite(mat, r, MAT_COMPRESSION_ZLIB), 0);
    Mat_VarFree(r);
    ASSERT_EQ(Mat_Close(mat), 0);
    ASSERT_LT(fs::file_size(path), kMaxInput);
    Check("compressed Level 5", "--record=" + path, true);
  }
  Report(".mat, read");
}

// ---------------------------------------------------------------------------------------------
// CSV and sidecars, YAML configs.

TEST_F(ReaderBudgetTest, HostileCsvFilesAndSidecars) {
  const size_t big = kMaxInput - 4096;
  std::vector<std::pair<std::string, std::string>> csvs = {
      {"one_line", std::string(big, '7')},
      {"one_row_many_columns", "a" + std::string(big / 2, ',') + "\n"},
      {"many_columns", [&] {
         std::string s;
         for (int c = 0; c < 20000; ++c) s += "c" + std::to_string(c) + ",";
         s += "x\n";
         for (int row = 0; row < 20; ++row) s += std::string(20000, ',') + "1\n";
         return s;
       }()},
      {"many_rows", [&] {
         std::string s = "time_s,accel_g\n";
         for (int i = 0; s.size() < big - 64; ++i) s += std::to_string(i / 12000.0) + ",0.25\n";
         return s;
       }()},
      {"short_rows", [&] {
         std::string s = "accel_g\n";
         while (s.size() < big) s += "1\n";
         return s;
       }()},
      {"huge_numbers", [&] {
         std::string s = "accel_g\n";
         while (s.size() < big) s += "1e99999999,-" + std::string(300, '9') + "\n";
         return s;
       }()},
      {"long_field", "accel_g\n" + std::string(big, '1') + "\n"},
      {"quotes", "\"" + std::string(big, '"') + "\n"},
      {"nul_and_cr", std::string(big / 2, '\0') + std::string(big / 2, '\r')},
      {"binary", [&] {
         Hostile gen(3);
         return gen.Bytes(big);
       }()},
  };
  for (const auto& [name, text] : csvs) {
    const std::string path = Write(name + ".csv", text);
    Check(name, "--record=" + path, false, BoundOf(name).first, BoundOf(name).second);
  }
  // Sidecars beside a small valid CSV.
  std::string valid = "time_s,accel_g\n";
  for (int i = 0; i < 2000; ++i) valid += std::to_string(i / 12000.0) + "," + std::to_string(std::sin(i * 0.1)) + "\n";
  const std::vector<std::pair<std::string, std::string>> sidecars = {
      {"deep_flow", std::string(200000, '[')},
      {"deep_block", [] {
         std::string s;
         for (int i = 0; i < 2000; ++i) s += std::string(i, ' ') + "k:\n";
         return s.substr(0, 1000000);
       }()},
      {"aliases", [] {  // "a billion laughs": aliases of aliases
         std::string s = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
         for (int i = 1; i < 30; ++i) {
           s += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
           for (int k = 0; k < 10; ++k) s += "*a" + std::to_string(i - 1) + (k < 9 ? ", " : "");
           s += "]\n";
         }
         return s + "fs_hz: 12000\n";
       }()},
      {"many_keys", [] {
         std::string s;
         for (int i = 0; s.size() < 512 * 1024; ++i) s += "key" + std::to_string(i) + ": 1\n";
         return s;
       }()},
      {"long_value", "fs_hz: " + std::string(1000000, '1') + "\n"},
      {"binary", [] {
         Hostile gen(4);
         return gen.Bytes(100000);
       }()},
  };
  for (const auto& [name, text] : sidecars) {
    const std::string csv = Write("side_" + name + ".csv", valid);
    Write("side_" + name + ".csv.yaml", text);
    Check("sidecar " + name, "--record=" + csv, false, BoundOf("sidecar " + name).first,
          BoundOf("sidecar " + name).second);
  }
  Report("CSV and sidecars");
}

TEST_F(ReaderBudgetTest, HostileYamlConfigs) {
  const std::string bearing = SourceDir() + "/configs/bearings/skf6205.yaml";
  const std::vector<std::pair<std::string, std::string>> configs = {
      {"deep_flow", std::string(200000, '{')},
      {"deep_sequence", std::string(200000, '-') },
      {"deep_block", [] {
         std::string s;
         for (int i = 0; i < 1400; ++i) s += std::string(i, ' ') + "k:\n";
         return s;
       }()},
      {"aliases", [] {
         std::string s = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
         for (int i = 1; i < 30; ++i) {
           s += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
           for (int k = 0; k < 10; ++k) s += "*a" + std::to_string(i - 1) + (k < 9 ? ", " : "");
           s += "]\n";
         }
         return s;
       }()},
      {"alias_as_section", "x: &x {speed_rpm: 1772}\noperating: *x\nbearing: *x\nrig: *x\n"},
      {"many_keys", [] {
         std::string s;
         for (int i = 0; s.size() < 512 * 1024; ++i) s += "key" + std::to_string(i) + ": 1\n";
         return s;
       }()},
      {"long_scalar", "bearing: " + std::string(1000000, 'b') + "\n"},
      {"long_number", "operating:\n  speed_rpm: " + std::string(1000000, '9') + "\n"},
      {"binary", [] {
         Hostile gen(5);
         return gen.Bytes(200000);
       }()},
      {"many_documents", [] {
         std::string s;
         while (s.size() < 512 * 1024) s += "---\na: 1\n";
         return s;
       }()},
  };
  for (const auto& [name, text] : configs) {
    const std::string path = Write(name + ".yaml", text);
    Check("config " + name, "--config=" + path, false, BoundOf("config " + name).first,
          BoundOf("config " + name).second);
    Check("bearing " + name, "--bearing=" + path, false, BoundOf("bearing " + name).first,
          BoundOf("bearing " + name).second);
  }
  Check("the shipped bearing", "--bearing=" + bearing, true);
  Report("YAML");
}

}  // namespace
}  // namespace bearingcal
