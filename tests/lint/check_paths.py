#!/usr/bin/python3
"""check_paths.py - every src/ path the text names exists (make lint).

Scans the Markdown files given (docs/*.md, README.md) whole and the
comments of the sources under the src/ trees given (/* */ and // in .c,
.h, .cpp; # in .mk), for words of the form src/DIR/NAME: each must be a
file or folder of the repository (relative to --root, default the current
directory).  A brace list is expanded (src/plant/sumo_shim.{h,cpp} names
two files); a word with a glob character (src/*/*.c) is a pattern, not a
path, and is skipped; so is a path under another project's tree, written
without the src/ prefix.

Prints one line per finding, "file:line: src/... does not exist", and exits
1 if there was any; exit 0 and one summary line otherwise.
"""
import argparse
import os
import re
import sys

PATH = re.compile(r"(?<![\w./-])src/[\w./-]*(?:\{[\w.,/-]+\}[\w./-]*)?[*?\[]?")


def expand(word):
    m = re.search(r"\{([^}]*)\}", word)
    if not m:
        return [word]
    return [word[:m.start()] + alt + word[m.end():] for alt in m.group(1).split(",")]


def c_comments(text):
    """(line, comment text) of the comments of C or C++ text, string and
    character literals skipped."""
    out, i, n, line = [], 0, len(text), 1
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            i = j + 1
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j
            out.append((line, text[i:j]))
            line += text.count("\n", i, j)
            i = j + 2
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append((line, text[i:j]))
            i = j
        else:
            i += 1
    return out


def hash_comments(text):
    return [(no, l[l.index("#"):]) for no, l in enumerate(text.split("\n"), 1) if "#" in l]


def words(chunks):
    for start, chunk in chunks:
        for k, l in enumerate(chunk.split("\n")):
            for m in PATH.finditer(l):
                yield start + k, m.group(0).rstrip(".,:;")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=".")
    ap.add_argument("paths", nargs="+", help="Markdown files and src/ trees")
    a = ap.parse_args()
    findings, files, named = [], 0, 0
    todo = []
    for p in a.paths:
        if os.path.isdir(p):
            for folder, _dirs, names in os.walk(p):
                todo += [os.path.join(folder, x) for x in sorted(names)]
        else:
            todo.append(p)
    for path in todo:
        if path.endswith(".md"):
            with open(path, encoding="utf-8") as f:
                chunks = [(1, f.read())]
        elif path.endswith((".c", ".h", ".cpp")):
            with open(path, encoding="utf-8") as f:
                chunks = c_comments(f.read())
        elif path.endswith(".mk"):
            with open(path, encoding="utf-8") as f:
                chunks = hash_comments(f.read())
        else:
            continue
        files += 1
        for line, word in words(chunks):
            if any(ch in word for ch in "*?["):
                continue
            for target in expand(word):
                named += 1
                if not os.path.exists(os.path.join(a.root, target)):
                    findings.append(f"{path}:{line}: {target} does not exist")
    for f in findings:
        print(f)
    if findings:
        return 1
    print(f"check_paths: {named} src/ paths in {files} files, all there")
    return 0


if __name__ == "__main__":
    sys.exit(main())
