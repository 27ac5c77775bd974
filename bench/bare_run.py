"""Bare YADE reference for ``make bench``: the campaign's bed and wheel, stepped with no sampling.

Runs inside YADE like the campaign scripts (through the same launcher), sets
the scene up with the same functions as ``run_wheel.py``, then times plain
``O.run`` steps of the driving wheel.
"""

import json
import sys
import time

import numpy as np
from common import (
    load_params,
    sphere_count,
)
from run_wheel import add_wheel, load_bed_scene
from yade import O
from yade.minieigenHP import Vector3

params = load_params(sys.argv)
ids, _, meta = load_bed_scene(params)
vehicle = params["vehicle"]
centre = np.array([vehicle["diameter"], 0.0, meta["surface_z"] + vehicle["diameter"] / 2])
wheel, _ = add_wheel(params, ids["wheel"], centre)
wheel.state.blockedDOFs = "yXYZ"
wheel.state.angVel = Vector3(0, vehicle["omega"], 0)
O.run(500, True)  # let the wheel meet the bed before timing
start = time.time()
O.run(params["bare_steps"], True)
elapsed = time.time() - start
rate = sphere_count() * params["bare_steps"] / elapsed
with open(params["outputs"]["result"], "w") as handle:
    json.dump({"sphere_steps_per_s": rate, "elapsed_s": elapsed}, handle)
