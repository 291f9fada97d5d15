"""Small statistics for the report: Wilson and bootstrap intervals, paired sign-flip and sign tests."""

from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054          # standard normal quantile for a two-sided 95% interval
RESAMPLES = 10_000
SEED = 20240601                  # fixed: the same records always give the same intervals and p-values
EXACT_MAX = 25                   # sign-flip tests count all 2^n flips up to this many non-zero pairs
MONTE_CARLO = 20_000             # sign patterns drawn above it
MONTE_CARLO_ERROR = 0.5 / math.sqrt(MONTE_CARLO)   # the largest standard error of such a p (at p = ½): 0.0035


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion."""
    if n <= 0:
        raise ValueError("wilson needs n > 0")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    lo = 0.0 if successes == 0 else max(0.0, centre - half)     # exact at the ends, free of rounding
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


def bootstrap_means(values: np.ndarray, resamples: int = RESAMPLES, seed: int = SEED) -> np.ndarray:
    """Means of `resamples` resamples (with replacement) of `values`, drawn in chunks."""
    values = np.asarray(values, dtype=float)
    rng = np.random.default_rng(seed)
    chunk = max(1, 2_000_000 // max(len(values), 1))
    out = [values[rng.integers(0, len(values), (min(chunk, resamples - start), len(values)))].mean(axis=1)
           for start in range(0, resamples, chunk)]
    return np.concatenate(out)


def percentile_interval(draws: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """The central `level` percentile interval of bootstrap draws."""
    tail = (1 - level) / 2 * 100
    lo, hi = np.percentile(draws, [tail, 100 - tail])
    return float(lo), float(hi)


def bootstrap(values, resamples: int = RESAMPLES, seed: int = SEED) -> tuple[float, float]:
    """Percentile bootstrap 95% interval of the mean."""
    return percentile_interval(bootstrap_means(values, resamples, seed))


def is_binary(values) -> bool:
    """True when every value is 0 or 1 (a success rate, for which Wilson is the right interval)."""
    return bool(np.all((np.asarray(values) == 0) | (np.asarray(values) == 1)))


def sign_flip_p(differences, resamples: int = MONTE_CARLO, seed: int = SEED) -> float:
    """Two-sided paired permutation test of mean difference 0: flip the signs of the differences.

    A zero difference flips to itself, so only the non-zero ones are flipped. Exact (every one of the 2^n
    sign patterns, counted half against half: `_exact_tail`) for n <= EXACT_MAX non-zero differences,
    otherwise Monte Carlo with the observed pattern counted, p = (1 + hits) / (1 + resamples), whose
    standard error is at most MONTE_CARLO_ERROR."""
    d = np.asarray(differences, dtype=float)
    if d.size == 0:
        raise ValueError("sign_flip_p needs at least one pair")
    d = d[d != 0]
    if d.size == 0:
        return 1.0
    observed = abs(d.sum())
    tolerance = 1e-9 * max(1.0, float(np.abs(d).sum()))
    if d.size <= EXACT_MAX:
        return _exact_tail(d, observed - tolerance)
    signs = np.random.default_rng(seed).choice((1.0, -1.0), size=(resamples, d.size))
    hits = int(np.sum(np.abs(signs @ d) >= observed - tolerance))
    return (1 + hits) / (1 + resamples)


def sign_flip_exact(differences) -> bool:
    """Whether `sign_flip_p` of these differences is exact (at most EXACT_MAX non-zero ones) or Monte Carlo."""
    return int(np.count_nonzero(np.asarray(differences, dtype=float))) <= EXACT_MAX


def _signed_sums(d: np.ndarray) -> np.ndarray:
    """The 2^len(d) sums of ±d, one per sign pattern."""
    bits = (np.arange(2 ** d.size)[:, None] >> np.arange(d.size)) & 1
    return (1.0 - 2.0 * bits) @ d


def _exact_tail(d: np.ndarray, threshold: float) -> float:
    """The share of the 2^n sign patterns of `d` whose |sum| reaches `threshold`: the sums of each half's
    patterns, one half sorted, counted against the other by binary search (2^(n/2) log work, not 2^n)."""
    left, right = _signed_sums(d[: d.size // 2]), np.sort(_signed_sums(d[d.size // 2:]))
    upper = right.size - np.searchsorted(right, threshold - left, side="left")      # left + right >= threshold
    lower = np.searchsorted(right, -threshold - left, side="right")                 # left + right <= -threshold
    return float((upper + lower).sum() / (left.size * right.size))


def sign_test_p(differences) -> float:
    """Exact two-sided sign test of median difference 0: the binomial probability, under p = ½, of a
    split of the non-zero differences at least as uneven as the one observed (ties dropped)."""
    d = np.asarray(differences, dtype=float)
    above, below = int(np.sum(d > 0)), int(np.sum(d < 0))
    n = above + below
    if n == 0:
        return 1.0
    k = min(above, below)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return min(1.0, 2 * tail)
