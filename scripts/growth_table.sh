#!/usr/bin/env bash
# The growth table of issue 13: diagnose, simulate and calibrate against the record's length
# (1 s to 10 min at 12 kHz) and calibrate against the number of jointly fitted records
# (1, 2, 4, 8), each figure the median wall time of 5 repetitions of bench/bench_growth.cc, with
# the exponent b of cost = a·x^b fitted by least squares on log-log. Builds nothing:
#
#   cmake --build build --target bench_growth && scripts/growth_table.sh
#   BENCH=build-h4/bench/bench_growth OUT=out/growth scripts/growth_table.sh
#   FILTER=Diagnose scripts/growth_table.sh        # a part only (--benchmark_filter)
#
# Writes OUT/growth.json (Google Benchmark's JSON), OUT/growth.log (its console) and
# OUT/growth.md (the table, also printed). The whole run takes about 20-40 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
BENCH="${BENCH:-build/bench/bench_growth}"
OUT="${OUT:-out/growth}"
FILTER="${FILTER:-.}"
REPS="${REPS:-5}"
if [[ ! -x "$BENCH" ]]; then
  echo "growth_table.sh: no benchmark binary at $BENCH; build the bench_growth target" \
       "(-DBEARINGCAL_BUILD_BENCHMARKS=ON) or give BENCH=path" >&2
  exit 2
fi
mkdir -p "$OUT"
command=("$BENCH" "--benchmark_filter=$FILTER" "--benchmark_repetitions=$REPS"
         --benchmark_report_aggregates_only=true
         "--benchmark_out=$OUT/growth.json" --benchmark_out_format=json)
echo "${command[*]}" >&2
"${command[@]}" | tee "$OUT/growth.log" >&2

/usr/bin/python3 - "$OUT/growth.json" "$OUT/growth.md" "${command[*]}" <<'PY'
import json, math, re, sys

json_path, md_path, command = sys.argv[1:4]
with open(json_path) as f:
    report = json.load(f)
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
# family -> {x: seconds or "refused: message"}; counters of the median too.
rows = {}
reps = {}
for b in report["benchmarks"]:
    family = b["run_name"].split("/")[0]
    m = re.search(r"/(seconds|records):(\d+)", b["run_name"])
    if not m:
        continue
    x = int(m.group(2))
    entry = rows.setdefault(family, {})
    if b.get("error_occurred"):
        entry[x] = {"error": b.get("error_message", "error")}
        continue
    if b.get("run_type") != "aggregate" or b.get("aggregate_name") != "median":
        continue
    reps[family] = b.get("repetitions", reps.get(family))
    entry[x] = {"wall_s": b["real_time"] * scale[b["time_unit"]],
                "prepare_s": b.get("prepare_s"), "analysed_s": b.get("analysed_s"),
                "blocks": b.get("blocks")}

def fit(points):
    """b and a of y = a x^b, least squares on log-log; None with fewer than 2 points."""
    pts = [(math.log(x), math.log(y)) for x, y in points if y and y > 0]
    if len(pts) < 2:
        return None
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    b = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    return b

def fmt(s):
    if s is None:
        return "—"
    if s < 1.0:
        return f"{s * 1e3:.3g} ms"
    return f"{s:.3g} s"

def table(title, xname, unit, lines):
    xs = sorted({x for fam, _, _ in lines for x in rows.get(fam, {})})
    if not xs:
        return []
    out = [f"**{title}** (median wall time of {max(v for v in reps.values() if v) if reps else '?'} "
           f"repetitions; b: cost = a·{xname}^b, least squares on log-log)", ""]
    out.append("| | " + " | ".join(f"{x} {unit}" for x in xs) + " | b |")
    out.append("|---|" + "---:|" * len(xs) + "---:|")
    notes = []
    for fam, label, key in lines:
        cells, points = [], []
        for x in xs:
            e = rows.get(fam, {}).get(x)
            if e is None:
                cells.append("")
            elif "error" in e:
                cells.append("refused¹")
                if e["error"] not in notes:
                    notes.append(e["error"])
            else:
                v = e.get(key)
                cells.append(fmt(v))
                if v:
                    points.append((x, v))
        b = fit(points)
        out.append(f"| {label} | " + " | ".join(cells) + f" | {'—' if b is None else f'{b:.2f}'} |")
    for i, n in enumerate(notes):
        out.append("")
        out.append(f"¹ {n}")
    out.append("")
    return out

md = []
md += table("Cost against record length", "seconds", "s", [
    ("BM_GrowthDiagnose", "diagnose (band + SES + verdict)", "wall_s"),
    ("BM_GrowthSimulate", "simulate (double)", "wall_s"),
    ("BM_GrowthCalibrate", "calibrate (whole job)", "wall_s"),
    ("BM_GrowthCalibrate", "… of which prepare (read, band, features)", "prepare_s"),
])
md += table("Cost against jointly fitted records", "records", "records", [
    ("BM_GrowthJointRecords", "calibrate (whole job)", "wall_s"),
    ("BM_GrowthJointRecords", "… of which prepare (read, band, features)", "prepare_s"),
])
# What the defaults analyse of the longest records.
for fam, what in (("BM_GrowthDiagnose", "diagnose"), ("BM_GrowthCalibrate", "calibrate")):
    for x, e in sorted(rows.get(fam, {}).items()):
        a = e.get("analysed_s") if "error" not in e else None
        if a is not None and a + 1e-6 < x:
            md.append(f"- {what} at {x} s analyses {a:.1f} s of it"
                      + (f" ({int(e['blocks'])} block)" if e.get("blocks") else "") + ".")
md += ["", "Command:", "", "```", command, "```", ""]
text = "\n".join(md)
with open(md_path, "w") as f:
    f.write(text)
print(text)
PY
