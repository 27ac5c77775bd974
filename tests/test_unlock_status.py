"""The campaign command's stale-lock handling and `make status` (workflows.unlock, workflows.status)."""

import base64
import json

from tests.conftest import TINY_CONFIG, write_config
from workflows import status, unlock


def test_stale_lock_is_cleared_with_a_message(tmp_path, capsys):
    config = write_config(tmp_path / "tiny.yaml", TINY_CONFIG)
    locks = tmp_path / ".snakemake" / "locks"
    locks.mkdir(parents=True)
    (locks / "0.input.lock").write_text("results/tiny/summary.nc\n")
    assert unlock.main(["--configfile", str(config), "--workdir", str(tmp_path)]) == 0
    assert "interrupted" in capsys.readouterr().out
    assert not locks.exists() or not any(locks.iterdir())


def test_no_lock_means_nothing_to_do(tmp_path, capsys):
    config = write_config(tmp_path / "tiny.yaml", TINY_CONFIG)
    assert unlock.main(["--configfile", str(config), "--workdir", str(tmp_path)]) == 0
    assert capsys.readouterr().out == ""


def _marker(path: str) -> str:
    return base64.b64encode(path.encode()).decode()


def test_status_reads_snakemakes_bookkeeping(tmp_path, capsys):
    config = write_config(tmp_path / "tiny.yaml", {**TINY_CONFIG, "rpm": [20, 30]})
    runs = tmp_path / "results" / "tiny" / "runs"
    meta = tmp_path / ".snakemake" / "metadata"
    incomplete = tmp_path / ".snakemake" / "incomplete"
    meta.mkdir(parents=True)
    incomplete.mkdir(parents=True)
    done = "results/tiny/runs/set1_speed1_seed1/summary.json"
    (runs / "set1_speed1_seed1").mkdir(parents=True)
    (tmp_path / done).write_text(json.dumps({}))
    (meta / _marker(done)).write_text("{}")
    (incomplete / _marker("results/tiny/runs/set1_speed2_seed1/summary.json")).write_text("")
    logs = tmp_path / "results" / "tiny" / "logs" / "runs"
    logs.mkdir(parents=True)
    (logs / "setheavy_speed1_seed1.log").write_text("Traceback ...")
    states, _ = status.run_states(str(config), tmp_path)
    assert states == {
        "set1_speed1_seed1": "done",
        "set1_speed2_seed1": "incomplete",
        "setheavy_speed1_seed1": "failed",
        "setheavy_speed2_seed1": "to run",
    }
    assert status.main(["--configfile", str(config), "--workdir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "done: 1" in out and "incomplete: 1" in out and "failed: 1" in out and "to run: 1" in out
    assert "setheavy_speed2_seed1  (to run)" in out
