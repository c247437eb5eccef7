#!/usr/bin/env bash
# The paper's validation matrix, calibrated and explained: each case's calibration (fitted records
# and, where the config has validation_records, records predicted with the fit), and one table of
# every record's gap, nominal -> each mechanism's share (docs/model.md §12.6) -> calibrated or
# predicted, with the fit's reduced chi2, convergence and the parameters at a bound.
# Usage: scripts/validation_matrix.sh [CONFIG ...]
#   (default: the shipped four-mode path configs of the matrix: the drive end's on 130-133 with
#   234 predicted, on 130+132 with 131+133 predicted and on 105+106; the fan end's on 294+295;
#   and 198, which the adequacy rule refuses)
# Writes each case's report under ${OUT_DIR:-out/validation_matrix}/<config name>/ and
# summary.md there; about 9 minutes on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exe="${BUILD_DIR:-$root/build}/app/bearingcal"
out="${OUT_DIR:-$root/out/validation_matrix}"
[ -x "$exe" ] || { echo "validation_matrix: $exe not built (run scripts/build.sh)" >&2; exit 2; }
export BEARINGCAL_DATA_DIR="${BEARINGCAL_DATA_DIR:-$root/../shared/data/cwru}"
if [ "$#" -eq 0 ]; then
  set -- "$root"/configs/calibrations/calibrate_130_133_predict_234_path4.yaml \
         "$root"/configs/calibrations/calibrate_130_132_predict_path4.yaml \
         "$root"/configs/calibrations/calibrate_105_106_path4.yaml \
         "$root"/configs/calibrations/calibrate_294_295_path4.yaml \
         "$root"/configs/calibrations/calibrate_198.yaml
fi
mkdir -p "$out"
cases=()
for config in "$@"; do
  name="$(basename "$config" .yaml)"
  dir="$out/$name"
  rm -rf "$dir"
  start=$(date +%s)
  rc=0
  "$exe" calibrate --config="$config" --out_dir="$dir" --quiet > "$out/$name.log" 2>&1 || rc=$?
  # 0 converged, 5 not converged (a report all the same), 8 inadequate (a report of the verdict).
  case "$rc" in
    0|5|8) ;;
    *) echo "validation_matrix: $name failed (exit $rc)" >&2; cat "$out/$name.log" >&2; exit 1 ;;
  esac
  echo "$name: exit $rc, $(( $(date +%s) - start )) s" >&2
  cases+=("$name:$rc:$(( $(date +%s) - start ))")
done
python3 - "$out" "${cases[@]}" <<'PY'
import json, os, sys
out, cases = sys.argv[1], sys.argv[2:]
def f(v, d=2):
    return "–" if v is None else f"{v:.{d}f}"
def pm(v, sd):
    return f(v) + ("" if sd is None else f" ± {f(sd)}")
rows, mechanisms = [], []
for c in cases:
    name, rc, wall = c.rsplit(":", 2)
    r = json.load(open(os.path.join(out, name, "report.json")))
    if r.get("status") == "inadequate":
        rows.append((name, None, r, wall))
        continue
    fit = r["fit"]
    u = r.get("uncertainty", {})
    bounds = [p["name"] for p in r["parameters"] if "at_bound" in p.get("flags", [])]
    info = {"chi2": u.get("reduced_chi2"), "converged": fit.get("converged"), "bounds": bounds}
    recs = [("fitted", x) for x in r.get("records", [])]
    recs += [("predicted", x) for x in r.get("validation", {}).get("records", [])]
    for role, x in recs:
        a = x.get("gap_attribution") or {}
        for s in a.get("shares", []):
            if s["mechanism"] not in mechanisms:
                mechanisms.append(s["mechanism"])
        rows.append((name, role, x, wall, info))
head = ["case", "record", "role", "nominal gap dB"] + [m + " dB" for m in mechanisms] + \
       ["calibrated / predicted gap dB", "reduced χ²", "converged", "at a bound", "wall s"]
lines = [" | ".join(head), "|".join(["---"] * len(head))]
for row in rows:
    name, role, x, wall = row[:4]
    if role is None:
        for rec in x.get("records", []):
            verdict = "inadequate" if not rec.get("adequate", False) else "adequate"
            lines.append(" | ".join([name, rec.get("name", "–"), verdict, "–"] + ["–"] * len(mechanisms) +
                                    [f"fundamental {f(rec.get('prominence_db'), 1)} dB above the floor "
                                     f"(needs {f(rec.get('min_prominence_db'), 0)})", "–", "–", "–", wall]))
        continue
    info = row[4]
    a = x.get("gap_attribution") or {}
    shares = {s["mechanism"]: s for s in a.get("shares", [])}
    cells = [pm(shares[m]["share_db"], shares[m]["share_sd_db"]) if m in shares else "–" for m in mechanisms]
    gap = x.get("gap_rms_calibrated_db", x.get("gap_rms_predicted_db"))
    lines.append(" | ".join([name, x["name"], role, f(x.get("gap_rms_nominal_db"))] + cells +
                            [pm(gap, a.get("calibrated_gap_sd_db")), f(info["chi2"], 0),
                             "yes" if info["converged"] else "no", ", ".join(info["bounds"]) or "none", wall]))
text = "\n".join(lines)
open(os.path.join(out, "summary.md"), "w").write(text + "\n")
print(text)
PY
