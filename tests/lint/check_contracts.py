#!/usr/bin/python3
"""check_contracts.py - two rules of the plug-in contracts (make lint).

1. No .c file in src/ is over MAX_LINES (700) lines: a file holds one
   concern (docs/ARCHITECTURE.md).  Tables of data aside: the lines between
   a line holding "lint: data table begin" and one holding "lint: data table
   end" (in comments) are not counted.
2. No plant's name is compared outside src/plant/: the layers above ask the
   registry (src/plant/plant_registry.h) for a plant and its capabilities.
   A string literal that is a plant's name ("ctm", "sumo": the names of
   src/plant/plant_registry.c's table) next to a comparison (strcmp,
   strncmp, ==, !=) in a .c or .h file of src/ outside src/plant/ is a
   finding, unless its line says "lint: plant name" (core/params.c, below
   the registry, lists them itself; test_plant_registry ties the two).

Prints one line per finding, "file:line: reason", and exits 1 if there was
any; exit 0 and one summary line otherwise.
"""
import os
import re
import sys

MAX_LINES = 700
TABLE_BEGIN = "lint: data table begin"
TABLE_END = "lint: data table end"
NAME_OK = "lint: plant name"
KIND = re.compile(r'^\s*\{\s*"([a-z0-9_]+)"\s*,')  # an entry of the registry's table
COMPARE = re.compile(r'\bstrn?cmp\s*\(|[!=]=')


def plant_names(src):
    path = os.path.join(src, "plant", "plant_registry.c")
    names = set()
    with open(path, encoding="utf-8") as f:
        inside = False
        for line in f:
            if "struct plant_kind kinds[]" in line:
                inside = True
            elif inside and line.startswith("};"):
                break
            elif inside:
                m = KIND.match(line)
                if m:
                    names.add(m.group(1))
    return names


def counted_lines(path):
    n, skipping = 0, False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if TABLE_BEGIN in line:
                skipping = True
            elif TABLE_END in line:
                skipping = False
            elif not skipping:
                n += 1
    return n


def check(src):
    findings = []
    names = plant_names(src)
    if not names:
        findings.append(f"{src}/plant/plant_registry.c:0: no plant found in the registry's table")
    literal = re.compile(r'"(' + "|".join(sorted(names)) + r')"') if names else None
    n_files = 0
    for folder, _dirs, files in os.walk(src):
        for name in sorted(files):
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, src)
            if name.endswith(".c"):
                n_files += 1
                n = counted_lines(path)
                if n > MAX_LINES:
                    findings.append(f"{path}:{n}: {n} lines, over {MAX_LINES} (one concern a "
                                    f"file; a table of data goes between '{TABLE_BEGIN}' and "
                                    f"'{TABLE_END}')")
            if not name.endswith((".c", ".h")) or rel.split(os.sep)[0] == "plant" or not literal:
                continue
            with open(path, encoding="utf-8") as f:
                for k, line in enumerate(f, 1):
                    if literal.search(line) and COMPARE.search(line) and NAME_OK not in line:
                        findings.append(f"{path}:{k}: a plant's name compared outside src/plant/ "
                                        "(ask plant_registry.h: plant_find, its caps)")
    for line in findings:
        print(line)
    if findings:
        return 1
    print(f"check_contracts: {n_files} .c files, none over {MAX_LINES} lines; no plant name "
          f"({', '.join(sorted(names))}) compared outside src/plant/")
    return 0


if __name__ == "__main__":
    sys.exit(check(sys.argv[1] if len(sys.argv) > 1 else "src"))
