"""The treadmill bed: a window of bed tiles that moves with the vehicle.

The window is ``n`` copies of a tile settled periodic along x
(``yade_scripts/tiles.py``) laid end to end on a bottom and two side walls. Its
rearmost and frontmost tiles are held still (every degree of freedom blocked):
the front one keeps the exact settled state the next tile joins on, the rear
one holds the rut's end. Once the vehicle is one tile further from the rear
edge than where it started, the rear tile's clumps are erased, the next tile
becomes the held rear one, the held front tile is released and a fresh copy is
joined on ahead of it, held in its turn. The number of spheres, the memory and
the cost of a step stay those of the window however far the vehicle drives.
Runs inside YADE.
"""

from __future__ import annotations

import math

import numpy as np
from yade import O, utils
from yade.minieigenHP import Vector3

from analysis import lateral
from yade_scripts.common import facet_rectangle, side_walls
from yade_scripts.tiles import tile_grains

HELD = "xyzXYZ"


def read_tile(path: str) -> tuple[list[list[list[float]]], float]:
    """The grains of a settled tile file, as JSON-able ``[x, y, z, r]`` members per clump (clears ``O``).

    Also returns the height of the periodic cell the tile settled in.
    """
    O.load(path)
    grains = [[[*map(float, centre), radius] for centre, radius in clump] for clump in tile_grains()]
    height = float(O.cell.size[2])
    O.reset()
    return grains, height


def append_tile(grains: list, offset: float, material_id: int) -> list[int]:
    """Append a copy of the tile's clumps shifted by ``offset`` along x; returns their clump ids."""
    ids = []
    for clump in grains:
        members = [
            utils.sphere(Vector3(x + offset, y, z), radius, material=material_id) for x, y, z, radius in clump
        ]
        clump_id, _ = O.bodies.appendClumped(members)
        ids.append(int(clump_id))
    return ids


def _hold(clump_ids: list[int], held: bool) -> None:
    for clump_id in clump_ids:
        state = O.bodies[clump_id].state
        state.blockedDOFs = HELD if held else ""
        if held:
            state.vel, state.angVel = Vector3(0, 0, 0), Vector3(0, 0, 0)


def build_window(grains: list, *, bed: dict, ids: dict[str, int], cell_height: float) -> dict:
    """The window's walls and its tiles from x = 0 (``bed.length`` over ``bed.tile_length``).

    On a plane-strain slab (``bed.lateral: periodic``) the scene is a periodic cell as
    the tile's was, ``cell_height`` high, the slab's period wide and twice the window
    long: its floor, facets in pieces under half the cell, is under the window wherever
    the window has moved to, and no side walls. Returns the treadmill's state.
    """
    material_id, tile_length = ids["grain"], bed["tile_length"]
    if lateral.is_periodic_across(bed):
        O.periodic = True
        O.bodies.enableRedirection = False  # the window erases its rear tiles (see settle_bed)
        O.cell.setBox(2 * bed["length"], bed["width"], cell_height)
        low, _ = lateral.span(bed)
        facet_rectangle((0, low, 0), (2 * bed["length"], 0, 0), (0, bed["width"], 0), 8, 4, material_id)
    else:
        O.bodies.append(utils.wall((0, 0, 0), 2, material=material_id))
        for y, material in side_walls(bed, ids):
            O.bodies.append(utils.wall((0, y, 0), 1, material=material))
    tiles = int(round(bed["length"] / tile_length))
    window = [append_tile(grains, k * tile_length, material_id) for k in range(tiles)]
    _hold(window[0], True)
    _hold(window[-1], True)
    return {"tile_length": tile_length, "x_rear": 0.0, "tiles": window, "shifts": 0, "grains": grains}


def follow(state: dict, vehicle_x: float, behind: float, material_id: int) -> int:
    """Move the window on while the vehicle is more than ``behind`` plus a tile from its rear edge.

    Returns the number of tiles moved (0 almost always).
    """
    length, moved = state["tile_length"], 0
    window = state["tiles"]
    while vehicle_x - state["x_rear"] >= behind + length:
        for clump_id in window.pop(0):
            O.bodies.erase(clump_id, True)
        _hold(window[0], True)
        _hold(window[-1], False)
        state["x_rear"] += length
        front = state["x_rear"] + len(window) * length
        window.append(append_tile(state["grains"], front, material_id))
        _hold(window[-1], True)
        state["shifts"] += 1
        if state.get("watch"):  # a move before the last one's watch ended: keep what it saw
            state.setdefault("join_kinetic_ratios", []).append(state["watch"]["max_ratio"])
        state["watch"] = {"clumps": list(window[-2]), "samples": 0, "max_ratio": 0.0}
        moved += 1
    return moved


# Samples after a move over which the released tile's kinetic energy is watched.
JOIN_WATCH_SAMPLES = 20


def watch_join(state: dict, *, gravity: float, depth: float) -> float | None:
    """After a move, the largest kinetic energy of the tile just released, over its ``M g depth``.

    The released tile now touches the fresh one across their join; a gap or an
    overlap there would set it moving (so would the vehicle's bow wave, if it
    reaches that far). Called once a sample; once :data:`JOIN_WATCH_SAMPLES`
    samples are seen, appends that largest ratio to ``state["join_kinetic_ratios"]``
    and returns it (None before and after).
    """
    watch = state.get("watch")
    if not watch:
        return None
    watch["max_ratio"] = max(watch["max_ratio"], clump_kinetic_ratio(watch["clumps"], gravity, depth))
    watch["samples"] += 1
    if watch["samples"] < JOIN_WATCH_SAMPLES:
        return None
    state["watch"] = None
    state.setdefault("join_kinetic_ratios", []).append(watch["max_ratio"])
    return watch["max_ratio"]


def clump_kinetic_ratio(clump_ids: list[int], gravity: float, height: float) -> float:
    """Kinetic energy of the clumps (translation and rotation) over their ``M g height``."""
    kinetic = mass = 0.0
    for clump_id in clump_ids:
        state = O.bodies[clump_id].state
        spin = state.ori.conjugate() * state.angVel  # in the principal frame of the inertia
        kinetic += 0.5 * state.mass * state.vel.squaredNorm()
        kinetic += 0.5 * sum(state.inertia[i] * spin[i] ** 2 for i in range(3))
        mass += state.mass
    return kinetic / (mass * gravity * height)


def periodic_surface(x: float, xs: np.ndarray, zs: np.ndarray, tile_length: float) -> float:
    """The bed surface at ``x`` from the window's initial profile: every tile is the same tile.

    Read in the window's second tile (the first is held), shifted by whole tiles.
    """
    shifted = tile_length + math.fmod(x - tile_length, tile_length) % tile_length
    return float(np.interp(shifted, xs, zs))
