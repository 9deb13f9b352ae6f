"""setup.py - the part of the wheel pyproject.toml cannot say: build the C
library with make and bundle it, with the SUMO modules, the scenarios and
the networks, under cavsim/_bundle/ in the install layout
(`make install-runtime PREFIX=.../cavsim/_bundle`), where
python/cavsim/_paths.py looks first.  setuptools' own build files go to
build/python/, apart from make's build/ (whose lib/ holds the SUMO modules).
CAVSIM_NO_BUNDLE=1: a pure-Python wheel that uses an installed libcavsim."""
import os
import shutil
import subprocess

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
BUNDLE = os.environ.get("CAVSIM_NO_BUNDLE") != "1"


class BuildWithLibrary(build_py):
    def run(self):
        super().run()
        if not BUNDLE:
            return
        jobs = os.environ.get("CAVSIM_MAKE_JOBS", "2")
        prefix = os.path.abspath(os.path.join(self.build_lib, "cavsim", "_bundle"))
        shutil.rmtree(prefix, ignore_errors=True)  # nothing of an earlier build's
        build = os.environ.get("BUILD", "build")  # make's build directory (SAN=1: build-san)
        subprocess.run(["make", "-C", HERE, f"-j{jobs}", "install-runtime", f"PREFIX={prefix}",
                        f"BUILD={build}"], check=True, stdout=subprocess.DEVNULL)
        # a wheel keeps no symbolic link (each would be a copy): the soname only
        lib = os.path.join(prefix, "lib")
        real = os.path.realpath(os.path.join(lib, "libcavsim.so.1"))
        for name in ("libcavsim.so", "libcavsim.so.1"):
            os.unlink(os.path.join(lib, name))
        os.rename(real, os.path.join(lib, "libcavsim.so.1"))


class BinaryDistribution(Distribution):
    def has_ext_modules(self):  # a platform wheel: it carries libcavsim.so
        return BUNDLE


os.makedirs(os.path.join(HERE, "build", "python"), exist_ok=True)
setup(cmdclass={"build_py": BuildWithLibrary}, distclass=BinaryDistribution,
      options={"build": {"build_base": os.path.join("build", "python")},
               "egg_info": {"egg_base": os.path.join("build", "python")}})
