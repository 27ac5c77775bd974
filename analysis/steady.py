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


def drift_is_small(values: np.ndarray, z_max: float = 3.0) -> bool:
    """True when the two halves of the window agree within ``z_max`` standard errors.

    Each half's mean and batch-means standard error (5 batches) are computed; the
    noise scale is the smaller of the two errors (times sqrt 2 for a difference),
    since a jump or trend inflates the error of the half it falls in. Catches a
    signal that still trends (a wheel still digging in) and a late jump.
    """
    x = np.asarray(values, dtype=float)
    half = x.size // 2
    if half < 10:
        return False
    first, second = x[x.size - 2 * half : x.size - half], x[x.size - half :]
    m1, se1 = mean_and_se(first, 5)
    m2, se2 = mean_and_se(second, 5)
    scale = math.sqrt(2.0) * min(se1, se2)
    if not math.isfinite(scale):
        return False
    if scale == 0.0:
        return m1 == m2
    return abs(m1 - m2) <= z_max * scale


def mser_start(values: np.ndarray, batch: int = 5) -> tuple[int, bool]:
    """Start of the steady part by MSER-``batch`` (White's marginal standard error rule).

    The series is averaged in non-overlapping batches of ``batch`` samples; the
    truncation ``d`` (in batches) minimising ``sum((Y_i - mean(Y_d:))^2) / (n - d)^2``
    over ``d <= n/2`` is taken. Returns the sample index of the start and whether
    the minimum was interior: a minimum at the half-way limit means the series
    had not settled in its first half, and the truncation is not to be trusted.
    """
    x = np.asarray(values, dtype=float)
    n = x.size // batch
    if n < 4:
        return 0, False
    y = x[: n * batch].reshape(n, batch).mean(axis=1)
    limit = n // 2
    scores = np.empty(limit + 1)
    for d in range(limit + 1):
        tail = y[d:]
        scores[d] = np.sum((tail - tail.mean()) ** 2) / (n - d) ** 2
    best = int(np.argmin(scores))
    return best * batch, best < limit


def steady_window(
    values: dict[str, np.ndarray], tau: np.ndarray, *, method: str, start_tau: float
) -> tuple[int, bool, str]:
    """Start index of the averaging window shared by ``values``, whether it is steady, and why.

    ``method`` is ``"fixed"`` (the published practice: ``tau >= start_tau``, the same
    dimensionless window for every set compared) or ``"mser5"`` (the latest MSER-5
    start over all series, never earlier than ``start_tau``). Steady means the
    truncation was interior (MSER) and no series still drifts in the window.
    """
    start = window_start(tau, start_tau)
    reasons = []
    if method == "mser5":
        offsets = []
        for name, series in values.items():
            offset, interior = mser_start(np.asarray(series)[start:])
            offsets.append(offset)
            if not interior:
                reasons.append(f"{name} not settled in the first half of the window (MSER-5)")
        start += max(offsets, default=0)
    elif method != "fixed":
        raise ValueError(f"simulation.steady_method: unknown method {method!r}")
    for name, series in values.items():
        if not drift_is_small(np.asarray(series)[start:]):
            reasons.append(f"{name} still drifting in the window")
    return start, not reasons, "; ".join(reasons) or "ok"


def relative_se(values: np.ndarray) -> float:
    """Batch-means standard error of the mean over the mean's magnitude (inf for a zero mean)."""
    mean, se = mean_and_se(values)
    if not math.isfinite(se) or mean == 0:
        return math.inf
    return abs(se / mean)


def converged(
    values: dict[str, np.ndarray],
    tau: np.ndarray,
    *,
    method: str,
    start_tau: float,
    tolerance: float,
    min_window_tau: float,
) -> tuple[bool, int]:
    """The early-stop rule: a steady window of ``min_window_tau`` or more, its means known to ``tolerance``.

    Every series in ``values`` (power and velocity) must have a relative standard
    error of its window mean below ``tolerance``. Returns the decision and the
    window's start index. The run applies this to its series so far; the same
    function on a full series tells where such a run would have stopped.
    """
    tau = np.asarray(tau, dtype=float)
    if tau.size == 0 or tau[-1] - start_tau < min_window_tau:
        return False, tau.size
    start, steady, _ = steady_window(values, tau, method=method, start_tau=start_tau)
    if not steady or tau[-1] - tau[min(start, tau.size - 1)] < min_window_tau:
        return False, start
    return all(relative_se(np.asarray(v)[start:]) < tolerance for v in values.values()), start
