#!/usr/bin/env python3
"""The house's room sizes: Rust functions longer than 80 lines and files longer than 800.

    scripts/sizes.py [ROOT]        # default: the repository this script is in

A function runs from its `fn` line to the line that closes its body (brace counting that
skips strings, chars and comments); tests count too, since a reader has to hold them as well.
Prints each function and file over its limit, longest first, then the two counts.
"""

import re
import sys
from pathlib import Path

FN_LIMIT = 80
FILE_LIMIT = 800
FN = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?(extern\s+\"C\"\s+)?fn\s+(\w+)")


def strip(line, state):
    """The line with strings, chars and comments blanked; `state` carries a block comment."""
    out, i, n = [], 0, len(line)
    while i < n:
        if state["block"]:
            j = line.find("*/", i)
            if j < 0:
                return "".join(out), state
            state["block"], i = False, j + 2
            continue
        c = line[i]
        if line.startswith("//", i):
            break
        if line.startswith("/*", i):
            state["block"], i = True, i + 2
            continue
        if c == '"':
            j = i + 1
            while j < n and line[j] != '"':
                j += 2 if line[j] == "\\" else 1
            i = j + 1
            continue
        if c == "'" and re.match(r"'(\\.|[^\\'])'", line[i:]):
            i += len(re.match(r"'(\\.|[^\\'])'", line[i:]).group(0))
            continue
        out.append(c)
        i += 1
    return "".join(out), state


def functions(path):
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    state = {"block": False}
    clean = []
    for line in lines:
        text, state = strip(line, state)
        clean.append(text)
    found = []
    for k, line in enumerate(clean):
        m = FN.match(line)
        if not m:
            continue
        depth, opened = 0, False
        for j in range(k, len(clean)):
            if not opened and ";" in clean[j] and "{" not in clean[j]:
                break  # a declaration without a body (a trait's)
            depth += clean[j].count("{") - clean[j].count("}")
            opened = opened or "{" in clean[j]
            if opened and depth <= 0:
                found.append((j - k + 1, m.group(7), k + 1))
                break
    return len(lines), found


def main():
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent
    long_fns, long_files = [], []
    for path in sorted(root.rglob("*.rs")):
        rel = path.relative_to(root)
        if rel.parts[0] in ("target", ".git") or "target" in rel.parts:
            continue
        n, fns = functions(path)
        if n > FILE_LIMIT:
            long_files.append((n, str(rel)))
        long_fns += [(length, f"{rel}:{line} {name}") for length, name, line in fns if length > FN_LIMIT]
    for length, where in sorted(long_fns, reverse=True):
        print(f"fn   {length:5}  {where}")
    for n, where in sorted(long_files, reverse=True):
        print(f"file {n:5}  {where}")
    print(f"functions over {FN_LIMIT} lines: {len(long_fns)}")
    print(f"files over {FILE_LIMIT} lines: {len(long_files)}")


if __name__ == "__main__":
    main()
