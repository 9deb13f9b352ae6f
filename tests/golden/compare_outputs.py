#!/usr/bin/python3
"""tests/golden/compare_outputs.py A B: are two trees of cavsim outputs
(tests/golden/make_outputs.sh) the same, file by file?

Every file must exist in both and be byte-identical once the fields that
name the build or the wall clock are set aside: the CSV columns wall_s and
cavsim_version, a sweep's row order (rows arrive as jobs finish), *.meta's
command line and build, the version/commit in params.ini's first line,
*.lock (a pid) and stderr.txt (timings, progress).  Prints each difference and
exits 1 if there is any, else prints how many files matched."""
import csv, os, re, sys

VOLATILE_META = ("command=", "cavsim_commit=", "cavsim_version=")
VOLATILE_COLUMNS = {"wall_s", "cavsim_version", "version", "commit"}
BUILD_TEXT = re.compile(r"cavsim [0-9.]+ \(commit [0-9a-f]+(-dirty)?\)|[0-9]+\.[0-9]+ [0-9a-f]{12}(-dirty)?")


def normalised(path):
    with open(path, newline="") as f:
        text = f.read()
    if path.endswith(".csv") and text and not text.startswith("#"):
        rows = list(csv.reader(text.splitlines()))
        keep = [i for i, h in enumerate(rows[0]) if h not in VOLATILE_COLUMNS]
        body = sorted(",".join(r[i] for i in keep if i < len(r)) for r in rows[1:])
        return "\n".join([",".join(rows[0][i] for i in keep)] + body)  # a sweep's rows come in finishing order
    if path.endswith(".meta"):
        return "\n".join(l for l in text.splitlines() if not l.startswith(VOLATILE_META))
    return BUILD_TEXT.sub("BUILD", text)


def files(top):
    found = set()
    for d, _, names in os.walk(top):
        for n in names:
            rel = os.path.relpath(os.path.join(d, n), top)
            if rel != "stderr.txt" and not rel.endswith(".lock"):
                found.add(rel)
    return found


def main(a, b):
    fa, fb = files(a), files(b)
    bad = [f"only in {a}: {f}" for f in sorted(fa - fb)] + [f"only in {b}: {f}" for f in sorted(fb - fa)]
    for rel in sorted(fa & fb):
        if normalised(os.path.join(a, rel)) != normalised(os.path.join(b, rel)):
            bad.append(f"differs: {rel}")
    for line in bad:
        print(line)
    print(f"{len(fa & fb) - sum(1 for x in bad if x.startswith('differs'))} files identical, {len(bad)} differences")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
