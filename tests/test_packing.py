"""How many clumps a bed gets: the first guess from bed.expected_porosity and the top-up from its packing."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from analysis import config as config_module
from analysis.clumps import mean_clump_volume, settled_height, split_kinds, top_up_count
from tests.conftest import TINY_CONFIG


def tiny_bed() -> tuple[dict, dict]:
    config = config_module.validate(TINY_CONFIG)
    return config["bed"], config["material"]["clumps"]


def test_a_bed_standing_half_its_overfill_above_the_depth_needs_no_top_up():
    bed, clumps = tiny_bed()
    enough = bed["depth"] * (1 + (bed["overfill"] - 1) / 2)
    assert top_up_count(bed, clumps, height=enough, porosity=0.5) == 0
    assert top_up_count(bed, clumps, height=enough * 0.999, porosity=0.5) > 0


@given(
    height=st.floats(0.2, 1.0),
    porosity=st.floats(0.3, 0.7),
)
def test_a_top_up_fills_a_short_bed_to_its_overfill_at_its_own_packing(height, porosity):
    bed, clumps = tiny_bed()
    settled = height * bed["depth"]
    count = top_up_count(bed, clumps, height=settled, porosity=porosity)
    solid_before = settled * (1 - porosity) * bed["length"] * bed["width"]
    solid_after = solid_before + count * mean_clump_volume(clumps)
    # The solid added packs, at the bed's porosity, to the whole overfill, by less than one clump over.
    filled = settled_height(bed, solid_after, porosity)
    assert filled >= bed["overfill"] * bed["depth"] - 1e-12
    one_clump = settled_height(bed, mean_clump_volume(clumps), porosity)
    assert filled < bed["overfill"] * bed["depth"] + one_clump


def test_a_top_up_keeps_the_recipes_mix():
    counts = split_kinds(101, {"bisphere_fraction": 0.3})
    assert counts == {"clumps": 101, "bispheres": 30, "tetraspheres": 71}


def test_settled_height_is_the_solid_at_its_porosity():
    bed, _ = tiny_bed()
    volume = bed["length"] * bed["width"] * 0.04
    assert settled_height(bed, volume * 0.45, 0.55) == pytest.approx(0.04)
