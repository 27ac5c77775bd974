"""Prepare one granular bed: clumps generated loose in a box, settled in the campaign's gravity.

Usage (through the launcher): ``python3 settle_bed.py PARAMS.json``.
Writes the settled scene (``outputs.bed``, YADE's own format) and its metadata
(``outputs.meta``: particle counts, porosity, surface height, energies), both
atomically, and exits non-zero without writing them if the bed does not settle.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from yade import O, Sphere, utils
from yade.minieigenHP import Quaternion, Vector3

from analysis.core import grading, lateral
from analysis.core import laws as gsl
from analysis.core.atomic_files import write_json_atomic
from analysis.core.clumps import (
    clump_members,
    gibbs_surface,
    mean_grain_size,
    reference_levels,
    split_kinds,
    top_up_count,
    top_up_level,
)
from yade_scripts.checkpoint import Checkpointer
from yade_scripts.contact_model import add_materials, contact_functor, material_ids
from yade_scripts.faults import injected_stop
from yade_scripts.job import (
    Progress,
    load_params,
    log,
    provenance,
    require_positive,
    save_scene_atomic,
    spent,
)
from yade_scripts.scene import (
    advance,
    build_engines,
    critical_timestep,
    facet_rectangle,
    side_walls,
    sphere_count,
)


def random_rotation(rng: np.random.Generator) -> Quaternion:
    """Uniformly distributed orientation."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return Quaternion(float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def generate(params: dict, material_id: int) -> dict:
    """Append the loose clumps of the bed's deepest layer (a uniform bed's only one) on a lattice;
    returns their counts (and, on a graded bed, the layer's)."""
    bed = params["bed"]
    layer, recipe, counts = grading.generated_counts(bed, params["material"]["clumps"])[0]
    drop_clumps(bed, recipe, counts, material_id, floor=0.0, rng=np.random.default_rng(params["seed"]))
    if not grading.is_graded(bed):
        return dict(counts)
    return {**counts, "layers": [{"size_factor": layer.size_factor, **counts}]}


def drop_next_layer(params: dict, state: dict) -> bool:
    """On a graded bed whose layers are not all in, drop the next one onto the settled bed; whether it did.

    Layer by layer, each settled before the next falls: dropped together, the loose
    lattices mix while they fall (finer grains percolate the coarser lattice's gaps down
    to the floor). Each layer draws from a random stream of its own (the bed's seed and
    the layer's number); the time step is the scene's new critical one (finer spheres).
    """
    bed, clumps = params["bed"], params["material"]["clumps"]
    stack = grading.generated_counts(bed, clumps)
    done = len(state["counts"].get("layers", [None]))
    if done >= len(stack):
        return False
    layer, recipe, counts = stack[done]
    _, tops = grain_tops()
    floor = float(tops.max())
    if O.periodic and floor + lattice_height(bed, recipe, counts["clumps"]) > O.cell.size[2]:
        raise SystemExit(
            f"bed: layer {done} of {counts['clumps']} clumps does not fit under the periodic cell's top "
            f"({O.cell.size[2]:.4g} m)"
        )
    # Apart from the top-ups' streams ([seed, n], n from 1): layer k's is [seed, 100 + k].
    rng = np.random.default_rng([params["seed"], 100 + done])
    drop_clumps(bed, recipe, counts, material_ids()["grain"], floor=floor, rng=rng)
    for key in ("clumps", "bispheres", "tetraspheres"):
        state["counts"][key] += counts[key]
    state["counts"]["layers"].append({"size_factor": layer.size_factor, **counts})
    O.dt = params["timestep_safety"] * critical_timestep()
    log(
        f"bed: layer {done} dropped at z = {floor:.4g} m, iteration {O.iter}: {counts['clumps']} clumps, "
        f"{layer.size_factor:g} times the material's size"
    )
    return True


def drop_clumps(
    bed: dict, clumps: dict, counts: dict, material_id: int, *, floor: float, rng: np.random.Generator
) -> None:
    """Stack ``counts``' clumps of recipe ``clumps``, shuffled and randomly turned, on a loose
    lattice from ``floor`` up."""
    kinds = {"bisphere": clumps["bisphere_size"], "tetrasphere": clumps["tetrasphere_size"]}
    total, n_bi = counts["clumps"], counts["bispheres"]
    order = np.array(["bisphere"] * n_bi + ["tetrasphere"] * (total - n_bi))
    rng.shuffle(order)
    cell, nx, ny = lattice(bed, clumps)
    if nx < 1 or ny < 1:
        raise SystemExit("bed: box smaller than one clump")
    y_mid = sum(lateral.span(bed)) / 2
    for index, kind in enumerate(order):
        layer, rest = divmod(index, nx * ny)
        i, j = divmod(rest, ny)
        centre = np.array(
            [
                (i + 0.5) * cell + (bed["length"] - nx * cell) / 2,
                y_mid + (j + 0.5) * cell - ny * cell / 2,
                floor + (layer + 0.5) * cell,
            ]
        )
        rotation = random_rotation(rng)
        members = [
            utils.sphere(Vector3(*centre) + rotation * Vector3(*offset), radius, material=material_id)
            for offset, radius in clump_members(kind, kinds[kind])
        ]
        O.bodies.appendClumped(members)


def add_box(bed: dict, ids: dict[str, int]) -> None:
    """Bottom, end and side walls (infinite planes, frictional like the grains).

    On a symmetry bed the side wall at ``y = 0`` is the frictionless plane (``analysis.core.lateral``).
    """
    for position, axis in (((0, 0, 0), 2), ((0, 0, 0), 0), ((bed["length"], 0, 0), 0)):
        O.bodies.append(utils.wall(position, axis, material=ids["grain"]))
    for y, material in side_walls(bed, ids):
        O.bodies.append(utils.wall((0, y, 0), 1, material=material))


def lattice(bed: dict, clumps: dict) -> tuple[float, int, int]:
    """The loose lattice :func:`generate` stacks the clumps in: its cell and cells along x and y."""
    cell = max(clumps["bisphere_size"], clumps["tetrasphere_size"]) * 1.02
    return cell, int(bed["length"] // cell), int(lateral.simulated_width(bed) // cell)


def lattice_height(bed: dict, clumps: dict, count: int) -> float:
    """Height of the loose lattice of ``count`` clumps of recipe ``clumps``."""
    cell, nx, ny = lattice(bed, clumps)
    return -(-count // (nx * ny)) * cell


def stack_height(bed: dict, clumps: dict) -> float:
    """Height of the bed's generated lattices, every layer's stacked."""
    layers = grading.generated_counts(bed, clumps)
    return sum(lattice_height(bed, recipe, counts["clumps"]) for _, recipe, counts in layers)


def add_periodic_box(bed: dict, clumps: dict, ids: dict[str, int], *, periodic_x: bool) -> None:
    """A bed in a periodic cell: a tile (periodic along x, no end walls) or a plane-strain slab.

    A plane-strain slab (``bed.lateral: periodic``) is periodic across the track too and
    has no side walls; a slab that is no tile has end walls. YADE's periodic cell is
    periodic along all three axes, and no body's bounds may span half of it: the cell
    is three bed widths wide where the bed has side walls, a quarter longer than the
    bed where it has end walls, twice the loose column high, and the walls are facets
    cut into pieces of at most a quarter of it. Erasing bodies from a periodic scene
    stalls this build's collider unless body id redirection is off (checked here: the
    trim above the surface needs it).
    """
    height = stack_height(bed, clumps) + bed["depth"]
    length, width = bed["length"], lateral.simulated_width(bed)
    low, _ = lateral.span(bed)
    across = lateral.is_periodic_across(bed)
    O.periodic = True
    O.bodies.enableRedirection = False
    O.cell.setBox(length if periodic_x else 1.25 * length, width if across else 3 * width, 2 * height)
    y_pieces = 4 if across else 2
    facet_rectangle((0, low, 0), (length, 0, 0), (0, width, 0), 4, y_pieces, ids["grain"])
    if not across:
        for y, material in side_walls(bed, ids):
            facet_rectangle((0, y, 0), (length, 0, 0), (0, 0, height), 4, 2, material)
    if not periodic_x:
        for x in (0.0, length):
            facet_rectangle((x, low, 0), (0, width, 0), (0, 0, height), y_pieces, 2, ids["grain"])


def periodic_scene(params: dict) -> bool:
    """Whether a bed job settles in a periodic cell: a treadmill's tile or a plane-strain slab."""
    return bool(params.get("periodic_x")) or lateral.is_periodic_across(params["bed"])


def grain_tops() -> tuple[np.ndarray, np.ndarray]:
    """Clump ids and the highest point of each clump's members."""
    top: dict[int, float] = {}
    for b in O.bodies:
        if b is None or not isinstance(b.shape, Sphere):
            continue
        z = b.state.pos[2] + b.shape.radius
        cid = b.clumpId if b.isClumpMember else b.id
        top[cid] = max(top.get(cid, -math.inf), z)
    ids = np.array(list(top), dtype=int)
    return ids, np.array([top[i] for i in ids])


def bed_time(bed: dict, gravity: float, tau: float) -> float:
    """Seconds of ``tau`` in the bed's own time scale ``sqrt(depth/g)``.

    Every timer of the settling is set in it, so that beds at different gravities are
    settled alike (and a bed at ``q g`` with stiffness times ``q`` is the same problem).
    """
    return gsl.time_from_dimensionless(tau=tau, gravity=gravity, length=bed["depth"])


def run_until_settled(bed: dict, gravity: float, label: str, state: dict, safe_point) -> dict:
    """Run in chunks of ``bed.settle_check_tau`` until the unbalanced force ratio is below tolerance.

    At least 20 chunks, at most ``bed.max_settle_tau``; ``state[label]`` holds the loop's
    start (resumable); ``safe_point()`` runs between chunks.
    """
    tolerance, max_time = bed["settle_tolerance"], bed_time(bed, gravity, bed["max_settle_tau"])
    start = state[label]["start"]
    progress = Progress(label, max_time, start=start, may_stop_early=True)
    chunk = max(1, int(bed_time(bed, gravity, bed["settle_check_tau"]) / O.dt))
    unbalanced = math.nan
    while O.time - start < max_time:
        advance(chunk)
        state["sphere_steps"] += chunk * sphere_count()
        unbalanced = utils.unbalancedForce()
        progress(extra=f"unbalanced force {unbalanced:.3g}")
        if (
            math.isfinite(unbalanced)
            and unbalanced < tolerance
            and O.iter - state[label]["iter"] > 20 * chunk
        ):
            break
        safe_point()
    else:
        raise SystemExit(
            f"{label}: not settled after {max_time:.4g} s simulated (bed.max_settle_tau) "
            f"(unbalanced force {unbalanced:.3g} > bed.settle_tolerance {tolerance})"
        )
    progress(force=True)
    return {"unbalanced_force": float(unbalanced), "time": O.time - start}


def kinetic_ratio(potential_scale: float) -> float:
    """Kinetic energy of the scene over the bed's potential-energy scale ``M g h``."""
    return float(utils.kineticEnergy()) / potential_scale


def relax_undamped(bed: dict, gravity: float, state: dict, safe_point) -> dict:
    """Run without local damping until the bed is at rest under the wheel run's own law.

    In chunks of ``bed.relax_tau`` until the kinetic energy is below
    ``bed.kinetic_tolerance`` of ``M g h`` at the end of two chunks running (one
    low reading can be a node of an oscillation), failing after
    ``bed.max_settle_tau``.
    """
    max_time = bed_time(bed, gravity, bed["max_settle_tau"])
    steps = max(1, int(bed_time(bed, gravity, bed["relax_tau"]) / O.dt))
    start, potential_scale = state["relaxing"]["start"], state["potential_scale"]
    progress = Progress("relaxing", max_time, start=start, may_stop_early=True)
    while True:
        advance(steps)
        state["sphere_steps"] += steps * sphere_count()
        ratio = kinetic_ratio(potential_scale)
        progress(extra=f"kinetic energy {ratio:.2g} of M g h")
        state["relaxing"]["quiet"] = (
            state["relaxing"].get("quiet", 0) + 1 if ratio < bed["kinetic_tolerance"] else 0
        )
        if state["relaxing"]["quiet"] >= 2:
            break
        if O.time - start >= max_time:
            raise SystemExit(
                f"relaxing: kinetic energy {ratio:.3g} of M g h after {O.time - start:.3f} s without damping "
                f"is above bed.kinetic_tolerance {bed['kinetic_tolerance']}"
            )
        safe_point()
    return {
        "unbalanced_force": float(utils.unbalancedForce()),
        "time": O.time - start,
        "kinetic_ratio": ratio,
    }


def start_bed(params: dict) -> dict:
    """A fresh bed: materials, box, loose clumps, engines, time step; returns the resumable state."""
    material, bed = params["material"], params["bed"]
    ids = add_materials(material, bed["lateral"])
    if periodic_scene(params):
        add_periodic_box(bed, material["clumps"], ids, periodic_x=bool(params.get("periodic_x")))
    else:
        add_box(bed, ids)
    counts = generate(params, ids["grain"])
    # The runs' own rolling-stiffness radius: contacts made while settling and while driving agree.
    physics = contact_functor(material, ids, params["rolling_radius"])
    O.engines = build_engines(
        gravity=params["gravity"], damping=bed["settle_damping"], physics=physics, extra=[]
    )
    O.dt = params["timestep_safety"] * critical_timestep()
    return {
        "phase": "settling",
        "settling": {"start": O.time, "iter": O.iter},
        "counts": counts,
        "sphere_steps": 0,
        "resumes": [],
        "spent": {"wall": 0.0, "cpu": 0.0},
    }


def trim_above(depth: float) -> int:
    """Erase the clumps reaching above the nominal surface; returns how many."""
    ids_top, tops = grain_tops()
    above = ids_top[tops > depth]
    for cid in above:
        O.bodies.erase(int(cid), True)
    return int(above.size)


def clump_mass() -> float:
    """Total mass of the bed's clumps."""
    ids_top, _ = grain_tops()
    return sum(O.bodies[int(i)].state.mass for i in ids_top)


def surface_top(tops: np.ndarray) -> float:
    """The bed's top: the mean of its highest tenth of clump tops."""
    return float(np.mean(np.sort(tops)[-max(1, tops.size // 10) :]))


def layer_tops(bed: dict, clumps: dict) -> list[float]:
    """Each layer's top as settled (the deepest first): the mean of its highest tenth of clump tops."""
    ids_top, tops = grain_tops()
    layer = np.array([clump_layer(int(c), bed, clumps) for c in ids_top])
    return [surface_top(tops[layer == k]) for k in range(len(grading.layers(bed)))]


def clump_layer(clump_id: int, bed: dict, clumps: dict) -> int:
    """The layer (0 the deepest) a clump of the scene was generated in, from its members' radius."""
    first = min(O.bodies[clump_id].shape.members)
    return grading.layer_of_radius(O.bodies[first].shape.radius, bed, clumps)


def packing(bed: dict, clumps: dict) -> tuple[float, float]:
    """The settled bed's bulk porosity under its surface and the height of its mean surface.

    The porosity of a band two grains thick, two grains below the bed's top, every
    sphere's part in it summed exactly; the mean surface is the equal-solid (Gibbs)
    surface at that packing (:func:`analysis.core.clumps.gibbs_surface`). On a graded bed
    the band lies in the surface layer, above the top of the layer under it.
    """
    _, tops = grain_tops()
    base = layer_tops(bed, clumps)[-2] if grading.is_graded(bed) else 0.0
    low, z_ref = reference_levels(surface_top(tops) - base, mean_grain_size(clumps))
    low, z_ref = low + base, z_ref + base
    spheres = [
        (b.state.pos[2], b.shape.radius) for b in O.bodies if b is not None and isinstance(b.shape, Sphere)
    ]
    z, radius = np.asarray(spheres, dtype=float).T
    area = bed["length"] * lateral.simulated_width(bed)
    phi, height = gibbs_surface(z, radius, area, band_low=low, z_ref=z_ref)
    return 1.0 - phi, height


# Top-ups a bed may need before its expected porosity is called wrong.
MAX_TOP_UPS = 3


def top_up(params: dict, state: dict) -> int:
    """Add the clumps a settled bed lacks to stand its overfill above the depth; returns how many.

    From the bed's own packing (:func:`packing`), not ``bed.expected_porosity``:
    see :func:`analysis.core.clumps.top_up_count`. The clumps drop from a loose lattice just
    above the bed's top, from a random stream of their own (the bed's seed and the
    top-up's number), and the bed settles again.
    """
    bed, clumps = params["bed"], params["material"]["clumps"]
    porosity, height = packing(bed, clumps)
    count = top_up_count(bed, clumps, height=height, porosity=porosity)
    if not count:
        return 0
    done = state.setdefault("top_ups", [])
    if len(done) >= MAX_TOP_UPS:
        raise SystemExit(
            f"bed: settled to {height:.4g} m after {MAX_TOP_UPS} top-ups, short of bed.depth "
            f"{bed['depth']} m times bed.overfill {bed['overfill']}; lower bed.expected_porosity "
            f"({bed['expected_porosity']})"
        )
    counts = split_kinds(count, clumps)
    _, tops = grain_tops()
    floor = float(tops.max())
    if O.periodic and floor + lattice_height(bed, clumps, count) > O.cell.size[2] - lattice(bed, clumps)[0]:
        raise SystemExit(
            f"bed: a top-up of {count} clumps does not fit under the periodic cell's top "
            f"({O.cell.size[2]:.4g} m); lower bed.expected_porosity ({bed['expected_porosity']})"
        )
    rng = np.random.default_rng([params["seed"], len(done) + 1])
    drop_clumps(bed, clumps, counts, material_ids()["grain"], floor=floor, rng=rng)
    done.append({"height": height, "porosity": porosity, "clumps": count})
    for key in counts:
        state["counts"][key] += counts[key]
        if "layers" in state["counts"]:  # a graded bed's top-ups are its surface layer's clumps
            state["counts"]["layers"][-1][key] += counts[key]
    log(
        f"bed: settled to a mean surface of {height:.4g} m at porosity {porosity:.3f}, short of "
        f"{top_up_level(bed):.4g} m: topped up with {count} clumps"
    )
    return count


def grain_contacts() -> dict:
    """The grain-grain contacts of the scene: how many, their mean overlap (m), the sum of their
    normal forces (N) and of their overlaps to the power 3/2 (m^1.5: Hertz's force over ``kno``)."""
    contacts = [
        (i.geom.penetrationDepth, i.phys.normalForce.norm())
        for i in O.interactions
        if i.isReal and all(isinstance(O.bodies[k].shape, Sphere) for k in (i.id1, i.id2))
    ]
    depths = [depth for depth, _ in contacts]
    return {
        "count": len(contacts),
        "mean_overlap": math.fsum(depths) / len(depths) if depths else math.nan,
        "normal_force_sum": math.fsum(force for _, force in contacts),
        "overlap_power_sum": math.fsum(max(depth, 0.0) ** 1.5 for depth in depths),
    }


def graded_meta(bed: dict, clumps: dict, counts: dict) -> dict:
    """A graded bed's layers as settled: each one's size factor, nominal and settled top (m above the
    floor), clumps and spheres, the deepest first; nothing for a uniform bed."""
    if not grading.is_graded(bed):
        return {}
    ids_top, _ = grain_tops()
    found = [0] * len(grading.layers(bed))
    spheres = [0] * len(found)
    for c in ids_top:
        k = clump_layer(int(c), bed, clumps)
        found[k] += 1
        spheres[k] += len(O.bodies[int(c)].shape.members)
    settled = layer_tops(bed, clumps)
    return {
        "layers": [
            {
                "size_factor": layer.size_factor,
                "nominal_top_z": layer.top,
                "top_z": top,
                "clumps": n,
                "spheres": m,
                "generated": generated,
            }
            for layer, top, n, m, generated in zip(
                grading.layers(bed), settled, found, spheres, counts["layers"], strict=True
            )
        ]
    }


def main() -> None:
    started = time.time()
    params = load_params(sys.argv)
    require_positive(params, ["gravity", "bed.length", "bed.width", "bed.depth"], "bed")
    material, bed = params["material"], params["bed"]
    gravity = params["gravity"]
    checkpoint = Checkpointer(params, params["safe_point_steps"])
    state = checkpoint.resume()
    if state is None:
        state = start_bed(params)
    else:
        state["resumes"].append({"iteration": O.iter, "time": O.time, "phase": state["phase"]})
    if periodic_scene(params):
        O.bodies.enableRedirection = False  # a reloaded periodic scene too (see add_periodic_box)
    earlier = dict(state["spent"])
    stop_for_test = injected_stop(params)

    def safe_point() -> None:
        state["spent"] = spent(started, earlier)
        if checkpoint.safe_point(state):
            stop_for_test()

    counts = state["counts"]
    log(f"bed: {counts['clumps']} clumps, {sphere_count()} spheres, dt = {O.dt:.3e} s, g = {gravity} m/s2")
    if state["phase"] == "settling":
        state["fall"] = run_until_settled(bed, gravity, "settling", state, safe_point)
        while drop_next_layer(params, state) or top_up(params, state):
            state["earlier_falls"] = state.get("earlier_falls", 0.0) + state["fall"]["time"]
            state["settling"] = {"start": O.time, "iter": O.iter}
            safe_point()
            state["fall"] = run_until_settled(bed, gravity, "settling", state, safe_point)
        state["fall"]["time"] += state.get("earlier_falls", 0.0)  # the settle time counts every fall
        state["removed"] = trim_above(bed["depth"])
        log(f"bed: removed {state['removed']} clumps above the nominal surface z = {bed['depth']} m")
        state.update(phase="resettling", resettling={"start": O.time, "iter": O.iter})
    if state["phase"] == "resettling":
        # Removing the excess unloads the top layer: settle it again, then relax
        # under the wheel run's own settings (no local damping), so the run starts
        # from a bed at rest under the law it will be driven with.
        state["refill"] = run_until_settled(bed, gravity, "resettling", state, safe_point)
        O.engines[-1].damping = 0.0
        _, tops = grain_tops()
        state.update(
            phase="relaxing",
            relaxing={"start": O.time},
            potential_scale=clump_mass() * gravity * float(tops.max()),
        )
    while True:
        relax = relax_undamped(bed, gravity, state, safe_point)
        # Resettling can lift a grain by microns: trim it and relax again, so that
        # no grain of the delivered bed stands above the nominal depth.
        late = trim_above(bed["depth"])
        if not late:
            break
        state["removed"] += late
        state["late_trims"] = state.get("late_trims", 0) + 1
        if state["late_trims"] > 3:
            raise SystemExit(f"bed: grains still rise above bed.depth {bed['depth']} m after 3 extra trims")
        log(f"bed: removed {late} more clumps risen above the nominal surface; relaxing again")
        state["relaxing"] = {"start": O.time}

    ids_top, tops = grain_tops()
    solid_volume = clump_mass() / material["grain"]["density"]
    surface = surface_top(tops)
    packing_porosity, mean_surface = packing(bed, material["clumps"])
    porosity = 1.0 - solid_volume / (bed["length"] * lateral.simulated_width(bed) * surface)
    kinetic = float(utils.kineticEnergy())
    meta = {
        "clumps": int(ids_top.size),
        "spheres": sphere_count(),
        "removed_above_surface": state["removed"],
        "generated": counts,
        "max_top_z": float(tops.max()),
        "surface_z": surface,
        "porosity": porosity,
        "packing_porosity": packing_porosity,
        "mean_surface_z": mean_surface,
        "top_ups": state.get("top_ups", []),
        "kinetic_energy": kinetic,
        "kinetic_over_potential": kinetic / state["potential_scale"],
        "kinetic_tolerance": bed["kinetic_tolerance"],
        "unbalanced_force": relax["unbalanced_force"],
        "settle_time": state["fall"]["time"] + state["refill"]["time"] + relax["time"],
        "grain_contacts": grain_contacts(),
        **graded_meta(bed, material["clumps"], counts),
        "timestep": O.dt,
        "timestep_ratio": params["timestep_safety"],
        "iterations": O.iter,
        "sphere_steps": state["sphere_steps"],
        "gravity": gravity,
        "resumes": state["resumes"],
        **provenance(params, started, earlier),
    }
    O.tags["gsl_bed"] = "1"
    save_scene_atomic(params["outputs"]["bed"])
    write_json_atomic(params["outputs"]["meta"], meta)
    checkpoint.finish()
    log(f"bed: settled, porosity {porosity:.3f}, surface z {surface:.4f} m, {meta['wall_time_s']:.0f} s wall")


if __name__ == "__main__":
    main()
