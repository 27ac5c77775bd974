"""The vehicles a run drives: a wheel (GSL) or a pair of screw pontoons (HGSL).

Each vehicle is built from facets (meshes of ``geometry.py``) clumped into rigid
bodies whose mass and inertia are set from the config, not derived from the
mesh, and exposes what the run needs: its placement, its DOF handling for the
lowering and driving phases, its kinematics, and the contact force and
driving torque on it. Runs inside YADE (Debian python3, numpy, yade).
"""

from __future__ import annotations

import math

import numpy as np
from yade import O, utils
from yade.minieigenHP import Vector3

from analysis.core.outlines import outer_radius
from yade_scripts.contact_model import rolling_limit
from yade_scripts.geometry import SECTIONS, screw_mesh, wheel_mesh
from yade_scripts.vehicle_contacts import FacetContacts, facet_bodies


def axis_centred_masses(centroids: np.ndarray, axis: int) -> np.ndarray:
    """Member masses near 1 whose weighted centroid lies exactly on the spin axis through the origin.

    ``centroids``: the members' positions relative to a point of the axis; ``axis``: the
    axis (0, 1, 2) the vehicle spins about. A clump turns about its members' mass
    centroid; with equal masses, a mesh that is not symmetric about its axis (a screw
    of a non-integer number of flight turns) would put that centroid off the axis and
    spin the mesh off it. Masses ``1 + w . p_i`` (``p_i`` the centroids across the axis)
    with ``w`` solving ``sum p_i + (sum p_i p_i^T) w = 0`` cancel the first moment across
    the axis; the correction is of the offset over the radius, so the masses stay positive.
    """
    across = np.delete(np.asarray(centroids, dtype=float), axis, axis=1)
    moment = across.T @ across
    w = -np.linalg.solve(moment, across.sum(axis=0))
    masses = 1.0 + across @ w
    if masses.min() <= 0:
        raise ValueError("the mesh is too lopsided about its axis for a clump centred on it")
    return masses


def _clump(
    triangles: np.ndarray,
    material_id: int,
    centre: np.ndarray,
    mass: float,
    inertia: Vector3,
    axis: int,
):
    """Append ``triangles`` (vehicle frame) at ``centre`` as one clump of the given mass and inertia.

    The clump turns about the line through ``centre`` along ``axis`` (its spin axis): its
    members' masses are weighted so that their centroid, the clump's reference point,
    lies on that line (:func:`axis_centred_masses`). Along the axis the reference point
    stays the members' own centroid: a half wheel's facets lie off its mid-plane, and
    moving the reference point there would move them.
    """
    facets = [
        utils.facet([Vector3(*(v + centre)) for v in tri], material=material_id, fixed=False)
        for tri in triangles
    ]
    # A facet's position is its incircle's centre (YADE's), not its centroid: weight those.
    masses = axis_centred_masses(np.array([np.array(f.state.pos) for f in facets]) - centre, axis)
    for facet, member_mass in zip(facets, masses, strict=True):
        facet.state.mass = float(member_mass)  # the clump's centre only; its mass is set below
    clump_id, member_ids = O.bodies.appendClumped(facets)
    body = O.bodies[clump_id]
    body.state.mass = mass
    body.state.inertia = inertia
    placed = [float(c) for c in centre]
    placed[axis] = float(body.state.pos[axis])
    body.state.pos = Vector3(*placed)
    body.state.isDamped = False
    return body, list(member_ids)


def _force_and_torque(body) -> tuple[np.ndarray, np.ndarray]:
    """Contact force and torque on a clump, as NewtonIntegrator summed its facets' (``sync`` for OpenMP)."""
    return np.array(O.forces.f(body.id, sync=True)), np.array(O.forces.t(body.id, sync=True))


def periodic_torque_correction(members: list[int]) -> np.ndarray:
    """What a periodic scene's contact law gets wrong of the torque on a clump of facets (N m).

    Outside a periodic cell YADE's Hertz-Mindlin law applies each contact force at its
    contact point. In a periodic cell it does not (positions are not wrapped there):
    it puts ``(R_i - overlap / 2) n x f`` on each body ``i``, the torque of a sphere of
    radius ``R_i``. For the grain that is exact; for a facet, whose reference radius is
    a pseudo-radius of twice the grain's, it is not: the torque of a force on a facet
    about the facet's own position is ``(x_c - X_f) x f``. On a plane-strain slab the
    wrong lever put a spurious ``2 r`` lever on every tangential force, some 20 % of
    the drive torque of a wheel 8 grains across. Returns the sum over the members'
    contacts of the true torque minus the one the law applied.
    """
    correction = Vector3(0, 0, 0)
    for member in members:
        position = O.bodies[member].state.pos
        for inter in O.interactions.withBody(member):
            if not inter.isReal:
                continue
            geom, phys = inter.geom, inter.phys
            on_first = -(phys.normalForce + phys.shearForce)
            if inter.id1 == member:
                applied = (geom.refR1 - 0.5 * geom.penetrationDepth) * geom.normal.cross(on_first)
                force = on_first
            else:
                applied = (geom.refR2 - 0.5 * geom.penetrationDepth) * geom.normal.cross(on_first)
                force = -on_first
            correction += (geom.contactPoint - position).cross(force) - applied
    return np.array(correction)


class _Vehicle:
    """What every vehicle shares: its bodies by id, and the per-pair rolling resistance of its contacts.

    A vehicle is built on the scene (``build``) or attached to bodies a loaded
    checkpoint already holds (the constructor, from :meth:`ids`). On a symmetry bed or
    a plane-strain slab the bodies are the simulated section of the vehicle
    (``analysis.core.lateral``), with its share of the mass; forces and torques are read
    and applied in the whole vehicle's units.
    """

    def __init__(self, spec: dict, body_ids: list[int], members: list[int], rolling_friction=None) -> None:
        self.spec = spec
        self.fraction = spec["section_fraction"]
        self.body_ids, self.members = list(body_ids), list(members)
        self.rolling_friction = rolling_friction
        self.facet_count = len(self.members)
        self.rebind()
        self.contacts = FacetContacts(facet_bodies(self.members))

    def ids(self) -> dict:
        """What re-attaches this vehicle to a reloaded scene: its clumps' and facets' ids."""
        return {"bodies": self.body_ids, "members": self.members}

    def rebind(self) -> None:
        """Take the bodies afresh from ``O.bodies``: after a scene is reloaded the old handles are dead."""
        self.bodies = [O.bodies[i] for i in self.body_ids]

    def resolve_contacts(self) -> None:
        """One real contact per place a grain touches the vehicle (``vehicle_contacts``), before each step."""
        self.contacts.resolve()

    def correct_rolling_limits(self) -> None:
        """Give the vehicle's contacts the grain-wheel rolling limit ``eta r |Fn|``, ``r`` the grain's radius.

        The Hertz-Mindlin Ip2 of this YADE takes one rolling coefficient for all
        pairs (the grain-grain one), and its plastic limit is ``eta (refR1 + refR2) / 2``
        times the normal force. A facet-sphere contact gives the facet a reference
        radius of twice the sphere's, so that limit would be 1.5 times the intended one
        (and scale with d/l into the drive torque); the vehicle's contacts get the
        grain-wheel ``eta`` times the smaller reference radius, the grain's. Called after
        every few steps, a new contact runs with the grain-grain limit for those few
        steps at most.
        """
        if self.rolling_friction is None:
            return
        for member in self.members:
            for inter in O.interactions.withBody(member):
                if inter.isReal:
                    geom = inter.geom
                    inter.phys.maxBendPl = rolling_limit(self.rolling_friction) * min(geom.refR1, geom.refR2)


class Wheel(_Vehicle):
    """A rigid facet wheel, axle along y, driven about +y (forward is +x)."""

    kind = "wheel"

    def __init__(self, spec: dict, body_ids: list[int], members: list[int], rolling_friction=None) -> None:
        super().__init__(spec, body_ids, members, rolling_friction)
        self.length = spec["diameter"]  # the law's characteristic length
        self.rim_radius = spec["diameter"] / 2
        self.reach = outer_radius(diameter=spec["diameter"], outline=spec["outline"])

    @property
    def body(self):
        return self.bodies[0]

    @staticmethod
    def meshes(vehicle: dict) -> list[np.ndarray]:
        """The wheel's triangles in its own frame (centre at the origin, axle along y), one body's."""
        section = SECTIONS[vehicle["lateral"]]
        return [
            wheel_mesh(
                diameter=vehicle["diameter"],
                # The half wheel's mesh is cut from the whole one; a slab's spans its period.
                width=vehicle["width"] * vehicle["section_fraction"]
                if section == "slab"
                else vehicle["width"],
                outline=vehicle["outline"],
                segments=vehicle["segments"],
                section=section,
            )
        ]

    @classmethod
    def build(cls, vehicle: dict, material_id: int, centre: np.ndarray, rolling_friction=None) -> Wheel:
        """A new wheel on the scene, its centre at ``centre``."""
        fraction = vehicle["section_fraction"]
        mass, width = vehicle["mass"] * fraction, vehicle["width"] * fraction
        (triangles,) = cls.meshes(vehicle)
        r = vehicle["diameter"] / 2
        inertia = Vector3(
            mass * (3 * r**2 + width**2) / 12, 0.5 * mass * r**2, mass * (3 * r**2 + width**2) / 12
        )
        body, members = _clump(triangles, material_id, centre, mass, inertia, axis=1)
        return cls(vehicle, [body.id], members, rolling_friction)

    @staticmethod
    def depth_of(vehicle: dict) -> float:
        """Distance from the centre down to the lowest point of the outline."""
        return outer_radius(diameter=vehicle["diameter"], outline=vehicle["outline"])

    @property
    def bottom_offset(self) -> float:
        """Distance from the centre down to the point sinkage is measured at (the rim)."""
        return self.rim_radius

    def no_slip_speed(self, omega: float) -> float:
        """Forward speed at zero slip: omega R."""
        return omega * self.rim_radius

    def hold(self) -> None:
        """Lowering: not spinning, free only to sink."""
        self.body.state.blockedDOFs = "xyXYZ"
        self.body.state.vel = Vector3(0, 0, 0)
        self.body.state.angVel = Vector3(0, 0, 0)

    def drive(self, omega: float) -> None:
        """Driving: spin held exactly about the axle, forward motion and sinkage free."""
        self.body.state.blockedDOFs = "yXYZ"
        self.body.state.angVel = Vector3(0, omega, 0)

    def couple(self) -> None:
        """One rigid body: nothing to couple."""

    def position(self) -> np.ndarray:
        return np.array(self.body.state.pos)

    def velocity(self) -> np.ndarray:
        return np.array(self.body.state.vel)

    def force_and_drive_torque(self) -> tuple[np.ndarray, float]:
        """Contact force on the vehicle and the driving torque (minus the contact torque about the axle)."""
        force, torque = _force_and_torque(self.body)
        if O.periodic:
            torque = torque + periodic_torque_correction(self.members)
        return force / self.fraction, -torque[1] / self.fraction

    def set_vertical_force(self, force: float) -> None:
        """An extra (permanent) vertical force on the vehicle, e.g. the lowering damper."""
        O.forces.setPermF(self.body.id, Vector3(0, 0, force * self.fraction))


class ScrewPair(_Vehicle):
    """Two counter-rotating screw pontoons on one rigid vehicle, axes along x (the direction of travel).

    The screws are two clumps of half the vehicle mass; after every step their
    forward and vertical motion is projected onto a common one (mean velocity
    and position, which conserves momentum), so they move as one rigid body
    while each spins at its prescribed rate: +omega for the right-handed screw
    at +y, -omega for its mirror image at -y, both driving the vehicle to +x.
    On a symmetry bed only the screw at +y is simulated.
    """

    kind = "screw"

    def __init__(self, spec: dict, body_ids: list[int], members: list[int], rolling_friction=None) -> None:
        super().__init__(spec, body_ids, members, rolling_friction)
        self.length = spec["pitch"]  # the law's characteristic length
        self.reach = spec["r_outer"]
        self.handedness = self.sides(spec)

    @staticmethod
    def sides(vehicle: dict) -> list[int]:
        """Handedness of the simulated screws: right-handed at +y, its mirror at -y (not on symmetry beds)."""
        return [1] if vehicle["lateral"] == "symmetry" else [1, -1]

    @classmethod
    def meshes(cls, vehicle: dict) -> list[np.ndarray]:
        """Each simulated screw's triangles in its own frame (centre at the origin, axis along x)."""
        return [
            screw_mesh(
                pitch=vehicle["pitch"],
                r_inner=vehicle["r_inner"],
                r_outer=vehicle["r_outer"],
                length=vehicle["length"],
                flight_thickness=vehicle["flight_thickness"],
                handedness=side,
                segments=vehicle["segments"],
            )
            for side in cls.sides(vehicle)
        ]

    @classmethod
    def build(cls, vehicle: dict, material_id: int, centre: np.ndarray, rolling_friction=None) -> ScrewPair:
        """A new pair of screws on the scene, the vehicle's centre at ``centre``."""
        sides = cls.sides(vehicle)
        # Each simulated pontoon's share of the section's mass (a symmetry bed's one: half the pair).
        pontoon_mass = vehicle["mass"] * vehicle["section_fraction"] / len(sides)
        r, length = vehicle["r_outer"], vehicle["length"]
        inertia = Vector3(
            0.5 * pontoon_mass * r**2,
            pontoon_mass * (3 * r**2 + length**2) / 12,
            pontoon_mass * (3 * r**2 + length**2) / 12,
        )
        body_ids, all_members = [], []
        for side, triangles in zip(sides, cls.meshes(vehicle), strict=True):
            offset = np.array([0.0, side * vehicle["separation"] / 2, 0.0])
            body, members = _clump(triangles, material_id, centre + offset, pontoon_mass, inertia, axis=0)
            body_ids.append(body.id)
            all_members += members
        return cls(vehicle, body_ids, all_members, rolling_friction)

    @staticmethod
    def depth_of(vehicle: dict) -> float:
        return vehicle["r_outer"]

    @property
    def bottom_offset(self) -> float:
        """Sinkage is the engagement of the flight tips below the surface."""
        return self.spec["r_outer"]

    def no_slip_speed(self, omega: float) -> float:
        """Forward speed of a screw advancing like a nut: omega p / (2 pi)."""
        return omega * self.spec["pitch"] / (2 * math.pi)

    def hold(self) -> None:
        for body in self.bodies:
            body.state.blockedDOFs = "xyXYZ"
            body.state.vel = Vector3(0, 0, 0)
            body.state.angVel = Vector3(0, 0, 0)

    def drive(self, omega: float) -> None:
        for body, side in zip(self.bodies, self.handedness, strict=True):
            body.state.blockedDOFs = "yXYZ"
            body.state.angVel = Vector3(side * omega, 0, 0)

    def couple(self) -> None:
        """Project both screws' x and z motion onto their mean: the rigid link of the vehicle."""
        if len(self.bodies) < 2:  # a symmetry bed's single pontoon
            return
        a, b = (body.state for body in self.bodies)
        for i in (0, 2):
            v = 0.5 * (a.vel[i] + b.vel[i])
            p = 0.5 * (a.pos[i] + b.pos[i])
            for state in (a, b):
                vel, pos = state.vel, state.pos
                vel[i], pos[i] = v, p
                state.vel, state.pos = vel, pos

    def position(self) -> np.ndarray:
        return np.mean([np.array(b.state.pos) for b in self.bodies], axis=0)

    def velocity(self) -> np.ndarray:
        return np.mean([np.array(b.state.vel) for b in self.bodies], axis=0)

    def force_and_drive_torque(self) -> tuple[np.ndarray, float]:
        """Total contact force and the summed driving torques of both screws about their own axes."""
        force, torque = np.zeros(3), 0.0
        for body, side in zip(self.bodies, self.handedness, strict=True):
            f, t = _force_and_torque(body)
            force += f
            torque += -side * t[0]
        return force / self.fraction, torque / self.fraction

    def set_vertical_force(self, force: float) -> None:
        for body in self.bodies:
            O.forces.setPermF(body.id, Vector3(0, 0, force * self.fraction / len(self.bodies)))


# The YADE side of analysis.core.vehicle_kinds: one class per registered kind (a test holds them equal).
VEHICLES = {cls.kind: cls for cls in (Wheel, ScrewPair)}


def vehicle_class(kind: str):
    """The vehicle class of a kind; exits naming an unknown one."""
    if kind not in VEHICLES:
        raise SystemExit(f"run: no YADE vehicle for kind {kind!r} (known: {', '.join(VEHICLES)})")
    return VEHICLES[kind]


def build_vehicle(vehicle: dict, material_id: int, centre: np.ndarray, rolling_friction: float | None = None):
    """The vehicle of a run's ``vehicle`` parameters, placed with its centre at ``centre``.

    ``rolling_friction``: the grain-wheel rolling coefficient its contacts get (see
    :meth:`_Vehicle.correct_rolling_limits`); None leaves the Ip2's value.
    """
    return vehicle_class(vehicle["kind"]).build(vehicle, material_id, centre, rolling_friction)


def attach_vehicle(vehicle: dict, ids: dict, rolling_friction: float | None = None):
    """The vehicle of a reloaded scene, from what :meth:`_Vehicle.ids` recorded."""
    return vehicle_class(vehicle["kind"])(vehicle, ids["bodies"], ids["members"], rolling_friction)
