"""Failed runs and beds: isolated, named in the datasets and the report, and retried alone."""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest
import xarray as xr

from tests.helpers import (
    TINY_CONFIG,
    copy_beds,
    module,
    snakemake,
    write_config,
    yade_available,
)

pytestmark = pytest.mark.skipif(not yade_available(), reason="YADE not installed")


def test_failing_runs_are_isolated_named_in_the_report_and_retried_alone(tmp_path, tiny_campaign):
    config_dict = copy.deepcopy(TINY_CONFIG)
    config_dict["rpm"] = [30, 45]
    config = write_config(tmp_path / "tiny.yaml", config_dict)
    copy_beds(tiny_campaign[2], tmp_path)
    results = tmp_path / "results" / "tiny"
    faults = {
        "setheavy_speed1_seed1": {"override": {"vehicle.mass": -1.0}},  # rejected at start
        "setheavy_speed2_seed1": {"nan_after_drive_steps": 200},  # blows up while driving
    }
    first = snakemake(tmp_path, config, "--keep-going", env={"GSL_TEST_FAULTS": json.dumps(faults)})
    assert first.returncode == 0, first.stderr[-4000:]
    with xr.open_dataset(results / "summary.nc") as ds:
        completed = {
            str(r): int(c)
            for r, c in zip(ds["run_id"].values.ravel(), ds["completed"].values.ravel(), strict=True)
        }
        reasons = {
            str(r): str(w)
            for r, w in zip(ds["run_id"].values.ravel(), ds["failure_reason"].values.ravel(), strict=True)
        }
        assert np.all(np.isfinite(ds["power_mean"].sel(set="1").values))
    assert completed == {
        "set1_speed1_seed1": 1,
        "set1_speed2_seed1": 1,
        "setheavy_speed1_seed1": 0,
        "setheavy_speed2_seed1": 0,
    }
    assert "impossible parameter vehicle.mass = -1.0" in reasons["setheavy_speed1_seed1"]
    assert "non-finite sample" in reasons["setheavy_speed2_seed1"]
    report = (results / "report" / "index.html").read_text()
    for run_id in faults:
        assert run_id in report and reasons[run_id] in report
    assert "non-finite sample" in (results / "logs" / "runs" / "setheavy_speed2_seed1.log").read_text()
    status = module("workflows.status", "--configfile", str(config), "--workdir", str(tmp_path), "--final")
    assert status.returncode == 1 and "failed: 2" in status.stdout and "impossible parameter" in status.stdout

    kept = {r: (results / "runs" / r / "summary.json").stat().st_mtime_ns for r in completed if completed[r]}
    retry = module("workflows.retry_failed", "--configfile", str(config), "--workdir", str(tmp_path))
    assert retry.returncode == 0 and "Retrying 2 run(s)" in retry.stdout
    second = snakemake(tmp_path, config, "--keep-going")  # the faults are gone: both retries succeed
    assert second.returncode == 0, second.stderr[-4000:]
    for run_id, mtime in kept.items():
        assert (results / "runs" / run_id / "summary.json").stat().st_mtime_ns == mtime, f"{run_id} re-ran"
    moved = json.loads((results / "runs" / "setheavy_speed1_seed1" / "failed-1.json").read_text())
    assert "impossible parameter" in moved["reason"]
    with xr.open_dataset(results / "summary.nc") as ds:
        assert int(ds["completed"].sum()) == 4 and ds.attrs["failed_runs"] == "none"
    final = module("workflows.status", "--configfile", str(config), "--workdir", str(tmp_path), "--final")
    assert final.returncode == 0 and final.stdout == "", "complete: --final says nothing"
    status = module("workflows.status", "--configfile", str(config), "--workdir", str(tmp_path))
    assert status.returncode == 0 and "done: 4" in status.stdout


def test_a_failed_bed_fails_its_runs_with_its_reason_and_is_retried(tmp_path):
    config = write_config(tmp_path / "tiny.yaml", copy.deepcopy(TINY_CONFIG))
    results = tmp_path / "results" / "tiny"
    faults = {"g9.81_seed1": {"override": {"bed.depth": -1.0}}}
    first = snakemake(tmp_path, config, "--keep-going", env={"GSL_TEST_FAULTS": json.dumps(faults)})
    assert first.returncode == 0, first.stderr[-4000:]
    reason = "bed g9.81_seed1 failed: bed: impossible parameter bed.depth = -1.0 (must be a positive number)"
    for run_id in ("set1_speed1_seed1", "setheavy_speed1_seed1"):
        record = json.loads((results / "runs" / run_id / "summary.json").read_text())
        assert record["status"] == "failed" and record["reason"] == reason
    with xr.open_dataset(results / "summary.nc") as ds:
        assert int(ds["completed"].sum()) == 0
    assert reason in (results / "report" / "index.html").read_text()
    status = module("workflows.status", "--configfile", str(config), "--workdir", str(tmp_path), "--final")
    assert status.returncode == 1 and "failed: 2" in status.stdout

    retry = module("workflows.retry_failed", "--configfile", str(config), "--workdir", str(tmp_path))
    assert retry.returncode == 0 and "Retrying bed g9.81_seed1" in retry.stdout
    assert (results / "beds" / "g9.81_seed1" / "failed-1.json").exists()
    planned = snakemake(tmp_path, config, "--dry-run", "--quiet", "rules")
    assert planned.returncode == 0, planned.stderr[-2000:]
    jobs = dict(re.findall(r"^(\w+)\s+(\d+)$", planned.stdout, flags=re.MULTILINE))
    assert jobs.get("settle_bed") == "1" and jobs.get("vehicle_run") == "2"
