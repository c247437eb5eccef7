// `bearingcal batch`: the batch runner (workflows/batch_runner.h, which documents the layout,
// resuming, fingerprints and signals) over a manifest (workflows/batch_manifest.h), with each item
// run as this executable's matching subcommand; and `bearingcal summary`, which rebuilds the
// summary across items (e.g. after the shards of a job array have run). docs/cluster.md shows a
// Slurm array; docs/configs.md describes the manifest:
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
// Each item runs this executable's subcommand (ItemCommand), its stdout and stderr kept in the
// item's folder. out_dir also gets summary.csv and summary.md (summary-shard-I-of-N.* when
// sharded, reports/batch_summary.h); the summaries hold the same bytes for any --jobs except the
// wall_s column.
//
// Exit codes: 0 every item ok; 2 bad manifest or arguments (nothing run); 4 out_dir cannot be
// written; 6 the batch ran but some item failed or did not converge (see the summary); 128 + s
// when stopped by signal s.
#ifndef BEARINGCAL_APP_BATCH_COMMAND_H_
#define BEARINGCAL_APP_BATCH_COMMAND_H_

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
  // Threads of each calibrate or twin item, [0, 256]; 0: each config's calibration.threads.
  int threads = 0;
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

#endif  // BEARINGCAL_APP_BATCH_COMMAND_H_
