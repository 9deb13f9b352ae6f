"""test_data.py - read_sweep's two returns (a pandas DataFrame, and a numpy
record array where pandas does not import) hold the same table; the type
hints (cavsim/__init__.pyi) name exactly the module's public API; the
versions of the package, the library and pyproject.toml agree."""
import ast
import inspect
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import CAVSIM, ROOT
import cavsim

READ = r"""
import json, sys
if sys.argv[2] == "numpy":
    sys.modules["pandas"] = None  # import pandas fails
import numpy as np
import cavsim
t = cavsim.read_sweep(sys.argv[1])
cols = list(t.columns) if hasattr(t, "columns") else list(t.dtype.names)
print(json.dumps({"type": type(t).__module__ + "." + type(t).__name__, "cols": cols,
                  "seed": str(np.asarray(t["seed"]).dtype), "n": len(t),
                  "tts": [float(x) for x in np.asarray(t["tts_veh_h"])],
                  "case": [str(x) for x in np.asarray(t["case"])],
                  "fuel_nan": bool(np.all(np.isnan(np.asarray(t["fuel_kg"]))))}))
"""


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "s.csv"
    subprocess.run([CAVSIM, "sweep", os.path.join(ROOT, "scenarios", "short.ini"), "--runs", "1",
                    "--jobs", "1", "--quiet", "--out", str(out)], check=True, capture_output=True)
    return out


def read_as(path, mode):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    r = subprocess.run([sys.executable, "-c", READ, str(path), mode], env=env,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_read_sweep_pandas_and_numpy_give_the_same_table(sweep):
    pd, rec = read_as(sweep, "pandas"), read_as(sweep, "numpy")
    assert pd["type"] == "pandas.core.frame.DataFrame"
    assert rec["type"] == "numpy.recarray"
    with open(sweep) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f]
    assert pd["cols"] == rec["cols"] == header
    assert pd["n"] == rec["n"] == len(rows) == 20
    assert pd["seed"] == rec["seed"] == "uint64"
    k = header.index("tts_veh_h")
    assert pd["tts"] == rec["tts"] == [float(r[k]) for r in rows]  # the CSV's numbers, exactly
    assert pd["case"] == rec["case"] == [r[header.index("case")] for r in rows]
    assert pd["fuel_nan"] and rec["fuel_nan"]  # the CTM's empty fuel column: NaN


def params_of(fn):
    a = fn.args
    return [x.arg for x in a.args] + ([a.vararg.arg] if a.vararg else []) + \
        [x.arg for x in a.kwonlyargs] + ([a.kwarg.arg] if a.kwarg else [])


def stub_api():
    tree = ast.parse(open(os.path.join(ROOT, "python", "cavsim", "__init__.pyi")).read())
    top, methods = {}, {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            top[node.name] = params_of(node)
        elif isinstance(node, ast.ClassDef):
            top[node.name] = None
            methods[node.name] = {n.name: params_of(n) for n in node.body
                                  if isinstance(n, ast.FunctionDef)}
    return top, methods


def test_type_hints_cover_the_public_api():
    top, methods = stub_api()
    assert set(cavsim.__all__) <= set(top), set(cavsim.__all__) - set(top)
    for name, params in top.items():
        if params is not None:
            assert list(inspect.signature(getattr(cavsim, name)).parameters) == params, name
    for cls, ms in methods.items():
        real = getattr(cavsim, cls)
        public = {n for n, v in vars(real).items() if not n.startswith("_")}
        assert public <= set(ms) | {"plant"}, (cls, public - set(ms))
        for m, params in ms.items():
            attr = inspect.getattr_static(real, m)
            if isinstance(attr, property):
                continue
            fn = getattr(real, m)
            got = list(inspect.signature(fn).parameters)  # through the lock's wrapper
            assert got == params, (cls, m, got, params)


def test_versions_agree():
    lib = cavsim._lib.lib
    assert lib.cavsim_version().decode() == cavsim.version() == cavsim._lib.VERSION
    assert lib.cavsim_version_number() == cavsim._lib.VERSION_NUMBER  # checked at import
    with open(os.path.join(ROOT, "pyproject.toml")) as f:
        assert f'version = "{cavsim.version()}"\n' in f.read()
