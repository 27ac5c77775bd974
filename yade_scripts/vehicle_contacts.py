"""A vehicle's facet contacts in the scene, made one per place a grain touches it.

The selection is :func:`yade_scripts.facet_contacts.real_contacts` (why: there). Here
the scene is read and the rejected contacts are muted: their Hertz-Mindlin coefficients
are zeroed (``kno``, ``kso``, ``kr``, ``ktw``), so that YADE's law gives them no force,
no damping and no moment, and their shear and moment histories are cleared. A muted
contact that becomes real again gets back the coefficients the Ip2 functor gave it
(``Ip2_FrictMat_FrictMat_MindlinPhys``'s formulas), and the shear history of the contact
it takes over from. The state lives in the interactions themselves, so a checkpoint
saves it and a resumed run goes on from it. Runs inside YADE (Debian python3, yade).
"""

from __future__ import annotations

import math

import numpy as np
from yade import Facet, InteractionLoop, O
from yade.minieigenHP import Vector3

from yade_scripts.facet_contacts import Candidate, real_contacts, vertex_adjacency

ZERO = Vector3(0, 0, 0)


def _mindlin_coefficients(body1, body2, geom) -> tuple[float, float]:
    """``kno`` and ``kso`` as this YADE's Ip2_FrictMat_FrictMat_MindlinPhys computes them."""
    ea, eb = body1.mat.young, body2.mat.young
    va, vb = body1.mat.poisson, body2.mat.poisson
    da = geom.refR1 if geom.refR1 > 0 else geom.refR2
    db = geom.refR2 if geom.refR2 > 0 else geom.refR1
    ga, gb = ea / (2 * (1 + va)), eb / (2 * (1 + vb))
    shear = 1.0 / ((2 - va) / ga + (2 - vb) / gb)
    young = ea * eb / ((1.0 - va**2) * eb + (1.0 - vb**2) * ea)
    radius = da * db / (da + db)
    return 4.0 / 3.0 * young * math.sqrt(radius), 8 * math.sqrt(radius) * shear


def _mindlin_functors():
    """The scene's Hertz-Mindlin Ip2 and Law2 functors (the first of each)."""
    loop = [engine for engine in O.engines if isinstance(engine, InteractionLoop)][0]
    return loop.physDispatcher.functors[0], loop.lawDispatcher.functors[0]


def restore_coefficients(inter, krot: float, ktwist: float) -> None:
    """Give ``inter`` the coefficients the Ip2 functor gave it when it was created."""
    phys = inter.phys
    phys.kno, phys.kso = _mindlin_coefficients(O.bodies[inter.id1], O.bodies[inter.id2], inter.geom)
    phys.kr, phys.ktw = krot, ktwist


def _hand_over(phys, donor, normal) -> None:
    """The elastic shear and moments of ``donor`` on ``phys``, in the tangent plane of ``normal``."""
    for name in ("shearElastic", "usElastic", "momentBend"):
        value = getattr(donor, name)
        setattr(phys, name, value - normal * normal.dot(value))
    phys.momentTwist = normal * normal.dot(donor.momentTwist)


def mute_contact(phys) -> None:
    """Zero a contact's Hertz-Mindlin coefficients and histories: the law then gives it nothing."""
    phys.kno = phys.kso = phys.kr = phys.ktw = 0.0
    phys.shearElastic = phys.shearForce = phys.usElastic = ZERO
    phys.momentBend = phys.momentTwist = ZERO


def _is_muted(phys) -> bool:
    return phys.kno == 0.0


class FacetContacts:
    """The facet contacts of one vehicle: adjacency of its meshes, and one real contact per place.

    ``bodies``: for each of the vehicle's rigid bodies, its member facets' ids. Built from
    the members' current vertices (the topology does not change as the vehicle moves). A
    periodic scene's period across the track joins the mesh across its seam.
    """

    def __init__(self, bodies: dict[int, list[int]]) -> None:
        self.clumps = list(bodies)
        self.period = (None, float(O.cell.size[1]), None) if O.periodic else (None, None, None)
        self.owner: dict[int, tuple[int, int]] = {}  # facet id -> (body index, index in its mesh)
        meshes = [np.array([self._global_vertices(m) for m in members]) for members in bodies.values()]
        # One vertex, one contact point: closer than a millionth of the mesh's shortest edge.
        edges = [np.linalg.norm(mesh - np.roll(mesh, 1, axis=1), axis=2).min() for mesh in meshes]
        self.tolerance = 1e-6 * float(min(edges))
        self.adjacency = []
        for body, (members, vertices) in enumerate(zip(bodies.values(), meshes, strict=True)):
            self.adjacency.append(vertex_adjacency(vertices, self.tolerance, self.period))
            for index, member in enumerate(members):
                self.owner[member] = (body, index)
        ip2, law = _mindlin_functors()
        # A muted contact (kno = kso = 0) is inert only if no force comes without them:
        # no adhesion, and damping proportional to the stiffness (this YADE's betan, betas).
        if getattr(law, "includeAdhesion", False):
            raise SystemExit("vehicle contacts: muting duplicated facet contacts needs includeAdhesion off")
        self.krot, self.ktwist = ip2.krot, ip2.ktwist

    @staticmethod
    def _global_vertices(member: int) -> list[list[float]]:
        body = O.bodies[member]
        return [list(body.state.pos + body.state.ori * v) for v in body.shape.vertices]

    def resolve(self) -> None:
        """Mute every facet contact that is not real, give back its coefficients to every real one."""
        groups: dict[tuple[int, int], list] = {}
        for member, (body, _) in self.owner.items():
            for inter in O.interactions.withBody(member):
                if inter.isReal:
                    grain = inter.id2 if inter.id1 == member else inter.id1
                    groups.setdefault((grain, body), []).append((member, inter))
        # A face contact's normal is its facet's as the facet stood when YADE computed the
        # contact, before this step moved it: allow twice the step's rotation.
        face_cosines = [math.cos(2 * O.bodies[c].state.angVel.norm() * O.dt + 1e-6) for c in self.clumps]
        for (_, body), contacts in groups.items():
            if len(contacts) == 1:
                member, inter = contacts[0]
                if _is_muted(inter.phys):
                    restore_coefficients(inter, self.krot, self.ktwist)
                continue
            self._choose(body, contacts, face_cosines[body])

    def _choose(self, body: int, contacts: list, face_cosine: float) -> None:
        candidates = []
        for member, inter in contacts:
            facet = O.bodies[member]
            normal = facet.state.ori * facet.shape.normal
            on_face = abs(normal.dot(inter.geom.normal)) >= face_cosine
            candidates.append(
                Candidate(
                    key=member,
                    facet=self.owner[member][1],
                    on_face=on_face,
                    depth=inter.geom.penetrationDepth,
                    point=np.array(inter.geom.contactPoint),
                    normal=np.array(inter.geom.normal),
                    real_now=not _is_muted(inter.phys),
                )
            )
        chosen = real_contacts(
            candidates, self.adjacency[body], self.tolerance, self.period, parallel_cosine=face_cosine
        )
        real = {c.key for c in chosen}
        demoted = [inter for member, inter in contacts if member not in real and not _is_muted(inter.phys)]
        promoted = [inter for member, inter in contacts if member in real and _is_muted(inter.phys)]
        for inter in promoted:
            restore_coefficients(inter, self.krot, self.ktwist)
        # A contact that moved from one facet to its neighbour keeps its history: each demoted
        # contact's goes to the promoted one nearest it (once), none is invented for the rest.
        takers = list(promoted)
        for donor in demoted:
            if not takers:
                break
            point = donor.geom.contactPoint
            nearest = min(takers, key=lambda inter: (inter.geom.contactPoint - point).norm())
            takers.remove(nearest)
            _hand_over(nearest.phys, donor.phys, nearest.geom.normal)
        for inter in demoted:
            mute_contact(inter.phys)


def facet_bodies(members: list[int]) -> dict[int, list[int]]:
    """The vehicle's facets grouped by the clump they belong to (by its id), in member order."""
    bodies: dict[int, list[int]] = {}
    for member in members:
        if isinstance(O.bodies[member].shape, Facet):
            bodies.setdefault(O.bodies[member].clumpId, []).append(member)
    return bodies
