"""The treadmill bed: a window of bed tiles that moves with the vehicle.

The window is a bed settled periodic along x at the window's own length, cut into
its ``n`` tiles (``yade_scripts/tiles.py``) and laid end to end on a bottom and
two side walls. Its rearmost and frontmost tiles are held still (every degree of
freedom blocked): the front one keeps the exact settled state the next tile joins
on, the rear one holds the rut's end. Once the vehicle is one tile further from
the rear edge than where it started, the rear tile's clumps are moved ahead of the
front one and put back exactly as the settled bed had them (positions,
orientations, at rest, their contacts dropped): a fresh copy of that tile, whose
back face is the one the front tile's front face settled against across the
period. The next tile becomes the held rear one and the old front tile is released.
So the vehicle drives on ``n`` different tiles, the settled bed again each window
length, not on one tile over and over (a soil periodic at the tile's few grains,
whose runs would sample the packing of a single tile). Moved, not erased and
appended: YADE keeps a slot of its body container, and of the collider's and force
container's arrays, for every body ever inserted (about 1.6 KiB a body with steps
between the moves, measured on this build), so a window that erased and appended
its tiles grew in memory with the distance driven. The number of spheres, the
bodies' ids, the memory and the cost of a step stay those of the window however
far the vehicle drives. Runs inside YADE.
"""

from __future__ import annotations

import math

import numpy as np
import yade
from yade import O, utils
from yade.minieigenHP import Matrix3, Quaternion, Vector3

from analysis import lateral
from analysis.clumps import cut_tiles
from yade_scripts.common import facet_rectangle, side_walls
from yade_scripts.rigid import rigid_fit
from yade_scripts.tiles import tile_grains

HELD = "xyzXYZ"


def read_tiles(path: str, bed: dict) -> tuple[list, float]:
    """The tiles of a settled treadmill bed file, cut as the window lays them (clears ``O``).

    Returns each tile's clumps (members as JSON-able ``[x, y, z, r]``, x from the tile's
    start: :func:`analysis.clumps.cut_tiles`) and the height of the periodic cell the bed
    settled in. The bed must have settled periodic over the window's ``bed.length``.
    """
    O.load(path)
    grains = [[[*map(float, centre), radius] for centre, radius in clump] for clump in tile_grains()]
    length, height = float(O.cell.size[0]), float(O.cell.size[2])
    O.reset()
    if not math.isclose(length, bed["length"], rel_tol=1e-9):
        raise SystemExit(
            f"treadmill: the bed file settled periodic over {length:.6g} m, not over the window's "
            f"bed.length {bed['length']} m (a bed of an older layout: settle it again)"
        )
    return cut_tiles(grains, bed["tile_length"], int(round(bed["length"] / bed["tile_length"]))), height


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


def move_tile(clump_ids: list[int], grains: list, offset: float) -> None:
    """Put a tile's clumps back as the settled tile had them, ``offset`` along x: a fresh copy.

    Each clump's members go to the tile's coordinates for them (members in id order are
    the order they were clumped in); the clump's pose is fitted to them from its own
    members' positions in its frame (:func:`yade_scripts.rigid.rigid_fit`: another
    clump's pose would not do, the principal frames of two copies can differ by a
    half-turn). Every body comes to rest and loses its contacts, whose history
    belonged to where it was. The collider is told to sort from scratch, as an
    insertion would have made it.
    """
    for clump_id, members_settled in zip(clump_ids, grains, strict=True):
        clump = O.bodies[clump_id]
        members = clump.shape.members
        order = sorted(members)
        target = np.array([[x + offset, y, z] for x, y, z, _ in members_settled])
        local = np.array([[float(c) for c in members[member_id][0]] for member_id in order])
        rotation, origin = rigid_fit(local, target)
        clump.state.pos = Vector3(*map(float, origin))
        clump.state.ori = Quaternion(Matrix3(*map(float, rotation.ravel())))
        _bring_to_rest(clump.state)
        for member_id, (x, y, z) in zip(order, target, strict=True):
            member = O.bodies[member_id]
            member.state.pos = Vector3(float(x), float(y), float(z))
            member.state.ori = clump.state.ori * members[member_id][1]
            member.state.vel, member.state.angVel = Vector3(0, 0, 0), Vector3(0, 0, 0)
            for interaction in O.interactions.withBody(member_id):
                O.interactions.erase(interaction.id1, interaction.id2)
    for engine in O.engines:
        if isinstance(engine, yade.InsertionSortCollider):
            engine.doSort = True


def _bring_to_rest(state) -> None:
    """Zero a clump's velocity, spin and angular momentum.

    A clump free to turn is integrated by YADE's aspherical rotation (Newton's
    ``exactAsphericalRot``) from its angular momentum, not from ``angVel``: a clump
    moved ahead from the rut with its spin zeroed but its momentum kept would start
    turning as soon as it is released.
    """
    state.vel, state.angVel, state.angMom = Vector3(0, 0, 0), Vector3(0, 0, 0), Vector3(0, 0, 0)


def _hold(clump_ids: list[int], held: bool) -> None:
    for clump_id in clump_ids:
        state = O.bodies[clump_id].state
        state.blockedDOFs = HELD if held else ""
        if held:
            _bring_to_rest(state)


def build_window(patterns: list, *, bed: dict, ids: dict[str, int], cell_height: float) -> dict:
    """The window's walls and its tiles from x = 0 (``bed.length`` over ``bed.tile_length``).

    ``patterns``: the settled bed's tiles (:func:`read_tiles`). On a plane-strain slab
    (``bed.lateral: periodic``) the scene is a periodic cell as the settled bed's was,
    ``cell_height`` high, the slab's period wide and twice the window long: its floor,
    facets in pieces under half the cell, is under the window wherever the window has
    moved to, and no side walls. Returns the treadmill's state (the tiles' clump ids, not
    their patterns: those are the bed file's, read again on a resume).
    """
    material_id, tile_length = ids["grain"], bed["tile_length"]
    if lateral.is_periodic_across(bed):
        O.periodic = True
        O.bodies.enableRedirection = False  # as the settled bed's scene had it (see settle_bed)
        O.cell.setBox(2 * bed["length"], bed["width"], cell_height)
        low, _ = lateral.span(bed)
        facet_rectangle((0, low, 0), (2 * bed["length"], 0, 0), (0, bed["width"], 0), 8, 4, material_id)
    else:
        O.bodies.append(utils.wall((0, 0, 0), 2, material=material_id))
        for y, material in side_walls(bed, ids):
            O.bodies.append(utils.wall((0, y, 0), 1, material=material))
    window = [append_tile(pattern, k * tile_length, material_id) for k, pattern in enumerate(patterns)]
    _hold(window[0], True)
    _hold(window[-1], True)
    return {"tile_length": tile_length, "x_rear": 0.0, "tiles": window, "shifts": 0}


def follow(state: dict, patterns: list, vehicle_x: float, behind: float) -> int:
    """Move the window on while the vehicle is more than ``behind`` plus a tile from its rear edge.

    ``patterns``: the bed's tiles in their cut order (:func:`read_tiles`); after ``shifts``
    moves the rear tile is tile ``shifts mod n``. Returns the number of tiles moved (0
    almost always).
    """
    length, moved = state["tile_length"], 0
    window = state["tiles"]
    while vehicle_x - state["x_rear"] >= behind + length:
        rear = window.pop(0)
        _hold(window[0], True)
        _hold(window[-1], False)
        state["x_rear"] += length
        move_tile(rear, patterns[state["shifts"] % len(patterns)], state["x_rear"] + len(window) * length)
        window.append(rear)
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


def periodic_surface(x: float, xs: np.ndarray, zs: np.ndarray, period: float) -> float:
    """The bed surface at ``x`` from the window's initial profile: the bed comes round every ``period``
    (the window's length), its profile interpolated across the period's end as across any bin."""
    return float(np.interp(x, xs, zs, period=period))
