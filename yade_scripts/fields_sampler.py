"""What the fields under a vehicle are made of, read from the YADE scene: grains and their contact moments.

A grain is a clump of spheres of the grain material. Per grain: its centre, velocity
and volume, and the sum over its contacts (with other grains, the vehicle's facets, the
floor and walls) of ``-f (x_c - X)``, the force on it times the branch from its centre
``X`` to the contact point ``x_c``: summed over the grains of a cell and divided by the
cell's volume, that is the cell's Love-Weber stress, compression positive
(``analysis.fields``). The contact point is taken from the member sphere's own centre
along the contact normal (``R - overlap / 2``), never from the other body's position, so
that contacts across a periodic cell's boundary need no image shift.

YADE's force convention: an interaction's ``normalForce + shearForce`` acts on its second
body and its opposite on the first; ``geom.normal`` points from the first to the second.
"""

from __future__ import annotations

import numpy as np
from yade import O


def grain_states(grain_material: int) -> tuple[list[int], np.ndarray, np.ndarray, np.ndarray]:
    """The grains' clump ids, centres ``(n, 3)``, velocities ``(n, 3)`` and volumes ``(n,)`` (m^3)."""
    ids, centres, velocities, volumes = [], [], [], []
    seen = set()
    for body in O.bodies:
        if body is None or not body.isClumpMember or body.mat.id != grain_material or body.clumpId in seen:
            continue
        seen.add(body.clumpId)
        clump = O.bodies[body.clumpId]
        ids.append(clump.id)
        centres.append(tuple(clump.state.pos))
        velocities.append(tuple(clump.state.vel))
        volumes.append(clump.state.mass / body.mat.density)
    return ids, np.array(centres).reshape(-1, 3), np.array(velocities).reshape(-1, 3), np.array(volumes)


def grain_moments(grain_material: int, index_of: dict[int, int]) -> np.ndarray:
    """Per grain (in the order of ``index_of``: clump id -> row), ``-sum_c f (x_c - X)`` as ``(n, 3, 3)``."""
    moments = np.zeros((len(index_of), 3, 3))
    for interaction in O.interactions:
        if not interaction.isReal:
            continue
        force = np.array(interaction.phys.normalForce + interaction.phys.shearForce)
        normal = np.array(interaction.geom.normal)
        overlap = interaction.geom.penetrationDepth
        for body_id, on_body, towards_other in (
            (interaction.id1, -force, normal),
            (interaction.id2, force, -normal),
        ):
            member = O.bodies[body_id]
            if not member.isClumpMember or member.mat.id != grain_material:
                continue
            row = index_of.get(member.clumpId)
            if row is None:
                continue
            contact = np.array(member.state.pos) + towards_other * (member.shape.radius - 0.5 * overlap)
            branch = contact - np.array(O.bodies[member.clumpId].state.pos)
            moments[row] -= np.outer(on_body, branch)
    return moments
