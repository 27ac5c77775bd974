"""The exact-similarity control: a set at q g with its stiffness scaled by q is the reference's problem.

At r = 1 every force of such a set scales with q and every time with q^-1/2 (friction,
restitution and rolling coefficients are dimensionless): in t sqrt(g/l) its run is the
reference's run. With q = 1/4 every factor is a power of two, exact in floating point,
so on one thread the two runs agree bit for bit, beds included. Any absolute time,
speed, force or stress hidden in the beds or the runs (a settling timer in seconds, a
velocity threshold, a tolerance in newtons) breaks it.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import xarray as xr

from analysis.campaign import config as config_module
from analysis.datasets.fields import COMPARED_FIELDS, field_differences
from analysis.datasets.series import read_series
from tests.helpers import TINY_CONFIG, TINY_SCREW_CONFIG, snakemake, write_config, yade_available

pytestmark = [pytest.mark.yade, pytest.mark.skipif(not yade_available(), reason="YADE not installed")]

Q = 0.25
# How each series scales from the reference to the similar set: time q^-1/2, lengths 1,
# speeds q^1/2, forces and torques q (a mass scalar of 1), power q^3/2.
FACTORS = {
    "time": Q**-0.5,
    "tau": 1.0,
    "x": 1.0,
    "z": 1.0,
    "power": Q**1.5,
    "velocity": Q**0.5,
    "sinkage": 1.0,
    "vertical_velocity": Q**0.5,
    "torque": Q,
    "slip": 1.0,
    "normal_force": Q,
    "traction_force": Q,
}


@pytest.mark.parametrize("base", [TINY_CONFIG, TINY_SCREW_CONFIG], ids=["wheel", "screw"])
def test_a_similar_set_at_a_quarter_gravity_is_the_reference_bit_for_bit(tmp_path, base):
    config = copy.deepcopy(base)
    config["campaign"] = "similar"
    length, mass, gravity = ("a", "b", "c") if config["vehicle"].get("kind") == "screw" else ("r", "s", "q")
    config["vehicle"]["sets"] = [
        {"name": "1", length: 1, mass: 1},
        {"name": "similar", length: 1, mass: 1, gravity: Q, "stiffness": "similar"},
    ]
    config["simulation"].update(drive={"tau": 1.0}, steady_start={"tau": 0.3}, threads=1)
    if gravity == "c":
        config["bed"]["lateral"] = (
            "symmetry"  # half the screw bed's cost, and the plane's material checked too
        )
    config["simulation"]["early_stop"]["enabled"] = False
    config["fields"] = {"every": {"tau": 0.1}, "min_samples": 5}
    if gravity == "c":  # a screw's length is its pitch, under two grains: a wider, coarser grid
        config["fields"].update(x=[-3.0, 3.0], z=[-2.0, 0.5], spacing={"lengths": 0.5})
    result = snakemake(tmp_path, write_config(tmp_path / "similar.yaml", config))
    assert result.returncode == 0, result.stderr[-3000:]
    results = tmp_path / "results" / "similar"
    reference = read_series(results / "runs" / "set1_speed1_seed1" / "timeseries.csv")
    similar = read_series(results / "runs" / "setsimilar_speed1_seed1" / "timeseries.csv")
    assert set(reference.columns) == set(FACTORS) and len(reference) > 20
    assert len(similar) == len(reference)
    for name, factor in FACTORS.items():
        mismatch = np.flatnonzero(similar[name].to_numpy() != factor * reference[name].to_numpy())
        assert mismatch.size == 0, f"{name} differs first at sample {mismatch[:1]}"
    runs = {
        name: json.loads((results / "runs" / f"set{name}_speed1_seed1" / "summary.json").read_text())
        for name in ("1", "similar")
    }
    assert runs["similar"]["power_mean"] == Q**1.5 * runs["1"]["power_mean"]
    assert runs["similar"]["velocity_mean"] == Q**0.5 * runs["1"]["velocity_mean"]
    assert runs["similar"]["total_steps"] == runs["1"]["total_steps"]
    beds = {}
    for path in (results / "beds").glob("*/bed.json"):
        beds["similar" if "_m" in path.parent.name else "1"] = json.loads(path.read_text())
    assert len(beds) == 2
    for key in ("porosity", "surface_z", "max_top_z", "iterations", "clumps", "packing_porosity"):
        assert beds["similar"][key] == beds["1"][key], key
    assert beds["similar"]["settle_time"] == Q**-0.5 * beds["1"]["settle_time"]
    # The same contacts and overlaps, every force times q.
    contacts = {name: bed["grain_contacts"] for name, bed in beds.items()}
    for key in ("count", "mean_overlap", "overlap_power_sum"):
        assert contacts["similar"][key] == contacts["1"][key], key
    assert contacts["similar"]["normal_force_sum"] == Q * contacts["1"]["normal_force_sum"]
    # The fields under the vehicle in the law's variables: the same numbers, and a field-level
    # difference of exactly zero.
    with xr.open_dataset(results / "fields.nc") as fields:
        fields = fields.load()
    assert int(fields["field_samples"].min()) >= 5
    for name in ("pressure_number", "deviatoric_number", "velocity_x_number", "velocity_z_number"):
        assert np.isfinite(fields[name].sel(set="1").values).sum() > 10, name
        np.testing.assert_array_equal(
            fields[name].sel(set="similar").values, fields[name].sel(set="1").values
        )
    for row in field_differences(fields, "1"):
        assert all(row[f"{field}_difference"] == 0.0 for field in COMPARED_FIELDS), row


def test_two_campaigns_of_one_dimensionless_problem_share_the_packing_and_the_run(tmp_path):
    """A campaign at a quarter of the gravity, every Young's modulus over 4 and the speed
    halved is the reference campaign's problem: asked to share its packing
    (``packing_seed: replicate``), its run is the reference's in the law's units, bit for bit.
    """
    reference = copy.deepcopy(TINY_CONFIG)
    reference.update(campaign="earth", packing_seed="replicate")
    reference["vehicle"]["sets"] = [{"name": "1", "r": 1, "s": 1}]
    reference["simulation"].update(drive={"tau": 1.0}, steady_start={"tau": 0.3}, threads=1)
    reference["simulation"]["early_stop"]["enabled"] = False
    quarter = copy.deepcopy(config_module.validate(reference))
    quarter.update(
        campaign="quarter", gravity=Q * reference["gravity"], rpm=[Q**0.5 * rpm for rpm in reference["rpm"]]
    )
    for body in ("grain", "wheel"):
        quarter["material"][body]["young"] *= Q
    run = "runs/set1_speed1_seed1/summary.json"
    for config in (reference, quarter):
        path = write_config(tmp_path / f"{config['campaign']}.yaml", config)
        result = snakemake(tmp_path, path, f"results/{config['campaign']}/{run}")
        assert result.returncode == 0, result.stderr[-3000:]
    runs = {name: tmp_path / "results" / name / "runs" / "set1_speed1_seed1" for name in ("earth", "quarter")}
    series = {name: read_series(folder / "timeseries.csv") for name, folder in runs.items()}
    assert len(series["earth"]) > 20 and len(series["quarter"]) == len(series["earth"])
    for name, factor in FACTORS.items():
        scaled = factor * series["earth"][name].to_numpy()
        mismatch = np.flatnonzero(series["quarter"][name].to_numpy() != scaled)
        assert mismatch.size == 0, f"{name} differs first at sample {mismatch[:1]}"
    beds = {
        name: json.loads(next((tmp_path / "results" / name / "beds").glob("*/bed.json")).read_text())
        for name in runs
    }
    for key in ("porosity", "surface_z", "clumps", "packing_porosity"):
        assert beds["quarter"][key] == beds["earth"][key], key
