"""Where a campaign stands against the ranges the convergence studies measured.

A finished study (``make study``) leaves ``studies/records/<study>/converged.json``: its
axis, the measure a campaign is judged by (the grains' stiffness at the vehicle's scale
E / (rho g l), which under Hertz contacts sets the relative contact overlap whatever the grain
size, so that a larger wheel is judged by its own load; the vehicle's length in grains; a
slab's width in grains; the window in turns; the time-step safety), each rung's value of it,
and the value from which every followed quantity converged within the study's tolerance
(none when one did not). A
campaign whose sets fall short of that value, or any campaign when no rung converged, gets
a note naming the study, in ``describe check`` and the report's validity notes alike.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

from analysis.campaign.config import ROOT
from analysis.core.clumps import mean_grain_size
from analysis.core.vehicle_kinds import kind_of

RECORDS = ROOT / "studies" / "records"
FILE = "converged.json"


def _stiffness_numbers(config: dict, sets: list[dict]) -> list[tuple[str, float]]:
    key = kind_of(config["vehicle"]["kind"]).law.length_key
    return [
        (
            s["name"],
            s["material"]["grain"]["young"] / (s["material"]["grain"]["density"] * s["gravity"] * s[key]),
        )
        for s in sets
    ]


def _length_in_grains(config: dict, sets: list[dict]) -> list[tuple[str, float]]:
    key = kind_of(config["vehicle"]["kind"]).law.length_key
    grain_size = mean_grain_size(config["material"]["clumps"])
    return [(s["name"], s[key] / grain_size) for s in sets]


def _slab_in_grains(config: dict, sets: list[dict]) -> list[tuple[str, float]]:
    if config["bed"]["lateral"] != "periodic":
        return []
    return [("the slab", config["bed"]["width"] / mean_grain_size(config["material"]["clumps"]))]


def _window_turns(config: dict, sets: list[dict]) -> list[tuple[str, float]]:
    sim = config["simulation"]
    if "turns" not in sim["drive"] or "turns" not in sim["steady_start"]:
        return []
    return [("the window", sim["drive"]["turns"] - sim["steady_start"]["turns"])]


def _timestep(config: dict, sets: list[dict]) -> list[tuple[str, float]]:
    return [("the time step", config["simulation"]["timestep_safety"])]


# Each axis' measure of a campaign (what it is called, its values per set) and which way its limit lies.
MEASURES: dict[str, tuple[str, Callable[[dict, list[dict]], list[tuple[str, float]]], bool]] = {
    "stiffness": ("grain stiffness at the vehicle's scale E / (rho g l)", _stiffness_numbers, True),
    "grain_size": ("vehicle length in mean grain sizes", _length_in_grains, True),
    "slab_width": ("slab width in mean grain sizes", _slab_in_grains, True),
    "window_turns": ("averaging window in turns", _window_turns, True),
    "timestep_safety": ("time-step safety", _timestep, False),
}


def measured_ranges(records: Path | None = None) -> list[dict]:
    """Every finished study's ``converged.json`` under ``records`` (the repository's), by study name."""
    return [json.loads(path.read_text()) for path in sorted((records or RECORDS).glob(f"*/{FILE}"))]


def convergence_notes(config: dict, sets: list[dict], records: Path | None = None) -> list[str]:
    """A note for each measured range the campaign's sets (``derive_sets``) fall outside of."""
    notes = []
    for measured in measured_ranges(records):
        name, measure, upward = MEASURES[measured["axis"]]
        values = measure(config, sets)
        if not values:
            continue
        study = f"study {measured['study']} ({measured['date']}, docs/studies/{measured['study']}.md)"
        if measured["converged_from"] is None:
            best = max(measured["rungs"]) if upward else min(measured["rungs"])
            notes.append(
                f"{name}: {study} found no converged rung up to {best:.3g} "
                f"({'; '.join(measured['verdicts'])}): this campaign's answer may still move with it."
            )
            continue
        limit = measured["converged_from"]
        short = [(who, v) for who, v in values if (v < limit if upward else v > limit) and math.isfinite(v)]
        if short:
            listed = ", ".join(f"{who} {v:.3g}" for who, v in short)
            bound = "at least" if upward else "at most"
            notes.append(
                f"{name}: {listed}, outside the range {study} found converged within "
                f"±{measured['tolerance']:.0%} ({bound} {limit:.3g})."
            )
    return notes
