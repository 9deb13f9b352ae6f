#!/usr/bin/python3
"""make mutants: a mutation check of the test suite (issue 35).

Each line of a list file (tests/mutants/mutants.txt) is one small change to
the source, a realistic one-line bug:

    PATH-OR-GLOB: EXACT TEXT => REPLACEMENT

(the text is everything between the first ": " and " => ", both stripped;
'#' starts a comment line).  For each mutant, in turn: the files matching
the path (a glob, so that a mutant survives a file being split) are
searched for the text; if it occurs exactly once it is replaced, the tree
is built and the tests are run, and the file is put back byte for byte.
A mutant is

    killed      a test failed (or timed out): the first one that did is named
    survived    every test passed: the suite cannot see this bug
    n/a         the text is not found, or found in more than one place
    stillborn   the mutated tree does not build (not counted in the score)

The score is killed / (killed + survived).  Exit status 0 when no mutant
survived, 1 when one did, 2 for a bad list or a tree whose own tests fail
before any mutant (the baseline), 130 when interrupted.

The tree is always restored: after each mutant, on a build failure, on
Ctrl-C, SIGTERM or SIGHUP (the running build or test is stopped first).
Before a file is changed its original bytes are saved under the state
directory; a run stopped by SIGKILL leaves them there, and the next run
puts them back before anything else (and says so).

By default the tree is built into build-mutants/ (the worktree's build/ is
left alone) and the tests are the C unit tests (build-mutants/tests/test_*)
and pytest (tests/python), the first failure ending a mutant's run; the bats
files are not run (they compare a run with itself, or the CLI's text).
--build CMD and --test CMD replace them (run with sh -c in the root; a line
"killer: NAME" printed by CMD names what killed a mutant): tests/mutants.bats
runs the script so on a two-line fixture.
"""
import argparse
import glob
import os
import signal
import subprocess
import sys
import time


class Interrupted(Exception):
    pass


def on_signal(signum, frame):
    raise Interrupted(signal.Signals(signum).name)


def parse_list(path):
    """[(line number, glob, text, replacement)]; exits 2 on a bad line."""
    mutants = []
    with open(path, encoding="utf-8") as f:
        for no, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            where, sep, rest = line.partition(": ")
            parts = rest.split(" => ")
            if not sep or len(parts) != 2 or not parts[0].strip():
                print(f"{path}:{no}: not 'PATH: TEXT => REPLACEMENT'", file=sys.stderr)
                sys.exit(2)
            mutants.append((no, where.strip(), parts[0].strip(), parts[1].strip()))
    return mutants


class State:
    """The saved original of the file being mutated (state_dir/original and
    state_dir/path), so that it can be restored even by the next run."""

    def __init__(self, root, state_dir):
        self.root = root
        self.dir = state_dir
        self.orig = os.path.join(state_dir, "original")
        self.path = os.path.join(state_dir, "path")

    def recover(self):
        if not os.path.exists(self.path):
            return None
        with open(self.path, encoding="utf-8") as f:
            rel = f.read()
        if os.path.exists(self.orig):
            with open(self.orig, "rb") as f:
                data = f.read()
            self._write(rel, data)
        self.clear()
        return rel

    def save(self, rel, data):
        os.makedirs(self.dir, exist_ok=True)
        with open(self.orig, "wb") as f:
            f.write(data)
        with open(self.path + ".tmp", "w", encoding="utf-8") as f:
            f.write(rel)
        os.replace(self.path + ".tmp", self.path)

    def restore(self, rel, data):
        self._write(rel, data)
        with open(os.path.join(self.root, rel), "rb") as f:
            if f.read() != data:
                raise RuntimeError(f"{rel}: not restored")
        self.clear()

    def clear(self):
        for p in (self.path, self.orig):
            if os.path.exists(p):
                os.remove(p)

    def _write(self, rel, data):
        # A new mtime: make rebuilds what was built from the mutant.
        with open(os.path.join(self.root, rel), "wb") as f:
            f.write(data)


class Runner:
    def __init__(self, root, log):
        self.root = root
        self.log = log
        self.child = None

    def run(self, cmd, env=None, timeout=None, shell=False):
        """Run cmd in root, output appended to the log; the exit status, or
        'timeout'.  The child has its own process group, stopped whole on a
        signal or a timeout."""
        with open(self.log, "ab") as out:
            self.child = subprocess.Popen(cmd, cwd=self.root, env=env, shell=shell,
                                          stdout=out, stderr=subprocess.STDOUT,
                                          stdin=subprocess.DEVNULL, start_new_session=True)
            try:
                return self.child.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.stop()
                return "timeout"
            finally:
                self.stop()
                self.child = None

    def stop(self):
        if self.child and self.child.poll() is None:
            try:
                os.killpg(self.child.pid, signal.SIGTERM)
                self.child.wait(timeout=10)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(self.child.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.child.wait()

    def log_killer(self):
        last = None
        with open(self.log, encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.startswith("killer: "):
                    last = line[len("killer: "):].strip()
        return last


def default_build(build):
    """make into build/ (a shell command): the program, the library, every
    C test and the test-only plug-ins (tests/plugins/); and the SUMO networks where the program looks for them by
    default (build/sumo/, made from sumo_net/ only, no C source)."""
    tests = sorted(glob.glob("tests/test_*.c"))
    bins = " ".join(f"{build}/tests/{os.path.basename(t)[:-2]}" for t in tests)
    bins += "".join(f" {build}/tests/plugins/{os.path.basename(c)[:-2]}.so"
                    for c in sorted(glob.glob("tests/plugins/*.c")))
    nets = " ".join(f"build/sumo/{f}" for f in ("freeway.net.xml", "vtypes.add.xml",
                                                  "gui.view.xml", "ring.net.xml", "ring.rou.xml"))
    return (f"make -s -j2 {nets} && "
            f"make -s -j2 BUILD={build} all {build}/libcavsim.so {bins}")


def default_tests(runner, root, build, timeout):
    """The C unit tests (SUMO's last), then pytest; None if all pass, else
    the name of the first that failed."""
    tests = sorted(glob.glob(os.path.join(root, "tests/test_*.c")))
    names = [os.path.basename(t)[:-2] for t in tests]
    names.sort(key=lambda n: n.startswith("test_sumo"))
    env = dict(os.environ, CAVSIM=f"{root}/{build}/cavsim", BUILD=build)
    for i, name in enumerate(names):
        if name.startswith("test_sumo") and not names[i - 1].startswith("test_sumo"):
            if killer := run_pytest(runner, root, build, timeout):
                return killer
        rc = runner.run([f"{build}/tests/{name}"], env=env, timeout=timeout)
        if rc != 0:
            return name + (" (timeout)" if rc == "timeout" else "")
    if not any(n.startswith("test_sumo") for n in names):
        return run_pytest(runner, root, build, timeout)
    return None


def run_pytest(runner, root, build, timeout):
    env = dict(os.environ, CAVSIM=f"{root}/{build}/cavsim", BUILD=build,
               CAVSIM_LIB=f"{root}/{build}/libcavsim.so", PYTHONDONTWRITEBYTECODE="1")
    start = os.path.getsize(runner.log)
    rc = runner.run([sys.executable, "-m", "pytest", "-x", "-q", "-rf", "-p",
                     "no:cacheprovider", "tests/python"], env=env, timeout=timeout)
    if rc == 0:
        return None
    with open(runner.log, encoding="utf-8", errors="replace") as f:
        f.seek(start)
        for line in f:
            if line.startswith("FAILED ") or line.startswith("ERROR "):
                return "pytest " + line.split()[1]
    return "pytest" + (" (timeout)" if rc == "timeout" else "")


def find(root, where, text):
    """[(relative path, occurrences)] of text in the files matching where."""
    hits = []
    for path in sorted(glob.glob(os.path.join(root, where))):
        with open(path, "rb") as f:
            n = f.read().count(text.encode())
        if n:
            hits.append((os.path.relpath(path, root), n))
    return hits


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("list", nargs="?", default=os.path.join(here, "mutants.txt"))
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(here)))
    ap.add_argument("--build-dir", default="build-mutants")
    ap.add_argument("--build", help="build command (sh -c, in the root)")
    ap.add_argument("--test", help="test command (sh -c, in the root)")
    ap.add_argument("--state", help="state directory (default BUILD_DIR/mutant-state)")
    ap.add_argument("--timeout", type=float, default=900.0, help="per test program, s")
    ap.add_argument("--only", help="comma-separated list-file line numbers to run")
    ap.add_argument("--check", action="store_true",
                    help="only say where each mutant applies (nothing built or changed)")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    mutants = parse_list(a.list)
    if a.only:
        keep = {int(x) for x in a.only.split(",")}
        mutants = [m for m in mutants if m[0] in keep]
    if a.check:
        bad = 0
        for no, where, text, _ in mutants:
            hits = find(root, where, text)
            total = sum(n for _, n in hits)
            bad += total != 1
            print(f"{where}:{no}: " + (hits[0][0] if total == 1 else
                                        "n/a (not found)" if total == 0 else
                                        f"n/a (found {total} times)"))
        return 1 if bad else 0
    state_dir = a.state or os.path.join(root, a.build_dir, "mutant-state")
    state = State(root, state_dir)
    os.makedirs(state_dir, exist_ok=True)
    log = os.path.join(state_dir, "log")
    runner = Runner(root, log)
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, on_signal)
    current = None  # (relative path, original bytes) while a mutant is applied
    try:
        rel = state.recover()
        if rel:
            print(f"mutants: {rel} restored from an interrupted run", flush=True)

        def build():
            if a.build:
                return runner.run(a.build, shell=True)
            return runner.run(default_build(a.build_dir), shell=True)

        def test():
            if a.test:
                rc = runner.run(a.test, shell=True, timeout=a.timeout)
                if rc == 0:
                    return None
                return runner.log_killer() or ("test command" + (" (timeout)" if rc == "timeout" else ""))
            return default_tests(runner, root, a.build_dir, a.timeout)

        open(log, "w").close()
        t0 = time.monotonic()
        if build() != 0:
            print(f"mutants: the tree does not build before any mutant (log: {log})")
            return 2
        if (k := test()) is not None:
            print(f"mutants: {k} fails before any mutant (log: {log})")
            return 2
        print(f"mutants: the tree builds and its tests pass ({time.monotonic() - t0:.0f} s)",
              flush=True)
        counts = {"killed": 0, "survived": 0, "n/a": 0, "stillborn": 0}
        for i, (no, where, text, repl) in enumerate(mutants, 1):
            t0 = time.monotonic()
            hits = find(root, where, text)
            total = sum(n for _, n in hits)
            desc = f"{where}:{no}: `{text}` -> `{repl}`"
            head = f"[{i:2d}/{len(mutants)}]"
            if total != 1:
                counts["n/a"] += 1
                why = "not found" if total == 0 else f"found {total} times"
                print(f"{head} n/a        {desc} ({why})", flush=True)
                continue
            rel = hits[0][0]
            with open(os.path.join(root, rel), "rb") as f:
                data = f.read()
            state.save(rel, data)
            current = (rel, data)
            with open(os.path.join(root, rel), "wb") as f:
                f.write(data.replace(text.encode(), repl.encode(), 1))
            open(log, "w").close()
            if build() != 0:
                verdict, by = "stillborn", "(does not build)"
            elif (k := test()) is not None:
                verdict, by = "killed", f"by {k}"
            else:
                verdict, by = "survived", ""
            state.restore(*current)
            current = None
            counts[verdict] += 1
            took = time.monotonic() - t0
            print(f"{head} {verdict:10s} {desc} {by} ({took:.0f} s)".replace("  (", " ("),
                  flush=True)
        scored = counts["killed"] + counts["survived"]
        pct = f" ({100.0 * counts['killed'] / scored:.0f} %)" if scored else ""
        print(f"mutants: score {counts['killed']}/{scored} killed{pct}; "
              f"{counts['survived']} survived, {counts['n/a']} not applicable, "
              f"{counts['stillborn']} did not build")
        # put the build directory back on the unmutated tree
        if not a.build and mutants:
            build()
        return 1 if counts["survived"] else 0
    except Interrupted as e:
        runner.stop()
        if current:
            state.restore(*current)
            print(f"mutants: interrupted ({e}); {current[0]} restored", flush=True)
        else:
            print(f"mutants: interrupted ({e})", flush=True)
        return 130
    finally:
        if current:
            runner.stop()
            state.restore(*current)


if __name__ == "__main__":
    sys.exit(main())
