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
from analysis.clumps import clump_kind, cut_tiles, soil_length, spares_needed
from yade_scripts.common import facet_rectangle, side_walls
from yade_scripts.rigid import rigid_fit
from yade_scripts.tiles import tile_grains

HELD = "xyzXYZ"


def read_tiles(path: str, bed: dict) -> tuple[list, float]:
    """The tiles of a settled treadmill bed file, cut as the window lays them (clears ``O``).

    Returns each tile's clumps (members as JSON-able ``[x, y, z, r]``, x from the tile's
    start: :func:`analysis.clumps.cut_tiles`) and the height of the periodic cell the bed
    settled in. The bed must have settled periodic over the soil's length
    (:func:`analysis.clumps.soil_length`).
    """
    O.load(path)
    grains = [[[*map(float, centre), radius] for centre, radius in clump] for clump in tile_grains()]
    length, height = float(O.cell.size[0]), float(O.cell.size[2])
    O.reset()
    if not math.isclose(length, soil_length(bed), rel_tol=1e-9):
        raise SystemExit(
            f"treadmill: the bed file settled periodic over {length:.6g} m, not over the soil's "
            f"{soil_length(bed):.6g} m (bed.settled_length, or bed.length without it: settle it again)"
        )
    return cut_tiles(grains, bed["tile_length"], round(soil_length(bed) / bed["tile_length"])), height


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


def window_tiles(bed: dict) -> int:
    """The number of tiles in the window."""
    return round(bed["length"] / bed["tile_length"])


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
        misfit = float(np.abs(origin + local @ rotation.T - target).max())
        if misfit > 1e-9 * members_settled[0][3]:
            raise SystemExit(
                f"treadmill: clump {clump_id} does not fit the place it is laid at ({misfit:.3g} m off): "
                "a clump of another shape (the tiles' clumps and the window's must be copies of one template)"
            )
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

    ``patterns``: the settled soil's tiles (:func:`read_tiles`), of which the window lays
    the first ones. On a plane-strain slab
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
    laid = patterns[: window_tiles(bed)]
    window = [append_tile(pattern, k * tile_length, material_id) for k, pattern in enumerate(laid)]
    _hold(window[0], True)
    _hold(window[-1], True)
    state = {"tile_length": tile_length, "x_rear": 0.0, "tiles": window, "shifts": 0}
    grain_size = 2 * max(member[-1] for pattern in patterns for clump in pattern for member in clump)
    state["parking"] = _parking(bed, grain_size)
    state["parked"] = _park_spares(patterns, window, state["parking"], material_id)
    return state


def _park_spares(
    patterns: list, window: list[list[int]], parking: dict, material_id: int
) -> dict[str, list[int]]:
    """Append and park the clumps the window lacks to lay any tile of a soil longer than it.

    With the soil as long as the window (``bed.settled_length`` not given) every tile is
    laid again as itself and nothing is parked. Otherwise the tile moved ahead is another
    tile of the soil, with other numbers of clumps of each kind: it takes the rear tile's
    clumps kind by kind, spare ones from the parked pool, and the rear tile's clumps it
    does not need are parked. Returns the parked clump ids by kind.
    """
    templates = {clump_kind(clump): clump for pattern in patterns for clump in pattern}
    laid: dict[str, int] = {}
    for clump_id in (c for tile in window for c in tile):
        kind = _kind_of(clump_id)
        laid[kind] = laid.get(kind, 0) + 1
    parked: dict[str, list[int]] = {}
    for kind, needed in spares_needed(patterns, len(window)).items():
        for _ in range(needed - laid.get(kind, 0)):
            (clump_id,) = append_tile([templates[kind]], 0.0, material_id)
            parked.setdefault(kind, []).append(clump_id)
    _park([c for ids in parked.values() for c in ids], parking)
    return parked


def _kind_of(clump_id: int) -> str:
    members = sorted(O.bodies[clump_id].shape.members)
    return clump_kind([[O.bodies[m].shape.radius] for m in members])


# Where parked clumps wait: a row under the bed's floor, this many bed depths down,
# below every sampler's reach (the surface profile, the fields' grid, the sinkage);
# their members collide with nothing (collision mask 0) and every freedom is blocked.
PARKING_DEPTHS = 10.0
# Parked clumps are set this many grain sizes apart along the row, and the row restarts
# after so many (parked clumps may overlap: they collide with nothing).
PARKING_SPACING, PARKING_ROW = 2.0, 1000


def _parking(bed: dict, grain_size: float) -> dict:
    low, high = lateral.span(bed)
    return {
        "y": 0.5 * (low + high),
        "z": -PARKING_DEPTHS * bed["depth"],
        "spacing": PARKING_SPACING * grain_size,
        "count": 0,
    }


def _park(clump_ids: list[int], parking: dict) -> None:
    """Take clumps out of the soil: at rest under the floor, held, contacts erased, colliding with nothing."""
    for clump_id in clump_ids:
        where = Vector3(parking["count"] % PARKING_ROW * parking["spacing"], parking["y"], parking["z"])
        parking["count"] += 1
        clump = O.bodies[clump_id]
        shift = where - clump.state.pos
        clump.state.pos = where
        _bring_to_rest(clump.state)
        clump.state.blockedDOFs = HELD
        for member_id in clump.shape.members:
            member = O.bodies[member_id]
            member.state.pos = member.state.pos + shift
            member.state.vel, member.state.angVel = Vector3(0, 0, 0), Vector3(0, 0, 0)
            member.groupMask = 0
            for interaction in O.interactions.withBody(member_id):
                O.interactions.erase(interaction.id1, interaction.id2)


def _unpark(clump_ids: list[int]) -> None:
    for clump_id in clump_ids:
        for member_id in O.bodies[clump_id].shape.members:
            O.bodies[member_id].groupMask = GRAIN_MASK


# The collision mask of every grain (YADE's default), restored on a parked clump laid again.
GRAIN_MASK = 1


def _assign(rear: list[int], pattern: list, parked: dict[str, list[int]], parking: dict) -> list[int]:
    """The clumps that lay ``pattern``: the rear tile's kind by kind in order, then parked ones.

    Where the pattern is the rear tile's own (a soil as long as the window), each clump
    is laid again as itself. The rear tile's clumps left over are parked.
    """
    spare: dict[str, list[int]] = {}
    for clump_id in rear:
        spare.setdefault(_kind_of(clump_id), []).append(clump_id)
    taken, unparked = [], []
    for clump in pattern:
        kind = clump_kind(clump)
        if spare.get(kind):
            taken.append(spare[kind].pop(0))
        elif parked.get(kind):
            unparked.append(parked[kind].pop())
            taken.append(unparked[-1])
        else:
            raise SystemExit(f"treadmill: no clump of kind {kind} left to lay a tile (the pool is too small)")
    left = [c for ids in spare.values() for c in ids]
    for clump_id in left:
        parked.setdefault(_kind_of(clump_id), []).append(clump_id)
    _park(left, parking)
    _unpark(unparked)
    return taken


def follow(state: dict, patterns: list, vehicle_x: float, behind: float) -> int:
    """Move the window on while the vehicle is more than ``behind`` plus a tile from its rear edge.

    ``patterns``: the soil's ``N`` tiles in their cut order (:func:`read_tiles`), of which
    the window holds ``n``; the tile moved ahead at move ``k`` (from 0) is laid as tile
    ``(n + k) mod N``, the one that settled against the front tile's front face. Returns
    the number of tiles moved (0 almost always).
    """
    length, moved = state["tile_length"], 0
    window = state["tiles"]
    while vehicle_x - state["x_rear"] >= behind + length:
        rear = window.pop(0)
        _hold(window[0], True)
        _hold(window[-1], False)
        state["x_rear"] += length
        fresh = patterns[(len(window) + 1 + state["shifts"]) % len(patterns)]
        if "parked" in state:  # absent only in a checkpoint of a run from before the pool
            rear = _assign(rear, fresh, state["parked"], state["parking"])
        move_tile(rear, fresh, state["x_rear"] + len(window) * length)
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
    """The bed surface at ``x`` from the soil's profile: the soil comes round every ``period``
    (:func:`analysis.clumps.soil_length`), its profile interpolated across the period's end."""
    return float(np.interp(x, xs, zs, period=period))
