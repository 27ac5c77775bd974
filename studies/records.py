"""Finished benchmark runs kept in the repository, so that a benchmark outlives its machine.

A long study (``make bed-modes`` on 2-turn windows: hours a run) outlives the machine it ran
on: its ``studies/out-*`` folders (beds, checkpoints, tens of MB a run) are not kept. What its
tables are made of is: a run's ``summary.json``, its bed's ``bed.json``, its
``run.params.json``, and what the study computed from its time series (``series.json``:
the study's ``derived`` figures, and the series' row count and SHA-256). Each finished run is
copied into ``studies/records/<out folder>/<mode>/seed<n>/`` and committed; a run whose record
is there is restored from it instead of being run again, and the report reads restored runs
like any other. The series itself (half a megabyte a run, gzipped) is not kept, so the
repository does not grow with every record: rerunning the run gives it back (the runs are
deterministic on one YADE build), and its digest tells whether it is the recorded one.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

from analysis.campaign import converged_ranges, failures

ROOT = Path(__file__).resolve().parents[1]
RECORDS = converged_ranges.RECORDS  # one place: the analysis reads the studies' ranges there
# The files a study's tables read of a finished run, and what it derived from the series.
KEPT = ("bed.json", "run.params.json", "summary.json")
SERIES = "timeseries.csv"
SERIES_RECORD = "series.json"


def record_folder(out: Path, folder: Path, records: Path = RECORDS) -> Path:
    """Where the run in ``folder`` (somewhere under the benchmark's ``out``) is recorded."""
    return records / out.name / folder.relative_to(out)


def keep(folder: Path, record: Path, derived: dict | None = None) -> None:
    """Copy a finished run's files into ``record`` (the summary last: a record is whole once it has one).

    ``derived``: what the study computed from the run's series (kept in ``series.json``
    beside the series' digest: the series itself is not kept).
    """
    keep_files({name: folder / name for name in (*KEPT, SERIES)}, record, derived)


def keep_files(files: dict[str, Path], record: Path, derived: dict | None = None) -> None:
    """:func:`keep` of files from anywhere: ``files`` maps a record's file names (``KEPT``,
    ``SERIES``) to where they are; missing ones but the summary are left out."""
    if not files["summary.json"].exists():
        raise FileNotFoundError(f"{files['summary.json']}: no summary, the run is not finished")
    record.mkdir(parents=True, exist_ok=True)
    if SERIES in files and files[SERIES].exists():
        data = files[SERIES].read_bytes()
        series = {
            "file": SERIES,
            "rows": max(data.count(b"\n") - 1, 0),  # a header line, then a row a line
            "sha256": hashlib.sha256(data).hexdigest(),
            "derived": derived or {},
        }
        (record / SERIES_RECORD).write_text(json.dumps(series, indent=1, sort_keys=True) + "\n")
    for name in sorted(KEPT, key=lambda name: name == "summary.json"):
        if name in files and files[name].exists():
            shutil.copyfile(files[name], record / name)


def derived(folder: Path) -> dict:
    """What a study derived from the series of the run in ``folder`` (a restored record's), or {}."""
    path = folder / SERIES_RECORD
    return json.loads(path.read_text())["derived"] if path.exists() else {}


# A run's parameters that name where, by which revision and from which campaign file it ran, not what it ran.
WHERE_KEYS = frozenset(
    {"inputs", "outputs", "job_id", "checkpoint", "git_revision", "config_hash", "campaign_config"}
)


def whole(record: Path) -> bool:
    """Whether ``record`` holds a finished, successful run: every kept file, and a summary that
    is not a failure record."""
    if not all((record / name).exists() for name in KEPT):
        return False
    return not failures.is_failed(json.loads((record / "summary.json").read_text()))


def stale_keys(record: Path, run: dict, params_file: str = "run.params.json") -> list[str]:
    """The parameters in which ``record``'s run differs from ``run`` (where each ran aside).

    ``params_file``: the name its parameters have there (a campaign's run folder: ``params.json``).
    """
    recorded = json.loads((record / params_file).read_text())
    wanted = json.loads(json.dumps(run))
    keys = (set(recorded) | set(wanted)) - WHERE_KEYS
    return sorted(key for key in keys if recorded.get(key) != wanted.get(key))


def check_finished(folder: Path, run: dict) -> None:
    """Refuse (naming the keys) a run finished in ``folder`` with other parameters than ``run``.

    A benchmark's folder can hold a run from before one of its parameters existed (a fixed
    bed's ``join_control``, say): taken as done, its table would lack that parameter's rows
    without saying so. Delete the folder's summary to rerun it.
    """
    if not (folder / "summary.json").exists() or not (folder / "run.params.json").exists():
        return
    stale = stale_keys(folder, run)
    if stale:
        raise ValueError(
            f"{folder}: finished with other run parameters ({', '.join(stale)}); "
            "delete its summary.json to rerun"
        )


def restore(record: Path, folder: Path, run: dict) -> bool:
    """Put a recorded run's files back into ``folder`` if it has no summary; whether it did.

    Refuses (naming the keys) a record whose run had other parameters than ``run``: it
    holds another benchmark's result. Delete it to run this one.
    """
    if (folder / "summary.json").exists() or not (record / "summary.json").exists():
        return False
    stale = stale_keys(record, run)
    if stale:
        raise ValueError(
            f"{record}: recorded with other run parameters ({', '.join(stale)}); delete it to rerun"
        )
    folder.mkdir(parents=True, exist_ok=True)
    if (record / SERIES_RECORD).exists():
        shutil.copyfile(record / SERIES_RECORD, folder / SERIES_RECORD)
    for name in sorted(KEPT, key=lambda name: name == "summary.json"):
        if (record / name).exists():
            shutil.copyfile(record / name, folder / name)
    return True
