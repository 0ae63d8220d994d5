"""Box spaces: gymnasium.spaces.Box when Gymnasium is importable, else a small equivalent.

Gymnasium is not a Debian package, so the package never requires it; the fallback has the part
of Box's interface that environments and simple agents use (low, high, shape, dtype, seed,
sample, contains, np_random).
"""
import numpy as np

try:  # pragma: no cover - depends on the machine
    import gymnasium as _gym
    from gymnasium.spaces import Box as _GymBox
    GYMNASIUM_AVAILABLE = True
except ImportError:
    _gym = None
    _GymBox = None
    GYMNASIUM_AVAILABLE = False


class _FallbackBox:
    """A float32 box [low, high] of a fixed shape (Gymnasium's Box semantics)."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        low = np.asarray(low, dtype=self.dtype)
        high = np.asarray(high, dtype=self.dtype)
        if shape is None:
            shape = low.shape
        self.shape = tuple(int(s) for s in shape)
        self.low = np.broadcast_to(low, self.shape).copy()
        self.high = np.broadcast_to(high, self.shape).copy()
        if np.any(self.low > self.high):
            raise ValueError("Box: low must not exceed high")
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        # Unbounded dimensions draw from a unit normal around the finite bound (as Gymnasium).
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        out = np.empty(self.shape, dtype=np.float64)
        bounded = np.isfinite(low) & np.isfinite(high)
        out[bounded] = self.np_random.uniform(low[bounded], high[bounded])
        only_low = np.isfinite(low) & ~np.isfinite(high)
        out[only_low] = low[only_low] + self.np_random.exponential(size=only_low.sum())
        only_high = ~np.isfinite(low) & np.isfinite(high)
        out[only_high] = high[only_high] - self.np_random.exponential(size=only_high.sum())
        neither = ~np.isfinite(low) & ~np.isfinite(high)
        out[neither] = self.np_random.normal(size=neither.sum())
        return out.astype(self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, _FallbackBox) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


def Box(low, high, shape=None, dtype=np.float32, seed=None):
    """A Box space: Gymnasium's class when available, else the fallback with the same interface."""
    if _GymBox is not None:
        return _GymBox(low=np.asarray(low, dtype=dtype), high=np.asarray(high, dtype=dtype),
                       shape=shape, dtype=dtype, seed=seed)
    return _FallbackBox(low, high, shape=shape, dtype=dtype, seed=seed)
