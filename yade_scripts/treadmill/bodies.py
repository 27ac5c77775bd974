"""A tile's clumps in the scene: appended, moved ahead as a fresh copy, held, brought to rest."""

from __future__ import annotations

import numpy as np
import yade
from yade import O, utils
from yade.minieigenHP import Matrix3, Quaternion, Vector3

from yade_scripts.rigid import rigid_fit

HELD = "xyzXYZ"


# The collision mask of every grain (YADE's default), restored on a parked clump laid again.
GRAIN_MASK = 1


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
        bring_to_rest(clump.state)
        for member_id, (x, y, z) in zip(order, target, strict=True):
            member = O.bodies[member_id]
            member.state.pos = Vector3(float(x), float(y), float(z))
            member.state.ori = clump.state.ori * members[member_id][1]
            drop_member(member_id)
    # A potential interaction kept from a moved grain's old place keeps its periodic cell
    # distance, and the collider, finding the pair's interaction there, does not give it
    # the new one: on a periodic slab a pair touching at its new place through another
    # image then overlapped with no contact (0.5 % of a moved tile's contacts on the
    # default campaign's slab without it). The sort from scratch below makes every
    # potential interaction again.
    O.interactions.eraseNonReal()
    for engine in O.engines:
        if isinstance(engine, yade.InsertionSortCollider):
            engine.doSort = True


def drop_member(member_id: int) -> None:
    """Stop a clump member and drop its contacts, whose history belonged to where it was.

    YADE's ``erase`` from Python does not delete a contact: it turns it back into a
    potential interaction of the collider's, keeping its periodic cell distance
    (:func:`move_tile` deletes those).
    """
    member = O.bodies[member_id]
    member.state.vel, member.state.angVel = Vector3(0, 0, 0), Vector3(0, 0, 0)
    for interaction in O.interactions.withBody(member_id):
        O.interactions.erase(interaction.id1, interaction.id2)


def bring_to_rest(state) -> None:
    """Zero a clump's velocity, spin and angular momentum.

    A clump free to turn is integrated by YADE's aspherical rotation (Newton's
    ``exactAsphericalRot``) from its angular momentum, not from ``angVel``: a clump
    moved ahead from the rut with its spin zeroed but its momentum kept would start
    turning as soon as it is released.
    """
    state.vel, state.angVel, state.angMom = Vector3(0, 0, 0), Vector3(0, 0, 0), Vector3(0, 0, 0)


def hold(clump_ids: list[int], held: bool) -> None:
    for clump_id in clump_ids:
        state = O.bodies[clump_id].state
        state.blockedDOFs = HELD if held else ""
        if held:
            bring_to_rest(state)
