#!/usr/bin/python3
"""check_map.py - tests/MAP.md, the map of the tests against the code, is
true (make lint).

Every file under tests/ must be the first cell of one row of the map's
tables (a row whose first cell is a folder, `tests/fuzz/corpus/`, covers
every file under it); every path in backquotes in a row (a word with a
'/', no glob character) must exist; no file has two rows.  Hidden files
and __pycache__ are not test files.

Usage: check_map.py [--root DIR] [MAP]  (default: tests/MAP.md under DIR).
Prints one line per finding, "MAP:line: reason" (or "tests/...: reason" for
a file without a row), and exits 1 if there was any; exit 0 and one summary
line otherwise.
"""
import argparse
import os
import re
import sys

CODE = re.compile(r"`([^`\s]+)`")


def test_files(root):
    for folder, dirs, files in os.walk(os.path.join(root, "tests")):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d != "__pycache__")
        for name in sorted(files):
            if not name.startswith("."):
                yield os.path.relpath(os.path.join(folder, name), root)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=".")
    ap.add_argument("map", nargs="?")
    a = ap.parse_args()
    path = a.map or os.path.normpath(os.path.join(a.root, "tests", "MAP.md"))
    findings, rows = [], {}
    with open(path, encoding="utf-8") as f:
        for no, line in enumerate(f, 1):
            if not line.startswith("|"):
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            first = CODE.fullmatch(cells[0]) if cells else None
            if first is None:
                continue  # a header or a separator row
            entry = first.group(1)
            if entry in rows:
                findings.append(f"{path}:{no}: {entry} has a row already (line {rows[entry]})")
            rows[entry] = no
            for word in CODE.findall(line):
                if "/" in word and not any(c in word for c in "*?[") and \
                        not os.path.exists(os.path.join(a.root, word)):
                    findings.append(f"{path}:{no}: {word} does not exist")
    folders = [e for e in rows if e.endswith("/")]
    n = 0
    for rel in test_files(a.root):
        n += 1
        if rel not in rows and not any(rel.startswith(d) for d in folders):
            findings.append(f"{rel}: not in {path} (add a row: the module it tests)")
    for f in findings:
        print(f)
    if findings:
        return 1
    print(f"check_map: {n} test files, each in {path}, every path there")
    return 0


if __name__ == "__main__":
    sys.exit(main())
