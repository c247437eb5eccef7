// `bearingcal batch`: many calibrations, twins, simulations or diagnoses from one manifest, each
// into its own folder, N at a time, resumable, shardable for cluster job arrays; and
// `bearingcal summary`, which rebuilds the summary across items (e.g. after the shards of a job
// array have run). docs/cluster.md shows a Slurm array; docs/configs.md describes the manifest.
//
// A manifest (YAML; paths relative to the manifest, ${VAR} expanded, BEARINGCAL_DATA_DIR defaults
// to the CWRU folder beside the source tree):
//
//   defaults:                          # optional: keys every item gets unless it sets its own
//     kind: calibrate
//     config: ../calibrations/calibrate_131.yaml
//   items:
//     - {name: r130, record: ${BEARINGCAL_DATA_DIR}/130.mat}     # calibrate 131's config on 130
//     - {name: r131}
//     - {name: twin131, kind: twin, config: ../calibrations/twin_131.yaml}
//     - {name: sim131, kind: simulate, config: ../runs/cwru_131_outer_007.yaml, duration_s: 2}
//     - {name: d130, kind: diagnose, record: ${BEARINGCAL_DATA_DIR}/130.mat,
//        bearing: ../bearings/skf6205.yaml}
//
// Item keys: name (required; letters, digits, '.', '_', '-'; unique), kind (calibrate | twin |
// simulate | diagnose), config (calibrate, twin, simulate), record (diagnose; for calibrate it
// replaces the config's records), channel (DE | FE | BA), bearing, band, rpm, fs_hz (diagnose),
// duration_s (simulate).
//
// Each item runs as its own process (this executable, the matching subcommand), with stdout and
// stderr kept in the item's folder. Layout of out_dir:
//   <name>/item.json        status (ok | not_converged | failed), exit code, error, wall time,
//                           the command, the fingerprint of the item; beside it the
//                           subcommand's outputs (report.json/md/html; signal.mat and
//                           simulation.json; diagnosis.json and ses.svg) and stdout.txt, stderr.txt
//   summary.csv, summary.md (summary-shard-I-of-N.* when sharded)
//   .staging/               work in progress; never read as a result
// An item is worked on in .staging/<name>/ and renamed to <name>/ only when it has ended, so an
// item folder is always complete. Started again, a batch skips every item whose folder holds an
// item.json with status ok or not_converged and the same fingerprint (sha256 of the tool
// version, the command and the text of the item's config file); failed items and items whose
// entry or config file changed are redone. A changed file that the config refers to (a run
// config, a record) does not change the fingerprint: delete the item's folder to redo it.
//
// Reproducible: each item is an independent process whose numbers depend on its config, data and
// seeds only, so --jobs changes the wall time and nothing else; the summaries hold the same bytes
// except the wall_s column. Sharding: item i (0-based, manifest order) belongs to shard
// (i mod N) + 1 of --shard=I/N.
//
// Signals: SIGTERM, SIGINT or SIGHUP stop the batch: running items are sent SIGTERM, waited for
// and their staging folders removed; the summary of what ended is written; the exit code is
// 128 + the signal.
//
// Exit codes: 0 every item ok; 2 bad manifest or arguments (nothing run); 4 out_dir cannot be
// written; 6 the batch ran but some item failed or did not converge (see the summary); 128 + s
// when stopped by signal s.
#ifndef BEARINGCAL_APP_BATCH_H_
#define BEARINGCAL_APP_BATCH_H_

#include <ostream>
#include <string>
#include <vector>

#include "workflows/batch_manifest.h"

namespace bearingcal {

inline constexpr int kExitItemsFailed = 6;

// The subcommand an item runs, with "{OUT}" standing for its working folder.
std::vector<std::string> ItemCommand(const BatchItem& item, const std::string& executable);

struct BatchArgs {
  std::string manifest, out_dir;
  int jobs = 1;           // items at a time, [1, 256]
  std::string shard;      // "I/N" or ""
  bool quiet = false;     // no progress on stderr
  std::string executable;  // the bearingcal binary that runs the items
};
int RunBatch(const BatchArgs& args, std::ostream& out, std::ostream& err);

// `bearingcal summary --manifest=FILE --out_dir=DIR`: summary.csv and summary.md over every item
// of the manifest from the folders in DIR (items without a folder are listed as pending).
int RunBatchSummary(const std::string& manifest, const std::string& out_dir, std::ostream& out,
                    std::ostream& err);

}  // namespace bearingcal

#endif  // BEARINGCAL_APP_BATCH_H_
