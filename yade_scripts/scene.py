"""The scene every YADE job steps: its engines, time step, walls and sphere count."""

from __future__ import annotations

import numpy as np
import yade
from yade import (
    Bo1_Facet_Aabb,
    Bo1_Sphere_Aabb,
    Bo1_Wall_Aabb,
    ForceResetter,
    Ig2_Facet_Sphere_ScGeom,
    Ig2_Sphere_Sphere_ScGeom,
    Ig2_Wall_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Law2_ScGeom_MindlinPhys_Mindlin,
    NewtonIntegrator,
    O,
    utils,
)
from yade.minieigenHP import Vector3

from analysis.core import lateral
from analysis.core.lateral import SYMMETRY_MATERIAL


def facet_rectangle(corner, u, v, pieces_u: int, pieces_v: int, material_id: int) -> None:
    """A rectangle ``corner + a u + b v`` (a, b in [0, 1]) as fixed facets, cut into pieces.

    A periodic cell's walls: no body's bounds may span half of the cell.
    """
    corner, u, v = (np.asarray(x, dtype=float) for x in (corner, u, v))
    for i in range(pieces_u):
        for j in range(pieces_v):
            a = corner + i / pieces_u * u + j / pieces_v * v
            b, c, d = a + u / pieces_u, a + u / pieces_u + v / pieces_v, a + v / pieces_v
            for tri in ((a, b, c), (a, c, d)):
                O.bodies.append(utils.facet([Vector3(*p) for p in tri], material=material_id, fixed=True))


def side_walls(bed: dict, ids: dict[str, int]) -> list[tuple[float, int]]:
    """The bed's two side walls: their ``y`` and material id (a symmetry bed's plane at ``y = 0``)."""
    low, high = lateral.span(bed)
    near = ids[SYMMETRY_MATERIAL] if bed["lateral"] == "symmetry" else ids["grain"]
    return [(low, near), (high, ids["grain"])]


def build_engines(*, gravity: float, damping: float, physics, extra: list) -> list:
    """The engine list of every scene: collider, Hertz-Mindlin loop, integrator, then ``extra``.

    ``extra`` engines (samplers) run after the integrator, where body forces
    of the step are complete: torque read before it is a step late.
    """
    return [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
            [physics],
            [Law2_ScGeom_MindlinPhys_Mindlin(includeMoment=True)],
        ),
        NewtonIntegrator(gravity=(0, 0, -gravity), damping=damping, label="newton"),
        *extra,
    ]


def advance(steps: int) -> None:
    """Run ``steps`` DEM steps and return when they are done.

    ``O.step()`` in a loop rather than ``O.run(steps, True)``: on this build the
    latter polls for completion and costs about 40 ms a call, which doubled the
    cost of a run sampled every few steps.
    """
    for _ in range(int(steps)):
        O.step()


def critical_timestep() -> float:
    """P-wave critical time step of the spheres in the scene."""
    return float(utils.PWaveTimeStep())


def sphere_count() -> int:
    """Number of spheres (clump members included) in the scene."""
    return sum(1 for b in O.bodies if b is not None and isinstance(b.shape, yade.Sphere))
