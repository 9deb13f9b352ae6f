"""_paths.py - where the package finds the library, the scenarios and the
SUMO networks, so that it works from any directory: in a checkout after
`make`, from a wheel (`pip install .`, which bundles them), or on a
library installed with `make install PREFIX=...`.  Nothing here sets the
environment.

The library: $CAVSIM_LIB, else the wheel's own copy (cavsim/_bundle/lib/),
else build/libcavsim.so of the checkout the package sits in, else
libcavsim.so.1 on the loader's path (LD_LIBRARY_PATH, ldconfig).

The data, found from the library actually loaded (its real path): an
install's PREFIX/share/cavsim (scenarios/ and sumo/) beside PREFIX/lib,
else the checkout's scenarios/ and build/sumo/ beside build/; $CAVSIM_DATA
(a directory with scenarios/ and sumo/) overrides both.

A SUMO plant is given sumo-net-dir=<the data's sumo/> (unless the caller
names a network), so the network never depends on the working directory.
Networks for other road lengths are built on first use beside the
default one; where that directory cannot be written (a system install),
the default network is copied once into $XDG_CACHE_HOME/cavsim/sumo
(~/.cache/cavsim/sumo) and used from there.
"""
from __future__ import annotations

import ctypes
import os
import shutil
from typing import Optional

_HERE = os.path.dirname(os.path.abspath(__file__))
_REPO = os.path.normpath(os.path.join(_HERE, "..", ".."))
_BUNDLE = os.path.join(_HERE, "_bundle")
SONAME = "libcavsim.so.1"


def library_candidate() -> str:
    """The file (or soname) to load, by the order above."""
    env = os.environ.get("CAVSIM_LIB")
    if env:
        return env
    bundled = os.path.join(_BUNDLE, "lib", SONAME)
    if os.path.exists(bundled):
        return bundled
    local = os.path.join(_REPO, "build", "libcavsim.so")
    if os.path.exists(local):
        return local
    return SONAME


class _DlInfo(ctypes.Structure):
    _fields_ = [("dli_fname", ctypes.c_char_p), ("dli_fbase", ctypes.c_void_p),
                ("dli_sname", ctypes.c_char_p), ("dli_saddr", ctypes.c_void_p)]


def loaded_file(fn: ctypes._CFuncPtr) -> Optional[str]:
    """The real path of the shared object holding the C function fn."""
    try:
        libc = ctypes.CDLL(None)
        info = _DlInfo()
        if libc.dladdr(ctypes.cast(fn, ctypes.c_void_p), ctypes.byref(info)) and info.dli_fname:
            return os.path.realpath(os.fsdecode(info.dli_fname))
    except (OSError, AttributeError):
        pass
    return None


class DataDirs:
    """scenarios: the directory of the shipped scenarios (or None);
    sumo: the directory of the default SUMO network (or None)."""

    def __init__(self, scenarios: Optional[str], sumo: Optional[str]):
        self.scenarios = scenarios
        self.sumo = sumo

    def __repr__(self) -> str:
        return f"DataDirs(scenarios={self.scenarios!r}, sumo={self.sumo!r})"


def _dirs_of(root: str, sumo: str) -> Optional[DataDirs]:
    sc = os.path.join(root, "scenarios")
    if os.path.isdir(sc):
        return DataDirs(sc, sumo if os.path.isdir(sumo) else None)
    return None


def data_dirs(library_file: Optional[str]) -> DataDirs:
    """The data for the library at library_file (a real path, or None)."""
    env = os.environ.get("CAVSIM_DATA")
    if env:
        return DataDirs(os.path.join(env, "scenarios"), os.path.join(env, "sumo"))
    if library_file:
        libdir = os.path.dirname(library_file)
        share = os.path.join(os.path.dirname(libdir), "share", "cavsim")
        found = _dirs_of(share, os.path.join(share, "sumo"))  # an install, the wheel
        if found is None:  # a checkout's build/ (or build-san/)
            found = _dirs_of(os.path.dirname(libdir), os.path.join(libdir, "sumo"))
        if found is not None:
            return found
    return DataDirs(None, None)


def resolve_scenario(scenario: str, dirs: DataDirs) -> str:
    """scenario as given if it is INI text or names an existing file; else
    a shipped scenario by name ("paper", "paper.ini"); else as given (the
    library's refusal names it)."""
    if "\n" in scenario or os.path.exists(scenario) or dirs.scenarios is None:
        return scenario
    if os.sep not in scenario:
        for name in (scenario, scenario + ".ini"):
            path = os.path.join(dirs.scenarios, name)
            if os.path.isfile(path):
                return path
    return scenario


def scenario_names(dirs: DataDirs) -> list:
    """The shipped scenarios' names (without .ini)."""
    if dirs.scenarios is None or not os.path.isdir(dirs.scenarios):
        return []
    return sorted(f[:-4] for f in os.listdir(dirs.scenarios) if f.endswith(".ini"))


def _cache_root() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "cavsim", "sumo")


def sumo_net_dir(dirs: DataDirs) -> Optional[str]:
    """The directory to give as sumo-net-dir: the data's sumo/ if it can be
    written (variants are built beside the network), else a per-user copy."""
    src = dirs.sumo
    if src is None or not os.path.isfile(os.path.join(src, "freeway.net.xml")):
        return None
    if os.access(src, os.W_OK):
        return src
    dst = _cache_root()
    os.makedirs(dst, exist_ok=True)
    for name in os.listdir(src):
        target = os.path.join(dst, name)
        if not os.path.exists(target):
            tmp = f"{target}.{os.getpid()}.tmp"
            shutil.copyfile(os.path.join(src, name), tmp)
            os.replace(tmp, target)  # whole, even with parallel workers
    return dst
