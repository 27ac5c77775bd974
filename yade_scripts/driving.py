"""The driving phase of a vehicle run: a loop of samples and the observers that watch it.

In the spirit of MDAnalysis' ``AnalysisBase``: :func:`drive` steps the scene one sample
interval at a time, reads the vehicle (``sampling.py``) and hands each sample to its
observers in order. Each observer is told of the phase's start (``prepare``), of the steps
done before a sample is read (``before_sample``), of each sample (``after_sample``, which
ends the phase by returning why) and of the phase's end (``conclude``, which adds its part
to the run's summary). The production observers are here, in the order a run uses them
(:func:`production_observers`); what a study or a test adds (a fixed bed's join control,
injected faults) is in ``controls.py``.

Once an observer ends the phase, the observers after it do not see that sample: a run that
converged or reached the end of its bed is not checkpointed again.
Runs inside YADE (Debian python3, numpy, yade).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from yade import O

from analysis.core import run_summary
from analysis.core import series_files as series_io
from analysis.core.series_files import Series
from yade_scripts.fields_sampler import RunFields
from yade_scripts.job import Progress, log, resident_memory_mb, spent
from yade_scripts.sampling import Reading, read_vehicle, sample_row, step
from yade_scripts.scene import sphere_count
from yade_scripts.treadmill.joins import watch_join
from yade_scripts.treadmill.soil import Soil
from yade_scripts.treadmill.window import Window, follow


@dataclass
class DrivingRun:
    """What the observers of a driving phase share: the run, its scene's vehicle and its clock."""

    params: dict
    vehicle: object
    state: dict  # the run's resumable state (checkpointed at each safe point)
    series: Series  # the samples so far (checkpointed with the state)
    surface_at: Callable[[float], float]  # the bed's surface height at x, for sinkage
    t_start: float  # simulated time the drive started at
    iter_start: int
    t_drive: float  # the drive's maximum duration, s
    interval: int  # DEM steps between samples
    started: float  # this attempt's wall-clock start
    earlier: dict = field(default_factory=dict)  # what earlier attempts spent (wall, cpu, drive_wall)

    @property
    def omega(self) -> float:
        return self.params["vehicle"]["omega"]

    @property
    def gravity(self) -> float:
        return self.params["gravity"]


@dataclass(frozen=True)
class Sample:
    """One sample of the driving phase: its time since the drive started and the vehicle's reading."""

    time: float
    reading: Reading

    @property
    def x(self) -> float:
        return float(self.reading.position[0])

    @property
    def z(self) -> float:
        return float(self.reading.position[2])


class Observer:
    """A part of a run that watches its driving phase; each hook does nothing unless overridden."""

    def prepare(self, run: DrivingRun) -> None:
        """Before the first step of this attempt's driving."""

    def before_sample(self, run: DrivingRun) -> None:
        """After a sample interval's steps, before the vehicle is read."""

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        """After each sample; a reason (``converged``, ``end_of_bed``) ends the phase."""
        return None

    def conclude(self, run: DrivingRun, summary: dict) -> None:
        """After the phase: write what the observer kept and add its part to ``summary``."""


def drive(run: DrivingRun, observers: Sequence[Observer]) -> str:
    """Drive until an observer ends the phase or its maximum duration passes; returns why it ended."""
    for observer in observers:
        observer.prepare(run)
    while O.time - run.t_start < run.t_drive:
        step(run.vehicle, run.interval)
        for observer in observers:
            observer.before_sample(run)
        t = O.time - run.t_start
        reading = read_vehicle(
            run.vehicle, time=t, gravity=run.gravity, omega=run.omega, surface_at=run.surface_at
        )
        sample = Sample(t, reading)
        for observer in observers:
            reason = observer.after_sample(run, sample)
            if reason is not None:
                return reason
    return "duration"


def conclude(run: DrivingRun, observers: Sequence[Observer]) -> dict:
    """The run's summary as its observers conclude it, in their order."""
    summary: dict = {}
    for observer in observers:
        observer.conclude(run, summary)
    return summary


class Sampler(Observer):
    """The time series: a row of the declared quantities per sample, written at the end with the
    steady-state summary of its means (``analysis.core.run_summary``)."""

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        row = sample_row(sample.reading)
        if not all(math.isfinite(value) for value in row):
            raise SystemExit(f"run: non-finite sample at t = {sample.time:.4f} s: {row}")
        run.series.append(row)
        return None

    def conclude(self, run: DrivingRun, summary: dict) -> None:
        series = run.series.array()
        series_io.write_series(run.params["outputs"]["series"], series)
        summary.update(run_summary.summarize(series, run.params))


class FieldRecorder(Observer):
    """The fields under the vehicle (``fields_sampler.RunFields``), binned in the averaging window."""

    def __init__(self, recorder: RunFields | None) -> None:
        self.recorder = recorder  # None: fields off, an empty fields file written

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        if self.recorder is not None and self.recorder.due(len(run.series), sample.time):
            self.recorder.record(run.vehicle, sample.reading)
        return None

    def conclude(self, run: DrivingRun, summary: dict) -> None:
        path = run.params["outputs"]["fields"]
        if self.recorder is None:
            series_io.write_arrays(path, {"samples": np.array(0)})
        else:
            self.recorder.write(path)
        summary.update(
            field_samples=self.recorder.sums.samples if self.recorder is not None else 0,
            # CPU seconds this attempt spent binning fields: what the fields cost (a resumed
            # run's earlier attempts are not in it).
            fields_cpu_s=self.recorder.cpu_seconds if self.recorder is not None else 0.0,
        )


class EscapeGuard(Observer):
    """Stops the run with an error when the vehicle leaves the bed (below the floor, or far above)."""

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        ceiling = run.params["bed"]["depth"] + 10 * run.vehicle.reach
        if sample.z < 0 or sample.z > ceiling:
            raise SystemExit(f"run: vehicle left the bed (z = {sample.z:.4f} m at t = {sample.time:.4f} s)")
        return None


class TreadmillWindow(Observer):
    """A treadmill bed's window: its joins watched, and tiles moved ahead as the vehicle drives."""

    def __init__(self, window: Window | None, soil: Soil | None) -> None:
        self.window, self.soil = window, soil  # None: a fixed bed

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        window = self.window
        if window is None:
            return None
        bed = run.params["bed"]
        join = watch_join(window.joins, gravity=run.gravity, depth=bed["depth"])
        if join is not None:
            nearer = window.joins.behind_kinetic_ratios[-1]
            log(
                f"treadmill: released tile's kinetic energy after the join at most {join:.2g} of M g h"
                + (f" (the tile behind it: {nearer:.2g})" if nearer is not None else "")
            )
        if follow(window, self.soil, sample.x, run.state["start_x"]):
            # Where and when, and what the window holds: the benchmark's DEM steps per
            # second, sphere count, memory and body slots (ids ever given) against distance,
            # and CPU seconds (steps per CPU second move less with the machine's load).
            so_far = spent(run.started, run.earlier)
            window.moves.append(
                [
                    int(O.iter),
                    so_far["wall"],
                    sample.x,
                    sphere_count(),
                    resident_memory_mb(),
                    len(O.bodies),
                    so_far["cpu"],
                ]
            )
            log(
                f"treadmill: window moved to x = {window.x_rear:.3f} m "
                f"({window.shifts} tiles), {sphere_count()} spheres"
            )
        return None

    def conclude(self, run: DrivingRun, summary: dict) -> None:
        window = self.window
        joins = window.joins if window else None
        summary.update(
            treadmill_tiles_moved=window.shifts if window else 0,
            treadmill_moves=window.moves if window else [],
            # Each move's released tile: its largest kinetic energy over M g h after the join,
            # and the tile behind it's over the same samples (what the vehicle stirs there).
            treadmill_join_kinetic_ratios=joins.kinetic_ratios if joins else [],
            treadmill_join_behind_kinetic_ratios=joins.behind_kinetic_ratios if joins else [],
            # The laid tiles' contacts given their settled history, and those not found.
            treadmill_contacts_laid=window.contacts_laid if window else [0, 0],
            # Likewise the laid grains' contacts with the floor and walls, and those the
            # settled bed had no record of.
            treadmill_boundary_contacts_laid=window.boundary_contacts_laid if window else [0, 0, 0],
        )


class ProgressReport(Observer):
    """The log's progress lines and the progress file ``make status`` reads (``job.Progress``)."""

    def prepare(self, run: DrivingRun) -> None:
        rule = run.params["drive"]["early_stop"]
        self.progress = Progress("driving", run.t_drive, start=run.t_start, may_stop_early=rule["enabled"])

    def _details(self, run: DrivingRun) -> dict:
        # What make status shows of a driving run: turns done and the precision so far.
        return {
            "turns": run.omega * (O.time - run.t_start) / (2 * math.pi),
            "turns_max": run.omega * run.t_drive / (2 * math.pi),
            **run_summary.precision_so_far(run.series.array(), run.params["drive"]),
        }

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        power = sample.reading.drive_torque * run.omega
        self.progress(extra=f"x = {sample.x:.3f} m, P = {power:.3g} W", details=lambda: self._details(run))
        return None

    def conclude(self, run: DrivingRun, summary: dict) -> None:
        self.progress(force=True, details=lambda: self._details(run))


class EndOfBed(Observer):
    """Ends the phase where the vehicle reaches the end of a fixed bed's track (a treadmill has none)."""

    def __init__(self, stop_x: float) -> None:
        self.stop_x = stop_x

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        if sample.x < self.stop_x:
            return None
        log(f"driving: vehicle reached the end of the bed at t = {sample.time:.4f} s")
        return "end_of_bed"


class StopRule(Observer):
    """The early-stop rule: ends the phase once the means of power and velocity are known to the
    tolerance (``analysis.core.run_summary.is_converged``), checked every ``check_every_tau``."""

    def prepare(self, run: DrivingRun) -> None:
        drive_params = run.params["drive"]
        self.rule = drive_params["early_stop"]
        self.check_every = max(
            1, int(round(self.rule["check_every_tau"] / drive_params["sample_interval_tau"]))
        )

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        if not (self.rule["enabled"] and len(run.series) % self.check_every == 0):
            return None
        if not run_summary.is_converged(run.series.array(), run.params["drive"]):
            return None
        log(
            f"driving: mean power and velocity known to {self.rule['tolerance']:.0%}, t = {sample.time:.4f} s"
        )
        return "converged"

    def conclude(self, run: DrivingRun, summary: dict) -> None:
        summary.update(
            early_stop_tolerance=self.rule["tolerance"],
            early_stop_min_effective_samples=self.rule["min_effective_samples"],
            early_stop_enabled=bool(self.rule["enabled"]),
        )


class SafePoints(Observer):
    """The run's safe points: its time spent kept in its state, a checkpoint written when one is
    due (``checkpoint.Checkpointer``), then ``after_checkpoint()`` (a test's injected stop).

    Also called as a function between the lowering phase's blocks.
    """

    def __init__(self, checkpoint, state: dict, vehicle, started: float, after_checkpoint=None) -> None:
        self.checkpoint, self.state, self.vehicle = checkpoint, state, vehicle
        self.started, self.earlier = started, dict(state["spent"])
        self.after_checkpoint = after_checkpoint or (lambda: None)
        self.drive_wall_start = time.time()

    def driving_started(self) -> None:
        """The drive's wall clock starts now (after the lowering phase)."""
        self.drive_wall_start = time.time()

    def drive_wall(self) -> float:
        """Wall seconds spent driving, over every attempt."""
        return self.earlier["drive_wall"] + time.time() - self.drive_wall_start

    def __call__(self) -> None:
        driving = self.state["phase"] == "driving"
        self.state["spent"] = {
            **spent(self.started, self.earlier),
            "drive_wall": self.drive_wall() if driving else self.earlier["drive_wall"],
        }
        if self.checkpoint.safe_point(self.state):
            self.vehicle.rebind()
            self.after_checkpoint()

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        self()
        return None


def production_observers(
    run: DrivingRun,
    *,
    fields: RunFields | None,
    window: Window | None,
    soil: Soil | None,
    safe_points: SafePoints,
    controls: Sequence[Observer] = (),
) -> list[Observer]:
    """A run's observers in their order: what records, then what watches, then what may stop it,
    the safe point last. ``controls`` (a study's or a test's) watch after the treadmill."""
    stop_x = math.inf if window is not None else run.params["track"]["stop_x"]
    return [
        Sampler(),
        FieldRecorder(fields),
        EscapeGuard(),
        TreadmillWindow(window, soil),
        *controls,
        ProgressReport(),
        EndOfBed(stop_x),
        StopRule(),
        safe_points,
    ]
