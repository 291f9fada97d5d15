"""Completion along a 1-D path: the scoring rule of Wiping and Swiping.

The path coordinate s ∈ [0, length] is split into equal bins. A bin is covered when the tool's
coordinate passes through it while the task's validity condition holds (Wiping: the normal
force is inside the band; Swiping: the card is seated). The score is the covered fraction.
Passing between two frames covers every bin in between, so a fast but valid sweep counts.
"""

from __future__ import annotations

import numpy as np


class PathCoverage:
    """Covered bins of a path of `length` (m) split into `bins`."""

    def __init__(self, length: float, bins: int):
        self.length = float(length)
        self.covered = np.zeros(int(bins), dtype=bool)
        self._last: float | None = None

    @property
    def bins(self) -> int:
        return len(self.covered)

    def update(self, s: float | None, valid: bool) -> None:
        """Record the tool at coordinate `s` (m; None when it is not on the path) at one frame."""
        if s is None or not valid:
            self._last = None
            return
        lo, hi = (s, s) if self._last is None else sorted((self._last, s))
        self._last = s
        if hi < 0.0 or lo > self.length:
            return
        first = int(np.clip(np.floor(lo / self.length * self.bins), 0, self.bins - 1))
        last = int(np.clip(np.floor(hi / self.length * self.bins), 0, self.bins - 1))
        self.covered[first: last + 1] = True

    @property
    def score(self) -> float:
        """Covered fraction in [0, 1]."""
        return float(self.covered.mean())

    def missing(self) -> np.ndarray:
        """Centres (m) of the bins not yet covered."""
        centres = (np.arange(self.bins) + 0.5) * self.length / self.bins
        return centres[~self.covered]
