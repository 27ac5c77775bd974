"""One vehicle run: a wheel or a pair of screw pontoons lowered onto a settled bed, then driven.

Usage (through the launcher): ``python3 run_vehicle.py PARAMS.json``.

Phases:
1. lowering (``lowering.py``): the vehicle, not spinning, free only to sink,
   until it carries its weight;
2. driving: spin held exactly at ``omega`` about each axle, forward motion (x)
   and sinkage (z) free, every other degree of freedom held.

Samples (every ``sample_interval`` s of the driving phase, the quantities of
``analysis/core/quantities.py`` read by ``sampling.py``) are taken after the
integrator of a step, so forces are complete. Writes the time series (CSV) and
the steady-state summary (JSON, ``analysis/core/run_summary.py``), atomically;
exits non-zero on NaN or escape.
"""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np
from yade import O

from analysis.core import lateral, quantities, run_summary
from analysis.core import laws as gsl
from analysis.core import vehicle_kinds as kinds
from analysis.core.atomic_files import write_json_atomic
from analysis.core.clumps import soil_length
from analysis.core.series_files import Series
from yade_scripts.checkpoint import Checkpointer
from yade_scripts.contact_model import (
    add_materials,
    contact_description,
    contact_functor,
    material_ids,
    wheel_material,
)
from yade_scripts.controls import JoinWatchOnFixedBed
from yade_scripts.driving import DrivingRun, SafePoints, conclude, drive, production_observers
from yade_scripts.faults import fault_observers, injected_stop
from yade_scripts.fields_sampler import RunFields
from yade_scripts.job import load_params, log, provenance, require_positive
from yade_scripts.lowering import fresh_lowering, lower
from yade_scripts.sampling import surface_profile
from yade_scripts.scene import build_engines, critical_timestep, sphere_count
from yade_scripts.treadmill.joins import JoinControl
from yade_scripts.treadmill.soil import Soil, periodic_surface, read_tiles, soil_spheres
from yade_scripts.treadmill.window import Window, build_window, lay_window_contacts
from yade_scripts.vehicles import attach_vehicle, build_vehicle, vehicle_class


def load_bed_scene(
    params: dict, tiles: Soil | None = None
) -> tuple[dict[str, int], float, dict, Window | None]:
    """Load the settled bed, add the wheel material, set the run's engines and time step.

    A treadmill bed is built from its settled tiles instead (``treadmill.window.build_window``;
    ``tiles``: what ``treadmill.soil.read_tiles`` gave, read here if None); its contacts get
    their settled history at its first step (``treadmill.window.lay_window_contacts``, once
    every body is in the scene). Returns the material ids, the critical time step, the bed's
    metadata and the treadmill's window (None on a fixed bed).
    """
    bed = params["bed"]
    bed_meta = read_bed_meta(params)
    window = None
    if bed["mode"] == "treadmill":
        soil = tiles or read_tiles(params["inputs"]["bed"], bed)
        ids = add_materials(params["material"], bed["lateral"])
        window = build_window(soil, bed=bed, ids=ids)
    else:
        O.load(params["inputs"]["bed"])
        ids = material_ids()
        ids["wheel"] = wheel_material(params["material"])
    physics = contact_functor(params["material"], ids, params["rolling_radius"])
    O.engines = build_engines(gravity=params["gravity"], damping=0.0, physics=physics, extra=[])
    critical = critical_timestep()
    O.dt = params["timestep_safety"] * critical
    return ids, critical, bed_meta, window


def exact_mean(values: np.ndarray) -> float:
    """Mean of the finite values, summed exactly (independent of order and of how numpy
    vectorises a sum), so that the surface a run bins against cannot depend on either."""
    finite = [float(v) for v in values if math.isfinite(v)]
    return math.fsum(finite) / len(finite)


def read_bed_meta(params: dict) -> dict:
    """The settled bed's metadata (porosity, surface height, provenance)."""
    with open(params["inputs"]["meta"]) as handle:
        return json.load(handle)


def settled_surface_layer(bed_meta: dict) -> dict:
    """A graded bed's surface layer as settled: its depth under the mean surface down to the top of
    the layer under it (the mean of that layer's highest tenth of clump tops); nothing if uniform."""
    if "layers" not in bed_meta:
        return {}
    return {"bed_surface_layer_depth": bed_meta["mean_surface_z"] - bed_meta["layers"][-2]["top_z"]}


def start_run(params: dict, vehicle_class, tiles: Soil | None):
    """A fresh run: the bed loaded, its surface profiled, the vehicle placed above it and held.

    ``tiles``: a treadmill bed's (``treadmill.soil.read_tiles``; required for one). Returns the
    vehicle and the run's resumable state (a treadmill's window in it, ``state["treadmill"]``).
    """
    spec, bed = params["vehicle"], params["bed"]
    ids, critical, _, window = load_bed_scene(params, tiles)
    grain_size = params["grain_size"]
    track = params["track"]  # where the vehicle drives (analysis.campaign.clearance)
    reach = track["reach"]
    period = bed["width"] if lateral.is_periodic_across(bed) else None
    if bed["mode"] == "treadmill":
        # The whole soil's profile, periodic over its length: the vehicle drives onto tiles
        # that are not laid yet.
        soil = soil_spheres(tiles.patterns, bed["tile_length"])
        xs, surface, tops = surface_profile(
            (track["y_min"], track["y_max"]),
            grain_size,
            soil_length(bed),
            period=period,
            periodic_x=True,
            spheres=soil,
        )
    else:
        xs, surface, tops = surface_profile(
            (track["y_min"], track["y_max"]), grain_size, bed["length"], period=period
        )
    x0 = track["start_x"]  # clear of the rear wall or held rear tile
    under = np.abs(xs - x0) <= reach
    z0 = float(np.nanmax(tops[under])) + vehicle_class.depth_of(spec) + 0.25 * grain_size
    if O.periodic and z0 + 2 * reach > O.cell.size[2] - reach:
        raise SystemExit(
            f"run: the periodic cell ({O.cell.size[2]:.3g} m high) is too low for the vehicle at "
            f"z = {z0:.3g} m (a deeper bed: bed.depth)"
        )
    vehicle = build_vehicle(
        spec, ids["wheel"], np.array([x0, 0.0, z0]), params["material"]["grain_wheel"]["rolling_friction"]
    )
    vehicle.hold()
    if bed["mode"] == "treadmill":
        # After the vehicle is in: the step sizes YADE's force container to every body.
        lay_window_contacts(window, tiles)
    state = {
        "phase": "lowering",
        "vehicle": vehicle.ids(),
        "critical_timestep": critical,
        "surface": {"x": xs.tolist(), "z": surface.tolist()},
        "start_x": x0,
        "treadmill": window,
        "iter_before_vehicle": O.iter,
        "lowering": fresh_lowering(),
        "resumes": [],
        "spent": {"wall": 0.0, "cpu": 0.0, "drive_wall": 0.0},
    }
    return vehicle, state


# Parameters a run cannot start with unless positive; the vehicle's own lengths come from its kind.
POSITIVE_PARAMS = [
    "gravity",
    "grain_size",
    "timestep_safety",
    "vehicle.mass",
    "vehicle.omega",
    "bed.length",
    "bed.width",
    "bed.depth",
    "drive.drive_tau",
    "drive.sample_interval",
]


def resumed_state(state: dict) -> dict:
    """A checkpoint's state with its records made objects again: the treadmill's window, the
    fixed bed's join control."""
    if state.get("treadmill") is not None:
        state["treadmill"] = Window.from_record(state["treadmill"])
    if state.get("join_control") is not None:
        state["join_control"] = JoinControl.from_record(state["join_control"])
    return state


def surface_function(params: dict, state: dict):
    """The bed's surface height at x, from the profile taken before the vehicle was placed: a
    treadmill's soil comes round every soil length."""
    xs, zs = np.asarray(state["surface"]["x"]), np.asarray(state["surface"]["z"], dtype=float)
    if state.get("treadmill") is not None:
        period = soil_length(params["bed"])
        return lambda x: periodic_surface(x, xs, zs, period)
    return lambda x: float(np.interp(x, xs, zs))


def lowering_phase(params: dict, vehicle, state: dict, safe_points: SafePoints) -> None:
    """Lower the vehicle until it carries its weight, then set it spinning: the drive starts."""
    landing = lower(vehicle, params, params["gravity"], state["lowering"], safe_points)
    log(f"lowering done: {landing['duration']:.3f} s, weight carried {100 * landing['weight_ratio']:.1f} %")
    vehicle.drive(params["vehicle"]["omega"])
    safe_points.driving_started()
    state.update(phase="driving", landing=landing, driving={"t_start": O.time, "iter_start": O.iter})
    if params.get("join_control") and params["bed"]["mode"] == "fixed":
        state["join_control"] = JoinControl.from_spec(params["join_control"], state["start_x"])


def field_recorder(params: dict, checkpoint: Checkpointer, state: dict, vehicle) -> RunFields | None:
    """The run's field recorder, binning from the averaging window's start (None: fields off)."""
    if not params["fields"]["enabled"]:
        return None
    return RunFields(
        params,
        checkpoint,
        window_start=gsl.time_from_dimensionless(
            tau=params["drive"]["steady_start_tau"], gravity=params["gravity"], length=vehicle.length
        ),
        surface_z=exact_mean(np.asarray(state["surface"]["z"], dtype=float)),
        grain_material=material_ids()["grain"],
    )


def driving_run(params: dict, vehicle, state: dict, checkpoint: Checkpointer, safe_points: SafePoints):
    """What the driving phase's observers share (``driving.DrivingRun``)."""
    if checkpoint.series is None:
        checkpoint.series = Series(len(quantities.SERIES_NAMES))
    drive_params, gravity = params["drive"], params["gravity"]
    return DrivingRun(
        params=params,
        vehicle=vehicle,
        state=state,
        series=checkpoint.series,
        surface_at=surface_function(params, state),
        t_start=state["driving"]["t_start"],
        iter_start=state["driving"]["iter_start"],
        t_drive=gsl.time_from_dimensionless(
            tau=drive_params["drive_tau"], gravity=gravity, length=vehicle.length
        ),
        interval=max(1, int(round(drive_params["sample_interval"] / O.dt))),
        started=safe_points.started,
        earlier=safe_points.earlier,
    )


def run_record(run: DrivingRun, reason: str, safe_points: SafePoints, contact: dict) -> dict:
    """The run's own part of its summary: how its phases went, its scene, its provenance."""
    params, state = run.params, run.state
    landing, bed_meta = state["landing"], read_bed_meta(params)
    return {
        "vehicle_kind": run.vehicle.kind,
        "termination": reason,
        "drive_time": float(O.time - run.t_start),
        "drive_steps": int(O.iter - run.iter_start),
        "max_drive_steps": int(round(run.t_drive / O.dt)),
        "drive_wall_time_s": safe_points.drive_wall(),
        "sphere_steps_total": int(sphere_count() * (O.iter - state["iter_before_vehicle"])),
        "total_steps": int(O.iter),
        "timestep": O.dt,
        "critical_timestep": state["critical_timestep"],
        "timestep_ratio": params["timestep_safety"],
        "spheres": sphere_count(),
        "sphere_steps": int(sphere_count() * (O.iter - run.iter_start)),
        "lowering_time": landing["duration"],
        "lowering_weight_ratio": landing["weight_ratio"],
        "lowering_reached": bool(landing["reached"]),
        "grain_size": params["grain_size"],
        "bed_porosity": bed_meta["porosity"],
        "bed_surface_z": bed_meta["surface_z"],
        **settled_surface_layer(bed_meta),
        "resumes": state["resumes"],
        "bed_mode": params["bed"]["mode"],
        "bed_lateral": params["bed"]["lateral"],
        # This attempt's CPU seconds (with fields_cpu_s: what the fields cost).
        "attempt_cpu_s": time.process_time(),
        **contact,
        **provenance(params, safe_points.started, safe_points.earlier),
    }


def main() -> None:
    started = time.time()
    params = load_params(sys.argv)
    try:
        kind = kinds.kind_of(params["vehicle"]["kind"])
    except ValueError as error:
        raise SystemExit(f"run: {error}") from None
    require_positive(params, POSITIVE_PARAMS + [f"vehicle.{k}" for k in kind.length_params], "run")
    spec, bed = params["vehicle"], params["bed"]
    checkpoint = Checkpointer(params, params["drive"]["safe_point_steps"])
    # A treadmill's tiles come from its bed file, read before a checkpoint's scene is loaded.
    tiles = read_tiles(params["inputs"]["bed"], bed) if bed["mode"] == "treadmill" else None
    state = checkpoint.resume()
    if state is None:
        vehicle, state = start_run(params, vehicle_class(kind.name), tiles)
    else:
        state = resumed_state(state)
        vehicle = attach_vehicle(
            spec, state["vehicle"], params["material"]["grain_wheel"]["rolling_friction"]
        )
        state["resumes"].append({"iteration": O.iter, "time": O.time, "phase": state["phase"]})
    safe_points = SafePoints(checkpoint, state, vehicle, started, after_checkpoint=injected_stop(params))
    contact = contact_description(params["material"], params["rolling_radius"])
    log("contact model: " + ", ".join(f"{k} = {v}" for k, v in contact.items()))
    log(
        f"run: {sphere_count()} spheres, {vehicle.kind} of {vehicle.facet_count} facets, dt = {O.dt:.3e} s "
        f"({params['timestep_safety']} of critical {state['critical_timestep']:.3e} s), "
        f"g = {params['gravity']} m/s2, omega = {spec['omega']:.4f} rad/s, mass = {spec['mass']} kg"
    )
    if state["phase"] == "lowering":
        lowering_phase(params, vehicle, state, safe_points)
    run = driving_run(params, vehicle, state, checkpoint, safe_points)
    observers = production_observers(
        run,
        fields=field_recorder(params, checkpoint, state, vehicle),
        window=state.get("treadmill"),
        soil=tiles,
        safe_points=safe_points,
        controls=[*fault_observers(params), JoinWatchOnFixedBed(state.get("join_control"))],
    )
    reason = drive(run, observers)
    summary = conclude(run, observers)
    summary.update(run_record(run, reason, safe_points, contact))
    grousers = run_summary.grouser_check(spec, summary)
    if grousers and not grousers["grouser_spacing_ok"]:
        log(
            f"WARNING: grouser spacing {grousers['grouser_spacing']:.3f} rad exceeds the bound "
            f"{grousers['grouser_spacing_bound']:.3f} rad at the measured slip and sinkage: the rim "
            "meets soil before the next grouser (docs/physics.md, grouser spacing)"
        )
    summary.update(grousers)
    write_json_atomic(params["outputs"]["summary"], summary)
    checkpoint.finish()
    log(
        f"run done: P = {summary['power_mean']:.4g} +- {summary['power_se']:.2g} W, "
        f"V = {summary['velocity_mean']:.4g} +- {summary['velocity_se']:.2g} m/s, "
        f"sinkage {summary['sinkage_grains']:.2f} grain diameters, steady = {summary['steady']}"
    )


if __name__ == "__main__":
    main()
