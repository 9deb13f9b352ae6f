"""spaces.py - the spaces and the environment base of cavsim.env and
cavsim.multi: gymnasium's own (gymnasium.spaces.Box, Dict, gymnasium.Env)
when gymnasium imports, else small stand-ins with the same API for what
the environments use, so that code written for gymnasium runs either way:

    Box(low, high, shape=None, dtype=np.float64, seed=None)
        .low .high .shape .dtype .np_random .seed(s) .sample() .contains(x)
        x in box, .is_bounded("both"), ==
    Dict(spaces: dict, seed=None)
        .spaces [key] .keys() .items() .seed(s) .sample() .contains(x), ==
    Env: .np_random (a numpy Generator, made from entropy until reset(seed=)
        seeds it), .reset(seed=None, options=None) seeds it, .unwrapped,
        .close(), .render(), .metadata, .render_mode, .spec, with-statement

HAVE_GYMNASIUM says which.  Gymnasium (not packaged for Debian 12) is
taken when present; tests/python/test_env.py runs the conformance test
with a stub gymnasium module and without it.
"""
from __future__ import annotations

from typing import Any, Dict as TDict, Iterable, Optional, Tuple

import numpy as np

try:
    import gymnasium as _gym
    from gymnasium.spaces import Box, Dict  # noqa: F401 (re-exported)
    Env = _gym.Env
    HAVE_GYMNASIUM = True
except ImportError:
    _gym = None
    HAVE_GYMNASIUM = False

__all__ = ["Box", "Dict", "Env", "HAVE_GYMNASIUM"]


def _rng(seed: Optional[int]) -> Tuple[np.random.Generator, Optional[int]]:
    if seed is not None and (not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed must be a non-negative whole number, not {seed!r}")
    return np.random.default_rng(seed), seed


class _Space:
    """What Box and Dict share: a generator of their own for sample()."""

    def __init__(self, shape: Optional[Tuple[int, ...]], dtype: Any, seed: Optional[int]):
        self._shape = shape
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random: Optional[np.random.Generator] = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self) -> Optional[Tuple[int, ...]]:
        return self._shape

    @property
    def np_random(self) -> np.random.Generator:
        if self._np_random is None:
            self.seed(None)
        return self._np_random

    def seed(self, seed: Optional[int] = None) -> list:
        self._np_random, s = _rng(seed)
        return [s]

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)


if not HAVE_GYMNASIUM:
    class Box(_Space):  # noqa: F811 (the stand-in)
        """A box in R^shape, [low, high] per element (gymnasium.spaces.Box)."""

        def __init__(self, low: Any, high: Any, shape: Optional[Iterable[int]] = None,
                     dtype: Any = np.float64, seed: Optional[int] = None):
            dtype = np.dtype(dtype)
            if shape is None:
                shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
            shape = tuple(int(n) for n in shape)
            self.low = np.broadcast_to(np.asarray(low, dtype=dtype), shape).copy()
            self.high = np.broadcast_to(np.asarray(high, dtype=dtype), shape).copy()
            if np.any(self.low > self.high):
                raise ValueError("Box: low above high")
            self.bounded_below = np.isfinite(self.low)
            self.bounded_above = np.isfinite(self.high)
            self._span: Optional[np.ndarray] = None
            super().__init__(shape, dtype, seed)

        def is_bounded(self, manner: str = "both") -> bool:
            below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
            return {"both": below and above, "below": below, "above": above}[manner]

        def sample(self, mask: None = None) -> np.ndarray:
            """Uniform in the box (the environments' boxes are bounded; an
            unbounded side draws within 1e300 of the other)."""
            if self._span is None:
                low = np.where(self.bounded_below, self.low, -1e300)
                high = np.where(self.bounded_above, self.high, 1e300)
                self._base, self._span = low.astype(np.float64), (high - low).astype(np.float64)
            x = self._base + self._span * self.np_random.random(self.shape)
            if np.issubdtype(self.dtype, np.integer):
                x = np.floor(x + self.np_random.random(self.shape))
            return np.minimum(x, self.high, out=x).astype(self.dtype, copy=False)

        def contains(self, x: Any) -> bool:
            if not isinstance(x, np.ndarray):
                try:
                    x = np.asarray(x, dtype=self.dtype)
                except (ValueError, TypeError):
                    return False
            return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                        and np.all(x >= self.low) and np.all(x <= self.high))

        def __eq__(self, other: Any) -> bool:
            return (isinstance(other, Box) and self.shape == other.shape
                    and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                    and np.array_equal(self.high, other.high))

        def __repr__(self) -> str:
            return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    class Dict(_Space):  # noqa: F811 (the stand-in)
        """Named subspaces (gymnasium.spaces.Dict); a sample is a dict."""

        def __init__(self, spaces: TDict[str, _Space], seed: Optional[int] = None):
            self.spaces = dict(spaces)
            super().__init__(None, None, None)
            if seed is not None:
                self.seed(seed)

        def seed(self, seed: Optional[int] = None) -> list:
            out = super().seed(seed)
            subs = self.np_random.integers(0, 2**31 - 1, size=len(self.spaces))
            for s, sp in zip(subs, self.spaces.values()):
                out += sp.seed(int(s) if seed is not None else None)
            return out

        def sample(self, mask: None = None) -> dict:
            return {k: sp.sample() for k, sp in self.spaces.items()}

        def contains(self, x: Any) -> bool:
            return (isinstance(x, dict) and x.keys() == self.spaces.keys()
                    and all(self.spaces[k].contains(v) for k, v in x.items()))

        def __getitem__(self, key: str) -> _Space:
            return self.spaces[key]

        def keys(self):
            return self.spaces.keys()

        def items(self):
            return self.spaces.items()

        def __len__(self) -> int:
            return len(self.spaces)

        def __eq__(self, other: Any) -> bool:
            return isinstance(other, Dict) and self.spaces == other.spaces

        def __repr__(self) -> str:
            return "Dict(" + ", ".join(f"{k!r}: {v}" for k, v in self.spaces.items()) + ")"

    class Env:  # the stand-in of gymnasium.Env
        """reset(seed=...) seeds np_random, as gymnasium.Env.reset does."""
        metadata: TDict[str, Any] = {"render_modes": []}
        render_mode: Optional[str] = None
        spec = None
        _np_random: Optional[np.random.Generator] = None

        @property
        def np_random(self) -> np.random.Generator:
            if self._np_random is None:
                self._np_random, _ = _rng(None)
            return self._np_random

        @np_random.setter
        def np_random(self, value: np.random.Generator) -> None:
            self._np_random = value

        def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
            if seed is not None:
                self._np_random, _ = _rng(seed)

        def step(self, action: Any):
            raise NotImplementedError

        def render(self) -> None:
            return None

        def close(self) -> None:
            pass

        @property
        def unwrapped(self) -> "Env":
            return self

        def __enter__(self) -> "Env":
            return self

        def __exit__(self, *exc: Any) -> bool:
            self.close()
            return False
