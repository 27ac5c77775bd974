"""Campaigns that survive kills: checkpoints, resume, and results equal to an uninterrupted campaign."""

from __future__ import annotations

import copy
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import xarray as xr

from analysis.campaign import config as config_module
from tests.helpers import (
    PROCESS_VARIABLES,
    ROOT,
    SNAKEMAKE,
    TINY_CONFIG,
    UNEXPLAINED_LAST_BIT,
    copy_beds,
    module,
    snakemake,
    write_config,
    yade_available,
)

pytestmark = pytest.mark.skipif(not yade_available(), reason="YADE not installed")


def processes_under(path: Path) -> list[psutil.Process]:
    """Every process whose command line names something under ``path`` (Snakemake jobs, YADE)."""
    found = []
    for proc in psutil.process_iter(["pid", "cmdline"]):
        try:
            if any(str(path) in part for part in proc.info["cmdline"] or []):
                found.append(proc)
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
    return found


def wait_for(condition, timeout: float, what: str) -> None:
    deadline = time.time() + timeout
    while not condition():
        if time.time() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def test_a_campaign_killed_mid_run_resumes_from_its_checkpoint_and_matches(tmp_path, tiny_campaign):
    config_dict = copy.deepcopy(TINY_CONFIG)
    config_dict["simulation"]["checkpoint"] = {"minutes": 0}  # write one at every safe point
    config = write_config(tmp_path / "tiny.yaml", config_dict)
    copy_beds(tiny_campaign[2], tmp_path)  # a bed killed and resumed: the wall-limit test
    runs = tmp_path / "results" / "tiny" / "runs"
    # One core: the runs go one after another, so one can be finished while the next is in flight.
    campaign = subprocess.Popen(
        [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path), "--configfile", str(config)]
        + ["--cores", "1", "--rerun-incomplete", "--keep-going"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )

    def one_finished_one_checkpointed() -> bool:
        finished = {p.parent.name for p in runs.glob("*/summary.json")}
        checkpointed = {p.parent.name for p in runs.glob("*/checkpoint.yade.gz")} - finished
        return bool(finished) and bool(checkpointed)

    try:
        wait_for(one_finished_one_checkpointed, 600, "a finished run and a checkpointed one")
    finally:
        os.killpg(campaign.pid, signal.SIGKILL)
        for proc in processes_under(tmp_path):
            proc.kill()
        campaign.wait()
    assert not processes_under(tmp_path)
    finished = {p.parent.name: (p.stat().st_mtime_ns, p.read_text()) for p in runs.glob("*/summary.json")}
    (interrupted,) = {p.parent.name for p in runs.glob("*/checkpoint.yade.gz")} - set(finished)
    assert (tmp_path / ".snakemake" / "locks").exists() and any((tmp_path / ".snakemake" / "locks").iterdir())

    # What `make campaign` does: clear the stale lock with a message, then resume.
    unlock = module("workflows.unlock", "--configfile", str(config), "--workdir", str(tmp_path))
    assert unlock.returncode == 0, unlock.stderr
    assert "interrupted" in unlock.stdout
    again = snakemake(tmp_path, config, "--rerun-incomplete", "--keep-going")
    assert again.returncode == 0, again.stderr[-4000:]

    for run_id, (mtime, text) in finished.items():  # finished runs were not re-run
        summary = runs / run_id / "summary.json"
        assert summary.stat().st_mtime_ns == mtime and summary.read_text() == text
    resumed = json.loads((runs / interrupted / "summary.json").read_text())
    assert resumed["resumes"] and resumed["resumes"][0]["iteration"] > 0
    log = (tmp_path / "results" / "tiny" / "logs" / "runs" / f"{interrupted}.log").read_text()
    assert "resumed from checkpoint" in log
    assert not list(runs.glob("*/checkpoint*")), "checkpoints are removed once a run's outputs are written"

    # Equal to the uninterrupted campaign, to the last digit.
    with (
        xr.open_dataset(tmp_path / "results" / "tiny" / "summary.nc") as killed,
        xr.open_dataset(tiny_campaign[2] / "summary.nc") as uninterrupted,
    ):
        assert set(killed.data_vars) == set(uninterrupted.data_vars)
        for name in set(killed.data_vars) - PROCESS_VARIABLES:
            np.testing.assert_array_equal(killed[name].values, uninterrupted[name].values, err_msg=name)


def campaign_rounds(config: Path, workdir: Path, faults: dict, most: int) -> int:
    """What `make campaign` does, repeated until the campaign is complete; returns the rounds it took."""
    env = {"GSL_TEST_FAULTS": json.dumps(faults)}
    for rounds in range(1, most + 1):
        module("workflows.retry_failed", "--configfile", str(config), "--workdir", str(workdir))
        snakemake(workdir, config, "--keep-going", "--rerun-incomplete", env=env)
        status = module("workflows.status", "--configfile", str(config), "--workdir", str(workdir), "--final")
        if status.returncode == 0:
            return rounds
    raise AssertionError(f"not complete after {most} rounds: {status.stdout}")


def assert_equal_to_uninterrupted(results: Path, uninterrupted: Path) -> None:
    with (
        xr.open_dataset(results / "summary.nc") as resumed,
        xr.open_dataset(uninterrupted / "summary.nc") as reference,
    ):
        assert set(resumed.data_vars) == set(reference.data_vars)
        for name in set(resumed.data_vars) - PROCESS_VARIABLES:
            np.testing.assert_array_equal(resumed[name].values, reference[name].values, err_msg=name)
    # The field sums a resumed run continued from its checkpoint: the same to the last bit.
    with (
        xr.open_dataset(results / "fields.nc") as resumed,
        xr.open_dataset(uninterrupted / "fields.nc") as reference,
    ):
        assert int(reference["field_samples"].min()) > 0
        for name in reference.data_vars:
            tolerance = 1e-12 if name in UNEXPLAINED_LAST_BIT else 0.0
            np.testing.assert_allclose(
                resumed[name].values, reference[name].values, rtol=tolerance, atol=0, err_msg=name
            )


def earlier_attempts(job_dir: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(job_dir.glob("failed-*.json"))]


def test_jobs_stopped_by_sigterm_resume_until_the_campaign_completes(tmp_path, tiny_campaign):
    """What a cluster's time limit does to a job: each retry continues from the checkpoint it saved.

    Every attempt of the bed is stopped at its first safe point 60 % of the bed's DEM steps in
    (as the uninterrupted campaign settled it), every attempt of a run at half its steps (an
    injected SIGTERM, through the same handler as a real one), so the stops fall on the same
    steps on any machine: the bed and each run are stopped once, then resume and complete.
    No checkpoint file is due (every 60 minutes): each one is the job's own last safe point,
    written when it was told to stop.
    """
    config_dict = copy.deepcopy(TINY_CONFIG)
    config_dict["simulation"]["checkpoint"] = {"minutes": 60}
    config = write_config(tmp_path / "tiny.yaml", config_dict)
    results = tmp_path / "results" / "tiny"
    runs = ("set1_speed1_seed1", "setheavy_speed1_seed1")
    reference = json.loads((tiny_campaign[2] / "beds" / "g9.81_seed1" / "bed.json").read_text())
    run_steps = {
        r: json.loads((tiny_campaign[2] / "runs" / r / "summary.json").read_text())["total_steps"]
        - reference["iterations"]
        for r in runs
    }
    stops = {"g9.81_seed1": int(0.6 * reference["iterations"])}
    stops.update({r: run_steps[r] // 2 + 1 for r in runs})
    totals = {"g9.81_seed1": reference["iterations"], **run_steps}
    # A stop lands on the first safe point at or past its step count (safe points every
    # simulation.checkpoint.safe_point_steps from the attempt's start), at most one chunk of the
    # job's loop later (a bed relaxes in chunks of about 1,400 steps, a run samples every few
    # dozen). Landing before the job's end, each job is stopped exactly once, and its second
    # attempt (more than half the steps again) ends it.
    interval = config_module.validate(config_dict)["simulation"]["checkpoint"]["safe_point_steps"]
    chunk = {"g9.81_seed1": 1500, **{r: 200 for r in runs}}
    for job, stop in stops.items():
        landing = -(-stop // interval) * interval + chunk[job]
        assert 2 * stop > totals[job] and landing < totals[job], job
    faults = {job: {"stop_after_steps": stop} for job, stop in stops.items()}
    assert campaign_rounds(config, tmp_path, faults, most=6) == 3
    bed = json.loads((results / "beds" / "g9.81_seed1" / "bed.json").read_text())
    ((resumed_at),) = [r["iteration"] for r in bed["resumes"]]
    assert stops["g9.81_seed1"] <= resumed_at < totals["g9.81_seed1"]
    stopped = earlier_attempts(results / "beds" / "g9.81_seed1")
    assert [r["reason"].startswith("stopped by SIGTERM") for r in stopped] == [True]
    assert all("SIGTERM: wrote the last safe point" in "\n".join(r["log_tail"]) for r in stopped)
    for run_id in runs:
        summary = json.loads((results / "runs" / run_id / "summary.json").read_text())
        ((resumed_at),) = [r["iteration"] - bed["iterations"] for r in summary["resumes"]]
        assert stops[run_id] <= resumed_at < totals[run_id]
        reasons = [r["reason"] for r in earlier_attempts(results / "runs" / run_id)]
        # Not started while its bed was stopped, then stopped itself.
        assert [r.split(":")[0] for r in reasons] == ["bed g9.81_seed1 failed", "stopped by SIGTERM"]
    assert not list(results.glob("*/*/checkpoint*")), (
        "checkpoints are removed once a job's outputs are written"
    )
    assert_equal_to_uninterrupted(results, tiny_campaign[2])


def test_a_job_past_its_wall_limit_is_told_to_stop_saves_and_resumes(tmp_path, tiny_campaign):
    """The launcher's own wall limit (`simulation.max_wall_minutes`): SIGTERM, checkpoint, retry.

    Each run waits at its first safe point (after the first block of its lowering) until the
    limit stops it, so the limit, not the machine's speed, decides where it stops; it assumes
    only that a run reaches that safe point within the 30 s limit (about 5 s here).
    """
    config_dict = copy.deepcopy(TINY_CONFIG)
    config_dict["simulation"]["checkpoint"] = {"minutes": 60}
    config_dict["simulation"]["max_wall_minutes"] = 0.5
    config = write_config(tmp_path / "tiny.yaml", config_dict)
    copy_beds(tiny_campaign[2], tmp_path)
    results = tmp_path / "results" / "tiny"
    runs = ("set1_speed1_seed1", "setheavy_speed1_seed1")
    first = snakemake(
        tmp_path,
        config,
        "--keep-going",
        env={"GSL_TEST_FAULTS": json.dumps({r: {"wait_after_steps": 1} for r in runs})},
    )
    assert first.returncode == 0, first.stderr[-3000:]
    # The retry without a limit (not part of a run's parameters: its checkpoint still fits).
    config_dict["simulation"]["max_wall_minutes"] = 0
    config = write_config(tmp_path / "tiny.yaml", config_dict)
    assert campaign_rounds(config, tmp_path, {}, most=1) == 1
    bed = json.loads((results / "beds" / "g9.81_seed1" / "bed.json").read_text())
    for run_id in runs:
        (timed_out,) = earlier_attempts(results / "runs" / run_id)
        assert timed_out["reason"].startswith("timeout: still running after 0.5 min")
        assert "SIGTERM: wrote the last safe point" in "\n".join(timed_out["log_tail"])
        summary = json.loads((results / "runs" / run_id / "summary.json").read_text())
        ((resumed_at),) = [r["iteration"] - bed["iterations"] for r in summary["resumes"]]
        # Its first safe point: a run takes one right after the first block of its lowering
        # (its safe-point count starts before the bed is loaded), then every 4,000 steps.
        assert 0 < resumed_at < 4000
    assert_equal_to_uninterrupted(results, tiny_campaign[2])
