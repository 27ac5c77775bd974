"""The treadmill's window: built from the settled soil's first tiles and moved on with the vehicle.

Its state (:class:`Window`) goes into the run's checkpointed state as a record
(``dataclasses.asdict``) and comes back from it (:meth:`Window.from_record`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from yade import O, utils

from analysis.core import lateral
from yade_scripts.scene import facet_rectangle, side_walls
from yade_scripts.treadmill.bodies import append_tile, hold, move_tile
from yade_scripts.treadmill.contacts import lay_boundary_contacts, lay_contacts
from yade_scripts.treadmill.joins import Joins
from yade_scripts.treadmill.parking import Pool, assign, fill_pool
from yade_scripts.treadmill.soil import Soil


@dataclass
class Window:
    """A treadmill window's state: its tiles' clump ids (not their patterns: those are the bed
    file's, read again on a resume), where it is, and what it has done."""

    tile_length: float
    tiles: list[list[int]]  # clump ids, rear tile first
    pool: Pool
    x_rear: float = 0.0  # the rear tile's start
    shifts: int = 0  # tiles moved ahead so far
    joining: bool = False  # a tile laid ahead, its contacts not given their history yet
    joins: Joins = field(default_factory=Joins)
    # The laid tiles' contacts given their settled history, and those not found; the floor's
    # and walls' also with the contacts the settled bed had no record of.
    contacts_laid: list[int] = field(default_factory=lambda: [0, 0])
    boundary_contacts_laid: list[int] = field(default_factory=lambda: [0, 0, 0])
    # Each move: iteration, wall seconds, vehicle x, spheres, memory (MB), body slots, CPU seconds.
    moves: list[list[float]] = field(default_factory=list)

    @classmethod
    def from_record(cls, record: dict) -> Window:
        """The window from its checkpointed record (``dataclasses.asdict``)."""
        return cls(
            **{
                **record,
                "tiles": [list(tile) for tile in record["tiles"]],
                "pool": Pool.from_record(record["pool"]),
                "joins": Joins.from_record(record["joins"]),
                "contacts_laid": list(record["contacts_laid"]),
                "boundary_contacts_laid": list(record["boundary_contacts_laid"]),
                "moves": [list(move) for move in record["moves"]],
            }
        )

    def soil_tile(self, place: int, soil: Soil) -> int:
        """The soil's tile (its index in the bed file's cut order) at ``place`` of the window now."""
        return (place + self.shifts) % len(soil.patterns)


def window_tiles(bed: dict) -> int:
    """The number of tiles in the window."""
    return round(bed["length"] / bed["tile_length"])


def build_window(soil: Soil, *, bed: dict, ids: dict[str, int]) -> Window:
    """The window's walls and its tiles from x = 0 (``bed.length`` over ``bed.tile_length``).

    ``soil``: the settled soil (``soil.read_tiles``), of which the window lays the first
    tiles; their contacts get their history at the first step
    (:func:`lay_window_contacts`). On a plane-strain slab
    (``bed.lateral: periodic``) the scene is a periodic cell as the settled bed's was,
    the settled cell's height, the slab's period wide and twice the window long: its floor,
    facets in pieces under half the cell, is under the window wherever the window has
    moved to, and no side walls.
    """
    material_id, tile_length = ids["grain"], bed["tile_length"]
    patterns, cell_height = soil.patterns, soil.cell_height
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
    tiles = [append_tile(pattern, k * tile_length, material_id) for k, pattern in enumerate(laid)]
    hold(tiles[0], True)
    hold(tiles[-1], True)
    grain_size = 2 * max(member[-1] for pattern in patterns for clump in pattern for member in clump)
    window = Window(tile_length=tile_length, tiles=tiles, pool=Pool.under(bed, grain_size))
    fill_pool(window.pool, patterns, tiles, material_id)
    return window


def lay_window_contacts(window: Window, soil: Soil) -> None:
    """One step of the window as built, then every contact of its tiles given its settled history.

    Called once the scene's engines are set and every body is in it (a step sizes
    YADE's force container to the bodies there are, and a force added later to a body
    appended after it aborts the run): the window then rests as the settled bed did, not
    as a bed of fresh contacts relaxing.
    """
    O.step()
    for place in range(len(window.tiles)):
        _lay_tile(window, soil, place)


def _lay_tile(window: Window, soil: Soil, place: int) -> None:
    """The settled history of the contacts of the window's tile at ``place``, counted in the
    window's ``contacts_laid`` and ``boundary_contacts_laid``."""
    tile = window.soil_tile(place, soil)
    laid = lay_contacts(window.tiles, place, soil.contacts[tile])
    window.contacts_laid = [total + count for total, count in zip(window.contacts_laid, laid, strict=True)]
    boundary = lay_boundary_contacts(window.tiles[place], soil.boundary[tile])
    window.boundary_contacts_laid = [
        total + count for total, count in zip(window.boundary_contacts_laid, boundary, strict=True)
    ]


def follow(window: Window, soil: Soil, vehicle_x: float, behind: float) -> int:
    """Move the window on while the vehicle is more than ``behind`` plus a tile from its rear edge.

    ``soil``: the soil's ``N`` tiles in their cut order (``soil.read_tiles``), of which
    the window holds ``n``; the tile moved ahead at move ``k`` (from 0) is laid as tile
    ``(n + k) mod N``, the one that settled against the front tile's front face. The tile
    laid ahead is held, and so is the old front tile until the next call: by then a step
    has made the new tile's contacts, which get their settled history
    (``contacts.lay_contacts``), and only then is the old front tile released against it.
    Called once a sample. Returns the number of tiles moved (0 almost always).
    """
    length, moved, tiles = window.tile_length, 0, window.tiles
    if window.joining:
        _release_front(window, soil)
    while vehicle_x - window.x_rear >= behind + length:
        if window.joining:  # two moves without a step between: no contacts to lay yet
            _release_front(window, soil)
        rear = tiles.pop(0)
        hold(tiles[0], True)
        window.x_rear += length
        window.shifts += 1
        fresh = soil.patterns[window.soil_tile(len(tiles), soil)]
        rear = assign(window.pool, rear, fresh)
        move_tile(rear, fresh, window.x_rear + len(tiles) * length)
        tiles.append(rear)
        hold(tiles[-1], True)
        window.joining = True
        moved += 1
    return moved


def _release_front(window: Window, soil: Soil) -> None:
    """Lay the front tile's contacts with their history, then release the tile behind it and watch it."""
    tiles = window.tiles
    _lay_tile(window, soil, len(tiles) - 1)
    hold(tiles[-2], False)
    window.joining = False
    window.joins.start(tiles[-2], tiles[-3] if len(tiles) > 3 else [])  # the rear tile is held
