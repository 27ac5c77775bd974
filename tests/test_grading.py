"""Beds graded in depth (``bed.grading``, analysis/core/grading.py): their layers, their checks,
and a graded treadmill bed settled, tiled and driven in YADE, its exact-similarity control to the bit."""

from __future__ import annotations

import copy
import json
import re
import subprocess

import numpy as np
import pytest

from analysis.campaign import config as config_module
from analysis.campaign import cost
from analysis.campaign import expand as campaign
from analysis.campaign.config import ConfigError
from analysis.core import grading
from analysis.core.clumps import clump_members, generated_clump_counts, mean_grain_size
from analysis.datasets.series import read_series
from tests.helpers import WINDOW, drive, settle, treadmill_config, yade_available

# The environment variable YADE jobs read their injected faults from (yade_scripts/job.py).
TEST_FAULTS_ENV = "GSL_TEST_FAULTS"

# The tiny treadmill with a coarse layer under its surface layer: the surface layer half the
# wheel (0.035 m, two and a quarter grains) deep, clumps 1.5 times larger below (0.047 m, two of
# their grains).
GRADED_DEPTH = 0.082
GRADING = [{"below": 0.5, "size_factor": 1.5}]
SIMILAR_SET = {"name": "similar", "r": 1, "s": 1, "q": 0.25, "stiffness": "similar"}


def graded_config() -> dict:
    config = treadmill_config(*WINDOW)
    config["bed"].update(depth=GRADED_DEPTH, grading=copy.deepcopy(GRADING))
    config["rpm"] = [60]
    config["vehicle"]["sets"] = [config["vehicle"]["sets"][0], SIMILAR_SET]
    config["simulation"].update(drive={"tau": 6.0}, threads=1)
    return config


def expanded_bed(config: dict) -> dict:
    return next(iter(campaign.expand(config_module.validate(config)).beds.values()))


def test_a_grading_in_vehicle_lengths_gives_layers_in_metres_the_deepest_first():
    bed = {"depth": 0.1, "grading": [{"below": 0.2, "size_factor": 2.0}, {"below": 0.5, "size_factor": 4.0}]}
    layers = grading.layers(grading.resolve(bed, 0.1))
    assert layers == [
        grading.Layer(0.0, pytest.approx(0.05), 4.0),
        grading.Layer(pytest.approx(0.05), pytest.approx(0.08), 2.0),
        grading.Layer(pytest.approx(0.08), 0.1, 1.0),
    ]
    # A uniform bed is one layer, and its bed block is left as it was.
    assert grading.resolve({"depth": 0.1}, 0.1) == {"depth": 0.1}
    assert grading.layers({"depth": 0.1}) == [grading.Layer(0.0, 0.1, 1.0)]


def test_a_graded_campaign_counts_in_its_surface_layers_grains_and_prices_every_layer():
    config = config_module.validate(graded_config())
    expanded = campaign.expand(config)
    run = expanded.runs["set1_speed1_seed1"]
    assert run["grain_size"] == mean_grain_size(config["material"]["clumps"])
    assert run["bed"]["layers"] == expanded_bed(config)["bed"]["layers"]
    # The run's spheres: every coarse sphere and the surface layer's up to the depth.
    (_, _, coarse), (surface, _, fine) = grading.generated_counts(run["bed"], run["material"]["clumps"])
    kept = (GRADED_DEPTH - surface.bottom) / (GRADED_DEPTH * run["bed"]["overfill"] - surface.bottom)
    expected = grading.sphere_count(coarse) + grading.sphere_count(fine) * kept
    assert cost.run_spheres(run) == pytest.approx(expected, abs=1)


def test_a_uniform_bed_is_generated_as_before_and_a_graded_one_layer_by_layer():
    uniform = expanded_bed(treadmill_config(*WINDOW))
    clumps = uniform["material"]["clumps"]
    ((_, recipe, counts),) = grading.generated_counts(uniform["bed"], clumps)
    assert recipe is clumps and counts == generated_clump_counts(uniform["bed"], clumps)
    assert "layers" not in uniform["bed"]
    graded = expanded_bed(graded_config())
    (coarse, coarse_recipe, coarse_counts), (surface, surface_recipe, surface_counts) = (
        grading.generated_counts(graded["bed"], clumps)
    )
    assert coarse.size_factor == 1.5 and surface.size_factor == 1.0 and surface_recipe == clumps
    assert coarse_recipe["bisphere_size"] == 1.5 * clumps["bisphere_size"]
    assert coarse.top == pytest.approx(GRADED_DEPTH - 0.5 * 0.07) == surface.bottom
    # Each layer's solid at the expected porosity; the surface layer's up to the overfill.
    bed = graded["bed"]
    area = bed["length"] * bed["width"]
    for layer, recipe, counts, top in (
        (coarse, coarse_recipe, coarse_counts, coarse.top),
        (surface, surface_recipe, surface_counts, bed["depth"] * bed["overfill"]),
    ):
        volume = sum(
            recipe[f"{kind}_fraction"]
            * sum(4 / 3 * np.pi * r**3 for _, r in clump_members(kind, recipe[f"{kind}_size"]))
            for kind in ("bisphere", "tetrasphere")
        )
        solid = area * (top - layer.bottom) * (1 - bed["expected_porosity"])
        assert counts["clumps"] == pytest.approx(solid / volume, abs=1)
    spheres = sum(2 * c["bispheres"] + 4 * c["tetraspheres"] for c in (coarse_counts, surface_counts))
    assert grading.generated_sphere_count(bed, clumps) == spheres
    # Each member's radius names its layer.
    for k, recipe in enumerate((coarse_recipe, surface_recipe)):
        for kind in ("bisphere", "tetrasphere"):
            for _, r in clump_members(kind, recipe[f"{kind}_size"]):
                assert grading.layer_of_radius(r, bed, clumps) == k
    with pytest.raises(ValueError, match="member of 0"):
        grading.layer_of_radius(1.2345e-3, bed, clumps)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"grading": [{"below": 0.2, "size_factor": 1.5}]}, r"bed\.grading\[0\]\.below: the surface layer"),
        ({"grading": [{"below": 1.1, "size_factor": 1.5}]}, r"bed\.grading\[0\]: its layer"),
        (
            {"grading": [{"below": 0.5, "size_factor": 1.5}, {"below": 0.4, "size_factor": 2.0}]},
            r"bed\.grading\[1\]\.below: 0\.4 must be larger",
        ),
        (
            {"grading": [{"below": 0.5, "size_factor": 2.0}, {"below": 0.8, "size_factor": 1.5}]},
            r"bed\.grading\[1\]\.size_factor",
        ),
        (
            {"grading": [{"below": 0.5, "size_factor": 3.6}], "depth": 0.2},
            r"bed\.tile_length: 0\.06 m is shorter than the graded bed's largest clump",
        ),
        (
            {"grading": [{"below": 0.5, "size_factor": 1.0}]},
            r"bed\.grading\[0\]\.size_factor: 1\.0 is less than or equal",
        ),
        # A tetrasphere's member radius over a bisphere's: a coarse bisphere's spheres are a fine
        # tetrasphere's.
        (
            {"grading": [{"below": 0.5, "size_factor": 0.017 / (2 * (1 + 1.5**0.5)) / (0.014 / 4)}]},
            "two layers' clumps share a sphere radius",
        ),
    ],
    ids=[
        "thin-surface-layer",
        "thin-coarse-layer",
        "shallower",
        "finer",
        "short-tiles",
        "factor-1",
        "radius-clash",
    ],
)
def test_a_bad_grading_is_refused_naming_its_key(change, message):
    config = graded_config()
    config["bed"].update(change)
    with pytest.raises(ConfigError, match=message):
        campaign.expand(config_module.validate(config))


def test_a_slab_too_narrow_for_the_coarse_layers_spheres_is_refused():
    # Three grains wide: a coarse sphere of 3.1 times the material's spans half the period.
    config = graded_config()
    config["bed"].update(
        lateral="periodic", width=0.0465, depth=0.14, grading=[{"below": 0.5, "size_factor": 3.1}]
    )
    config["vehicle"]["width"] = 0.0465
    with pytest.raises(ConfigError, match=r"bed\.width: the slab's period 0\.0465 m is under twice"):
        campaign.expand(config_module.validate(config))
    config["bed"]["grading"] = [{"below": 0.5, "size_factor": 2.9}]
    campaign.expand(config_module.validate(config))


@pytest.fixture(scope="module")
def graded_bed(tmp_path_factory):
    if not yade_available():
        pytest.skip("YADE not installed")
    folder = tmp_path_factory.mktemp("graded-bed")
    spec = settle(folder, graded_config())
    return folder, spec, json.loads((folder / "tile.json").read_text())


@pytest.mark.yade
def test_a_graded_bed_settles_in_its_layers_at_rest(graded_bed):
    _, spec, meta = graded_bed
    coarse, surface = meta["layers"]
    assert [coarse["size_factor"], surface["size_factor"]] == [1.5, 1.0]
    # The coarse layer lies under the surface, wholly kept by the trim; the surface layer lost its
    # overfill to it.
    assert coarse["clumps"] == coarse["generated"]["clumps"]
    assert surface["clumps"] < surface["generated"]["clumps"]
    assert meta["clumps"] == coarse["clumps"] + surface["clumps"]
    assert meta["spheres"] == coarse["spheres"] + surface["spheres"]
    # Settled in turn, the layers stay apart: the coarse layer's top is under the surface layer's,
    # by at least a grain, and both near where they were generated (the coarse layer packs
    # looser than the expected porosity, so it stands higher).
    grain = mean_grain_size(spec["material"]["clumps"])
    assert surface["top_z"] - coarse["top_z"] > grain
    assert coarse["nominal_top_z"] - grain < coarse["top_z"] < coarse["nominal_top_z"] + 2 * grain
    # The packing is the surface layer's (its band lies above the coarse layer's top).
    assert 0.5 < meta["packing_porosity"] < 0.65
    assert meta["kinetic_over_potential"] < meta["kinetic_tolerance"]
    # The time step is the finest spheres' P-wave step (the surface layer's), recomputed after the
    # coarse layer fell at its own, longer one.
    assert meta["timestep"] == pytest.approx(
        cost.timestep(spec["material"], spec["timestep_safety"]), rel=1e-9
    )


@pytest.mark.yade
def test_a_graded_treadmill_drives_and_its_similar_set_is_the_reference_bit_for_bit(tmp_path, graded_bed):
    """At q = 1/4 with its stiffness scaled, a set is the reference's problem: laid from the
    reference's graded bed, its run (tile moves, both layers' clumps laid from the pool) is the
    reference's in the law's units to the last bit."""
    folder = graded_bed[0]
    reference_folder, similar_folder = tmp_path / "reference", tmp_path / "similar"
    reference_folder.mkdir()
    similar_folder.mkdir()
    _, reference = drive(reference_folder, graded_config(), bed=folder)
    _, similar = drive(similar_folder, graded_config(), bed=folder, run_id="setsimilar_speed1_seed1")
    assert reference["termination"] == "duration" and reference["treadmill_tiles_moved"] >= 1
    assert reference["power_mean"] > 0 and reference["velocity_mean"] > 0
    laid, missing = reference["treadmill_contacts_laid"]
    assert laid > 0 and missing == 0
    assert similar["power_mean"] == 0.125 * reference["power_mean"]
    assert similar["velocity_mean"] == 0.5 * reference["velocity_mean"]
    assert similar["sinkage_mean"] == reference["sinkage_mean"]
    ours, theirs = (
        read_series(similar_folder / "timeseries.csv"),
        read_series(reference_folder / "timeseries.csv"),
    )
    assert ours.shape == theirs.shape and len(ours) > 20
    for name, factor in {"tau": 1.0, "x": 1.0, "sinkage": 1.0, "power": 0.125, "velocity": 0.5}.items():
        mismatch = np.flatnonzero(ours[name].to_numpy() != factor * theirs[name].to_numpy())
        assert mismatch.size == 0, f"{name} differs first at sample {mismatch[:1]}"


@pytest.mark.yade
def test_a_graded_bed_stopped_after_its_second_layer_fell_resumes_to_the_same_bed(
    tmp_path, graded_bed, monkeypatch
):
    """Stopped (an injected SIGTERM at the first safe point after the surface layer fell on the
    settled coarse one) and resumed from its checkpoint, a graded bed settles to the
    uninterrupted one's, to the bit (one thread)."""
    folder, _, reference = graded_bed
    dropped = re.search(r"layer 1 dropped at z = \S+ m, iteration (\d+)", (folder / "tile.log").read_text())
    assert dropped, "the uninterrupted bed's log names the iteration its second layer fell at"
    assert int(dropped[1]) < reference["iterations"]
    monkeypatch.setenv(TEST_FAULTS_ENV, json.dumps({"tile": {"stop_after_steps": int(dropped[1]) + 1}}))
    with pytest.raises(subprocess.CalledProcessError):
        settle(tmp_path, graded_config())
    assert (tmp_path / "checkpoint.yade.gz").exists() and not (tmp_path / "tile.json").exists()
    monkeypatch.delenv(TEST_FAULTS_ENV)
    settle(tmp_path, graded_config())
    resumed = json.loads((tmp_path / "tile.json").read_text())
    ((resumed_at,),) = [[r["iteration"] for r in resumed["resumes"]]]
    assert int(dropped[1]) < resumed_at < reference["iterations"]
    for key in (
        "clumps",
        "spheres",
        "iterations",
        "porosity",
        "packing_porosity",
        "mean_surface_z",
        "layers",
    ):
        assert resumed[key] == reference[key], key
    assert resumed["grain_contacts"] == reference["grain_contacts"]
