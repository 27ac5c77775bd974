"""Tiles laid on their own soil: a fresh tile's joins, a top-up of a thin bed, a plane-strain slab."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from analysis.core.clumps import mean_grain_size
from tests.helpers import (
    CALIBRATED_TIMESTEP_SAFETY,
    TINY_CONFIG,
    WINDOW,
    assert_every_contact_laid_as_settled,
    drive,
    run_check,
    settle,
    treadmill_config,
    watch_joins,
    yade_available,
)

pytestmark = [pytest.mark.yade, pytest.mark.skipif(not yade_available(), reason="YADE not installed")]


@pytest.fixture(scope="module")
def guessed_beds(tmp_path_factory) -> tuple[dict, dict, float, float]:
    """A slab bed settled from a good guess of its porosity and one from a guess far too high:
    (good's metadata, thin's, the bed's depth, its grain size)."""
    metas = {}
    for guess in (0.55, 0.75):
        # A slab three grains wide (the narrowest allowed): half the fixture's grains.
        config = treadmill_config(*WINDOW)
        config["bed"].update(expected_porosity=guess, lateral="periodic", width=0.0465)
        # At the default step the topped-up bed packed to porosity 0.534 against the
        # well-guessed one's 0.575.
        config["simulation"]["timestep_safety"] = CALIBRATED_TIMESTEP_SAFETY
        where = tmp_path_factory.mktemp(f"guess-{guess}")
        spec = settle(where, config)
        metas[guess] = json.loads((where / "tile.json").read_text())
    return metas[0.55], metas[0.75], spec["bed"]["depth"], mean_grain_size(spec["material"]["clumps"])


def test_a_bed_generated_too_thin_is_topped_up_to_its_depth(guessed_beds):
    """An expected porosity far too high generates too little; the top-up fills the bed to its
    depth, its surface and bulk porosity as a well-guessed one's."""
    good, thin, depth, grain = guessed_beds
    assert good["top_ups"] == []
    assert len(thin["top_ups"]) >= 1 and thin["top_ups"][0]["height"] < depth
    assert thin["generated"]["clumps"] > good["generated"]["clumps"] * 0.25 / 0.45
    # Trimmed at the depth, full to it, and as dense as the bed that needed no top-up.
    assert thin["max_top_z"] <= depth and thin["removed_above_surface"] > 0
    assert thin["surface_z"] == pytest.approx(good["surface_z"], abs=0.25 * grain)
    assert thin["porosity"] == pytest.approx(good["porosity"], abs=0.03)
    assert thin["mean_surface_z"] == pytest.approx(good["mean_surface_z"], abs=0.25 * grain)
    assert good["mean_surface_z"] < good["surface_z"]  # the highest tops stand above the mean surface


@pytest.mark.xfail(
    strict=True,
    reason="near its surface a topped-up slab packs denser than a well-guessed one: packing "
    "porosity 0.528 against 0.580 on this 3-grain slab (measured 2026-12-25)",
)
def test_a_topped_up_bed_packs_near_its_surface_as_a_well_guessed_one(guessed_beds):
    good, thin, _, _ = guessed_beds
    assert thin["packing_porosity"] == pytest.approx(good["packing_porosity"], abs=0.03)


@pytest.mark.parametrize("soil_tiles", [WINDOW[1], 2 * WINDOW[1]])
def test_a_fresh_tile_joins_on_a_slab_without_setting_the_window_moving(tmp_path, soil_tiles):
    """On a soil as long as the window (no bed.settled_length), each tile laid again as itself;
    on one twice as long, the rear tile's clumps laid as another tile's.

    The shared bed's soil, twice its window, with walls: the next test. On a slab a
    moved grain's old potential interactions kept their periodic image, and with clumps
    laid at other places (a longer soil) pairs then overlapped with no contact.
    """
    config = treadmill_config(*WINDOW)
    config["bed"].update(lateral="periodic", width=0.06, settled_length=soil_tiles * WINDOW[0])
    # At the default step the soil of ten tiles's third join reached 1.09e-4 M g h, over the
    # tolerance (1e-4); at the calibrated step 9.1e-5 (the numbers below).
    config["simulation"]["timestep_safety"] = CALIBRATED_TIMESTEP_SAFETY
    settle(tmp_path, config)
    # Three moves: a tile moved ahead is released only at the next move, where a misplaced grain shows.
    result, tile = watch_joins(tmp_path, tmp_path, config, moves=3)
    assert result["moved"] == 3 and result["tiles"] == 5
    # Different tiles, cut from the bed settled over the soil: not one tile over and over;
    # each moved ahead is laid as its own pattern, in the cut's order.
    assert result["distinct_tiles"] == soil_tiles and result["misplaced_moves"] == 0
    # Every pair of grains that overlaps has its contact (brute force, through periodic images).
    assert result["unbound_overlaps"] == 0
    # Every settled contact of a laid tile found again and given its history, at the build
    # and at each move: the window is the settled bed, contact forces included.
    assert_every_contact_laid_as_settled(result)
    # So the window's tiles rest as the settled bed did, and the tile released against a
    # fresh one stays under the bed's at-rest tolerance (each tile's kinetic energy over its
    # own M g h): no spike at a join. Laid without their history (as the tiles once were), the
    # tiles relaxed to 6.0e-5 and the joins reached 1.5e-4 on the soil as long as the window;
    # with it, 0.9e-5 and 9.1e-5.
    tolerance = tile["kinetic_tolerance"]
    assert tile["kinetic_over_potential"] < tolerance and result["before"] < tolerance, result
    assert result["after"] < tolerance, result


def test_a_plane_strain_slab_is_periodic_across_and_its_wheel_carries_its_share(tmp_path):
    config = copy.deepcopy(TINY_CONFIG)
    config["bed"].update(lateral="periodic", width=0.06)
    # Time for the section to land whatever the packing (the tiny campaign's 2 tau can end it short).
    config["simulation"].update(drive={"tau": 2.0}, lower_tau_max=5.0)
    # The fixed bed's control for a treadmill's joins: 3 mm tiles (the tiny drive is short)
    # released 45 mm ahead of the axle, past the wheel's front (the bed-modes study sets a window's).
    control = {"ahead": 0.045, "length": 0.003}
    run, summary = drive(tmp_path, config, join_control=control)
    grain = mean_grain_size(run["material"]["clumps"])
    result = run_check(tmp_path, "tile_joins", inputs={"bed": str(tmp_path / "tile.yade.gz")}, reach=grain)
    # A periodic cell across the track, the slab's period wide, walls at the ends only.
    assert result["periodic"] and result["cell_width"] == pytest.approx(0.06)
    assert result["x_range"][0] > 0 and result["x_range"][1] < run["bed"]["length"]
    assert summary["bed_lateral"] == "periodic" and summary["termination"] == "duration"
    # The slab's wheel section, 0.06 / 0.025 of the wheel, carries that share of its weight
    # and reports the whole wheel's: the lowering ends with the weight carried.
    assert run["vehicle"]["section_fraction"] == pytest.approx(2.4)
    assert 0.85 < summary["lowering_weight_ratio"] < 1.15, summary["lowering_time"]
    assert summary["power_mean"] > 0 and summary["velocity_mean"] > 0
    # A watch each tile length driven from the start, as a treadmill moves its tiles; each
    # over the same samples as a join's, so the last may not have ended.
    at = summary["join_control_x"]
    assert len(at) >= 3
    # The k-th at the first sample past start + k tile lengths (a sample drives far less than a tile).
    past = [x - run["track"]["start_x"] - k * control["length"] for k, x in enumerate(at, start=1)]
    assert all(0 <= d < 0.5 * control["length"] for d in past), past
    ratios, behind = summary["join_control_kinetic_ratios"], summary["join_control_behind_kinetic_ratios"]
    assert len(ratios) == len(behind) and len(at) - 1 <= len(ratios) <= len(at)
    assert min(ratios) > 0 and min(behind) > 0
    # The span nearer the wheel is stirred more (were the spans swapped or misplaced, not so).
    assert np.median(behind) > np.median(ratios), (ratios, behind)
