"""The grains of a bed: rigid clumps of spheres (bispheres and tetraspheres) and how many a bed gets.

numpy only: the bed settling inside YADE builds its clumps from these
recipes, and the campaign expansion and the cost model count spheres with
the same ones.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.core import lateral

# Tetrasphere: four equal spheres touching pairwise on a regular tetrahedron;
# circumradius of the centres = sqrt(3/2) sphere radii.
TETRA_CENTRE_RATIO = math.sqrt(1.5)
TETRA_DIRECTIONS = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / math.sqrt(3)
CLUMP_KINDS = ("bisphere", "tetrasphere")


def clump_members(kind: str, size: float) -> list[tuple[np.ndarray, float]]:
    """Member (offset, radius) pairs of a clump whose circumscribed diameter is ``size``.

    Members touch without overlapping, so the clump volume (and mass) is the
    exact sum of the members'.
    """
    if kind == "bisphere":
        radius = size / 4
        return [(np.array([-radius, 0.0, 0.0]), radius), (np.array([radius, 0.0, 0.0]), radius)]
    radius = size / (2 * (1 + TETRA_CENTRE_RATIO))
    return [(d * TETRA_CENTRE_RATIO * radius, radius) for d in TETRA_DIRECTIONS]


def clump_volume(kind: str, size: float) -> float:
    """Solid volume of one clump."""
    return sum(4.0 / 3.0 * math.pi * r**3 for _, r in clump_members(kind, size))


def mean_grain_size(clumps: dict) -> float:
    """Mean overall clump size of the recipe, weighted by number fraction: the 'grain diameter'."""
    return sum(clumps[f"{kind}_fraction"] * clumps[f"{kind}_size"] for kind in CLUMP_KINDS)


def smallest_member_radius(clumps: dict) -> float:
    """Radius of the smallest sphere in the recipe (sets the rolling stiffness scale)."""
    return min(r for kind in CLUMP_KINDS for _, r in clump_members(kind, clumps[f"{kind}_size"]))


def mean_clump_volume(clumps: dict) -> float:
    """Solid volume of the recipe's mean clump (number-weighted)."""
    return sum(
        clumps[f"{kind}_fraction"] * clump_volume(kind, clumps[f"{kind}_size"]) for kind in CLUMP_KINDS
    )


def split_kinds(total: int, clumps: dict) -> dict[str, int]:
    """``total`` clumps split into the recipe's bispheres and tetraspheres."""
    n_bi = int(round(total * clumps["bisphere_fraction"]))
    return {"clumps": total, "bispheres": n_bi, "tetraspheres": total - n_bi}


def generated_clump_counts(bed: dict, clumps: dict) -> dict[str, int]:
    """Clumps a bed is generated with: enough solid to overfill the nominal depth at the expected porosity.

    ``bed.expected_porosity`` is a first guess: a bed that settles below the depth it
    needs is topped up from its own measured packing (:func:`top_up_count`).
    """
    solid = (
        bed["length"]
        * lateral.simulated_width(bed)
        * bed["depth"]
        * bed["overfill"]
        * (1 - bed["expected_porosity"])
    )
    return split_kinds(int(math.ceil(solid / mean_clump_volume(clumps))), clumps)


def sphere_volume_below(level, centre_z, radius):
    """Volume of each sphere below ``level`` (numpy arrays broadcast): a spherical cap, exactly."""
    below = np.clip(level - centre_z + radius, 0.0, 2 * radius)
    return np.pi * below**2 * (3 * radius - below) / 3


def reference_levels(top: float, grain: float) -> tuple[float, float]:
    """Where a mean surface is measured from: ``(band_low, z_ref)`` below a bed top ``top``.

    The solid above ``z_ref`` is spread at the solid fraction of the band from ``band_low``
    to ``z_ref``: two grains below the top, so that the bulk it is measured in is the
    one under the surface (not the floor's wall layer, not a gradient over a deep bed),
    and two grains thick; on a shallow bed, its upper half and quarter.
    """
    z_ref = max(top - 2 * grain, top / 2)
    return max(z_ref - 2 * grain, z_ref / 2), z_ref


def gibbs_surface(
    centre_z: np.ndarray, radius: np.ndarray, area: float, *, band_low: float, z_ref: float
) -> tuple[float, float]:
    """The solid fraction of a band and the equal-solid (Gibbs) dividing surface above it.

    ``centre_z``, ``radius``: the spheres over a cross-section ``area``. The surface is
    the height at which a flat top at the band's solid fraction would hold the solid
    above ``z_ref``: ``z_ref + V_above / (phi A)``. Returns ``(phi, height)``.
    """
    band = sphere_volume_below(z_ref, centre_z, radius) - sphere_volume_below(band_low, centre_z, radius)
    phi = float(band.sum() / (area * (z_ref - band_low)))
    above = float((4 / 3 * np.pi * radius**3 - sphere_volume_below(z_ref, centre_z, radius)).sum())
    return phi, z_ref + above / (phi * area)


def top_up_level(bed: dict) -> float:
    """The mean surface a settled bed must reach before its trim: half its overfill above the depth."""
    return bed["depth"] * (1 + (bed["overfill"] - 1) / 2)


def top_up_count(bed: dict, clumps: dict, *, height: float, porosity: float) -> int:
    """Clumps to add to a settled bed whose mean surface ``height`` fell short; 0 if it did not.

    Trimming at ``bed.depth`` leaves a flat full surface only if the bed stands well
    above it. A bed that settled below half the asked overfill (``bed.overfill``)
    above the depth was generated from too high a ``bed.expected_porosity``: it gets
    the solid that fills it to the whole overfill at the ``porosity`` it packed to.
    """
    depth, overfill = bed["depth"], bed["overfill"]
    if height >= top_up_level(bed):
        return 0
    solid = (overfill * depth - height) * (1 - porosity) * bed["length"] * lateral.simulated_width(bed)
    return int(math.ceil(solid / mean_clump_volume(clumps)))


def soil_length(bed: dict) -> float:
    """A treadmill's soil: the settled length its window's tiles are cut from (``bed.settled_length``,
    by default the window's ``bed.length``), the travel after which the vehicle meets soil it has met."""
    return float(bed.get("settled_length", bed["length"]))


def tile_places(grains: list[list[list[float]]], tile_length: float, count: int) -> list[tuple[int, int]]:
    """Where :func:`cut_tiles` puts each clump: its tile along x and its index in that tile.

    The tile is ``floor`` of the clump's members' mean x over ``tile_length``, not
    reduced modulo ``count`` (a clump wrapped into the cell may lie a tile outside it);
    the index counts the clumps before it in tile ``k mod count``, in ``grains``' order.
    """
    filled = [0] * count
    places = []
    for members in grains:
        k = math.floor(math.fsum(m[0] for m in members) / len(members) / tile_length)
        places.append((k, filled[k % count]))
        filled[k % count] += 1
    return places


def cut_tiles(
    grains: list[list[list[float]]], tile_length: float, count: int
) -> list[list[list[list[float]]]]:
    """A bed settled periodic along x over ``count`` tiles, cut into its tiles.

    ``grains``: each clump's members as ``[x, y, z, r]``. Each clump goes to the tile its
    members' mean centre lies in (:func:`tile_places`), its members' x taken from that
    tile's start: tile ``k`` laid with its start at ``x0`` is its grains at ``x + x0``,
    and the tiles laid in order, ``L`` apart, give back the settled bed, whose last tile
    joins its first as the settled period did.
    """
    tiles: list[list[list[list[float]]]] = [[] for _ in range(count)]
    for members, (k, _) in zip(grains, tile_places(grains, tile_length, count), strict=True):
        start = k * tile_length
        tiles[k % count].append([[m[0] - start, m[1], m[2], m[3]] for m in members])
    return tiles


def soil_contacts(
    places: list[tuple[int, int]], count: int, contacts: list[tuple]
) -> tuple[list[list[tuple]], int]:
    """The settled bed's contacts, each given to the tile that lays it, oriented to be laid again.

    ``places``: each clump's tile and index (:func:`tile_places`); ``contacts``: the
    settled grain-grain contacts as ``(clump a, member of a, clump b, member of b, periods,
    history, stiffness)``, ``periods`` the whole soil periods the image of ``b`` touching
    ``a`` lies ahead of ``a``'s cell (its clump's wrap and the contact's cell distance),
    ``history`` the contact's vectors (elastic shear force, bending and twisting moments)
    as YADE holds them for ``a`` first (``id1``; they change sign with the order), and
    ``stiffness`` whatever the history is to be scaled by (passed on as it is). A contact
    belongs to the later of its two tiles (the ``owner``, laid after or with the
    ``partner``, ``d`` = 0 or 1 tiles behind it), and is returned per owner tile as ``(d,
    partner clump index, member, owner clump index, member, history, stiffness)``, the
    history for the partner's grain first (negated where ``a`` was the owner's). Contacts
    more than one tile apart (none on tiles longer than a clump) are left out and counted.
    """
    owned: list[list[tuple]] = [[] for _ in range(count)]
    skipped = 0
    for clump_a, member_a, clump_b, member_b, periods, history, stiffness in contacts:
        (tile_a, index_a), (tile_b, index_b) = places[clump_a], places[clump_b]
        d = tile_b + periods * count - tile_a
        if d in (0, 1):
            owned[tile_b % count].append((d, index_a, member_a, index_b, member_b, list(history), stiffness))
        elif d == -1:
            turned = [-v for v in history]
            owned[tile_a % count].append((1, index_b, member_b, index_a, member_a, turned, stiffness))
        else:
            skipped += 1
    return owned, skipped


def boundary_contacts(places: list[tuple[int, int]], count: int, contacts: list[tuple]) -> list[list[tuple]]:
    """The settled bed's contacts of grains with its floor and walls, each given to its grain's tile.

    ``places``: each clump's tile and index (:func:`tile_places`); ``contacts``: as
    ``(clump, member, side, history, stiffness)``. Returned per tile (``tile mod count``)
    as ``(clump index in the tile, member, side, history, stiffness)``: a floor or wall
    lies under every tile alike, so the contact goes with its grain wherever it is laid.
    """
    owned: list[list[tuple]] = [[] for _ in range(count)]
    for clump, member, side, history, stiffness in contacts:
        tile, index = places[clump]
        owned[tile % count].append((index, member, side, list(history), stiffness))
    return owned


def clump_kind(members: list) -> str:
    """A clump's kind: its members' radii in order (clumps of one kind are congruent).

    Every clump of a kind is a copy of one template (:func:`clump_members`, members in
    its order), so any clump of the kind can be put where another was, its pose fitted
    to the place (a treadmill's, ``yade_scripts/treadmill/``).
    """
    return ",".join(f"{float(member[-1]):.12g}" for member in members)


def spares_needed(patterns: list, window: int) -> dict[str, int]:
    """Per clump kind, the most clumps any ``window`` consecutive tiles of the soil hold (cyclically).

    The window holds ``window`` consecutive tiles of the soil's ``N`` at every moment, so
    that many clumps of each kind, laid or parked, let it lay any tile ahead.
    """
    counts = [{} for _ in patterns]
    for count, pattern in zip(counts, patterns, strict=True):
        for clump in pattern:
            count[clump_kind(clump)] = count.get(clump_kind(clump), 0) + 1
    kinds = {kind for count in counts for kind in count}
    return {
        kind: max(
            sum(counts[(start + k) % len(patterns)].get(kind, 0) for k in range(window))
            for start in range(len(patterns))
        )
        for kind in sorted(kinds)
    }
