"""One vehicle run: a wheel or a pair of screw pontoons lowered onto a settled bed, then driven.

Usage (through the launcher): ``python3 run_vehicle.py PARAMS.json``.

Phases:
1. lowering: the vehicle, not spinning, free only to sink, until it carries its
   weight (a wheel dropped already spinning runs backwards while it lands);
2. driving: spin held exactly at ``omega`` about each axle, forward motion (x)
   and sinkage (z) free, every other degree of freedom held.

Samples (every ``sample_interval`` s of the driving phase) are read after the
integrator of a step, so forces are complete. Writes the time series (CSV) and
the steady-state summary (JSON), atomically; exits non-zero on NaN or escape.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time

import numpy as np
from checkpoint import Checkpointer
from common import (
    Progress,
    advance,
    build_engines,
    contact_description,
    contact_functor,
    critical_timestep,
    load_params,
    log,
    material_ids,
    provenance,
    require_positive,
    spent,
    sphere_count,
    wheel_material,
    write_json_atomic,
)
from vehicles import VEHICLES as VEHICLE_CLASSES
from vehicles import attach_vehicle, build_vehicle
from yade import O, Sphere
from yade.minieigenHP import Vector3

from analysis import gsl, steady, validity

SERIES_COLUMNS = (
    ("time", "s"),
    ("tau", "1"),
    ("x", "m"),
    ("z", "m"),
    ("velocity", "m/s"),
    ("vertical_velocity", "m/s"),
    ("sinkage", "m"),
    ("torque", "N m"),
    ("power", "W"),
    ("slip", "1"),
    ("normal_force", "N"),
    ("traction_force", "N"),
)


def surface_profile(band_half_width: float, cell: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Bed surface height along x under the wheel's track, from the bed's own grains.

    The track is cut into square cells of one grain size; a cell's height is
    its highest grain top, and the surface at x is the mean over the cells
    across the track.
    """
    pos, top = [], []
    for b in O.bodies:
        if b is None or not isinstance(b.shape, Sphere):
            continue
        p = b.state.pos
        if abs(p[1]) <= band_half_width:
            pos.append((p[0], p[1]))
            top.append(p[2] + b.shape.radius)
    pos_a, top_a = np.asarray(pos), np.asarray(top)
    nx, ny = max(1, int(length / cell)), max(1, int(2 * band_half_width / cell))
    ix = np.clip((pos_a[:, 0] / length * nx).astype(int), 0, nx - 1)
    iy = np.clip(((pos_a[:, 1] + band_half_width) / (2 * band_half_width) * ny).astype(int), 0, ny - 1)
    grid = np.full((nx, ny), np.nan)
    for i, j, z in zip(ix, iy, top_a, strict=True):
        if not z <= grid[i, j]:
            grid[i, j] = z
    centres = (np.arange(nx) + 0.5) * length / nx
    return centres, np.nanmean(grid, axis=1)


def step(vehicle, steps: int) -> None:
    """Advance ``steps`` DEM steps, keeping a multi-body vehicle rigid after each one."""
    if len(vehicle.bodies) == 1:
        advance(steps)
    else:
        for _ in range(int(steps)):
            O.step()
            vehicle.couple()
    vehicle.correct_rolling_limits()


def fresh_lowering() -> dict:
    """Loop state of a lowering phase starting now."""
    return {"start": O.time, "ratio": math.nan, "settled": False}


def lower(vehicle, params: dict, gravity: float, state: dict | None = None, safe_point=lambda: None) -> dict:
    """Let the non-spinning vehicle sink until its contact force carries its weight.

    A viscous damper on the vehicle's vertical velocity alone (a permanent force
    ``-c v_z``, updated every few steps) kills the landing bounce without
    touching the grains or slowing the sinkage under load as local damping
    would; it is removed before the drive starts. The vehicle is held
    (``vehicle.hold()``) beforehand. ``state`` holds the loop's variables
    (resumable; default :func:`fresh_lowering`); ``safe_point()`` runs between blocks.
    """
    state = fresh_lowering() if state is None else state
    drive = params["drive"]
    length = vehicle.length
    mass = params["vehicle"]["mass"]
    # Critical damping of a vehicle resting on a contact that sinks l/10 under its weight.
    coefficient = drive["lower_damping"] * 2 * mass * math.sqrt(10 * gravity / length)
    t_min = gsl.time_from_dimensionless(tau=drive["lower_tau_min"], gravity=gravity, length=length)
    t_max = gsl.time_from_dimensionless(tau=drive["lower_tau_max"], gravity=gravity, length=length)
    weight = mass * gravity
    update = 5
    block = max(1, int(t_min / 10 / (update * O.dt)))
    start = state["start"]
    progress = Progress("lowering", t_max)
    while O.time - start < t_max:
        normal, vertical = [], []
        for _ in range(block):
            # Set before every update: a permanent force does not survive a scene reload.
            damper = -coefficient * vehicle.velocity()[2]
            vehicle.set_vertical_force(damper)
            step(vehicle, update)
            normal.append(vehicle.force_and_drive_torque()[0][2] - damper)
            vertical.append(vehicle.velocity()[2])
        ratio = float(np.mean(normal)) / weight
        progress(extra=f"carried weight {100 * ratio:.0f} %, max |vz| {max(map(abs, vertical)):.2g} m/s")
        still = float(np.max(np.abs(vertical))) < drive["lower_still_velocity"] * math.sqrt(gravity * length)
        state["ratio"], state["settled"] = (
            ratio,
            bool(still and abs(ratio - 1) < drive["lower_weight_tolerance"]),
        )
        if O.time - start >= t_min and state["settled"]:
            break
        safe_point()
    vehicle.set_vertical_force(0.0)
    return {"duration": O.time - start, "weight_ratio": state["ratio"], "reached": state["settled"]}


def load_bed_scene(params: dict) -> tuple[dict[str, int], float, dict]:
    """Load the settled bed, add the wheel material, set the run's engines and time step.

    Returns the material ids, the critical time step and the bed's metadata.
    """
    O.load(params["inputs"]["bed"])
    bed_meta = read_bed_meta(params)
    ids = material_ids()
    ids["wheel"] = wheel_material(params["material"])
    physics = contact_functor(params["material"], ids, params["rolling_radius"])
    O.engines = build_engines(gravity=params["gravity"], damping=0.0, physics=physics, extra=[])
    critical = critical_timestep()
    O.dt = params["timestep_safety"] * critical
    return ids, critical, bed_meta


def read_bed_meta(params: dict) -> dict:
    """The settled bed's metadata (porosity, surface height, provenance)."""
    with open(params["inputs"]["meta"]) as handle:
        return json.load(handle)


def start_run(params: dict, vehicle_class):
    """A fresh run: the bed loaded, its surface profiled, the vehicle placed above it and held.

    Returns the vehicle and the run's resumable state.
    """
    spec, bed = params["vehicle"], params["bed"]
    ids, critical, _ = load_bed_scene(params)
    grain_size = params["grain_size"]
    reach = vehicle_class.reach_of(spec)
    xs, surface = surface_profile(vehicle_class.footprint_half_width(spec), grain_size, bed["length"])
    x0 = reach + 2 * grain_size
    under = np.abs(xs - x0) <= reach
    z0 = float(np.nanmax(surface[under])) + vehicle_class.depth_of(spec) + 0.25 * grain_size
    vehicle = build_vehicle(
        spec, ids["wheel"], np.array([x0, 0.0, z0]), params["material"]["grain_wheel"]["rolling_friction"]
    )
    vehicle.hold()
    state = {
        "phase": "lowering",
        "vehicle": vehicle.ids(),
        "critical_timestep": critical,
        "surface": {"x": xs.tolist(), "z": surface.tolist()},
        "iter_before_vehicle": O.iter,
        "lowering": fresh_lowering(),
        "resumes": [],
        "spent": {"wall": 0.0, "cpu": 0.0, "drive_wall": 0.0},
    }
    return vehicle, state


# Parameters a run cannot start with unless positive; the vehicle's own geometry is added per kind.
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
GEOMETRY_PARAMS = {
    "wheel": ["vehicle.diameter", "vehicle.width"],
    "screw": ["vehicle.pitch", "vehicle.r_inner", "vehicle.r_outer", "vehicle.length"],
}


def main() -> None:
    started = time.time()
    params = load_params(sys.argv)
    kind = params["vehicle"].get("kind", "wheel")
    require_positive(params, POSITIVE_PARAMS + GEOMETRY_PARAMS[kind], "run")
    spec, drive, bed = params["vehicle"], params["drive"], params["bed"]
    gravity = params["gravity"]
    grain_size = params["grain_size"]
    vehicle_class = VEHICLE_CLASSES[kind]
    checkpoint = Checkpointer(params, drive["safe_point_steps"])
    state = checkpoint.resume()
    if state is None:
        vehicle, state = start_run(params, vehicle_class)
    else:
        vehicle = attach_vehicle(
            spec, state["vehicle"], params["material"]["grain_wheel"]["rolling_friction"]
        )
        state["resumes"].append({"iteration": O.iter, "time": O.time, "phase": state["phase"]})
    earlier = dict(state["spent"])
    drive_wall_start = time.time()

    def safe_point() -> None:
        state["spent"] = {
            **spent(started, earlier),
            "drive_wall": earlier["drive_wall"]
            + (time.time() - drive_wall_start if state["phase"] == "driving" else 0.0),
        }
        if checkpoint.safe_point(state):
            vehicle.rebind()

    bed_meta = read_bed_meta(params)
    critical = state["critical_timestep"]
    contact = contact_description(params["material"], params["rolling_radius"])
    log("contact model: " + ", ".join(f"{k} = {v}" for k, v in contact.items()))
    log(
        f"run: {sphere_count()} spheres, {vehicle.kind} of {vehicle.facet_count} facets, dt = {O.dt:.3e} s "
        f"({params['timestep_safety']} of critical {critical:.3e} s), g = {gravity} m/s2, "
        f"omega = {spec['omega']:.4f} rad/s, mass = {spec['mass']} kg"
    )
    omega = spec["omega"]
    if state["phase"] == "lowering":
        landing = lower(vehicle, params, gravity, state["lowering"], safe_point)
        log(
            f"lowering done: {landing['duration']:.3f} s, "
            f"weight carried {100 * landing['weight_ratio']:.1f} %"
        )
        vehicle.drive(omega)
        drive_wall_start = time.time()
        state.update(
            phase="driving", landing=landing, driving={"t_start": O.time, "iter_start": O.iter, "rows": []}
        )
    landing = state["landing"]
    xs, surface = np.asarray(state["surface"]["x"]), np.asarray(state["surface"]["z"], dtype=float)
    t_drive = gsl.time_from_dimensionless(tau=drive["drive_tau"], gravity=gravity, length=vehicle.length)
    interval = max(1, int(round(drive["sample_interval"] / O.dt)))
    x_stop = bed["length"] - vehicle_class.reach_of(spec) - 2 * grain_size
    no_slip = vehicle.no_slip_speed(omega)
    stop_rule = drive["early_stop"]
    check_every = max(1, int(round(stop_rule["check_every_tau"] / drive["sample_interval_tau"])))
    rows: list[list[float]] = state["driving"]["rows"]
    t_start, iter_start = state["driving"]["t_start"], state["driving"]["iter_start"]
    progress = Progress("driving", t_drive)
    reason = "duration"
    nan_after = params.get("test_fault", {}).get("nan_after_drive_steps")
    while O.time - t_start < t_drive:
        step(vehicle, interval)
        if nan_after is not None and O.iter - iter_start >= nan_after:
            vehicle.bodies[0].state.vel = Vector3(math.nan, 0.0, math.nan)
        force, drive_torque = vehicle.force_and_drive_torque()
        (x, _, z), (v, _, vz) = vehicle.position(), vehicle.velocity()
        t = O.time - t_start
        sink = float(np.interp(x, xs, surface)) - (z - vehicle.bottom_offset)
        rows.append(
            [
                float(value)
                for value in (
                    t,
                    gsl.dimensionless_time(time=t, gravity=gravity, length=vehicle.length),
                    x,
                    z,
                    v,
                    vz,
                    sink,
                    drive_torque,
                    drive_torque * omega,
                    1.0 - v / no_slip,
                    force[2],
                    force[0],
                )
            ]
        )
        if not all(math.isfinite(value) for value in rows[-1]):
            raise SystemExit(f"run: non-finite sample at t = {t:.4f} s: {rows[-1]}")
        if z < 0 or z > bed["depth"] + 10 * vehicle.reach:
            raise SystemExit(f"run: vehicle left the bed (z = {z:.4f} m at t = {t:.4f} s)")
        progress(extra=f"x = {x:.3f} m, P = {drive_torque * omega:.3g} W")
        if x >= x_stop:
            reason = "end_of_bed"
            log(f"driving: vehicle reached the end of the bed at t = {t:.4f} s")
            break
        if stop_rule["enabled"] and len(rows) % check_every == 0:
            done = np.asarray(rows)
            stop, _ = steady.converged(_rule_series(done), done[:, COLUMN["tau"]], **steady.stop_rule(drive))
            if stop:
                reason = "converged"
                log(f"driving: mean power and velocity known to {stop_rule['tolerance']:.0%}, t = {t:.4f} s")
                break
        safe_point()
    progress(force=True)

    series = np.asarray(rows)
    write_series(params["outputs"]["series"], series)
    summary = summarize(series, params, drive)
    summary.update(
        {
            "vehicle_kind": vehicle.kind,
            "termination": reason,
            "drive_time": float(O.time - t_start),
            "drive_steps": int(O.iter - iter_start),
            "max_drive_steps": int(round(t_drive / O.dt)),
            "early_stop_tolerance": stop_rule["tolerance"],
            "early_stop_min_effective_samples": stop_rule["min_effective_samples"],
            "early_stop_enabled": bool(stop_rule["enabled"]),
            "drive_wall_time_s": earlier["drive_wall"] + time.time() - drive_wall_start,
            "sphere_steps_total": int(sphere_count() * (O.iter - state["iter_before_vehicle"])),
            "total_steps": int(O.iter),
            "timestep": O.dt,
            "critical_timestep": critical,
            "timestep_ratio": params["timestep_safety"],
            "spheres": sphere_count(),
            "sphere_steps": int(sphere_count() * (O.iter - iter_start)),
            "lowering_time": landing["duration"],
            "lowering_weight_ratio": landing["weight_ratio"],
            "lowering_reached": bool(landing["reached"]),
            "grain_size": grain_size,
            "bed_porosity": bed_meta["porosity"],
            "bed_surface_z": bed_meta["surface_z"],
            "resumes": state["resumes"],
            **contact,
            **provenance(params, started, earlier),
        }
    )
    summary.update(grouser_check(spec, summary))
    write_json_atomic(params["outputs"]["summary"], summary)
    checkpoint.finish()
    log(
        f"run done: P = {summary['power_mean']:.4g} +- {summary['power_se']:.2g} W, "
        f"V = {summary['velocity_mean']:.4g} +- {summary['velocity_se']:.2g} m/s, "
        f"sinkage {summary['sinkage_grains']:.2f} grain diameters, steady = {summary['steady']}"
    )


def grouser_check(vehicle: dict, summary: dict) -> dict:
    """The spec's straight-grouser spacing criterion at the measured slip and sinkage; warns in the log."""
    outline = vehicle.get("outline", {"type": "none"})
    if outline["type"] != "straight_grousers":
        return {}
    bound = validity.grouser_spacing_bound(
        slip=summary["slip_mean"],
        grouser_height=outline["height"],
        sinkage=summary["sinkage_mean"],
        rim_radius=vehicle["diameter"] / 2,
    )
    spacing = 2 * math.pi / outline["count"]
    ok = validity.grouser_spacing_ok(
        count=outline["count"],
        slip=summary["slip_mean"],
        grouser_height=outline["height"],
        sinkage=summary["sinkage_mean"],
        rim_radius=vehicle["diameter"] / 2,
    )
    if not ok:
        log(
            f"WARNING: grouser spacing {spacing:.3f} rad exceeds the bound {bound:.3f} rad at the measured "
            f"slip and sinkage: the rim meets soil before the next grouser (spec section 4)"
        )
    return {"grouser_spacing": spacing, "grouser_spacing_bound": bound, "grouser_spacing_ok": bool(ok)}


COLUMN = {name: i for i, (name, _) in enumerate(SERIES_COLUMNS)}


def _rule_series(series: np.ndarray) -> dict[str, np.ndarray]:
    """The series the steady-state rule judges (``steady.STEADY_SERIES``)."""
    return {name: series[:, COLUMN[name]] for name in steady.STEADY_SERIES}


def summarize(series: np.ndarray, params: dict, drive: dict) -> dict:
    """Steady-window means, autocorrelation-corrected standard errors and effective samples of the drive."""
    method = drive["steady_method"]
    start, steady_ok, reason = steady.steady_window(
        _rule_series(series), series[:, COLUMN["tau"]], method=method, start_tau=drive["steady_start_tau"]
    )
    window = series[start:]
    described = {
        "fixed": f"fixed dimensionless window tau >= {drive['steady_start_tau']}",
        "mser5": f"MSER-5 truncation of power, velocity and sinkage, tau >= {drive['steady_start_tau']}",
    }
    out: dict = {
        "window_start_time": float(window[0, COLUMN["time"]]) if len(window) else math.nan,
        "window_end_time": float(window[-1, COLUMN["time"]]) if len(window) else math.nan,
        "window_start_tau": float(window[0, COLUMN["tau"]]) if len(window) else math.nan,
        "window_end_tau": float(window[-1, COLUMN["tau"]]) if len(window) else math.nan,
        "window_samples": len(window),
        "window_method": described[method],
    }
    # Whole turns of the vehicle in the window: a mean over a fraction of a turn has not
    # averaged the periodic forcing of its grousers or flights.
    duration = out["window_end_time"] - out["window_start_time"] if len(window) else 0.0
    out["window_revolutions"] = params["vehicle"]["omega"] * duration / (2 * math.pi)
    # Distance driven in the window in grain diameters: signals decorrelate over a fraction
    # of a grain diameter to about one driven, so this, not the sampling rate, bounds the
    # effective samples.
    travel = abs(float(window[-1, COLUMN["x"]] - window[0, COLUMN["x"]])) if len(window) else 0.0
    out["window_travel_grains"] = travel / params["grain_size"]
    for name in ("power", "velocity", "sinkage", "slip", "torque", "normal_force"):
        mean, se = steady.mean_and_se(window[:, COLUMN[name]])
        out[f"{name}_mean"], out[f"{name}_se"] = mean, se
        out[f"{name}_n_eff"] = steady.effective_samples(window[:, COLUMN[name]])
    rule = drive["early_stop"]
    out["window_tau_needed"] = steady.window_needed(
        _rule_series(window),
        window[:, COLUMN["tau"]],
        tolerance=rule["tolerance"],
        min_effective_samples=rule["min_effective_samples"],
    )
    out["tolerance_met"] = bool(
        steady.converged(_rule_series(series), series[:, COLUMN["tau"]], **steady.stop_rule(drive))[0]
    )
    enough = len(window) >= drive["min_window_samples"]
    out["steady"] = bool(enough and steady_ok)
    out["steady_reason"] = "ok" if out["steady"] else (reason if enough else "window too short")
    out["sinkage_grains"] = out["sinkage_mean"] / params["grain_size"]
    return out


def write_series(path: str, series: np.ndarray) -> None:
    """Time series as CSV with a ``name [unit]`` header, written atomically."""
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([f"{name} [{unit}]" for name, unit in SERIES_COLUMNS])
        writer.writerows([[repr(float(v)) for v in row] for row in series])
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
