"""End to end: a tiny campaign through Snakemake with real YADE, then checks on what it produced."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from analysis.campaign.expand import run_outputs
from analysis.core import laws as gsl
from analysis.core.run_summary import MACHINE_DEPENDENT_KEYS
from analysis.core.series_files import read_arrays
from analysis.datasets import cf
from tests.helpers import UNEXPLAINED_LAST_BIT, module, snakemake, yade_available

pytestmark = [pytest.mark.yade, pytest.mark.skipif(not yade_available(), reason="YADE not installed")]


def test_summary_dataset(tiny_campaign):
    _, _, results = tiny_campaign
    with xr.open_dataset(results / "summary.nc") as ds:
        assert dict(ds.sizes) == {"set": 2, "speed": 1, "seed": 1}
        for name, var in {**ds.data_vars, **ds.coords}.items():
            assert var.attrs.get("long_name"), name
            assert var.dtype.kind in "OUS" or var.attrs.get("units"), name  # a name has no unit
        power = ds["power_mean"].values
        assert np.all(np.isfinite(power)) and np.all(power > 0)
        assert np.all(ds["velocity_mean"].values > 0), "wheels must move forward"
        assert np.all(ds["power_se"].values > 0)
        assert ds.attrs["yade_version"] == "2023.02a"
        assert len(ds.attrs["config_hash"]) == 64
        assert ds.attrs["git_revision"]
    with xr.open_dataset(results / "timeseries.nc") as ts:
        assert ts.sizes["run"] == 2
        assert ts["power"].attrs["units"] == "W"
        x = ts["x"].isel(run=0).values
        x = x[np.isfinite(x)]
        assert x[-1] > x[0], "the wheel advanced during the run"


def test_errors_are_the_law_applied_to_the_reference(tiny_campaign):
    _, _, results = tiny_campaign
    with xr.open_dataset(results / "summary.nc") as ds, xr.open_dataset(results / "errors.nc") as err:
        ref = ds.sel(set="1", speed=1, seed=1)
        heavy = ds.sel(set="heavy", speed=1, seed=1)
        p_pred, v_pred = gsl.predict_wheel(
            power=float(ref["power_mean"]), velocity=float(ref["velocity_mean"]), r=1, s=1.4, q=1
        )
        row = err.sel(set="heavy", speed=1)
        assert float(row["power_predicted"]) == pytest.approx(p_pred, rel=1e-12)
        assert float(row["velocity_predicted"]) == pytest.approx(v_pred, rel=1e-12)
        expected = 100 * gsl.prediction_error(measured=float(heavy["power_mean"]), predicted=p_pred)
        assert float(row["power_error"]) == pytest.approx(expected, rel=1e-9)
        assert float(row["power_error_u"]) > 0
        assert err["power_error"].attrs["units"] == "percent"
    csv = (results / "errors.csv").read_text().splitlines()
    assert csv[0].startswith("set,speed") and len(csv) == 2


def test_the_validity_map_of_a_real_campaign_draws_its_error_table(tiny_campaign):
    from tests.helpers import assert_map_matches

    _, _, results = tiny_campaign
    with xr.open_dataset(results / "summary.nc") as summary, xr.open_dataset(results / "errors.nc") as table:
        assert_map_matches(summary.load(), table.load())
        assert np.isfinite(table["grain_to_length"]).all() and np.isfinite(table["froude_number"]).all()
    assert (results / "report" / "figures" / "validity_map.pdf").stat().st_size > 0
    assert "comparisons are valid by every criterion" in (results / "report" / "index.html").read_text()


def test_the_split_half_check_reads_every_finished_run(tiny_campaign):
    from studies.split_halves import split_half_table

    _, _, results = tiny_campaign
    lines, found = split_half_table(results)
    assert [line.split()[0] for line in lines] == ["set1_speed1_seed1", "setheavy_speed1_seed1"]
    assert all(len(values) == 2 and np.isfinite(values).all() for values in found.values())


def test_report_is_self_contained(tiny_campaign):
    _, _, results = tiny_campaign
    index = (results / "report" / "index.html").read_text()
    assert "data:image/png;base64," in index
    # Nothing is fetched from elsewhere: every image is embedded, no external script or style.
    assert not re.search(r"""(src|href)=["'](https?:)?//""", index)
    assert "<script" not in index
    assert (results / "report" / "figures" / "predicted_vs_measured.pdf").stat().st_size > 0
    assert (results / "report" / "figures" / "error_vs_rpm.png").stat().st_size > 0
    assert "seth" not in index or "heavy" in index
    runs = (results / "report" / "runs.html").read_text()
    assert runs.count("<img") == 2


def test_the_campaign_bins_its_fields_into_a_cf_dataset_and_a_fields_page(tiny_campaign):
    _, _, results = tiny_campaign
    with xr.open_dataset(results / "fields.nc") as ds:
        ds = ds.load()
    assert ds.attrs["Conventions"] == "CF-1.8" and ds.attrs["config_hash"]
    assert ds["field_samples"].dtype == np.int32 and (ds["field_samples"] >= 15).all()
    assert dict(ds.sizes)["x"] > 4 and dict(ds.sizes)["angle"] == 72
    pressure = ds["mean_pressure"].values
    assert np.isfinite(pressure).sum() > 10 and np.nanmedian(pressure) > 0  # compression positive
    # The rim's share of the load is checked in tests/test_fields.py (at the calibrated step);
    # here that the dataset carries both.
    assert (ds["measured_load"] > 0).all() and (ds["rim_load"] > 0).all()
    # The wheel stirs the bed to some depth under its surface, within the grid; the bed is uniform.
    assert (ds["flow_depth"] > 0).all() and (ds["flow_depth"] < -ds["z"].min()).all()
    assert ds["surface_layer_depth"].isnull().all()
    page = (results / "report" / "fields.html").read_text()
    assert "Field-level test of the law" in page and "data:image/png;base64" in page
    assert "Flow depth" in page and "uniform bed" in page
    assert (results / "report" / "figures" / "fields" / "maps_speed1.pdf").exists()
    for run_id in ("set1_speed1_seed1", "setheavy_speed1_seed1"):
        summary = json.loads((results / "runs" / run_id / "summary.json").read_text())
        assert summary["field_samples"] == int(ds["field_samples"].sel(set=run_id[3:].split("_")[0]).item())
        assert 0 < summary["fields_cpu_s"] < summary["attempt_cpu_s"]


@pytest.mark.parametrize("campaign", ["tiny_campaign", "tiny_screw_campaign"])
def test_every_dataset_a_campaign_writes_is_cf18_with_its_provenance(campaign, request):
    results = request.getfixturevalue(campaign)[2]
    written = sorted(results.glob("*.nc"))
    assert {p.name for p in written} >= {"summary.nc", "timeseries.nc", "errors.nc"}
    for path in written:
        assert cf.problems(path) == [], path.name
        assert cf.checker_failures(path) == [], path.name  # the IOOS compliance checker's CF-1.8


def test_snakemakes_own_report_holds_every_figure_with_its_caption(tiny_campaign, tmp_path):
    import zipfile

    from analysis.report import figures

    workdir, config, _ = tiny_campaign
    archive = tmp_path / "report.zip"
    built = snakemake(workdir, config, "--report", str(archive))
    assert built.returncode == 0, built.stderr[-3000:]
    with zipfile.ZipFile(archive) as zipped:
        names = {Path(name).name for name in zipped.namelist()}
        page = zipped.read("report/report.html").decode()
    expected = {f"{stem}.png" for stem in figures.CAMPAIGN_FIGURES}
    expected |= {
        "errors.csv",
        "index.html",
        "fields.html",
        "set1_speed1_seed1.png",
        "setheavy_speed1_seed1.png",
    }
    assert expected <= names, expected - names
    captions = Path(__file__).resolve().parents[1] / "workflows" / "report"
    for caption in captions.glob("*.rst"):
        first_words = " ".join(caption.read_text().split()[:4])
        assert first_words in page, caption.name


def test_runs_log_progress_and_provenance(tiny_campaign):
    _, _, results = tiny_campaign
    log = (results / "logs" / "runs" / "setheavy_speed1_seed1.log").read_text()
    assert "steps/s" in log and "s left" in log
    bench = (results / "benchmarks" / "runs" / "setheavy_speed1_seed1.tsv").read_text()
    assert bench.startswith("s\t")
    import json

    summary = json.loads((results / "runs" / "setheavy_speed1_seed1" / "summary.json").read_text())
    for key in (
        "yade_version",
        "git_revision",
        "seed",
        "threads",
        "host",
        "wall_time_s",
        "spheres",
        "timestep_ratio",
        "bed_porosity",
        "contact_law",
        "sinkage_grains",
        "slip_mean",
    ):
        assert key in summary, key


def test_second_invocation_has_nothing_to_do_and_status_says_done(tiny_campaign):
    workdir, config, _ = tiny_campaign
    again = snakemake(workdir, config)
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr
    status = module("workflows.status", "--configfile", str(config), "--workdir", str(workdir))
    assert status.returncode == 0, status.stderr
    assert "done: 2" in status.stdout and "to run: 0" in status.stdout


def test_an_updated_job_script_re_runs_no_finished_simulation(tiny_campaign, tmp_path):
    """Snakemake's `code` trigger re-runs every job of a rule whose script is newer than its outputs
    (a `git pull`, a checkout, an edited comment): the workflow profile leaves it out."""
    import shutil
    import subprocess

    from tests.helpers import ROOT, SNAKEMAKE

    workdir, config, _ = tiny_campaign
    copy = tmp_path / "workflow"
    copy.mkdir()
    shutil.copy2(ROOT / "Snakefile", copy / "Snakefile")
    for folder in ("workflows", "profiles"):
        shutil.copytree(ROOT / folder, copy / folder, ignore=shutil.ignore_patterns("__pycache__"))
    script = copy / "workflows" / "scripts" / "run_job.py"
    script.write_text(script.read_text() + "# an updated comment: the script is now newer than every run\n")

    def dry_run(*extra: str) -> str:
        command = [SNAKEMAKE, "-s", str(copy / "Snakefile"), "--directory", str(workdir)]
        command += ["--configfile", str(config), "--cores", "2", "--dry-run", *extra]
        result = subprocess.run(command, capture_output=True, text=True, check=False)
        assert result.returncode == 0, result.stderr[-3000:]
        return result.stdout + result.stderr

    assert "Nothing to be done" in dry_run()
    # Under Snakemake's own default triggers the same update would re-run the campaign's runs.
    every_trigger = dry_run("--rerun-triggers", "code", "mtime", "params", "input", "software-env")
    assert re.search(r"rule vehicle_run:", every_trigger) and "Code has changed" in every_trigger


def test_tiny_screw_campaign_runs_end_to_end(tiny_screw_campaign):
    _, _, results = tiny_screw_campaign
    with xr.open_dataset(results / "summary.nc") as ds, xr.open_dataset(results / "errors.nc") as err:
        assert ds.attrs["vehicle_kind"] == "screw"
        assert np.all(ds["power_mean"].values > 0)
        # The vehicle rests on the bed, carrying its weight, before it drives.
        assert np.all(np.abs(ds["lowering_weight_ratio"].values - 1) < 0.1)
        # No assertion on the direction of travel: with 15 mm grains against a 25 mm pitch
        # the flights cannot thread the bed, and the tiny runs' velocity takes either sign
        # from packing to packing (a screw test of physics needs grains well below the pitch).
        ref = ds.sel(set="1", speed=1, seed=1)
        p_pred, v_pred = gsl.predict_screw(
            power=float(ref["power_mean"]), velocity=float(ref["velocity_mean"]), a=1, b=1.1, c=1
        )
        assert float(err["power_predicted"].sel(set="heavy", speed=1)) == pytest.approx(p_pred, rel=1e-12)
        assert float(err["velocity_predicted"].sel(set="heavy", speed=1)) == pytest.approx(v_pred, rel=1e-12)
    assert (results / "report" / "index.html").exists()


def _stop_decision_replayed(run_dir: Path) -> bool:
    """Check a run's stop decision against the rule replayed on its series; True if it stopped early."""
    from analysis.core import steady_state as steady
    from analysis.datasets.series import read_series

    summary = json.loads((run_dir / "summary.json").read_text())
    params = json.loads((run_dir / "params.json").read_text())
    drive = params["drive"]
    rule = steady.stop_rule(drive)
    check_every = round(drive["early_stop"]["check_every_tau"] / drive["sample_interval_tau"])
    series = read_series(run_dir / "timeseries.csv")
    values = {name: series[name].to_numpy() for name in steady.STEADY_SERIES}
    tau = series["tau"].to_numpy()
    start = int(np.searchsorted(tau, summary["window_start_tau"]))
    travel = abs(series["x"].iloc[-1] - series["x"].iloc[start])
    assert summary["window_travel_grains"] == pytest.approx(travel / params["grain_size"])
    # Replaying the rule on what the run wrote reproduces the run's own decisions.
    fired = [
        k
        for k in range(check_every, len(series) + 1, check_every)
        if steady.converged({n: v[:k] for n, v in values.items()}, tau[:k], **rule)[0]
    ]
    if summary["termination"] != "converged":
        assert summary["termination"] in ("duration", "end_of_bed")
        assert not fired
        return False
    assert fired and fired[0] == len(series)
    assert summary["drive_steps"] < summary["max_drive_steps"]
    for name in ("power", "velocity"):
        assert summary[f"{name}_se"] / abs(summary[f"{name}_mean"]) < rule["tolerance"]
        assert summary[f"{name}_n_eff"] >= rule["min_effective_samples"]
    assert summary["tolerance_met"]
    return True


def test_every_run_applies_the_early_stop_rule_at_each_check(tiny_campaign, tiny_screw_campaign):
    for results in (tiny_campaign[2], tiny_screw_campaign[2]):
        for run_dir in sorted((results / "runs").iterdir()):
            _stop_decision_replayed(run_dir)


def test_a_tiny_run_stops_early_by_the_rule(tiny_campaign, tmp_path):
    from workflows.yade_launch import run_yade

    params = json.loads((tiny_campaign[2] / "runs" / "set1_speed1_seed1" / "params.json").read_text())
    # A rule loose enough for a tiny bed's noisy signals to meet it well before the maximum
    # (this packing's power is steady and known to 35 % after about 9 tau).
    params["drive"]["drive_tau"] = 14.0
    params["drive"]["early_stop"].update(tolerance=0.35, min_effective_samples=3, min_window_tau=1.0)
    params["outputs"] = run_outputs(tmp_path)
    params["checkpoint"]["path"] = str(tmp_path / "checkpoint.yade.gz")
    (tmp_path / "params.json").write_text(json.dumps(params))
    run_yade("run_vehicle.py", tmp_path / "params.json", threads=1, log_path=tmp_path / "run.log")
    # Stopped by the rule (replayed at every check), before its maximum: how much earlier
    # depends on the packing, so no fraction is asserted.
    assert _stop_decision_replayed(tmp_path), "the run did not stop early by the rule"


def test_a_run_repeated_with_the_same_inputs_gives_the_same_summary(tiny_campaign, tmp_path):
    from workflows.yade_launch import run_yade

    _, _, results = tiny_campaign
    run_dir = results / "runs" / "setheavy_speed1_seed1"
    params = json.loads((run_dir / "params.json").read_text())
    params["outputs"] = run_outputs(tmp_path)
    path = tmp_path / "params.json"
    path.write_text(json.dumps(params))
    run_yade("run_vehicle.py", path, threads=1, log_path=tmp_path / "repeat.log")
    first = json.loads((run_dir / "summary.json").read_text())
    again = json.loads((tmp_path / "summary.json").read_text())
    varying = MACHINE_DEPENDENT_KEYS
    assert {k: v for k, v in again.items() if k not in varying} == {
        k: v for k, v in first.items() if k not in varying
    }
    assert (tmp_path / "timeseries.csv").read_text() == (run_dir / "timeseries.csv").read_text()
    # The field sums too, to the last bit (but the axle's height: see UNEXPLAINED_LAST_BIT).
    kept, repeated = read_arrays(run_dir / "fields.npz"), read_arrays(tmp_path / "fields.npz")
    assert kept.keys() == repeated.keys() and int(kept["samples"]) > 0
    for name in kept:
        tolerance = 1e-12 if name in UNEXPLAINED_LAST_BIT else 0.0
        np.testing.assert_allclose(repeated[name], kept[name], rtol=tolerance, atol=0, err_msg=name)


def _planned_simulations(workdir: Path, config_dict: dict) -> list[str]:
    """YADE jobs (beds, runs) a dry run plans for ``config_dict`` in ``workdir``, with their ids."""
    from tests.helpers import write_config

    config = write_config(workdir / "changed.yaml", config_dict)
    result = snakemake(workdir, config, "--dry-run")
    assert result.returncode == 0, result.stderr[-3000:]
    planned = []
    for block in re.split(r"\n(?=rule |localrule )", result.stdout + result.stderr):
        match = re.match(r"(?:local)?rule (vehicle_run|settle_bed):", block)
        if match:
            job = re.search(r"(?:run_id|bed_id)=([\w.]+)", block)
            planned.append(f"{match.group(1)}:{job.group(1)}")
    return sorted(planned)


def test_a_changed_parameter_re_runs_exactly_the_runs_it_affects(tiny_campaign):
    import copy

    from tests.helpers import TINY_CONFIG

    workdir = tiny_campaign[0]
    report_only = copy.deepcopy(TINY_CONFIG)
    report_only["report"] = {"sinkage_criterion_grains": 5, "figure_formats": ["png"]}
    report_only["simulation"]["checkpoint"] = {"minutes": 1, "keep": True}
    report_only["simulation"]["max_wall_minutes"] = 30
    assert _planned_simulations(workdir, report_only) == []

    heavier = copy.deepcopy(TINY_CONFIG)
    heavier["vehicle"]["sets"][1]["s"] = 1.5
    assert _planned_simulations(workdir, heavier) == ["vehicle_run:setheavy_speed1_seed1"]
    moon = copy.deepcopy(TINY_CONFIG)
    moon["vehicle"]["sets"].append({"name": "moon", "r": 1, "s": 1, "q": 0.5})
    assert _planned_simulations(workdir, moon) == [
        "settle_bed:g4.905_seed1",
        "vehicle_run:setmoon_speed1_seed1",
    ]


def test_the_cost_model_bounds_the_real_runs(tiny_campaign):
    from analysis.campaign import config, cost
    from analysis.campaign import expand as campaign
    from tests.helpers import TINY_CONFIG

    c = campaign.expand(config.validate(TINY_CONFIG))
    results = tiny_campaign[2]
    for run_id, spec in c.runs.items():
        summary = json.loads((results / "runs" / run_id / "summary.json").read_text())
        assert cost.timestep(spec["material"], spec["timestep_safety"]) == pytest.approx(
            summary["timestep"], rel=1e-9
        )
        assert cost.run_spheres(spec) == pytest.approx(summary["spheres"], rel=0.25)
        assert 0.2 < summary["sphere_steps_total"] / cost.run_sphere_steps(spec) <= 1.0
    for bed_id, spec in c.beds.items():
        meta = json.loads((results / "beds" / bed_id / "bed.json").read_text())
        assert meta["sphere_steps"] <= cost.bed_sphere_steps(spec)
    # Whether the runtime requests cover the measured wall times depends on the machine's
    # speed: `make bench` prints the requests against the measured runs.
