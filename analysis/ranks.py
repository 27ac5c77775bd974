"""Whether one small sample tends to exceed another, without assuming a distribution.

The benchmark's joins check compares a handful of kinetic-energy peaks at a treadmill's
joins with as many at a fixed bed's unbroken grains (its control): peaks spread over two
decades, four to a dozen of each, so neither a mean nor a normal test says much. The
Mann-Whitney statistic does: the share of (ours, reference) pairs in which ours is the
larger (ties count half), 0.5 when neither tends to exceed the other, with its exact
permutation p-value (all ways of labelling the pooled values, ties as midranks).

numpy only (no scipy in the stack).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Superiority:
    """How far ``ours`` tends to exceed ``reference`` (:func:`superiority`)."""

    share: float  # pairs in which ours is larger, ties half: 0.5 when neither tends to exceed
    p_two_sided: float  # exact permutation p-value of a share at least this far from 0.5
    ours: int
    reference: int


def midranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..N of ``values``, tied values sharing the mean of their ranks."""
    order = np.argsort(values, kind="stable")
    ranks = np.empty(len(values))
    sorted_values = values[order]
    start = 0
    while start < len(values):
        end = start
        while end + 1 < len(values) and sorted_values[end + 1] == sorted_values[start]:
            end += 1
        ranks[order[start : end + 1]] = 0.5 * (start + end) + 1.0
        start = end + 1
    return ranks


def superiority(ours: list[float], reference: list[float]) -> Superiority:
    """The Mann-Whitney share of pairs in which ``ours`` exceeds ``reference``, and its exact p.

    The p-value counts, over every labelling of the pooled values as ``len(ours)`` of ours
    and the rest reference (each equally likely when both come from one distribution), those
    whose rank sum is at least as far from its mean as the one observed.
    """
    n, m = len(ours), len(reference)
    if n == 0 or m == 0:
        raise ValueError("superiority needs at least one value in each sample")
    pooled = np.asarray(list(ours) + list(reference), dtype=float)
    doubled = np.rint(2.0 * midranks(pooled)).astype(int)  # midranks are halves: exact integers
    observed = int(doubled[:n].sum())
    share = (observed / 2.0 - n * (n + 1) / 2.0) / (n * m)
    # ways[k, s]: labellings of the values seen so far with k of ours summing to doubled rank s.
    ways = np.zeros((n + 1, int(doubled.sum()) + 1))
    ways[0, 0] = 1.0
    for rank in doubled:
        ways[1:, rank:] += ways[:-1, : ways.shape[1] - rank].copy()
    sums = np.arange(ways.shape[1])
    mean = n * (n + m + 1)  # of the doubled rank sum
    # Integer distances: a labelling as far from the mean as the observed one counts.
    extreme = np.abs(sums - mean) >= abs(observed - mean)
    p = float(ways[n, extreme].sum() / ways[n].sum())
    return Superiority(share=float(share), p_two_sided=min(p, 1.0), ours=n, reference=m)
