"""Beds graded in depth: the surface layer of the material's clumps, coarser copies of them below.

A graded bed (``bed.grading`` in a config) keeps the material's clumps
(``material.clumps``) where the vehicle meets the soil and stacks layers of the same
clumps scaled up by a size factor under them, so that the depth the vehicle does not
stir costs fewer particles. A config gives each coarse layer's top in vehicle lengths
under the nominal surface; :func:`resolve` turns that into the ``bed.layers`` a bed job
settles (metres above the floor, the deepest first). The clumps of each layer are the
material's recipe scaled, so every criterion read in grains (sinkage, grains across,
field cells) reads the surface layer's grains.

numpy only: the bed settling inside YADE stacks its layers from these recipes, and the
campaign expansion and the cost model count their clumps and spheres with the same ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from analysis.core import lateral
from analysis.core.clumps import (
    CLUMP_KINDS,
    TETRA_DIRECTIONS,
    clump_members,
    generated_clump_counts,
    mean_clump_volume,
    split_kinds,
)


@dataclass(frozen=True)
class Layer:
    """One layer of a bed, nominal (as generated): its bottom and top above the floor (m) and
    the factor its clumps are the material's scaled by."""

    bottom: float
    top: float
    size_factor: float


def resolve(bed: dict, length: float) -> dict:
    """``bed`` with the ``layers`` its bed job settles, for a vehicle ``length`` (m) long.

    ``bed.grading`` gives each coarse layer's top in vehicle lengths under the nominal
    surface (``bed.depth``); a bed without it is returned as it is (one layer, no key).
    """
    grading = bed.get("grading")
    if not grading:
        return bed
    depth = bed["depth"]
    tops = [depth - layer["below"] * length for layer in grading]
    factors = [layer["size_factor"] for layer in grading]
    # The deepest layer first: layer k of the grading reaches down to the next one's top.
    bottoms = [*tops[1:], 0.0]
    coarse = [
        {"bottom": bottom, "top": top, "size_factor": factor}
        for bottom, top, factor in zip(bottoms, tops, factors, strict=True)
    ]
    surface = {"bottom": tops[0], "top": depth, "size_factor": 1.0}
    return {**bed, "layers": [*reversed(coarse), surface]}


def layers(bed: dict) -> list[Layer]:
    """The bed's layers, the deepest first; a uniform bed is one layer of factor 1."""
    if "layers" not in bed:
        return [Layer(0.0, bed["depth"], 1.0)]
    return [Layer(**layer) for layer in bed["layers"]]


def is_graded(bed: dict) -> bool:
    """Whether the bed has layers of coarser clumps under its surface layer."""
    return len(layers(bed)) > 1


def layer_clumps(clumps: dict, size_factor: float) -> dict:
    """The recipe of a layer: the material's clumps with every size times ``size_factor``."""
    if size_factor == 1.0:
        return clumps
    return {**clumps, **{f"{kind}_size": clumps[f"{kind}_size"] * size_factor for kind in CLUMP_KINDS}}


def generated_counts(bed: dict, clumps: dict) -> list[tuple[Layer, dict, dict]]:
    """Each layer (the deepest first), its recipe, and the clumps it is generated with.

    Enough solid to fill the layer at ``bed.expected_porosity``; the surface layer's
    reaches ``bed.overfill`` times the depth, so that trimming at the depth leaves a
    full surface (``analysis.core.clumps.generated_clump_counts`` for a uniform bed).
    """
    stack = layers(bed)
    if len(stack) == 1:
        return [(stack[0], clumps, generated_clump_counts(bed, clumps))]
    area = bed["length"] * lateral.simulated_width(bed)
    out = []
    for k, layer in enumerate(stack):
        top = bed["depth"] * bed["overfill"] if k == len(stack) - 1 else layer.top
        recipe = layer_clumps(clumps, layer.size_factor)
        solid = area * (top - layer.bottom) * (1 - bed["expected_porosity"])
        out.append((layer, recipe, split_kinds(int(math.ceil(solid / mean_clump_volume(recipe))), recipe)))
    return out


def sphere_count(counts: dict) -> int:
    """Spheres (clump members) of ``counts``' bispheres and tetraspheres."""
    return 2 * counts["bispheres"] + len(TETRA_DIRECTIONS) * counts["tetraspheres"]


def generated_sphere_count(bed: dict, clumps: dict) -> int:
    """Spheres (clump members) of a freshly generated bed, every layer's."""
    return sum(sphere_count(counts) for _, _, counts in generated_counts(bed, clumps))


def largest_clump_size(bed: dict, clumps: dict) -> float:
    """The largest clump of the bed, its circumscribed diameter (m): the deepest layer's."""
    recipe = layer_clumps(clumps, layers(bed)[0].size_factor)
    return max(recipe[f"{kind}_size"] for kind in CLUMP_KINDS)


def largest_member_radius(bed: dict, clumps: dict) -> float:
    """Radius of the largest sphere of the bed (m): the deepest layer's."""
    return max(member_radii(bed, clumps)[0])


def member_radii(bed: dict, clumps: dict) -> list[set[float]]:
    """Each layer's member radii (the deepest first), from its recipe (:func:`layer_clumps`)."""
    return [
        {
            r
            for kind in CLUMP_KINDS
            for _, r in clump_members(kind, layer_clumps(clumps, layer.size_factor)[f"{kind}_size"])
        }
        for layer in layers(bed)
    ]


def layer_of_radius(radius: float, bed: dict, clumps: dict) -> int:
    """Which layer (0 the deepest) a clump member of ``radius`` (m) belongs to.

    Each layer's members are its recipe's (:func:`layer_clumps`): the layer whose member
    radii hold ``radius`` to round-off.
    """
    found = [
        k
        for k, radii in enumerate(member_radii(bed, clumps))
        if any(math.isclose(radius, r, rel_tol=1e-9) for r in radii)
    ]
    if len(found) != 1:
        raise ValueError(f"a sphere of radius {radius:.6g} m is a member of {len(found)} of the bed's layers")
    return found[0]
