"""Bed tiles settled periodic along x (yade_scripts/tiles.py), the joins a treadmill bed is built on."""

from __future__ import annotations

import copy
import json
import re

import pytest

from analysis import campaign
from analysis import config as config_module
from analysis.clumps import mean_grain_size
from analysis.series_io import read_series
from tests.conftest import TINY_CONFIG, yade_available
from tests.test_physics import run_check
from workflows.yade_launch import run_yade

pytestmark = [pytest.mark.yade, pytest.mark.skipif(not yade_available(), reason="YADE not installed")]


def settle(tmp_path, config: dict) -> dict:
    """Settle the (only) bed of ``config`` in ``tmp_path`` through the YADE script; returns its spec."""
    spec = next(iter(campaign.expand(config_module.validate(config)).beds.values()))
    params = {
        **spec,
        "job_id": "tile",
        "outputs": {"bed": str(tmp_path / "tile.yade.gz"), "meta": str(tmp_path / "tile.json")},
        "checkpoint": {"path": str(tmp_path / "checkpoint.yade.gz"), "minutes": 60},
    }
    (tmp_path / "bed-params.json").write_text(json.dumps(params))
    run_yade("settle_bed.py", tmp_path / "bed-params.json", threads=1, log_path=tmp_path / "tile.log")
    return spec


def treadmill_config(tile_length: float, tiles: int) -> dict:
    config = copy.deepcopy(TINY_CONFIG)
    config["bed"].update(mode="treadmill", tile_length=tile_length, length=tiles * tile_length)
    return config


def test_a_tile_settles_periodic_and_its_copies_join_without_a_seam(tmp_path):
    spec = settle(tmp_path, treadmill_config(0.1, 3))  # a tile some seven grains long
    assert spec["periodic_x"] and spec["bed"]["length"] == 0.1
    meta = json.loads((tmp_path / "tile.json").read_text())
    assert meta["kinetic_over_potential"] < meta["kinetic_tolerance"]  # at rest, trimmed, as a bed is
    assert meta["max_top_z"] <= spec["bed"]["depth"] and meta["removed_above_surface"] > 0
    assert 0.3 < meta["porosity"] < 0.8
    grain = mean_grain_size(spec["material"]["clumps"])
    result = run_check(tmp_path, "tile_joins", inputs={"bed": str(tmp_path / "tile.yade.gz")}, reach=grain)
    assert result["periodic"] and result["cell_length"] == pytest.approx(0.1)
    # No end walls: the grains fill the tile from end to end, and meet their images across it.
    assert result["x_range"][0] < 0.25 * grain and result["x_range"][1] > 0.1 - 0.25 * grain
    assert result["spheres_at_join"] > 10
    # Copies laid end to end overlap across the join no more than touching grains inside the
    # tile do (elastic contact overlaps of the settled packing), and under 1 % of a grain.
    assert 0 < result["across_join"] < 0.01 * grain
    assert result["across_join"] <= 1.5 * result["inside"]


def test_a_treadmill_run_drives_past_its_window_with_a_constant_number_of_spheres(tmp_path):
    config = treadmill_config(0.06, 4)
    config["simulation"]["drive"] = {"tau": 15.0}
    config["simulation"]["early_stop"]["enabled"] = False
    settle(tmp_path, config)
    run = campaign.expand(config_module.validate(config)).runs["set1_speed1_seed1"]
    params = {
        **run,
        "job_id": "run",
        "inputs": {"bed": str(tmp_path / "tile.yade.gz"), "meta": str(tmp_path / "tile.json")},
        "outputs": {"series": str(tmp_path / "timeseries.csv"), "summary": str(tmp_path / "summary.json")},
        "checkpoint": {"path": str(tmp_path / "checkpoint.yade.gz"), "minutes": 60},
    }
    (tmp_path / "params.json").write_text(json.dumps(params))
    run_yade("run_vehicle.py", tmp_path / "params.json", threads=1, log_path=tmp_path / "run.log")
    summary = json.loads((tmp_path / "summary.json").read_text())
    tile = json.loads((tmp_path / "tile.json").read_text())
    assert summary["bed_mode"] == "treadmill" and summary["termination"] == "duration"
    assert summary["treadmill_tiles_moved"] >= 2
    assert summary["spheres"] == 4 * tile["spheres"]
    moved = re.findall(
        r"treadmill: window moved to x = \S+ m \((\d+) tiles\), (\d+) spheres",
        (tmp_path / "run.log").read_text(),
    )
    assert [int(n) for n, _ in moved] == list(range(1, summary["treadmill_tiles_moved"] + 1))
    assert {int(spheres) for _, spheres in moved} == {summary["spheres"]}
    series = read_series(tmp_path / "timeseries.csv")
    # Further than a fixed bed of the window's length lets a vehicle drive.
    reach = run["vehicle"]["diameter"] / 2 + run["vehicle"]["outline"]["height"]
    assert series["x"].iloc[-1] > run["bed"]["length"] - reach
    assert summary["power_mean"] > 0 and summary["velocity_mean"] > 0
    assert series.notna().all().all()
