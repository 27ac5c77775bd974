"""The benchmarks' own campaign designs (pure: what they would run, not running it)."""

from __future__ import annotations

import math
import re

import pytest

from analysis.campaign import clearance
from analysis.campaign.config import DEFAULT_CONFIG_PATH, load_config
from analysis.campaign.expand import derive_sets, expand
from analysis.core.clumps import mean_grain_size
from studies.pilot import MASS_GROUP, design_config


@pytest.mark.parametrize("lateral", ["periodic", "symmetry"])
def test_a_pilot_design_is_a_valid_campaign_of_the_asked_resolution(lateral):
    base = load_config(DEFAULT_CONFIG_PATH)
    config = design_config(
        base,
        grains_across=8,
        grouser_grains=1,
        lateral=lateral,
        period_grains=4,
        width_grains=6,
        rpm=[20, 40],
        window_turns=2,
        seeds=3,
    )
    campaign = expand(config)  # every set clear of its boundaries, by the schema's clearances
    grain = mean_grain_size(config["material"]["clumps"])
    vehicle, bed = config["vehicle"], config["bed"]
    assert vehicle["diameter"] == pytest.approx(8 * grain, abs=1e-4)
    assert vehicle["outline"]["height"] == pytest.approx(grain, abs=1e-4)
    assert vehicle["mass"] / (vehicle["width"] * vehicle["diameter"] ** 2) == pytest.approx(
        MASS_GROUP, rel=1e-3
    )
    names = {s["name"] for s in vehicle["sets"]}
    # A plane-strain slab makes the heavier wheel the reference's problem per unit width.
    assert names == (
        {"1", "moon", "moon-similar"} if lateral == "periodic" else {"1", "heavy", "moon", "moon-similar"}
    )
    assert len(campaign.runs) == len(names) * 2 * 3
    assert config["simulation"]["steady_start"] == {"turns": 1.0} and config["simulation"]["drive"] == {
        "turns": 3.0
    }
    # The shortest window the clearances allow: one tile fewer would be refused.
    footprints = [s["footprint"] for s in derive_sets(config)]
    tiles = round(bed["length"] / bed["tile_length"])
    assert tiles == max(clearance.fewest_tiles(bed, f) for f in footprints)


def test_the_verification_verdicts_check_the_uncertainty_target_and_the_similar_sets_zero():
    import pandas as pd

    from studies.verification import verdicts

    frame = pd.DataFrame(
        [
            # A similar set 1.5 uncertainties from zero, a real one with too wide a bar.
            {
                "set": "moon-similar",
                "reference_rpm": 40.0,
                "stiffness": "similar",
                "power_error": 3.0,
                "power_error_u": 2.0,
                "power_error_ci95": 8.6,
                "seeds_paired": 3,
                "tolerance_met": 1,
            },
            {
                "set": "moon",
                "reference_rpm": 40.0,
                "stiffness": "material",
                "power_error": 30.0,
                "power_error_u": 4.0,
                "power_error_ci95": 17.2,
                "power_error_within_u": 2.0,
                "seeds_paired": 3,
                "tolerance_met": 0,
            },
            {
                "set": "moon-similar",
                "reference_rpm": 80.0,
                "stiffness": "similar",
                # Outside its 95 % interval (t = 12.7 with 2 seeds).
                "power_error": -30.0,
                "power_error_u": 2.0,
                "power_error_ci95": 25.4,
                "seeds_paired": 2,
                "tolerance_met": 1,
            },
        ]
    )
    similar, real, off = verdicts(frame, ("power",), target_u=3.0)
    assert "u <= target" in similar and "consistent with 0" in similar and "NOT" not in similar
    assert "u ABOVE target" in real and "consistent" not in real and "tolerance NOT met" in real
    # A seed's variance 3 x 16 %^2, a quarter of it the runs' own noise: 6 seeds, 4 with endless windows.
    assert "6 seeds for the target at these windows, 4 with endless ones" in real
    assert "NOT consistent with 0" in off and "2 seeds" in off


def test_the_verification_prints_the_cheapest_design_its_own_variances_imply():
    import pandas as pd

    from studies.verification import design_line

    # One comparison a speed, all of its spread the runs' own noise (u = within-run part).
    frame = pd.DataFrame(
        [
            {"set": "moon", "speed": 1, "reference_rpm": 40.0, "power_error_u": 6.0},
            {"set": "moon", "speed": 2, "reference_rpm": 80.0, "power_error_u": 3.0},
        ]
    ).assign(power_error_within_u=lambda f: f["power_error_u"], seeds_paired=3)
    # Two sets, 3 seeds, 3 turns driven (1 of transient, 2 of window): 10 CPU s a turn each at 40 rpm.
    costs = pd.DataFrame(
        [
            {
                "set": name,
                "seed": seed,
                "speed": speed,
                "cpu_per_turn": per_turn,
                "lowering_cpu": 1.0,
                "transient_turns": 1.0,
                "window_turns": 2.0,
            }
            for name in ("1", "moon")
            for seed in (1, 2, 3)
            for speed, per_turn in ((1, 10.0), (2, 5.0))
        ]
    )
    # 40 rpm needs 24 seed-turns of window (216 / 9), 80 rpm meets the target at 2 turns on 3 seeds:
    # 3 seeds, 8 and 2 turns, 3 x ((1 + 8) x 20 + (1 + 2) x 10) = 630 CPU s, with 1 CPU s of
    # lowering a run (4 a seed) and 3600 s of beds (1200 a seed): 630 + 3 x 1204 = 4242 s.
    line = design_line(frame, costs, ("power",), target_u=3.0, beds_cpu=3600.0)
    assert "3 seeds, windows of 40 rpm 8.0 turns, 80 rpm 2.0 turns: 1.2 CPU hours" in line
    assert design_line(frame.assign(seeds_paired=1), costs, ("power",), 3.0, 0.0) is None


def test_a_treadmill_of_bench_modes_on_drive_soil_never_meets_a_packing_twice():
    """``studies.bed_modes --soil drive``: whole tiles, at least the drive's travel plus the window."""
    import math

    from analysis.core.clumps import soil_length
    from studies.bed_modes import CASE, mode_config

    base = load_config(CASE)
    window_soil = mode_config(base, "treadmill-symmetry", transient=1, window=2, seeds=3, tile=0.062)
    assert soil_length(window_soil["bed"]) == pytest.approx(window_soil["bed"]["length"])
    config = mode_config(base, "treadmill-symmetry", transient=1, window=2, seeds=3, tile=0.062, soil="drive")
    bed = config["bed"]
    tiles = soil_length(bed) / bed["tile_length"]
    assert tiles == pytest.approx(round(tiles)) and bed["length"] == window_soil["bed"]["length"]
    # The fixed bed's 1.2 times the no-slip travel of 3 turns, then the window, to within a tile.
    needed = 1.2 * 3 * math.pi * config["vehicle"]["diameter"] + bed["length"]
    assert needed <= soil_length(bed) < needed + bed["tile_length"]
    assert expand(config).runs  # a valid campaign


def test_a_treadmill_bed_packing_is_compared_with_the_fixed_bed_of_its_own_lateral_mode():
    """``studies.bed_modes``' packing table: a symmetry treadmill against fixed-symmetry, never fixed-walls
    (a half-width bed packs looser by its walls' share, not by its tiles)."""
    from studies.bed_modes import packing_table

    lines = packing_table(
        {
            "fixed-walls": [0.570, 0.572],
            "fixed-symmetry": [0.580, 0.582],
            "treadmill-symmetry": [0.5870, 0.5890],
            "treadmill-walls": [0.571],
        }
    )
    rows = {line.split()[0]: line for line in lines[1:-1]}
    assert rows["treadmill-symmetry"].endswith("+1.20 % of fixed-symmetry")
    assert rows["treadmill-walls"].endswith("+0.00 % of fixed-walls")
    assert "% of" not in rows["fixed-walls"] and "0.5710" in rows["fixed-walls"]
    # No fixed bed of its lateral mode: nothing to compare with, rather than the wrong one.
    alone = packing_table({"fixed-walls": [0.570], "treadmill-symmetry": [0.58]})
    assert "% of" not in alone[2] and alone[2].split()[1] == "1"


def test_the_bed_modes_cost_is_compared_at_equal_standard_error():
    """A mode with half the sphere-steps but twice the variance per run costs the same at equal
    standard error: ``to 1% SE`` and ``x fewer`` say so, where steps per effective sample
    (equal effective samples here) would call it twice as cheap."""
    from studies.bed_modes import steps_to_one_percent, table

    def run(power: float, se: float, steps: float) -> dict:
        return {
            "power_mean": power,
            "power_se": se,
            "power_n_eff": 50.0,
            "velocity_mean": 0.2,
            "velocity_se": 0.004,
            "sphere_steps_total": steps,
            "spheres": 1000,
            "steady": True,
        }

    assert steps_to_one_percent(run(2.0, 0.04, 1e9)) == pytest.approx(4e9)
    whole = [run(2.0, 0.04, 1e9), run(2.1, 0.042, 1e9)]
    halved = [run(2.0, 0.04 * 2**0.5, 5e8), run(2.1, 0.042 * 2**0.5, 5e8)]  # twice the variance
    lines = table({"fixed-walls": whole, "treadmill-symmetry": halved})
    # Each row: mode, spheres, sphere-steps, P, +-, V, +-, steady, n_eff, steps/eff, to 1% SE, x fewer, ...
    rows = {line.split()[0]: line.split() for line in lines[1:3]}
    assert float(rows["treadmill-symmetry"][10]) == pytest.approx(float(rows["fixed-walls"][10]), rel=1e-3)
    assert float(rows["treadmill-symmetry"][11]) == pytest.approx(1.0)
    assert float(rows["fixed-walls"][11]) == pytest.approx(1.0)
    # Steps per effective sample alone would call it twice as cheap.
    per_sample = float(rows["fixed-walls"][9])
    assert float(rows["treadmill-symmetry"][9]) == pytest.approx(0.5 * per_sample, rel=1e-3)


def test_the_joins_table_gives_each_treadmills_joins_and_the_tile_behind():
    """``studies.bed_modes``' joins: per treadmill mode over its seeds, the released tiles' and the tiles
    behind them' largest kinetic energies and how many joins were over the tolerance; runs
    from before the tile behind was watched count their joins all the same."""
    from studies.bed_modes import joins_table

    now = {
        "seed": 1,
        "treadmill_join_kinetic_ratios": [5e-5, 3e-4, 2e-4],
        "treadmill_join_behind_kinetic_ratios": [1e-4, 4e-4, None],
    }
    older = {"treadmill_join_kinetic_ratios": [1e-4]}
    fixed = {"treadmill_join_kinetic_ratios": [1.0]}  # a fixed bed never has joins: left out
    lines = joins_table({"fixed-walls": [fixed], "treadmill-slab6": [now, older]}, 1e-4)
    assert len(lines) == 3
    mode, joins, released_max, median, behind_max, behind_median, over, *against = lines[1].split()
    assert (mode, int(joins), int(over)) == ("treadmill-slab6", 4, 2)  # 1e-4 itself is not over
    assert against == ["-", "-", "-", "-"]  # no control of its lateral mode
    assert float(released_max) == pytest.approx(3e-4) and float(median) == pytest.approx(1.5e-4)
    assert float(behind_max) == pytest.approx(4e-4) and float(behind_median) == pytest.approx(2.5e-4)
    alone = joins_table({"treadmill-walls": [older]}, 1e-4)[1].split()
    assert alone[4:6] == ["-", "-"] and alone[6] == "0"
    # A fixed bed's control (the same grains unbroken) is its row, beside the treadmills'.
    control = {
        "seed": 1,
        "join_control_kinetic_ratios": [2e-4, 4e-4],
        "join_control_behind_kinetic_ratios": [1e-3, 3e-3],
    }
    lines = joins_table({"fixed-walls": [control], "treadmill-walls": [now]}, 1e-4)
    assert [line.split()[:2] for line in lines[1:3]] == [["fixed-walls", "control"], ["treadmill-walls", "3"]]
    assert [float(v) for v in lines[1].split()[3:7]] == pytest.approx([4e-4, 3e-4, 3e-3, 2e-3])
    # Paired by seed and move with its lateral mode's control: (5e-5, 2e-4), (3e-4, 4e-4); the
    # third tile has no control watch. Neither moved more: 0 of 2, ratios 0.25 and 0.75, p 0.5.
    # The control's own row has no such comparison, nor a control of another seed.
    assert lines[1].split()[-4:] == ["-", "-", "-", "-"]
    pairs, more, ratio, p = lines[2].split()[-4:]
    assert (int(pairs), int(more), float(ratio), float(p)) == (2, 0, pytest.approx(0.5), 0.5)
    other_seed = joins_table({"fixed-walls": [{**control, "seed": 2}], "treadmill-walls": [now]}, 1e-4)
    assert other_seed[2].split()[-4:] == ["-", "-", "-", "-"]
    slab = joins_table({"fixed-walls": [control], "treadmill-slab6": [now]}, 1e-4)[2].split()
    assert slab[-4:] == ["-", "-", "-", "-"]  # a slab's lateral mode has no fixed bed here


def test_a_fixed_beds_join_control_watches_where_its_treadmill_releases_its_first_tile():
    """At its first move (the vehicle a tile from its start) a window releases its original front
    tile, the last tile of its length: the control watches that far ahead of the vehicle."""
    from studies.bed_modes import CASE, RUN_ID, join_control, mode_config

    treadmill = mode_config(load_config(CASE), "treadmill-walls", transient=2, window=2, seeds=1, tile=0.062)
    run = expand(treadmill).runs[RUN_ID.format(seed=1)]
    control = join_control(treadmill)
    assert control["length"] == 0.062
    first_move_x = run["track"]["start_x"] + control["length"]
    front_tile_rear = run["bed"]["length"] - control["length"]
    assert first_move_x + control["ahead"] == pytest.approx(front_tile_rear)
    assert control["ahead"] > run["track"]["reach"]  # ahead of the wheel, where no rut is yet


def test_each_slab_is_compared_with_the_widest_by_its_welch_interval():
    """``studies.bed_modes``' slab lines: the spread of power per width over the periods, and each
    narrower slab against the widest, sorted by period whatever order the modes came in."""
    from studies.bed_modes import slab_lines

    def run(power: float) -> dict:
        return {"power_mean": power, "power_se": 0.05, "velocity_mean": 0.15, "velocity_se": 0.003}

    summaries = {
        "treadmill-slab12": [run(3.0), run(3.2)],
        "treadmill-slab6": [run(3.3), run(3.5)],
        "fixed-walls": [run(2.7)],  # not a slab: left out
    }
    spread, narrow = slab_lines(summaries)
    assert spread.endswith("spreads by 9.2 % over their periods")  # (3.4 - 3.1) / 3.25
    assert narrow.startswith("  treadmill-slab6 vs treadmill-slab12 (2 and 2 seeds)")
    # 3.4 / 3.1 - 1 = +9.7 %, a 95 % interval of t(2) 4.30 x 0.1414 / 3.1 (Welch, equal variances: 2 df).
    assert "power +9.7 +- 19.6 %" in narrow and "velocity +0.0 +- " in narrow
    assert slab_lines({"treadmill-slab6": [run(3.0)], "fixed-walls": [run(2.7)]}) == []


def test_the_cost_by_the_seeds_spread_counts_the_packing_the_within_run_error_leaves_out():
    """``1% seeds``: seeds whose means spread more than their runs' own errors say cost more
    than ``to 1% SE`` says; with one seed there is no spread to tell."""
    from studies.bed_modes import seed_steps_to_one_percent, steps_to_one_percent

    def run(power: float) -> dict:
        return {"power_mean": power, "power_se": 0.02, "sphere_steps_total": 1e9}

    runs = [run(1.9), run(2.0), run(2.1)]  # sd 0.1 of a mean 2.0: 5 %, where each run says 1 %
    assert seed_steps_to_one_percent(runs) == pytest.approx(25 * 1e9)
    assert steps_to_one_percent(runs[1]) == pytest.approx(1e9)
    assert math.isnan(seed_steps_to_one_percent(runs[:1]))


def test_slabs_whose_power_follows_their_packing_agree_at_one_packing():
    """Slabs of one power per width at any one packing, whose beds happened to settle denser or
    looser: their raw means differ, their comparison at one packing does not; runs without
    their bed's packing get the raw comparison alone."""
    from studies.bed_modes import slab_lines

    def run(porosity: float) -> dict:
        power = 3.0 + 30.0 * (porosity - 0.585)  # looser beds take more power (as measured)
        return {
            "power_mean": power,
            "power_se": 0.05,
            "velocity_mean": 0.15,
            "velocity_se": 0.003,
            "bed_packing_porosity": porosity,
        }

    summaries = {
        "treadmill-slab6": [run(0.590), run(0.600)],
        "treadmill-slab9": [run(0.575), run(0.585)],
        "treadmill-slab12": [run(0.580), run(0.590)],
    }
    lines = slab_lines(summaries)
    assert "treadmill-slab6 vs treadmill-slab12 (2 and 2 seeds): power +10.0 +- " in lines[1]
    adjusted = lines[-1]
    assert adjusted.startswith("  at one packing (power on the beds' porosity, 2 residual df): slope 30 +- ")
    assert re.search(r"treadmill-slab6 vs treadmill-slab12 [+-]0.0 \+- 0.0 %", adjusted)
    assert re.search(r"treadmill-slab9 vs treadmill-slab12 [+-]0.0 \+- 0.0 %", adjusted)
    for runs in summaries.values():
        runs[0]["bed_packing_porosity"] = None
    assert len(slab_lines(summaries)) == 3  # the spread and the two raw comparisons


def test_a_longer_transient_can_drive_on_the_soil_settled_for_a_shorter_drive():
    """``--soil-turns``: the soil sized for 3 turns (1.736 m here, as settled for a 1-turn
    transient and a 2-turn window) under a drive of 4, so that beds already settled serve a
    2-turn transient; without it the soil grows with the drive."""
    from analysis.core.clumps import soil_length
    from studies.bed_modes import CASE, mode_config

    base = load_config(CASE)
    settled = mode_config(base, "treadmill-slab6", transient=1, window=2, seeds=3, tile=0.062, soil="drive")
    longer = mode_config(
        base, "treadmill-slab6", transient=2, window=2, seeds=3, tile=0.062, soil="drive", soil_turns=3
    )
    assert soil_length(longer["bed"]) == soil_length(settled["bed"]) == pytest.approx(1.736)
    assert longer["bed"] == settled["bed"]  # the same bed job: its settled beds are reused
    simulation = longer["simulation"]
    assert simulation["drive"] == {"turns": 4} and simulation["steady_start"] == {"turns": 2}
    grown = mode_config(base, "treadmill-slab6", transient=2, window=2, seeds=3, tile=0.062, soil="drive")
    assert soil_length(grown["bed"]) > soil_length(settled["bed"])


def forced_run(folder, *, amplitude: float, noise: float, seed: int) -> None:
    """A run folder whose window of power is 2 W plus a grouser-locked sinusoid plus white noise."""
    import json

    import numpy as np

    from analysis.core import quantities
    from analysis.core.series_files import write_series

    omega, grousers, rows = 3.0, 12, 4000
    time = np.arange(rows) * 2e-3
    rng = np.random.default_rng(seed)
    series = np.zeros((rows, len(quantities.SERIES)))
    series[:, quantities.SERIES_NAMES.index("time")] = time
    power = 2.0 + amplitude * np.sin(grousers * omega * time) + rng.normal(0.0, noise, rows)
    series[:, quantities.SERIES_NAMES.index("power")] = power
    folder.mkdir(parents=True)
    write_series(folder / "timeseries.csv", series)
    summary = {"window_start_time": float(time[rows // 4]), "sphere_steps_total": 1e9}
    (folder / "summary.json").write_text(json.dumps(summary))
    params = {"vehicle": {"omega": omega, "outline": {"type": "straight_grousers", "count": grousers}}}
    (folder / "run.params.json").write_text(json.dumps(params))


def test_the_grouser_forcing_check_separates_a_locked_waveform_from_the_noise(tmp_path):
    """Of a window whose power is half a grouser sinusoid's variance, the check finds that share and
    an error with it taken out below Geyer's; on noise alone the three errors agree, and the
    table's cost ratios, from equal runs, are 1 whichever error they use."""
    from studies.bed_modes import forcing_check, forcing_table

    forced_run(tmp_path / "forced", amplitude=0.1 * 2**0.5, noise=0.1, seed=1)
    forced_run(tmp_path / "noise", amplitude=0.0, noise=0.1, seed=2)
    forced, noise = forcing_check(tmp_path / "forced"), forcing_check(tmp_path / "noise")
    assert forced["forcing_share"] == pytest.approx(0.5, abs=0.05)
    assert forced["detrended"] < 0.5 * forced["geyer"]
    assert forced["detrended"] == pytest.approx(0.1 / math.sqrt(3000), rel=0.2)  # the noise's own
    assert noise["forcing_share"] < 0.02
    # Scrambling each period's phase leaves the sinusoid in no bin: the floor is the noise's.
    assert forced["noise_share"] < 0.05 and noise["noise_share"] < 0.02
    assert noise["detrended"] == pytest.approx(noise["geyer"], rel=0.1)
    assert noise["batches"] == pytest.approx(noise["geyer"], rel=0.5)
    smooth = tmp_path / "smooth"
    forced_run(smooth, amplitude=0.0, noise=0.1, seed=3)
    (smooth / "run.params.json").write_text('{"vehicle": {"omega": 3.0, "outline": {"type": "smooth"}}}')
    assert forcing_check(smooth) is None
    lines = forcing_table({"fixed-walls": [noise], "treadmill-walls": [noise]})
    row = lines[2].split()
    assert row[0] == "treadmill-walls" and [float(v) for v in row[5:]] == [1.0, 1.0, 1.0]


def test_a_recorded_run_is_restored_whole_and_a_record_of_another_run_is_refused(tmp_path):
    """A finished run kept in ``studies/records`` comes back on a machine without its folder (its
    summary, bed and parameters byte for byte; of its series, what the study derived from it,
    which the report reads in its place), and then counts as done (``job`` neither settles nor
    drives it); a record made with other run parameters is refused with the key named, as is a
    finished run in the job's folder that lacks a parameter the benchmark adds; an unfinished run
    is not kept."""
    import hashlib
    import json

    from analysis.datasets.series import read_series
    from studies import records
    from studies.bed_modes import CASE, RUN_ID, mode_config, recorded_forcing_check
    from studies.jobs import job

    config = mode_config(load_config(CASE), "treadmill-slab6", transient=2, window=2, seeds=1, tile=0.062)
    run = expand(config).runs[RUN_ID.format(seed=1)]
    out = tmp_path / "out-case"
    folder = out / "treadmill-slab6" / "seed1"
    forced_run(folder, amplitude=0.05, noise=0.1, seed=4)
    params = {**run, "inputs": {"bed": "elsewhere"}, "job_id": "x", "checkpoint": {}, "outputs": {}}
    (folder / "run.params.json").write_text(json.dumps(params))
    (folder / "bed.json").write_text(json.dumps({"packing_porosity": 0.58}))
    record = records.record_folder(out, folder, records=tmp_path / "records")
    assert record == tmp_path / "records" / "out-case" / "treadmill-slab6" / "seed1"
    records.keep(folder, record, {"forcing_check": {"forcing_share": 0.25}})
    # The series is not kept: its row count and digest are, beside what the study derived from it.
    assert sorted(p.name for p in record.iterdir()) == [
        "bed.json",
        "run.params.json",
        "series.json",
        "summary.json",
    ]
    kept = json.loads((record / "series.json").read_text())
    series = (folder / "timeseries.csv").read_bytes()
    assert kept["sha256"] == hashlib.sha256(series).hexdigest()
    assert kept["rows"] == len(read_series(folder / "timeseries.csv")) > 0
    fresh = tmp_path / "fresh" / "treadmill-slab6" / "seed1"
    assert records.restore(record, fresh, run)
    for name in ("bed.json", "run.params.json", "summary.json"):
        assert (fresh / name).read_bytes() == (folder / name).read_bytes(), name
    assert not (fresh / "timeseries.csv").exists()
    assert records.derived(fresh) == {"forcing_check": {"forcing_share": 0.25}}
    assert recorded_forcing_check(fresh) == {"forcing_share": 0.25}
    assert not records.restore(record, fresh, run)  # a folder with a summary is left as it is
    # Restored, the run is done: no YADE job starts (it would fail here, with no bed file).
    again = tmp_path / "again"
    summary = job(config, RUN_ID.format(seed=1), again, "restored", record)
    assert summary == json.loads((folder / "summary.json").read_text())
    assert not (again / "bed.log").exists() and not (again / "run.log").exists()
    other = {**run, "rpm": 2 * run["rpm"]}
    with pytest.raises(ValueError, match=r"\(rpm\)"):
        records.restore(record, tmp_path / "other", other)
    # A run finished before a parameter the benchmark now adds is not taken for the one asked.
    control = {"join_control": {"ahead": 0.1, "length": 0.06}}
    with pytest.raises(ValueError, match=r"again: finished with other run parameters \(join_control\)"):
        job(config, RUN_ID.format(seed=1), again, "restored", None, control)
    unfinished = tmp_path / "unfinished"
    unfinished.mkdir()
    with pytest.raises(FileNotFoundError, match="summary.json"):
        records.keep(unfinished, tmp_path / "records" / "unfinished")
