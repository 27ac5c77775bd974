"""A screw pair whose grains are a quarter of its pitch is driven forward by its flights."""

from __future__ import annotations

import copy
import math

import pytest

from analysis.core.clumps import mean_grain_size
from tests.helpers import CALIBRATED_TIMESTEP_SAFETY, TINY_SCREW_CONFIG, drive, yade_available

pytestmark = [pytest.mark.yade, pytest.mark.skipif(not yade_available(), reason="YADE not installed")]


def test_a_screw_on_grains_a_quarter_of_its_pitch_moves_forward_with_a_slip_between_0_and_1(tmp_path):
    config = copy.deepcopy(TINY_SCREW_CONFIG)
    # The tiny campaign's coarse clumps (mean 15.5 mm) against a 62 mm pitch: the flights
    # push on grains, not on a layer of single grains stuck between them. One screw of the
    # pair against a symmetry plane, on the shortest bed its clearances allow.
    config["rpm"] = [60]
    config["vehicle"].update(
        pitch=0.062,
        r_inner=0.02,
        r_outer=0.035,
        length=0.093,
        flight_thickness=0.004,
        separation=0.08,
        mass=4.0,
        segments=16,
    )
    config["bed"].update(lateral="symmetry", length=0.3, width=0.22, depth=0.047)
    config["bed"]["clearance"]["section"] = 0.5
    config["simulation"].update(drive={"tau": 6.0}, steady_start={"tau": 2.0})
    # At the default step the screw ran 6 % faster than a nut on the bolt (0.0656 against
    # 0.062 m/s, a negative slip) on this bed.
    config["simulation"]["timestep_safety"] = CALIBRATED_TIMESTEP_SAFETY
    run, summary = drive(tmp_path, config)
    assert mean_grain_size(run["material"]["clumps"]) <= config["vehicle"]["pitch"] / 4
    advance = run["vehicle"]["omega"] * config["vehicle"]["pitch"] / (2 * math.pi)
    # Forward, by more than twice its standard error, and slower than a nut on a bolt.
    assert summary["velocity_mean"] > 2 * summary["velocity_se"]
    assert summary["velocity_mean"] < advance
    assert 0 < summary["slip_mean"] < 1
    assert summary["slip_mean"] == pytest.approx(1 - summary["velocity_mean"] / advance, abs=0.05)
