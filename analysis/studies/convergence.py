"""Whether a quantity stops moving along a study's axis: rung-to-rung changes, a fit to the
limit, and a verdict, each with its uncertainty over the seeds the rungs share.

The rungs run on the same replicates (common random numbers), so the change from one rung
to the next is a paired ratio over seeds (:func:`analysis.stats.uncertainty.paired_error`
with a factor of one): what a packing does to both rungs cancels. A quantity has
*converged within* a tolerance ``t`` from a rung once every later change's 95 % interval
lies inside ``[-t, t]``; it has *not converged* while the last change's interval leaves
out zero; otherwise the seeds cannot tell (*unresolved*): no change is seen, but one as
large as the tolerance is not ruled out.

With three rungs or more, the rung means are fitted by weighted least squares as
``Q = Q_lim + b x`` against the axis' limit variable ``x`` (zero in the limit: a contact
overlap over the grain size, d / l), each weighted by its standard uncertainty over seeds;
``Q_lim`` and its standard uncertainty come from the fit's covariance with those
uncertainties as known (the rung means share seeds, so they are not independent: the
interval is an approximation, said so on the study page). A first-order fit is the
simplest extrapolation the data can test; its reduced chi-square says whether the line
holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.stats.uncertainty import PairedError, interval95, paired_error

CONVERGED, NOT_CONVERGED, UNRESOLVED = "converged", "not converged", "unresolved"


def changes(values: np.ndarray, ses: np.ndarray) -> list[PairedError]:
    """The paired relative change from each rung to the next; ``values``, ``ses`` are (rung, seed)."""
    return [
        paired_error(values[k + 1], ses[k + 1], values[k], ses[k], 1.0) for k in range(values.shape[0] - 1)
    ]


def change_interval(change: PairedError) -> float:
    """Half-width of a change's 95 % interval (over seeds; the within-run one with a single seed)."""
    return interval95(change.u, change.ci95, change.seeds)


@dataclass(frozen=True)
class Verdict:
    """A quantity's verdict along the axis: its state and, when converged, the first rung index."""

    state: str
    from_rung: int | None = None

    def describe(self, rungs: list[str], tolerance: float) -> str:
        """The verdict in words, with the rungs' labels."""
        if self.state == CONVERGED:
            return f"converged within ±{tolerance:.0%} from {rungs[self.from_rung]}"
        if self.state == NOT_CONVERGED:
            return f"not converged: the change from {rungs[-2]} to {rungs[-1]} is resolved"
        return f"unresolved: no change resolved, but one of ±{tolerance:.0%} not ruled out"


def verdict(steps: list[PairedError], tolerance: float) -> Verdict:
    """The verdict of a quantity from its rung-to-rung changes (see the module's docstring)."""
    inside = [
        math.isfinite(step.error) and abs(step.error) + change_interval(step) <= tolerance for step in steps
    ]
    first = len(inside)
    while first > 0 and inside[first - 1]:
        first -= 1
    if first < len(inside):
        return Verdict(CONVERGED, first)
    last = steps[-1]
    if math.isfinite(last.error) and abs(last.error) > change_interval(last):
        return Verdict(NOT_CONVERGED)
    return Verdict(UNRESOLVED)


@dataclass(frozen=True)
class LimitFit:
    """``Q = limit + slope x`` over the rungs: the limit, its standard uncertainty, the reduced chi-square."""

    limit: float
    limit_u: float
    slope: float
    reduced_chi2: float
    rungs: int


def fit_to_limit(x: np.ndarray, means: np.ndarray, us: np.ndarray) -> LimitFit | None:
    """The weighted first-order fit of the rung means against the limit variable; None under 3 rungs."""
    keep = np.isfinite(x) & np.isfinite(means) & np.isfinite(us) & (us > 0)
    x, means, us = x[keep], means[keep], us[keep]
    if x.size < 3 or np.ptp(x) == 0:
        return None
    design = np.column_stack([np.ones_like(x), x])
    weights = 1 / us**2
    normal = design.T @ (design * weights[:, None])
    covariance = np.linalg.inv(normal)
    limit, slope = covariance @ (design.T @ (weights * means))
    residuals = means - (limit + slope * x)
    chi2 = float(np.sum(weights * residuals**2))
    return LimitFit(
        limit=float(limit),
        limit_u=float(math.sqrt(covariance[0, 0])),
        slope=float(slope),
        reduced_chi2=chi2 / (x.size - 2),
        rungs=int(x.size),
    )
