"""The faults a test injects into a YADE job, outside the production path.

- :class:`InjectedNaN`: a NaN put into the vehicle's motion (``nan_after_drive_steps``),
  which the run must stop on with an error; an observer of the driving phase (``driving.py``).
- :func:`injected_stop`: the job stops itself after a safe point (``stop_after_steps``,
  ``wait_after_steps``), as a cluster's time limit would.

The faults come from ``params["test_fault"]`` (``job.load_params`` reads them from the
environment variable ``job.TEST_FAULTS_ENV``). Runs inside YADE.
"""

from __future__ import annotations

import math
import os
import signal

from yade import O
from yade.minieigenHP import Vector3

from yade_scripts.driving import DrivingRun, Observer
from yade_scripts.job import log


class InjectedNaN(Observer):
    """Puts a NaN into the vehicle's velocity once ``steps`` DEM steps of the drive are done."""

    def __init__(self, steps: int) -> None:
        self.steps = steps

    def before_sample(self, run: DrivingRun) -> None:
        if O.iter - run.iter_start >= self.steps:
            run.vehicle.bodies[0].state.vel = Vector3(math.nan, 0.0, math.nan)


def fault_observers(params: dict) -> list[Observer]:
    """The observers a test's injected faults ask for (none without one)."""
    steps = params.get("test_fault", {}).get("nan_after_drive_steps")
    return [] if steps is None else [InjectedNaN(steps)]


def injected_stop(params: dict):
    """The injected stop of ``params["test_fault"]``, as a function to call right after each safe point.

    Counts DEM steps from the start of this attempt, so that a test stops a job at the
    same safe point of its trajectory on any machine, and every stopped attempt leaves
    a checkpoint further on. Does nothing without such a fault.
    """
    fault = params.get("test_fault", {})
    first_iter = O.iter

    def after_safe_point() -> None:
        for key, action in (("stop_after_steps", "sending itself SIGTERM"), ("wait_after_steps", "waiting")):
            if key in fault and O.iter - first_iter >= fault[key]:
                log(f"test fault: {O.iter - first_iter} steps into this attempt, {action}")
                if key == "stop_after_steps":
                    os.kill(os.getpid(), signal.SIGTERM)
                while True:  # the signal's handler (the checkpointer's) ends the job
                    signal.pause()

    return after_safe_point
