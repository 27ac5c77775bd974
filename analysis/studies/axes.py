"""The numerical axes a study steps along: what each rung changes in its campaign config.

Each axis maps a rung's value onto a validated campaign config and names the variable a
fit to the limit is made against (zero at the limit: the contact overlap over the grain
size for stiffness, d / l for grain size, and so on).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass

from analysis.campaign.config import ConfigError
from analysis.core.clumps import CLUMP_KINDS, mean_grain_size
from analysis.core.vehicle_kinds import kind_of


@dataclass(frozen=True)
class Axis:
    """One axis: how a rung's value changes a config, and the limit variable of the fit.

    ``limit_long_name``: what the limit variable is; its value comes from each run
    (``limit_of_run(rung value, run)``, ``run`` holding the run's ``grain_size``, vehicle
    ``length``, ``bed_width`` and its bed's ``bed_mean_overlap``), since some (a contact
    overlap) are measured. ``increasing``: whether the rungs step toward the limit upward
    (stiffer, finer, wider, longer) or downward (a smaller time step).
    """

    name: str
    long_name: str
    units: str
    apply: Callable[[dict, float], dict]
    limit_long_name: str
    limit_of_run: Callable[[float, dict], float]
    increasing: bool = True


def _young_scaled(config: dict, factor: float) -> dict:
    out = copy.deepcopy(config)
    materials = [
        out["material"],
        *(item["material"] for item in out["vehicle"]["sets"] if "material" in item),
    ]
    for material in materials:
        for body in ("grain", "wheel"):
            if "young" in material.get(body, {}):
                material[body]["young"] *= factor
    return out


def _unchanged(factor: float) -> bool:
    """A factor of one but for rounding: the base's rung is the base itself, so its runs are the base's."""
    return math.isclose(factor, 1.0, rel_tol=1e-12)


def _length_key(config: dict) -> str:
    return kind_of(config["vehicle"]["kind"]).law.length_key


def _slab_scaled(config: dict, factor: float) -> dict:
    """A periodic slab ``factor`` times as wide, its wheel's width and mass with it (M / w kept)."""
    out = copy.deepcopy(config)
    if _unchanged(factor):
        return out
    out["bed"]["width"] *= factor
    out["vehicle"]["width"] *= factor
    out["vehicle"]["mass"] *= factor
    return out


def _require_slab(config: dict, axis: str) -> None:
    if config["bed"]["lateral"] != "periodic" or config["vehicle"]["kind"] != "wheel":
        raise ConfigError(
            f"study key axis.name: {axis} needs a wheel on a periodic slab (bed.lateral: periodic)"
        )


def _grain_size(config: dict, length_in_grains: float) -> dict:
    if config["bed"]["lateral"] == "periodic":
        _require_slab(config, "grain_size")
    grain = mean_grain_size(config["material"]["clumps"])
    factor = config["vehicle"][_length_key(config)] / length_in_grains / grain
    out = copy.deepcopy(config)
    if _unchanged(factor):
        return out
    for kind in CLUMP_KINDS:
        out["material"]["clumps"][f"{kind}_size"] *= factor
    # A slab keeps its grains across: its width is not confounded with the grain size.
    return _slab_scaled(out, factor) if out["bed"]["lateral"] == "periodic" else out


def _slab_width(config: dict, width_in_grains: float) -> dict:
    _require_slab(config, "slab_width")
    grain = mean_grain_size(config["material"]["clumps"])
    return _slab_scaled(config, width_in_grains * grain / config["bed"]["width"])


def _window_turns(config: dict, turns: float) -> dict:
    sim = config["simulation"]
    if "turns" not in sim["steady_start"] or "turns" not in sim["drive"]:
        raise ConfigError(
            "study key axis.name: window_turns needs simulation.drive and simulation.steady_start in turns"
        )
    out = copy.deepcopy(config)
    out["simulation"]["drive"] = {"turns": sim["steady_start"]["turns"] + turns}
    return out


def _bed_depth(config: dict, depth_in_lengths: float) -> dict:
    """The bed ``depth_in_lengths`` vehicle lengths deep; a graded bed's layers keep their depths
    under the surface (the deepest layer takes what is added)."""
    depth = depth_in_lengths * config["vehicle"][_length_key(config)]
    out = copy.deepcopy(config)
    if _unchanged(depth / config["bed"]["depth"]):
        return out
    out["bed"]["depth"] = depth
    return out


def _coarse_size_factor(config: dict, factor: float) -> dict:
    """A graded bed's first coarse layer at ``factor`` times the material's clump size (deeper
    layers keep their factors' ratios to it); at 1, the uniform bed of the material."""
    grading = config["bed"].get("grading")
    if not grading:
        raise ConfigError(
            "study key axis.name: coarse_size_factor needs a graded bed (bed.grading) in its base"
        )
    out = copy.deepcopy(config)
    if _unchanged(factor):
        del out["bed"]["grading"]
        return out
    first = grading[0]["size_factor"]
    for layer in out["bed"]["grading"]:
        layer["size_factor"] *= factor / first
    return out


def _timestep_safety(config: dict, safety: float) -> dict:
    out = copy.deepcopy(config)
    out["simulation"]["timestep_safety"] = safety
    return out


def _overlap_over_grain(value: float, run: dict) -> float:
    return run["bed_mean_overlap"] / run["grain_size"]


AXES = {
    axis.name: axis
    for axis in (
        Axis(
            "stiffness",
            "factor on every Young's modulus",
            "1",
            _young_scaled,
            "mean grain contact overlap of the settled bed over the mean grain size",
            _overlap_over_grain,
        ),
        Axis(
            "grain_size",
            "vehicle length over the mean grain size",
            "1",
            _grain_size,
            "mean grain size over the vehicle length",
            lambda value, run: run["grain_size"] / run["length"],
        ),
        Axis(
            "slab_width",
            "slab width over the mean grain size",
            "1",
            _slab_width,
            "mean grain size over the slab width",
            lambda value, run: run["grain_size"] / run["bed_width"],
        ),
        Axis(
            "bed_depth",
            "bed depth over the vehicle length",
            "1",
            _bed_depth,
            "vehicle length over the bed depth",
            lambda value, run: 1 / value,
        ),
        Axis(
            "coarse_size_factor",
            "a graded bed's first coarse layer's clump size over the material's (1: uniform)",
            "1",
            _coarse_size_factor,
            "the coarse layer's size factor less one",
            lambda value, run: value - 1,
            increasing=False,
        ),
        Axis(
            "window_turns",
            "averaging window",
            "turns",
            _window_turns,
            "one over the averaging window in turns",
            lambda value, run: 1 / value,
        ),
        Axis(
            "timestep_safety",
            "time step over the P-wave time step",
            "1",
            _timestep_safety,
            "time step over the P-wave time step",
            lambda value, run: value,
            increasing=False,
        ),
    )
}
