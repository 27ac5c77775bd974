"""Checkpoints of a YADE job: resumable after a kill, and the same trajectory whether or not it was.

A reloaded YADE scene does not continue bit for bit like the one that was
saved: ``O.save`` keeps only the real interactions (the collider's potential
ones are rebuilt after the load, in another order) and no bounds, so contact
forces are summed in another order and a chaotic granular flow soon departs
in the last digits. Therefore every job passes its scene through YADE's own
serialisation (``O.saveTmp``/``O.loadTmp``) at *safe points*, every fixed
number of DEM steps, whether or not it writes a checkpoint there. The
trajectory then depends on the safe-point interval only (a physics
parameter of the run), never on when checkpoints were written or whether
the job was killed and resumed.

At a safe point the job's own state (its phase and loop variables) goes into
``O.tags`` as JSON, so the scene file holds it. A run's samples do not: held
there, they would be written as JSON into the scene and copied through its
in-memory round trip at every safe point, and the job's memory would grow with
the distance driven. They live in an :class:`analysis.core.series_files.Series` (a numpy buffer) that is
written beside the checkpoint file (``<checkpoint>.series.npy``) just before it,
while the state records how many rows the safe point had; a resumed job keeps
those rows of the file and drops any written after its safe point. Once
``minutes`` of wall time have passed since the last checkpoint the scene is
written to the checkpoint file atomically. A run's field sums
(``analysis.core.field_sums.SteadyFields``) go the same way: copied at each safe point
(the state records how many field samples they hold) and written beside the
checkpoint (``<checkpoint>.fields.npz``) from that copy. A checkpoint is used only when its
key (a hash of the job's parameters and inputs) matches the job's.

A job told to stop (SIGTERM: a cluster's time limit, ``max_wall_minutes``;
SIGINT: Ctrl-C) writes the scene of its last safe point, still in memory, as
its checkpoint and exits: it loses at most one safe-point interval, not the
minutes since the last checkpoint file. Only a safe point's scene may be
written, since a scene saved anywhere else would resume on another
trajectory.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import signal
import time

import yade
from yade import O

from analysis.core import quantities
from analysis.core.series_files import Series, read_arrays, write_arrays
from yade_scripts.job import log, save_scene_atomic

KEY_TAG, STATE_TAG = "gsl_checkpoint_key", "gsl_state"
# The YADE version that wrote a checkpoint: another version's scene would not continue its
# trajectory (nor, perhaps, load), so such a checkpoint is refused, not silently replaced.
VERSION_TAG = "gsl_yade_version"
# The state's record of how many rows of the series its safe point had.
SERIES_ROWS = "series_rows"
# ... and how many field samples its field sums held.
FIELD_SAMPLES = "field_samples"
# Parameters that do not change what the job computes.
NOT_IN_KEY = ("outputs", "git_revision", "checkpoint", "config_hash", "campaign_config", "test_fault")


def job_key(params: dict) -> str:
    """Hash of everything that determines the job's trajectory and state: parameters, inputs, YADE."""
    parts = {k: v for k, v in params.items() if k not in NOT_IN_KEY}
    parts["yade_version"] = str(yade.config.version)
    # The layout of the samples a run's state holds: a checkpoint written with other columns
    # would be resumed with rows of two layouts.
    parts["series_columns"] = list(quantities.SERIES_NAMES)
    # Where the samples are kept: a checkpoint of a layout that held them in its state (not
    # in the side file) would resume with its earlier samples silently dropped.
    parts["series_storage"] = "side-file"
    # A treadmill's tiles: cut from a bed settled over the window, read from the bed file
    # (a checkpoint of the layout whose state held one tile's pattern, copied, is not used),
    # the window's state a record of treadmill.window.Window (a checkpoint whose state held
    # it as a loose dict of other keys is not used either).
    parts["treadmill_layout"] = "window-cut-record"
    meta = params.get("inputs", {}).get("meta")
    if meta:
        with open(meta, "rb") as handle:
            parts["input_meta_sha256"] = hashlib.sha256(handle.read()).hexdigest()
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()


def _as_record(value):
    """A dataclass in the job's state (a treadmill's window) as its record, for JSON; the job
    rebuilds it from the record on a resume (``Window.from_record``)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    raise TypeError(f"{type(value).__name__} in a job's state is not JSON")


def refuse_other_version(path: str, written_by: str | None) -> None:
    """Exit naming both versions when the checkpoint at ``path`` was written by another YADE.

    ``written_by``: the version the checkpoint records (None: it records none, as those
    written before versions were recorded; their key, which hashes the version, decides).
    """
    running = str(yade.config.version)
    if written_by is not None and written_by != running:
        raise SystemExit(
            f"checkpoint {path} was written by YADE {written_by}, and this is YADE {running}: "
            f"resume it with YADE {written_by}, or delete it to run the job again from the start"
        )


class Checkpointer:
    """Safe points and checkpoints of one job (see the module docstring).

    ``settings``: ``path`` of the checkpoint file, ``minutes`` of wall time
    between checkpoints (0 writes one at every safe point), ``keep`` it after
    the job's outputs are written; ``safe_point_steps``: DEM steps between safe
    points.
    """

    def __init__(self, params: dict, safe_point_steps: int) -> None:
        settings = params.get("checkpoint") or {}
        self.path = settings.get("path")
        self.period = 60.0 * float(settings.get("minutes", 5.0))
        self.keep = bool(settings.get("keep", False))
        self.every = int(safe_point_steps)
        self.key = job_key(params)
        self.last_iter = O.iter
        self.last_write = time.time()
        self.written = 0
        self.holds_safe_point = False  # whether O's temporary scene is a safe point of this attempt
        # The run's samples, saved beside the checkpoint (set by the job once it samples).
        self.series: Series | None = None
        self.series_path = f"{self.path}.series.npy" if self.path else None
        # The run's field sums (set by the job once it bins fields), their copy at the last
        # safe point, and on resume the arrays the checkpoint held.
        self.fields = None
        self.fields_at_safe_point: dict | None = None
        self.resumed_fields: dict | None = None
        self.fields_path = f"{self.path}.fields.npz" if self.path else None
        for stop_signal in (signal.SIGTERM, signal.SIGINT):
            signal.signal(stop_signal, self._stop)

    def _stop(self, signum: int, _frame) -> None:
        """Signal handler: write the last safe point's scene as the checkpoint, then exit."""
        for stop_signal in (signal.SIGTERM, signal.SIGINT):  # one stop at a time
            signal.signal(stop_signal, signal.SIG_IGN)
        name = signal.Signals(signum).name
        if self.path and self.holds_safe_point:
            O.loadTmp("safe_point")
            self._write()
            log(f"{name}: wrote the last safe point (iteration {O.iter}) to {self.path}; stopping")
        else:
            log(f"{name}: no safe point since this attempt started, nothing new to save; stopping")
        raise SystemExit(128 + signum)

    def resume(self) -> dict | None:
        """Load the matching checkpoint into ``O`` and return the job state it holds, or None.

        A checkpoint of other parameters (or unreadable) is reported and removed;
        the caller then builds its scene from scratch.
        """
        if not self.path or not os.path.exists(self.path):
            return None
        try:
            O.load(self.path)
            key, state = O.tags[KEY_TAG], O.tags[STATE_TAG]
        except Exception as error:  # a YADE load error is a plain RuntimeError/KeyError
            log(f"checkpoint {self.path} unreadable ({error}): starting over")
            self.discard()
            return None
        # O.tags is no dict: `in` on it iterates by index and fails.
        written_by = O.tags[VERSION_TAG] if O.tags.has_key(VERSION_TAG) else None
        refuse_other_version(self.path, written_by)
        if key != self.key:
            log(f"checkpoint {self.path} belongs to other parameters or inputs: starting over")
            self.discard()
            return None
        self.last_iter = O.iter
        loaded = json.loads(state)
        if loaded.get(SERIES_ROWS) is not None:
            try:
                self.series = Series.load(self.series_path, loaded[SERIES_ROWS], len(quantities.SERIES_NAMES))
            except (OSError, ValueError) as error:
                log(f"checkpoint {self.path}: its samples are unreadable ({error}): starting over")
                self.discard()
                return None
        if loaded.get(FIELD_SAMPLES) is not None:
            try:
                arrays = read_arrays(self.fields_path)
                if int(arrays["samples"]) != loaded[FIELD_SAMPLES]:
                    held, wanted = int(arrays["samples"]), loaded[FIELD_SAMPLES]
                    raise ValueError(f"{held} field samples, the state {wanted}")
            except (OSError, KeyError, ValueError) as error:
                log(f"checkpoint {self.path}: its field sums do not fit ({error}): starting over")
                self.discard()
                return None
            self.resumed_fields = self.fields_at_safe_point = arrays
        log(f"resumed from checkpoint {self.path} at iteration {O.iter}, t = {O.time:.6g} s")
        return loaded

    def safe_point(self, state: dict) -> bool:
        """At a safe point (``safe_point_steps`` steps since the last one), round-trip the scene.

        Returns True when the scene was reloaded: the caller's body handles
        are then stale (``vehicle.rebind()``). The series' row count goes into
        ``state`` (:data:`SERIES_ROWS`).
        """
        if O.iter - self.last_iter < self.every:
            return False
        self.last_iter = O.iter
        if self.series is not None:
            state[SERIES_ROWS] = len(self.series)
        if self.fields is not None:
            state[FIELD_SAMPLES] = self.fields.samples
            self.fields_at_safe_point = {k: v.copy() for k, v in self.fields.arrays().items()}
        O.tags[KEY_TAG] = self.key
        O.tags[STATE_TAG] = json.dumps(state, default=_as_record)
        O.tags[VERSION_TAG] = str(yade.config.version)
        O.saveTmp("safe_point")
        self.holds_safe_point = True
        O.loadTmp("safe_point")
        if self.path and time.time() - self.last_write >= self.period:
            self._write()
            self.last_write = time.time()
            self.written += 1
        return True

    def _write(self) -> None:
        """Write the series and field sums, then the scene: side files never hold less than its state."""
        if self.series is not None:
            self.series.save(self.series_path)
        if self.fields_at_safe_point is not None:
            write_arrays(self.fields_path, self.fields_at_safe_point)
        save_scene_atomic(self.path)

    def discard(self) -> None:
        """Remove the checkpoint file and its samples (no error if there are none)."""
        for path in (self.path, self.series_path, self.fields_path):
            if path and os.path.exists(path):
                os.remove(path)

    def finish(self) -> None:
        """The job's outputs are written: remove the checkpoint unless it is to be kept."""
        if not self.keep:
            self.discard()
