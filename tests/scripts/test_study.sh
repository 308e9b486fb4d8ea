#!/usr/bin/env bash
# The quick study end to end, as a user runs it: `talus sweep examples/quick-study.toml` (a tiny
# angle series, its derived controls sharing one settled hopper, two chute diameters) then
# `talus report`, and checks that every figure and table exists and comes from the cases' own
# outputs; a case removed afterwards is named as missing by the report. The study files are what
# scripts/make_studies.py writes from the paper's table.
#
# Usage (ctest does this): bash test_study.sh <talus binary> <source dir>
set -euo pipefail
TALUS=${1:?usage: test_study.sh <talus binary> <source dir>}
SRC=${2:?usage: test_study.sh <talus binary> <source dir>}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_study.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export OMP_WAIT_POLICY=passive
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }

python3 "$SRC/scripts/make_studies.py" --check || fail "study files differ from scripts/make_studies.py"
ok "study files are what scripts/make_studies.py writes"

"$TALUS" -q sweep "$SRC/examples/quick-study.toml" --out "$TMP/q" || fail "quick study sweep failed"
python3 - "$TMP/q" <<'PY' || exit 1
import json, pathlib, sys
d = pathlib.Path(sys.argv[1])
plan = json.load(open(d / "study.json"))
cases = {c["name"]: c for c in plan["cases"]}
deflected = [n for n, c in cases.items() if n.startswith("A")]
assert len(deflected) == 3, deflected
leader = None
for n in deflected:
    ctl = cases[n]["controls"]
    assert set(ctl) == {"same_effective_height", "highest_point"}, (n, ctl)
    for kind, cname in ctl.items():
        s = json.load(open(d / "cases" / cname / "summary.json"))
        g = s["geometry"]
        assert not g["deflector"], cname
        own = json.load(open(d / "cases" / n / "summary.json"))["geometry"]
        want = own["Rc_m"] if kind == "same_effective_height" else own["highest_point_m"]
        assert abs(g["B_m"] - want) <= 5e-5, (n, kind, g["B_m"], want)
# one settled hopper for every flume case
froms = {c["settled_state_from"] for n, c in cases.items() if not n.startswith("chute")}
assert len(froms - {""}) == 1, froms
print("ok: 3 deflector cases, each with both controls at the right heights, one shared settled hopper")
PY

"$TALUS" -q report "$TMP/q" || fail "report failed"
R=$TMP/q/report
for f in report.html report.md cases.csv; do [[ -s $R/$f ]] || fail "report lacks $f"; done
for fig in fig6_energy_ratio fig8_deadzones fig9_overflow_velocity_ratio fig10_reduction_factor fig5_velocity_profiles; do
  [[ -s $R/$fig.png && -s $R/$fig.svg ]] || fail "figure $fig missing (png/svg)"
  grep -q "$fig.png" "$R/report.md" || fail "report.md does not show $fig"
  # the plotted data hold finite numbers
  awk 'NF==2 && $1==$1+0 && $2==$2+0 {n++} END {exit !(n>=2)}' "$R/$fig.dat" || fail "$fig.dat has no data points"
done
grep -q "<svg" "$R/report.html" || fail "report.html does not embed its figures"
! grep -q 'src="' "$R/report.html" || fail "report.html refers to outside files"
ok "all five figures (PNG and SVG), report.md, a self-contained report.html and cases.csv"

# Hostile names: a study folder or a study name that a shell or gnuplot would run (gnuplot runs
# back-quoted text and system() as shell commands) runs nothing and loses no figure.
for name in "inj'\$(touch PWNED1)'x" "it's runs" 'b`touch PWNED2`q'; do
  cp -r "$TMP/q" "$TMP/$name"
  python3 - "$TMP/$name/study.json" <<'PY'
import json, sys
p = sys.argv[1]
d = json.load(open(p))
d["name"] = "s' . system('touch PWNED3') . '`touch PWNED4`\"; !touch PWNED5"
json.dump(d, open(p, "w"))
PY
  # (a relative folder, as a user types it: the figures are drawn there all the same)
  (cd "$TMP" && "$TALUS" -q report "./$name") || fail "report in a folder named $name failed"
  for fig in fig6_energy_ratio fig8_deadzones fig9_overflow_velocity_ratio fig10_reduction_factor fig5_velocity_profiles; do
    [[ -s "$TMP/$name/report/$fig.png" ]] || fail "folder named $name: figure $fig lost"
  done
done
found=$(find "$TMP" "$PWD" -maxdepth 3 -name 'PWNED*' 2>/dev/null)
[[ -z $found ]] || fail "a folder or study name ran a command: $found"
ok "folders (given relative to the working directory) and study names with quotes, \$(...), backquotes and system() run nothing and lose no figure"

# cases.csv rows are the cases' own summary numbers
python3 - "$TMP/q" <<'PY' || exit 1
import csv, json, math, pathlib, sys
d = pathlib.Path(sys.argv[1])
rows = list(csv.DictReader(open(d / "report" / "cases.csv")))
assert len(rows) == len(json.load(open(d / "study.json"))["cases"])
for r in rows:
    s = json.load(open(d / "cases" / r["case"] / "summary.json"))
    for k in ("peak_overflow_velocity_m_s", "flow_depth_at_U_m", "froude_number"):
        if s.get(k) is None:
            assert r[k] == "", (r["case"], k)
        else:
            assert math.isclose(float(r[k]), s[k], rel_tol=1e-8), (r["case"], k, r[k], s[k])
print("ok: cases.csv holds each case's summary values")
PY

rm "$TMP/q/cases/A60-L07-H10/summary.json"
"$TALUS" -q report "$TMP/q"
grep -q "A60-L07-H10 (no results)" "$TMP/q/report/report.md" || fail "the report does not name the missing case"
ok "a missing case is named in the report"
