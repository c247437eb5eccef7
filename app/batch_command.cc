#include "app/batch_command.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "app/calibrate_command.h"
#include "app/commands.h"
#include "data/file_util.h"
#include "reports/batch_summary.h"
#include "workflows/batch_runner.h"

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {

namespace fs = std::filesystem;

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
  BatchRunOptions options;
  options.out_dir = args.out_dir;
  options.jobs = args.jobs;
  options.tool_version = BEARINGCAL_VERSION;
  std::string error;
  if (!ParseShard(args.shard, &options.shard, &options.shards, &error)) {
    return Fail(err, kExitBadInput, "batch: " + error);
  }
  if (args.jobs < 1 || args.jobs > 256) {
    return Fail(err, kExitBadInput, "batch: --jobs=" + std::to_string(args.jobs) +
                                        " must lie in [1, 256]");
  }
  if (args.threads < 0 || args.threads > 256) {
    return Fail(err, kExitBadInput, "batch: --threads=" + std::to_string(args.threads) +
                                        " must lie in [1, 256] (or 0: each config's "
                                        "calibration.threads)");
  }
  if (!LoadBatchManifest(args.manifest, &options.manifest, &error)) {
    return Fail(err, kExitBadInput, error);
  }
  if (access(args.executable.c_str(), X_OK) != 0) {
    return Fail(err, kExitBadInput, "batch: cannot run the items: '" + args.executable +
                                        "' is not an executable");
  }
  options.command = [&](const BatchItem& item) { return ItemCommand(item, args.executable); };
  // Each item's threads: the config's calibration.threads unless --threads says otherwise. On the
  // 2-core machine, 8 calibrations at --jobs=2 ran in 31.6 s on 2 threads each and in 33.7 s on 1
  // (BM_Batch8): a fit's second thread fills what the other job leaves, so no share is imposed.
  const int item_threads = args.threads;
  if (item_threads > 0) {
    options.launch_arguments = [item_threads](const BatchItem& item) {
      std::vector<std::string> a;
      if (item.kind == "calibrate" || item.kind == "twin") {
        a.push_back("--threads=" + std::to_string(item_threads));
      }
      return a;
    };
  }
  options.status_of = [](int code) {
    return code == kExitOk             ? "ok"
           : code == kExitNotConverged ? "not_converged"
           : code == kExitInadequate   ? "inadequate"
                                       : "failed";
  };
  if (!args.quiet) options.progress = [&](const std::string& line) { err << "batch: " << line << "\n"; };
  options.warning = [&](const std::string& problem) { Fail(err, kExitWriteFailure, "batch: " + problem); };
  const BatchRunResult r = bearingcal::RunBatch(options);
  using Outcome = BatchRunResult::Outcome;
  if (r.outcome == Outcome::kBadInput) return Fail(err, kExitBadInput, "batch: " + r.error);
  if (r.outcome == Outcome::kWriteFailure) return Fail(err, kExitWriteFailure, "batch: " + r.error);
  const std::string tag = options.shards == 1 ? ""
                                              : "-shard-" + std::to_string(options.shard) + "-of-" +
                                                    std::to_string(options.shards);
  std::vector<SummaryRow> rows;
  for (size_t i : r.shard_items) rows.push_back(ReadRow(options.manifest.items[i], r.out_dir));
  if (!WriteSummary(rows, args.manifest, r.out_dir, "summary" + tag, &error)) {
    return Fail(err, kExitWriteFailure, "batch: " + error);
  }
  if (r.outcome == Outcome::kStopped) {
    err << "bearingcal: batch: stopped by signal " << r.stop_signal << " after " << r.finished
        << " of " << r.to_run << " items (" << BatchDuration(r.elapsed_s) << "); the "
        << r.stopped_running << " running were stopped and left no folder; run the same command "
        << "again to go on\n";
    return 128 + r.stop_signal;
  }
  out << "batch: " << r.shard_items.size() << " items, " << r.skipped << " already done, "
      << r.finished << " run (" << r.failed << " failed or not converged) in "
      << BatchDuration(r.elapsed_s) << "; wrote " << r.out_dir << "/summary" << tag
      << ".csv, summary" << tag << ".md\n";
  if (r.write_failures > 0) return kExitWriteFailure;
  const bool all_ok = std::all_of(rows.begin(), rows.end(),
                                  [](const SummaryRow& row) { return row.status == "ok"; });
  return all_ok ? kExitOk : kExitItemsFailed;
}

}  // namespace bearingcal
