"""Observation and action spaces.

When gymnasium is installed (it is not a Debian package: ``pip install
gymnasium`` where you have a network), these are ``gymnasium.spaces.Box``
and ``gymnasium.spaces.Dict``. Otherwise the small stand-ins below, with
the same shapes, bounds and dtypes and the part of the API environments
and training loops use: ``shape``, ``dtype``, ``low``, ``high``,
``sample()``, ``contains(x)`` / ``x in space``, ``seed(n)``, and for
``Dict`` the mapping interface over its sub-spaces.
"""

from collections import OrderedDict

import numpy as np

try:  # pragma: no cover - depends on the machine
    import gymnasium.spaces as _gym_spaces
except ImportError:  # the Debian machine this is built on has no gymnasium
    _gym_spaces = None

HAVE_GYMNASIUM = _gym_spaces is not None


class _StandInBox:
    """A box in R^shape: low <= x <= high elementwise (bounds may be infinite)."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        self.shape = tuple(int(s) for s in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        if np.any(self.low > self.high):
            raise ValueError("Box: low > high")
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        """Uniform where both bounds are finite; exponential / normal where not (as gymnasium)."""
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        out = np.empty(self.shape, dtype=np.float64)
        both = np.isfinite(low) & np.isfinite(high)
        lo_only = np.isfinite(low) & ~np.isfinite(high)
        hi_only = ~np.isfinite(low) & np.isfinite(high)
        neither = ~np.isfinite(low) & ~np.isfinite(high)
        out[both] = self._rng.uniform(low[both], high[both])
        out[lo_only] = low[lo_only] + self._rng.exponential(size=int(lo_only.sum()))
        out[hi_only] = high[hi_only] - self._rng.exponential(size=int(hi_only.sum()))
        out[neither] = self._rng.normal(size=int(neither.sum()))
        return out.astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        if x.shape != self.shape:
            return False
        if not np.can_cast(x.dtype, self.dtype):  # as gymnasium: a safe cast only
            return False
        return bool(np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __eq__(self, other):
        return (isinstance(other, _StandInBox) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))

    def __repr__(self):
        # Bounds that differ per element are shown whole (an action space is
        # Box([0, -1], [1, 1]), not Box(-1.0, 1.0)).
        def bound(b):
            return repr(b.flat[0].item()) if b.size and np.all(b == b.flat[0]) else np.array2string(b, separator=", ")
        return f"Box({bound(self.low)}, {bound(self.high)}, {self.shape}, {self.dtype})"


class _StandInDict:
    """A dict of named sub-spaces (keys in the order given)."""

    def __init__(self, spaces, seed=None):
        self.spaces = OrderedDict(spaces)
        if seed is not None:
            self.seed(seed)

    def seed(self, seed=None):
        ss = np.random.SeedSequence(seed)
        for sub, child in zip(self.spaces.values(), ss.spawn(len(self.spaces))):
            sub.seed(int(child.generate_state(1)[0]))
        return [seed]

    def sample(self):
        return OrderedDict((k, s.sample()) for k, s in self.spaces.items())

    def contains(self, x):
        return (isinstance(x, dict) and set(x.keys()) == set(self.spaces.keys())
                and all(self.spaces[k].contains(v) for k, v in x.items()))

    __contains__ = contains

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def items(self):
        return self.spaces.items()

    def __iter__(self):
        return iter(self.spaces)

    def __len__(self):
        return len(self.spaces)

    def __eq__(self, other):
        return isinstance(other, _StandInDict) and self.spaces == other.spaces

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k!r}: {s}" for k, s in self.spaces.items()) + ")"


def Box(low, high, shape=None, dtype=np.float32):
    """gymnasium.spaces.Box when available, else the stand-in."""
    if _gym_spaces is not None:  # pragma: no cover
        return _gym_spaces.Box(low=low, high=high, shape=shape, dtype=dtype)
    return _StandInBox(low, high, shape, dtype)


def Dict(spaces):
    """gymnasium.spaces.Dict when available, else the stand-in."""
    if _gym_spaces is not None:  # pragma: no cover
        return _gym_spaces.Dict(spaces)
    return _StandInDict(spaces)
