"""A settled treadmill soil: its tiles cut as the window lays them, their settled contacts, its surface."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from yade import O

from analysis.core.clumps import (
    boundary_contacts,
    cut_tiles,
    soil_contacts,
    soil_length,
    tile_places,
)
from yade_scripts.tiles import cell_wrap, clump_members, tile_grains
from yade_scripts.treadmill.contacts import (
    boundary_stiffness,
    face_of,
    grain_stiffness,
    history_vectors,
    is_boundary,
)


class Soil(NamedTuple):
    """A settled treadmill soil as the window lays it (:func:`read_tiles`)."""

    patterns: list  # each tile's clumps, members as [x, y, z, r], x from the tile's start
    cell_height: float  # of the periodic cell the bed settled in
    contacts: list  # per tile, the settled contacts it lays (analysis.core.clumps.soil_contacts)
    boundary: list  # per tile, its grains' settled contacts with the floor and walls (boundary_contacts)


def read_tiles(path: str, bed: dict) -> Soil:
    """A settled treadmill bed file's tiles, cut as the window lays them, and contacts (clears ``O``).

    Each tile's clumps are :func:`analysis.core.clumps.cut_tiles`' cut; each tile's contacts are
    the settled grain-grain contacts inside it and with the tile before it, their shear
    and rolling history with them (:func:`settled_contacts`). The bed must have settled
    periodic over the soil's length (:func:`analysis.core.clumps.soil_length`).
    """
    O.load(path)
    grains = [[[*map(float, centre), radius] for centre, radius in clump] for clump in tile_grains()]
    length, height = float(O.cell.size[0]), float(O.cell.size[2])
    if not math.isclose(length, soil_length(bed), rel_tol=1e-9):
        O.reset()
        raise SystemExit(
            f"treadmill: the bed file settled periodic over {length:.6g} m, not over the soil's "
            f"{soil_length(bed):.6g} m (bed.settled_length, or bed.length without it: settle it again)"
        )
    count = round(soil_length(bed) / bed["tile_length"])
    places = tile_places(grains, bed["tile_length"], count)
    contacts, skipped = soil_contacts(places, count, settled_contacts())
    boundary = boundary_contacts(places, count, settled_boundary_contacts())
    O.reset()
    if skipped:
        raise SystemExit(
            f"treadmill: {skipped} settled contacts span more than one tile (bed.tile_length too short)"
        )
    return Soil(cut_tiles(grains, bed["tile_length"], count), height, contacts, boundary)


def settled_contacts() -> list[tuple]:
    """The loaded bed's grain-grain contacts for :func:`analysis.core.clumps.soil_contacts`.

    Each as (clump, member, clump, member, periods, history, stiffness), clumps and members
    numbered as :func:`yade_scripts.tiles.tile_grains` lists them, ``periods`` how many
    cell lengths the second grain's touching image lies ahead of the first's clump's cell,
    the history the contact's elastic shear force, bending and twisting moments
    (Hertz-Mindlin's state: a contact laid without it starts with none and the grains
    slide until it is rebuilt, releasing kinetic energy), and the stiffnesses they were
    built with (shear ``kso``, bending ``kr``, twisting ``ktw``): a run of other contact
    stiffness (a set of similar stiffness on the reference's bed) scales each by its own.
    """
    length = float(O.cell.size[0])
    where = _grain_numbers()
    contacts = []
    for interaction in O.interactions:
        if not interaction.isReal or interaction.id1 not in where or interaction.id2 not in where:
            continue
        clump_a, member_a, wrap_a = where[interaction.id1]
        clump_b, member_b, wrap_b = where[interaction.id2]
        periods = round((wrap_b + interaction.cellDist[0] * length - wrap_a) / length)
        phys = interaction.phys
        contacts.append(
            (clump_a, member_a, clump_b, member_b, periods, history_vectors(phys), grain_stiffness(phys))
        )
    return contacts


def _grain_numbers() -> dict[int, tuple[int, int, float]]:
    """Each grain's clump and member, numbered as :func:`yade_scripts.tiles.tile_grains` lists
    them, and its clump's wrap into the cell, by the grain's body id."""
    where = {}
    for number, (clump_id, members) in enumerate(clump_members().items()):
        wrap = cell_wrap(clump_id)
        for index, member_id in enumerate(members):
            where[member_id] = (number, index, wrap)
    return where


def settled_boundary_contacts() -> list[tuple]:
    """The loaded bed's grain contacts with its floor and walls (``analysis.core.clumps.boundary_contacts``).

    Each as (clump, member, side, history, stiffness), numbered as :func:`settled_contacts`
    numbers them, ``side`` the face the grain rests on (:func:`face_of`). The floor's
    tangential force holds the bottom grains as the grains' contacts hold each other:
    laid without it, a bottom grain slides, and the grains it carried roll into the pore
    it leaves (measured on the default campaign's slab: a tile of the settled bed continued
    with its floor's shear zeroed rose from 1e-7 to 2.0e-4 ``M g h`` within 900 steps).
    """
    where = _grain_numbers()
    contacts = []
    for interaction in O.interactions:
        if not interaction.isReal:
            continue
        grain_id = next((i for i in (interaction.id1, interaction.id2) if i in where), None)
        other = interaction.id2 if grain_id == interaction.id1 else interaction.id1
        if grain_id is None or not is_boundary(other):
            continue
        clump, member, _ = where[grain_id]
        # As the grain's partner holds them first: YADE's vectors change sign with the order.
        history = history_vectors(interaction.phys, -1.0 if interaction.id1 == grain_id else 1.0)
        contacts.append(
            (clump, member, face_of(interaction, grain_id), history, boundary_stiffness(interaction))
        )
    return contacts


def soil_spheres(patterns: list, tile_length: float) -> np.ndarray:
    """The whole soil's spheres as rows ``[x, y, z, r]``, each tile at its place along x.

    The window lays its tiles from x = 0 with the same shifts, so the rows of the tiles it
    holds are its spheres' positions at their laying.
    """
    return np.array(
        [
            (x + k * tile_length, y, z, radius)
            for k, pattern in enumerate(patterns)
            for clump in pattern
            for x, y, z, radius in clump
        ],
        dtype=float,
    )


def periodic_surface(x: float, xs: np.ndarray, zs: np.ndarray, period: float) -> float:
    """The bed surface at ``x`` from the soil's profile: the soil comes round every ``period``
    (:func:`analysis.core.clumps.soil_length`), its profile interpolated across the period's end."""
    return float(np.interp(x, xs, zs, period=period))
