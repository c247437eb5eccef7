#!/usr/bin/env bash
# `bearingcal batch` end to end, on real records and one deliberately broken item:
#   1. killed with SIGTERM while an item runs: exit 143, the running item leaves no folder, the
#      finished ones are complete, and at no moment (a watcher polls every 5 ms) does an item
#      folder lack its item.json or hold a JSON file that does not parse;
#   2. started again: the finished items are not redone (their item.json is byte- and
#      inode-identical), the rest run, the broken item is reported with its file and key, the
#      summary lists every item, the exit code is 6 (an item failed);
#   3. --jobs=2 gives the same summary as --jobs=1 (wall_s aside) and the same fitted numbers;
#   4. shards 1/2 and 2/2 into one folder (by scripts/slurm/batch_array.sbatch, as a Slurm array
#      would run it), merged by `bearingcal summary`, equal the whole.
# Usage: batch_test.sh BEARINGCAL_EXE SOURCE_DIR DATA_DIR
set -euo pipefail
exe="$1"
src="$2"
data="$3"
py=/usr/bin/python3
work="$(mktemp -d)"
watcher=""
trap '[[ -n "$watcher" ]] && kill "$watcher" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "batch_test: FAIL: $*" >&2; exit 1; }
export BEARINGCAL_DATA_DIR="$data"

# A broken calibration config: a misspelt key.
cat > "$work/broken.yaml" <<YAML
model: $src/configs/runs/cwru_131_outer_007.yaml
records:
  - path: $data/131.mat
calibration:
  famly: bpfo
  parameters:
    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.5}
YAML
# A small twin (a few seconds): the item that is running when the batch is killed.
cat > "$work/twin.yaml" <<YAML
model: $src/configs/runs/cwru_131_outer_007.yaml
calibration:
  segment_s: 0.5
  starts: 2
  start_iterations: 2
  refine: 1
  max_iterations: 8
  threads: 2
  parameters:
    - {name: resonator_frequency_hz, lower: 2000, upper: 4500}
    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.3}
twin:
  duration_s: 3
  noise_rms_fraction: 0.2
  seed: 3
  start_offset: 0.2
  truth: {resonator_frequency_hz: 3000, resonator_damping_ratio: 0.05}
YAML
cat > "$work/manifest.yaml" <<YAML
defaults:
  bearing: $src/configs/bearings/skf6205.yaml
items:
  - name: d130
    kind: diagnose
    record: \${BEARINGCAL_DATA_DIR}/130.mat
  - {name: broken, kind: calibrate, config: broken.yaml}
  - {name: twin1, kind: twin, config: twin.yaml}
  - {name: sim131, kind: simulate, config: $src/configs/runs/cwru_131_outer_007.yaml, duration_s: 0.5}
  - name: d131
    kind: diagnose
    record: \${BEARINGCAL_DATA_DIR}/131.mat
YAML
"$exe" check --config="$work/manifest.yaml" >/dev/null || fail "check refuses the manifest"

# The watcher: every 5 ms, every item folder must hold item.json, and every .json must parse.
out="$work/run1"
mkdir -p "$out"
"$py" - "$out" "$work/watch.log" <<'PY' &
import json, os, sys, time
out, log = sys.argv[1], sys.argv[2]
bad = []
end = time.time() + 120
while time.time() < end and not os.path.exists(out + "/.stop-watching"):
    for name in os.listdir(out):
        d = os.path.join(out, name)
        if name.startswith(".") or not os.path.isdir(d):
            continue
        try:
            files = os.listdir(d)
        except FileNotFoundError:
            continue  # replaced by a rename between listdir and here
        if "item.json" not in files:
            bad.append(f"{name}: folder without item.json: {files}")
        for f in files:
            if f.endswith(".json"):
                try:
                    json.load(open(os.path.join(d, f)))
                except FileNotFoundError:
                    pass
                except Exception as e:
                    bad.append(f"{name}/{f}: {e}")
    for f in ("summary.csv", "summary.md"):
        p = os.path.join(out, f)
        if os.path.exists(p):
            try:
                text = open(p).read()
            except FileNotFoundError:
                continue
            if not text.endswith("\n"):
                bad.append(f"{f} does not end in a newline (half-written?)")
    time.sleep(0.005)
open(log, "w").write("\n".join(bad))
PY
watcher=$!

# 1. Kill while twin1 runs.
"$exe" batch --manifest="$work/manifest.yaml" --out_dir="$out" --jobs=1 2>"$work/run1.err" &
batch=$!
for _ in $(seq 1 600); do
  [[ -d "$out/.staging/twin1" && -d "$out/broken" ]] && break
  sleep 0.02
done
[[ -d "$out/.staging/twin1" ]] || fail "twin1 never started"
sleep 0.5
kill -TERM "$batch"
set +e
wait "$batch"
rc=$?
set -e
[[ $rc -eq 143 ]] || fail "a batch stopped by SIGTERM exits $rc, not 143: $(cat "$work/run1.err")"
grep -q "stopped by signal 15" "$work/run1.err" || fail "no stop message: $(cat "$work/run1.err")"
[[ -d "$out/d130" && -d "$out/broken" ]] || fail "finished items missing after the kill"
[[ ! -e "$out/twin1" ]] || fail "the killed item left a folder"
[[ ! -e "$out/.staging/twin1" ]] || fail "the killed item left its staging folder"
[[ ! -e "$out/sim131" ]] || fail "an item after the kill ran"
grep -q "^twin1,twin,pending" "$out/summary.csv" || fail "the interrupted summary does not list twin1 as pending"
stat -c '%i %Y' "$out/d130/item.json" > "$work/d130.before"
cp "$out/d130/item.json" "$work/d130.json"

# 2. Start again.
set +e
"$exe" batch --manifest="$work/manifest.yaml" --out_dir="$out" --jobs=1 >"$work/run2.out" 2>"$work/run2.err"
rc=$?
set -e
touch "$out/.stop-watching"
wait "$watcher"
watcher=""
[[ $rc -eq 6 ]] || fail "a batch with a broken item exits $rc, not 6: $(cat "$work/run2.err")"
grep -q "5 items, 1 already done" "$work/run2.err" || fail "the restart did not skip d130: $(cat "$work/run2.err")"
cmp -s "$work/d130.json" "$out/d130/item.json" || fail "d130 was redone"
[[ "$(stat -c '%i %Y' "$out/d130/item.json")" == "$(cat "$work/d130.before")" ]] || fail "d130/item.json was rewritten"
[[ -s "$work/watch.log" ]] && fail "half-written state seen: $(cat "$work/watch.log")"
"$py" - "$out" <<'PY' || fail "summary or items wrong"
import csv, json, sys
out = sys.argv[1]
rows = {r["item"]: r for r in csv.DictReader(open(out + "/summary.csv"))}
assert list(rows) == ["d130", "broken", "twin1", "sim131", "d131"], list(rows)
for name in ("d130", "twin1", "sim131", "d131"):
    assert rows[name]["status"] == "ok", (name, rows[name])
b = rows["broken"]
assert b["status"] == "failed" and b["exit_code"] == "2", b
assert "broken.yaml:5:3" in b["error"] and "famly" in b["error"] and "did you mean 'family'" in b["error"], b
assert rows["d130"]["result"].startswith("outer_race"), rows["d130"]
f = float(rows["twin1"]["resonator_frequency_hz"])
assert abs(f - 3000) < 60, f
assert float(rows["twin1"]["resonator_frequency_hz_ci95_low"]) < f < float(rows["twin1"]["resonator_frequency_hz_ci95_high"])
assert float(rows["twin1"]["gap_after_db"]) < float(rows["twin1"]["gap_before_db"]), rows["twin1"]
md = open(out + "/summary.md").read()
assert "5 items: 4 ok, 1 failed" in md, md
assert "**broken** (failed, exit 2)" in md, md
item = json.load(open(out + "/broken/item.json"))
assert item["status"] == "failed" and item["fingerprint"], item
PY

strip() { "$py" -c '
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
w = rows[0].index("wall_s")
for r in rows: print(",".join(r[:w] + r[w+1:]))' "$1"; }
fitted() { "$py" -c '
import json, sys
r = json.load(open(sys.argv[1]))
print(json.dumps([(p["name"], p["value"], p["std_error"]) for p in r["parameters"] if p["free"]]))' "$1"; }

# 3. --jobs=2 from scratch: the same summary and the same fitted numbers, bit for bit.
set +e
"$exe" batch --manifest="$work/manifest.yaml" --out_dir="$work/run2" --jobs=2 --quiet >/dev/null 2>"$work/run3.err"
rc=$?
set -e
[[ $rc -eq 6 ]] || fail "--jobs=2 exits $rc: $(cat "$work/run3.err")"
[[ ! -s "$work/run3.err" ]] || fail "--quiet still wrote progress: $(cat "$work/run3.err")"
diff <(strip "$out/summary.csv") <(strip "$work/run2/summary.csv") || fail "--jobs=1 and --jobs=2 summaries differ"
[[ "$(fitted "$out/twin1/report.json")" == "$(fitted "$work/run2/twin1/report.json")" ]] ||
  fail "--jobs=1 and --jobs=2 fitted numbers differ"
# Every JSON output of every item, bit for bit, but for wall times (wall_s, stage_wall_s) and the
# output paths (which name the out_dir): report.json, diagnosis.json, simulation.json.
"$py" - "$out" "$work/run2" <<'PY' || fail "--jobs=1 and --jobs=2 outputs differ"
import json, os, sys
a, b = sys.argv[1], sys.argv[2]
def clean(x):
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()
                if k not in ("wall_s", "output") and not k.endswith("_wall_s")}
    if isinstance(x, list):
        return [clean(v) for v in x]
    return x
n = 0
for item in sorted(os.listdir(a)):
    if item.startswith(".") or not os.path.isdir(os.path.join(a, item)):
        continue
    for f in sorted(os.listdir(os.path.join(a, item))):
        if not f.endswith(".json") or f == "item.json":
            continue
        ja = clean(json.load(open(os.path.join(a, item, f))))
        jb = clean(json.load(open(os.path.join(b, item, f))))
        if json.dumps(ja, sort_keys=True) != json.dumps(jb, sort_keys=True):
            sys.exit(f"{item}/{f} differs between --jobs=1 and --jobs=2")
        n += 1
assert n >= 4, n
print(f"batch_test: {n} JSON outputs identical across --jobs")
PY

# 4. Two shards into one folder, each run by the Slurm array task script of docs/cluster.md as
#    Slurm would run it, merged, equal the whole.
for s in 1 2; do
  SLURM_ARRAY_TASK_ID=$s SLURM_ARRAY_TASK_COUNT=2 MANIFEST="$work/manifest.yaml" OUT="$work/shards" \
    BEARINGCAL="$exe" bash "$src/scripts/slurm/batch_array.sbatch" >/dev/null 2>"$work/shard$s.err" ||
    fail "array task $s failed: $(cat "$work/shard$s.err")"
done
grep -q "shard 1/2 of 5" "$work/shard1.err" || fail "no shard progress line: $(cat "$work/shard1.err")"
[[ -f "$work/shards/summary-shard-1-of-2.csv" && -f "$work/shards/summary-shard-2-of-2.csv" ]] ||
  fail "no shard summaries"
[[ $(($(wc -l < "$work/shards/summary-shard-1-of-2.csv") + $(wc -l < "$work/shards/summary-shard-2-of-2.csv"))) -eq 7 ]] ||
  fail "the shards do not split the 5 items"
"$exe" summary --manifest="$work/manifest.yaml" --out_dir="$work/shards" >/dev/null
diff <(strip "$out/summary.csv") <(strip "$work/shards/summary.csv") || fail "merged shards differ from the whole"
# A bad shard is refused before any work.
if "$exe" batch --manifest="$work/manifest.yaml" --out_dir="$work/bad" --shard=3/2 2>"$work/bad.err"; then
  fail "--shard=3/2 accepted"
fi
grep -q -- "--shard='3/2' must be I/N" "$work/bad.err" || fail "bad shard message (in flag words): $(cat "$work/bad.err")"
[[ ! -e "$work/bad" ]] || fail "a refused batch created its out_dir"
echo "batch_test: ok"
