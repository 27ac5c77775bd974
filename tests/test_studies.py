"""Convergence studies: the axes, the study config, the verdicts, and a tiny study run end to end."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml

from analysis.campaign import config as config_module
from analysis.campaign.config import ConfigError
from analysis.core.clumps import mean_grain_size
from analysis.datasets.cf import checker_failures
from analysis.stats.uncertainty import PairedError, student_t_quantile
from analysis.studies import convergence
from analysis.studies.axes import AXES
from analysis.studies.config import load_study
from tests.helpers import ROOT, TINY_CONFIG, yade_available


def _write_study(tmp_path, base: dict, **study) -> object:
    base = copy.deepcopy(base)
    base["simulation"].setdefault("early_stop", {}).setdefault("enabled", False)
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({"study": "tiny", "base": "base.yaml", **study}))
    return path


def _slab(config: dict) -> dict:
    slab = copy.deepcopy(config)
    slab["bed"].update(lateral="periodic", width=0.0465)
    slab["vehicle"].update(width=0.0465, outline={"type": "smooth"})
    return slab


def test_the_stiffness_axis_scales_every_youngs_modulus_and_nothing_else(tiny_config):
    config = config_module.validate(tiny_config)
    scaled = AXES["stiffness"].apply(config, 6.0)
    for body in ("grain", "wheel"):
        assert scaled["material"][body]["young"] == 6.0 * config["material"][body]["young"]
    scaled["material"]["grain"]["young"] = config["material"]["grain"]["young"]
    scaled["material"]["wheel"]["young"] = config["material"]["wheel"]["young"]
    assert scaled == config


def test_the_grain_size_axis_keeps_the_vehicle_and_a_slab_its_grains_across():
    config = config_module.validate(_slab(TINY_CONFIG))
    finer = AXES["grain_size"].apply(
        config, 2 * config["vehicle"]["diameter"] / mean_grain_size(config["material"]["clumps"])
    )
    assert mean_grain_size(finer["material"]["clumps"]) == pytest.approx(
        mean_grain_size(config["material"]["clumps"]) / 2
    )
    assert finer["vehicle"]["diameter"] == config["vehicle"]["diameter"]
    assert finer["bed"]["width"] == pytest.approx(config["bed"]["width"] / 2)
    assert finer["vehicle"]["mass"] / finer["vehicle"]["width"] == pytest.approx(
        config["vehicle"]["mass"] / config["vehicle"]["width"]
    )
    same = AXES["grain_size"].apply(
        config, config["vehicle"]["diameter"] / mean_grain_size(config["material"]["clumps"])
    )
    assert same == config  # the base's own rung is the base, to the bit


def test_the_slab_width_axis_widens_the_slab_and_wheel_with_m_over_w_kept():
    config = config_module.validate(_slab(TINY_CONFIG))
    grain = mean_grain_size(config["material"]["clumps"])
    wider = AXES["slab_width"].apply(config, 6)
    assert (
        wider["bed"]["width"] == pytest.approx(6 * grain)
        and wider["vehicle"]["width"] == wider["bed"]["width"]
    )
    assert wider["vehicle"]["mass"] / wider["vehicle"]["width"] == pytest.approx(
        config["vehicle"]["mass"] / config["vehicle"]["width"]
    )
    with pytest.raises(ConfigError, match="axis.name: slab_width needs a wheel on a periodic slab"):
        AXES["slab_width"].apply(config_module.validate(TINY_CONFIG), 6)


def test_the_bed_depth_axis_deepens_the_bed_and_nothing_else():
    config = config_module.validate(TINY_CONFIG)
    deeper = AXES["bed_depth"].apply(config, 1.5)
    assert deeper["bed"]["depth"] == pytest.approx(1.5 * config["vehicle"]["diameter"])
    assert {**deeper, "bed": {**deeper["bed"], "depth": config["bed"]["depth"]}} == config
    same = AXES["bed_depth"].apply(config, config["bed"]["depth"] / config["vehicle"]["diameter"])
    assert same == config  # the base's own rung is the base, to the bit
    assert AXES["bed_depth"].limit_of_run(1.5, {}) == pytest.approx(1 / 1.5)


def test_the_coarse_size_factor_axis_regrades_the_bed_and_at_one_makes_it_uniform():
    graded = copy.deepcopy(TINY_CONFIG)
    graded["bed"].update(
        depth=0.12, grading=[{"below": 0.5, "size_factor": 1.5}, {"below": 1.0, "size_factor": 3.0}]
    )
    config = config_module.validate(graded)
    coarser = AXES["coarse_size_factor"].apply(config, 2.0)
    assert [layer["size_factor"] for layer in coarser["bed"]["grading"]] == [2.0, 4.0]
    assert [layer["below"] for layer in coarser["bed"]["grading"]] == [0.5, 1.0]
    uniform = AXES["coarse_size_factor"].apply(config, 1.0)
    assert "grading" not in uniform["bed"] and uniform["bed"]["depth"] == 0.12
    assert {**uniform, "bed": {**uniform["bed"], "grading": config["bed"]["grading"]}} == config
    assert AXES["coarse_size_factor"].increasing is False
    with pytest.raises(ConfigError, match="coarse_size_factor needs a graded bed"):
        AXES["coarse_size_factor"].apply(config_module.validate(TINY_CONFIG), 2.0)


def test_a_study_names_the_offending_key_before_anything_runs(tmp_path):
    with pytest.raises(ConfigError, match=r"study key axis.name"):
        load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "colour", "rungs": [1, 2]}))
    with pytest.raises(ConfigError, match=r"study key axis.rungs"):
        load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "stiffness", "rungs": [1]}))
    with pytest.raises(ConfigError, match=r"rung 3 of axis slab_width: .*periodic slab"):
        load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "slab_width", "rungs": [3, 6]}))
    # A rung the campaign checks refuse (a timestep safety above the schema's maximum) names its key.
    with pytest.raises(
        ConfigError, match=r"rung 5 of axis timestep_safety: config key simulation.timestep_safety"
    ):
        load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "timestep_safety", "rungs": [5, 1]}))


def test_a_study_refuses_rungs_out_of_order_and_runs_that_stop_early(tmp_path):
    with pytest.raises(ConfigError, match=r"study key axis.rungs: stiffness rungs .* must increase"):
        load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "stiffness", "rungs": [6, 1]}))
    with pytest.raises(ConfigError, match=r"timestep_safety rungs .* must decrease"):
        load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "timestep_safety", "rungs": [0.5, 1]}))
    stopping = copy.deepcopy(TINY_CONFIG)
    stopping["simulation"]["early_stop"]["enabled"] = True
    with pytest.raises(ConfigError, match=r"simulation.early_stop.enabled must be false in a study"):
        load_study(_write_study(tmp_path, stopping, axis={"name": "stiffness", "rungs": [1, 6]}))


def test_every_rung_draws_its_packing_by_replicate(tmp_path):
    study = load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "stiffness", "rungs": [1, 4]}))
    seeds = [{bed["replicate"]: bed["seed"] for bed in rung.campaign.beds.values()} for rung in study.rungs]
    assert seeds[0] == seeds[1]
    assert [rung.name for rung in study.rungs] == ["tiny-stiffness1", "tiny-stiffness4"]


def _step(error: float, u: float, seeds: int = 3) -> PairedError:
    return PairedError(error, u, student_t_quantile(0.975, seeds - 1) * u, u, seeds, ())


def test_the_verdict_says_converged_only_when_every_later_interval_is_inside_the_tolerance():
    t = 0.05
    # 4.303 * 0.005 = 0.0215: inside +-5 % with a change of 2 %, outside with 3 %.
    small, big, tiny = _step(0.02, 0.005), _step(0.20, 0.01), _step(0.01, 0.001)
    assert convergence.verdict([big, small], [_step(0.22, 0.01), small], t) == convergence.Verdict(
        "converged", 1
    )
    assert convergence.verdict([tiny, small], [_step(0.03, 0.004), small], t) == convergence.Verdict(
        "converged", 0
    )
    late = _step(0.03, 0.005)
    assert convergence.verdict([tiny, late], [_step(0.04, 0.005), late], t).state == "not converged"
    assert (
        convergence.verdict([_step(0.02, 0.05)], [_step(0.02, 0.05)], t).state == "unresolved"
    )  # noisy seeds


def test_small_steps_the_same_way_do_not_add_up_to_a_converged_verdict():
    step = _step(0.02, 0.002)  # each step inside +-5 %, but 2 % four times over is 8 %
    whole = [_step(0.082, 0.004), _step(0.061, 0.003), _step(0.04, 0.002), step]
    assert convergence.verdict([step] * 4, whole, 0.05) == convergence.Verdict("converged", 2)


def test_one_seed_is_never_converged_nor_resolved():
    for change in (0.035, 0.5):
        one = PairedError(change, 0.0029, math.nan, 0.0029, 1, (change,))
        assert convergence.verdict([one], [one], 0.05).state == "unresolved"


def test_the_fit_to_the_limit_averages_each_seeds_intercept_and_needs_three_rungs():
    x = np.array([[0.02, 0.021], [0.01, 0.011], [0.005, 0.0052]])
    values = np.column_stack([3.0 - 10.0 * x[:, 0], 3.2 - 10.0 * x[:, 1]])
    fit = convergence.fit_to_limit(x, values)
    assert fit is not None and fit.limit == pytest.approx(3.1) and fit.slope == pytest.approx(-10.0)
    assert fit.seeds == 2 and fit.limit_u == pytest.approx(0.1)
    assert fit.limit_ci95 == pytest.approx(student_t_quantile(0.975, 1) * 0.1)
    assert convergence.fit_to_limit(x[:2], values[:2]) is None


def _synthetic_records(study, records, numbers) -> None:
    """A record of each run of ``study``: its law-unit quantities ``numbers(rung, set, seed)``."""
    from analysis.core import laws

    for i, rung in enumerate(study.rungs):
        for run_id, run in rung.campaign.runs.items():
            vehicle, gravity = run["vehicle"], run["gravity"]
            length, mass = vehicle["diameter"], vehicle["mass"]
            value = numbers(i, run["set"], run["seed"])
            scales = {
                "power": mass * gravity * math.sqrt(gravity * length),
                "velocity": math.sqrt(gravity * length),
                "sinkage": length,
            }
            summary = {
                "cpu_time_s": 36.0,
                "sphere_steps_total": 2.0e8,
                "power_n_eff": 30.0,
                "steady": 1,
                "yade_version": "test",
                "git_revision": "r",
                "host": "h",
            }
            for quantity, scale in scales.items():
                summary[f"{quantity}_mean"] = value * scale
                summary[f"{quantity}_se"] = 1e-4 * value * scale
            folder = records / study.name / rung.label / run_id
            folder.mkdir(parents=True)
            (folder / "summary.json").write_text(json.dumps(summary))
            (folder / "run.params.json").write_text(json.dumps(run))
            overlap = 0.01 / rung.value * run["grain_size"]
            (folder / "bed.json").write_text(
                json.dumps(
                    {"grain_contacts": {"mean_overlap": overlap}, "porosity": 0.6, "sphere_steps": 1.0e8}
                )
            )
    assert laws.power_number(
        power=scales["power"], mass=mass, gravity=gravity, length=length
    ) == pytest.approx(1.0)


def test_a_study_dataset_gives_the_known_changes_errors_limit_and_verdict_of_its_records(tmp_path):
    from analysis.studies.dataset import converged_record, study_dataset
    from analysis.studies.page import page

    base = copy.deepcopy(TINY_CONFIG)
    base["seeds"] = 3
    base["vehicle"]["sets"] = [{"name": "1", "r": 1, "s": 1}, {"name": "heavy", "r": 1, "s": 1.4}]
    study = load_study(_write_study(tmp_path, base, axis={"name": "stiffness", "rungs": [1, 4, 16]}))
    # Each rung's value a line in the limit variable (the overlap over d: 0.01 / rung), times a
    # packing factor of the seed; the heavy set 20 % above the reference everywhere.
    packing = {1: 0.97, 2: 1.0, 3: 1.04}
    x = [0.01, 0.0025, 0.000625]

    def numbers(i, name, seed):
        return (1.12 - 2.0 * x[i]) * packing[seed] * (1.2 if name == "heavy" else 1.0)

    records = tmp_path / "records"
    _synthetic_records(study, records, numbers)
    ds = study_dataset(study, records / study.name)
    reference = ds.sel(set="1", speed=1)
    line = [1.12 - 2.0 * v for v in x]
    for number in ("power_number", "velocity_number", "sinkage_number"):
        changes = reference[f"{number}_change"].values
        np.testing.assert_allclose(changes, [line[1] / line[0] - 1, line[2] / line[1] - 1], rtol=1e-9)
        # The packing factor is shared by the rungs: paired, it cancels, and the interval is the runs' own.
        assert float(reference[f"{number}_change_ci95"].max()) < 1e-3
        np.testing.assert_allclose(ds[f"{number}_error"].sel(set="heavy", speed=1).values, 0.2, rtol=1e-9)
        assert float(reference[f"{number}_converged_from"]) == 1.0
        assert str(reference[f"{number}_verdict"].values) == "converged within ±5 % from stiffness1"
        assert float(reference[f"{number}_limit"]) == pytest.approx(1.12 * np.mean(list(packing.values())))
        assert float(reference[f"{number}_limit_ci95"]) > 0
    np.testing.assert_allclose(reference["limit_variable"].mean("seed").values, x)
    kappa = reference["kappa"].mean("seed").values
    np.testing.assert_allclose(kappa / kappa[0], [1, 4, 16])
    # A run's work, its bed's included, per effective sample of the power: (2e8 + 1e8) / 30.
    np.testing.assert_allclose(ds["sphere_steps_per_sample"].values, 1.0e7)
    record = converged_record(study, ds)
    assert record["converged_from"] == pytest.approx(record["rungs"][0]) and record["axis"] == "stiffness"
    written = tmp_path / "study.nc"
    from analysis.datasets.summary import write_netcdf

    write_netcdf(ds, written)
    assert checker_failures(written) == []
    text = page(ds, command="make study STUDY=x.yaml", figure_path="x.png")
    assert "stiffness4 → stiffness16" in text and "+20.0 % ±" in text


pytestmark_yade = pytest.mark.skipif(not yade_available(), reason="YADE not installed")


@pytest.mark.yade
@pytestmark_yade
def test_a_tiny_study_runs_end_to_end_records_its_runs_and_runs_nothing_twice(tmp_path):
    base = copy.deepcopy(TINY_CONFIG)
    # One seed and the reference alone: the statistics of seeds and scaled sets are checked on
    # synthetic records above; this checks the machinery on real runs.
    base["seeds"] = 1
    base["vehicle"]["sets"] = [{"name": "1", "r": 1, "s": 1}]
    base["simulation"].update(drive={"tau": 1.0}, steady_start={"tau": 0.3}, threads=1)
    base["simulation"]["early_stop"]["enabled"] = False
    base["fields"] = {"enabled": False}
    path = _write_study(
        tmp_path, base, axis={"name": "stiffness", "rungs": [1, 4]}, description="A tiny study."
    )
    records = tmp_path / "records"
    command = [sys.executable, "-m", "workflows.study", "run", str(path), "--cores", "2"]
    command += ["--workdir", str(tmp_path), "--records", str(records)]
    first = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)
    assert first.returncode == 0, first.stderr[-3000:]
    recorded = sorted(p.parent.relative_to(records).as_posix() for p in records.glob("tiny/*/*/summary.json"))
    assert recorded == ["tiny/stiffness1/set1_speed1_seed1", "tiny/stiffness4/set1_speed1_seed1"]
    out = tmp_path / "results" / "studies" / "tiny"
    assert checker_failures(out / "study.nc") == []
    with xr.open_dataset(out / "study.nc") as ds:
        ds = ds.load()
    assert list(ds["rung"].values) == [1.0, 4.0] and ds.attrs["axis"] == "stiffness"
    reference = ds.sel(set="1", speed=1)
    # kappa is the rung's factor times the base's; stiffer grains overlap less.
    assert float(reference["kappa"].sel(rung=4.0).mean()) == pytest.approx(
        4 * float(reference["kappa"].sel(rung=1.0).mean())
    )
    overlap = reference["limit_variable"].mean("seed")
    assert float(overlap.sel(rung=4.0)) < float(overlap.sel(rung=1.0))
    for number in ("power_number", "velocity_number", "sinkage_number"):
        runs = reference[f"{number}_mean"].values
        assert np.isfinite(runs).all()
        # The change is the paired ratio of the two rungs' seed means, less one.
        expected = runs[1].mean() / runs[0].mean() - 1
        assert float(reference[f"{number}_change"].isel(step=0)) == pytest.approx(expected, rel=1e-12)
        # One seed leaves the packing spread unknown: no interval, and never a verdict but unresolved.
        assert math.isnan(float(reference[f"{number}_change_ci95"].isel(step=0)))
        assert str(reference[f"{number}_verdict"].values).startswith("unresolved")
    # A finished study records the range it found converged (none here: one seed tells nothing).
    converged = json.loads((records / "tiny" / "converged.json").read_text())
    assert converged["axis"] == "stiffness" and len(converged["rungs"]) == 2
    assert converged["rungs"][1] == pytest.approx(4 * converged["rungs"][0])
    page = (out / "index.md").read_text()
    assert (
        "A tiny study." in page
        and "stiffness1 → stiffness4" in page
        and (out / "tiny.png").stat().st_size > 0
    )
    status = subprocess.run(
        [
            sys.executable,
            "-m",
            "workflows.study",
            "status",
            str(path),
            "--workdir",
            str(tmp_path),
            "--records",
            str(records),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert status.returncode == 0 and "tiny-stiffness4: 1 of 1 runs recorded" in status.stdout, status.stderr
    # Everything is recorded: a second run runs no rung (and a fresh work folder needs none).
    again = subprocess.run(
        [*command[:-4], "--workdir", str(tmp_path / "elsewhere"), "--records", str(records)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert again.returncode == 0, again.stderr[-3000:]
    assert again.stdout.count("every run recorded") == 2 and "run(s) to run" not in again.stdout
    # A record made with other run parameters is refused, naming them.
    params = records / "tiny" / "stiffness4" / "set1_speed1_seed1" / "run.params.json"
    changed = json.loads(params.read_text())
    changed["rpm"] = 31
    params.write_text(json.dumps(changed))
    refused = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)
    assert refused.returncode != 0 and "recorded with other run parameters (rpm)" in refused.stderr


def _converged(records, **fields) -> None:
    record = {
        "study": "stiffness",
        "axis": "stiffness",
        "rungs": [1.9e3, 1.14e4, 6.86e4],
        "converged_from": 1.1e4,
        "tolerance": 0.05,
        "verdicts": ["power_number: converged within ±5% from stiffness6"],
        "date": "2026-12-25",
        "git_revision": "abc",
        **fields,
    }
    (records / record["study"]).mkdir(parents=True, exist_ok=True)
    (records / record["study"] / "converged.json").write_text(json.dumps(record))


def test_a_campaign_softer_than_a_studys_converged_range_is_flagged_and_a_stiffer_one_is_not(
    tmp_path, monkeypatch, capsys
):
    from analysis.campaign import converged_ranges
    from analysis.campaign.expand import load
    from workflows import describe

    _converged(tmp_path)
    # E / (rho g l) 1.9e3 on Earth and in its control, 1.14e4 on the Moon.
    campaign = load(ROOT / "config" / "config.yaml")
    notes = converged_ranges.convergence_notes(campaign.config, campaign.sets, tmp_path)
    assert len(notes) == 1
    assert "1 1.91e+03" in notes[0] and "moon-similar 1.91e+03" in notes[0] and "moon 1" not in notes[0]
    assert "study stiffness (2026-12-25, docs/studies/stiffness.md)" in notes[0]
    assert "at least 1.1e+04" in notes[0]
    stiff = copy.deepcopy(campaign.config)
    for body in ("grain", "wheel"):
        stiff["material"][body]["young"] *= 6
    stiffer = load_config_dict(stiff)
    assert converged_ranges.convergence_notes(stiffer.config, stiffer.sets, tmp_path) == []
    _converged(tmp_path, converged_from=None, verdicts=["power_number: not converged"])
    (note,) = converged_ranges.convergence_notes(stiffer.config, stiffer.sets, tmp_path)
    assert "found no converged rung up to 6.86e+04" in note
    # describe check says the same, before anything runs.
    monkeypatch.setattr(converged_ranges, "RECORDS", tmp_path)
    assert describe.main(["check", str(ROOT / "config" / "config.yaml")]) == 0
    assert "note: grain stiffness at the vehicle's scale E / (rho g l)" in capsys.readouterr().out


def load_config_dict(config: dict):
    from analysis.campaign.expand import expand

    return expand(config_module.validate(config))


def _record(folder, run: dict, *, summary: dict | None = None, bed: bool = True) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "run.params.json").write_text(json.dumps({**run, "git_revision": "elsewhere"}))
    if bed:
        (folder / "bed.json").write_text("{}")
    (folder / "summary.json").write_text(json.dumps(summary or {"power_mean": 1.0}))


def test_a_rung_run_recorded_by_another_study_is_reused_only_whole_successful_and_the_same(tmp_path):
    from workflows import study as study_driver

    study = load_study(_write_study(tmp_path, TINY_CONFIG, axis={"name": "stiffness", "rungs": [1, 4]}))
    records = tmp_path / "records"
    base, stiffer = study.rungs
    (run_id, run), *_ = base.campaign.runs.items()
    _record(records / "other" / "whatever" / run_id, run)  # the same run, recorded by another study
    partial_id, partial_run = list(stiffer.campaign.runs.items())[0]
    _record(records / "third" / "x" / partial_id, partial_run, bed=False)  # not whole: never taken
    failed_id, failed_run = list(stiffer.campaign.runs.items())[1]
    _record(records / "third" / "y" / failed_id, failed_run, summary={"status": "failed", "reason": "boom"})
    different = {**run, "rpm": 31}
    _record(records / "fourth" / "z" / list(base.campaign.runs)[1], different)  # other parameters
    reused = study_driver.reuse_recorded(study, records)
    assert reused == [f"stiffness1/{run_id} from other/whatever/{run_id}"]
    pending = study_driver.pending_runs(study, records)
    assert run_id not in pending["stiffness1"] and len(pending["stiffness1"]) == len(base.campaign.runs) - 1
    assert pending["stiffness4"] == list(stiffer.campaign.runs)
    # A half-written record of the study itself is removed and its run counted as pending.
    half = study_driver.record_folder(records, study, "stiffness4", partial_id)
    _record(half, partial_run, bed=False)
    assert partial_id in study_driver.pending_runs(study, records)["stiffness4"] and not half.exists()
