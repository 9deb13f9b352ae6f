"""test_install.py - cavsim as a user installs it, every install under a
temporary directory (nothing into the system):
  - `make install PREFIX=tmp`: the library with its soname links, the
    header, cavsim.pc, the scenarios and the SUMO networks;
  - a C program built with `cc prog.c $(pkg-config --cflags --libs cavsim)`
    runs a scenario from the install's datadir and gets the package's TTS;
  - `pip install --no-build-isolation .` into a fresh venv made with
    --system-site-packages, then the package imported and run from another
    directory (a scenario by name, a SUMO run whose network comes from the
    install, not the working directory);
  - the package on a make-installed library (CAVSIM_LIB) finds the data of
    that prefix; importing it leaves os.environ as it was."""
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT, BUILD
import cavsim
from cavsim import _paths

SUMO_SHORT = {"duration_h": 0.05, "wave_start_max_h": 0.05}


def clean_env(**extra):
    """The environment of a user's shell: none of the tests' variables."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("CAVSIM_LIB", "CAVSIM_DATA", "PYTHONPATH", "CAVSIM_SUMO_LIBDIR")}
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    p = tmp_path_factory.mktemp("prefix")
    subprocess.run(["make", "-s", "-C", ROOT, "install", f"PREFIX={p}", f"BUILD={BUILD}"],
                   check=True, capture_output=True)
    return p


def test_make_install_layout(prefix):
    lib = prefix / "lib"
    assert os.readlink(lib / "libcavsim.so") == "libcavsim.so.1"
    assert os.readlink(lib / "libcavsim.so.1") == "libcavsim.so.1.0"
    assert (lib / "libcavsim.so.1.0").is_file()
    soname = subprocess.run(["readelf", "-d", str(lib / "libcavsim.so.1.0")], check=True,
                            capture_output=True, text=True).stdout
    assert "Library soname: [libcavsim.so.1]" in soname
    for backend in ("libsumo", "traci"):
        assert (lib / "cavsim" / f"cavsim-sumo-{backend}.so").is_file()
    assert (prefix / "include" / "cavsim.h").read_bytes() == \
        open(os.path.join(ROOT, "include", "cavsim.h"), "rb").read()
    share = prefix / "share" / "cavsim"
    assert sorted(p.name for p in (share / "scenarios").iterdir()) == \
        sorted(f for f in os.listdir(os.path.join(ROOT, "scenarios")) if f.endswith(".ini"))
    for f in ("freeway.net.xml", "vtypes.add.xml", "vtypes_field.add.xml", "gui.view.xml",
              "ring.net.xml"):
        assert (share / "sumo" / f).is_file(), f
    pc = (lib / "pkgconfig" / "cavsim.pc").read_text()
    assert f"prefix={prefix}\n" in pc and f"datadir={share}\n" in pc


PROG = r"""
#include <stdio.h>
#include <cavsim.h>
int main(int argc, char **argv)
{
    char err[512];
    cavsim_sim *sim;
    const char *set[] = {"seed=3"};
    if (cavsim_version_number() != CAVSIM_VERSION_NUMBER)
        return 3;
    if (cavsim_open(argv[1], NULL, set, 1, &sim, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    int rc = cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "adaptive", NULL);
    if (rc == CAVSIM_OK)
        rc = cavsim_run(sim);
    double tts = 0.0;
    if (rc == CAVSIM_OK)
        rc = cavsim_finish(sim);
    if (rc == CAVSIM_OK)
        rc = cavsim_result_value(sim, cavsim_result_index("tts_veh_h"), &tts);
    if (rc == CAVSIM_OK)
        printf("%.17g\n", tts);
    else
        fprintf(stderr, "%s\n", cavsim_errmsg(sim));
    cavsim_close(&sim);
    return rc == CAVSIM_OK ? 0 : 2;
}
"""


def test_c_program_built_with_pkg_config(prefix, tmp_path):
    (tmp_path / "prog.c").write_text(PROG)
    env = clean_env(PKG_CONFIG_PATH=str(prefix / "lib" / "pkgconfig"))
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "cavsim"], env=env, check=True,
                           capture_output=True, text=True).stdout.split()
    assert f"-I{prefix}/include" in flags and "-lcavsim" in flags
    subprocess.run(["cc", "-std=c11", "-Wall", "-Werror", "prog.c", "-o", "prog", *flags],
                   cwd=tmp_path, env=env, check=True)
    datadir = subprocess.run(["pkg-config", "--variable=datadir", "cavsim"], env=env,
                             check=True, capture_output=True, text=True).stdout.strip()
    r = subprocess.run(["./prog", f"{datadir}/scenarios/short.ini"], cwd=tmp_path,
                       env=clean_env(LD_LIBRARY_PATH=str(prefix / "lib")), capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    # the installed library runs the checkout's scenario as the package does
    assert float(r.stdout) == cavsim.run("scenarios/short.ini", seed=3)["tts_veh_h"]


USER = r"""
import json, os, sys
before = dict(os.environ)
import cavsim
import cavsim.env, cavsim.multi
out = {"file": cavsim.__file__, "dirs": cavsim.data_dirs(), "env_same": dict(os.environ) == before,
       "cwd": os.getcwd(), "tts": cavsim.run("short", seed=3)["tts_veh_h"],
       "paper": cavsim.run("paper.ini", seed=30, case="none")["tts_veh_h"]}
if len(sys.argv) > 1:
    sumo = cavsim.run("short", seed=3, case="none", plant="sumo", overrides=json.loads(sys.argv[1]))
    out["sumo_tts"] = sumo["tts_veh_h"]
print(json.dumps(out))
"""


def run_user(python, cwd, env, *args):
    r = subprocess.run([python, "-c", USER, *args], cwd=cwd, env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_pip_install_into_a_venv_and_import_from_elsewhere(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True, capture_output=True)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation",
                          "--no-index", "--no-cache-dir", ROOT], env=clean_env(BUILD=BUILD),
                         capture_output=True, text=True, timeout=900)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    got = run_user(str(venv / "bin" / "python"), elsewhere, clean_env(HOME=str(tmp_path)),
                   json.dumps(SUMO_SHORT))
    site = str(venv / "lib")
    assert got["file"].startswith(site)  # the venv's copy, not the checkout's
    assert got["dirs"]["library"].startswith(site) and got["dirs"]["sumo"].startswith(site)
    assert got["dirs"]["scenarios"].startswith(site)
    assert got["env_same"] and got["cwd"] == str(elsewhere)
    assert got["tts"] == cavsim.run("scenarios/short.ini", seed=3)["tts_veh_h"]
    assert got["paper"] == cavsim.run("scenarios/paper.ini", seed=30, case="none")["tts_veh_h"]
    assert got["sumo_tts"] > 0
    assert not (elsewhere / "build").exists()  # nothing built relative to the working directory


def test_package_on_a_make_installed_library(prefix, tmp_path):
    lib = prefix / "lib" / "libcavsim.so.1"
    env = clean_env(CAVSIM_LIB=str(lib), PYTHONPATH=os.path.join(ROOT, "python"))
    got = run_user(sys.executable, tmp_path, env, json.dumps(SUMO_SHORT))
    share = prefix / "share" / "cavsim"
    assert got["dirs"] == {"library": str(prefix / "lib" / "libcavsim.so.1.0"),
                           "scenarios": str(share / "scenarios"), "sumo": str(share / "sumo")}
    assert got["env_same"]
    assert got["tts"] == cavsim.run("scenarios/short.ini", seed=3)["tts_veh_h"]
    # short.ini's 2 km network was built beside the installed one, none in the cwd
    assert (share / "sumo" / "freeway_2000m.net.xml").is_file()
    assert not (tmp_path / "build").exists()


def test_cavsim_data_overrides_and_unknown_names(tmp_path):
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "mine.ini").write_text(
        open(os.path.join(ROOT, "scenarios", "short.ini")).read())
    env = clean_env(CAVSIM_DATA=str(tmp_path), PYTHONPATH=os.path.join(ROOT, "python"),
                    CAVSIM_LIB=os.environ["CAVSIM_LIB"])
    code = ("import cavsim; print(cavsim.scenarios(), cavsim.run('mine', seed=3)['tts_veh_h']);"
            "cavsim.run('paper')")
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True,
                       text=True)
    assert r.stdout.startswith("['mine'] ")  # only CAVSIM_DATA's scenarios
    assert float(r.stdout.split()[1]) == cavsim.run("scenarios/short.ini", seed=3)["tts_veh_h"]
    assert r.returncode != 0 and "paper" in r.stderr and "CavsimError" in r.stderr


def test_read_only_network_directory_is_copied_to_the_cache(tmp_path, monkeypatch):
    src = tmp_path / "share" / "sumo"
    src.mkdir(parents=True)
    for f in ("freeway.net.xml", "vtypes.add.xml"):
        (src / f).write_text(f"<{f}/>")
    dirs = _paths.DataDirs(None, str(src))
    assert _paths.sumo_net_dir(dirs) == str(src)  # writable: used in place
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, m: False if str(p) == str(src)
                        else real_access(p, m))  # as for a user under /usr/local (tests run as root)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    got = _paths.sumo_net_dir(dirs)
    assert got == str(tmp_path / "cache" / "cavsim" / "sumo")
    assert sorted(os.listdir(got)) == ["freeway.net.xml", "vtypes.add.xml"]
    assert (tmp_path / "cache" / "cavsim" / "sumo" / "vtypes.add.xml").read_text() == \
        "<vtypes.add.xml/>"


def test_import_sets_no_environment_variable():
    code = ("import os, json; before = dict(os.environ); import cavsim, cavsim.env; "
            "print(json.dumps(dict(os.environ) == before))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       env=clean_env(PYTHONPATH=os.path.join(ROOT, "python"),
                                     CAVSIM_LIB=os.environ["CAVSIM_LIB"]))
    assert r.stdout.strip() == "true", r.stderr


def test_pure_wheel_on_the_loaders_libcavsim(prefix, tmp_path):
    """CAVSIM_NO_BUNDLE=1: a wheel without the library, which then takes
    libcavsim.so.1 from the loader's path (here LD_LIBRARY_PATH; ldconfig
    for /usr/local) and the data beside it, PREFIX/share/cavsim."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True, capture_output=True)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation",
                          "--no-index", "--no-cache-dir", ROOT],
                         env=clean_env(BUILD=BUILD, CAVSIM_NO_BUNDLE="1"),
                         capture_output=True, text=True, timeout=900)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    site = next((venv / "lib").glob("python3*/site-packages/cavsim"))
    assert not (site / "_bundle").exists()
    got = run_user(str(venv / "bin" / "python"), tmp_path,
                   clean_env(LD_LIBRARY_PATH=str(prefix / "lib"), HOME=str(tmp_path)))
    share = prefix / "share" / "cavsim"
    assert got["dirs"] == {"library": str(prefix / "lib" / "libcavsim.so.1.0"),
                           "scenarios": str(share / "scenarios"), "sumo": str(share / "sumo")}
    assert got["tts"] == cavsim.run("scenarios/short.ini", seed=3)["tts_veh_h"]
