#!/usr/bin/env python3
"""The stiffness table of docs/results/stiffness.md, from a swept and reported stiffness study.

Usage: scripts/stiffness_table.py STUDY_DIR   (after `talus sweep examples/reference/stiffness.toml
--out STUDY_DIR` and `talus report STUDY_DIR`)

For each contact stiffness k_n of the study (one case and its control with the same R_c each), it
prints the approach flow, the impact, E/E_c, the reduction factor k by every definition the report
uses, and the barrier's loads, then extrapolates each quantity to k_n = 1e8 N/m and to a rigid
contact. The extrapolation assumes q(k_n) = q_inf + c k_n^-1/2: a contact's overlap and duration
both scale as k_n^-1/2 (Hooke: delta_max = v sqrt(m*/k_n), t_c = pi sqrt(m*/k_n) for light damping),
so the softness a grain feels does too. Two stiffnesses fix q_inf and c (coefficients()):
  q(1e8) = q7 + 0.3162 (q7 - q6),   q_inf = q7 + 0.4625 (q7 - q6).
"""
import csv
import json
import math
import sys
import tomllib
from pathlib import Path


def coefficients():
    # q = q_inf + c k^-1/2 through (1e6, q6) and (1e7, q7): c = (q7 - q6) / (1e-3.5 - 1e-3).
    # q(1e8) = q_inf + c 1e-4 and q_inf = q7 - c 1e-3.5, so as multiples of (q7 - q6):
    scale = 1.0 / (10 ** -3.5 - 1e-3)
    inf = -(10 ** -3.5) * scale
    to8 = inf + 1e-4 * scale
    return to8, inf


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def stiffness_of(case_dir):
    cfg = tomllib.loads((case_dir / "case.toml").read_text())
    values = {c["normal_stiffness"] for c in cfg["contact"]}
    if len(values) != 1:
        sys.exit(f"{case_dir}: contacts of different stiffness {sorted(values)}")
    return values.pop(), cfg["simulation"]["time_step"]


def energy_drop(case_dir, control_dir, impact):
    """The lowest E/E_c (translational energy in U) within 0.1 s of impact, sample by sample."""
    a = {r["time_after_release_s"]: r for r in read_rows(case_dir / "timeseries.csv")}
    b = {r["time_after_release_s"]: r for r in read_rows(control_dir / "timeseries.csv")}
    lowest = math.inf
    for t, row in a.items():
        if t and t in b and impact <= float(t) <= impact + 0.1 + 1e-9:
            ec = float(b[t]["ke_U_translational_J"])
            if ec > 0:
                lowest = min(lowest, float(row["ke_U_translational_J"]) / ec)
    return lowest


def mean_force(case_dir, impact, column, lo=0.1, hi=0.4):
    """The mean of one wall force column over samples lo to hi s after impact (a sustained load,
    where a peak is one sample of an impulse)."""
    values = [float(r[column]) for r in read_rows(case_dir / "wall_forces.csv")
              if r["time_after_release_s"] and impact + lo - 1e-9 <= float(r["time_after_release_s"]) <= impact + hi + 1e-9]
    return sum(values) / len(values) if values else math.nan


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    study = Path(sys.argv[1])
    report = study / "report"
    cases = {r["case"]: r for r in read_rows(report / "cases.csv")}
    ratios = read_rows(report / "ratios.csv")
    by_k = {}
    for name, row in cases.items():
        if row["role"] != "case":
            continue
        control = next(r for r in ratios if r["case"] == name)["control"]
        kn, dt = stiffness_of(study / "cases" / name)
        by_k[kn] = (name, control, dt)
    if sorted(by_k) != [1e6, 1e7]:
        sys.exit(f"expected cases at k_n = 1e6 and 1e7 N/m, found {sorted(by_k)}")

    def ratio(name, quantity, lo="", hi=""):
        for r in ratios:
            if r["case"] == name and r["quantity"] == quantity and r["window_from_s"] == lo and r["window_to_s"] == hi:
                return float(r["ratio"])
        return math.nan

    def quantities(kn):
        name, control, dt = by_k[kn]
        c, k = cases[name], cases[control]
        s = json.loads((study / "cases" / name / "summary.json").read_text())
        impact = float(c["impact_time_s"])
        q = [
            ("time step (s)", dt),
            ("impact time after the gate opens (s)", impact),
            ("front velocity at impact (m/s)", float(c["front_velocity_at_impact_m_s"])),
            ("flow depth at U at impact (mm)", 1e3 * float(c["flow_depth_at_U_m"])),
            ("Froude number", float(c["froude_number"])),
            ("bulk density of the flow (kg/m^3)", float(c["bulk_density_kg_m3"])),
        ]
        for st in s["stations"]:
            d = st["distance_upstream_m"]
            q.append((f"depth {d:g} m upstream, sample before impact (mm)", 1e3 * st["depth_before_impact_m"]))
            q.append((f"velocity {d:g} m upstream, sample before impact (m/s)", st["velocity_before_impact_m_s"]))
        q += [
            ("E/E_c: lowest within 0.1 s of impact", energy_drop(study / "cases" / name, study / "cases" / control, impact)),
            ("E/E_c: highest sample from 0.1 s after impact", ratio(name, "energy_ratio_peak_sample", "0.1")),
            ("E/E_c: 0.05 s window 0.1-0.15 s after impact", ratio(name, "energy_ratio_window", "0.1", "0.15")),
            ("E/E_c: 0.05 s window 0.2-0.25 s after impact", ratio(name, "energy_ratio_window", "0.2", "0.25")),
            ("k: peak mean speed in D", ratio(name, "k_peak_mean_speed_D")),
            ("k: peak maximum speed in D", ratio(name, "k_peak_max_speed_D")),
            ("k: mean speed in D 0-0.1 s after impact", ratio(name, "k_window_mean_speed_D", "0", "0.1")),
            ("k: mean speed in D 0-0.25 s after impact", ratio(name, "k_window_mean_speed_D", "0", "0.25")),
            ("k: mean speed in D 0-0.5 s after impact", ratio(name, "k_window_mean_speed_D", "0", "0.5")),
            ("peak overflow velocity, deflector (m/s)", float(c["peak_overflow_velocity_m_s"])),
            ("peak overflow velocity, control (m/s)", float(k["peak_overflow_velocity_m_s"])),
            ("peak barrier force, deflector (N)", float(c["peak_barrier_force_N"])),
            ("peak barrier force, control (N)", float(k["peak_barrier_force_N"])),
            ("mean barrier normal force 0.1-0.4 s after impact, deflector (N)",
             mean_force(study / "cases" / name, impact, "barrier_normal_N")),
            ("mean deflector normal force 0.1-0.4 s after impact (N)",
             mean_force(study / "cases" / name, impact, "deflector_normal_N")),
            ("mean barrier normal force 0.1-0.4 s after impact, control (N)",
             mean_force(study / "cases" / control, impact, "barrier_normal_N")),
            ("retained mass at the end, deflector (kg)", float(c["retained_mass_kg"])),
            ("retained mass at the end, control (kg)", float(k["retained_mass_kg"])),
            ("retained mass, deflector over control", float(c["retained_mass_kg"]) / float(k["retained_mass_kg"])),
        ]
        return q

    q6, q7 = quantities(1e6), quantities(1e7)
    to8, inf = coefficients()
    print(f"Cases: k_n = 1e6 N/m: {by_k[1e6][0]} and {by_k[1e6][1]}; k_n = 1e7 N/m: {by_k[1e7][0]} and {by_k[1e7][1]}.")
    print(f"Extrapolated as q7 + {to8:.4f} (q7 - q6) to 1e8 N/m and q7 + {inf:.4f} (q7 - q6) to a rigid contact.\n")
    print("| quantity | k_n = 1e6 N/m | k_n = 1e7 N/m | change | 1e8 N/m (extrapolated) | rigid (extrapolated) |")
    print("|---|---|---|---|---|---|")
    for (label, a), (_, b) in zip(q6, q7):
        if label.startswith("time step"):
            print(f"| {label} | {a:.6g} | {b:.6g} | | | |")
            continue
        change = f"{100 * (b - a) / a:+.1f} %" if a else ""
        print(f"| {label} | {a:.3g} | {b:.3g} | {change} | {b + to8 * (b - a):.3g} | {b + inf * (b - a):.3g} |")


if __name__ == "__main__":
    main()
