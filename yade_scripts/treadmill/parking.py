"""The pool of parked clumps a window lays tiles of other clump counts from.

With the soil as long as the window (``bed.settled_length`` not given) every tile is laid
again as itself and nothing is parked. Otherwise the tile moved ahead is another tile of the
soil, with other numbers of clumps of each kind: it takes the rear tile's clumps kind by
kind, spare ones from the pool, and the rear tile's clumps it does not need are parked.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from yade import O
from yade.minieigenHP import Vector3

from analysis.core import lateral
from analysis.core.clumps import clump_kind, spares_needed
from yade_scripts.treadmill.bodies import GRAIN_MASK, HELD, append_tile, bring_to_rest, drop_member

# Where parked clumps wait: a row under the bed's floor, this many bed depths down,
# below every sampler's reach (the surface profile, the fields' grid, the sinkage);
# their members collide with nothing (collision mask 0) and every freedom is blocked.
PARKING_DEPTHS = 10.0
# Parked clumps are set this many grain sizes apart along the row, and the row restarts
# after so many (parked clumps may overlap: they collide with nothing).
PARKING_SPACING, PARKING_ROW = 2.0, 1000


@dataclass
class Pool:
    """The parked clumps by kind, and the row under the floor they wait in."""

    y: float
    z: float
    spacing: float
    count: int = 0  # clumps parked so far: the next one's place along the row
    parked: dict[str, list[int]] = field(default_factory=dict)

    @classmethod
    def under(cls, bed: dict, grain_size: float) -> Pool:
        """An empty pool whose row lies under ``bed``'s floor."""
        low, high = lateral.span(bed)
        return cls(
            y=0.5 * (low + high), z=-PARKING_DEPTHS * bed["depth"], spacing=PARKING_SPACING * grain_size
        )

    @classmethod
    def from_record(cls, record: dict) -> Pool:
        """The pool from its checkpointed record (``dataclasses.asdict``)."""
        return cls(**{**record, "parked": {kind: list(ids) for kind, ids in record["parked"].items()}})


def fill_pool(pool: Pool, patterns: list, window: list[list[int]], material_id: int) -> None:
    """Append and park the clumps the window lacks to lay any tile of the soil ``patterns``."""
    templates = {clump_kind(clump): clump for pattern in patterns for clump in pattern}
    laid: dict[str, int] = {}
    for clump_id in (c for tile in window for c in tile):
        kind = kind_of(clump_id)
        laid[kind] = laid.get(kind, 0) + 1
    for kind, needed in spares_needed(patterns, len(window)).items():
        for _ in range(needed - laid.get(kind, 0)):
            (clump_id,) = append_tile([templates[kind]], 0.0, material_id)
            pool.parked.setdefault(kind, []).append(clump_id)
    park(pool, [c for ids in pool.parked.values() for c in ids])


def kind_of(clump_id: int) -> str:
    """A clump's kind (``analysis.core.clumps.clump_kind``) from its members in the scene."""
    members = sorted(O.bodies[clump_id].shape.members)
    return clump_kind([[O.bodies[m].shape.radius] for m in members])


def park(pool: Pool, clump_ids: list[int]) -> None:
    """Take clumps out of the soil: at rest under the floor, held, contacts erased, colliding with nothing."""
    for clump_id in clump_ids:
        where = Vector3(pool.count % PARKING_ROW * pool.spacing, pool.y, pool.z)
        pool.count += 1
        clump = O.bodies[clump_id]
        shift = where - clump.state.pos
        clump.state.pos = where
        bring_to_rest(clump.state)
        clump.state.blockedDOFs = HELD
        for member_id in clump.shape.members:
            member = O.bodies[member_id]
            member.state.pos = member.state.pos + shift
            member.groupMask = 0
            drop_member(member_id)


def unpark(clump_ids: list[int]) -> None:
    """Let parked clumps' members collide again."""
    for clump_id in clump_ids:
        for member_id in O.bodies[clump_id].shape.members:
            O.bodies[member_id].groupMask = GRAIN_MASK


def assign(pool: Pool, rear: list[int], pattern: list) -> list[int]:
    """The clumps that lay ``pattern``: the rear tile's kind by kind in order, then parked ones.

    Where the pattern is the rear tile's own (a soil as long as the window), each clump
    is laid again as itself. The rear tile's clumps left over are parked.
    """
    parked = pool.parked
    spare: dict[str, list[int]] = {}
    for clump_id in rear:
        spare.setdefault(kind_of(clump_id), []).append(clump_id)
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
        parked.setdefault(kind_of(clump_id), []).append(clump_id)
    park(pool, left)
    unpark(unparked)
    return taken
