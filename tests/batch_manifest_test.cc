// Batch manifests (workflows/batch_manifest.h): every class of mistake is refused with file,
// line, key and fix before any work; shards partition a manifest. The batch runner
// (workflows/batch_runner.h): option errors run nothing, an item that fails is recorded as failed.
// The command line's side (items become the subcommands they name, flag errors, --record) is in
// cli_test; the end-to-end runs (kill, restart, --jobs, shards) are in batch_test.sh.
#include "workflows/batch_runner.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "reports/batch_summary.h"
#include "workflows/batch_manifest.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

::testing::AssertionResult HasText(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "text\n" << text << "\ndoes not contain '" << part << "'";
}

class BatchManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bearingcal_manifest_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& text, const std::string& name = "manifest.yaml") {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // Loads `text`; returns the error ("" on success).
  std::string Error(const std::string& text, BatchManifest* m = nullptr) {
    BatchManifest local;
    std::string error;
    if (LoadBatchManifest(Write(text), m ? m : &local, &error)) return "";
    return error;
  }

  fs::path dir_;
};

TEST_F(BatchManifestTest, GoodManifestWithDefaultsAndRelativePaths) {
  BatchManifest m;
  ASSERT_EQ(Error("defaults:\n"
                  "  kind: calibrate\n"
                  "  config: cal.yaml\n"
                  "items:\n"
                  "  - {name: r130, record: data/130.mat, channel: FE}\n"
                  "  - name: r131\n"
                  "  - {name: d1, kind: diagnose, record: x.mat, bearing: b.yaml, band: '2000:4000', rpm: 1772}\n"
                  "  - {name: s1, kind: simulate, config: run.yaml, duration_s: 2.5}\n",
                  &m),
            "");
  ASSERT_EQ(m.items.size(), 4u);
  EXPECT_EQ(m.items[0].kind, "calibrate");
  EXPECT_EQ(m.items[0].config, (dir_ / "cal.yaml").string());
  EXPECT_EQ(m.items[0].record, (dir_ / "data/130.mat").string());
  EXPECT_EQ(m.items[0].channel, "FE");
  EXPECT_EQ(m.items[1].record, "");
  EXPECT_EQ(m.items[1].config, (dir_ / "cal.yaml").string());
  // The default config does not apply to a diagnose item and is not passed on.
  EXPECT_EQ(m.items[2].config, "");
  EXPECT_EQ(m.items[2].rpm, 1772.0);
  EXPECT_EQ(m.items[3].duration_s, 2.5);
  EXPECT_TRUE(HasText(m.items[2].where, "manifest.yaml:7:"));
}

TEST_F(BatchManifestTest, EnvironmentVariablesInPaths) {
  setenv("BEARINGCAL_TEST_ROOT", "/some/where", 1);
  BatchManifest m;
  ASSERT_EQ(Error("items:\n"
                  "  - name: a\n"
                  "    kind: twin\n"
                  "    config: ${BEARINGCAL_TEST_ROOT}/twin.yaml\n",
                  &m),
            "");
  EXPECT_EQ(m.items[0].config, "/some/where/twin.yaml");
  unsetenv("BEARINGCAL_TEST_ROOT");
  EXPECT_TRUE(HasText(Error("items:\n  - {name: a, kind: twin, config: \"${BEARINGCAL_NOT_SET_X}/t.yaml\"}\n"),
                      "BEARINGCAL_NOT_SET_X"));
}

TEST_F(BatchManifestTest, UnknownKeyGetsDidYouMean) {
  const std::string e = Error("items:\n  - {name: a, kind: twin, confg: t.yaml}\n");
  EXPECT_TRUE(HasText(e, "manifest.yaml:2:"));
  EXPECT_TRUE(HasText(e, "unknown key 'items[0].confg' (did you mean 'config'?)"));
  EXPECT_TRUE(HasText(Error("itemz:\n  - {name: a}\n"), "did you mean 'items'?"));
  EXPECT_TRUE(HasText(Error("defaults: {kindd: twin}\nitems:\n  - {name: a, kind: twin, config: t}\n"),
                      "unknown key 'defaults.kindd' (did you mean 'kind'?)"));
}

TEST_F(BatchManifestTest, WrongTypesAndRanges) {
  EXPECT_TRUE(HasText(Error("items:\n  - {name: s, kind: simulate, config: r.yaml, duration_s: long}\n"),
                      "key 'items[0].duration_s' must be a number (got 'long')"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: s, kind: simulate, config: r.yaml, duration_s: -1}\n"),
                      "items[0].duration_s' = -1 is unphysical"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: d, kind: diagnose, record: x, bearing: b, channel: DF}\n"),
                      "items[0].channel"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: d, kind: calibrat, config: c}\n"),
                      "did you mean 'calibrate'?"));
  EXPECT_TRUE(HasText(Error("items: 3\n"), "items"));
}

TEST_F(BatchManifestTest, MissingFields) {
  EXPECT_TRUE(HasText(Error("defaults: {kind: twin}\n"), "missing required key 'items'"));
  EXPECT_TRUE(HasText(Error("items: []\n"), "'items' is empty"));
  EXPECT_TRUE(HasText(Error("items:\n  - {kind: twin, config: t.yaml}\n"),
                      "missing required key 'items[0].name'"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: a, config: t.yaml}\n"),
                      "items[0].kind is missing (calibrate, twin, simulate or diagnose; or set "
                      "defaults.kind)"));
  const std::string e = Error("items:\n  - {name: a, kind: diagnose, record: x.mat}\n");
  EXPECT_TRUE(HasText(e, "manifest.yaml:2:"));
  EXPECT_TRUE(HasText(e, "items[0].bearing is required for a diagnose item"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: a, kind: calibrate}\n"),
                      "items[0].config is required for a calibrate item"));
}

TEST_F(BatchManifestTest, KeysThatDoNotApplyToTheKind) {
  const std::string e = Error("items:\n  - {name: a, kind: twin, config: t.yaml, record: x.mat}\n");
  EXPECT_TRUE(HasText(e, "manifest.yaml:2:"));
  EXPECT_TRUE(HasText(e, "items[0].record does not apply to a twin item (it takes config)"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: a, kind: simulate, config: r, rpm: 100}\n"),
                      "items[0].rpm does not apply to a simulate item"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: a, kind: calibrate, config: c, channel: FE}\n"),
                      "items[0].channel applies to a calibrate item only with its 'record'"));
}

TEST_F(BatchManifestTest, NamesMustBeFolderNamesAndUnique) {
  EXPECT_TRUE(HasText(Error("items:\n  - {name: ../up, kind: twin, config: t}\n"),
                      "items[0].name = '../up' is not a folder name"));
  EXPECT_TRUE(HasText(Error("items:\n  - {name: .hidden, kind: twin, config: t}\n"),
                      "is not a folder name"));
  const std::string e = Error("items:\n  - {name: a, kind: twin, config: t}\n"
                              "  - {name: a, kind: twin, config: u}\n");
  EXPECT_TRUE(HasText(e, "manifest.yaml:3:"));
  EXPECT_TRUE(HasText(e, "items[1].name = 'a' is used by an earlier item"));
}

TEST_F(BatchManifestTest, EveryProblemAtOnce) {
  const std::string e = Error("items:\n"
                              "  - {name: a, kind: twin}\n"
                              "  - {name: b, kind: twin, config: t, colour: red}\n");
  EXPECT_TRUE(HasText(e, "items[0].config is required"));
  EXPECT_TRUE(HasText(e, "unknown key 'items[1].colour'"));
}

TEST_F(BatchManifestTest, SyntaxErrorNamesTheLine) {
  // An unquoted ${...} inside a flow map is a YAML error; the message says where.
  EXPECT_TRUE(HasText(Error("items:\n  - {name: a, kind: twin, config: ${X}/t.yaml}\n"),
                      "manifest.yaml:2:"));
}

TEST(ShardTest, ParseShard) {
  int i = 0, n = 0;
  std::string error;
  ASSERT_TRUE(ParseShard("", &i, &n, &error));
  EXPECT_EQ(i, 1);
  EXPECT_EQ(n, 1);
  ASSERT_TRUE(ParseShard("3/8", &i, &n, &error));
  EXPECT_EQ(i, 3);
  EXPECT_EQ(n, 8);
  for (const char* bad : {"0/2", "3/2", "1/0", "a/b", "1/2x", "2", "-1/2"}) {
    EXPECT_FALSE(ParseShard(bad, &i, &n, &error)) << bad;
    EXPECT_TRUE(HasText(error, "must be I/N")) << bad;
  }
}

TEST(ShardTest, ShardsPartitionTheManifest) {
  for (size_t items : {0u, 1u, 5u, 17u}) {
    for (int count : {1, 2, 3, 7}) {
      std::vector<size_t> all;
      for (int s = 1; s <= count; ++s) {
        const std::vector<size_t> part = ShardItems(items, s, count);
        // Balanced: sizes differ by at most one.
        EXPECT_LE(part.size(), (items + count - 1) / count);
        EXPECT_GE(part.size(), items / count);
        all.insert(all.end(), part.begin(), part.end());
      }
      std::sort(all.begin(), all.end());
      std::vector<size_t> expected(items);
      for (size_t k = 0; k < items; ++k) expected[k] = k;
      EXPECT_EQ(all, expected) << items << " items, " << count << " shards";
    }
  }
  EXPECT_EQ(ShardItems(5, 2, 2), (std::vector<size_t>{1, 3}));
}

// The runner's options: items run as `command`, with {OUT} for the item's folder.
BatchRunOptions Options(const std::string& manifest, const std::string& out_dir,
                        const std::string& executable) {
  BatchRunOptions o;
  std::string error;
  EXPECT_TRUE(LoadBatchManifest(manifest, &o.manifest, &error)) << error;
  o.out_dir = out_dir;
  o.tool_version = "test";
  o.command = [executable](const BatchItem& item) {
    return std::vector<std::string>{executable, item.kind, "--out_dir={OUT}"};
  };
  return o;
}

TEST_F(BatchManifestTest, BatchOptionErrorsRunNothing) {
  const std::string manifest = Write("items:\n  - {name: a, kind: twin, config: t.yaml}\n");
  BatchRunOptions o = Options(manifest, (dir_ / "out").string(), "/bin/true");
  o.jobs = 0;
  BatchRunResult r = RunBatch(o);
  EXPECT_EQ(r.outcome, BatchRunResult::Outcome::kBadInput);
  EXPECT_TRUE(HasText(r.error, "option jobs=0 must lie in [1, 256]"));
  o.jobs = 257;
  EXPECT_EQ(RunBatch(o).outcome, BatchRunResult::Outcome::kBadInput);
  o.jobs = 1;
  o.shard = 3;
  o.shards = 2;
  r = RunBatch(o);
  EXPECT_EQ(r.outcome, BatchRunResult::Outcome::kBadInput);
  EXPECT_TRUE(HasText(r.error, "shard 3 of 2 does not exist"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  o.shard = o.shards = 1;
  o.out_dir = (dir_ / "manifest.yaml" / "out").string();  // under a regular file
  r = RunBatch(o);
  EXPECT_EQ(r.outcome, BatchRunResult::Outcome::kWriteFailure);
  EXPECT_TRUE(HasText(r.error, "manifest.yaml/out")) << r.error;
  // A folder in out_dir with an item's name that the batch did not write is not overwritten.
  o.out_dir = (dir_ / "out").string();
  fs::create_directories(dir_ / "out" / "a");
  std::ofstream(dir_ / "out" / "a" / "mine.txt") << "precious";
  r = RunBatch(o);
  EXPECT_EQ(r.outcome, BatchRunResult::Outcome::kBadInput);
  EXPECT_TRUE(HasText(r.error, "exists but is not a batch item's folder"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "a" / "mine.txt"));
  EXPECT_EQ(r.finished, 0u);
}

TEST_F(BatchManifestTest, ItemThatFailsIsRecordedAsFailed) {
  // /bin/false stands for a subcommand that fails: the item is failed, with its exit code.
  const std::string manifest = Write("items:\n  - {name: a, kind: twin, config: t.yaml}\n"
                                     "  - {name: b, kind: twin, config: u.yaml}\n");
  BatchRunOptions o = Options(manifest, (dir_ / "out").string(), "/bin/false");
  std::vector<std::string> lines;
  o.progress = [&](const std::string& line) { lines.push_back(line); };
  BatchRunResult r = RunBatch(o);
  EXPECT_EQ(r.outcome, BatchRunResult::Outcome::kRan) << r.error;
  EXPECT_EQ(r.shard_items, (std::vector<size_t>{0, 1}));
  EXPECT_EQ(r.to_run, 2u);
  EXPECT_EQ(r.finished, 2u);
  EXPECT_EQ(r.failed, 2u);
  EXPECT_EQ(r.skipped, 0u);
  ASSERT_EQ(lines.size(), 3u);  // the plan and one line per item
  EXPECT_EQ(lines[0], "2 items, 0 already done, 2 to run, 1 at a time");
  EXPECT_TRUE(HasText(lines[1], "[1/2] a failed in "));
  EXPECT_TRUE(HasText(lines[2], "[2/2] b failed in "));
  BatchManifest m;
  std::string error;
  ASSERT_TRUE(LoadBatchManifest(manifest, &m, &error));
  for (const BatchItem& item : m.items) {
    const SummaryRow row = ReadRow(item, r.out_dir);
    EXPECT_EQ(row.status, "failed") << item.name;
    EXPECT_EQ(row.exit_code, "1") << item.name;
  }
  EXPECT_TRUE(fs::is_empty(dir_ / "out" / ".staging") ||
              fs::exists(dir_ / "out" / ".staging" / "lock"));
  // Failed items are redone; items that ended ok are skipped when run again.
  o.command = [](const BatchItem& item) {
    return std::vector<std::string>{"/bin/true", item.kind};
  };
  r = RunBatch(o);
  EXPECT_EQ(r.finished, 2u);
  EXPECT_EQ(r.failed, 0u);
  EXPECT_EQ(ReadRow(m.items[0], r.out_dir).status, "ok");
  r = RunBatch(o);
  EXPECT_EQ(r.skipped, 2u);
  EXPECT_EQ(r.finished, 0u);
  // An exit code the caller calls not converged; a changed command redoes the item.
  o.command = [](const BatchItem& item) {
    return std::vector<std::string>{"/bin/false", item.kind, "changed"};
  };
  o.status_of = [](int code) { return code == 1 ? "not_converged" : "failed"; };
  r = RunBatch(o);
  EXPECT_EQ(r.finished, 2u);
  EXPECT_EQ(ReadRow(m.items[1], r.out_dir).status, "not_converged");
}

TEST_F(BatchManifestTest, ShardsRunTheirOwnItems) {
  const std::string manifest = Write(
      "items:\n  - {name: a, kind: twin, config: t.yaml}\n  - {name: b, kind: twin, config: t.yaml}\n"
      "  - {name: c, kind: twin, config: t.yaml}\n");
  BatchRunOptions o = Options(manifest, (dir_ / "out").string(), "/bin/true");
  o.shard = 2;
  o.shards = 2;
  const BatchRunResult r = RunBatch(o);
  EXPECT_EQ(r.shard_items, (std::vector<size_t>{1}));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "b" / "item.json"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "a"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "c"));
}

// Launch arguments reach the item's process but neither its fingerprint nor item.json's
// command: a batch resumed with another share of threads redoes nothing.
TEST_F(BatchManifestTest, LaunchArgumentsRunButAreNotFingerprinted) {
  const std::string manifest = Write("items:\n  - {name: a, kind: twin, config: t.yaml}\n");
  BatchRunOptions o = Options(manifest, (dir_ / "out").string(), "/bin/sh");
  o.command = [](const BatchItem&) {
    return std::vector<std::string>{"/bin/sh", "-c", "echo \"$@\" > {OUT}/argv.txt", "sh",
                                    "twin"};
  };
  o.launch_arguments = [](const BatchItem&) { return std::vector<std::string>{"--threads=1"}; };
  BatchRunResult r = RunBatch(o);
  ASSERT_EQ(r.finished, 1u) << r.error;
  EXPECT_EQ(r.failed, 0u);
  std::ifstream argv_file(dir_ / "out" / "a" / "argv.txt");
  std::string argv_line;
  std::getline(argv_file, argv_line);
  EXPECT_EQ(argv_line, "twin --threads=1");
  std::ifstream status_file(dir_ / "out" / "a" / "item.json");
  const std::string status((std::istreambuf_iterator<char>(status_file)),
                           std::istreambuf_iterator<char>());
  EXPECT_FALSE(HasText(status, "--threads")) << status;
  o.launch_arguments = [](const BatchItem&) { return std::vector<std::string>{"--threads=2"}; };
  r = RunBatch(o);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_EQ(r.finished, 0u);
}

}  // namespace
}  // namespace bearingcal
