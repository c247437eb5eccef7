// The batch runner: many calibrations, twins, simulations or diagnoses from one manifest
// (workflows/batch_manifest.h, docs/configs.md), each into its own folder, N at a time,
// resumable, shardable for cluster job arrays (docs/cluster.md). `bearingcal batch` is its front
// end (app/batch_command.cc), which also says what command each item runs.
//
// Each item runs as its own process (the command the caller gives for it), with stdout and stderr
// kept in the item's folder. Layout of out_dir:
//   <name>/item.json        status (ok | not_converged | inadequate | failed), exit code, error,
//                           wall time,
//                           the command, the fingerprint of the item; beside it the
//                           item's outputs (report.json/md/html; signal.mat and simulation.json;
//                           diagnosis.json and ses.svg) and stdout.txt, stderr.txt
//   .staging/               work in progress; never read as a result
// (summary.csv and summary.md are the front end's, reports/batch_summary.h.) An item is worked on
// in .staging/<name>/ and renamed to <name>/ only when it has ended, so an item folder is always
// complete. Started again, a batch skips every item whose folder holds an item.json with status
// ok, not_converged or inadequate and the same fingerprint (sha256 of the tool version, the
// command and the text of the item's config file); failed items and items whose entry or config
// file changed are redone. A changed file that the config refers to (a run config, a record) does not change the
// fingerprint: delete the item's folder to redo it.
//
// Reproducible: each item is an independent process whose numbers depend on its config, data and
// seeds only, so `jobs` changes the wall time and nothing else. Sharding: item i (0-based,
// manifest order) belongs to shard (i mod N) + 1 of N.
//
// Signals (when handle_signals): SIGTERM, SIGINT or SIGHUP stop the batch: running items are sent
// SIGTERM, waited for and their staging folders removed; the result says which signal.
#ifndef BEARINGCAL_WORKFLOWS_BATCH_RUNNER_H_
#define BEARINGCAL_WORKFLOWS_BATCH_RUNNER_H_

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "workflows/batch_manifest.h"

namespace bearingcal {

// The process an item runs: argv, with "{OUT}" standing for the item's working folder. argv[0]
// is the executable (left out of the fingerprint, so that a moved build redoes nothing).
using BatchItemCommand = std::function<std::vector<std::string>(const BatchItem&)>;

// The status of an item whose process exited with `exit_code`: "ok", "not_converged",
// "inadequate" or "failed".
using BatchItemStatusOf = std::function<std::string(int exit_code)>;

struct BatchRunOptions {
  BatchManifest manifest;   // loaded (LoadBatchManifest)
  std::string out_dir;
  int jobs = 1;             // items at a time, [1, 256]
  int shard = 1, shards = 1;  // this shard, 1-based, of `shards` (ParseShard)
  std::string tool_version;   // part of each item's fingerprint
  BatchItemCommand command;
  // Arguments appended to an item's command when it is started (null: none), left out of its
  // fingerprint and of item.json's command: how an item runs, not what it computes (e.g. the
  // threads it may use, which change no number).
  BatchItemCommand launch_arguments;
  BatchItemStatusOf status_of;  // null: 0 is ok, anything else failed
  // Lines of progress (what is to do, each item as it ends with the time left); null: none.
  std::function<void(const std::string&)> progress;
  // A problem that does not stop the batch (an item's folder that cannot be published); null:
  // none. Counted in BatchRunResult::write_failures either way.
  std::function<void(const std::string&)> warning;
  bool handle_signals = true;  // SIGTERM, SIGINT and SIGHUP stop the batch cleanly
};

struct BatchRunResult {
  enum class Outcome {
    kRan,          // every item of the shard ran or was done before (see the counts)
    kBadInput,     // nothing run: bad options, or a folder in out_dir that is not an item's
    kWriteFailure, // nothing run: out_dir or its staging folder cannot be written
    kStopped,      // stopped by `stop_signal`; the items that ended are in their folders
  };
  Outcome outcome = Outcome::kRan;
  std::string error;                // kBadInput, kWriteFailure
  std::vector<size_t> shard_items;  // indices into the manifest, in order
  size_t skipped = 0;               // done before, with the same fingerprint
  size_t to_run = 0, finished = 0, failed = 0;  // failed: not ok (not converged included)
  size_t stopped_running = 0;       // items running when the signal came, stopped
  int write_failures = 0;
  int stop_signal = 0;
  double elapsed_s = 0;
  std::string out_dir;              // absolute
};

// Runs the items of the options' shard that are not done yet. The manifest must be loaded and
// the executable of `command` runnable (an item that cannot start is recorded as failed).
BatchRunResult RunBatch(const BatchRunOptions& options);

// "12 s", "3 min 05 s", "2 h 07 min": a wall time for progress lines.
std::string BatchDuration(double seconds);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_BATCH_RUNNER_H_
