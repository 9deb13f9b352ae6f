"""A stub of gymnasium (not packaged for Debian 12, not installable here)
for tests/python/test_env.py: the parts of gymnasium 0.29's API that
cavsim.env and cavsim.spaces use, written from gymnasium's documentation
(Env with np_random seeded by reset(seed=), spaces.Box, spaces.Dict, a
registry), so that the "gymnasium present" branch runs.  Not cavsim's
stand-in: the test checks the environment takes these classes."""
import numpy as np

from . import spaces  # noqa: F401

__version__ = "0.29.1-stub"
registry = {}


def register(id, entry_point, **kwargs):
    if id in registry:
        raise ValueError(f"{id} registered already")
    registry[id] = entry_point


def make(id, **kwargs):
    module, name = registry[id].split(":")
    import importlib
    return getattr(importlib.import_module(module), name)(**kwargs)


class Env:
    metadata = {"render_modes": []}
    render_mode = None
    spec = None
    _np_random = None

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.Generator(np.random.PCG64(None))
        return self._np_random

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random = np.random.Generator(np.random.PCG64(seed))

    def step(self, action):
        raise NotImplementedError

    def render(self):
        return None

    def close(self):
        pass

    @property
    def unwrapped(self):
        return self
