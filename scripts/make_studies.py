#!/usr/bin/env python3
"""Writes the study files of talus from the paper's run table (tests/data/ng2017_table3.csv):

  examples/ng2017/study.toml        every run of Table 3 at the paper's resolution (each case's own
                                    config is examples/ng2017/<series>_<run>.toml, written by
                                    scripts/make_flume_examples.py), with both kinds of control
  examples/angle-series.toml        the angle series (30, 45, 60, 90 deg, l = 70 mm, B = 100 mm) and
                                    its controls at the built-in quick look's resolution
  examples/angle-replicates.toml    the angle series and its same-R_c controls, three replicates, at the
                                    quick look's resolution
  examples/reference/study.toml     the angle series and its controls at the resolution of
                                    bench/flume.toml (22,500 spheres of 8 mm over half the paper's width)
  examples/reference/stiffness.toml A90-L07-H07 and its control at kn = 1e7 and 1e6 N/m (what the softening changes)
  examples/quick-study.toml         a tiny angle series (30, 60, 90 deg) and its controls, plus the
                                    convergence chute at two diameters: the whole pipeline in CI

Usage: scripts/make_studies.py [--check]   (--check: fail if a file differs from what it would write)
"""
import csv
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
TABLE = ROOT / "tests" / "data" / "ng2017_table3.csv"

HEADER = "# Written by scripts/make_studies.py from the paper's Table 3; do not edit by hand.\n"


def rows():
    with open(TABLE, newline="") as f:
        return list(csv.DictReader(f))


def ng2017():
    out = [HEADER, '''# The whole study of Ng et al. (2017) at the paper's resolution (45,000 spheres of 8 mm, kn = 1e8 N/m):
#   talus sweep examples/ng2017/study.toml --out ng2017 --jobs 1 && talus report ng2017
# Each case runs from its own config in this folder; the controls (plain barriers as tall as each
# structure's effective height R_c and as its highest point) are derived and shared; the hopper is
# settled once. docs/study.md gives the cost on this machine and how to cut it.

[study]
name = "ng2017"
base = "angle_A90-L07-H07.toml"
controls = ["same_effective_height", "highest_point"]
jobs = 1

[study.set]
"output.vtk_interval" = 0       # a study writes no VTK snapshots ...
"flume.animation_interval" = 0  # ... and no animation (set them here to have them)
"flume.deadzone_times" = [0.56, 1.7]
"flume.picture_times" = [0.2, 0.44, 0.56, 1.0, 1.7]
''']
    for r in rows():
        if r["series"] == "flume_table1":
            continue
        name = f"{r['series']}_{r['run_id']}"
        out.append(f'\n[[case]]\nname = "{name}"\nbase = "{name}.toml"\n')
    return "".join(out)


def angle_cases(picked, scale):
    """One [[case]] per run of the angle series: its barrier, angle and plate length, scaled."""
    out = []
    for r in picked:
        b = float(r["B_computed_mm"]) / 1000 * scale
        l = float(r["l_mm"]) / 1000 * scale
        out.append(f'''
[[case]]
name = "{r['run_id']}"
set = {{ "flume.barrier_height" = {b:.6g}, "flume.deflector_angle_deg" = {float(r['angle_deg']):.6g}, "flume.deflector_length" = {l:.6g} }}
''')
    return "".join(out)


def angle_series(tiny):
    picked = [r for r in rows() if r["series"] == "angle"]
    if tiny:
        picked = [r for r in picked if r["angle_deg"] in ("30", "60", "90")]
    lines = [HEADER]
    if tiny:
        lines.append('''# A quick study for CI: a small flume (1,500 spheres of 10 mm), the angle series at 30, 60 and 90 deg with
# its derived controls, and the convergence chute at two diameters (Fig. 5), through the whole
# pipeline in a few minutes:
#   talus sweep examples/quick-study.toml --out quick && talus report quick
# The numbers it gives say nothing about the paper; they exercise every figure with real data.

[study]
name = "quick-study"
base = "quick_look.toml"
controls = ["same_effective_height", "highest_point"]
jobs = 2

[study.set]
"output.vtk_interval" = 0       # a study writes no VTK snapshots ...
"flume.animation_interval" = 0  # ... and no animation (set them here to have them)
"flume.particles" = 1500
"flume.radius" = 0.005
"flume.width" = 0.03
"flume.hopper_length" = 0.25
"flume.gate_to_barrier" = 0.4
"flume.channel_after_barrier" = 0.3
"flume.tilt_duration" = 0.05
"flume.tilt_hold" = 0.02
"flume.run_after_impact" = 0.4
"flume.max_flow_time" = 1.0
"flume.settle_max_time" = 0.5
"flume.deadzone_times" = [0.3, 0.5]
"flume.picture_times" = []
"flume.stations" = [0.1, 0.25]
"flume.plots" = false
"output.interval" = 0.01
''')
        scale = 0.3  # the tiny flume's structure, scaled down with its shallower flow
    else:
        lines.append('''# The angle series of Ng et al. (2017) (30, 45, 60, 90 deg; l = 70 mm on a 100 mm barrier) with its
# controls, at the built-in quick look's resolution (4,000 spheres of 16 mm, kn = 1e6 N/m): Figs. 6, 8,
# 9 and 10 in about half an hour on this machine:
#   talus sweep examples/angle-series.toml --out angle-series --jobs 2 && talus report angle-series

[study]
name = "angle-series"
base = "quick_look.toml"
controls = ["same_effective_height", "highest_point"]
jobs = 2

[study.set]
"output.vtk_interval" = 0       # a study writes no VTK snapshots ...
"flume.animation_interval" = 0  # ... and no animation (set them here to have them)
"flume.run_after_impact" = 1.3
"flume.deadzone_times" = [0.56, 1.7]
"flume.picture_times" = [0.44, 0.56, 1.0, 1.7]
''')
        scale = 1.0
    lines.append(angle_cases(picked, scale))
    if tiny:
        for d_mm in (12, 8):
            r = d_mm / 2000
            lines.append(f'''
[[case]]
name = "chute_d{d_mm}mm"
base = "convergence/chute_flat.toml"
common = false
set = {{ "insert.bed.radius" = {r:.6g}, "simulation.duration" = 0.3, "domain.hi" = [0.12, 0.05, 0.2], "insert.bed.hi" = [0.12, 0.05, 0.06] }}
''')
    return "".join(lines)


def replicates():
    lines = [HEADER, '''# The angle series of Ng et al. (2017) with its same-R_c controls at the built-in quick look's resolution
# (4,000 spheres of 16 mm, kn = 1e6 N/m), three times from independent fills (seeds): the spread of k
# and E/E_c over realisations of a chaotic flow. Run to 0.5 s after impact (the windows the report
# takes); some 40 minutes on 2 cores:
#   talus sweep examples/angle-replicates.toml --out angle-replicates --jobs 2 && talus report angle-replicates

[study]
name = "angle-replicates"
base = "quick_look.toml"
controls = ["same_effective_height"]
replicates = 3
jobs = 2

[study.set]
"output.vtk_interval" = 0       # a study writes no VTK snapshots ...
"flume.animation_interval" = 0  # ... and no animation (set them here to have them)
"flume.run_after_impact" = 0.5
"flume.deadzone_times" = []
"flume.picture_times" = []
"flume.plots" = false
''']
    lines.append(angle_cases([r for r in rows() if r["series"] == "angle"], 1.0))
    return "".join(lines)


def reference():
    lines = [HEADER, '''# The reference study: the angle series of Ng et al. (2017) (30, 45, 60, 90 deg; l = 70 mm on a 100 mm
# barrier) and its derived controls at the resolution of bench/flume.toml: half the paper's simulated
# width (0.0333 m), 22,500 spheres of 8 mm (the paper's solid volume per metre of width), kn = 1e6 N/m,
# dt = 5e-6 s, 2 s of flow after the gate opens: 460,000 steps a case, some 12-13 minutes on one core
# of a 2-vCPU AMD EPYC (two cases at a time: about 80 minutes for the 12); the sweep resumes, so it
# can run in parts:
#   talus sweep examples/reference/study.toml --out reference --jobs 2 && talus report reference
# Its results: docs/results/reference/README.md.

[study]
name = "reference"
base = "../../bench/flume.toml"
controls = ["same_effective_height", "highest_point"]
jobs = 2

[study.set]
"output.vtk_interval" = 0       # a study writes no VTK snapshots ...
"flume.animation_interval" = 0  # ... and no animation (set them here to have them)
"flume.deadzone_times" = [0.56, 1.7]
"flume.picture_times" = [0.44, 0.56, 1.0, 1.7]
"flume.stations" = [0.1, 0.2, 0.4, 0.6]
"flume.plots" = true
''']
    # A90 first: the first case settles the shared hopper, whose path is part of every case's
    # configuration, and A90 is the case the LIGGGHTS comparison and the stiffness study repeat, so
    # its pair is the study's first part and the rest reuse its hopper.
    angle = sorted((r for r in rows() if r["series"] == "angle"), key=lambda r: r["angle_deg"] != "90")
    lines.append(angle_cases(angle, 1.0))
    return "".join(lines)


def stiffness():
    """A90-L07-H07 and its same-R_c control at kn = 1e7 and 1e6 N/m, both to the same end."""
    a90 = next(r for r in rows() if r["series"] == "angle" and r["angle_deg"] == "90")
    geometry = (f'"flume.barrier_height" = {float(a90["B_computed_mm"]) / 1000:.6g}, '
                f'"flume.deflector_angle_deg" = 90, "flume.deflector_length" = {float(a90["l_mm"]) / 1000:.6g}')
    cases = []
    # 1e7 first: the first case of each stiffness settles that stiffness' hopper, and the study's
    # first part ran 1e7 alone.
    for kn in (1.0e7, 1.0e6):
        dt = 5.0e-6 * (1.0e6 / kn) ** 0.5  # t_c ~ sqrt(m / kn): dt scaled to keep t_c / dt
        sets = ", ".join([f'"simulation.time_step" = {dt:.6g}'] + [
            f'"contact.{pair}.{k}_stiffness" = {kn:.6g}' for pair in ("sand-sand", "sand-wall")
            for k in ("normal", "tangential")])
        cases.append(f'''
[[case]]
name = "{a90['run_id']}_kn1e{round(math.log10(kn))}"
set = {{ {geometry}, {sets} }}
''')
    return "".join([HEADER, '''# What the softening changes: A90-L07-H07 and its control with the same R_c at the
# reference study's resolution, with kn = kt = 1e7 and 1e6 N/m and the time step scaled to keep
# t_c / dt (5e-6 s at 1e6 N/m, 1.58114e-6 s at 1e7), each to 0.9 s after the gate opens: 0.4 s
# after impact (impact comes some 0.45-0.5 s after the gate opens). The 1e6 N/m pair is the
# reference study's A90 pair cut at the same time (examples/reference/study.toml): its time series
# is the same to the last bit up to there. Each stiffness settles its own hopper.
#   talus sweep examples/reference/stiffness.toml --out stiffness --jobs 2 && talus report stiffness
# Its results: docs/results/stiffness.md (scripts/stiffness_table.py makes its table).

[study]
name = "stiffness"
base = "../../bench/flume.toml"
controls = ["same_effective_height"]
jobs = 2

[study.set]
"output.vtk_interval" = 0       # a study writes no VTK snapshots ...
"flume.animation_interval" = 0  # ... and no animation (set them here to have them)
"flume.flow_duration" = 0.9
"flume.stations" = [0.1, 0.2, 0.4, 0.6]
'''] + cases)


def main():
    targets = {
        ROOT / "examples" / "ng2017" / "study.toml": ng2017(),
        ROOT / "examples" / "angle-series.toml": angle_series(False),
        ROOT / "examples" / "quick-study.toml": angle_series(True),
        ROOT / "examples" / "reference" / "study.toml": reference(),
        ROOT / "examples" / "angle-replicates.toml": replicates(),
        ROOT / "examples" / "reference" / "stiffness.toml": stiffness(),
    }
    check = "--check" in sys.argv[1:]
    bad = 0
    for path, text in targets.items():
        if check:
            if not path.exists() or path.read_text() != text:
                print(f"{path} differs from what scripts/make_studies.py writes", file=sys.stderr)
                bad += 1
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
