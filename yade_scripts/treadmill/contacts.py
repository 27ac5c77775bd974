"""The settled history of a laid tile's contacts: with grains and with the floor and walls."""

from __future__ import annotations

import math

import yade
from yade import O
from yade.minieigenHP import Vector3


def is_boundary(body_id: int) -> bool:
    """A floor or wall of the soil (the vehicle's facets and spheres are of its own material)."""
    body = O.bodies[body_id]
    return isinstance(body.shape, (yade.Facet, yade.Wall)) and body.material.label != "wheel"


def face_of(interaction, grain_id: int) -> str:
    """The face a grain touches: the axis the contact's normal lies nearest and the side of the
    contact point the grain is on (``z+`` the floor, ``y+`` or ``y-`` a side wall), the same
    whether the face is a YADE wall or a facet of one."""
    normal = interaction.geom.normal
    axis = max(range(3), key=lambda k: abs(normal[k]))
    above = O.bodies[grain_id].state.pos[axis] - interaction.geom.contactPoint[axis]
    return "xyz"[axis] + ("+" if above > 0 else "-")


def boundary_stiffness(interaction) -> tuple[float, float, float]:
    """A floor or wall contact's stiffnesses, its shear stiffness over the root of its radius.

    YADE's Hertz-Mindlin shear stiffness is ``8 G sqrt(R)``, and ``R`` is the geometry
    functor's: a wall's contact takes the grain's radius for the wall's (``R = r/2``), a
    facet's twice it (``R = 2r/3``). A slab's or a periodic soil's boundaries are facets, a
    wall bed's window's are walls: over the root of ``R`` the ratio is the materials' alone,
    and the history laid keeps the settled bed's forces (its grains' equilibrium), not its
    displacements, across the change of body.
    """
    geom, phys = interaction.geom, interaction.phys
    first = geom.refR1 if geom.refR1 > 0 else geom.refR2
    radius = first * geom.refR2 / (first + geom.refR2)
    return float(phys.kso) / math.sqrt(radius), float(phys.kr), float(phys.ktw)


def history_vectors(phys, sign: float = 1.0) -> list[float]:
    """A contact's history (elastic shear force, bending and twisting moments) times ``sign``."""
    vectors = (phys.shearElastic, phys.momentBend, phys.momentTwist)
    return [sign * float(v) for vector in vectors for v in vector]


def grain_stiffness(phys) -> tuple[float, float, float]:
    """The stiffnesses a grain-grain contact's history is built with (shear, bending, twisting)."""
    return float(phys.kso), float(phys.kr), float(phys.ktw)


def lay_contacts(tile_clumps: list[list[int]], index: int, records: list) -> tuple[int, int]:
    """Give the contacts of the tile at ``tile_clumps[index]`` their settled history.

    ``records``: the tile's own (:attr:`Soil.contacts`), inside it and with the tile before
    it (``tile_clumps[index - 1]``, skipped for the first). The contacts must exist: the
    collider and the contact loop make them at the first step after the tile is laid.
    Returns the contacts given their history and those missing (none, where the tile lies
    as it settled).
    """
    members: dict[int, list[int]] = {}

    def member(clump_id: int, number: int) -> int:
        if clump_id not in members:
            members[clump_id] = sorted(O.bodies[clump_id].shape.members)
        return members[clump_id][number]

    laid = missing = 0
    for d, partner, partner_member, owner, owner_member, history, stiffness in records:
        if index - d < 0:
            continue
        first = member(tile_clumps[index - d][partner], partner_member)
        second = member(tile_clumps[index][owner], owner_member)
        contact = O.interactions[first, second] if O.interactions.has(first, second) else None
        if contact is None or not contact.isReal:
            missing += 1
            continue
        phys = contact.phys
        give_history(
            phys, grain_stiffness(phys), [(history, stiffness)], 1.0 if contact.id1 == first else -1.0
        )
        laid += 1
    return laid, missing


def give_history(phys, now: tuple, histories: list[tuple[list[float], tuple]], factor: float) -> None:
    """Set a contact's shear force and rolling moments to the sum of ``histories`` times ``factor``.

    Each history is scaled by the contact's stiffness ``now`` over the one it was built with
    (the same overlaps and displacements: 1 on the bed's own material; a stiffness of 0
    holds no history to scale); ``factor`` holds the sign (YADE's vectors change sign with
    the order) and any share.
    """
    total = [0.0] * 9
    for history, stiffness in histories:
        scales = [factor * (k / k0 if k0 else 0.0) for k, k0 in zip(now, stiffness, strict=True)]
        total = [t + scales[k // 3] * v for k, (t, v) in enumerate(zip(total, history, strict=True))]
    phys.shearElastic, phys.momentBend, phys.momentTwist = (Vector3(*total[k : k + 3]) for k in (0, 3, 6))


def lay_boundary_contacts(tile: list[int], records: list) -> tuple[int, int, int]:
    """Give the contacts of a tile's grains with the floor and walls their settled history.

    ``tile``: the tile's clump ids; ``records``: its own (:attr:`Soil.boundary`). A grain's
    history on a side is shared equally by the contacts it has there now (a grain at the
    edge of two of the floor's facets touches both, in the settled bed or in the window).
    Returns the contacts given their history, the settled grain sides with no contact to
    give it to, and the contacts on a side the settled grain did not touch (left fresh): the
    last two none where the tile lies as it settled.
    """
    by_grain: dict[tuple[int, int, str], list] = {}
    for index, member, side, history, stiffness in records:
        by_grain.setdefault((index, member, side), []).append((history, stiffness))
    faces: dict[tuple[int, int, str], list] = {}
    for index, clump_id in enumerate(tile):
        for member, grain_id in enumerate(sorted(O.bodies[clump_id].shape.members)):
            for contact in O.interactions.withBody(grain_id):
                if is_boundary(contact.id2 if contact.id1 == grain_id else contact.id1):
                    key = (index, member, face_of(contact, grain_id))
                    faces.setdefault(key, []).append((grain_id, contact))
    laid = 0
    for key, histories in by_grain.items():
        contacts = faces.get(key, [])
        for grain_id, contact in contacts:
            sign = -1.0 if contact.id1 == grain_id else 1.0
            give_history(contact.phys, boundary_stiffness(contact), histories, sign / len(contacts))
            laid += 1
    missing = sum(1 for key in by_grain if key not in faces)
    unmatched = sum(len(contacts) for key, contacts in faces.items() if key not in by_grain)
    return laid, missing, unmatched
