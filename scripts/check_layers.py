#!/usr/bin/env python3
"""Checks talus's include graph against its layers (docs/ARCHITECTURE.md, "Layers").

Every `#include "..."` in src/ and apps/ must name a file of the same layer or of a layer below;
third-party headers named in THIRD_PARTY may be included only by the layers listed. Prints each
offending include as file:line with the rule it breaks and exits 1; exits 0 when all hold.

usage: check_layers.py [REPO_ROOT]   (default: the parent of this script's folder)
"""
import pathlib
import re
import sys

# Lowest first. A file may include its own layer and any layer before it in this list.
LAYERS = [
    "core",
    "domain",
    "neighbor",
    "contact",
    "geometry",
    "engine",
    "io",
    "analysis",
    "scenario",
    "study",
    "apps",
]
RANK = {name: i for i, name in enumerate(LAYERS)}

# Third-party headers (by prefix of the <...> name) and the only layers that may include them.
THIRD_PARTY = {
    "toml++/": {"io", "study"},  # the configuration and the study files are TOML
    "CLI/": {"apps"},            # the command line
}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')
SOURCE_SUFFIXES = {".hpp", ".cpp", ".h", ".cc"}


def layer_of(path: pathlib.Path, root: pathlib.Path):
    rel = path.relative_to(root).parts
    if rel[0] == "apps":
        return "apps"
    if rel[0] == "src" and len(rel) > 2:
        return rel[1]
    return None


def check_file(path: pathlib.Path, root: pathlib.Path):
    problems = []
    layer = layer_of(path, root)
    where = path.relative_to(root)
    if layer not in RANK:
        return [f"{where}:1: file in '{layer}', which is no layer (known: {', '.join(LAYERS)})"]
    for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
        m = INCLUDE.match(line)
        if not m:
            continue
        quote, name = m.groups()
        if quote == "<":
            for prefix, allowed in THIRD_PARTY.items():
                if name.startswith(prefix) and layer not in allowed:
                    problems.append(f"{where}:{number}: #include <{name}>: only {', '.join(sorted(allowed))} "
                                    f"may include {prefix}* (rule: third-party headers stay in their layers)")
            continue
        target = name.split("/")[0] if "/" in name else layer  # a bare name is the file's own folder
        if target not in RANK:
            problems.append(f'{where}:{number}: #include "{name}": \'{target}\' is no layer '
                            f"(rule: includes name a layer's folder: {', '.join(LAYERS)})")
        elif RANK[target] > RANK[layer]:
            problems.append(f'{where}:{number}: #include "{name}": {layer} includes {target}, a layer above it '
                            f"(rule: {' < '.join(LAYERS)})")
    return problems


def main(argv):
    root = pathlib.Path(argv[1] if len(argv) > 1 else pathlib.Path(__file__).resolve().parent.parent).resolve()
    files = [p for d in ("src", "apps") for p in sorted((root / d).rglob("*"))
             if p.is_file() and p.suffix in SOURCE_SUFFIXES]
    if not files:
        print(f"check_layers: no sources under {root}/src or {root}/apps", file=sys.stderr)
        return 1
    problems = [p for f in files for p in check_file(f, root)]
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} include(s) break the layer order", file=sys.stderr)
        return 1
    print(f"check_layers: {len(files)} files, every include within the layer order")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
