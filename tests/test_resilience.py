"""Campaigns that survive kills: checkpoints, resume, and results equal to an uninterrupted campaign."""

from __future__ import annotations

import copy
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import xarray as xr

from tests.conftest import ROOT, SNAKEMAKE, TINY_CONFIG, snakemake, write_config, yade_available

pytestmark = pytest.mark.skipif(not yade_available(), reason="YADE not installed")

# Provenance of the process, not of the physics: differs between any two campaigns.
PROCESS_VARIABLES = {"wall_time_s"}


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
    unlock = subprocess.run(
        [sys.executable, "-m", "workflows.unlock", "--configfile", str(config), "--workdir", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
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
