#!/usr/bin/env python3
"""Lengths of the C++ functions under the given folders (default: src), longest first.

A function is a brace block whose header (the text since the previous ';', '{' or '}' at the same
depth) ends in a parameter list, optionally followed by qualifiers, a trailing return type or a
constructor's initialiser list; its length runs from the line of its name to its closing brace.
Lambdas and blocks inside a function count as part of it. With --max N, exits 1 when any function
is longer than N lines (the limit docs/ARCHITECTURE.md states), naming each.
"""
import argparse
import pathlib
import re
import sys

QUALIFIED_END = re.compile(
    r"\)\s*(?:const|override|final|noexcept(?:\([^)]*\))?|mutable|volatile|&|&&|\s)*"
    r"(?:->\s*[\w:<>,\s*&]+)?\s*$")
CTOR_INIT = re.compile(r"\)\s*(?:noexcept\s*)?:\s*[\w:]+\s*[({]")
NOT_FUNCTION = re.compile(r"^\s*(?:template\s*<.*>\s*)?(?:class|struct|union|enum|namespace)\b|=\s*$|\b(?:if|for|while|switch|catch|do|else)\b")


def strip(text):
    """Blanks comments, string and character literals (keeping newlines) so braces in them don't count."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            j = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
            out.append(c)  # a digit separator (100'000)
            i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (j + 1 - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    text = strip(path.read_text(encoding="utf-8", errors="replace"))
    text = re.sub(r"^[ \t]*#.*$", lambda m: " " * len(m.group(0)), text, flags=re.M)
    stack = []  # (is_function, start_line) per open brace
    header_start = 0
    result = []
    line = 1
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c == "{":
            inside = any(f for f, _ in stack)
            header = text[header_start:i]
            is_fn = (not inside and not NOT_FUNCTION.search(header)
                     and (QUALIFIED_END.search(header) or CTOR_INIT.search(header)))
            lead = len(header) - len(header.lstrip())  # from the header's first non-blank line
            start = line - header[lead:].count("\n")
            stack.append((bool(is_fn), start))
            header_start = i + 1
        elif c == "}":
            if stack:
                is_fn, start = stack.pop()
                if is_fn:
                    result.append((line - start + 1, start, line))
            header_start = i + 1
        elif c == ";":
            header_start = i + 1
    return result


def name_at(path, line):
    src = path.read_text(encoding="utf-8", errors="replace").split("\n")
    chunk = " ".join(src[line - 1:line + 3])
    m = re.search(r"([~\w:]+(?:<[^>]*>)?)\s*\(", chunk)
    return m.group(1) if m else "?"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("roots", nargs="*", default=["src"])
    ap.add_argument("--max", type=int, help="exit 1 if a function is longer than this")
    ap.add_argument("--top", type=int, default=10, help="list this many (default 10)")
    args = ap.parse_args()
    found = []
    for root in args.roots:
        for p in sorted(pathlib.Path(root).rglob("*")):
            if p.suffix in (".cpp", ".hpp", ".h", ".cc"):
                found += [(n, str(p), s, name_at(p, s)) for n, s, _ in functions(p)]
    found.sort(reverse=True)
    for n, p, s, name in found[: args.top]:
        print(f"{n:5d}  {p}:{s}  {name}")
    if args.max is not None:
        over = [f for f in found if f[0] > args.max]
        if over:
            print(f"{len(over)} function(s) longer than {args.max} lines:", file=sys.stderr)
            for n, p, s, name in over:
                print(f"  {p}:{s}: {name} is {n} lines", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
