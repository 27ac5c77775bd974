"""Steady-state statistics of one run's sampled series.

numpy only: this module is imported both by the analysis (project venv) and by
the YADE run scripts (Debian python3), so that the run and the report decide
steadiness with the same code.

Successive DEM samples are correlated, so the naive ``std / sqrt(n)`` under-
states the uncertainty of a mean; :func:`batch_means_se` is the estimate used
everywhere instead.
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_BATCHES = 10


def batch_means_se(values: np.ndarray, n_batches: int = DEFAULT_BATCHES) -> float:
    """Standard error of the mean of a correlated series by non-overlapping batch means.

    The series is cut into ``n_batches`` equal contiguous batches (a remainder
    at the start is dropped); the SE is the standard deviation of the batch
    means over ``sqrt(n_batches)``. Returns NaN with fewer than two samples per
    batch.
    """
    x = np.asarray(values, dtype=float)
    size = x.size // n_batches
    if n_batches < 2 or size < 2:
        return math.nan
    batches = x[x.size - size * n_batches :].reshape(n_batches, size).mean(axis=1)
    return float(batches.std(ddof=1) / math.sqrt(n_batches))


def window_start(tau: np.ndarray, start_tau: float) -> int:
    """Index of the first sample at or after dimensionless time ``start_tau``."""
    return int(np.searchsorted(np.asarray(tau, dtype=float), start_tau, side="left"))


def mean_and_se(values: np.ndarray, n_batches: int = DEFAULT_BATCHES) -> tuple[float, float]:
    """Mean and batch-means standard error of ``values``; NaNs if empty."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return math.nan, math.nan
    return float(x.mean()), batch_means_se(x, n_batches)


def drift_is_small(values: np.ndarray, n_batches: int = DEFAULT_BATCHES, z_max: float = 3.0) -> bool:
    """True when the first and second halves of the window agree within ``z_max`` standard errors.

    A cheap guard against averaging a signal that still trends (e.g. a wheel
    still digging in); issue-level steady-state detection builds on this.
    """
    x = np.asarray(values, dtype=float)
    half = x.size // 2
    if half < 2 * n_batches // 2 or half < 4:
        return False
    first, second = x[:half], x[half:]
    m1, se1 = mean_and_se(first, max(2, n_batches // 2))
    m2, se2 = mean_and_se(second, max(2, n_batches // 2))
    spread = math.hypot(se1, se2)
    if not math.isfinite(spread):
        return False
    if spread == 0.0:
        return m1 == m2
    return abs(m1 - m2) <= z_max * spread
