"""``make bed-modes``: the bed modes side by side on one case, and whether they agree.

The reference wheel of ``studies/bed-modes-case.yaml`` at its highest speed, driven for a
``--transient`` plus a ``--window`` in turns (early stop off, so every mode
averages the same window), on ``--seeds`` bed replicates in each of:

- ``fixed-walls``: a fixed bed long enough for the drive between its clearances;
- ``fixed-symmetry``: the same bed and wheel halved against a symmetry plane;
- ``treadmill-walls`` and ``treadmill-symmetry``: a window of tiles moving with the wheel;
- ``treadmill-slab6``, ``-slab9``, ``-slab12`` (on request, ``--modes``): plane-strain slabs
  of 6, 9 and 12 grain sizes' period, for the slab's convergence with its width.

Prints per mode the spheres, the work (sphere-steps of the whole run), the
steady mean power and velocity over seeds with their standard errors, the
sphere-steps per effective sample of mean power, and each mode's difference
from ``fixed-walls`` in combined standard errors (the criterion:
within 2). Jobs run directly through the YADE launcher, ``--cores`` at a
time, in ``studies/out-modes/``; a finished job is not run again, and an
interrupted one resumes from its checkpoint.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from analysis.campaign import clearance, cost
from analysis.campaign.config import load_config, validate
from analysis.campaign.expand import derive_sets, expand
from analysis.core.clumps import mean_grain_size
from analysis.core.steady_state import (
    batch_means_se,
    mean_and_se,
    phase_detrended_se,
    phase_locked_part,
    scaled_to_tolerance,
)
from analysis.datasets.series import read_series
from analysis.stats.sign_test import sign_test
from analysis.stats.uncertainty import covariate_adjusted_differences, student_t_quantile
from studies import records
from studies.jobs import job, job_run

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "studies" / "out-modes"
# The case the modes are measured on (docs/studies/bed-modes.md).
CASE = ROOT / "studies" / "bed-modes-case.yaml"
# Mode name: bed mode, lateral mode and, for a plane-strain slab, its period in mean grain sizes.
MODES = {
    "fixed-walls": ("fixed", "walls", None),
    "fixed-symmetry": ("fixed", "symmetry", None),
    "treadmill-walls": ("treadmill", "walls", None),
    "treadmill-symmetry": ("treadmill", "symmetry", None),
}
DEFAULT_MODES = list(MODES)
# The slab's convergence with its period (not run by default: ask for them with --modes).
MODES.update({f"treadmill-slab{n}": ("treadmill", "periodic", n) for n in (6, 9, 12)})
RUN_ID = "set1_speed1_seed{seed}"


# The bed every mode shares: the schema's clearances for the case's wheels (a
# wheel width to the side walls, 0.75 diameters deep), except that the half wheel against
# a symmetry plane is let be 1.3 grains wide (bed.clearance.section): this coarse case is
# the symmetry mode's worst.
BED = {"width": 0.15, "depth": 0.075, "clearance": {"section": 1.0}}


def mode_config(
    base: dict,
    mode: str,
    *,
    transient: float,
    window: float,
    seeds: int,
    tile: float,
    soil: str = "window",
    soil_turns: float | None = None,
) -> dict:
    """``base``'s first two sets at its highest speed on a bed of ``mode``, clear of its boundaries.

    A fixed bed is as long as its clearances plus 1.2 times the no-slip travel of the
    drive; a treadmill window is the fewest tiles that keep the front clearance. Its soil
    (``bed.settled_length``) is the window's own (``soil="window"``: the soil comes round
    every window length) or, with ``soil="drive"``, whole tiles for
    that travel plus the window, so that no run meets a packing twice, as on the fixed bed.
    ``soil_turns`` sizes that soil for fewer turns than the drive's (default: the drive's),
    so that a longer transient can be driven on beds already settled: a slipping wheel
    travels less than the 1.2 no-slip turns allowed for (the report says if a run drove
    round its soil).
    """
    config = copy.deepcopy(base)
    bed_mode, lateral_mode, slab_grains = MODES[mode]
    config.update(campaign=f"bench-{mode}", rpm=[max(config["rpm"])], seeds=seeds)
    config["vehicle"]["sets"] = config["vehicle"]["sets"][:2]  # a campaign has a scaled set too
    config["bed"] = {**copy.deepcopy(BED), "mode": bed_mode, "lateral": lateral_mode}
    if slab_grains:
        config["bed"]["width"] = round(slab_grains * mean_grain_size(config["material"]["clumps"]), 5)
    sim = config["simulation"]
    sim.update(drive={"turns": transient + window}, steady_start={"turns": transient})
    sim["early_stop"]["enabled"] = False
    config = validate(config)
    footprint = derive_sets(config)[0]["footprint"]

    def travel(turns: float) -> float:  # 1.2 times the no-slip travel: a grousered wheel can outrun its rim
        return 1.2 * turns * math.pi * config["vehicle"]["diameter"]

    if bed_mode == "fixed":
        config["bed"]["length"] = round(
            2 * clearance.track(config["bed"], footprint).start_x + travel(transient + window), 3
        )
    else:
        config["bed"]["tile_length"] = tile
        config["bed"]["length"] = round(clearance.fewest_tiles(config["bed"], footprint) * tile, 6)
        if soil == "drive":
            turns = transient + window if soil_turns is None else soil_turns
            config["bed"]["settled_length"] = round(
                math.ceil((travel(turns) + config["bed"]["length"]) / tile - 1e-9) * tile, 6
            )
            config = validate(config)
    return config


def join_control(treadmill: dict) -> dict:
    """Where the treadmill of config ``treadmill`` releases its tiles, for a fixed bed's control
    of its joins (the run parameter ``join_control``, ``treadmill.joins.watch_as_joins``).

    The window of ``n`` tiles of length ``L`` moves a tile each ``L`` the vehicle drives from
    its start ``x0`` (window coordinates): at the move at ``x0 + k L`` the released tile spans
    ``k L + (n - 2) L`` to ``k L + (n - 1) L``, so its rear face is ``(n - 2) L - x0`` ahead.
    """
    run = expand(treadmill).runs[RUN_ID.format(seed=1)]
    length = run["bed"]["tile_length"]
    tiles = round(run["bed"]["length"] / length)
    return {"ahead": (tiles - 2) * length - run["track"]["start_x"], "length": length}


def mode_job(config: dict, mode: str, seed: int, out: Path = OUT, extra: dict | None = None) -> dict:
    """Settle the bed and drive the reference run of one mode and seed in ``out`` (each skipped if done).

    A finished run is recorded in ``studies/records/`` (:mod:`studies.records`; commit it), and
    a recorded one is restored rather than run again. ``extra``: parameters added to the run's.
    """
    folder = out / mode / f"seed{seed}"
    record = records.record_folder(out, folder)
    return job(
        config, RUN_ID.format(seed=seed), folder, f"{mode}-seed{seed}", record, extra, derive_from_series
    )


def derive_from_series(folder: Path) -> dict:
    """What the report computes from a finished run's series, kept in its record: the forcing check."""
    return {"forcing_check": forcing_check(folder)}


def recorded_forcing_check(folder: Path) -> dict | None:
    """:func:`forcing_check` of the run in ``folder``: from its series, or from its record's
    (a restored run has no series, its record keeps what the check gave)."""
    if (folder / records.SERIES).exists():
        return forcing_check(folder)
    return records.derived(folder).get("forcing_check")


def steps_to_one_percent(summary: dict) -> float:
    """The sphere-steps of enough runs like this one for a standard error of 1 % of mean power,
    were each run's error only its own within-run one.

    Runs repeated on other seeds average as one over the root of their number, so the work
    needed is this run's sphere-steps, transient included, times its relative variance
    (``analysis.core.steady_state.scaled_to_tolerance``): ``(power_se / power_mean / 0.01) ** 2``.
    Seeds also differ in their packing, so this is a lower bound on that work
    (:func:`seed_steps_to_one_percent` is the seeds' own). It is not the cost of one
    longer run: a fixed bed grows with its travel, a treadmill does not. This is the cost at
    equal standard error, which sphere-steps per effective sample is not when the modes'
    samples differ in variance: a half wheel against a symmetry plane has half the
    contacts, so twice its power (the whole wheel's estimate) fluctuates about twice the
    whole wheel's variance per sample, and halving the spheres buys no precision.
    """
    relative = summary["power_se"] / summary["power_mean"]
    return scaled_to_tolerance(float(summary["sphere_steps_total"]), relative, 0.01)


def seed_steps_to_one_percent(runs: list[dict]) -> float:
    """The sphere-steps of enough seeds of a mode for a standard error of 1 % of its mean power,
    from the spread of its seeds' means (packing and within-run noise both): the runs' mean
    sphere-steps times ``(sd / mean / 0.01) ** 2``. Unknown (nan) with fewer than 2 seeds;
    with 3, the spread's variance is uncertain by a factor of several.
    """
    if len(runs) < 2:
        return math.nan
    means = np.array([s["power_mean"] for s in runs], dtype=float)
    relative = float(means.std(ddof=1) / means.mean())
    work = float(np.mean([s["sphere_steps_total"] for s in runs]))
    return scaled_to_tolerance(work, relative, 0.01)


def seed_statistics(values: list[float], within: list[float]) -> tuple[float, float, float]:
    """Mean over seeds, its standard error and its degrees of freedom.

    With two seeds or more the error is the seed-to-seed spread's (within-run noise
    included); with one, only the run's own (``within``: its standard error, infinite
    degrees of freedom), which leaves out the packing-to-packing spread.
    """
    array = np.asarray(values, dtype=float)
    if array.size < 2:
        return float(array.mean()), float(within[0]), math.inf
    return float(array.mean()), float(array.std(ddof=1) / math.sqrt(array.size)), float(array.size - 1)


def mode_statistics(runs: list[dict], key: str) -> tuple[float, float, float]:
    """:func:`seed_statistics` of one mode's runs' steady mean ``key`` (``power``, ``velocity``)."""
    return seed_statistics([s[f"{key}_mean"] for s in runs], [s[f"{key}_se"] for s in runs])


def welch_interval(ours: tuple, reference: tuple) -> tuple[float, float]:
    """The relative difference ``ours / reference - 1`` and the half-width of its 95 % interval.

    Welch's interval on the difference of two seed means (Welch-Satterthwaite degrees
    of freedom), divided by the reference mean: with three seeds a mode is shown
    to agree only as well as this interval is narrow.
    """
    (a, se_a, df_a), (b, se_b, df_b) = ours, reference
    se = math.hypot(se_a, se_b)
    if not math.isfinite(se) or se == 0:
        return (a - b) / b, math.nan
    spread = se_a**4 / df_a + se_b**4 / df_b
    df = se**4 / spread if spread > 0 else math.inf  # run errors alone: a normal interval
    return (a - b) / b, student_t_quantile(0.975, df) * se / abs(b)


def table(summaries: dict[str, list[dict]]) -> list[str]:
    """The benchmark's lines: cost and steady means per mode, and each mode against ``fixed-walls``."""
    lines = [
        f"{'mode':19s} {'spheres':>7s} {'sph-steps':>9s} {'P (W)':>7s} {'+-':>6s} {'V (m/s)':>7s} {'+-':>6s} "
        f"{'steady':>6s} {'n_eff P':>7s} {'steps/eff':>9s} {'to 1% SE':>9s} {'x fewer':>7s} "
        f"{'1% seeds':>9s} {'x seeds':>7s} {'P vs fixed-walls':>16s} {'V vs fixed-walls':>16s}"
    ]
    reference = summaries.get("fixed-walls", [])
    reference_cost = float(np.mean([steps_to_one_percent(s) for s in reference])) if reference else math.nan
    reference_seeds = seed_steps_to_one_percent(reference) if reference else math.nan
    for mode, runs in summaries.items():
        power, velocity = mode_statistics(runs, "power"), mode_statistics(runs, "velocity")
        to_one_percent = float(np.mean([steps_to_one_percent(s) for s in runs]))
        by_seeds = seed_steps_to_one_percent(runs)
        n_eff = float(np.mean([s["power_n_eff"] for s in runs]))
        work = float(np.mean([s["sphere_steps_total"] for s in runs]))
        steady = sum(bool(s["steady"]) for s in runs)
        compared = []
        for ours, key in ((power, "power"), (velocity, "velocity")):
            if mode == "fixed-walls" or not reference:
                compared.append("")
                continue
            difference, half = welch_interval(ours, mode_statistics(reference, key))
            compared.append(f"{100 * difference:+.1f} +- {100 * half:.1f} %")
        lines.append(
            f"{mode:19s} {np.mean([s['spheres'] for s in runs]):7.0f} {work:9.3g} {power[0]:7.4g} "
            f"{power[1]:6.2g} {velocity[0]:7.4g} {velocity[1]:6.2g} {steady:3d}/{len(runs):<2d} {n_eff:7.1f} "
            f"{work / n_eff:9.3g} {to_one_percent:9.3g} {reference_cost / to_one_percent:7.2f} "
            f"{by_seeds:9.3g} {reference_seeds / by_seeds:7.2f} {compared[0]:>16s} {compared[1]:>16s}"
        )
    lines += slab_lines(summaries)
    lines.append(
        "P, V: steady means over seeds (the whole wheel's), +- their standard error over seeds (within-run "
        "noise included; with one seed the run's own, which leaves out the packing spread); "
        "steady: runs whose window passed the steadiness test; steps/eff: sphere-steps per "
        "effective sample of mean power; to 1% SE: sphere-steps of enough runs (seeds) for a standard error "
        "of 1 % of mean power from each run's within-run error (steps_to_one_percent; a lower bound), "
        "mean over seeds, and how many times fewer than fixed-walls: the cost at equal standard error, "
        "where a half wheel's power, twice as noisy per sample, counts; 1% seeds, x seeds: the same "
        "from the seeds' spread (packing included; loose with 3 seeds); vs fixed-walls: relative "
        "difference of the seed means with its 95 % Welch interval (agreement: the interval holds 0; "
        "its width is what the comparison can resolve)"
    )
    return lines


def slab_lines(summaries: dict[str, list[dict]]) -> list[str]:
    """The plane-strain slabs' convergence with their period: the spread of their power per width,
    and each narrower slab against the widest, with the 95 % Welch interval of the difference.

    Every slab's power and velocity are the whole wheel's from its share of the width, so
    per width they compare directly; a slab whose interval holds 0 agrees with the widest.
    Each slab's beds settle in their own periodic cells and their packing scatters, and
    power follows it (on the 1-turn slabs the denser beds took less). So, where the runs carry
    their bed's ``bed_packing_porosity``, the slabs are also compared at one packing
    (``analysis.stats.uncertainty.covariate_adjusted_differences``), which takes that scatter out.
    """
    slabs = sorted((MODES[mode][2], mode) for mode in summaries if MODES[mode][2])
    if len(slabs) < 2:
        return []
    means = [mode_statistics(summaries[mode], "power")[0] for _, mode in slabs]
    spread = (max(means) - min(means)) / float(np.mean(means))
    lines = [f"plane-strain slabs: power per width spreads by {100 * spread:.1f} % over their periods"]
    widest = slabs[-1][1]
    for _, mode in slabs[:-1]:
        compared = []
        for key in ("power", "velocity"):
            ours, theirs = mode_statistics(summaries[mode], key), mode_statistics(summaries[widest], key)
            difference, half = welch_interval(ours, theirs)
            compared.append(f"{key} {100 * difference:+.1f} +- {100 * half:.1f} %")
        lines.append(
            f"  {mode} vs {widest} ({len(summaries[mode])} and {len(summaries[widest])} seeds): "
            + ", ".join(compared)
        )
    runs = [(mode, s) for _, mode in slabs for s in summaries[mode]]
    packings = [s.get("bed_packing_porosity") for _, s in runs]
    if None in packings:
        return lines
    adjusted = covariate_adjusted_differences(
        [s["power_mean"] for _, s in runs], [mode for mode, _ in runs], packings, widest
    )
    if adjusted is None:
        return lines
    lines.append(
        f"  at one packing (power on the beds' porosity, {adjusted.df} residual df): slope "
        f"{adjusted.slope:.3g} +- {adjusted.slope_se:.2g} W per unit porosity; "
        + "; ".join(
            f"{mode} vs {widest} {100 * difference:+.1f} +- {100 * half:.1f} %"
            for mode, (difference, half) in adjusted.differences.items()
        )
    )
    return lines


def joins_table(summaries: dict[str, list[dict]], tolerance: float) -> list[str]:
    """Each treadmill mode's joins over its seeds: the released tile's largest kinetic energy over
    ``M g h``, the tile behind it's over the same samples, and the joins over the at-rest tolerance.

    With a vehicle on the bed the released tile also moves with the vehicle's disturbance,
    so these bound a join's own motion from above; the tile behind it, nearer the vehicle,
    shows how much the vehicle stirs there (``treadmill.joins.watch_join``). A fixed bed's row
    (``<mode> control``) is the control: the same figures of its unbroken grains where its
    lateral mode's treadmill releases a tile (``treadmill.joins.watch_as_joins``), the vehicle's
    disturbance there. Not a twin: the treadmill's tile was held until its release and has a
    held tile ahead of it, the control's grains were free all along, so a released tile above
    its control shows the join and the hold together. Whether a join alone sets a tile moving
    is the no-vehicle check's (``tests/test_tiles.py``). Each treadmill beside the control of
    its lateral mode pairs its k-th released tile with the control's k-th watch of the same
    seed (each after k tile lengths driven) and gives the pairs, those in which its tile moved
    more, the median ratio and the exact sign test's p (:func:`analysis.paired.sign_test`,
    the pairs taken as independent, which pairs of one run are not: optimistic).
    """
    lines = [
        f"{'treadmill joins':23s} {'joins':>5s} {'released max':>12s} {'median':>8s} "
        f"{'behind max':>10s} {'median':>8s} {'over tol':>8s} {'pairs':>5s} {'more':>4s} {'ratio':>6s} "
        f"{'p':>5s}"
    ]

    def watched(mode: str) -> tuple[str, str]:
        if MODES[mode][0] == "treadmill":
            return "treadmill_join", mode
        return "join_control", f"{mode} control"

    def pooled(runs: list[dict], key: str) -> list[float]:
        return [value for s in runs for value in s.get(key, []) if value is not None]

    def paired(runs: list[dict], control_runs: list[dict]) -> tuple[list[float], list[float]]:
        """The k-th released tile and the k-th control watch of each seed both ran."""
        controls = {s.get("seed"): s.get("join_control_kinetic_ratios", []) for s in control_runs}
        ours: list[float] = []
        theirs: list[float] = []
        for s in runs:
            # One run can watch a move more than the other before its drive ends: the common ones.
            mine_all, its_all = s.get("treadmill_join_kinetic_ratios", []), controls.get(s.get("seed"), [])
            for mine, its in zip(mine_all, its_all, strict=False):
                if mine is not None and its is not None:
                    ours.append(mine)
                    theirs.append(its)
        return ours, theirs

    control_runs = {MODES[mode][1]: runs for mode, runs in summaries.items() if MODES[mode][0] == "fixed"}
    for mode, runs in summaries.items():
        prefix, name = watched(mode)
        released = pooled(runs, f"{prefix}_kinetic_ratios")
        behind = pooled(runs, f"{prefix}_behind_kinetic_ratios")
        if not released:
            continue
        behind_text = f"{'-':>10s} {'-':>8s}"  # runs from before the tile behind was watched
        if behind:
            behind_text = f"{max(behind):10.2g} {np.median(behind):8.2g}"
        against = f"{'-':>5s} {'-':>4s} {'-':>6s} {'-':>5s}"
        if MODES[mode][0] == "treadmill" and MODES[mode][1] in control_runs:
            ours, theirs = paired(runs, control_runs[MODES[mode][1]])
            if ours:
                found = sign_test(ours, theirs)
                ratio = np.median(
                    np.divide(ours, theirs, out=np.full(len(ours), np.inf), where=np.array(theirs) > 0)
                )
                against = f"{len(ours):5d} {found.more:4d} {ratio:6.2g} {found.p_two_sided:5.2f}"
        over = sum(r > tolerance for r in released)
        lines.append(
            f"{name:23s} {len(released):5d} {max(released):12.2g} {np.median(released):8.2g} "
            f"{behind_text} {over:8d} {against}"
        )
    lines.append(
        f"joins: each released tile's largest kinetic energy over M g h after its join, and the tile "
        f"behind it's (nearer the vehicle), with the vehicle driving: an upper bound on the join's own; "
        f"control: a fixed bed's free grains as far ahead of its vehicle, over the same samples (no join, "
        f"no hold); "
        f"over tol: released tiles above the bed's at-rest tolerance ({tolerance:g}); "
        f"pairs, more, ratio, p: each released tile against its control after as many tile lengths "
        f"driven on the same seed, the pairs in which the released tile moved more, the median "
        f"released/control, and the exact two-sided sign test (the join and the hold together, "
        f"against another run; pairs taken as independent: optimistic)"
    )
    return lines


# Draws of scrambled grouser phases for the forcing check's noise floor.
FLOOR_DRAWS = 20


def forcing_check(folder: Path) -> dict | None:
    """How much of one run's standard error of mean power is its wheel's grouser forcing
    (None for a vehicle without a grouser count: no grouser phase to lock to).

    The run's window of power (``timeseries.csv`` from ``summary.json``'s window start), its
    error three ways: Geyer's (the runs' own, :func:`analysis.core.steady_state.mean_and_se`), Geyer's
    with the grouser-phase-locked waveform taken out (:func:`analysis.core.steady_state.phase_detrended_se`)
    and from batches of two grouser periods (:func:`analysis.core.steady_state.batch_means_se`). Geyer's
    counts a steady forcing as noise, but how far that moves its error depends on the noise's
    correlation time (:func:`analysis.core.steady_state.phase_detrended_se`): where it is near a third
    of a period, as in the wheel runs, the ratios barely move even for a strong forcing. What
    tells is the waveform's share of the variance against its noise floor (``noise_share``):
    the share 24 phase bins take from the same series with each grouser period's phase
    shifted at random (mean of :data:`FLOOR_DRAWS`), since bin means fit some noise too.
    """
    params = json.loads((folder / "run.params.json").read_text())
    if "count" not in params["vehicle"].get("outline", {}):
        return None
    summary = json.loads((folder / "summary.json").read_text())
    series = read_series(folder / "timeseries.csv")
    window = series[series["time"] >= summary["window_start_time"]]
    time, power = window["time"].to_numpy(), window["power"].to_numpy()
    omega, grousers = params["vehicle"]["omega"], params["vehicle"]["outline"]["count"]
    phase = grousers * omega * time
    periods = ((phase - phase[0]) // (2 * math.pi)).astype(int)  # each sample's grouser period

    def locked_share(phases: np.ndarray) -> float:
        return float(np.var(phase_locked_part(power, phases)) / np.var(power))

    # What noise alone puts in the phase bins: the same series, each grouser period's phase
    # shifted at random, so that nothing is locked to it.
    shifts = np.random.default_rng(0).uniform(0, 2 * math.pi, (FLOOR_DRAWS, periods.max() + 1))
    return {
        "geyer": mean_and_se(power)[1],
        "detrended": phase_detrended_se(power, phase),
        "batches": batch_means_se(power, periods // 2),
        "forcing_share": locked_share(phase),
        "noise_share": float(np.mean([locked_share(phase + shift[periods]) for shift in shifts])),
        "power_mean": float(np.mean(power)),
        "sphere_steps_total": float(summary["sphere_steps_total"]),
    }


def forcing_table(checks: dict[str, list[dict]]) -> list[str]:
    """Per mode, the :func:`forcing_check` of its runs, and the cost at equal error with each error.

    ``x fewer`` is :func:`steps_to_one_percent`'s ratio to ``fixed-walls`` with the errors of that
    column: if the grouser forcing distorted the comparison, the three would differ.
    """

    def work_to_one_percent(runs: list[dict], key: str) -> float:
        return float(np.mean([steps_to_one_percent({**r, "power_se": r[key]}) for r in runs]))

    keys = ("geyer", "detrended", "batches")
    reference = checks.get("fixed-walls")
    lines = [
        f"{'grouser forcing':19s} {'share':>6s} {'noise':>6s} {'detr/Geyer':>10s} {'batch/Geyer':>11s} "
        + " ".join(f"{'x ' + key:>11s}" for key in keys)
    ]
    for mode, runs in checks.items():
        share, floor = (np.mean([r[key] for r in runs]) for key in ("forcing_share", "noise_share"))
        ratios = [np.mean([r[key] / r["geyer"] for r in runs]) for key in keys[1:]]
        fewer = [
            work_to_one_percent(reference, key) / work_to_one_percent(runs, key) if reference else math.nan
            for key in keys
        ]
        lines.append(
            f"{mode:19s} {share:6.3f} {floor:6.3f} {ratios[0]:10.3f} {ratios[1]:11.3f} "
            + " ".join(f"{value:11.2f}" for value in fewer)
        )
    lines.append(
        "grouser forcing: share of the window's power variance locked to the grouser phase (24 bins), "
        "and noise: what the bins take with each grouser period's phase scrambled (the share's floor); "
        "detr/Geyer, batch/Geyer: the standard error with that waveform taken out, and from batches of "
        "two grouser periods, over Geyer's (the runs'), mean over seeds; x geyer, x detrended, x batches: "
        "to 1% SE's ratio to fixed-walls (x fewer) with each of the three errors"
    )
    return lines


def packing_table(porosities: dict[str, list[float]]) -> list[str]:
    """The beds' packing per mode, and each treadmill's fresh bed against the fixed bed it stands for.

    ``porosities``: each mode's beds' bulk porosity under the surface (``packing_porosity``
    of ``bed.json``, one a seed). A treadmill is compared with the fixed bed of its own
    lateral mode: a bed half as wide between a side wall and the symmetry plane has twice
    the share of grains within a grain of a wall, where they pack looser, so across lateral
    modes the difference is the walls', not the tiles'.
    """
    lines = [f"{'bed packing':19s} {'beds':>4s} {'porosity':>8s} {'sd':>7s} {'range':>13s} {'vs fixed':>22s}"]
    for mode, values in porosities.items():
        array = np.asarray(values, dtype=float)
        spread = float(array.std(ddof=1)) if array.size > 1 else math.nan
        bed_mode, lateral_mode, _ = MODES[mode]
        fixed = porosities.get(f"fixed-{lateral_mode}")
        compared = ""
        if bed_mode == "treadmill" and fixed:
            compared = f"{100 * (array.mean() / np.mean(fixed) - 1):+.2f} % of fixed-{lateral_mode}"
        lines.append(
            f"{mode:19s} {array.size:4d} {array.mean():8.4f} {spread:7.4f} "
            f"{array.min():6.4f}-{array.max():6.4f} {compared:>22s}"
        )
    lines.append(
        "porosity: bulk, in a band two grains thick two grains under the bed's top (settle_bed.packing), "
        "mean over seeds; vs fixed: the treadmill's fresh bed against the fixed bed of its lateral mode "
        "(the bound: within 1 %)"
    )
    return lines


def main(argv: list[str] | None = None) -> int:
    """Run every mode's jobs and print the table."""
    parser = argparse.ArgumentParser(prog="make bed-modes")
    parser.add_argument("--configfile", default=str(CASE))
    parser.add_argument("--modes", nargs="+", default=DEFAULT_MODES, choices=list(MODES))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--transient", type=float, default=0.5, help="turns before the window")
    parser.add_argument("--window", type=float, default=1.0, help="turns averaged")
    parser.add_argument("--tile", type=float, default=0.09, help="treadmill tile length, m")
    parser.add_argument(
        "--soil",
        choices=("window", "drive"),
        default="window",
        help="a treadmill's soil: the window's length, or long enough that no run meets a packing twice",
    )
    parser.add_argument(
        "--soil-turns",
        type=float,
        default=None,
        help="with --soil drive: the turns the soil is sized for (default: the drive's)",
    )
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument(
        "--out", type=Path, default=OUT, help="where the jobs run (one folder per transient and window)"
    )
    parser.add_argument(
        "--report", action="store_true", help="print the table of the jobs done so far; run nothing"
    )
    args = parser.parse_args(argv)
    base = load_config(args.configfile)
    configs = {
        mode: mode_config(
            base,
            mode,
            transient=args.transient,
            window=args.window,
            seeds=args.seeds,
            tile=args.tile,
            soil=args.soil,
            soil_turns=args.soil_turns,
        )
        for mode in args.modes
    }
    # A fixed bed watches its grains where its lateral mode's treadmill releases tiles.
    extras = {
        mode: {
            "join_control": join_control(
                mode_config(
                    base,
                    f"treadmill-{MODES[mode][1]}",
                    transient=args.transient,
                    window=args.window,
                    seeds=1,
                    tile=args.tile,
                )
            )
        }
        if MODES[mode][0] == "fixed"
        else {}
        for mode in args.modes
    }
    campaigns = {mode: expand(config) for mode, config in configs.items()}
    for mode, config in configs.items():
        run = campaigns[mode].runs[RUN_ID.format(seed=1)]
        print(
            f"{mode}: bed {config['bed']['length']} x {config['bed']['width']} x {config['bed']['depth']} m, "
            f"about {cost.run_spheres(run)} spheres, "
            f"a run at most {cost.run_sphere_steps(run):.3g} sphere-steps",
        )
    tasks = [(mode, seed) for seed in range(1, args.seeds + 1) for mode in args.modes]
    if not args.report:
        with ThreadPoolExecutor(max_workers=args.cores) as pool:
            list(pool.map(lambda task: mode_job(configs[task[0]], *task, args.out, extras[task[0]]), tasks))
    summaries: dict[str, list[dict]] = {mode: [] for mode in args.modes}
    porosities: dict[str, list[float]] = {mode: [] for mode in args.modes}
    checks: dict[str, list[dict]] = {mode: [] for mode in args.modes}
    for mode, seed in tasks:
        folder = args.out / mode / f"seed{seed}"
        run = job_run(campaigns[mode], RUN_ID.format(seed=seed), extras[mode])
        records.restore(records.record_folder(args.out, folder), folder, run)
        records.check_finished(folder, run)
        bed = json.loads((folder / "bed.json").read_text()) if (folder / "bed.json").exists() else None
        if bed:
            porosities[mode].append(bed["packing_porosity"])
        if (folder / "summary.json").exists():
            summary = json.loads((folder / "summary.json").read_text())
            summaries[mode].append(
                {**summary, "bed_packing_porosity": bed["packing_porosity"] if bed else None, "seed": seed}
            )
            check = recorded_forcing_check(folder)
            if check is not None:
                checks[mode].append(check)
    summaries = {mode: runs for mode, runs in summaries.items() if runs}
    print("\n".join(table(summaries)))
    print("\n".join(packing_table({mode: values for mode, values in porosities.items() if values})))
    tolerance = next(iter(configs.values()))["bed"]["kinetic_tolerance"]
    print("\n".join(joins_table(summaries, tolerance)))
    print("\n".join(forcing_table({mode: runs for mode, runs in checks.items() if runs})))
    for mode, runs in summaries.items():
        # A whole soil's length driven: the wheel is back on a packing it drove on.
        twice = [s for s in runs if s.get("soil_rounds", 0) >= 1]
        if twice:
            print(f"{mode}: {len(twice)} of {len(runs)} runs drove round their soil (soil_rounds >= 1)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
