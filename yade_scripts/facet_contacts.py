"""One contact per place a grain touches a facet mesh: which of a grain's facet contacts are real.

YADE's facet-sphere geometry (``Ig2_Facet_Sphere_ScGeom``) treats every facet alone: a
sphere near an edge or vertex shared by several facets of one rigid mesh gets a contact
with each of them, at the same or nearly the same place, and the contact law sums them.
On a polygonal rim of 6 mm segments under grains of 7-17 mm, a grain over a segment edge
gets two contacts, one over a wheel vertex up to six (the slab's periodic seam doubles the
count). Measured on a verification-campaign wheel mid-drive, a third of the normal force on
the wheel came from such duplicates. The same problem in other DEM codes (LIGGGHTS,
Lethe) is solved as here: a contact on a facet's face is real; a contact on a facet's edge
or vertex is real only if no real contact of the same grain lies on a facet sharing a
vertex with it (the neighbouring face already holds that contact), and of several such
edge or vertex contacts around one feature only the deepest is.

Pure numpy, no YADE: the YADE side (``vehicle_contacts.FacetContacts``) reads the scene into
:class:`Candidate` rows and mutes the contacts this module rejects.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Candidate:
    """One facet contact of one grain: which facet, on its face or not, how deep, where, real now or not."""

    key: int  # a stable tie-break (the facet's body id)
    facet: int  # index of the facet in the mesh's adjacency
    on_face: bool  # the contact normal is the facet's normal: the grain's centre projects inside it
    depth: float
    point: np.ndarray  # contact point (m)
    normal: np.ndarray = dataclasses.field(default_factory=lambda: np.full(3, np.nan))  # unit contact normal
    real_now: bool = False  # real before this choice: it keeps its place against ties


def vertex_adjacency(
    vertices: np.ndarray, tolerance: float, period: Sequence[float | None] = (None, None, None)
) -> list[frozenset[int]]:
    """For each facet, the facets (itself included) that share at least one vertex with it.

    ``vertices``: ``(n, 3, 3)``, each facet's three vertices, all in one frame.
    Vertices closer than ``tolerance`` are one vertex; along an axis with a ``period``
    (a plane-strain slab's width) positions are compared modulo it, so that the facets
    at the two edges of a mesh that spans the period meet across its seam.
    """
    points = np.asarray(vertices, dtype=float).reshape(-1, 3).copy()
    for axis, length in enumerate(period):
        if length:
            # floor, not round: y = +L/2 and y = -L/2 must land on the same side.
            points[:, axis] -= length * np.floor(points[:, axis] / length + 1e-9)
    keys = np.round(points / tolerance).astype(np.int64)
    owners: dict[tuple[int, int, int], set[int]] = {}
    for index, key in enumerate(map(tuple, keys)):
        owners.setdefault(key, set()).add(index // 3)
    adjacency: list[set[int]] = [{i} for i in range(len(vertices))]
    for facets in owners.values():
        for facet in facets:
            adjacency[facet] |= facets
    return [frozenset(a) for a in adjacency]


def _periodic_distance(a: np.ndarray, b: np.ndarray, period: Sequence[float | None]) -> float:
    delta = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    for axis, length in enumerate(period):
        if length:
            delta[axis] -= length * np.round(delta[axis] / length)
    return float(np.linalg.norm(delta))


def real_contacts(
    candidates: Iterable[Candidate],
    adjacency: Sequence[frozenset[int]],
    tolerance: float,
    period: Sequence[float | None] = (None, None, None),
    parallel_cosine: float = 1.0,
) -> list[Candidate]:
    """The contacts of one grain with one rigid facet mesh that are real, deepest first.

    Face contacts are real, one per place: not two at one point (a grain's centre over the
    shared edge of two facets exactly), nor two on neighbouring facets whose normals agree
    within ``parallel_cosine`` (one flat face cut into triangles: the second is an edge
    contact its facet's motion made look like a face one); neighbours folded by more, a
    concave corner, hold two. Edge and vertex contacts are real unless a facet sharing a
    vertex with theirs already has a real contact, taken deepest first. Depths equal
    within ``tolerance`` are a tie (two facets compute one edge's depth each in its own
    frame, a few bits apart), and a tie goes to the contact that is real now, then to the
    smaller ``key``, so that the choice neither flickers from step to step nor depends on
    the order YADE lists interactions in.
    """
    ordered = _ties_to_the_real(sorted(candidates, key=lambda c: (-c.depth, c.key)), tolerance)
    kept: list[Candidate] = []
    for candidate in (c for c in ordered if c.on_face):
        if all(
            _periodic_distance(candidate.point, k.point, period) > tolerance
            and not (
                k.facet in adjacency[candidate.facet]
                and abs(float(k.normal @ candidate.normal)) >= parallel_cosine
            )
            for k in kept
        ):
            kept.append(candidate)
    for candidate in (c for c in ordered if not c.on_face):
        neighbours = adjacency[candidate.facet]
        if all(k.facet not in neighbours for k in kept):
            kept.append(candidate)
    return sorted(kept, key=lambda c: (-c.depth, c.key))


def _ties_to_the_real(ordered: list[Candidate], tolerance: float) -> list[Candidate]:
    """``ordered`` (deepest first), each run of depths within ``tolerance`` of its first led by a real one."""
    out: list[Candidate] = []
    rest = list(ordered)
    while rest:
        head = rest[0]
        tied = [c for c in rest if head.depth - c.depth <= tolerance]
        tied.sort(key=lambda c: (not c.real_now, c.key))
        out.extend(tied)
        rest = [c for c in rest if head.depth - c.depth > tolerance]
    return out
