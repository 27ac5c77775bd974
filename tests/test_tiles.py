"""Bed tiles settled periodic along x (yade_scripts/tiles.py), the joins a treadmill bed is built on."""

from __future__ import annotations

import itertools
import json
import re
import subprocess

import numpy as np
import pytest

from analysis.campaign import config as config_module
from analysis.campaign import expand as campaign
from analysis.core.clumps import mean_grain_size
from analysis.datasets.series import read_series
from tests.helpers import (
    CALIBRATED_TIMESTEP_SAFETY,
    WINDOW,
    assert_every_contact_laid_as_settled,
    drive,
    run_check,
    settle,
    treadmill_config,
    watch_joins,
    yade_available,
)

# The environment variable YADE jobs read their injected faults from (yade_scripts/job.py).
TEST_FAULTS_ENV = "GSL_TEST_FAULTS"

pytestmark = [pytest.mark.yade, pytest.mark.skipif(not yade_available(), reason="YADE not installed")]


# The shared bed's soil is twice the window (bed.settled_length): its runs meet new soil for
# two window lengths, and lay tiles with other clump counts than the rear tile's.
SOIL_TILES = 2 * WINDOW[1]


def window_config() -> dict:
    """The treadmill of :data:`WINDOW` on a soil of :data:`SOIL_TILES` tiles (the shared bed's config)."""
    config = treadmill_config(*WINDOW)
    config["bed"]["settled_length"] = SOIL_TILES * WINDOW[0]
    # At the calibrated step: settled at the default, two tiles of its window as built rested at
    # 1.6e-4 and 1.3e-4 M g h, over the at-rest tolerance (1e-4), watched at either step.
    config["simulation"]["timestep_safety"] = CALIBRATED_TIMESTEP_SAFETY
    return config


@pytest.fixture(scope="module")
def window_bed(tmp_path_factory):
    """The settled soil of :func:`window_config`, shared by the tests that only read it."""
    folder = tmp_path_factory.mktemp("window-bed")
    spec = settle(folder, window_config())
    return folder, spec


def test_a_treadmill_bed_settles_periodic_over_its_soil_and_joins_itself_without_a_seam(tmp_path, window_bed):
    folder, spec = window_bed
    length = WINDOW[0] * SOIL_TILES  # the soil is settled, not the window
    assert spec["periodic_x"] and spec["bed"]["length"] == pytest.approx(length)
    meta = json.loads((folder / "tile.json").read_text())
    assert meta["kinetic_over_potential"] < meta["kinetic_tolerance"]  # at rest, trimmed, as a bed is
    assert meta["max_top_z"] <= spec["bed"]["depth"] and meta["removed_above_surface"] > 0
    assert 0.3 < meta["porosity"] < 0.8
    grain = mean_grain_size(spec["material"]["clumps"])
    result = run_check(tmp_path, "tile_joins", inputs={"bed": str(folder / "tile.yade.gz")}, reach=grain)
    assert result["periodic"] and result["cell_length"] == pytest.approx(length)
    # No end walls: the grains fill the bed from end to end, and meet their images across it.
    assert result["x_range"][0] < 0.25 * grain and result["x_range"][1] > length - 0.25 * grain
    assert result["spheres_at_join"] > 10
    # Its last tile laid before its first overlaps across the join no more than touching
    # grains inside do (elastic contact overlaps of the settled packing), and under 1 % of a grain.
    assert 0 < result["across_join"] < 0.01 * grain
    assert result["across_join"] <= 1.5 * result["inside"]


SIMILAR_SET = {"name": "similar", "r": 1, "s": 1, "q": 0.25, "stiffness": "similar"}


def window_run_config() -> dict:
    """:func:`window_config` driven 10 tau at 60 rpm (past two tile moves in half the steps of
    20 tau at 30), with a set at a quarter gravity that is the reference's problem (its
    stiffness scaled with the law)."""
    config = window_config()
    config["rpm"] = [60]
    config["vehicle"]["sets"] = [*config["vehicle"]["sets"], SIMILAR_SET]
    config["simulation"].update(drive={"tau": 10.0}, threads=1)
    return config


@pytest.fixture(scope="module")
def window_run(tmp_path_factory, window_bed):
    """A run on the shared soil, uninterrupted: its folder, spec and summary."""
    folder = tmp_path_factory.mktemp("window-run")
    run, summary = drive(folder, window_run_config(), bed=window_bed[0])
    return folder, run, summary


def test_a_treadmill_run_drives_past_its_window_with_a_constant_number_of_spheres(window_bed, window_run):
    tmp_path, run, summary = window_run
    config = window_run_config()
    tile = json.loads((window_bed[0] / "tile.json").read_text())
    assert summary["bed_mode"] == "treadmill" and summary["termination"] == "duration"
    assert summary["treadmill_tiles_moved"] >= 2
    # The window is half the soil: its tiles and the pool it lays the soil's other tiles from.
    assert tile["spheres"] / 2 < summary["spheres"] < 0.75 * tile["spheres"]
    moved = re.findall(
        r"treadmill: window moved to x = (\S+) m \((\d+) tiles\), (\d+) spheres",
        (tmp_path / "run.log").read_text(),
    )
    assert [int(n) for _, n, _ in moved] == list(range(1, summary["treadmill_tiles_moved"] + 1))
    assert {int(spheres) for _, _, spheres in moved} == {summary["spheres"]}
    # Each move's record: iteration, wall seconds, x, spheres, resident memory (MiB), body slots,
    # CPU seconds.
    records = summary["treadmill_moves"]
    assert len(records) == summary["treadmill_tiles_moved"]
    assert [row[3] for row in records] == [summary["spheres"]] * len(records)
    # The rear tile is moved ahead, not erased and appended: YADE's body container (and the
    # arrays sized by it, about 1.6 KiB a body ever inserted) does not grow with the distance.
    assert [row[5] for row in records] == [records[0][5]] * len(records)
    assert all(50 < row[4] < 4096 for row in records)
    assert [row[0] for row in records] == sorted(row[0] for row in records)
    assert all(len(row) == 7 for row in records)  # and CPU seconds so far, growing
    assert all(later[6] > earlier[6] > 0 for earlier, later in itertools.pairwise(records))
    # Where a fixed bed's control for these joins watches (studies.bed_modes.join_control): the tile
    # released after move k, window[-2], starts (n - 2) tiles past the window's rear, k tiles on;
    # that far ahead of the vehicle's x at the move, within a sample's travel past the move's
    # threshold.
    from studies.bed_modes import join_control

    control, (tile_length, tiles) = join_control(config_module.validate(config)), WINDOW
    for k, ((rear, _, _), row) in enumerate(zip(moved, records, strict=True), start=1):
        assert float(rear) == pytest.approx(k * tile_length, abs=1e-3)
        released = k * tile_length + (tiles - 2) * tile_length
        assert 0 <= control["ahead"] - (released - row[2]) < 0.1 * tile_length, (k, row[2])
    series = read_series(tmp_path / "timeseries.csv")
    # Further than a fixed bed of the window's length lets a vehicle drive between its clearances.
    fixed_bed = {key: value for key, value in config["bed"].items() if key != "settled_length"}
    fixed = campaign.expand(config_module.validate({**config, "bed": {**fixed_bed, "mode": "fixed"}}))
    assert series["x"].iloc[-1] > fixed.runs["set1_speed1_seed1"]["track"]["stop_x"]
    assert summary["power_mean"] > 0 and summary["velocity_mean"] > 0
    assert series.notna().all().all()
    # How far round its soil it drove (twice the window long: not once round).
    driven = series["x"].iloc[-1] - series["x"].iloc[0]
    assert summary["soil_rounds"] == pytest.approx(driven / (SOIL_TILES * WINDOW[0]), rel=1e-6)
    assert 0 < summary["soil_rounds"] < 1
    # Every tile it laid found its settled contacts again and gave them their history.
    laid, missing = summary["treadmill_contacts_laid"]
    assert laid > 0 and missing == 0
    # And every laid grain's contacts with the floor and walls (shear holds the bottom grains).
    laid, missing, unmatched = summary["treadmill_boundary_contacts_laid"]
    assert laid > 0 and missing == 0 and unmatched == 0
    # Each move's released tile is watched (all but a move too near the drive's end), and
    # the tile behind it over the same samples: what the wheel stirs one tile nearer to it.
    joins = summary["treadmill_join_kinetic_ratios"]
    behind = summary["treadmill_join_behind_kinetic_ratios"]
    assert len(joins) >= summary["treadmill_tiles_moved"] - 1 and joins and min(joins) >= 0
    assert len(behind) == len(joins) and min(behind) > 0  # free, and moved by the wheel


def test_a_similar_set_stopped_between_its_tile_moves_resumes_to_the_references_run_bit_for_bit(
    tmp_path, window_bed, window_run, monkeypatch
):
    """Two exact checks in one run. At q = 1/4 with its stiffness scaled, a set is the
    reference's problem: on the treadmill it is laid from the reference's own settled bed, and
    its run, tile moves and joins included, is the reference's in the law's units to the last
    bit (power times q^3/2, velocity q^1/2). Stopped (an injected SIGTERM) after the window
    laid tiles from its pool and resumed from its checkpoint, a run's treadmill state (tiles,
    parked clumps, their masks) comes back whole, so the resumed similar run still is.
    (Should this fail, drive the similar set without the stop to tell which check broke.)"""
    expanded = campaign.expand(config_module.validate(window_run_config()))
    assert expanded.runs["setsimilar_speed1_seed1"]["bed_id"] == expanded.runs["set1_speed1_seed1"]["bed_id"]
    reference_folder, _, reference = window_run
    moves = [row[0] for row in reference["treadmill_moves"]]  # iterations of the tile moves
    assert len(moves) >= 2
    monkeypatch.setenv(TEST_FAULTS_ENV, json.dumps({"run": {"stop_after_steps": moves[1] + 1}}))
    with pytest.raises(subprocess.CalledProcessError):
        drive(tmp_path, window_run_config(), bed=window_bed[0], run_id="setsimilar_speed1_seed1")
    assert (tmp_path / "checkpoint.yade.gz").exists() and not (tmp_path / "summary.json").exists()
    monkeypatch.delenv(TEST_FAULTS_ENV)
    _, resumed = drive(tmp_path, window_run_config(), bed=window_bed[0], run_id="setsimilar_speed1_seed1")
    assert resumed["resumes"] and resumed["resumes"][0]["iteration"] > moves[1]
    assert [row[0] for row in resumed["treadmill_moves"]] == moves
    assert [row[2] for row in resumed["treadmill_moves"]] == [row[2] for row in reference["treadmill_moves"]]
    assert resumed["power_mean"] == 0.125 * reference["power_mean"]
    assert resumed["velocity_mean"] == 0.5 * reference["velocity_mean"]
    for key in (
        "sinkage_mean",
        "soil_rounds",
        "treadmill_join_kinetic_ratios",
        "treadmill_join_behind_kinetic_ratios",
        "treadmill_contacts_laid",
        "treadmill_boundary_contacts_laid",
    ):
        assert resumed[key] == reference[key], key
    ours = read_series(tmp_path / "timeseries.csv")
    theirs = read_series(reference_folder / "timeseries.csv")
    assert ours.shape == theirs.shape and len(ours) > 20
    for name, factor in {"tau": 1.0, "x": 1.0, "sinkage": 1.0, "power": 0.125, "velocity": 0.5}.items():
        mismatch = np.flatnonzero(ours[name].to_numpy() != factor * theirs[name].to_numpy())
        assert mismatch.size == 0, f"{name} differs first at sample {mismatch[:1]}"


@pytest.fixture(scope="module")
def soil_round(tmp_path_factory, window_bed) -> tuple[dict, dict]:
    """The shared bed's window moved round its whole soil and onto its first tile again, with no
    vehicle (``vehicle_checks.treadmill_join``): (the check's result, the bed's metadata)."""
    _, tiles = WINDOW
    return watch_joins(tmp_path_factory.mktemp("soil-round"), window_bed[0], window_config(), moves=tiles + 1)


def test_a_soil_longer_than_the_window_lays_each_of_its_tiles_in_turn_from_a_fixed_pool(soil_round):
    """``bed.settled_length`` twice the window: the vehicle meets new soil for two window lengths.

    The tiles moved ahead are the soil's next ones, each with its own clumps of each kind;
    the window takes them from the rear tile and a parked pool, so the bodies stay those
    of the scene at its building and no grain is ever erased or appended.
    """
    tile_length, tiles = WINDOW
    run = campaign.expand(config_module.validate(window_config())).runs["set1_speed1_seed1"]
    assert run["bed"]["length"] == pytest.approx(tiles * tile_length)  # the run lays the window
    result, tile = soil_round
    assert result["moved"] == tiles + 1 and result["tiles"] == tiles and result["distinct_tiles"] == 2 * tiles
    # Tiles 5 .. 9 of the soil, then its first again: each laid exactly as the soil settled it.
    assert result["laid_patterns"] == [*range(tiles, 2 * tiles), 0] and result["misplaced_moves"] == 0
    assert sum(result["from_pool"]) > 0  # the pool was drawn on
    assert result["body_slots"][0] == result["body_slots"][1]
    # The parked pool is out of the soil: colliding with nothing, under the floor, not in the window.
    assert result["parked_in_window"] == 0 and result["masked_spheres"] == result["parked_spheres"]
    assert result["masked_top_z"] < 0
    assert result["soil_spheres_by_mask"] == result["window_spheres"]
    assert result["interactions_of_masked"] == 0
    assert result["unbound_overlaps"] == 0
    # Each tile laid with its settled contacts' history (none missing), the free tiles at rest
    # under the bed's at-rest tolerance. Laid without it (as the tiles once were), one tile of
    # this soil relaxed to 2.2e-4 M g h; with it 1.4e-5.
    assert_every_contact_laid_as_settled(result)
    assert result["released_tiles"] == list(range(tiles - 1, 2 * tiles))
    assert max(result["rest_by_tile"].values()) < tile["kinetic_tolerance"], result["rest_by_tile"]


@pytest.mark.xfail(
    strict=True,
    reason="the tile released at the soil's fourth join reaches 3.0e-4 M g h, over the at-rest "
    "tolerance of 1e-4 (the others 3.4e-6 to 2.6e-5; measured 2026-12-25, the same with the "
    "window's code before and after its state became a dataclass)",
)
def test_every_tile_released_round_a_long_soil_stays_under_the_at_rest_tolerance(soil_round):
    result, tile = soil_round
    assert max(result["afters"]) < tile["kinetic_tolerance"], result["afters"]
