"""What every YADE job of the project does around its simulation: its parameters, log, progress
file, injected test faults, time spent and provenance.

Runs inside YADE under Debian's python3 (started by ``workflows/yade_launch.py`` with ``yade``
importable as a module, so the launcher's TCP console and XML-RPC server are never opened).
Only the standard library, numpy and yade here, as in every module of ``yade_scripts``.
"""

from __future__ import annotations

import json
import math
import os
import platform
import socket
import sys
import time

import numpy as np
import yade
from yade import (
    O,
)

from analysis.core import progress
from analysis.core.atomic_files import write_json_atomic


def log(message: str) -> None:
    """One timestamped progress line, flushed so ``tail -f`` on the log shows it."""
    print(f"[{time.strftime('%H:%M:%S')}] {message}", flush=True)


# Fault injection for the tests of failure isolation and resume: JSON mapping a job id to
# {"override": {"dotted.key": value}} (parameters the script must reject),
# {"nan_after_drive_steps": n} (a NaN put into the vehicle's motion),
# {"stop_after_steps": n} (the job sends itself SIGTERM at its first safe point n or more
# DEM steps into each attempt, as a cluster's time limit would), or
# {"wait_after_steps": n} (at that safe point the job waits for a signal instead, so that
# the launcher's wall limit is what stops it).
TEST_FAULTS_ENV = "GSL_TEST_FAULTS"


# Seconds between progress lines (and progress-file writes); the tests shorten it.
PROGRESS_PERIOD_ENV = "GSL_PROGRESS_PERIOD"


# Where this job's progress file goes (beside its checkpoint), set by load_params.
_PROGRESS_FILE: dict[str, str] = {}


def write_progress(**record) -> None:
    """Replace the job's progress file (``analysis.core.progress``) with ``record`` and who wrote it."""
    if "path" not in _PROGRESS_FILE:
        return
    record.update(
        job=_PROGRESS_FILE["job"],
        updated_unix=time.time(),
        pid=os.getpid(),
        host=socket.gethostname(),
        slurm_job_id=os.environ.get("SLURM_JOB_ID"),
    )
    try:
        write_json_atomic(_PROGRESS_FILE["path"], record)
    except OSError as error:  # a full disk must not stop the simulation: the log still reports
        log(f"progress file not written: {error}")


# The YADE every test and recorded result ran on (Debian 12's package).
TESTED_YADE_VERSION = "2023.02a"


def untested_yade_warning(version: str) -> str | None:
    """The warning a job logs when it runs on a YADE other than the tested one (None on it)."""
    if version == TESTED_YADE_VERSION:
        return None
    return (
        f"WARNING: YADE {version}; this software is tested on YADE {TESTED_YADE_VERSION} only "
        "(contact laws, serialisation and PWaveTimeStep may differ: compare a run with a recorded one)"
    )


def load_params(argv: list[str]) -> dict:
    """The run's parameter file (JSON) named on the command line, with any injected test fault.

    Also points the job's progress file (:func:`write_progress`) beside its checkpoint.
    """
    if len(argv) != 2:
        sys.exit(f"usage: {argv[0]} PARAMS.json")
    with open(argv[1]) as handle:
        params = json.load(handle)
    warning = untested_yade_warning(str(yade.config.version))
    if warning:
        log(warning)
    checkpoint_path = params.get("checkpoint", {}).get("path")
    if checkpoint_path:
        _PROGRESS_FILE.update(
            path=os.path.join(os.path.dirname(checkpoint_path), progress.PROGRESS_FILE),
            job=str(params.get("job_id", "")),
        )
    fault = json.loads(os.environ.get(TEST_FAULTS_ENV) or "{}").get(params.get("job_id"))
    if fault:
        log(f"test fault injected ({TEST_FAULTS_ENV}): {fault}")
        for dotted, value in fault.get("override", {}).items():
            *parents, leaf = dotted.split(".")
            target = params
            for key in parents:
                target = target[key]
            target[leaf] = value
        params["test_fault"] = fault
    return params


def require_positive(params: dict, keys: list[str], prefix: str) -> None:
    """Exit naming the first of ``keys`` (dotted paths into ``params``) that is not a positive number."""
    for dotted in keys:
        value = params
        for key in dotted.split("."):
            value = value.get(key) if isinstance(value, dict) else None
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
            or value <= 0
        ):
            raise SystemExit(
                f"{prefix}: impossible parameter {dotted} = {value!r} (must be a positive number)"
            )


def save_scene_atomic(path: str) -> None:
    """``O.save`` to ``path`` atomically; the temporary name keeps the extension YADE keys on."""
    head, tail = os.path.split(path)
    tmp = os.path.join(head, f".tmp{os.getpid()}.{tail}")
    O.save(tmp)
    os.replace(tmp, path)


def spent(started: float, earlier: dict | None = None) -> dict[str, float]:
    """Wall and CPU seconds of a job so far: this attempt's (since ``started``) plus ``earlier`` attempts'."""
    earlier = earlier or {}
    return {
        "wall": earlier.get("wall", 0.0) + time.time() - started,
        "cpu": earlier.get("cpu", 0.0) + time.process_time(),
    }


def provenance(params: dict, started: float, earlier: dict | None = None) -> dict:
    """Provenance fields every output of a YADE script carries.

    ``earlier``: wall and CPU seconds spent by earlier attempts of a resumed job.
    """
    so_far = spent(started, earlier)
    return {
        "yade_version": str(yade.config.version),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "host": socket.gethostname(),
        "threads": int(os.environ.get("OMP_NUM_THREADS", "1")),
        "wall_time_s": so_far["wall"],
        "cpu_time_s": so_far["cpu"],
        "seed": params.get("seed"),  # a run's replicate number, a bed's packing seed
        "bed_seed": params.get("bed_seed", params.get("seed")),
        "config_hash": params.get("config_hash"),
        "git_revision": params.get("git_revision"),
    }


def resident_memory_mb() -> float:
    """This process's resident memory now, in MiB (Linux ``/proc``; NaN elsewhere).

    The current size, not the peak: a treadmill run that leaked would show it growing move by move.
    """
    try:
        with open("/proc/self/statm") as statm:
            pages = int(statm.read().split()[1])
    except (OSError, IndexError, ValueError):
        return math.nan
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


class Progress:
    """Logs simulated time, steps per second and estimated time left, every ``period`` wall seconds.

    Each line also replaces the job's progress file (:func:`write_progress`) with the same
    figures and what ``details()`` adds (the driving phase: turns and precision so far).
    ``start``: the phase's start in simulated time (kept in the checkpointed state, so a
    resumed phase counts from it); ``may_stop_early``: the phase can end before its
    maximum (early stop, settling), so the time left is an upper bound.
    """

    def __init__(
        self,
        label: str,
        total_time: float,
        start: float | None = None,
        period: float | None = None,
        may_stop_early: bool = False,
    ) -> None:
        if period is None:
            period = float(os.environ.get(PROGRESS_PERIOD_ENV) or 10.0)
        self.label, self.total_time, self.period = label, total_time, period
        self.may_stop_early = may_stop_early
        self.wall0, self.iter0, self.time0 = time.time(), O.iter, O.time
        # The phase's own start in simulated time (before a resume, if there was one), so that
        # a resumed phase reports how far it is, not how far this attempt is.
        self.start = O.time if start is None else start
        self.last = self.wall0

    def __call__(self, force: bool = False, extra: str = "", details=None) -> None:
        now = time.time()
        if not force and now - self.last < self.period:
            return
        self.last = now
        elapsed = now - self.wall0
        done = O.time - self.start
        rate = (O.iter - self.iter0) / elapsed if elapsed > 0 else 0.0
        # Time left at this attempt's own pace of simulated time over wall time.
        advanced = O.time - self.time0
        left = elapsed * (self.total_time - done) / advanced if advanced > 0 else math.nan
        log(
            f"{self.label}: t = {done:.4f} of {self.total_time:.4f} s "
            f"({100 * done / self.total_time:.0f} %), {rate:.0f} steps/s, about {left:.0f} s left"
            + (f", {extra}" if extra else "")
        )
        write_progress(
            phase=self.label,
            simulated_s=done,
            simulated_total_s=self.total_time,
            fraction=done / self.total_time,
            steps_per_s=rate,
            seconds_left=left,
            may_stop_early=self.may_stop_early,
            period_s=self.period,
            **(details() if details else {}),
        )
