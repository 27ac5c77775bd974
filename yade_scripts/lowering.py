"""The lowering phase of a run: the vehicle, not spinning, sinks until it carries its weight.

A wheel dropped already spinning runs backwards while it lands, so the drive
starts only once the vehicle rests on the bed. Runs inside YADE.
"""

from __future__ import annotations

import math

import numpy as np
from yade import O

from analysis.core import laws as gsl
from yade_scripts.job import Progress
from yade_scripts.sampling import step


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
    progress = Progress("lowering", t_max, start=start, may_stop_early=True)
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
