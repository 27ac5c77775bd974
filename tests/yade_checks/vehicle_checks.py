"""Physics checks of the vehicle models, run inside YADE by tests/test_physics.py.

Usage: ``python3 vehicle_checks.py PARAMS.json``; ``params["check"]`` names the check,
``params["outputs"]["result"]`` receives its measurements as JSON. Each check
builds its scene with the same functions as ``yade_scripts/run_vehicle.py``.
"""

import json
import math
import sys

import numpy as np
from yade import O, Sphere, utils
from yade.minieigenHP import Vector3

from yade_scripts.contact_model import add_materials, contact_functor
from yade_scripts.job import load_params
from yade_scripts.lowering import lower
from yade_scripts.run_vehicle import load_bed_scene
from yade_scripts.sampling import step
from yade_scripts.scene import advance, build_engines
from yade_scripts.treadmill.contacts import is_boundary
from yade_scripts.treadmill.joins import clump_kinetic_ratio
from yade_scripts.treadmill.soil import read_tiles
from yade_scripts.treadmill.window import follow, lay_window_contacts
from yade_scripts.vehicle_contacts import mute_contact, restore_coefficients
from yade_scripts.vehicles import _force_and_torque, build_vehicle, periodic_torque_correction, vehicle_class


def free_fall(params: dict) -> dict:
    """The vehicle alone under gravity, with the drive's blocked DOFs and the run's engines."""
    ids = add_materials(params["material"], params["vehicle"]["lateral"])
    O.engines = build_engines(
        gravity=params["gravity"],
        damping=params["damping"],
        physics=contact_functor(params["material"], ids, 0.001),
        extra=[],
    )
    O.dt = 1e-5
    vehicle = build_vehicle(params["vehicle"], ids["wheel"], np.array([0.0, 0.0, 1.0]))
    vehicle.drive(params["vehicle"]["omega"])
    step(vehicle, 10)
    v0, t0 = vehicle.velocity()[2], O.time
    step(vehicle, 2000)
    return {
        "acceleration": -(vehicle.velocity()[2] - v0) / (O.time - t0),
        "spins": [float(np.linalg.norm(np.array(b.state.angVel))) for b in vehicle.bodies],
        "mass": sum(b.state.mass for b in vehicle.bodies),
    }


def spin_axis(params: dict) -> dict:
    """The vehicle spun half a turn in free space: does its mesh stay on its own axis?

    Each body's vertices, by their distance from the spin axis through the body's reference
    point (along the axle), against the same distances in the designed mesh: a mesh
    shifted off the axis it turns about changes them by up to its offset.
    """
    ids = add_materials(params["material"], params["vehicle"]["lateral"])
    O.engines = build_engines(
        gravity=0.0, damping=0.0, physics=contact_functor(params["material"], ids, 0.001), extra=[]
    )
    O.dt = 1e-4
    spec = params["vehicle"]
    kind = vehicle_class(spec["kind"])
    vehicle = kind.build(spec, ids["wheel"], np.array([0.0, 0.0, 1.0]))
    axis = 0 if spec["kind"] == "screw" else 1
    designed = [
        np.sort(np.linalg.norm(np.delete(t.reshape(-1, 3), axis, axis=1), axis=1)) for t in kind.meshes(spec)
    ]
    vehicle.drive(spec["omega"])

    def distances(body) -> np.ndarray:
        point = np.delete(np.array(body.state.pos), axis)
        out = []
        for member in body.shape.members:
            facet = O.bodies[member]
            for vertex in facet.shape.vertices:
                world = np.array(facet.state.pos + facet.state.ori * vertex)
                out.append(np.linalg.norm(np.delete(world, axis) - point))
        return np.sort(out)

    step(vehicle, 1)
    before = [distances(body) for body in vehicle.bodies]
    step(vehicle, int(round(math.pi / spec["omega"] / O.dt)))
    after = [distances(body) for body in vehicle.bodies]
    return {
        "max_off_design": float(max(np.max(np.abs(b - d)) for b, d in zip(before, designed, strict=True))),
        "max_change": float(max(np.max(np.abs(a - b)) for a, b in zip(after, before, strict=True))),
        "largest": float(max(d.max() for d in designed)),
    }


def _floor(ids: dict, radius: float, length: float, width: float) -> None:
    """A rigid floor of fixed spheres on a square grid, tops at z = 0."""
    for x in np.arange(radius, length, 2 * radius):
        for y in np.arange(-width / 2, width / 2 + 1e-12, 2 * radius):
            O.bodies.append(
                utils.sphere((float(x), float(y), -radius), radius, fixed=True, material=ids["grain"])
            )


def rolling(params: dict) -> dict:
    """A smooth wheel driven across a rigid floor of fixed spheres; also sums contact torques."""
    ids = {**add_materials(params["material"], params["vehicle"]["lateral"])}
    radius = params["floor_sphere_radius"]
    _floor(ids, radius, params["floor_length"], params["vehicle"]["width"] + 4 * radius)
    O.engines = build_engines(
        gravity=params["gravity"],
        damping=0.0,
        physics=contact_functor(params["material"], ids, radius),
        extra=[],
    )
    O.dt = params["timestep"]
    rim = params["vehicle"]["diameter"] / 2
    wheel = build_vehicle(params["vehicle"], ids["wheel"], np.array([0.1, 0.0, rim + 1e-4]))
    body, members = wheel.body, wheel.members
    # Settle without spin, the wheel alone damped, as the run's lowering does.
    body.state.blockedDOFs = "xyXYZ"
    for b in O.bodies:
        b.state.isDamped = b.id == body.id
    O.engines[-1].damping = 0.5
    advance(int(0.3 / O.dt))
    O.engines[-1].damping = 0.0
    body.state.blockedDOFs = "yXYZ"
    omega = params["vehicle"]["omega"]
    body.state.angVel = Vector3(0, omega, 0)
    advance(int(0.2 / O.dt))  # reach steady rolling
    x0, t0 = body.state.pos[0], O.time
    normal, reported, torque, mismatch = [], [], [], []
    for _ in range(params["samples"]):
        advance(params["sample_every"])
        force, tq = _force_and_torque(body)
        normal.append(force[2])
        reported.append(wheel.force_and_drive_torque()[0][2])
        torque.append(-tq[1])
        mismatch.append(contact_torque_mismatch(body, set(members), tq))
    speed = (body.state.pos[0] - x0) / (O.time - t0)
    return {
        "speed": speed,
        "omega_r": omega * rim,
        "mean_normal_force": float(np.mean(normal)),
        "mean_reported_normal_force": float(np.mean(reported)),
        "facet_y_range": [
            min(float(O.bodies[m].state.pos[1]) for m in members),
            max(float(O.bodies[m].state.pos[1]) for m in members),
        ],
        "weight": params["vehicle"]["mass"] * params["gravity"],
        "mean_driving_torque": float(np.mean(torque)),
        "torque_scale": params["vehicle"]["mass"] * params["gravity"] * rim,
        "max_torque_mismatch": float(np.max(mismatch)),
        "polygon_factor": math.sin(math.pi / params["vehicle"]["segments"])
        / (math.pi / params["vehicle"]["segments"]),
    }


def contact_torque_mismatch(body, member_ids: set, recorded: np.ndarray) -> float:
    """Norm of the difference between the recorded wheel torque and the sum over its contacts (N m).

    For each contact on a wheel facet: lever arm (contact point minus wheel centre)
    times the contact force on the wheel, plus the contact's rolling and twisting
    moments; the law applies ``-(Fn + Fs)`` and ``-(Mb + Mt)`` to ``id1``.
    """
    # Contact points and forces are those of the step just done, computed before the
    # integrator moved the wheel: take the centre where it was then.
    centre = np.array(body.state.pos) - np.array(body.state.vel) * O.dt
    total = np.zeros(3)
    for inter in O.interactions:
        if not inter.isReal:
            continue
        if inter.id1 in member_ids:
            sign = -1.0
        elif inter.id2 in member_ids:
            sign = 1.0
        else:
            continue
        phys, geom = inter.phys, inter.geom
        force = sign * (np.array(phys.normalForce) + np.array(phys.shearForce))
        moment = sign * (np.array(phys.momentBend) + np.array(phys.momentTwist))
        total += np.cross(np.array(geom.contactPoint) - centre, force) + moment
    return float(np.linalg.norm(total - recorded))


def bed_torque(params: dict) -> dict:
    """The wheel driven on a settled bed: recorded torque against the sum over contacts.

    Also reports the rolling coefficient its contacts and the bed's carry (per pair).
    """
    ids, _, meta, _ = load_bed_scene(params)
    surface = meta["surface_z"]
    spec = params["vehicle"]
    wheel = build_vehicle(
        spec,
        ids["wheel"],
        np.array([spec["diameter"], 0.0, surface + 0.5 * spec["diameter"]]),
        params["material"]["grain_wheel"]["rolling_friction"],
    )
    body, members = wheel.body, set(wheel.members)
    wheel.drive(spec["omega"])
    step(wheel, int(0.05 / O.dt))
    mismatch, raw_mismatch, norms = [], [], []
    for _ in range(params["samples"]):
        step(wheel, params["sample_every"])
        _, raw = _force_and_torque(body)
        # What the vehicle reports: YADE's sum, corrected in a periodic cell.
        tq = raw + periodic_torque_correction(wheel.members) if O.periodic else raw
        mismatch.append(contact_torque_mismatch(body, members, tq))
        raw_mismatch.append(contact_torque_mismatch(body, members, raw))
        norms.append(float(np.linalg.norm(tq)))

    def eta(inter, radius) -> float:
        return inter.phys.maxBendPl / radius(inter.geom)

    real = [i for i in O.interactions if i.isReal and i.phys.maxBendPl > 0]
    # The wheel's contacts: the grain's radius; the bed's sphere-sphere contacts: the mean.
    on_wheel = [eta(i, lambda g: min(g.refR1, g.refR2)) for i in real if i.id1 in members or i.id2 in members]
    in_bed = [
        eta(i, lambda g: 0.5 * (g.refR1 + g.refR2))
        for i in real
        if i.id1 not in members and i.id2 not in members and hasattr(i.geom, "refR1")
    ]
    touching = np.array(norms) > 0  # a sample of a wheel in the air has nothing to add up
    return {
        "samples_in_contact": int(touching.sum()),
        "max_relative_mismatch": float(np.max(np.array(mismatch)[touching] / np.array(norms)[touching])),
        "max_relative_mismatch_of_yade_sum": float(
            np.max(np.array(raw_mismatch)[touching] / np.array(norms)[touching])
        ),
        "periodic": bool(O.periodic),
        "mean_torque_norm": float(np.mean(norms)),
        "wheel_contact_eta": sorted({round(v, 12) for v in on_wheel}),
        "bed_contact_eta": sorted({round(v, 12) for v in in_bed}),
    }


def _facet_vertices(member: int) -> np.ndarray:
    """A facet's three vertices in the scene's frame, ``(3, 3)``."""
    body = O.bodies[member]
    return np.array([np.array(body.state.pos + body.state.ori * v) for v in body.shape.vertices])


def _held_wheel(params: dict, *, gravity: float, damping: float, rolling_friction: float | None = None):
    """The check's wheel at the origin, held still, on the runs' engines; returns the material ids and it."""
    ids = add_materials(params["material"], params["vehicle"]["lateral"])
    O.engines = build_engines(
        gravity=gravity,
        damping=damping,
        physics=contact_functor(params["material"], ids, params["grain_radius"]),
        extra=[],
    )
    wheel = build_vehicle(params["vehicle"], ids["wheel"], np.array([0.0, 0.0, 0.0]), rolling_friction)
    wheel.hold()
    wheel.body.state.blockedDOFs = "xyzXYZ"
    return ids, wheel


def _top_rim_face(wheel, width: float) -> np.ndarray:
    """The centroid of the topmost rim triangle (the side disks' lie outside the middle 90 % of the width)."""
    centroids = [_facet_vertices(m).mean(axis=0) for m in wheel.members]
    return max((c for c in centroids if abs(c[1]) < 0.45 * width), key=lambda c: c[2])


def facet_contact(params: dict) -> dict:
    """One grain resting on the held wheel's rim, a torque about y rolling it: the facet contact's laws.

    The grain may only sink and spin (x, y blocked), so it rests on one facet under its
    weight; a torque ``params["torque_factor"]`` times the intended rolling limit turns
    it, and the contact's bending moment saturates at its plastic limit. The test gives the
    pair no sliding friction, which would otherwise hold the blocked grain's spin. Returns that
    moment, the normal force, the sphere's radius, the overlap and the contact's
    reference radii, from which the Hertz radius the contact runs with follows.
    """
    radius = params["grain_radius"]
    eta = params["material"]["grain_wheel"]["rolling_friction"]
    ids, wheel = _held_wheel(params, gravity=params["gravity"], damping=0.0, rolling_friction=eta)
    top = _top_rim_face(wheel, params["vehicle"]["width"])  # clear of its edges
    grain = O.bodies.append(
        utils.sphere((float(top[0]), float(top[1]), float(top[2]) + radius), radius, material=ids["grain"])
    )
    O.bodies[grain].state.blockedDOFs = "xy"
    O.dt = 0.2 * utils.PWaveTimeStep()
    # Settle onto the rim without spin, then turn it with the torque; damped throughout (the
    # contact's moment is the contact's, whatever the integrator's damping does to the spin).
    O.engines[-1].damping = 0.5
    O.bodies[grain].state.blockedDOFs = "xyXYZ"
    advance(int(0.1 / O.dt))
    O.bodies[grain].state.blockedDOFs = "xy"
    weight = O.bodies[grain].state.mass * params["gravity"]
    torque = params["torque_factor"] * eta * radius * weight
    O.forces.setPermT(grain, Vector3(0, torque, 0))
    for _ in range(20):
        advance(50)
        wheel.correct_rolling_limits()
    inter = [i for i in O.interactions.withBody(grain) if i.isReal]
    assert len(inter) == 1, f"the grain touches {len(inter)} facets"
    phys, geom = inter[0].phys, inter[0].geom
    return {
        "bending_moment": float(phys.momentBend.norm()),
        "normal_force": float(phys.normalForce.norm()),
        "weight": float(weight),
        "spin": float(O.bodies[grain].state.angVel[1]),
        "torque": float(torque),
        "grain_radius": radius,
        "ref_radii": sorted([float(geom.refR1), float(geom.refR2)]),
        "overlap": float(geom.penetrationDepth),
        "effective_young": _effective_young(params["material"]),
    }


def _effective_young(material: dict) -> float:
    """The grain-wheel contact's effective Young's modulus (Hertz's E*)."""
    grain, wheel = material["grain"], material["wheel"]
    return 1 / ((1 - grain["poisson"] ** 2) / grain["young"] + (1 - wheel["poisson"] ** 2) / wheel["young"])


def facet_features(params: dict) -> dict:
    """One grain at rest on the held wheel's rim over a face, a segment edge and a rim vertex.

    The grain may only sink (x, y blocked), so it settles where it is placed: above the
    middle of the topmost rim triangle, above the middle of the topmost segment edge
    (shared by two triangles), above the rim's topmost vertex (shared by the rim's and the
    side disk's triangles). With ``params["resolve"]`` the run's per-step contact
    resolution (``vehicle_contacts``) is on. Returns per place the number of contacts that
    carry force, their total normal force, the deepest overlap and the grain's weight.
    """
    radius = params["grain_radius"]
    ids, wheel = _held_wheel(params, gravity=params["gravity"], damping=0.5)
    vertices = np.concatenate([_facet_vertices(m) for m in wheel.members])
    top = vertices[np.argmax(vertices[:, 2] + 1e-9 * vertices[:, 1])]  # the topmost, at +y
    places = {
        "face": _top_rim_face(wheel, params["vehicle"]["width"]),
        "edge": np.array([top[0], 0.0, top[2]]),
        "vertex": top,
    }
    grain_material = params["material"]["grain"]
    O.dt = 0.2 * radius * math.sqrt(grain_material["density"] / grain_material["young"])  # P-wave's
    result = {}
    for name, place in places.items():
        grain = O.bodies.append(
            utils.sphere(
                (float(place[0]), float(place[1]), float(place[2]) + radius), radius, material=ids["grain"]
            )
        )
        O.bodies[grain].state.blockedDOFs = "xyXYZ"
        for _ in range(int(0.15 / O.dt) // 10):
            if params["resolve"]:
                step(wheel, 10)
            else:
                advance(10)
        carrying = [i for i in O.interactions.withBody(grain) if i.isReal and i.phys.normalForce.norm() > 0]
        # A contact muted and restored gets back exactly what the Ip2 functor gave it.
        phys = carrying[0].phys
        given = (phys.kno, phys.kso, phys.kr, phys.ktw)
        mute_contact(phys)
        restore_coefficients(carrying[0], wheel.contacts.krot, wheel.contacts.ktwist)
        result[name] = {
            "restored_exactly": (phys.kno, phys.kso, phys.kr, phys.ktw) == given,
            "contacts": len(carrying),
            "normal_force": float(sum(i.phys.normalForce[2] for i in carrying)),
            "overlap": float(max(i.geom.penetrationDepth for i in carrying)),
            "weight": float(O.bodies[grain].state.mass * params["gravity"]),
        }
        O.bodies.erase(grain)
    result["effective_young"] = _effective_young(params["material"])
    return result


def impacts(params: dict) -> dict:
    """Head-on impacts at ``params["speed"]`` with no gravity, at each time step of ``params["safeties"]``.

    A sphere of ``params["grain_radius"]`` hits the held wheel's topmost rim face, and
    another sphere like it; the time step is each safety times the sphere's P-wave time
    step (the runs' rule, set by their smallest sphere). Returns per safety the
    coefficient of restitution (rebound over approach speed) and the contact's duration
    in steps, for the grain-wheel and the grain-grain impact.
    """
    radius, speed = params["grain_radius"], params["speed"]
    grain_material = params["material"]["grain"]
    pwave = radius * math.sqrt(grain_material["density"] / grain_material["young"])
    result = {"pwave_timestep": pwave}
    for safety in params["safeties"]:
        O.reset()
        ids, wheel = _held_wheel(params, gravity=0.0, damping=0.0)
        top = _top_rim_face(wheel, params["vehicle"]["width"])
        gap = 0.05 * radius
        on_wheel = O.bodies.append(
            utils.sphere(
                (float(top[0]), float(top[1]), float(top[2]) + radius + gap), radius, material=ids["grain"]
            )
        )
        first = O.bodies.append(utils.sphere((0.3, 0.0, 0.3), radius, material=ids["grain"]))
        second = O.bodies.append(
            utils.sphere((0.3 + 2 * radius + 2 * gap, 0.0, 0.3), radius, material=ids["grain"])
        )
        O.bodies[on_wheel].state.vel = Vector3(0, 0, -speed)
        O.bodies[first].state.vel = Vector3(speed / 2, 0, 0)
        O.bodies[second].state.vel = Vector3(-speed / 2, 0, 0)
        O.dt = safety * pwave
        touching = {on_wheel: 0, first: 0}
        for _ in range(int(20 * gap / speed / O.dt) + 200_000):
            step(wheel, 1)
            for body in touching:
                if any(i.isReal for i in O.interactions.withBody(body)):
                    touching[body] += 1
            apart = (
                O.bodies[on_wheel].state.vel[2] > 0
                and O.bodies[second].state.vel[0] > O.bodies[first].state.vel[0]
            )
            if apart and not any(i.isReal for body in touching for i in O.interactions.withBody(body)):
                break
        result[str(safety)] = {
            "wheel_restitution": float(O.bodies[on_wheel].state.vel[2] / speed),
            "wheel_contact_steps": touching[on_wheel],
            "grain_restitution": float(
                (O.bodies[second].state.vel[0] - O.bodies[first].state.vel[0]) / speed
            ),
            "grain_contact_steps": touching[first],
        }
    return result


def edge_slide(params: dict) -> dict:
    """One grain slid at constant speed over the held wheel's topmost segment edge, resting by its weight.

    The grain may only sink (z) and is driven along x at ``params["speed"]`` with its spin
    held, so its contact slides: Coulomb's law then carries ``mu |Fn|`` of friction. It
    starts 3 mm before the edge and ends 3 mm after it; the contact passes from one facet
    to its neighbour on the way. Returns per step the contacts carrying force and the
    friction over ``mu |Fn|`` of their sum, once sliding has built up.
    """
    radius, speed = params["grain_radius"], params["speed"]
    ids, wheel = _held_wheel(params, gravity=params["gravity"], damping=0.0)
    vertices = np.concatenate([_facet_vertices(m) for m in wheel.members])
    top = vertices[np.argmax(vertices[:, 2] + 1e-9 * vertices[:, 1])]
    start = np.array([top[0] - 0.003, 0.0, top[2] + radius])
    grain = O.bodies.append(utils.sphere(tuple(map(float, start)), radius, material=ids["grain"]))
    state = O.bodies[grain].state
    state.blockedDOFs = "xyXYZ"
    grain_material = params["material"]["grain"]
    O.dt = 0.2 * radius * math.sqrt(grain_material["density"] / grain_material["young"])
    O.engines[-1].damping = 0.5
    step(wheel, int(0.05 / O.dt))  # settle on the face
    O.engines[-1].damping = 0.0
    state.vel = Vector3(speed, 0, float(state.vel[2]))
    mu = params["material"]["grain_wheel"]["friction"]  # a coefficient (its angle is atan)
    counts, ratios = [], []
    while state.pos[0] < top[0] + 0.003:
        step(wheel, 1)
        carrying = [i for i in O.interactions.withBody(grain) if i.isReal and i.phys.normalForce.norm() > 0]
        counts.append(len(carrying))
        if carrying and state.pos[0] > start[0] + 0.0005:  # past the friction's build-up
            normal = sum(i.phys.normalForce.norm() for i in carrying)
            shear = sum(i.phys.shearForce.norm() for i in carrying)
            ratios.append(shear / (mu * normal))
    return {
        "steps": len(counts),
        "most_contacts": max(counts),
        "steps_with_two_or_more": sum(1 for c in counts if c >= 2),
        "steps_without_contact": counts.count(0),
        "min_friction_ratio": float(min(ratios)),
        "max_friction_ratio": float(max(ratios)),
    }


def bed_stability(params: dict) -> dict:
    """A settled bed under the wheel run's engines, no wheel: contacts and energy before and after."""
    load_bed_scene(params)
    advance(1)  # forces and contact counts are valid once a step has run after a load
    contacts_before = sum(1 for i in O.interactions if i.isReal)
    kinetic_before = utils.kineticEnergy()
    advance(int(params["duration"] / O.dt))
    return {
        "contacts_before": contacts_before,
        "contacts_after": sum(1 for i in O.interactions if i.isReal),
        "kinetic_before": kinetic_before,
        "kinetic_after": utils.kineticEnergy(),
        "max_top_z": max(b.state.pos[2] + b.shape.radius for b in O.bodies if hasattr(b.shape, "radius")),
    }


def power_balance(params: dict) -> dict:
    """Motor work against the energy bookkeeping of the whole scene over a driving window.

    Motor work (driving torque times omega, integrated every step) must equal the
    change of kinetic, gravitational and elastic (Hertz normal 2/5 F delta, shear
    elastic) energy plus what friction and viscous damping dissipated, as the law
    books them. Rolling resistance is switched off here: the law does not book its
    dissipation, and this check is about the power reading, not that channel.
    """
    ids, _, meta, _ = load_bed_scene(params)
    law = O.engines[2].lawDispatcher.functors[0]
    law.includeMoment = False
    law.calcEnergy = True
    spec = params["vehicle"]
    vehicle = build_vehicle(
        spec, ids["wheel"], np.array([spec["diameter"], 0.0, meta["surface_z"] + 0.55 * spec["diameter"]])
    )
    vehicle.hold()
    lower(vehicle, params, params["gravity"])
    vehicle.drive(spec["omega"])
    step(vehicle, int(params["settle_time"] / O.dt))
    gravity = params["gravity"]

    def energies() -> dict:
        bodies = [b for b in O.bodies if b is not None and (b.isClump or b.isStandalone) and b.dynamic]
        normal = sum(
            0.4 * np.linalg.norm(np.array(i.phys.normalForce)) * i.geom.penetrationDepth
            for i in O.interactions
            if i.isReal
        )
        return {
            "kinetic": utils.kineticEnergy(),
            "gravity": sum(b.state.mass * gravity * b.state.pos[2] for b in bodies),
            "normal_elastic": normal,
            "shear_elastic": law.shearEnergy,
            "friction": law.frictionDissipation,
            "normal_damping": law.normDampDissip,
            "shear_damping": law.shearDampDissip,
        }

    before = energies()
    motor = 0.0
    for _ in range(params["steps"]):
        step(vehicle, 1)
        motor += vehicle.force_and_drive_torque()[1] * spec["omega"] * O.dt
    change = {k: v - before[k] for k, v in energies().items()}
    return {"motor_work": motor, **change, "booked": sum(change.values())}


def surface(params: dict) -> dict:
    """Sinkage reference: the surface profile of simple-cubic stacks of grains of known height.

    Column ``i`` (one bin along x, the whole track across) is ``layers[i]`` layers of
    spheres of ``radius`` on a square lattice of pitch ``2 radius``; where ``caps[i]``,
    each lattice site of its top carries a sphere of half the radius.
    """
    from yade_scripts.sampling import surface_profile

    ids = add_materials(params["material"], params["vehicle"]["lateral"])
    radius, half = params["radius"], params["half_width"]
    for i, (layers, cap) in enumerate(zip(params["layers"], params["caps"], strict=True)):
        x = (2 * i + 1) * radius
        for y in np.arange(-half + radius, half, 2 * radius):
            for k in range(layers):
                O.bodies.append(
                    utils.sphere(
                        (x, float(y), (2 * k + 1) * radius), radius, material=ids["grain"], fixed=True
                    )
                )
            if cap:
                z = 2 * layers * radius + radius / 2
                O.bodies.append(utils.sphere((x, float(y), z), radius / 2, material=ids["grain"], fixed=True))
    # A tall grain outside the track must not count.
    O.bodies.append(utils.sphere((radius, 3 * half, 1.0), radius, fixed=True))
    length = 2 * radius * len(params["layers"])
    xs, mean, tops = surface_profile((-half, half), params["cell"], length)
    return {"x": xs.tolist(), "mean": mean.tolist(), "tops": tops.tolist()}


def tile_joins(params: dict) -> dict:
    """A settled treadmill bed: periodic along x, its last tile laid before its first without a seam."""
    from yade_scripts.tiles import join_overlaps, tile_grains

    O.load(params["inputs"]["bed"])
    length = float(O.cell.size[0])
    grains = tile_grains()
    xs = [centre[0] for members in grains for centre, _ in members]
    return {
        "periodic": bool(O.periodic),
        "cell_length": length,
        "cell_width": float(O.cell.size[1]) if O.periodic else None,
        "x_range": [min(xs), max(xs)],
        "clumps": len(grains),
        **join_overlaps(grains, length, params["reach"]),
    }


def unbound_overlaps() -> int:
    """Pairs of grains (of different clumps, colliding) that overlap with no real contact between them.

    By brute force over every pair, through the nearest periodic image in a periodic
    scene: what the collider and the contact loop should have made, checked without them.
    """
    grains = [b for b in O.bodies if b is not None and isinstance(b.shape, Sphere) and b.groupMask != 0]
    centres = np.array([[float(c) for c in b.state.pos] for b in grains])
    radii = np.array([float(b.shape.radius) for b in grains])
    clumps = [b.clumpId if b.isClumpMember else b.id for b in grains]
    period = np.array([float(c) for c in O.cell.size]) if O.periodic else None
    real = {(min(i.id1, i.id2), max(i.id1, i.id2)) for i in O.interactions if i.isReal}
    unbound = 0
    for k in range(len(grains) - 1):
        apart = centres[k + 1 :] - centres[k]
        if period is not None:
            apart -= period * np.round(apart / period)
        overlapping = np.nonzero(np.linalg.norm(apart, axis=1) < radii[k + 1 :] + radii[k])[0] + k + 1
        for other in overlapping:
            pair = (min(grains[k].id, grains[other].id), max(grains[k].id, grains[other].id))
            unbound += int(clumps[other] != clumps[k] and pair not in real)
    return unbound


def floor_shear_by_tile(state, soil) -> list[list[list[float]]]:
    """Each window tile's floor and wall shear forces on its grains, summed: as the window
    holds them now, and as the settled bed held them (``soil.boundary``)."""
    sums = []
    for place, tile in enumerate(state.tiles):
        now = [0.0, 0.0, 0.0]
        for clump_id in tile:
            for member_id in O.bodies[clump_id].shape.members:
                for contact in O.interactions.withBody(member_id):
                    if is_boundary(contact.id2 if contact.id1 == member_id else contact.id1):
                        sign = -1.0 if contact.id1 == member_id else 1.0
                        shear = contact.phys.shearElastic
                        now = [a + sign * float(b) for a, b in zip(now, shear, strict=True)]
        records = soil.boundary[state.soil_tile(place, soil)]
        settled = [math.fsum(record[3][k] for record in records) for k in range(3)]
        sums.append([now, settled])
    return sums


def treadmill_join(params: dict) -> dict:
    """A treadmill window with no vehicle, moved on ``moves`` tiles: does a join set the released tile moving?

    The window is built and run as a run builds it (``load_bed_scene``, then
    ``treadmill.window.lay_window_contacts``); each free
    tile's kinetic energy over its ``M g depth`` is sampled before the first move (the
    window's own rest, the largest of any tile) and the released tile's after each move
    (``after``: the largest).
    More than one move: a tile joined on ahead is released at the next move, so only
    then does a flaw of the moved tile (a grain put where its clump's pose does not hold it)
    show. The window's tiles are laid with their settled contacts' history
    (``treadmill.contacts.lay_contacts``); ``contacts_laid`` counts those given it and those not found.
    """
    soil = read_tiles(params["inputs"]["bed"], params["bed"])
    _, _, _, state = load_bed_scene(params, soil)
    lay_window_contacts(state, soil)
    bed = params["bed"]
    gravity, depth = params["gravity"], bed["depth"]
    patterns = soil.patterns
    laid_at_build = list(state.contacts_laid)
    floor_shear = floor_shear_by_tile(state, soil)

    def largest_each(tiles: list[list[int]], samples: int) -> list[float]:
        """Each of ``tiles``' largest kinetic ratio over ``samples`` samples."""
        ratios = [0.0] * len(tiles)
        for _ in range(samples):
            advance(params["sample_every"])
            ratios = [
                max(r, clump_kinetic_ratio(c, gravity, depth)) for r, c in zip(ratios, tiles, strict=True)
            ]
        return ratios

    def largest(tiles: list[list[int]], samples: int) -> float:
        return max(largest_each(tiles, samples))

    def soil_tile(window_index: int) -> int:
        """The soil's tile (in the bed file's order) at a place of the window now.

        Stated here apart from ``Window.soil_tile``: the order the treadmill must follow.
        """
        return (window_index + state.shifts) % len(patterns)

    distinct = len({json.dumps(pattern) for pattern in patterns})
    # Each free tile alone, as the released tile is watched alone: a tile laid without its
    # contacts' history would relax from it (one of the tiny soil's to 2.2e-4 M g h).
    rests = largest_each(state.tiles[1:-1], params["samples"])
    before = max(rests)
    rest_by_tile = {soil_tile(k + 1): ratio for k, ratio in enumerate(rests)}
    slots = len(O.bodies)
    behind, moved, after, misplaced, laid_patterns = 0.0, 0, [], 0, []
    from_pool, released = [], []
    for move in range(params.get("moves", 1)):
        was_parked = {c for ids in state.pool.parked.values() for c in ids}
        vehicle_x = behind + (move + 1.5) * state.tile_length
        moved += follow(state, soil, vehicle_x, behind)
        # As a run calls it once a sample: at the next call the old front tile is released.
        advance(params["sample_every"])
        follow(state, soil, vehicle_x, behind)
        after.append(largest([state.tiles[-2]], params["samples"]))
        released.append(soil_tile(len(state.tiles) - 2))
        # The tile moved ahead is its pattern, laid at the window's new front end.
        front = state.x_rear + (len(state.tiles) - 1) * state.tile_length
        expected = sorted(
            (round(m[0] + front, 9), round(m[1], 9), round(m[2], 9))
            for clump in patterns[soil_tile(len(state.tiles) - 1)]
            for m in clump
        )
        laid = sorted(
            (
                round(float(b.state.pos[0]), 9),
                round(float(b.state.pos[1]), 9),
                round(float(b.state.pos[2]), 9),
            )
            for clump_id in state.tiles[-1]
            for b in (O.bodies[member] for member in O.bodies[clump_id].shape.members)
        )
        misplaced += int(laid != expected)
        from_pool.append(len(was_parked & set(state.tiles[-1])))
        laid_patterns.append(soil_tile(len(state.tiles) - 1))
    in_window = {c for tile in state.tiles for c in tile}
    parked = [c for ids in state.pool.parked.values() for c in ids]
    spheres = [b for b in O.bodies if b is not None and isinstance(b.shape, Sphere)]
    return {
        "moved": moved,
        "before": before,
        "after": max(after),
        "afters": after,
        "tiles": len(state.tiles),
        "distinct_tiles": distinct,
        "misplaced_moves": misplaced,
        # The soil's tile each move laid ahead (the window first held tiles 0 .. n-1).
        "laid_patterns": laid_patterns,
        "body_slots": [slots, len(O.bodies)],
        "parked": len(parked),
        "from_pool": from_pool,
        # Each free tile's rest in the window as built, and the tile each move released, by
        # the soil's tile (the bed file's order).
        "rest_by_tile": rest_by_tile,
        "released_tiles": released,  # clumps of each moved tile that came from the parked pool
        "parked_spheres": sum(len(O.bodies[c].shape.members) for c in parked),
        "parked_in_window": len(in_window & set(parked)),
        # Grains out of the soil: colliding with nothing, and where they are.
        "masked_spheres": sum(1 for b in spheres if b.groupMask == 0),
        "masked_top_z": max((float(b.state.pos[2]) for b in spheres if b.groupMask == 0), default=-1.0),
        "soil_spheres_by_mask": sum(1 for b in spheres if b.groupMask != 0),
        "window_spheres": sum(len(O.bodies[c].shape.members) for c in in_window),
        "unbound_overlaps": unbound_overlaps(),
        # The contacts given their settled history, and those not found: at the build, in all.
        "contacts_laid_at_build": laid_at_build,
        "contacts_laid": state.contacts_laid,
        "boundary_contacts_laid": state.boundary_contacts_laid,
        "floor_shear_by_tile": floor_shear,
        "interactions_of_masked": sum(
            1 for i in O.interactions if O.bodies[i.id1].groupMask == 0 or O.bodies[i.id2].groupMask == 0
        ),
    }


def rest_stress(params: dict) -> dict:
    """A settled bed at rest: its coarse-grained stress in layers a grain thick, and the weight above.

    The bed is loaded as it was saved (its contacts and their forces with it) and stepped
    once, since a loaded scene's contact geometry (the overlaps) is only recomputed by a
    step. Per layer (the whole bed across, one cell along x): the Love-Weber stress
    from the grains whose centres are in it, and the weight per area of the grains whose
    centres are above the layer's middle.
    """
    from analysis.core import field_sums as fields
    from analysis.core import scene_arrays
    from yade_scripts.contact_model import material_ids
    from yade_scripts.fields_sampler import read_scene

    O.load(params["inputs"]["bed"])
    O.step()
    grain = material_ids()["grain"]
    scene = read_scene()
    found = scene_arrays.grains(scene, grain, O.materials[grain].density)
    centres, volumes = found.centres, found.volumes
    moments = scene_arrays.grain_moments(scene, grain, found.rows(len(scene.clump)), len(found.ids))
    size = O.cell.size
    area = float(size[0] * size[1])
    layer = params["layer"]
    layers = fields.Grid.spanning((0.0, 1.0), (0.0, float(centres[:, 2].max()) + layer), layer).z_edges
    grid = fields.Grid(np.array([0.0, float(size[0])]), layers)
    sums = fields.FieldSums(grid, components=9)
    # One cell along x: wrap the unwrapped positions into the cell.
    sums.add(np.mod(centres[:, 0], float(size[0])), centres[:, 2], moments.reshape(-1, 9))
    sigma = sums.total[0].reshape(-1, 3, 3) / (area * layer)
    _, z_mid = grid.centres
    density = O.materials[grain].density
    above = [float(params["gravity"] * density * volumes[centres[:, 2] > z].sum() / area) for z in z_mid]
    return {
        "z": z_mid.tolist(),
        "grains": sums.count[0].tolist(),
        "sigma_zz": sigma[:, 2, 2].tolist(),
        "sigma_xx": sigma[:, 0, 0].tolist(),
        "sigma_yy": sigma[:, 1, 1].tolist(),
        "sigma_xz": sigma[:, 0, 2].tolist(),
        "overburden": above,
        "top": float(centres[:, 2].max()),
    }


def rigid_fields(params: dict) -> dict:
    """A settled bed in rigid translation through DEM steps, binned as a run bins its fields.

    Every body (grains and floor) is given the velocity ``params["velocity"]`` and held
    (all its degrees of freedom blocked, so YADE's integrator keeps that velocity and
    moves it by it): the scene translates rigidly, with its contacts, collider and
    forces stepped as in a run. Every ``params["every"]`` steps the scene is binned by
    ``analysis.core.field_sums.SteadyFields.add`` relative to an axle moving with the bed, as a
    run's sampler does, ``params["samples"]`` times; the maps are ``mean_fields``'.
    Returned: the binned velocities' range, the largest strain rate, whether every
    sample put each grain in the same cell, and how far the mean stress map is from the
    first sample's.
    """
    from analysis.core import field_sums as fields
    from yade_scripts.contact_model import material_ids
    from yade_scripts.fields_sampler import read_scene

    O.load(params["inputs"]["bed"])
    grain = material_ids()["grain"]
    density = O.materials[grain].density
    velocity = Vector3(*params["velocity"])
    for body in O.bodies:
        if body is not None and not body.isClumpMember:
            body.state.blockedDOFs = "xyzXYZ"
            body.state.vel, body.state.angVel = velocity, Vector3(0, 0, 0)
    # A loaded scene's contact geometry is recomputed by a step, and its restored shear forces
    # settle once in the first (0.05 % of their sum here); from then on the boost changes nothing.
    O.run(params["every"], True)
    scene = read_scene()
    centres = scene.position[fields.grains(scene, grain, density).ids]
    surface = float(centres[:, 2].max())
    axle = np.array([0.5 * (centres[:, 0].min() + centres[:, 0].max()), 0.0, surface + 0.05])
    cell, half = params["cell"], 0.5 * float(np.ptp(centres[:, 0]))
    # Edges a quarter cell inside the outermost grains' centres, so no grain sits on one.
    across, down = int((2 * half - cell / 2) // cell), int((surface - cell / 2) // cell)
    layout = fields.FieldLayout(
        x_edges=-half + cell / 4 + cell * np.arange(across + 1),
        z_edges=-cell / 4 - cell * np.arange(down + 1)[::-1],
        band=None,
        band_width=float(O.cell.size[1]),
        rim_edges=None,
        rim_radius=0.0,
        rim_width=0.0,
        min_samples=params["samples"],
    )
    sums, first = fields.SteadyFields(layout), None
    start, shift = O.time, np.array(params["velocity"], dtype=float)
    for _ in range(params["samples"]):
        sums.add(
            read_scene(),
            grain_material=grain,
            density=density,
            axle=axle + shift * (O.time - start),
            axle_velocity=shift,
            surface_z=surface + shift[2] * (O.time - start),
            members=None,
            measured=(0.0, 0.0, 0.0),
        )
        if first is None:
            first = fields.mean_fields(sums)
            first_counts = first.grain_samples.copy()  # the sums' own array, added to in place
        O.run(params["every"], True)
    maps = fields.mean_fields(sums)
    kept = np.isfinite(maps.pressure)
    rates = (maps.rates.xx, maps.rates.zz, maps.rates.xz, maps.rates.volumetric)
    same_cells = np.array_equal(maps.grain_samples, sums.samples * first_counts)
    return {
        "travel": float(np.linalg.norm(shift) * (O.time - start)),
        "cells": int(kept.size),
        "cells_kept": int(kept.sum()),
        "cells_with_rates": int(np.isfinite(maps.rates.shear).sum()),
        "same_cells_every_sample": bool(same_cells),
        "vx": [float(np.nanmin(maps.vx)), float(np.nanmax(maps.vx))],
        "vz": [float(np.nanmin(maps.vz)), float(np.nanmax(maps.vz))],
        "largest_rate": float(max(np.nanmax(np.abs(rate)) for rate in rates)),
        "largest_pressure": float(np.nanmax(maps.pressure)),
        "pressure_change": float(np.nanmax(np.abs(maps.pressure - first.pressure))),
    }


def registries(params: dict) -> dict:
    """What the YADE side registers: its vehicle classes by kind and its samplers by quantity."""
    from yade_scripts.sampling import SAMPLERS
    from yade_scripts.vehicles import VEHICLES

    return {"vehicles": sorted(VEHICLES), "samplers": sorted(SAMPLERS)}


def checkpoint_version(params: dict) -> dict:
    """A checkpoint of this YADE resumes; one that records another YADE is refused naming both."""
    import yade

    from yade_scripts.checkpoint import Checkpointer
    from yade_scripts.job import TESTED_YADE_VERSION, untested_yade_warning

    path = params["checkpoint"]["path"]
    O.bodies.append(utils.sphere((0, 0, 0), 0.01))
    O.dt = 1e-6
    result = {"running": str(yade.config.version)}
    result["warnings"] = [untested_yade_warning(v) for v in (TESTED_YADE_VERSION, "2099.01")]
    for label, version in (("same", result["running"]), ("other", "2099.01")):
        saver = Checkpointer(params, safe_point_steps=1)
        O.step()
        saver.safe_point({"phase": label})
        O.tags["gsl_yade_version"] = version  # as a checkpoint that YADE would have written
        O.save(path)
        try:
            resumed = Checkpointer(params, safe_point_steps=1).resume()
            result[label] = {"resumed": resumed}
        except SystemExit as stop:
            result[label] = {"refused": str(stop)}
    return result


CHECKS = {
    "checkpoint_version": checkpoint_version,
    "registries": registries,
    "rest_stress": rest_stress,
    "rigid_fields": rigid_fields,
    "tile_joins": tile_joins,
    "treadmill_join": treadmill_join,
    "free_fall": free_fall,
    "spin_axis": spin_axis,
    "rolling": rolling,
    "bed_torque": bed_torque,
    "bed_stability": bed_stability,
    "facet_contact": facet_contact,
    "facet_features": facet_features,
    "impacts": impacts,
    "edge_slide": edge_slide,
    "power_balance": power_balance,
    "surface": surface,
}

if __name__ == "__main__":
    params = load_params(sys.argv)
    result = CHECKS[params["check"]](params)
    with open(params["outputs"]["result"], "w") as handle:
        json.dump(result, handle, indent=2)
    print(json.dumps(result, indent=2))
