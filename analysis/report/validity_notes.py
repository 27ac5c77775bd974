"""The report's validity notes: what a reader must know before trusting a comparison or a run.

Each note is one sentence with counts and the remedy where there is one:
shallow sinkage (spec section 4), windows that are not steady, errors resting on
one seed or on runs short of their tolerance, bihelix treads whose helix angle
the scaling changes, vehicles that drove before carrying their weight, grousers
spaced wider than the spec's criterion, the windows' own notes
(:func:`analysis.comparisons.averaging_windows.window_notes`), a stiffness, grain size,
slab width, window or time step outside what a convergence study found converged
(:mod:`analysis.campaign.converged_ranges`), and failed runs.
"""

from __future__ import annotations

import json
import math

import xarray as xr

from analysis.campaign.converged_ranges import convergence_notes
from analysis.campaign.expand import derive_sets
from analysis.comparisons.averaging_windows import window_notes
from analysis.core.law_assumptions import helix_tangent_factor


def failed_runs(summary: xr.Dataset) -> dict[str, str]:
    """Run id -> reason of every failed run in ``summary``."""
    if "completed" not in summary:
        return {}
    failed = summary["completed"].values == 0
    return {
        str(run): str(reason)
        for run, reason in zip(
            summary["run_id"].values[failed], summary["failure_reason"].values[failed], strict=True
        )
    }


def helix_notes(summary: xr.Dataset) -> list[str]:
    """A note on the sets of a bihelix wheel whose scaling changes the grousers' helix angle."""
    config = json.loads(summary.attrs.get("campaign_config") or "{}")
    outline = config.get("vehicle", {}).get("outline", {})
    if summary.attrs.get("vehicle_kind") != "wheel" or outline.get("type") != "bihelix":
        return []
    factors = {
        str(name): helix_tangent_factor(
            r=float(summary["r"].sel(set=name)), s=float(summary["s"].sel(set=name))
        )
        for name in summary["set"].values
    }
    changed = {name: f for name, f in factors.items() if not math.isclose(f, 1.0, rel_tol=1e-9)}
    if not changed:
        return []
    listed = ", ".join(f"set {name} x{f:.3g}" for name, f in changed.items())
    return [
        f"{len(changed)} sets scale a bihelix wheel with s != r^3: the sweep angle is held while the width "
        f"scales by s r^-2, so the grousers' helix angle changes (its tangent {listed}); their comparison "
        "is partly one of a different tread."
    ]


def validity_notes(
    summary: xr.Dataset, comparisons: list[dict], sinkage_criterion_grains: float
) -> list[str]:
    """The notes of a campaign; ``comparisons`` are the error table's rows (``sinkage_ok``, ``steady``)."""
    notes = []
    shallow = [r for r in comparisons if not r["sinkage_ok"]]
    if shallow:
        notes.append(
            f"{len(shallow)} of {len(comparisons)} comparisons sink less than {sinkage_criterion_grains:g} "
            "mean grain diameters: surface effects may break the continuum assumption of the law there."
        )
    unsteady = [r for r in comparisons if not r["steady"]]
    if unsteady:
        notes.append(
            f"{len(unsteady)} comparisons include a run whose window was not steady: treat them "
            "with suspicion."
        )
    one_seed = [r for r in comparisons if int(r.get("seeds_paired", 0)) < 2]
    if one_seed:
        notes.append(
            f"{len(one_seed)} of {len(comparisons)} comparisons rest on one seed: their error bars are the "
            "runs' own noise alone; the spread between bed packings, often larger, is unknown. Run "
            "more seeds (config key seeds) for a 95 % interval."
        )
    untolerated = [r for r in comparisons if not r.get("tolerance_met", 1)]
    if untolerated:
        notes.append(
            f"{len(untolerated)} comparisons include a run whose means did not reach the early-stop "
            "tolerance (simulation.early_stop.tolerance) within its longest drive."
        )
    notes.extend(helix_notes(summary))
    unsettled = int((abs(summary["lowering_weight_ratio"] - 1) > 0.1).sum())
    if unsettled:
        notes.append(
            f"{unsettled} runs started driving before the vehicle carried its weight within 10 % "
            "(lowering_weight_ratio in summary.nc): lengthen simulation.lower_tau_max."
        )
    if "grouser_spacing_ok" in summary:
        sparse = int((summary["grouser_spacing_ok"] == 0).sum())
        if sparse:
            notes.append(
                f"{sparse} runs have straight grousers spaced wider than the spec's criterion at their "
                "measured slip and sinkage: the rim meets soil before the next grouser."
            )
    notes.extend(window_notes(summary))
    config = json.loads(summary.attrs.get("campaign_config") or "{}")
    if config:
        notes.extend(convergence_notes(config, derive_sets(config)))
    failed = failed_runs(summary)
    if failed:
        notes.append(
            f"{len(failed)} runs failed (listed below): their comparisons are missing or rest on "
            "the other seeds. The next campaign command retries them."
        )
    return notes
