"""The criteria of a valid comparison and its place on the validity map (analysis.comparisons.criteria)."""

import copy

import numpy as np
import pytest

from analysis.comparisons import prediction_errors as errors
from analysis.core import laws as gsl
from analysis.datasets import summary as dataset
from analysis.stats import seeds
from tests.helpers import PROVENANCE, assert_map_matches, synthetic


def _table(tiny_config, **per_run):
    """The error table of the synthetic campaign, every run's summary updated with ``per_run``.

    A value of ``per_run`` may be a function of the run id.
    """
    table, summaries = synthetic(copy.deepcopy(tiny_config))
    for run_id, summary in summaries.items():
        summary.update(
            {"window_revolutions": 2.5, "grain_size": 0.01, "slip_mean": 0.2, "grouser_spacing_ok": True}
        )
        summary.update({k: v(run_id) if callable(v) else v for k, v in per_run.items()})
    summary_ds = dataset.build_summary(table, summaries, PROVENANCE)
    return summary_ds, errors.error_table(summary_ds, sinkage_criterion_grains=10, min_window_turns=2)


def test_a_comparison_meeting_every_criterion_is_valid_and_each_criterion_can_fail_it(tiny_config):
    summary, table = _table(tiny_config)
    heavy = table.sel(set="heavy")  # sinks 12 grains in the synthetic campaign, moon 4
    for flag in ("sinkage_ok", "steady", "tolerance_met", "seeds_ok", "window_ok", "grousers_ok", "valid"):
        assert heavy[flag].values.tolist() == [1, 1], flag
    assert table["sinkage_ok"].sel(set="moon").values.tolist() == [0, 0]
    assert table["valid"].sel(set="moon").values.tolist() == [0, 0]

    def only(run_id_part, value, otherwise):
        return lambda run_id: value if run_id_part in run_id else otherwise

    cases = {
        "window_ok": {"window_revolutions": only("speed2_seed2", 1.9, 2.5)},
        "grousers_ok": {"grouser_spacing_ok": only("set1_speed2", False, True)},
        "steady": {"steady": only("setheavy_speed2_seed1", False, True)},
        "tolerance_met": {"tolerance_met": only("set1_speed2_seed2", False, True)},
    }
    for flag, change in cases.items():
        _, failing = _table(tiny_config, **change)
        assert failing[flag].sel(set="heavy").values.tolist() == [1, 0], flag
        assert failing["valid"].sel(set="heavy").values.tolist() == [1, 0], flag


def test_one_seed_is_never_valid(tiny_config):
    tiny_config["seeds"] = 1
    table, summaries = synthetic(tiny_config, seeds=1)
    table_ds = errors.error_table(
        dataset.build_summary(table, summaries, PROVENANCE), sinkage_criterion_grains=1
    )
    assert (table_ds["seeds_ok"] == 0).all() and (table_ds["valid"] == 0).all()


def test_a_vehicle_without_straight_grousers_meets_the_grouser_criterion(tiny_config):
    _, table = _table(tiny_config, grouser_spacing_ok=np.nan)
    assert (table["grousers_ok"] == 1).all()


def test_the_map_context_is_the_law_groups_of_the_comparison(tiny_config):
    summary, table = _table(tiny_config, slip_mean=lambda run_id: 0.3 if "moon" in run_id else 0.1)
    law_length = errors.vehicle_law(summary).length_key
    for name in ("heavy", "moon"):
        for speed in (1, 2):
            row = table.sel(set=name, speed=speed)
            omega = float(summary["omega"].sel(set=name, speed=speed))
            length = float(summary[law_length].sel(set=name))
            expected = gsl.froude_number(
                omega=omega, gravity=float(summary["gravity"].sel(set=name)), length=length
            )
            assert float(row["froude_number"]) == pytest.approx(expected, rel=1e-12)
            # The law holds the Froude number across sets: the reference's at the same speed index.
            reference = gsl.froude_number(
                omega=float(summary["omega"].sel(set="1", speed=speed)),
                gravity=float(summary["gravity"].sel(set="1")),
                length=float(summary[law_length].sel(set="1")),
            )
            assert float(row["froude_number"]) == pytest.approx(reference, rel=1e-9)
            assert float(row["grain_to_length"]) == pytest.approx(0.01 / length, rel=1e-12)
            assert float(row["window_turns"]) == 2.5
            assert float(row["reference_slip"]) == pytest.approx(0.1)
    assert table["slip"].sel(set="moon").values == pytest.approx([0.3, 0.3])


def test_the_validity_map_draws_every_comparison_where_the_error_table_puts_it(tiny_config):
    summary, table = _table(tiny_config, window_revolutions=lambda run_id: 3.0 if "speed1" in run_id else 2.5)
    assert_map_matches(summary, table)


def test_the_validity_maps_ticks_read_plainly_where_every_run_has_the_same_window(tiny_config):
    from analysis.report import figures

    # Windows of 2 turns to within a ten-thousandth: matplotlib would label that axis "+2".
    summary, table = _table(
        tiny_config, window_revolutions=lambda run_id: 2.0001 if "speed1" in run_id else 2.0
    )
    fig = figures.validity_map(summary, table)
    fig.canvas.draw()
    for ax in fig.axes:
        assert ax.xaxis.get_offset_text().get_text() == ""
        labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
        assert 1 <= len(labels) <= 6
    assert_map_matches(summary, table)


def test_the_law_figure_draws_the_prediction_and_the_measurements_of_each_set(tiny_config):
    from analysis.report import figures

    summary, table = _table(tiny_config)
    fig = figures.law_against_speed(summary, table)
    for j, name in enumerate(table["set"].values):
        ax = fig.axes[j]  # first row: power
        sub = table.sel(set=name)
        drawn = {tuple(np.round(line.get_ydata(), 9)) for line in ax.lines}
        assert tuple(np.round(sub["power_predicted"].values, 9)) in drawn
        assert tuple(np.round(sub["power_measured"].values, 9)) in drawn


def test_the_verdict_counts_the_valid_comparisons_and_names_what_fails(tiny_config):
    from analysis.report import pages as report

    _, table = _table(tiny_config)
    rows = report._error_rows(table)
    lines = report.verdict_text(rows, report._criteria_of(table))
    assert lines[0] == "2 of 4 comparisons are valid by every criterion."
    assert sum(line.startswith("Set heavy at") for line in lines) == 2
    assert lines[-1] == "Criteria not met, with the number of comparisons each fails: sinkage ≥ 10 d (2)."


def test_the_verdict_judges_each_exact_similarity_control_by_its_interval(tiny_config):
    from analysis.report import pages as report

    _, table = _table(tiny_config)
    rows = report._error_rows(table)
    for row in rows:
        row.update(
            stiffness="similar" if row["set"] == "moon" else "material",
            seeds_paired=3,
            power_error=6.0 if row["reference_rpm"] == rows[0]["reference_rpm"] else 12.0,
            power_error_u=2.0,
            power_error_ci95=8.6,
            velocity_error=-1.0,
            velocity_error_u=1.0,
            velocity_error_ci95=4.3,
        )
    lines = report.verdict_text(rows, report._criteria_of(table))
    controls = [line for line in lines if line.startswith("Known-answer control")]
    assert [line.split()[2] for line in controls] == ["moon", "moon"]
    # 6 % is inside its 95 % interval of 8.6 %, 12 % is not; the velocity's -1 % is inside 4.3 %.
    assert "P +6.0 ± 8.6 (95 %, 3 seeds) %, its 95 % interval holds zero" in controls[0]
    assert "P +12.0 ± 8.6 (95 %, 3 seeds) %, its 95 % interval does NOT hold zero" in controls[1]
    assert all("V -1.0 ± 4.3 (95 %, 3 seeds) %, its 95 % interval holds zero" in c for c in controls)


def test_a_screw_campaigns_map_draws_its_own_mass_scalar(tiny_screw_config):
    from analysis.report import figures

    summary, table = _table(tiny_screw_config)
    assert figures.map_axes(table)[-1][0] == "b"
    assert_map_matches(summary, table)


def test_a_failed_run_meets_no_criterion_of_its_comparisons(tiny_config):
    from analysis.campaign import failures

    table, summaries = synthetic(copy.deepcopy(tiny_config))
    for summary in summaries.values():
        summary.update(
            {"window_revolutions": 2.5, "grain_size": 0.01, "slip_mean": 0.2, "grouser_spacing_ok": True}
        )
    failed = "set1_speed2_seed2"
    summaries[failed] = {"status": "failed", "reason": "killed", "run_id": failed}
    assert failures.is_failed(summaries[failed])
    summary_ds = dataset.build_summary(table, summaries, PROVENANCE)
    heavy = errors.error_table(summary_ds, sinkage_criterion_grains=10).sel(set="heavy", speed=2)
    for flag in ("sinkage_ok", "steady", "tolerance_met", "window_ok", "grousers_ok", "valid"):
        assert int(heavy[flag]) == 0, flag
    assert int(heavy["seeds_paired"]) == 1 and int(heavy["seeds_ok"]) == 0


def test_a_seed_means_error_holds_the_seeds_spread_and_with_one_seed_the_runs_own(tiny_config):

    summary, _ = _table(tiny_config)
    power = summary["power_mean"].sel(set="1", speed=1).values  # the synthetic seeds differ by 0.01 W
    se = seeds.seed_mean_se(summary, "power").sel(set="1", speed=1)
    assert float(se) == pytest.approx(abs(power[0] - power[1]) / 2, rel=1e-12)  # sd / sqrt(2)
    one = summary.isel(seed=[0])
    within = float(one["power_se"].sel(set="1", speed=1).item())
    assert float(seeds.seed_mean_se(one, "power").sel(set="1", speed=1)) == pytest.approx(within)
