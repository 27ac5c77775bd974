"""A job's own progress file, ``progress.json`` beside its checkpoint: what ``make status`` reads.

Standard library only: the YADE jobs write it (``yade_scripts.job.Progress``,
atomically, at every progress line of their log) and the status command reads it.
It holds the phase (``settling``, ``lowering``, ``driving``, ...), the simulated time
done of the phase's maximum, the job's own throughput and the time left at it, the
host, process and SLURM job id, and in the driving phase the turns done of the
maximum and the relative standard errors of the compared means so far.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

PROGRESS_FILE = "progress.json"

# A job whose file is older than this many of its own reporting periods, and than
# STALE_SECONDS (a bed's settling chunk or a checkpoint write can take minutes between two
# progress lines), has stopped reporting: killed, or its machine is down, whatever
# Snakemake's bookkeeping says.
STALE_PERIODS = 6
STALE_SECONDS = 600.0


def read(folder: str | Path) -> dict | None:
    """The progress record in ``folder``, or None (none written yet, or unreadable mid-copy)."""
    try:
        return json.loads((Path(folder) / PROGRESS_FILE).read_text())
    except (OSError, ValueError):
        return None


def is_stale(record: dict, now: float | None = None) -> bool:
    """Whether the job stopped writing ``record`` (older than both stale limits above)."""
    now = time.time() if now is None else now
    limit = max(STALE_PERIODS * float(record.get("period_s", 10)), STALE_SECONDS)
    return now - float(record.get("updated_unix", 0.0)) > limit


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = max(0.0, seconds)
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def describe(record: dict, now: float | None = None) -> str:
    """One line of a running job's progress: phase, how far, precision so far, time left."""
    now = time.time() if now is None else now
    parts = [str(record.get("phase", "?"))]
    fraction = record.get("fraction")
    if record.get("turns_max"):
        parts.append(f"{record['turns']:.2f} of {record['turns_max']:.2f} turns")
    elif fraction is not None:
        parts.append(f"{100 * fraction:.0f} %")
    precision = [
        f"{symbol} {100 * record[key]:.1f} %"
        for key, symbol in (("power_relative_se", "P"), ("velocity_relative_se", "V"))
        if isinstance(record.get(key), int | float) and math.isfinite(record[key])
    ]
    if precision:
        parts.append("rel. SE " + ", ".join(precision))
    left = float(record.get("seconds_left", math.nan))
    parts.append(
        f"at most {_duration(left)} left" if record.get("may_stop_early") else f"{_duration(left)} left"
    )
    age = now - float(record.get("updated_unix", now))
    if is_stale(record, now):
        parts.append(f"NO PROGRESS for {_duration(age)} (killed?)")
    if record.get("slurm_job_id"):
        parts.append(f"SLURM job {record['slurm_job_id']}")
    return ", ".join(parts)
