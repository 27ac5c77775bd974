"""Means over bed replicates (seeds): the one place a campaign's runs are averaged over seeds.

Every set of a campaign runs on the same replicates; a run that did not complete is NaN and
is left out of its set's mean.
"""

from __future__ import annotations

import numpy as np
import xarray as xr


def over_seeds(values: xr.DataArray) -> xr.DataArray:
    """The mean over the completed seeds (NaN where none completed); as given without a seed axis."""
    if "seed" not in values.dims:
        return values
    with np.errstate(all="ignore"):
        return values.mean("seed", skipna=True)


def seed_mean(summary: xr.Dataset, name: str) -> tuple[xr.DataArray, xr.DataArray]:
    """Mean of ``<name>_mean`` over seeds and its standard error (within-run errors combined,
    independent seeds)."""
    mean = over_seeds(summary[f"{name}_mean"])
    n = summary[f"{name}_mean"].notnull().sum("seed")
    se = np.sqrt((summary[f"{name}_se"] ** 2).sum("seed", min_count=1)) / n
    return mean, se


def seed_spread(summary: xr.Dataset, name: str) -> xr.DataArray:
    """Seed-to-seed standard deviation of the run means (NaN with a single seed)."""
    if summary.sizes["seed"] < 2:
        return xr.full_like(summary[f"{name}_mean"].isel(seed=0, drop=True), np.nan)
    return summary[f"{name}_mean"].std("seed", ddof=1)


def seed_mean_se(summary: xr.Dataset, quantity: str) -> xr.DataArray:
    """Standard error of each set's seed mean on ``(set, speed)``: from the seeds' spread with two or more.

    ``sd / sqrt(n)`` over the completed seeds holds the packings' spread and the runs' own
    noise together; with one seed only the run's own (autocorrelation-corrected) error is known.
    """
    _, within = seed_mean(summary, quantity)
    n = summary[f"{quantity}_mean"].notnull().sum("seed")
    return xr.where(n >= 2, seed_spread(summary, quantity) / np.sqrt(n), within)
