#!/usr/bin/env bash
# Mutation check (issue 16): applies the plausible one-line bugs of scripts/mutations.txt to the
# core functions one at a time, rebuilds only the test targets each one names, runs them, and
# reports which mutations survive (every test passed). Run by hand; it is not part of CI.
#
#   bash scripts/mutate.sh                  # every mutation of the list
#   bash scripts/mutate.sh ID [ID ...]      # a subset, by id
#   bash scripts/mutate.sh --check          # only check the list: every 'from' occurs exactly
#                                           # once in its file; builds and runs nothing
#   bash scripts/mutate.sh --list           # print the ids, files and tests
#
# It never touches the source tree it is started from. It copies that tree's files as they are
# on disk -- the tracked files, uncommitted changes included, plus untracked files that are not
# ignored (a new test file not yet added) -- into MUTATE_DIR/src (MUTATE_SOURCE=head copies
# `git archive HEAD` instead, the last commit only). Files are copied only when their content
# differs from the scratch copy, so the scratch build stays incremental between runs. It
# configures one Release build in MUTATE_DIR/src/build-mutate once (ccache, benchmarks off),
# builds every listed test target unmutated and runs each target/filter once as a baseline
# (a failing baseline makes its mutations invalid instead of "killed"). Then, per mutation:
# apply it (exact text replacement; FAILS LOUDLY if the text is not found exactly once), build
# the listed targets, run them with --gtest_fail_fast (BEARINGCAL_SOURCE_DIR = the scratch copy,
# BEARINGCAL_DATA_DIR = the shared records), restore the file, next.
#
# Verdicts: killed (a test failed, crashed or timed out), survived (every test passed),
# build-broken (does not compile: invalid, not a kill), invalid (no listed target exists, or
# its baseline fails). Output: a table (id, file, description, tests, verdict, seconds) on stdout
# and in MUTATE_DIR/report.md; logs in MUTATE_DIR/logs/.
# Exit: 0 every mutation killed, 1 some survived, 2 a broken list or setup, 3 none survived but
# some were build-broken or invalid.
#
# Environment:
#   MUTATE_DIR      scratch folder (default /tmp/bearingcal-mutate)
#   MUTATE_JOBS     build parallelism (default 2; the build runs under nice -n 10)
#   MUTATE_LIST     the list (default scripts/mutations.txt next to this script)
#   MUTATE_SOURCE   worktree (default) or head, see above
#   MUTATE_TIMEOUT  seconds per test binary run (default 600; a timeout counts as killed)
#   MUTATE_BASELINE 1 (default) runs the unmutated baseline; 0 skips it
#   BEARINGCAL_DATA_DIR  the CWRU records (default ../shared/data/cwru next to the source root)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mdir="${MUTATE_DIR:-/tmp/bearingcal-mutate}"
jobs="${MUTATE_JOBS:-2}"
list="${MUTATE_LIST:-$root/scripts/mutations.txt}"
source_mode="${MUTATE_SOURCE:-worktree}"
timeout_s="${MUTATE_TIMEOUT:-600}"
baseline="${MUTATE_BASELINE:-1}"
data_dir="${BEARINGCAL_DATA_DIR:-$root/../shared/data/cwru}"
src="$mdir/src"
bd="$src/build-mutate"
logs="$mdir/logs"
helper="$mdir/mutate_helper.py"

die() { echo "mutate: $*" >&2; exit 2; }

mode=run
ids=()
for a in "$@"; do
  case "$a" in
    --check) mode=check ;;
    --list) mode=list ;;
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) die "unknown option $a (see --help)" ;;
    *) ids+=("$a") ;;
  esac
done
[[ -f "$list" ]] || die "no mutation list at $list"
[[ "$source_mode" == worktree || "$source_mode" == head ]] ||
  die "MUTATE_SOURCE=$source_mode: must be worktree or head"
case "$mdir" in
  "$root"|"$root"/*) die "MUTATE_DIR=$mdir lies inside the source tree $root; use a scratch folder" ;;
esac
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || die "MUTATE_JOBS=$jobs: must be a positive integer"
[[ "$timeout_s" =~ ^[1-9][0-9]*$ ]] || die "MUTATE_TIMEOUT=$timeout_s: must be a positive number of seconds"
mkdir -p "$mdir" "$logs"
# One run per scratch folder at a time.
exec 9>"$mdir/lock"
flock -n 9 || die "another mutate.sh is running in $mdir (or set MUTATE_DIR)"

# The list parser, the exact-once replacement and the tree sync, in Python (exact substring
# counting without regex or shell quoting pitfalls).
cat >"$helper" <<'PY'
import os, shutil, subprocess, sys, filecmp

def parse(path):
    recs, cur, errors = [], {}, []
    keys = ("id", "file", "from", "to", "tests", "why")
    def close(lineno):
        if not cur:
            return
        missing = [k for k in keys if k not in cur]
        if missing:
            errors.append("%s:%d: record %r lacks %s" % (path, lineno, cur.get("id", "?"), ", ".join(missing)))
        else:
            recs.append(dict(cur))
        cur.clear()
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for n, line in enumerate(lines, 1):
        line = line.rstrip("\r")
        if line.startswith("#"):
            continue
        if line.strip() == "":
            close(n)
            continue
        key, sep, value = line.partition(": ")
        if not sep or key not in keys:
            errors.append("%s:%d: expected 'key: value' with key one of %s, got %r" % (path, n, "/".join(keys), line))
            continue
        if key in cur:
            errors.append("%s:%d: %s given twice in record %r" % (path, n, key, cur.get("id", "?")))
        cur[key] = value
        cur.setdefault("line", n)
    close(len(lines))
    seen = set()
    for r in recs:
        if r["id"] in seen:
            errors.append("%s:%d: duplicate id %r" % (path, r["line"], r["id"]))
        seen.add(r["id"])
        if any(c in r["id"] for c in " \t/"):
            errors.append("%s:%d: id %r must not hold spaces or '/'" % (path, r["line"], r["id"]))
        for k in ("from", "to"):
            r[k] = r[k].replace("{NL}", "\n")
        if r["from"] == r["to"]:
            errors.append("%s:%d: %s: from and to are the same text" % (path, r["line"], r["id"]))
        if not r["tests"].split():
            errors.append("%s:%d: %s: no tests" % (path, r["line"], r["id"]))
    return recs, errors

def check(path, srcdir, wanted):
    recs, errors = parse(path)
    byid = {r["id"]: r for r in recs}
    for w in wanted:
        if w not in byid:
            errors.append("no mutation with id %r in %s (ids: %s)" % (w, path, ", ".join(byid)))
    for r in recs:
        f = os.path.join(srcdir, r["file"])
        if not os.path.isfile(f):
            errors.append("%s:%d: %s: file %s does not exist" % (path, r["line"], r["id"], r["file"]))
            continue
        with open(f, encoding="utf-8") as h:
            text = h.read()
        n = text.count(r["from"])
        if n != 1:
            errors.append("%s:%d: %s: the 'from' text occurs %d times in %s (must be exactly once): %r"
                          % (path, r["line"], r["id"], n, r["file"], r["from"]))
    if errors:
        for e in errors:
            print("mutate: LIST ERROR: " + e, file=sys.stderr)
        sys.exit(2)
    chosen = [byid[w] for w in wanted] if wanted else recs
    for r in chosen:
        print("\x1f".join([r["id"], r["file"], r["tests"], r["why"]]))

def apply(path, srcdir, mid):
    recs, errors = parse(path)
    r = [x for x in recs if x["id"] == mid][0]
    f = os.path.join(srcdir, r["file"])
    with open(f, encoding="utf-8") as h:
        text = h.read()
    n = text.count(r["from"])
    if n != 1:
        print("mutate: %s: the 'from' text occurs %d times in %s" % (mid, n, r["file"]), file=sys.stderr)
        sys.exit(2)
    with open(f, "w", encoding="utf-8") as h:
        h.write(text.replace(r["from"], r["to"], 1))

def sync(stage, dst):
    # Copy what differs (new mtime, so make rebuilds it), delete what the source no longer has.
    wanted = set()
    for base, dirs, files in os.walk(stage):
        for name in files:
            rel = os.path.relpath(os.path.join(base, name), stage)
            wanted.add(rel)
            s, d = os.path.join(stage, rel), os.path.join(dst, rel)
            if os.path.islink(s):
                continue
            if not os.path.isfile(d) or not filecmp.cmp(s, d, shallow=False):
                os.makedirs(os.path.dirname(d), exist_ok=True)
                shutil.copyfile(s, d)
                shutil.copymode(s, d)
    removed = 0
    for base, dirs, files in os.walk(dst):
        dirs[:] = [x for x in dirs if not (base == dst and x == "build-mutate")]
        for name in files:
            rel = os.path.relpath(os.path.join(base, name), dst)
            if rel not in wanted:
                os.remove(os.path.join(dst, rel))
                removed += 1

cmd = sys.argv[1]
if cmd == "check":
    check(sys.argv[2], sys.argv[3], sys.argv[4:])
elif cmd == "apply":
    apply(sys.argv[2], sys.argv[3], sys.argv[4])
elif cmd == "sync":
    sync(sys.argv[2], sys.argv[3])
PY

# --- The scratch copy ------------------------------------------------------------------------
stage="$mdir/stage"
rm -rf "$stage"
mkdir -p "$stage" "$src"
if [[ "$source_mode" == head ]]; then
  git -C "$root" archive --format=tar HEAD | tar -xf - -C "$stage"
  source_desc="git archive HEAD ($(git -C "$root" rev-parse --short HEAD))"
else
  (cd "$root" && git ls-files -z --cached --others --exclude-standard |
     while IFS= read -r -d '' f; do [[ -e "$f" ]] && printf '%s\0' "$f"; done |
     tar --null -T - -cf -) | tar -xf - -C "$stage"
  source_desc="working tree of $root at $(git -C "$root" rev-parse --short HEAD)"
  dirty=$(git -C "$root" status --porcelain --untracked-files=normal | wc -l)
  [[ "$dirty" -gt 0 ]] && source_desc+=" with $dirty uncommitted or untracked path(s)"
fi
python3 "$helper" sync "$stage" "$src"
rm -rf "$stage"

# Records: id \x1f file \x1f tests \x1f why (the check fails loudly on any rotten pattern).
records=$(python3 "$helper" check "$list" "$src" "${ids[@]}") || exit 2
count=$(printf '%s\n' "$records" | grep -c . || true)
if [[ "$mode" == check ]]; then
  echo "mutate: $list: $count mutation(s), every pattern found exactly once in $source_desc"
  exit 0
fi
if [[ "$mode" == list ]]; then
  printf '%s\n' "$records" | awk -F'\x1f' '{printf "%-28s %-28s %s\n", $1, $2, $3}'
  exit 0
fi
[[ -d "$data_dir" ]] || echo "mutate: warning: BEARINGCAL_DATA_DIR=$data_dir does not exist" >&2
data_dir="$(cd "$data_dir" 2>/dev/null && pwd || echo "$data_dir")"

# --- Configure once, build the targets unmutated -----------------------------------------------
export CCACHE_BASEDIR="$src"
start=$(date +%s)
if [[ ! -f "$bd/CMakeCache.txt" ]]; then
  echo "mutate: configuring $bd"
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  else
    echo "mutate: warning: no ccache; every mutation and every restore recompiles its file" >&2
  fi
  nice -n 10 cmake -S "$src" -B "$bd" -DCMAKE_BUILD_TYPE=Release \
    "${launcher[@]}" -DBEARINGCAL_BUILD_BENCHMARKS=OFF \
    -DBEARINGCAL_FUZZ=OFF >"$logs/configure.log" 2>&1 || {
      tail -30 "$logs/configure.log" >&2; die "configure failed (log: $logs/configure.log)"; }
fi
nice -n 10 cmake --build "$bd" --target help >"$logs/targets.txt" 2>&1 ||
  die "cannot list the build's targets (log: $logs/targets.txt)"
have_target() { grep -qE "^\.\.\. $1( |$)" "$logs/targets.txt"; }

declare -A wanted_targets=()
while IFS=$'\x1f' read -r -u 3 id file tests why; do
  for t in $tests; do wanted_targets["${t%%:*}"]=1; done
done 3<<<"$records"
existing=()
missing=()
for t in "${!wanted_targets[@]}"; do
  if have_target "$t"; then existing+=("$t"); else missing+=("$t"); fi
done
[[ ${#missing[@]} -gt 0 ]] && echo "mutate: warning: no such test target (skipped): ${missing[*]}" >&2
[[ ${#existing[@]} -gt 0 ]] || die "none of the listed test targets exists in $bd"
echo "mutate: building ${#existing[@]} test target(s) unmutated from $source_desc"
if ! nice -n 10 cmake --build "$bd" -j "$jobs" --target "${existing[@]}" >"$logs/build-baseline.log" 2>&1; then
  tail -40 "$logs/build-baseline.log" >&2
  die "the unmutated tree does not build (log: $logs/build-baseline.log)"
fi

# One test run: target[:filter]. Returns 0 pass, 1 fail, 124 timeout.
run_test() {
  local spec="$1" log="$2" name filter args=()
  name="${spec%%:*}"
  filter=""
  [[ "$spec" == *:* ]] && filter="${spec#*:}"
  args=(--gtest_fail_fast)
  [[ -n "$filter" ]] && args+=(--gtest_filter="$filter")
  local rc=0
  (cd "$bd/tests" && BEARINGCAL_SOURCE_DIR="$src" BEARINGCAL_DATA_DIR="$data_dir" \
     nice -n 10 timeout --kill-after=10 "$timeout_s" stdbuf -oL -eL "./$name" "${args[@]}") </dev/null >"$log" 2>&1 || rc=$?
  # A filter that matches nothing passes vacuously: treat it as a broken list entry.
  if [[ $rc -eq 0 ]] && grep -q "^\[  PASSED  \] 0 tests" "$log"; then return 3; fi
  [[ $rc -eq 0 ]] && return 0
  [[ $rc -eq 124 || $rc -eq 137 ]] && return 124
  return 1
}
safe() { printf '%s' "$1" | tr -c 'A-Za-z0-9_.-' '_'; }

declare -A base_ok=() base_s=()
if [[ "$baseline" != 0 ]]; then
  declare -A specs=()
  while IFS=$'\x1f' read -r -u 3 id file tests why; do
    for t in $tests; do have_target "${t%%:*}" && specs["$t"]=1; done
  done 3<<<"$records"
  for spec in "${!specs[@]}"; do
    t0=$(date +%s)
    rc=0
    run_test "$spec" "$logs/baseline-$(safe "$spec").log" || rc=$?
    base_s["$spec"]=$(( $(date +%s) - t0 ))
    if [[ $rc -eq 0 ]]; then
      base_ok["$spec"]=1
      skips=$(grep -c '^\[  SKIPPED \]' "$logs/baseline-$(safe "$spec").log" || true)
      echo "mutate: baseline $spec passes (${base_s[$spec]} s)"
      [[ "$skips" -gt 0 ]] && echo "mutate: warning: $spec skips $skips test(s) (no data? BEARINGCAL_DATA_DIR=$data_dir); a skipped test cannot kill" >&2
    else
      base_ok["$spec"]=0
      echo "mutate: baseline $spec FAILS (rc $rc; log $logs/baseline-$(safe "$spec").log): its mutations are invalid" >&2
    fi
  done
fi
built=$(date +%s)

# --- The mutations ----------------------------------------------------------------------------
current_file=""
restore() {
  if [[ -n "$current_file" && -f "$mdir/original.bak" ]]; then
    cp "$mdir/original.bak" "$src/$current_file"  # a new mtime: the next build recompiles it
    rm -f "$mdir/original.bak"
  fi
  current_file=""
}
trap 'restore' EXIT
trap 'restore; exit 130' INT TERM

rows=()
killed=0 survived=0 broken=0 invalid=0
survivors=()
while IFS=$'\x1f' read -r -u 3 id file tests why; do
  t0=$(date +%s)
  run_specs=()
  skipped=()
  for t in $tests; do
    if ! have_target "${t%%:*}"; then skipped+=("${t%%:*}"); continue; fi
    if [[ "$baseline" != 0 && "${base_ok[$t]:-0}" != 1 ]]; then skipped+=("$t (baseline fails)"); continue; fi
    run_specs+=("$t")
  done
  verdict=""
  detail=""
  if [[ ${#run_specs[@]} -eq 0 ]]; then
    verdict="invalid"
    detail="no runnable test: ${skipped[*]}"
  else
    cp "$src/$file" "$mdir/original.bak"
    current_file="$file"
    python3 "$helper" apply "$list" "$src" "$id" || { restore; die "$id: could not apply"; }
    targets=()
    for t in "${run_specs[@]}"; do targets+=("${t%%:*}"); done
    if ! nice -n 10 cmake --build "$bd" -j "$jobs" --target "${targets[@]}" >"$logs/$id.build.log" 2>&1; then
      verdict="build-broken"
      detail="does not compile (logs/$id.build.log)"
    else
      verdict="survived"
      for t in "${run_specs[@]}"; do
        rc=0
        run_test "$t" "$logs/$id.$(safe "${t%%:*}").log" || rc=$?
        if [[ $rc -eq 3 ]]; then
          verdict="invalid"; detail="$t runs no test (filter matches nothing)"; break
        elif [[ $rc -eq 124 ]]; then
          verdict="killed"; detail="${t%%:*}: timeout after ${timeout_s} s"; break
        elif [[ $rc -ne 0 ]]; then
          first=$(grep -m1 -oE '^\[  FAILED  \] [A-Za-z0-9_/.]+' "$logs/$id.$(safe "${t%%:*}").log" |
                  sed 's/^\[  FAILED  \] //' || true)
          if [[ -z "$first" ]]; then
            first="crashed in $(grep -oE '^\[ RUN      \] [A-Za-z0-9_/.]+' "$logs/$id.$(safe "${t%%:*}").log" |
                                tail -1 | sed 's/^\[ RUN      \] //')"
          fi
          verdict="killed"; detail="${t%%:*}: $first"; break
        fi
      done
    fi
    restore
  fi
  [[ ${#skipped[@]} -gt 0 && "$verdict" != invalid ]] && detail+="${detail:+; }not run: ${skipped[*]}"
  secs=$(( $(date +%s) - t0 ))
  case "$verdict" in
    killed) killed=$((killed + 1)) ;;
    survived) survived=$((survived + 1)); survivors+=("$id") ;;
    build-broken) broken=$((broken + 1)) ;;
    *) invalid=$((invalid + 1)) ;;
  esac
  echo "mutate: $id: $verdict${detail:+ ($detail)} in $secs s"
  rows+=("| $id | $file | ${why//|/\\|} | ${tests//|/\\|} | **$verdict**${detail:+ — ${detail//|/\\|}} | $secs |")
done 3<<<"$records"

end=$(date +%s)
cmdline="bash scripts/mutate.sh${*:+ $*}"
[[ "$source_mode" == head ]] && cmdline="MUTATE_SOURCE=head $cmdline"
{
  echo "# Mutation check"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'); source: $source_desc; \`$cmdline\`"
  echo "(MUTATE_JOBS=$jobs, list $(basename "$list"))."
  echo
  echo "| id | file | description | tests | verdict | s |"
  echo "|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "**$count listed, $killed killed, $survived survived, $broken build-broken, $invalid invalid**;" \
       "$((end - start)) s in all ($((built - start)) s setup and baseline, $((end - built)) s mutations)."
  if [[ $survived -gt 0 ]]; then
    echo
    echo "Survivors: ${survivors[*]}"
  fi
} | tee "$mdir/report.md"
echo "mutate: report in $mdir/report.md, logs in $logs/"
if [[ $survived -gt 0 ]]; then exit 1; fi
if [[ $broken -gt 0 || $invalid -gt 0 ]]; then exit 3; fi
exit 0
