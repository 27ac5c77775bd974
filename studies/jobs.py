"""One run of a benchmark's campaign, straight through the YADE launcher (no Snakemake).

The benchmarks that need one run per case (``make bed-modes``, ``make bench-treadmill``)
settle its bed and drive it in a folder of their own; a finished step is not run
again and an interrupted one resumes from its checkpoint.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from analysis.campaign.expand import Campaign, expand, run_outputs
from studies import records
from workflows.yade_launch import run_yade


def job(
    config: dict,
    run_id: str,
    where: Path,
    label: str,
    record: Path | None = None,
    extra: dict | None = None,
    derive: Callable[[Path], dict] | None = None,
) -> dict:
    """Settle the bed of ``config``'s run ``run_id`` and drive it in ``where``; returns its summary.

    With a ``record`` folder (:mod:`studies.records`), a run recorded there is restored
    instead of run, and a finished run is recorded. ``extra``: parameters the benchmark adds
    to the run's (:func:`job_run`); ``derive(where)``: what the study computes from the finished
    run's series, kept in its record (the series is not). A run finished in ``where`` with other parameters is
    refused, naming them (:func:`studies.records.check_finished`), rather than taken as this one.
    """
    campaign = expand(config)
    run = job_run(campaign, run_id, extra)
    where.mkdir(parents=True, exist_ok=True)
    if record is not None:
        records.restore(record, where, run)
    records.check_finished(where, run)
    bed = {"bed": str(where / "bed.yade.gz"), "meta": str(where / "bed.json")}
    if not Path(bed["meta"]).exists():
        _yade("settle_bed.py", {**campaign.beds[run["bed_id"]], "outputs": bed}, where / "bed", label)
    outputs = run_outputs(where)
    if not Path(outputs["summary"]).exists():
        _yade("run_vehicle.py", {**run, "inputs": bed, "outputs": outputs}, where / "run", label)
    if record is not None and not (record / "summary.json").exists():
        records.keep(where, record, derive(where) if derive and (where / records.SERIES).exists() else None)
    return json.loads(Path(outputs["summary"]).read_text())


def job_run(campaign: Campaign, run_id: str, extra: dict | None = None) -> dict:
    """The parameters of ``campaign``'s run ``run_id`` with the benchmark's ``extra`` ones (where
    it runs aside): what a job runs and a record of it is checked against."""
    return {**campaign.runs[run_id], **(extra or {})}


def _yade(script: str, params: dict, stem: Path, label: str) -> None:
    params = {
        **params,
        "job_id": f"{label}-{stem.name}",
        "checkpoint": {"path": f"{stem}.checkpoint.yade.gz", "minutes": 10, "keep": 1},
    }
    path = Path(f"{stem}.params.json")
    path.write_text(json.dumps(params, indent=2))
    run_yade(script, path, threads=1, log_path=Path(f"{stem}.log"))
