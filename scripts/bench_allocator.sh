#!/usr/bin/env bash
# The signal kernels' time under glibc's default allocator against a large mmap threshold.
#
# glibc's malloc serves a block above M_MMAP_THRESHOLD (128 KiB, then adapted) with a fresh mmap
# and gives it back on free, and trims the heap's top above M_TRIM_THRESHOLD: a kernel that
# allocates its multi-megabyte buffers on every call then pays the page faults of fresh memory on
# every call. With both thresholds at 1 GiB (MALLOC_MMAP_THRESHOLD_, MALLOC_TRIM_THRESHOLD_) the
# freed memory stays in the heap and is reused. A kernel whose workspace is made once and reused
# (issue 13) runs the same either way; this prints the medians of 5 repetitions under both and
# their ratio (goal: within 5 %), in real time and in CPU time (user + system, so the page faults
# count; steadier than real time on a shared machine).
#
# mallopt settings are process-wide and sticky, so the benchmark binary runs twice: once with the
# environment's defaults, once with both thresholds set.
#
#   scripts/bench_allocator.sh [BENCH_BINARY] [FILTER]
#   BENCH_BINARY defaults to build/bench/bench_signal, FILTER to the fast kurtogram and the SES
#   of 10 s and 60 s records at 12 kHz. ROUNDS=N (default 1) alternates the two runs N times and
#   reports the median of the N medians.
set -euo pipefail

bin=${1:-build/bench/bench_signal}
filter=${2:-'BM_(FastKurtogram|SquaredEnvelopeSpectrum)/(10|60)$'}
rounds=${ROUNDS:-1}
big=1073741824

if [[ ! -x "$bin" ]]; then
  echo "bench_allocator.sh: $bin is not an executable; build the bench_signal target" >&2
  exit 2
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run() {  # run LABEL ROUND [ENV...]
  local label=$1 round=$2
  shift 2
  env "$@" "$bin" --benchmark_filter="$filter" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true --benchmark_out="$tmp/$label.$round.json" \
    --benchmark_out_format=json >/dev/null
}

for ((r = 0; r < rounds; ++r)); do
  run default "$r" -u MALLOC_MMAP_THRESHOLD_ -u MALLOC_TRIM_THRESHOLD_
  run tuned "$r" MALLOC_MMAP_THRESHOLD_=$big MALLOC_TRIM_THRESHOLD_=$big
done

python3 - "$tmp" "$rounds" <<'EOF'
import json, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
def medians(label, key):
    out = {}
    for r in range(rounds):
        with open(f"{tmp}/{label}.{r}.json") as f:
            for b in json.load(f)["benchmarks"]:
                if b.get("aggregate_name") == "median":
                    out.setdefault(b["run_name"], []).append((b[key], b["time_unit"]))
    return {k: (statistics.median(t for t, _ in v), v[0][1]) for k, v in out.items()}
for key, what in (("real_time", "real time"), ("cpu_time", "CPU time (user + system)")):
    d, t = medians("default", key), medians("tuned", key)
    print(f"{what}:")
    print(f"  {'benchmark':<34} {'default':>12} {'mmap 1 GiB':>12} {'ratio':>7}")
    for name in d:
        (a, unit), (b, _) = d[name], t[name]
        print(f"  {name:<34} {a:>9.2f} {unit:<2} {b:>9.2f} {unit:<2} {a / b:>7.3f}")
print(f"(medians of 5 repetitions; {rounds} round(s); ratio = default / tuned)")
EOF
