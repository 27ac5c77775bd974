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

from yade_scripts.tiles import tile_grains

HELD = "xyzXYZ"


def read_tile(path: str) -> list[list[list[float]]]:
    """The grains of a settled tile file, as JSON-able ``[x, y, z, r]`` members per clump (clears ``O``)."""
    O.load(path)
    grains = [[[*map(float, centre), radius] for centre, radius in clump] for clump in tile_grains()]
    O.reset()
    return grains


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


def build_window(grains: list, *, tile_length: float, tiles: int, width: float, material_id: int) -> dict:
    """The window's walls and ``tiles`` copies of the tile from x = 0; returns the treadmill's state."""
    half = width / 2
    for position, axis in (((0, 0, 0), 2), ((0, -half, 0), 1), ((0, half, 0), 1)):
        O.bodies.append(utils.wall(position, axis, material=material_id))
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
        moved += 1
    return moved


def periodic_surface(x: float, xs: np.ndarray, zs: np.ndarray, tile_length: float) -> float:
    """The bed surface at ``x`` from the window's initial profile: every tile is the same tile.

    Read in the window's second tile (the first is held), shifted by whole tiles.
    """
    shifted = tile_length + math.fmod(x - tile_length, tile_length) % tile_length
    return float(np.interp(shifted, xs, zs))
