"""Config validation (analysis.campaign.config, .checks) and expansion (analysis.campaign.expand)."""

import copy
import math
import subprocess
import sys

import pytest

from analysis.campaign import checks as config_checks
from analysis.campaign import config as config_module
from analysis.campaign import expand as campaign
from analysis.campaign.resources import Resources
from analysis.core import laws as gsl
from tests.helpers import ROOT, write_config


def expand(config):
    return campaign.expand(config_module.validate(config))


def test_defaults_are_filled_and_material_is_bp1(tiny_config):
    del tiny_config["material"]
    config = config_module.validate(tiny_config)
    assert config["material"]["grain"] == {"density": 3150, "young": 7.3e7, "poisson": 0.25}
    assert config["material"]["grain_wheel"]["friction"] == 0.57
    assert config["material"]["clumps"]["bisphere_fraction"] == 0.5
    assert config["simulation"]["threads"] == 1
    assert config_checks.set_scalars(config, 1) == {"r": 1, "s": 1.4, "q": 1.0}


def test_yaml11_exponent_strings_are_numbers(tiny_config):
    tiny_config["material"]["grain"]["young"] = "7.3e6"
    assert config_module.validate(tiny_config)["material"]["grain"]["young"] == 7.3e6


@pytest.mark.parametrize(
    ("mutate", "key"),
    [
        (lambda c: c.update(unknown_key=1), "(top level)"),
        (lambda c: c["vehicle"].update(mass=-1.0), "vehicle.mass"),
        (lambda c: c["vehicle"].update(mass="heavy"), "vehicle.mass"),
        (lambda c: c.update(rpm=[]), "rpm"),
        (lambda c: c["vehicle"]["sets"][1].update(r=0), "vehicle.sets[1].r"),
        (lambda c: c["vehicle"]["sets"][1].update(name="has space"), "vehicle.sets[1].name"),
        (lambda c: c.update(campaign="../escape"), "campaign"),
        (lambda c: c["vehicle"].pop("diameter"), "vehicle"),
        (lambda c: c["material"]["grain"].update(poisson=0.7), "material.grain.poisson"),
        (lambda c: c["vehicle"].update(outline={"type": "straight_grousers", "count": 8}), "vehicle.outline"),
    ],
)
def test_schema_errors_name_the_key(tiny_config, mutate, key):
    mutate(tiny_config)
    with pytest.raises(config_module.ConfigError) as info:
        config_module.validate(tiny_config)
    assert f"config key {key}" in str(info.value)


@pytest.mark.parametrize(
    ("mutate", "key"),
    [
        (lambda c: c["vehicle"]["sets"][1].update(width=0.025), "vehicle.sets[1].width"),
        (lambda c: c["vehicle"]["sets"][0].update(r=2), "vehicle.sets[0]"),
        (lambda c: c["vehicle"]["sets"][1].update(name="1"), "vehicle.sets"),
        (lambda c: c["material"]["clumps"].update(bisphere_fraction=0.7), "material.clumps"),
        (lambda c: c["bed"].update(width=0.05), "bed.width"),
        (lambda c: c["bed"].update(length=0.1), "bed.length"),
        (lambda c: c["bed"].update(depth=0.02), "bed.depth"),
        (lambda c: c.update(design=[{"set": "heavy", "width": 0.03}]), "design[0].width"),
        (lambda c: c.update(design=[{"set": "nope"}]), "design[0].set"),
    ],
)
def test_semantic_errors_name_the_key(tiny_config, mutate, key):
    mutate(tiny_config)
    with pytest.raises(config_module.ConfigError) as info:
        expand(tiny_config)
    assert f"config key {key}" in str(info.value)


def test_set_geometry_is_derived_by_the_law(tiny_config):
    tiny_config["vehicle"]["sets"].append({"name": "big-lunar", "r": 1.2, "s": 1.5, "q": 1 / 6})
    tiny_config["bed"].update(length=0.3, width=0.12)
    tiny_config["rpm"] = [20, 40]
    c = expand(tiny_config)
    run = c.runs["setbig-lunar_speed2_seed1"]
    law = gsl.scale_wheel(
        diameter=0.07,
        width=0.025,
        mass=0.5,
        omega=gsl.rpm_to_rad_per_s(40),
        gravity=9.81,
        r=1.2,
        s=1.5,
        q=1 / 6,
    )
    for key in ("diameter", "width", "mass", "omega"):
        assert math.isclose(run["vehicle"][key], law[key], rel_tol=1e-12), key
    assert math.isclose(run["gravity"], law["gravity"], rel_tol=1e-12)
    # Sampling interval is the same dimensionless interval in every set.
    tau = gsl.dimensionless_time(
        time=run["drive"]["sample_interval"], gravity=run["gravity"], length=run["vehicle"]["diameter"]
    )
    assert math.isclose(tau, c.config["simulation"]["sample_interval_tau"], rel_tol=1e-12)


def test_grouser_outline_scales_with_r(tiny_config):
    tiny_config["vehicle"]["outline"] = {
        "type": "straight_grousers",
        "count": 8,
        "height": 0.004,
        "thickness": 0.002,
    }
    tiny_config["vehicle"]["sets"][1].update(r=1.1, s=1.4)
    tiny_config["bed"]["length"] = 0.3
    c = expand(tiny_config)
    outline = c.runs["setheavy_speed1_seed1"]["vehicle"]["outline"]
    assert outline == {
        "type": "straight_grousers",
        "count": 8,
        "height": pytest.approx(0.0044),
        "thickness": pytest.approx(0.0022),
    }


def test_beds_are_shared_per_gravity_and_seed(tiny_config):
    tiny_config["rpm"] = [10, 20, 30]
    tiny_config["seeds"] = [3, 4]
    tiny_config["vehicle"]["sets"] = [
        {"name": "1", "r": 1, "s": 1},
        {"name": "heavy", "r": 1, "s": 1.4},
        {"name": "moon", "r": 1, "s": 1, "q": 1 / 6},
    ]
    c = expand(tiny_config)
    assert len(c.runs) == 3 * 3 * 2
    assert len(c.beds) == 2 * 2  # two gravities x two seeds, not one per run
    assert {c.runs[r]["bed_id"] for r in c.runs if c.runs[r]["set"] == "heavy"} == {
        b for b in c.beds if b.startswith("g9.81")
    }
    assert sorted({r["seed"] for r in c.runs.values()}) == [3, 4]


def test_bed_seeds_are_derived_from_material_box_and_replicate_only(tiny_config):
    tiny_config["seeds"] = 2
    tiny_config["vehicle"]["sets"].append({"name": "moon", "r": 1, "s": 1, "q": 1 / 6})
    c = expand(config_module.validate(tiny_config))
    by_replicate: dict[int, set[int]] = {}
    for bed in c.beds.values():
        by_replicate.setdefault(bed["replicate"], set()).add(bed["seed"])
    # One packing seed per replicate, shared by both gravities; replicates differ.
    assert all(len(seeds) == 1 for seeds in by_replicate.values())
    assert by_replicate[1] != by_replicate[2]
    assert all(run["bed_seed"] == c.beds[run["bed_id"]]["seed"] for run in c.runs.values())
    again = expand(config_module.validate(copy.deepcopy(tiny_config)))
    assert {b: v["seed"] for b, v in again.beds.items()} == {b: v["seed"] for b, v in c.beds.items()}
    tiny_config["bed"]["length"] = 0.25
    moved = expand(config_module.validate(tiny_config))
    assert {v["seed"] for v in moved.beds.values()}.isdisjoint({v["seed"] for v in c.beds.values()})
    tiny_config["bed"]["length"] = 0.24
    tiny_config["rpm"] = [20]  # run parameters and clearances do not touch the packing
    tiny_config["bed"]["clearance"]["ends"] = 0.2
    assert {v["seed"] for v in expand(config_module.validate(tiny_config)).beds.values()} == {
        v["seed"] for v in c.beds.values()
    }


def test_a_replicate_seed_is_the_same_whatever_the_material_gravity_or_box(tiny_config):
    def seeds(config: dict) -> dict[int, int]:
        return {bed["replicate"]: bed["seed"] for bed in expand(config_module.validate(config)).beds.values()}

    tiny_config["seeds"] = 2
    by_material = seeds(tiny_config)
    tiny_config["packing_seed"] = "replicate"
    shared = seeds(tiny_config)
    other = copy.deepcopy(tiny_config)
    other["material"]["grain"]["young"] *= 6
    other["material"]["grain"]["density"] = 2600
    other["gravity"] = 1.62
    other["bed"]["width"] = 0.12
    assert seeds(other) == shared and shared[1] != shared[2]
    other["packing_seed"] = "material"
    assert set(seeds(other).values()).isdisjoint(by_material.values())
    # The default keeps the seeds campaigns had before the option existed.
    assert by_material == {1: 1136201259, 2: 3679349415}


def test_a_similar_set_scales_both_stiffnesses_with_gravity_and_shares_the_packing(tiny_config):
    import re

    tiny_config["vehicle"]["sets"] = [
        {"name": "1", "r": 1, "s": 1},
        {"name": "moon", "r": 1, "s": 1, "q": 0.25},
        {"name": "moon-similar", "r": 1, "s": 1, "q": 0.25, "stiffness": "similar"},
    ]
    c = expand(tiny_config)
    runs = {run["set"]: run for run in c.runs.values()}
    grain, wheel = (tiny_config["material"].get(k, {}).get("young") for k in ("grain", "wheel"))
    reference = runs["1"]["material"]
    assert runs["moon"]["material"] == reference and runs["moon"]["stiffness"] == "material"
    similar = runs["moon-similar"]["material"]
    assert similar["grain"]["young"] == 0.25 * reference["grain"]["young"] == 0.25 * grain
    assert similar["wheel"]["young"] == 0.25 * reference["wheel"]["young"]
    assert wheel is None or reference["wheel"]["young"] == wheel
    assert {k: v for k, v in similar.items() if k not in ("grain", "wheel")} == {
        k: v for k, v in reference.items() if k not in ("grain", "wheel")
    }
    # On a fixed bed its own bed (the bed's contacts carry the stiffness), settled from the same
    # generated packing as the others.
    beds = {name: run["bed_id"] for name, run in runs.items()}
    assert len(set(beds.values())) == 3 and re.fullmatch(campaign.BED_ID_PATTERN, beds["moon-similar"])
    assert c.beds[beds["moon-similar"]]["material"] == similar
    assert len({c.beds[b]["seed"] for b in beds.values()}) == 1
    rows = {row["set"]: row for row in c.run_rows()}
    assert (
        rows["moon-similar"]["stiffness"] == "similar" and rows["moon-similar"]["grain_young"] == 0.25 * grain
    )
    # On a treadmill (a bed is its grains' places only, its contacts laid anew by the run) the
    # similar set drives on the reference's own bed, settled at g with the unscaled material.
    tiny_config["bed"].update(mode="treadmill", tile_length=0.06, length=0.3)
    c = expand(tiny_config)
    runs = {run["set"]: run for run in c.runs.values()}
    assert runs["moon-similar"]["bed_id"] == runs["1"]["bed_id"] != runs["moon"]["bed_id"]
    assert len(c.beds) == 2 and c.beds[runs["1"]["bed_id"]]["gravity"] == tiny_config["gravity"]
    assert c.beds[runs["1"]["bed_id"]]["material"] == reference
    assert runs["moon-similar"]["material"] == similar and runs["moon-similar"]["gravity"] == 0.25 * 9.81


def test_similar_stiffness_is_refused_where_the_grains_would_need_scaling_too(tiny_config):
    tiny_config["vehicle"]["sets"][1].update(r=2, stiffness="similar")
    with pytest.raises(config_module.ConfigError, match=r"vehicle\.sets\[1\]\.stiffness: .* r = 1"):
        expand(tiny_config)


def test_a_set_may_change_the_material_and_a_changed_bed_gets_its_own_packing(tiny_config):
    tiny_config["vehicle"]["sets"][1]["material"] = {"grain_wheel": {"friction": 0.3}}
    c = expand(tiny_config)
    runs = {run["set"]: run for run in c.runs.values()}
    changed, reference = runs["heavy"]["material"], runs["1"]["material"]
    assert changed["grain_wheel"] == {**reference["grain_wheel"], "friction": 0.3}
    assert changed["grain"] == reference["grain"]
    # The vehicle's material is not the bed's: the same bed, the same packing.
    assert runs["heavy"]["bed_id"] == runs["1"]["bed_id"]
    tiny_config["vehicle"]["sets"][1]["material"] = {"grain_grain": {"friction": 0.3}}
    runs = {run["set"]: run for run in expand(tiny_config).runs.values()}
    assert runs["heavy"]["bed_id"] != runs["1"]["bed_id"]
    assert runs["heavy"]["bed_seed"] != runs["1"]["bed_seed"]
    tiny_config["vehicle"]["sets"][1]["material"] = {"grain_wheel": {"friction": -1}}
    with pytest.raises(
        config_module.ConfigError, match=r"vehicle\.sets\[1\]\.material\.grain_wheel\.friction"
    ):
        expand(tiny_config)


def test_seed_count_means_one_to_n(tiny_config):
    tiny_config["seeds"] = 3
    assert campaign.seeds_of(config_module.validate(tiny_config)) == [1, 2, 3]


def test_report_options_do_not_change_run_parameters(tiny_config):
    before = expand(tiny_config).runs
    tiny_config["report"] = {"sinkage_criterion_grains": 3, "figure_formats": ["png"]}
    assert expand(tiny_config).runs == before


def test_default_verify_and_paper_configs_are_valid():
    for name in ("config.yaml", "verify.yaml", "paper-gsl.yaml"):
        c = campaign.load(ROOT / "config" / name)
        assert c.runs and c.beds


def test_campaign_cli_reports_bad_file(tmp_path, tiny_config):
    tiny_config["vehicle"]["mass"] = -3
    path = write_config(tmp_path / "bad.yaml", tiny_config)
    result = subprocess.run(
        [sys.executable, "-m", "workflows.describe", "check", str(path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert "vehicle.mass" in result.stderr


def test_longest_runs_are_scheduled_first(tiny_config):
    tiny_config["vehicle"]["sets"].append({"name": "moon", "r": 1, "s": 1, "q": 1 / 6})
    c = expand(tiny_config)
    resources = Resources(c)
    assert resources.run_priority("setmoon_speed1_seed1") > resources.run_priority("setheavy_speed1_seed1")
    lunar_bed = c.runs["setmoon_speed1_seed1"]["bed_id"]
    earth_bed = c.runs["set1_speed1_seed1"]["bed_id"]
    assert Resources(c).bed_priority(lunar_bed) > Resources(c).bed_priority(earth_bed)


def test_bihelix_outline_scales_lengths_but_not_angles(tiny_config):
    tiny_config["vehicle"]["outline"] = {
        "type": "bihelix",
        "windings": 4,
        "height": 0.004,
        "thickness": 0.002,
        "sweep": 0.6,
    }
    tiny_config["vehicle"]["sets"][1].update(r=1.1, s=1.4)
    tiny_config["bed"]["length"] = 0.3
    c = expand(tiny_config)
    outline = c.runs["setheavy_speed1_seed1"]["vehicle"]["outline"]
    assert outline["height"] == pytest.approx(0.0044) and outline["thickness"] == pytest.approx(0.0022)
    assert (outline["sweep"], outline["band"], outline["windings"]) == (0.6, 0.2, 4)


def test_screw_sets_are_derived_by_the_helical_law(tiny_screw_config):
    tiny_screw_config["vehicle"]["sets"].append({"name": "big-moon", "a": 1.2, "b": 1.5, "c": 1 / 6})
    tiny_screw_config["bed"].update(length=0.4, width=0.2)
    c = expand(tiny_screw_config)
    run = c.runs["setbig-moon_speed1_seed1"]
    law = gsl.scale_screw(
        pitch=0.025,
        r_inner=0.01,
        r_outer=0.02,
        length=0.08,
        mass=1.0,
        omega=gsl.rpm_to_rad_per_s(60),
        gravity=9.81,
        a=1.2,
        b=1.5,
        c=1 / 6,
    )
    for key in ("pitch", "r_inner", "r_outer", "length", "mass", "omega"):
        assert math.isclose(run["vehicle"][key], law[key], rel_tol=1e-12), key
    assert run["vehicle"]["separation"] == pytest.approx(0.045 * 1.2)
    assert run["vehicle"]["flight_thickness"] == pytest.approx(0.003 * 1.2)
    assert run["scalars"] == {"a": 1.2, "b": 1.5, "c": pytest.approx(1 / 6)}
    tau = gsl.dimensionless_time(
        time=run["drive"]["sample_interval"], gravity=run["gravity"], length=run["vehicle"]["pitch"]
    )
    assert math.isclose(tau, c.config["simulation"]["sample_interval_tau"], rel_tol=1e-12)
    rows = c.run_rows()
    assert {"a", "b", "c", "pitch", "length"} <= set(rows[0]) and "r" not in rows[0]


@pytest.mark.parametrize(
    ("mutate", "key"),
    [
        (lambda c: c["vehicle"]["sets"][1].update(r=2), "vehicle.sets[1].r"),
        (lambda c: c["vehicle"]["sets"][1].pop("b"), "vehicle.sets[1]"),
        (lambda c: c["vehicle"]["sets"][1].update(length=0.08), "vehicle.sets[1].length"),
        (lambda c: c["vehicle"].update(r_inner=0.03), "vehicle.r_inner"),
        (lambda c: c["bed"].update(width=0.1), "bed.width"),
    ],
)
def test_screw_config_errors_name_the_key(tiny_screw_config, mutate, key):
    mutate(tiny_screw_config)
    with pytest.raises(config_module.ConfigError) as info:
        expand(tiny_screw_config)
    assert f"config key {key}" in str(info.value)


def test_screw_config_needs_its_geometry(tiny_screw_config):
    del tiny_screw_config["vehicle"]["pitch"]
    with pytest.raises(config_module.ConfigError, match="config key vehicle: 'pitch' is a required property"):
        config_module.validate(tiny_screw_config)


def test_run_and_bed_ids_follow_the_grammar_the_workflow_constrains_them_to(tiny_config):
    import re

    tiny_config["seeds"] = 2
    tiny_config["vehicle"]["sets"].append({"name": "Moon-2", "r": 1, "s": 1, "q": 1 / 6})
    c = expand(config_module.validate(tiny_config))
    assert all(re.fullmatch(campaign.RUN_ID_PATTERN, run_id) for run_id in c.runs)
    assert all(re.fullmatch(campaign.BED_ID_PATTERN, bed_id) for bed_id in c.beds)


def test_cluster_requests_grow_with_work_and_attempt(tiny_config):
    c = expand(config_module.validate(tiny_config))
    run_id = "set1_speed1_seed1"
    resources = Resources(c)
    first, second = resources.run_runtime_minutes(run_id, 1), resources.run_runtime_minutes(run_id, 2)
    assert first >= 1 and second == pytest.approx(2 * first, abs=1)
    assert resources.run_memory_mb(run_id, 2) == pytest.approx(2 * resources.run_memory_mb(run_id, 1), abs=1)
    longer = copy.deepcopy(tiny_config)
    longer["simulation"]["drive"] = {"tau": 30.0}
    assert Resources(expand(config_module.validate(longer))).run_runtime_minutes(run_id, 1) > first
    slower = copy.deepcopy(tiny_config)
    slower["cluster"] = {"sphere_steps_per_second": 1.0e5}
    assert Resources(expand(config_module.validate(slower))).run_runtime_minutes(run_id, 1) > first


def test_windows_in_turns_are_one_dimensionless_window_for_every_set(tiny_config):
    tiny_config["rpm"] = [20, 40]
    tiny_config["vehicle"]["sets"].append({"name": "big-moon", "r": 1.5, "s": 3.375, "q": 1 / 6})
    tiny_config["bed"].update(length=0.5, width=0.2, depth=0.06)
    tiny_config["simulation"].update(drive={"turns": 3.0}, steady_start={"turns": 1.0})
    tiny_config["simulation"]["early_stop"].update(min_window={"turns": 1.5}, check_every={"turns": 0.1})
    c = expand(config_module.validate(tiny_config))
    for speed in (1, 2):
        runs = [r for r in c.runs.values() if r["speed"] == speed]
        for run in runs:
            drive, vehicle = run["drive"], run["vehicle"]
            seconds_per_turn = 2 * math.pi / vehicle["omega"]
            turns = (
                gsl.time_from_dimensionless(
                    tau=drive["drive_tau"], gravity=run["gravity"], length=vehicle["diameter"]
                )
                / seconds_per_turn
            )
            assert turns == pytest.approx(3.0, rel=1e-12)
            for key in ("drive_tau", "steady_start_tau"):
                assert drive[key] == pytest.approx(runs[0]["drive"][key], rel=1e-12), key
            for key in ("min_window_tau", "check_every_tau"):
                assert drive["early_stop"][key] == pytest.approx(
                    runs[0]["drive"]["early_stop"][key], rel=1e-12
                )
    slow, fast = (c.runs[f"set1_speed{k}_seed1"]["drive"]["drive_tau"] for k in (1, 2))
    assert slow == pytest.approx(2 * fast, rel=1e-12)  # a turn at half the speed is twice the time


def test_durations_in_tau_are_passed_as_given(tiny_config):
    c = expand(config_module.validate(tiny_config))
    drive = c.runs["set1_speed1_seed1"]["drive"]
    assert (drive["drive_tau"], drive["steady_start_tau"]) == (3.0, 1.0)
    assert drive["early_stop"]["min_window_tau"] == 0.5 and drive["early_stop"]["check_every_tau"] == 0.25


@pytest.mark.parametrize("duration", [{"turns": 1.0, "tau": 2.0}, {}, {"seconds": 1.0}, {"turns": -1.0}])
def test_a_duration_takes_exactly_one_unit(tiny_config, duration):
    tiny_config["simulation"]["drive"] = duration
    with pytest.raises(config_module.ConfigError, match=r"config key simulation\.drive"):
        config_module.validate(tiny_config)


def test_a_treadmill_bed_settles_periodic_over_the_window_the_runs_drive(tiny_config):
    tiny_config["bed"].update(mode="treadmill", tile_length=0.06, length=0.3)
    c = expand(config_module.validate(tiny_config))
    (bed,) = c.beds.values()
    # The whole window, cut into its five tiles by the runs: not one tile copied five times.
    assert bed["periodic_x"] and bed["bed"]["length"] == 0.3 and bed["bed"]["mode"] == "treadmill"
    run = c.runs["set1_speed1_seed1"]
    assert run["bed"]["length"] == 0.3 and run["bed"]["tile_length"] == 0.06
    fixed = expand(config_module.validate({**tiny_config, "bed": {**tiny_config["bed"], "mode": "fixed"}}))
    assert "periodic_x" not in next(iter(fixed.beds.values()))


@pytest.mark.parametrize(
    ("tile_length", "length"), [(0.07, 0.24), (0.13, 0.26), (0.03, 0.24)], ids=["not whole", "two", "short"]
)
def test_a_treadmill_window_is_three_or_more_whole_tiles_of_three_grains(tiny_config, tile_length, length):
    tiny_config["bed"].update(mode="treadmill", tile_length=tile_length, length=length)
    with pytest.raises(config_module.ConfigError, match=r"config key bed\.tile_length"):
        expand(config_module.validate(tiny_config))


def test_the_field_grid_defaults_to_the_vehicle_kinds_own_in_the_laws_lengths(tiny_config, tiny_screw_config):
    from analysis.core.clumps import mean_grain_size

    def grid_of(config: dict) -> tuple[campaign.Campaign, dict]:
        expanded = campaign.expand(config_module.validate(config))
        grain = mean_grain_size(expanded.config["material"]["clumps"])
        return expanded, campaign.field_grid(expanded.config, expanded.sets, grain)

    wheel, grid = grid_of(tiny_config)
    assert grid == {"x": [-1.0, 1.0], "z": [-0.75, 0.25], "spacing": {"lengths": 0.125}}
    # Derived, not written into the config: every job hashes the same resolved config.
    assert not {"x", "z", "spacing"} & set(wheel.config["fields"])
    tiny_screw_config["vehicle"]["sets"].append({"name": "long", "a": 0.8, "b": 1.0, "c": 1.0})
    tiny_screw_config["bed"]["length"] = 0.6
    screw, grid = grid_of(tiny_screw_config)
    grain = mean_grain_size(screw.config["material"]["clumps"])
    # Every set's whole pontoon and a pitch beyond either end; cells of a grain or more in every set.
    half = max(s["length"] / (2 * s["pitch"]) for s in screw.sets) + 1
    assert grid["x"] == pytest.approx([-half, half])
    assert grid["z"] == pytest.approx(
        [
            -2 * screw.sets[0]["r_outer"] / screw.sets[0]["pitch"],
            screw.sets[0]["r_outer"] / screw.sets[0]["pitch"],
        ]
    )
    smallest_pitch = min(s["pitch"] for s in screw.sets)
    assert grid["spacing"] == {"lengths": pytest.approx(grain / smallest_pitch)}
    for run in screw.runs.values():
        edges = run["fields"]["x_edges"]
        assert edges[1] - edges[0] >= grain * (1 - 1e-9)  # a grain or more, in metres
        assert edges[0] <= -run["vehicle"]["length"] / 2 and edges[-1] >= run["vehicle"]["length"] / 2
    # A key the config gives is kept.
    tiny_screw_config["fields"] = {"spacing": {"lengths": 0.5}}
    _, given = grid_of(tiny_screw_config)
    assert given["spacing"] == {"lengths": 0.5} and given["x"] == grid["x"]
