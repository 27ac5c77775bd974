"""Dataset assembly (analysis.datasets.summary) and the error table (analysis.comparisons.prediction_errors)
on synthetic runs."""

import math

import numpy as np
import pandas as pd
import pytest

from analysis.comparisons import prediction_errors as errors
from analysis.core import laws as gsl
from analysis.core import quantities
from analysis.datasets import summary as dataset
from analysis.stats.seeds import seed_mean
from tests.helpers import PROVENANCE, synthetic


def test_summary_dataset_dimensions_units_and_provenance(tiny_config):
    table, summaries = synthetic(tiny_config)
    ds = dataset.build_summary(table, summaries, PROVENANCE)
    assert dict(ds.sizes) == {"set": 3, "speed": 2, "seed": 2}
    assert list(ds["set"].values) == ["1", "heavy", "moon"]
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert "long_name" in var.attrs, name
        assert var.dtype.kind in "OUS" or "units" in var.attrs, name  # a name has no unit
    for key in ("Conventions", "yade_version", "git_revision", "config_hash", "seeds"):
        assert ds.attrs[key], key
    assert ds["gravity"].sel(set="moon") == pytest.approx(9.81 / 6)
    assert ds["rpm"].sel(set="moon", speed=2) == pytest.approx(40 * math.sqrt(1 / 6))


def test_summary_round_trips_through_netcdf(tmp_path, tiny_config):
    import xarray as xr

    table, summaries = synthetic(tiny_config)
    ds = dataset.build_summary(table, summaries, PROVENANCE)
    path = tmp_path / "summary.nc"
    dataset.write_netcdf(ds, path)
    with xr.open_dataset(path) as back:
        np.testing.assert_allclose(back["power_mean"].values, ds["power_mean"].values)
        assert back["power_mean"].attrs["units"] == "W"
    assert not list(tmp_path.glob(".*tmp"))


def test_error_table_recovers_the_planted_errors(tiny_config):
    table, summaries = synthetic(tiny_config, power_error=0.05, velocity_error=-0.02)
    ds = dataset.build_summary(table, summaries, PROVENANCE)
    table_ds = errors.error_table(ds, sinkage_criterion_grains=10)
    assert list(table_ds["set"].values) == ["heavy", "moon"]
    np.testing.assert_allclose(table_ds["power_error"].values, 5.0, rtol=1e-9)
    np.testing.assert_allclose(table_ds["velocity_error"].values, -2.0, rtol=1e-9)
    _, v_ratio = gsl.predict_wheel(power=1, velocity=1, r=1, s=1, q=1 / 6)
    assert table_ds["velocity_ratio_predicted"].sel(set="moon").values == pytest.approx([v_ratio] * 2)
    assert list(table_ds["sinkage_ok"].sel(set="moon").values) == [0, 0]
    assert list(table_ds["sinkage_ok"].sel(set="heavy").values) == [1, 1]
    # Both seeds miss by exactly 5 %: no spread over the pairs, so the uncertainty is the
    # runs' own 1 % errors: two pairs of independent 1 % errors, averaged.
    expected_within = 100 * 1.05 * math.hypot(0.01, 0.01) / math.sqrt(2)
    heavy = table_ds.sel(set="heavy", speed=1)
    assert float(heavy["power_error_within_u"]) == pytest.approx(expected_within, rel=1e-4)
    assert float(heavy["power_error_u"]) == pytest.approx(float(heavy["power_error_within_u"]))
    # The table's columns are over the same seeds: its error is measured / predicted - 1.
    ratio = table_ds["power_measured"] / table_ds["power_predicted"] - 1
    np.testing.assert_allclose(100 * ratio.values, table_ds["power_error"].values, rtol=1e-12)
    assert table_ds["seeds_paired"].dtype == np.int32 and int(table_ds["seeds_paired"].min()) == 2
    assert int(table_ds["tolerance_met"].min()) == 1
    for var in table_ds.data_vars.values():
        assert "units" in var.attrs and "long_name" in var.attrs
    frame = errors.error_frame(table_ds)
    assert len(frame) == 4 and {"power_error", "velocity_error", "sinkage_ok"} <= set(frame.columns)


def test_timeseries_dataset_pads_shorter_runs(tiny_config):
    table, summaries = synthetic(tiny_config)
    series = {}
    for k, run_id in enumerate(table["run_id"]):
        n = 5 + k
        frame = pd.DataFrame({name: np.arange(n, dtype=float) for name in quantities.SERIES_NAMES})
        frame.attrs["units"] = {name: "1" for name in quantities.SERIES_NAMES}
        series[run_id] = frame
    ds = dataset.build_timeseries(table, series, summaries, PROVENANCE)
    assert ds.sizes["run"] == len(table) and ds.sizes["sample"] == 5 + len(table) - 1
    assert np.isnan(ds["power"].isel(run=0).values[-1])
    assert ds["power"].attrs["long_name"] == quantities.BY_NAME["power"].long_name


def test_screw_errors_use_the_helical_law(tiny_screw_config):
    table, summaries = synthetic(tiny_screw_config, power_error=-0.03, velocity_error=0.01)
    ds = dataset.build_summary(table, summaries, PROVENANCE)
    assert ds.attrs["vehicle_kind"] == "screw"
    assert {"a", "b", "c", "pitch", "r_inner", "r_outer", "length"} <= set(ds.coords)
    table_ds = errors.error_table(ds, sinkage_criterion_grains=10)
    np.testing.assert_allclose(table_ds["power_error"].values, -3.0, rtol=1e-9)
    np.testing.assert_allclose(table_ds["velocity_error"].values, 1.0, rtol=1e-9)
    p_ratio, _ = gsl.predict_screw(power=1, velocity=1, a=1, b=1.1, c=1)
    assert table_ds["power_ratio_predicted"].sel(set="heavy").values == pytest.approx([p_ratio] * 2)
    assert "predict_screw" in table_ds.attrs["prediction_method"]


def test_seed_spread_is_reported_beside_the_within_run_error(tiny_config):
    table, summaries = synthetic(tiny_config, power_error=0.05)
    ds = dataset.build_summary(table, summaries, PROVENANCE)
    table_ds = errors.error_table(ds, sinkage_criterion_grains=10)
    # Seeds 1 and 2 differ by 0.01 W in the reference; the heavy set (s = 1.4) by 1.4 x 1.05 that.
    assert float(table_ds["power_seed_sd"].sel(set="heavy", speed=1)) == pytest.approx(
        1.4 * 1.05 * 0.01 / math.sqrt(2), rel=1e-9
    )
    assert float(table_ds["velocity_seed_sd"].sel(set="heavy", speed=1)) == pytest.approx(0.0, abs=1e-15)


def test_the_error_interval_is_paired_over_seeds_and_unknown_with_one(tiny_config):
    import copy

    spread = [0.03, -0.01, 0.01]
    table, summaries = synthetic(copy.deepcopy(tiny_config), power_error=0.05, seeds=3, seed_errors=spread)
    three = errors.error_table(
        dataset.build_summary(table, summaries, PROVENANCE), sinkage_criterion_grains=10
    )
    # The paired ratio estimate over the three seeds (the reference's seed effect 0.01 W a seed).
    reference = 0.1 * 40 + 0.01 * np.arange(1, 4)
    factor = float(three["power_ratio_predicted"].sel(set="heavy", speed=2))
    measured = factor * reference * (1.05 + np.array(spread))
    ratio = measured.mean() / reference.mean()
    residuals = (measured - ratio * reference) / (factor * reference.mean())
    heavy = three.sel(set="heavy", speed=2)
    assert float(heavy["power_error"]) == pytest.approx(100 * (ratio / factor - 1))
    assert float(heavy["power_error_u"]) == pytest.approx(100 * np.sqrt(np.sum(residuals**2) / 2 / 3))
    assert float(heavy["power_error_ci95"]) == pytest.approx(4.3027 * float(heavy["power_error_u"]), rel=1e-4)
    table, summaries = synthetic(copy.deepcopy(tiny_config), power_error=0.05, seeds=1)
    one = errors.error_table(dataset.build_summary(table, summaries, PROVENANCE), sinkage_criterion_grains=10)
    assert np.isnan(one["power_error_ci95"].values).all() and int(one["seeds_paired"].max()) == 1
    np.testing.assert_allclose(one["power_error_u"].values, one["power_error_within_u"].values)
    assert float(one["power_error_u"].sel(set="heavy", speed=1)) == pytest.approx(
        100 * 1.05 * math.hypot(0.01, 0.01)
    )


def test_a_failed_run_is_named_and_left_out_not_averaged(tiny_config, tmp_path):
    import subprocess

    import xarray as xr

    from analysis.campaign import failures
    from analysis.report import pages as report
    from analysis.report import validity_notes as notes

    table, summaries = synthetic(tiny_config)
    log = tmp_path / "run.log"
    log.write_text("[12:00:00] driving: t = 0.1\nrun: non-finite sample at t = 0.1200 s: [nan]\n")
    error = subprocess.CalledProcessError(1, ["python3", "run_vehicle.py"])
    failed_id = "setheavy_speed1_seed2"
    summaries[failed_id] = failures.failure_record(failed_id, error, log)
    assert summaries[failed_id]["reason"] == "run: non-finite sample at t = 0.1200 s: [nan]"

    ds = dataset.build_summary(table, summaries, PROVENANCE)
    where = {"set": "heavy", "speed": 1, "seed": 2}
    assert int(ds["completed"].sel(**where)) == 0 and int(ds["completed"].sum()) == len(table) - 1
    assert np.isnan(float(ds["power_mean"].sel(**where)))
    assert "non-finite" in str(ds["failure_reason"].sel(**where).values)
    assert failed_id in ds.attrs["failed_runs"]
    # The seed mean of that comparison rests on the completed seed alone, with its own error.
    power, power_se = seed_mean(ds, "power")
    other = ds.sel(set="heavy", speed=1, seed=1)
    assert float(power.sel(set="heavy", speed=1)) == pytest.approx(float(other["power_mean"]))
    assert float(power_se.sel(set="heavy", speed=1)) == pytest.approx(float(other["power_se"]))

    series = {}
    for run_id in table["run_id"]:
        if run_id != failed_id:
            frame = pd.DataFrame({name: np.arange(5.0) for name in quantities.SERIES_NAMES})
            frame.attrs["units"] = {name: "1" for name in quantities.SERIES_NAMES}
            series[run_id] = frame
    ts = dataset.build_timeseries(table, series, summaries, PROVENANCE)
    assert np.all(np.isnan(ts["power"].sel(run=failed_id).values))

    path = tmp_path / "summary.nc"
    dataset.write_netcdf(ds, path)
    with xr.open_dataset(path) as back:
        assert notes.failed_runs(back) == {failed_id: summaries[failed_id]["reason"]}
    table_ds = errors.error_table(ds, sinkage_criterion_grains=10)
    index, _ = report.write_report(ds, ts, table_ds, tmp_path / "report", formats=("png",))
    html = index.read_text()
    assert "Failed runs" in html and failed_id in html and "non-finite sample" in html


def test_failure_reasons_say_why(tmp_path):
    import signal
    import subprocess

    from analysis.campaign import failures

    killed = subprocess.CalledProcessError(-signal.SIGKILL, ["python3"])
    assert failures.reason_of(killed, []) == "killed by signal SIGKILL"
    assert "timeout" in failures.reason_of(subprocess.TimeoutExpired(["python3"], 120), [])
    traceback = ["Traceback (most recent call last):", '  File "x.py", line 1', "KeyError: 'omega'"]
    assert failures.reason_of(subprocess.CalledProcessError(1, ["p"]), traceback) == "KeyError: 'omega'"


def test_runs_table_shows_each_window_and_flags_the_untrustworthy(tiny_config, tmp_path):
    from analysis.comparisons import averaging_windows as windows
    from analysis.report import pages as report

    table, summaries = synthetic(tiny_config)
    short_run, unsteady_run = table["run_id"].iloc[0], table["run_id"].iloc[1]
    for summary in summaries.values():
        summary.update(
            window_start_tau=2.5,
            window_end_tau=9.0,
            window_revolutions=1.5,
            window_travel_grains=12.5,
            power_n_eff=40.0,
            velocity_n_eff=30.0,
            termination="converged",
            tolerance_met=True,
            steady_reason="ok",
            early_stop_tolerance=0.05,
            early_stop_min_effective_samples=20,
        )
    summaries[short_run].update(
        termination="duration", tolerance_met=False, velocity_n_eff=4.0, window_revolutions=0.3
    )
    summaries[unsteady_run].update(
        steady=False, steady_reason="power still drifting in the window", soil_rounds=1.4
    )
    ds = dataset.build_summary(table, summaries, PROVENANCE)
    assert ds.attrs["early_stop_tolerance"] == 0.05 and ds.attrs["min_effective_samples"] == 20
    rows = {row["run"]: row for row in windows.window_rows(ds)}
    assert set(rows) == set(table["run_id"])
    assert rows[short_run]["termination"] == "duration" and rows[short_run]["velocity_n_eff"] == 4.0
    assert rows[short_run]["window_travel_grains"] == 12.5
    assert rows[short_run]["power_rel"] == pytest.approx(1.0)  # the synthetic SE is 1 % of the mean
    assert windows.window_row_class(rows[short_run]) == "warn"
    assert windows.window_row_class(rows[unsteady_run]) == "bad"
    assert "drifting" in rows[unsteady_run]["steady_txt"]
    notes = windows.window_notes(ds)
    assert len(notes) == 4
    assert f"1 of {len(table)} runs ended without" in notes[0] and short_run in notes[0]
    assert "fewer than 20 effective samples" in notes[1]
    # Only the run that drove past its treadmill soil's length (the others' are NaN or under 1).
    assert f"1 of {len(table)} runs drove further" in notes[2] and "1.40 times" in notes[2]
    assert unsteady_run in notes[2] and short_run not in notes[2]
    assert "less than one turn" in notes[3]

    series = {}
    for run_id in table["run_id"]:
        frame = pd.DataFrame({name: np.arange(5.0) for name in quantities.SERIES_NAMES})
        frame.attrs["units"] = {name: "1" for name in quantities.SERIES_NAMES}
        series[run_id] = frame
    ts = dataset.build_timeseries(table, series, summaries, PROVENANCE)
    index, _ = report.write_report(
        ds, ts, errors.error_table(ds, sinkage_criterion_grains=10), tmp_path, formats=("png",)
    )
    page = index.read_text()
    assert "Runs: averaging windows" in page and "2.50–9.00" in page and "power still drifting" in page


def test_a_bihelix_campaign_says_which_sets_change_the_helix_angle(tiny_config):
    import json

    from analysis.report.validity_notes import helix_notes

    table, summaries = synthetic(tiny_config)
    bihelix = {"vehicle": {"outline": {"type": "bihelix"}}}
    ds = dataset.build_summary(table, summaries, {**PROVENANCE, "campaign_config": json.dumps(bihelix)})
    (note,) = helix_notes(ds)
    assert "set heavy x0.714" in note and "moon" not in note  # r = 1, s = 1.4
    assert helix_notes(dataset.build_summary(table, summaries, PROVENANCE)) == []


def test_the_stiffness_effect_is_the_real_set_against_its_similar_twin(tiny_config, tmp_path):
    from analysis.report import pages as report

    tiny_config["vehicle"]["sets"].append(
        {"name": "moon-similar", "r": 1, "s": 1, "q": 1 / 6, "stiffness": "similar"}
    )
    table, summaries = synthetic(tiny_config)
    for row in table.itertuples():
        if row.set == "moon":  # the real material: 7 % more power than its twin, 1 % more on seed 2
            summaries[row.run_id]["power_mean"] *= 1.07 + 0.01 * (row.seed - 1)
    ds = dataset.build_summary(table, summaries, PROVENANCE)
    assert list(ds["stiffness"].values) == ["material", "material", "similar", "material"]
    rows = errors.stiffness_effects(ds)
    power = [r for r in rows if r["quantity"] == "power"]
    assert {(r["set"], r["similar_set"]) for r in rows} == {("moon", "moon-similar")} and len(power) == 2
    twin = ds["power_mean"].sel(set="moon-similar", speed=1).values
    real = twin * np.array([1.07, 1.08])
    np.testing.assert_allclose(ds["power_mean"].sel(set="moon", speed=1).values, real)
    ratio = real.mean() / twin.mean()
    residuals = (real - ratio * twin) / twin.mean()
    assert power[0]["effect"] == pytest.approx(100 * (ratio - 1)) and 7.4 < power[0]["effect"] < 7.6
    spread_u = 100 * np.sqrt(np.sum(residuals**2) / 1 / 2)
    assert power[0]["ci95"] == pytest.approx(12.7062 * max(spread_u, power[0]["u"]), rel=1e-4)
    assert power[0]["u"] >= spread_u - 1e-12
    velocity = [r for r in rows if r["quantity"] == "velocity"]
    assert all(r["effect"] == pytest.approx(0.0, abs=1e-9) for r in velocity)
    table_ds = errors.error_table(ds, sinkage_criterion_grains=10)
    assert table_ds["stiffness"].sel(set="moon-similar").item() == "similar"
    (printed,) = {r["effect_txt"] for r in report.stiffness_rows(ds) if r["quantity"] == "power"}
    assert printed.startswith("+7.5 ± ")
