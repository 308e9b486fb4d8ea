#!/usr/bin/env python3
"""Writes what bench_flume.in reads, from a talus run of the flume workload and its settled hopper.

usage: prepare.py TALUS_RUN_DIR SETTLED_STATE_CSV SKIN_M OUT_DIR

TALUS_RUN_DIR is any talus run of the flume configuration (the fill or a flow run): its
config.resolved.toml gives the contact law, the time step and the stage times, and its first walls
snapshot (vtk/walls_000000.vtp) the plates' corners, exactly as talus built them
(src/scenario/flume.cpp, plan_base). SKIN_M is the skin `talus check` prints. Writes to OUT_DIR:

  <wall>.stl         each plate but the gate in ASCII STL (tiles of two triangles), cut to y in
                     [0, width]: LIGGGHTS copies a mesh across the periodic y boundary itself, so
                     a plate that spanned the width plus a margin (as talus's do) would meet a
                     particle near y = 0 or y = width twice, once as itself and once as its
                     periodic image (measured: twice the normal force within a margin of either
                     edge); cut to the width, it meets every particle once
  flume.data         the settled hopper (ids, positions, radii, velocities and spins of the CSV;
                     the density of the particle material), the box of talus's domain
  flume_setup.in     the variables and the mesh fixes bench_flume.in includes
"""
import base64
import math
import re
import struct
import sys
import tomllib
from pathlib import Path

TILE = 0.1  # m, the longest tile of a plate (below)
WALLS = ["base", "hopper_back", "gate", "barrier", "deflector"]  # plan_base's order


def vtp_array(text, name):
    """A binary DataArray of a talus .vtp (base64 of an 8-byte length, then base64 of the data)."""
    m = re.search(r'Name="%s"[^>]*>\s*(\S+)\s*</DataArray>' % name, text)
    if not m:
        sys.exit(f"prepare.py: no DataArray {name} in the walls snapshot")
    blob = m.group(1)
    n = struct.unpack("<Q", base64.b64decode(blob[:12]))[0]
    return base64.b64decode(blob[12:])[:n]


def plates(run_dir):
    text = (run_dir / "vtk" / "walls_000000.vtp").read_text()
    raw = vtp_array(text, "Points")
    pts = struct.unpack("<%dd" % (len(raw) // 8), raw)
    pts = [pts[i:i + 3] for i in range(0, len(pts), 3)]
    idx = vtp_array(text, "wall_index")
    idx = struct.unpack("<%di" % (len(idx) // 4), idx)
    if len(pts) != 4 * len(idx) or list(idx) != list(range(len(idx))) or len(idx) not in (4, 5):
        sys.exit("prepare.py: the walls snapshot is not the flume's 4 or 5 rectangles")
    return {WALLS[i]: pts[4 * i:4 * i + 4] for i in idx}


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    run_dir, settled, skin, out = Path(sys.argv[1]), Path(sys.argv[2]), float(sys.argv[3]), Path(sys.argv[4])
    out.mkdir(parents=True, exist_ok=True)
    cfg = tomllib.loads((run_dir / "config.resolved.toml").read_text())
    f = cfg["flume"]
    width, r = f["width"], f["radius"]
    delta = 2 * r
    density = next(m["density"] for m in cfg["material"] if m["name"] == f["material"])
    contact = {}
    for c in cfg["contact"]:
        other = [m for m in c["materials"] if m != f["material"]] or [f["material"]]
        contact["pp" if other[0] == f["material"] else "pw"] = c
    for k, c in contact.items():
        # The mapping below holds for this law only (bench/README.md, the chute benchmark).
        want = {"normal": "hooke", "rolling": "cdt", "tangential_damping": True, "tensile_damping": True,
                "rolling_damping": 0.0, "rolling_lever": "effective_radius"}
        bad = {key: c.get(key) for key, v in want.items() if c.get(key) != v}
        if bad:
            sys.exit(f"prepare.py: contact {c['materials']} has {bad}: bench_flume.in maps {want} only")

    walls = plates(run_dir)
    for name, p in walls.items():
        if name == "gate":
            continue
        ys = sorted({q[1] for q in p})
        if len(ys) != 2 or not (ys[0] < 0 < width < ys[1]):
            sys.exit(f"prepare.py: wall {name} does not span the width ({ys})")
        cut = [(q[0], 0.0 if q[1] == ys[0] else width, q[2]) for q in p]
        # cut[0] -> cut[1] runs along the side view (edge a), cut[0] -> cut[3] across the width
        a = [cut[1][i] - cut[0][i] for i in range(3)]
        b = [cut[3][i] - cut[0][i] for i in range(3)]
        n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        ln = math.sqrt(sum(x * x for x in n))
        # In tiles of at most TILE along edge a, two triangles each: LIGGGHTS 3.8 stops with
        # "assertion failed (region_neighbor_list_I.h:165)" at the first step on a triangle much
        # longer than wide (a 0.4 m x 0.0333 m rectangle as two triangles; 0.2 m runs). The tiles
        # are coplanar, which LIGGGHTS treats as one surface: a sphere on a seam meets it once
        # (measured; only a centre within 1e-8 m of a seam's end on the periodic boundary met it
        # twice). The ends of the tiles are the plate's corners to the bit.
        tiles = max(1, math.ceil(math.sqrt(sum(x * x for x in a)) / TILE - 1e-9))
        lerp = lambda p0, p1, t: tuple(p0[i] * (1 - t) + p1[i] * t for i in range(3))
        with open(out / f"{name}.stl", "w") as s:
            s.write(f"solid {name}\n")
            for k in range(tiles):
                t0, t1 = k / tiles, (k + 1) / tiles
                q0, q1 = lerp(cut[0], cut[1], t0), lerp(cut[0], cut[1], t1)
                q3, q2 = lerp(cut[3], cut[2], t0), lerp(cut[3], cut[2], t1)
                for tri in ((q0, q1, q2), (q0, q2, q3)):
                    s.write(" facet normal %r %r %r\n  outer loop\n" % tuple(x / ln for x in n))
                    for v in tri:
                        s.write("   vertex %r %r %r\n" % v)
                    s.write("  endloop\n endfacet\n")
            s.write(f"endsolid {name}\n")
    # sanity: the walls are where plan_base puts them
    x_back = walls["hopper_back"][0][0]
    assert all(q[0] == 0 for q in walls["gate"]) and all(q[2] == 0 for q in walls["base"])
    assert all(q[0] == x_back for q in walls["hopper_back"]) and x_back == -f["hopper_length"]
    gate_top = max(q[2] for q in walls["gate"])
    assert min(q[2] for q in walls["gate"]) == 0

    # talus's domain (plan_base): x from the hopper's back less two diameters to the channel end,
    # z from two diameters below the base to 0.5 m above the highest wall; y periodic over the width.
    x_lo, x_hi = x_back - 2 * delta, f["gate_to_barrier"] + f["channel_after_barrier"]
    z_lo, z_hi = -2 * delta, max(q[2] for p in walls.values() for q in p) + 0.5

    rows = settled.read_text().splitlines()
    head = rows[0].split(",")
    col = {k: i for i, k in enumerate(head)}
    with open(out / "flume.data", "w") as d:
        d.write(f"talus flume workload: settled hopper from {settled}\n\n{len(rows) - 1} atoms\n2 atom types\n\n")
        d.write(f"{x_lo!r} {x_hi!r} xlo xhi\n0.0 {width!r} ylo yhi\n{z_lo!r} {z_hi!r} zlo zhi\n\nAtoms\n\n")
        vel = []
        for line in rows[1:]:
            v = line.split(",")
            g = lambda k: v[col[k]] if k in col else "0"
            d.write(f"{v[col['id']]} 1 {2 * float(g('radius_m'))!r} {density!r} {g('x_m')} {g('y_m')} {g('z_m')}\n")
            vel.append(f"{v[col['id']]} {g('vx_m_s')} {g('vy_m_s')} {g('vz_m_s')} {g('wx_rad_s')} {g('wy_rad_s')} {g('wz_rad_s')}\n")
            if not (x_back < float(g("x_m")) < 0 and 0 < float(g("z_m")) < gate_top):
                sys.exit(f"prepare.py: particle {v[col['id']]} is outside the hopper")
        d.write("\nVelocities\n\n" + "".join(vel))

    # contact law as hooke/stiffness (absolute_damping off: the damping force is gamma m_eff v_n):
    # gamma = 2 zeta sqrt(k_n / m_eff), zeta = -ln e / sqrt(pi^2 + ln^2 e); m_eff = m/2 between
    # two spheres, m against a wall; gammat = gamman (talus tangential_damping).
    m = density * 4.0 / 3.0 * math.pi * r ** 3
    def gamma(c, meff):
        ln_e = math.log(c["restitution"])
        zeta = -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)
        return 2 * zeta * math.sqrt(c["normal_stiffness"] / meff)
    pp, pw = contact["pp"], contact["pw"]
    mat = lambda a, b: f"peratomtypepair 2 {a!r} {b!r} {b!r} {b!r}"
    dt = cfg["simulation"]["time_step"]
    slope = math.radians(f["slope_deg"])
    with open(out / "flume_setup.in", "w") as s:
        s.write(f"# written by prepare.py from {run_dir}/config.resolved.toml and its walls snapshot\n")
        s.write(f"variable dt equal {dt!r}\nvariable skin equal {skin!r}\n")
        s.write(f"variable g equal {f['gravity']!r}\n")
        s.write(f"variable slope_rad equal {slope!r}\n")
        s.write(f"variable gx_slope equal {math.sin(slope)!r}\nvariable gz_slope equal {-math.cos(slope)!r}\n")
        s.write(f"variable tilt_steps equal {round(f['tilt_duration'] / dt)}\n")
        s.write(f"variable hold_steps equal {round(f['tilt_hold'] / dt)}\n")
        s.write(f"variable out_steps equal {round(cfg['output']['interval'] / dt)}\n")
        s.write(f"variable x_foot equal {f['gate_to_barrier']!r}\n")
        s.write(f"fix m_kn all property/global kn {mat(pp['normal_stiffness'], pw['normal_stiffness'])}\n")
        s.write(f"fix m_kt all property/global kt {mat(pp['tangential_stiffness'], pw['tangential_stiffness'])}\n")
        s.write(f"fix m_gn all property/global gamman {mat(gamma(pp, m / 2), gamma(pw, m))}\n")
        s.write(f"fix m_gt all property/global gammat {mat(gamma(pp, m / 2), gamma(pw, m))}\n")
        s.write(f"fix m_cf all property/global coefficientFriction {mat(pp['friction'], pw['friction'])}\n")
        s.write(f"fix m_rf all property/global coefficientRollingFriction {mat(pp['rolling_friction'], pw['rolling_friction'])}\n")
        # LIGGGHTS 3.8 takes one mesh wall/gran fix only ("More than one wall of type 'mesh' is
        # not supported"): the gate, which must go alone, is the plane x = 0, a primitive wall.
        # Every particle lies in the hopper (x < 0, 0 < z < the gate's top, checked above) while
        # the gate stands, so the plane meets each as the plate would (its face; no edge is in
        # reach), and unfixing it leaves the mesh walls' contact histories as they are.
        fixed = [w for w in walls if w != "gate"]
        for w in fixed:
            s.write(f"fix {w} all mesh/surface file {w}.stl type 2\n")
        s.write("fix walls all wall/gran model hooke/stiffness tangential history rolling_friction cdt "
                f"mesh n_meshes {len(fixed)} meshes {' '.join(fixed)}\n")
        s.write("fix gate all wall/gran model hooke/stiffness tangential history rolling_friction cdt "
                "primitive type 2 xplane 0.0\n")


main()
