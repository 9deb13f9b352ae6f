"""test_header.py - include/cavsim.h as a C programmer meets it: its own
example compiles with `cc prog.c -lcavsim` and runs (finding 18: the
soname libcavsim.so.1 is there); the library exports exactly the header's
functions, under the version node CAVSIM_1 (the export map lists them by
name); the header's version macros match the library and the Python
package, which refuses a library of another release at import."""
import os
import re
import shutil
import subprocess
import sys

import pytest

from conftest import BUILD, ROOT
import cavsim

HEADER = os.path.join(ROOT, "include", "cavsim.h")
LIBDIR = os.path.join(ROOT, BUILD)
CC = os.environ.get("CC", "cc")


def header_text():
    with open(HEADER) as f:
        return f.read()


def header_functions():
    return sorted(set(re.findall(r"CAVSIM_EXPORT [^;]*?\b(cavsim_[a-z_]+)\(", header_text())))


def example_program():
    """The lines between the header's two rules, without the comment's ' * '."""
    m = re.search(r"\* ---- example ----\n(.*?) \* ---- end of example ----", header_text(), re.S)
    assert m, "the header's example is gone"
    return "\n".join(re.sub(r"^ \*( {4})?", "", line) for line in m.group(1).splitlines()) + "\n"


def test_the_headers_example_compiles_and_runs(tmp_path):
    src = tmp_path / "prog.c"
    src.write_text(example_program())
    exe = tmp_path / "prog"
    cc = subprocess.run([CC, "-std=c11", "-Wall", "-Wextra", "-Werror", "-I", os.path.join(ROOT,
                        "include"), str(src), "-L", LIBDIR, "-lcavsim", "-o", str(exe)],
                        capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    needed = subprocess.run(["readelf", "-d", str(exe)], capture_output=True, text=True).stdout
    assert "[libcavsim.so.1]" in needed  # the soname is what the loader looks for
    env = dict(os.environ, LD_LIBRARY_PATH=LIBDIR)
    run = subprocess.run([str(exe)], cwd=ROOT, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    tts = float(re.fullmatch(r"tts (\S+) veh\*h\n", run.stdout).group(1))
    assert tts > 0.0


def test_the_soname_link_is_built():
    link = os.path.join(LIBDIR, "libcavsim.so.1")
    assert os.path.exists(link)
    assert os.path.samefile(link, os.path.join(LIBDIR, "libcavsim.so"))


def exported():
    out = subprocess.run(["nm", "-D", "--defined-only", os.path.join(LIBDIR, "libcavsim.so")],
                         capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.split()}


def test_exports_are_the_headers_functions_under_cavsim_1():
    syms = exported()
    assert "CAVSIM_1" in syms  # the version node
    names = sorted(s.split("@")[0] for s in syms if s != "CAVSIM_1")
    assert names == header_functions()  # nothing undeclared (cavsim_commit, ...), nothing missing
    assert all(s.endswith("@@CAVSIM_1") for s in syms if s != "CAVSIM_1")


def test_the_export_map_lists_the_header():
    with open(os.path.join(ROOT, "src", "api", "libcavsim.map")) as f:
        text = f.read()
    listed = sorted(re.findall(r"^\s+(cavsim_[a-z_]+);", text, re.M))
    assert listed == header_functions()
    assert "CAVSIM_1 {" in text and "*;" in text


def test_version_macros_match_the_library_and_the_package():
    h = header_text()
    version = re.search(r'#define CAVSIM_VERSION "([^"]+)"', h).group(1)
    number = int(re.search(r"#define CAVSIM_VERSION_NUMBER (\d+)", h).group(1))
    x, y, *z = (int(v) for v in version.split("."))
    assert number == x * 1000000 + y * 1000 + (z[0] if z else 0)
    assert cavsim.version() == version
    assert cavsim._lib.lib.cavsim_version_number() == number
    assert (cavsim._lib.VERSION, cavsim._lib.VERSION_NUMBER) == (version, number)
    codes = dict(re.findall(r"#define CAVSIM_(E[A-Z]+) \((-\d+)\)", h))
    assert codes == {"EINVAL": "-1", "EPARSE": "-2", "EIO": "-3", "ENOMEM": "-4",
                     "EPLANT": "-5", "EMISUSE": "-7", "EINTR": "-8"}  # no ECONFLICT
    lib = cavsim._lib
    assert [lib.EINVAL, lib.EPARSE, lib.EIO, lib.ENOMEM, lib.EPLANT, lib.EMISUSE, lib.EINTR] == \
        [int(codes[k]) for k in ("EINVAL", "EPARSE", "EIO", "ENOMEM", "EPLANT", "EMISUSE",
                                 "EINTR")]


FAKE = "int cavsim_version_number(void) { return %d; }\n"


@pytest.mark.parametrize("body,why", [(FAKE % 999000, "is not the release"),
                                      ("int cavsim_other(void) { return 0; }\n", "older")])
def test_a_library_of_another_release_is_refused_at_import(tmp_path, body, why):
    src = tmp_path / "fake.c"
    src.write_text(body)
    so = tmp_path / "libfake.so"
    subprocess.run([CC, "-shared", "-fPIC", str(src), "-o", str(so)], check=True)
    env = dict(os.environ, CAVSIM_LIB=str(so))
    r = subprocess.run([sys.executable, "-c", "import sys; sys.path.insert(0, 'python'); "
                        "import cavsim"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert r.returncode != 0
    assert "ImportError" in r.stderr and why in r.stderr, r.stderr


@pytest.mark.skipif(not shutil.which("valgrind"), reason="valgrind")
def test_the_example_under_valgrind_loses_nothing(tmp_path):
    """Finding 15 from C: a finished run's result row freed by close."""
    src = tmp_path / "prog.c"
    src.write_text(example_program())
    exe = tmp_path / "prog"
    subprocess.run([CC, "-g", "-I", os.path.join(ROOT, "include"), str(src), "-L", LIBDIR,
                    "-lcavsim", "-o", str(exe)], check=True)
    env = dict(os.environ, LD_LIBRARY_PATH=LIBDIR)
    r = subprocess.run(["valgrind", "--leak-check=full", "--errors-for-leak-kinds=definite",
                        "--error-exitcode=9", str(exe)], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "definitely lost: 0 bytes" in r.stderr or "no leaks are possible" in r.stderr
