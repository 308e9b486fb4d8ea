#!/usr/bin/env python3
"""Read a talus VTK output back through VTK's own XML reader and check what it holds.

Usage examples:
  check_vtk.py particles.vtp --points 3 --verts 3 --array speed --min 0 --max 3.0 --array id
  check_vtk.py particles.vtp --expect-array-value speed 0 3.0 --expect-array-value velocity 1 1,2,3
  check_vtk.py walls.vtp --polys 2 --poly-sizes 3,4 --cell-array wall_index
  check_vtk.py series.pvd --datasets 2 --times 0,0.5 --points 3

For a .pvd the XML is parsed here, every referenced file must exist and read, and the dataset
checks (--points, --array, ...) apply to each referenced file. --min/--max bound the --array
named just before them (every component, every point). Values may be negative: "-1,2,-3".
Exit status: 0 all checks pass, 1 a check failed, 2 bad usage or unreadable input, 3 no VTK module.
"""
import argparse
import math
import os
import re
import sys
import xml.etree.ElementTree as ET


def import_vtk():
    try:
        from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
        from vtkmodules.vtkCommonCore import vtkCommand
        return vtkXMLPolyDataReader, vtkCommand
    except ImportError:
        pass
    # python3 may be a virtualenv/pyenv interpreter without the distribution's python3-vtk9;
    # fall back to the system interpreter once.
    system_python = "/usr/bin/python3"
    if (os.environ.get("TALUS_CHECK_VTK_REEXEC") != "1" and os.path.exists(system_python)
            and os.path.realpath(sys.executable) != os.path.realpath(system_python)):
        os.environ["TALUS_CHECK_VTK_REEXEC"] = "1"
        sys.stdout.flush()
        os.execv(system_python, [system_python] + sys.argv)
    print("check_vtk: the Python 'vtk' modules (vtkmodules, package python3-vtk9) are not "
          "importable by " + sys.executable, file=sys.stderr)
    sys.exit(3)


class ArrayAction(argparse.Action):
    """--array NAME: appends {name, min, max}; a following --min/--max bounds this array."""

    def __call__(self, parser, namespace, values, option_string=None):
        arrays = list(getattr(namespace, self.dest) or [])
        arrays.append({"name": values, "min": None, "max": None})
        setattr(namespace, self.dest, arrays)


class BoundAction(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        if not namespace.array:
            parser.error(f"{option_string} must follow an --array NAME")
        namespace.array[-1][option_string.lstrip("-")] = values


class Failures:
    def __init__(self):
        self.messages = []

    def check(self, ok, message):
        if not ok:
            self.messages.append(message)
        return ok


def read_polydata(path):
    """Returns the vtkPolyData of `path`; exits with 2 if VTK cannot read it cleanly."""
    reader_cls, vtk_command = import_vtk()
    if not os.path.isfile(path):
        print(f"check_vtk: {path}: no such file", file=sys.stderr)
        sys.exit(2)
    errors = []
    reader = reader_cls()
    # VTK reports problems through events rather than exceptions; treat any as fatal.
    reader.AddObserver(vtk_command.ErrorEvent, lambda obj, ev: errors.append(ev))
    reader.AddObserver(vtk_command.WarningEvent, lambda obj, ev: errors.append(ev))
    if not reader.CanReadFile(path):
        print(f"check_vtk: {path}: not a VTK XML PolyData file", file=sys.stderr)
        sys.exit(2)
    reader.SetFileName(path)
    reader.Update()
    if errors or reader.GetErrorCode() != 0:
        print(f"check_vtk: {path}: VTK reported {len(errors) or 'an'} error(s) while reading",
              file=sys.stderr)
        sys.exit(2)
    return reader.GetOutput()


def find_array(data, name, where):
    if where in ("point", "any"):
        arr = data.GetPointData().GetArray(name)
        if arr is not None:
            return arr
    if where in ("cell", "any"):
        arr = data.GetCellData().GetArray(name)
        if arr is not None:
            return arr
    return None


def array_values(arr):
    n, k = arr.GetNumberOfTuples(), arr.GetNumberOfComponents()
    return [[arr.GetComponent(i, c) for c in range(k)] for i in range(n)]


def close(a, b, rtol, atol):
    return abs(a - b) <= max(rtol * max(abs(a), abs(b)), atol)


def parse_floats(text, what):
    try:
        return [float(t) for t in text.split(",") if t.strip() != ""]
    except ValueError:
        print(f"check_vtk: {what}: cannot parse '{text}' as comma-separated numbers",
              file=sys.stderr)
        sys.exit(2)


def check_dataset(path, args, fail):
    data = read_polydata(path)
    label = os.path.basename(path)
    if args.points is not None:
        fail.check(data.GetNumberOfPoints() == args.points,
                   f"{label}: {data.GetNumberOfPoints()} points, expected {args.points}")
    if args.verts is not None:
        fail.check(data.GetNumberOfVerts() == args.verts,
                   f"{label}: {data.GetNumberOfVerts()} verts, expected {args.verts}")
    if args.polys is not None:
        fail.check(data.GetNumberOfPolys() == args.polys,
                   f"{label}: {data.GetNumberOfPolys()} polys, expected {args.polys}")
    if args.poly_sizes is not None:
        want = [int(s) for s in parse_floats(args.poly_sizes, "--poly-sizes")]
        polys = data.GetPolys()
        got = [polys.GetCellSize(i) for i in range(polys.GetNumberOfCells())]
        fail.check(got == want, f"{label}: polygon sizes {got}, expected {want}")

    for spec in args.array:
        name = spec["name"]
        arr = find_array(data, name, "point")
        if not fail.check(arr is not None, f"{label}: no point-data array '{name}'"):
            continue
        values = [v for tup in array_values(arr) for v in tup]
        lo, hi = spec["min"], spec["max"]
        if lo is not None and values:
            fail.check(min(values) >= lo,
                       f"{label}: array '{name}' minimum {min(values)!r} < --min {lo!r}")
        if hi is not None and values:
            fail.check(max(values) <= hi,
                       f"{label}: array '{name}' maximum {max(values)!r} > --max {hi!r}")
        fail.check(all(math.isfinite(v) for v in values) or args.allow_nonfinite,
                   f"{label}: array '{name}' holds a non-finite value")
    for name in args.cell_array:
        fail.check(find_array(data, name, "cell") is not None,
                   f"{label}: no cell-data array '{name}'")
    for name, ncomp in args.components:
        arr = find_array(data, name, "any")
        if fail.check(arr is not None, f"{label}: no array '{name}'"):
            fail.check(arr.GetNumberOfComponents() == int(ncomp),
                       f"{label}: array '{name}' has {arr.GetNumberOfComponents()} components, "
                       f"expected {ncomp}")
    for name, index, value in args.expect_array_value:
        want = parse_floats(value, f"--expect-array-value {name}")
        if name == "Points":
            pts = data.GetPoints()
            n = data.GetNumberOfPoints()
            got = list(pts.GetPoint(int(index))) if pts is not None and int(index) < n else None
        else:
            arr = find_array(data, name, "any")
            if not fail.check(arr is not None, f"{label}: no array '{name}'"):
                continue
            i = int(index)
            got = ([arr.GetComponent(i, c) for c in range(arr.GetNumberOfComponents())]
                   if 0 <= i < arr.GetNumberOfTuples() else None)
        if not fail.check(got is not None, f"{label}: '{name}' has no entry {index}"):
            continue
        ok = len(got) == len(want) and all(
            close(g, w, args.rtol, args.atol) for g, w in zip(got, want))
        fail.check(ok, f"{label}: '{name}'[{index}] = {got!r}, expected {want!r} "
                       f"(rtol {args.rtol}, atol {args.atol})")


def check_pvd(path, args, fail):
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        print(f"check_vtk: {path}: not readable XML: {e}", file=sys.stderr)
        sys.exit(2)
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        print(f"check_vtk: {path}: not a VTKFile of type Collection", file=sys.stderr)
        sys.exit(2)
    sets = root.findall("./Collection/DataSet")
    if args.datasets is not None:
        fail.check(len(sets) == args.datasets,
                   f"{path}: {len(sets)} datasets, expected {args.datasets}")
    times = []
    base = os.path.dirname(os.path.abspath(path))
    for ds in sets:
        file_attr, t = ds.get("file"), ds.get("timestep")
        if not fail.check(file_attr is not None, f"{path}: a DataSet has no file attribute"):
            continue
        try:
            times.append(float(t))
        except (TypeError, ValueError):
            fail.check(False, f"{path}: DataSet '{file_attr}' has timestep {t!r}, not a number")
        target = os.path.join(base, file_attr)
        if fail.check(os.path.isfile(target), f"{path}: referenced file '{file_attr}' is missing"):
            check_dataset(target, args, fail)
    fail.check(times == sorted(times), f"{path}: timesteps {times} are not in increasing order")
    if args.times is not None:
        want = parse_floats(args.times, "--times")
        ok = len(times) == len(want) and all(close(a, b, args.rtol, args.atol)
                                             for a, b in zip(times, want))
        fail.check(ok, f"{path}: timesteps {times}, expected {want}")


NUMBER_LIST = re.compile(r"^-[0-9.]")


def protect_negative_values(argv):
    """argparse takes '-1,2,3' for an option; a leading space keeps it a value (float() strips it)."""
    return [" " + a if NUMBER_LIST.match(a) else a for a in argv]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__.split("\n", 1)[1])
    p.add_argument("file", help=".vtp or .pvd file")
    p.add_argument("--points", type=int, help="expected number of points")
    p.add_argument("--verts", type=int, help="expected number of vertex cells")
    p.add_argument("--polys", type=int, help="expected number of polygon cells")
    p.add_argument("--poly-sizes", help="expected vertex count of each polygon, e.g. 3,4")
    p.add_argument("--array", action=ArrayAction, default=[], metavar="NAME",
                   help="a point-data array that must exist (repeatable)")
    p.add_argument("--min", action=BoundAction, type=float,
                   help="every component of the preceding --array is >= this")
    p.add_argument("--max", action=BoundAction, type=float,
                   help="every component of the preceding --array is <= this")
    p.add_argument("--allow-nonfinite", action="store_true",
                   help="do not fail on NaN/inf in --array arrays")
    p.add_argument("--cell-array", action="append", default=[], metavar="NAME",
                   help="a cell-data array that must exist (repeatable)")
    p.add_argument("--components", nargs=2, action="append", default=[], metavar=("NAME", "K"),
                   help="array NAME has K components (repeatable)")
    p.add_argument("--expect-array-value", nargs=3, action="append", default=[],
                   metavar=("NAME", "INDEX", "VALUE"),
                   help="tuple INDEX of array NAME (or 'Points') equals VALUE; comma-separate "
                        "components, e.g. 1,2,3 (repeatable)")
    p.add_argument("--rtol", type=float, default=1e-12, help="relative tolerance (default 1e-12)")
    p.add_argument("--atol", type=float, default=0.0, help="absolute tolerance (default 0)")
    p.add_argument("--datasets", type=int, help=".pvd: expected number of DataSet entries")
    p.add_argument("--times", help=".pvd: expected timesteps, comma-separated")
    args = p.parse_args(protect_negative_values(sys.argv[1:] if argv is None else argv))

    fail = Failures()
    if args.file.endswith(".pvd"):
        check_pvd(args.file, args, fail)
    else:
        if args.datasets is not None or args.times is not None:
            p.error("--datasets/--times apply to .pvd files only")
        check_dataset(args.file, args, fail)
    if fail.messages:
        for m in fail.messages:
            print("check_vtk: FAIL: " + m, file=sys.stderr)
        return 1
    print(f"check_vtk: OK: {args.file}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
