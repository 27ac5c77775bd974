"""Jobs while they run: the status they report, and many at once on one machine."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import time

import psutil
import pytest

from analysis.campaign.expand import run_outputs
from analysis.core.run_summary import MACHINE_DEPENDENT_KEYS
from tests.helpers import (
    ROOT,
    SNAKEMAKE,
    TINY_CONFIG,
    copy_beds,
    write_config,
    yade_available,
)

pytestmark = pytest.mark.skipif(not yade_available(), reason="YADE not installed")


def test_status_follows_a_running_job_as_it_advances_and_says_how_it_ended(tmp_path, tiny_campaign):
    from analysis.core import progress
    from workflows import status

    config = write_config(tmp_path / "tiny.yaml", TINY_CONFIG)
    copy_beds(tiny_campaign[2], tmp_path)
    run_id = "set1_speed1_seed1"
    target = f"results/tiny/runs/{run_id}/summary.json"
    job = subprocess.Popen(
        [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path), "--configfile", str(config)]
        + ["--cores", "1", target],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "GSL_PROGRESS_PERIOD": "0.2"},  # a progress line every 0.2 s
        start_new_session=True,
    )
    readings, running_lines = [], []
    try:
        while job.poll() is None:
            record = progress.read(tmp_path / "results" / "tiny" / "runs" / run_id)
            if record and record["phase"] == "driving":
                readings.append(record["turns"])
                # The run may finish between the read and the listing: keep the listings
                # that still show it running.
                shown = [line for line in status.report_lines(str(config), tmp_path) if run_id in line]
                running_lines += [line for line in shown if "(incomplete)" in line]
            time.sleep(0.3)
    finally:
        if job.poll() is None:
            os.killpg(job.pid, signal.SIGKILL)
        job.wait()
    assert job.returncode == 0
    assert len(set(readings)) >= 2 and readings == sorted(readings), readings  # it advanced
    assert running_lines
    for running in running_lines:
        assert "(incomplete) driving, " in running and " left" in running, running
        assert re.search(r"of \d+\.\d\d turns", running), running
    finished = status.report_lines(str(config), tmp_path)
    assert "      done: 1" in finished and "    to run: 1" in finished
    (ended,) = [line for line in finished if line.startswith(f"  {run_id}")]
    summary = json.loads((tmp_path / target).read_text())
    assert ended.startswith(f"  {run_id}  {summary['termination']}, window ")


def test_eight_runs_started_at_once_all_succeed_and_none_listens_on_a_port(tmp_path, tiny_campaign):
    """The launcher runs YADE as a module: no TCP console, no XML-RPC server, even eight at a time.

    The same watch on Debian's `yade -n -x` launcher finds it listening on 0.0.0.0:9000 and :21000.
    """
    from workflows.yade_launch import yade_command, yade_environment

    source = json.loads((tiny_campaign[2] / "runs" / "set1_speed1_seed1" / "params.json").read_text())
    source["drive"].update(drive_tau=0.5, steady_start_tau=0.1, lower_tau_min=0.2, lower_tau_max=0.5)
    source["drive"]["early_stop"]["enabled"] = False
    processes = []
    for k in range(8):
        run_dir = tmp_path / f"run{k}"
        run_dir.mkdir()
        params = {
            **source,
            "outputs": run_outputs(run_dir),
            "checkpoint": {"path": str(run_dir / "checkpoint.yade.gz"), "minutes": 0},
        }
        (run_dir / "params.json").write_text(json.dumps(params))
        with open(run_dir / "log", "w") as log:
            processes.append(
                subprocess.Popen(
                    yade_command("run_vehicle.py", run_dir / "params.json"),
                    env=yade_environment(1),
                    stdout=log,
                    stderr=subprocess.STDOUT,
                )
            )
    listening, watched_alive = [], set()
    try:
        while any(p.poll() is None for p in processes):
            for process in processes:
                try:
                    watched = psutil.Process(process.pid)
                    for proc in (watched, *watched.children(recursive=True)):
                        found = proc.net_connections(kind="inet")
                        listening += [c for c in found if c.status == psutil.CONN_LISTEN]
                    watched_alive.add(process.pid)
                except psutil.NoSuchProcess:
                    continue
            time.sleep(0.05)
    finally:
        for process in processes:
            process.wait(timeout=600)
    assert [p.returncode for p in processes] == [0] * 8, (tmp_path / "run0" / "log").read_text()[-2000:]
    # Every run was looked at while it ran (a YADE process lives for seconds, polls are 50 ms apart).
    assert watched_alive == {p.pid for p in processes}, "a run ended before it could be watched"
    assert listening == []
    # Eight concurrent copies of one run agree to the last digit (one thread each).
    varying = MACHINE_DEPENDENT_KEYS - {"host"}
    summaries = [json.loads((tmp_path / f"run{k}" / "summary.json").read_text()) for k in range(8)]
    first = {k: v for k, v in summaries[0].items() if k not in varying}
    assert all({k: v for k, v in s.items() if k not in varying} == first for s in summaries[1:])
