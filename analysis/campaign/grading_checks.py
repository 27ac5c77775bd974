"""What a graded bed (``bed.grading``) must satisfy before anything runs.

Each check raises :class:`analysis.campaign.config.ConfigError` naming the offending key.
"""

from __future__ import annotations

import math

from analysis.campaign.config import ConfigError
from analysis.core import grading, lateral
from analysis.core.clumps import mean_grain_size

# Every layer, the surface one included, is at least this many of its own grains thick.
LAYER_GRAINS = 2.0


def check_grading(config: dict, length: float) -> None:
    """A graded bed's layers are ordered, thick enough, and fit the bed's cell and tiles.

    ``length``: the reference vehicle's length (m), the unit of ``bed.grading[].below``.
    """
    bed = config["bed"]
    layers = bed.get("grading")
    if not layers:
        return
    clumps = config["material"]["clumps"]
    grain = mean_grain_size(clumps)
    depth = bed["depth"]
    for k in range(1, len(layers)):
        for key in ("below", "size_factor"):
            if layers[k][key] <= layers[k - 1][key]:
                raise ConfigError(
                    f"config key bed.grading[{k}].{key}: {layers[k][key]} must be larger than "
                    f"bed.grading[{k - 1}].{key} ({layers[k - 1][key]}): layers go deeper and coarser"
                )
    resolved_bed = grading.resolve(bed, length)
    resolved = grading.layers(resolved_bed)
    # The deepest first: bed.grading[k]'s layer reaches from its top down to bed.grading[k + 1]'s
    # (the last one's to the floor); the surface layer from bed.grading[0]'s top up to bed.depth.
    for index, layer in enumerate(grading.layers(resolved_bed)):
        own = grain * layer.size_factor
        if layer.top - layer.bottom >= LAYER_GRAINS * own:
            continue
        k = len(layers) - 1 - index
        which = f"bed.grading[{k}]: its layer" if k >= 0 else "bed.grading[0].below: the surface layer"
        raise ConfigError(
            f"config key {which}, from {layer.bottom:.4g} to {layer.top:.4g} m above the floor "
            f"(bed.depth {depth} m), is under {LAYER_GRAINS:g} of its grains ({own:.3g} m) thick"
        )
    # A sphere's radius names its layer in the settled scene (analysis.core.grading.layer_of_radius).
    radii = grading.member_radii(resolved_bed, clumps)
    for deeper in range(len(radii)):
        for shallower in range(deeper + 1, len(radii)):
            if any(math.isclose(a, b, rel_tol=1e-6) for a in radii[deeper] for b in radii[shallower]):
                raise ConfigError(
                    f"config key bed.grading: two layers' clumps share a sphere radius (size factors "
                    f"{resolved[deeper].size_factor:g} and {resolved[shallower].size_factor:g}): a bed's "
                    "spheres name their layer by their radius"
                )
    largest = grading.largest_clump_size(resolved_bed, clumps)
    if bed["mode"] == "treadmill" and bed["tile_length"] < largest:
        raise ConfigError(
            f"config key bed.tile_length: {bed['tile_length']} m is shorter than the graded bed's "
            f"largest clump ({largest:.3g} m, bed.grading[-1].size_factor): a tile's contacts reach "
            "one tile at most"
        )
    if lateral.is_periodic_across(bed):
        diameter = 2 * grading.largest_member_radius(resolved_bed, clumps)
        if diameter >= lateral.simulated_width(bed) / 2:
            raise ConfigError(
                f"config key bed.width: the slab's period {bed['width']} m is under twice the graded "
                f"bed's largest sphere ({diameter:.3g} m, bed.grading[-1].size_factor): YADE's periodic "
                "cell takes no body spanning half of it"
            )
