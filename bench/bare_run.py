"""Bare YADE reference for ``make bench``: the campaign's bed and wheel, stepped with no sampling.

Runs inside YADE like the campaign scripts (through the same launcher), sets
the scene up with the same functions as ``run_vehicle.py``, then times the driving
wheel's steps with the same per-step work as a run's (``sampling.step``: the wheel's
duplicated facet contacts muted after every step) and nothing else: no samples, no
safe points, no fields.
"""

import json
import sys
import time

import numpy as np

from yade_scripts.job import load_params
from yade_scripts.run_vehicle import load_bed_scene
from yade_scripts.sampling import step
from yade_scripts.scene import sphere_count
from yade_scripts.vehicles import build_vehicle

params = load_params(sys.argv)
ids, _, meta, _ = load_bed_scene(params)
vehicle = params["vehicle"]
centre = np.array([vehicle["diameter"], 0.0, meta["surface_z"] + vehicle["diameter"] / 2])
wheel = build_vehicle(vehicle, ids["wheel"], centre)
wheel.drive(vehicle["omega"])
step(wheel, 500)  # let the wheel meet the bed before timing
start = time.time()
step(wheel, params["bare_steps"])
elapsed = time.time() - start
rate = sphere_count() * params["bare_steps"] / elapsed
with open(params["outputs"]["result"], "w") as handle:
    json.dump({"sphere_steps_per_s": rate, "elapsed_s": elapsed}, handle)
