#!/usr/bin/env python3
"""The flume comparison's physics check: the same bulk quantities of talus's and LIGGGHTS' runs.

usage: physics.py TALUS_RUN_DIR [NAME=LIGGGHTS_RUN_DIR ...]

From each code's final particles (talus: final_state.csv; LIGGGHTS: final.dump of bench_flume.in),
computed here alike: particles present, translational and rotational kinetic energy, mean x (and
its displacement since the settled hopper) and mean v_x, particles past the gate (x > 0) and past the barrier foot, and the flow front as talus
defines it (src/analysis/front.cpp: the mean x of the front_fraction of the particles at or
upstream of the foot that lie farthest downstream, at least one). Then the kinetic energy at the
gate's release (both at rest: the settled hopper's residue, no difference taken) and halfway
through the flow, from talus's timeseries.csv and LIGGGHTS' thermo lines. Last, each LIGGGHTS
run's relative differences from talus.
"""
import csv
import json
import math
import sys
import tomllib
from pathlib import Path


def talus_particles(path):
    with open(path) as f:
        for row in csv.DictReader(f):
            yield (float(row["x_m"]), float(row["radius_m"]),
                   (float(row["vx_m_s"]), float(row["vy_m_s"]), float(row["vz_m_s"])),
                   (float(row["wx_rad_s"]), float(row["wy_rad_s"]), float(row["wz_rad_s"])))


def liggghts_particles(path):
    lines = Path(path).read_text().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[start].split()[2:]
    c = {k: i for i, k in enumerate(cols)}
    for l in lines[start + 1:]:
        v = l.split()
        if len(v) != len(cols):
            continue
        g = lambda k: float(v[c[k]])
        yield (g("x"), g("radius"), (g("vx"), g("vy"), g("vz")), (g("omegax"), g("omegay"), g("omegaz")))


def measures(particles, density, x_foot, front_fraction):
    n = ket = ker = sx = svx = past_gate = past_foot = 0
    upstream = []
    for x, r, v, w in particles:
        m = density * 4.0 / 3.0 * math.pi * r ** 3
        n += 1
        ket += 0.5 * m * sum(a * a for a in v)
        ker += 0.5 * 0.4 * m * r * r * sum(a * a for a in w)
        sx += x
        svx += v[0]
        past_gate += x > 0
        past_foot += x > x_foot
        if x <= x_foot:
            upstream.append(x)
    upstream.sort(reverse=True)
    # std::llround: halves away from zero
    k = min(max(1, math.floor(front_fraction * len(upstream) + 0.5)), len(upstream)) if upstream else 0
    return {"particles": n, "ke_trans_J": ket, "ke_rot_J": ker, "mean_x_m": sx / n, "mean_vx_m_s": svx / n,
            "past_gate": past_gate, "past_foot": past_foot,
            "front_x_m": sum(upstream[:k]) / k if k else float("nan")}


def talus_ke_at(run_dir, after_release):
    with open(run_dir / "timeseries.csv") as f:
        for row in csv.DictReader(f):
            t = row["time_after_release_s"]
            if t and abs(float(t) - after_release) < 1e-9:
                return float(row["ke_translational_J"])
    return float("nan")


def liggghts_ke_at(run_dir, step):
    """The c_tke column of the thermo line at `step` (bench_flume.in's thermo_style)."""
    for line in (run_dir / "log").read_text().splitlines():
        v = line.split()
        if len(v) == 9 and v[0] == str(step):
            return float(v[3])
    return float("nan")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    talus = Path(sys.argv[1])
    cfg = tomllib.loads((talus / "config.resolved.toml").read_text())
    f = cfg["flume"]
    density = next(m["density"] for m in cfg["material"] if m["name"] == f["material"])
    dt = cfg["simulation"]["time_step"]
    release = f["tilt_duration"] + f["tilt_hold"]
    flow = f["flow_duration"]
    half = round(flow / 2 / cfg["output"]["interval"]) * cfg["output"]["interval"]
    args = (density, f["gate_to_barrier"], f["front_fraction"])
    settled = json.loads((talus / "summary.json").read_text())["settled_state"]
    start = measures(talus_particles(settled), *args)
    rows = [("talus", measures(talus_particles(talus / "final_state.csv"), *args),
             talus_ke_at(talus, 0.0), talus_ke_at(talus, half))]
    for a in sys.argv[2:]:
        name, d = a.split("=", 1)
        d = Path(d)
        rows.append((name, measures(liggghts_particles(d / "final.dump"), *args),
                     liggghts_ke_at(d, round(release / dt)), liggghts_ke_at(d, round((release + half) / dt))))
    keys = list(rows[0][1])
    print(f"physics at the end of the flow ({flow} s after the gate's release; front: talus's definition):")
    print("  %-10s" % "code" + "".join("%13s" % k for k in keys) + "%14s%14s" % ("KE@release", f"KE@{half:g}s"))
    for name, m, k0, k1 in rows:
        cells = "".join("%13d" % m[k] if isinstance(m[k], int) else "%13.5g" % m[k] for k in keys)
        print("  %-10s" % name + cells + "%14.5g%14.5g" % (k0, k1))
    ref = rows[0]
    for name, m, k0, k1 in rows[1:]:
        diffs = {k: (m[k] - ref[1][k]) / abs(ref[1][k]) for k in ("ke_trans_J", "ke_rot_J", "mean_vx_m_s")
                 if ref[1][k]}
        # the mean x and the front: their displacements since the settled hopper
        diffs["mean_dx"] = (m["mean_x_m"] - ref[1]["mean_x_m"]) / abs(ref[1]["mean_x_m"] - start["mean_x_m"])
        diffs["past_gate"] = (m["past_gate"] - ref[1]["past_gate"]) / max(ref[1]["past_gate"], 1)
        diffs["front_dx"] = (m["front_x_m"] - ref[1]["front_x_m"]) / abs(ref[1]["front_x_m"] - start["front_x_m"])
        diffs[f"KE@{half:g}s"] = (k1 - ref[3]) / ref[3]
        print(f"  {name} vs talus: " + " ".join(f"{k} {100 * v:+.1f}%" for k, v in diffs.items()))
    with open(talus / "timeseries.csv") as fcsv:
        last = list(csv.DictReader(fcsv))[-1]
    print(f"  (relative differences; mean_dx, front_dx: of the displacement since the settled hopper, "
          f"mean x {start['mean_x_m']:.5g} m, front {start['front_x_m']:.5g} m)")
    print(f"  (talus's own recorder at the end: front {float(last['front_position_m']):.5g} m, "
          f"KE {float(last['ke_translational_J']):.5g} J)")


main()
