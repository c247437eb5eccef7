// Batch manifests (app/batch.h): every class of mistake is refused with file, line, key and fix
// before any work; shards partition a manifest; items become the subcommands they name; batch
// argument errors. The end-to-end runs (kill, restart, --jobs, shards) are in batch_test.sh.
#include "app/batch.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/calibrate_command.h"
#include "app/commands.h"
#include "gtest/gtest.h"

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

TEST(ItemCommandTest, EachKindBecomesItsSubcommand) {
  BatchItem c;
  c.kind = "calibrate";
  c.config = "/c.yaml";
  c.record = "/r.mat";
  c.channel = "FE";
  EXPECT_EQ(ItemCommand(c, "/bin/bc"),
            (std::vector<std::string>{"/bin/bc", "calibrate", "--config=/c.yaml", "--record=/r.mat",
                                      "--channel=FE", "--out_dir={OUT}", "--quiet"}));
  BatchItem s;
  s.kind = "simulate";
  s.config = "/r.yaml";
  s.duration_s = 0.1;
  EXPECT_EQ(ItemCommand(s, "bc"),
            (std::vector<std::string>{"bc", "simulate", "--config=/r.yaml",
                                      "--duration_s=0.10000000000000001", "--out={OUT}/signal.mat",
                                      "--json={OUT}/simulation.json"}));
  BatchItem d;
  d.kind = "diagnose";
  d.record = "/x.mat";
  d.bearing = "/b.yaml";
  d.band = "1000:3000";
  EXPECT_EQ(ItemCommand(d, "bc"),
            (std::vector<std::string>{"bc", "diagnose", "--record=/x.mat", "--bearing=/b.yaml",
                                      "--band=1000:3000", "--json={OUT}/diagnosis.json",
                                      "--plot={OUT}/ses.svg"}));
}

TEST_F(BatchManifestTest, BatchArgumentErrorsRunNothing) {
  const std::string manifest = Write("items:\n  - {name: a, kind: twin, config: t.yaml}\n");
  std::ostringstream out, err;
  BatchArgs args;
  args.manifest = manifest;
  args.out_dir = (dir_ / "out").string();
  args.executable = "/bin/true";
  args.jobs = 0;
  EXPECT_EQ(RunBatch(args, out, err), kExitBadInput);
  EXPECT_TRUE(HasText(err.str(), "--jobs=0 must lie in [1, 256]"));
  args.jobs = 1;
  args.executable = (dir_ / "no-such-binary").string();
  EXPECT_EQ(RunBatch(args, out, err), kExitBadInput);
  EXPECT_TRUE(HasText(err.str(), "is not an executable"));
  args.executable = "/bin/true";
  args.manifest = (dir_ / "missing.yaml").string();
  EXPECT_EQ(RunBatch(args, out, err), kExitBadInput);
  EXPECT_TRUE(HasText(err.str(), "missing.yaml"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // A folder in out_dir with an item's name that the batch did not write is not overwritten.
  args.manifest = manifest;
  fs::create_directories(dir_ / "out" / "a");
  std::ofstream(dir_ / "out" / "a" / "mine.txt") << "precious";
  EXPECT_EQ(RunBatch(args, out, err), kExitBadInput);
  EXPECT_TRUE(HasText(err.str(), "exists but is not a batch item's folder"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "a" / "mine.txt"));
}

TEST_F(BatchManifestTest, ItemThatCannotStartIsRecordedAsFailed) {
  // /bin/false stands for a subcommand that fails: the item is failed, with its exit code, and
  // the batch says some items failed.
  const std::string manifest = Write("items:\n  - {name: a, kind: twin, config: t.yaml}\n"
                                     "  - {name: b, kind: twin, config: u.yaml}\n");
  std::ostringstream out, err;
  BatchArgs args;
  args.manifest = manifest;
  args.out_dir = (dir_ / "out").string();
  args.executable = "/bin/false";
  args.quiet = true;
  EXPECT_EQ(RunBatch(args, out, err), kExitItemsFailed);
  EXPECT_EQ(err.str(), "");
  std::ifstream csv(dir_ / "out" / "summary.csv");
  std::string header, a, b;
  std::getline(csv, header);
  std::getline(csv, a);
  std::getline(csv, b);
  EXPECT_TRUE(HasText(a, "a,twin,failed,1,"));
  EXPECT_TRUE(HasText(b, "b,twin,failed,1,"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "a" / "item.json"));
  EXPECT_TRUE(fs::is_empty(dir_ / "out" / ".staging") ||
              fs::exists(dir_ / "out" / ".staging" / "lock"));
}

TEST_F(BatchManifestTest, CalibrateRecordOverride) {
  // What a calibrate item with `record:` runs: the config's records replaced by that file.
  const char* src = std::getenv("BEARINGCAL_SOURCE_DIR");
  const std::string config =
      std::string(src != nullptr && *src ? src : BEARINGCAL_SOURCE_DIR) +
      "/configs/calibrations/calibrate_131.yaml";
  std::ostringstream out, err;
  CalibrateArgs args{config, (dir_ / "out").string(), true, (dir_ / "no.mat").string(), "FE"};
  EXPECT_EQ(RunCalibrate(args, out, err), kExitBadInput);
  EXPECT_TRUE(HasText(err.str(), "no.mat"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "report.json"));
  args.record.clear();
  EXPECT_EQ(RunCalibrate(args, out, err), kExitBadInput);
  EXPECT_TRUE(HasText(err.str(), "--channel applies only with --record=FILE"));
}

}  // namespace
}  // namespace bearingcal
