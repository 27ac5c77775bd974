"""Whether a quantity stops moving along a study's axis: rung-to-rung changes, a fit to the
limit, and a verdict, each with its uncertainty over the seeds the rungs share.

The rungs run on the same replicates (common random numbers), so the change from one rung
to another is a paired ratio over seeds (:func:`analysis.stats.uncertainty.paired_error`
with a factor of one): what a packing does to both rungs cancels, as far as the rungs settle
it alike. A quantity has *converged within* a tolerance ``t`` from rung X once every
rung-to-rung change from X on, and the whole change from X to the finest rung (small steps
the same way add up), has its 95 % interval inside ``[-t, t]``; it has *not converged* while
the last change's interval leaves out zero; otherwise the seeds cannot tell (*unresolved*).
A change paired over fewer than two seeds has no interval over seeds (the packing spread,
which the rungs need not share, is unknown): it is never inside the tolerance nor resolved,
so a single-seed study is always unresolved.

With three rungs or more, the quantity is extrapolated to the axis' limit (its limit
variable ``x`` at zero: a contact overlap over the grain size, d / l) seed by seed: each
seed's rungs are fitted by least squares as ``Q = Q_lim + b x``, and the limit is the mean of
the seeds' intercepts, with the standard error of that mean and Student's t over the seeds
(the seeds' own spread holds both the packings' and the runs' noise, and the pairing of the
rungs within a seed is kept). With two rungs only the change and its interval are given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.stats.uncertainty import PairedError, paired_error, student_t_quantile

CONVERGED, NOT_CONVERGED, UNRESOLVED = "converged", "not converged", "unresolved"


def changes(values: np.ndarray, ses: np.ndarray) -> list[PairedError]:
    """The paired relative change from each rung to the next; ``values``, ``ses`` are (rung, seed)."""
    return [
        paired_error(values[k + 1], ses[k + 1], values[k], ses[k], 1.0) for k in range(values.shape[0] - 1)
    ]


def changes_to_finest(values: np.ndarray, ses: np.ndarray) -> list[PairedError]:
    """The paired relative change from each rung but the last to the finest rung."""
    last = values.shape[0] - 1
    return [paired_error(values[last], ses[last], values[k], ses[k], 1.0) for k in range(last)]


def change_interval(change: PairedError) -> float:
    """Half-width of a change's 95 % interval over seeds (NaN under two seeds: the spread is unknown)."""
    return change.ci95 if change.spread_known else math.nan


def _inside(change: PairedError, tolerance: float) -> bool:
    half = change_interval(change)
    return math.isfinite(change.error) and math.isfinite(half) and abs(change.error) + half <= tolerance


@dataclass(frozen=True)
class Verdict:
    """A quantity's verdict along the axis: its state and, when converged, the first rung index."""

    state: str
    from_rung: int | None = None

    def describe(self, rungs: list[str], tolerance: float) -> str:
        """The verdict in words, with the rungs' labels."""
        within = f"±{100 * tolerance:g} %"
        if self.state == CONVERGED:
            return f"converged within {within} from {rungs[self.from_rung]}"
        if self.state == NOT_CONVERGED:
            return f"not converged: the change from {rungs[-2]} to {rungs[-1]} is resolved"
        return f"unresolved: no change resolved over two seeds or more, but one of {within} not ruled out"


def verdict(steps: list[PairedError], to_finest: list[PairedError], tolerance: float) -> Verdict:
    """The verdict of a quantity from its rung-to-rung changes and its changes to the finest rung."""
    first = len(steps)
    while first > 0 and _inside(steps[first - 1], tolerance) and _inside(to_finest[first - 1], tolerance):
        first -= 1
    if first < len(steps):
        return Verdict(CONVERGED, first)
    last = steps[-1]
    half = change_interval(last)
    if math.isfinite(last.error) and math.isfinite(half) and abs(last.error) > half:
        return Verdict(NOT_CONVERGED)
    return Verdict(UNRESOLVED)


@dataclass(frozen=True)
class LimitFit:
    """The limit of ``Q = Q_lim + b x`` over seeds: mean, standard error, 95 % half-width, mean slope."""

    limit: float
    limit_u: float
    limit_ci95: float
    slope: float
    seeds: int


def fit_to_limit(x: np.ndarray, values: np.ndarray) -> LimitFit | None:
    """Each seed's first-order fit against the limit variable, its intercepts averaged over seeds.

    ``x``, ``values``: (rung, seed). A seed counts with three finite rungs or more at two or more
    distinct ``x``; None when no seed does. With one seed, no interval (NaN).
    """
    intercepts, slopes = [], []
    for seed in range(values.shape[1]):
        xs, ys = x[:, seed], values[:, seed]
        keep = np.isfinite(xs) & np.isfinite(ys)
        if keep.sum() < 3 or np.ptp(xs[keep]) == 0:
            continue
        slope, intercept = np.polyfit(xs[keep], ys[keep], 1)
        intercepts.append(float(intercept))
        slopes.append(float(slope))
    n = len(intercepts)
    if n == 0:
        return None
    if n < 2:
        return LimitFit(intercepts[0], math.nan, math.nan, slopes[0], 1)
    u = float(np.std(intercepts, ddof=1) / math.sqrt(n))
    return LimitFit(
        float(np.mean(intercepts)), u, student_t_quantile(0.975, n - 1) * u, float(np.mean(slopes)), n
    )
