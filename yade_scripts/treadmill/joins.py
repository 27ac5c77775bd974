"""The treadmill's joins watched: the kinetic energy of a tile released against a fresh one, and a
fixed bed's control for it.

The released tile now touches the fresh one across their join; a gap or an overlap there
would set it moving. So would the vehicle: its bow wave, if it reaches that far, and the
elastic waves its grousers send through the whole bed. The tile behind it (free since the
last move) is watched over the same samples: what the vehicle stirs one tile nearer to it.
That is context, not a control: it is nearer the vehicle and touches the join's tile, so a
released tile below it does not show its join sound. The control is a fixed bed's grains as
far ahead of the vehicle (:func:`watch_as_joins`, a run's ``join_control``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from yade import O

from yade_scripts.tiles import clump_members

# Samples after a move over which the released tile's kinetic energy is watched.
JOIN_WATCH_SAMPLES = 20


@dataclass
class JoinWatch:
    """One join under watch: the released clumps, the tile behind them, and the largest ratios so far."""

    clumps: list[int]
    behind: list[int]  # empty in a window of 3 tiles (the rear tile is held)
    samples: int = 0
    max_ratio: float = 0.0
    behind_max_ratio: float = 0.0


@dataclass
class Joins:
    """The joins watched so far: each released tile's largest kinetic energy over its ``M g depth``
    and, aligned with them, the tile behind's (None where there was none), and the watch going on."""

    kinetic_ratios: list[float] = field(default_factory=list)
    behind_kinetic_ratios: list[float | None] = field(default_factory=list)
    watch: JoinWatch | None = None

    @classmethod
    def from_record(cls, record: dict) -> Joins:
        """The joins from their checkpointed record (``dataclasses.asdict``)."""
        watch = record.get("watch")
        return cls(
            list(record["kinetic_ratios"]),
            list(record["behind_kinetic_ratios"]),
            JoinWatch(**watch) if watch else None,
        )

    def start(self, clumps: list[int], behind: list[int]) -> None:
        """Watch a new join; a watch not ended yet keeps what it saw."""
        if self.watch is not None:
            self.keep(self.watch)
        self.watch = JoinWatch(list(clumps), list(behind))

    def keep(self, watch: JoinWatch) -> None:
        """Append what a watch saw: the released tile's largest ratio and the tile behind's."""
        self.kinetic_ratios.append(watch.max_ratio)
        self.behind_kinetic_ratios.append(watch.behind_max_ratio if watch.behind else None)


def watch_join(joins: Joins, *, gravity: float, depth: float) -> float | None:
    """After a move, the largest kinetic energy of the tile just released, over its ``M g depth``.

    Called once a sample; once :data:`JOIN_WATCH_SAMPLES` samples are seen, appends the two
    largest ratios to ``joins`` and returns the released tile's (None before and after).
    """
    watch = joins.watch
    if watch is None:
        return None
    watch.max_ratio = max(watch.max_ratio, clump_kinetic_ratio(watch.clumps, gravity, depth))
    if watch.behind:
        watch.behind_max_ratio = max(
            watch.behind_max_ratio, clump_kinetic_ratio(watch.behind, gravity, depth)
        )
    watch.samples += 1
    if watch.samples < JOIN_WATCH_SAMPLES:
        return None
    joins.watch = None
    joins.keep(watch)
    return watch.max_ratio


@dataclass
class JoinControl:
    """A fixed bed's control for the treadmill's joins (:func:`watch_as_joins`).

    ``ahead``: where a treadmill releases its tile relative to its vehicle (m, the tile's rear
    face); ``length``: its tile's; ``next_x``: the vehicle's place at the next move a
    treadmill would make; ``at_x``: the vehicle's place at each watch started; ``due``: where
    the next watch starts, one sample after a move.
    """

    ahead: float
    length: float
    next_x: float
    at_x: list[float] = field(default_factory=list)
    due: float | None = None
    joins: Joins = field(default_factory=Joins)

    @classmethod
    def from_spec(cls, spec: dict, start_x: float) -> JoinControl:
        """From the run's ``join_control`` parameters (``ahead``, ``length``) and the vehicle's start."""
        length = float(spec["length"])
        return cls(ahead=float(spec["ahead"]), length=length, next_x=start_x + length)

    @classmethod
    def from_record(cls, record: dict) -> JoinControl:
        """The control from its checkpointed record (``dataclasses.asdict``)."""
        return cls(**{**record, "at_x": list(record["at_x"]), "joins": Joins.from_record(record["joins"])})


def watch_as_joins(control: JoinControl, vehicle_x: float, bed_length: float) -> bool:
    """On a fixed bed, watch the grains where a treadmill would release a tile, as it would.

    A treadmill of tiles ``length`` long moves a tile each ``length`` the vehicle drives and,
    one sample later, releases the one that was the front tile, ``ahead`` of the vehicle's
    place at the move: with the vehicle on the bed, that tile's kinetic energy after its join
    (:func:`watch_join`) is the join's and the vehicle's disturbance together. Here the same
    span of an unbroken bed, as far ahead and one sample after the same place, is watched
    over the same samples, and the tile length behind it: what the vehicle alone sets moving
    there. It is a control for the vehicle's part, not a like-for-like twin: the treadmill's
    tile was held until its release (at rest, against a held front tile after it), where the
    control's grains were free all along. Called once a sample with :func:`watch_join` on
    ``control.joins``; a span reaching past ``bed_length`` (or empty) is not watched.
    Returns whether a watch started.
    """
    length = control.length
    due, control.due = control.due, None
    if vehicle_x >= control.next_x:
        # Where the treadmill's threshold was crossed, as its move records it: the vehicle's x then.
        control.due = vehicle_x + control.ahead
        control.next_x += length * (1 + math.floor((vehicle_x - control.next_x) / length))
    if due is None or due + length > bed_length:
        return False
    at = {clump: float(O.bodies[clump].state.pos[0]) for clump in clump_members()}
    clumps = [clump for clump, x in at.items() if due <= x < due + length]
    if not clumps:
        return False
    control.joins.start(clumps, [clump for clump, x in at.items() if due - length <= x < due])
    control.at_x.append(due - control.ahead)
    return True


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
