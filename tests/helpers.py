"""Helpers shared by the test files: the tiny configs, running the workflow and YADE, synthetic runs.

Test files import what they share from here (never from one another); fixtures live in
``conftest.py``.
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from filelock import FileLock

from analysis.campaign import config
from analysis.campaign import config as config_module
from analysis.campaign import expand as campaign
from analysis.campaign.expand import run_outputs
from analysis.core import vehicle_kinds as kinds
from analysis.core.lateral import section_fraction
from workflows.yade_launch import run_yade

ROOT = Path(__file__).resolve().parents[1]


# A tiny campaign: one bed, two sets at Earth gravity, one speed, fractions of a second.
TINY_CONFIG = {
    "campaign": "tiny",
    "gravity": 9.81,
    "rpm": [30],
    "seeds": 1,
    "material": {
        "name": "BP-1-coarse",
        "grain": {"density": 3150, "young": 7.3e6, "poisson": 0.25},
        "clumps": {"bisphere_size": 0.014, "tetrasphere_size": 0.017},
    },
    # Beds of a few grains that test the machinery, not the physics: the walls are part
    # of what they measure, so they ask for smaller clearances than the schema's.
    "bed": {
        "length": 0.24,
        "width": 0.1,
        "depth": 0.047,
        "max_settle_tau": 30.0,
        "clearance": {"ends": 0.25, "sides": 0.5, "depth": 0.5, "section": 0.5},
    },
    "vehicle": {
        "diameter": 0.07,
        "width": 0.025,
        "mass": 0.5,
        "segments": 24,
        "outline": {"type": "straight_grousers", "count": 12, "height": 0.005, "thickness": 0.002},
        "sets": [{"name": "1", "r": 1, "s": 1}, {"name": "heavy", "r": 1, "s": 1.4}],
    },
    "simulation": {
        "timestep_safety": 1.0,
        "drive": {"tau": 3.0},
        "steady_start": {"tau": 1.0},
        "lower_tau_max": 2.0,
        # Loose, so that the rule is exercised on tiny runs' noisy signals; whether they
        # stop is replayed and checked in tests/test_workflow.py.
        "early_stop": {"tolerance": 0.3, "min_window": {"tau": 0.5}, "check_every": {"tau": 0.25}},
    },
    # Twenty field samples in a 2-tau window (a few grains a cell each: the maps test the
    # machinery, not the physics).
    "fields": {"every": {"tau": 0.1}, "min_samples": 5},
}


# The time-step safety at which the tests of calibrated physics (a join's kinetic energy
# against the at-rest tolerance, a top-up's packing, a screw's slip, a torque's books) hold:
# their tolerances were set on tiny runs at it. At the default (1.0) on the same tiny beds
# they missed them, each test says by how much (measured 2026-12-25): whether a campaign's
# beds at the default step meet them is the time-step axis of the convergence studies.
CALIBRATED_TIMESTEP_SAFETY = 0.5


# Field sums that differ in their last bit between runs whose series and other sums agree to
# the bit (a resumed run, a repeated one): the axle's summed height above the mean surface.
# Not explained yet (not numpy's mean of the surface: an exact sum did not change it);
# held to 1e-12 where the rest is held to the bit.
UNEXPLAINED_LAST_BIT = frozenset({"axle_height"})


def yade_available() -> bool:
    """Whether Debian's YADE is installed (it is, after `make setup`)."""
    return shutil.which("yade") is not None


def write_config(path: Path, config: dict) -> Path:
    """Write ``config`` as YAML to ``path``."""
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def snakemake(
    workdir: Path, config: Path | None, *extra: str, env: dict | None = None
) -> subprocess.CompletedProcess:
    """Run the project's workflow in ``workdir`` on ``config`` (None: none given) with two cores.

    ``env``: extra environment variables.
    """
    configfile = [] if config is None else ["--configfile", str(config)]
    return subprocess.run(
        [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(workdir), *configfile]
        + ["--cores", "2", *extra],
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, **(env or {})},
    )


def module(name: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``python -m name args`` of the project (its command-line tools) and capture its output."""
    return subprocess.run(
        [sys.executable, "-m", name, *args], cwd=ROOT, capture_output=True, text=True, check=False
    )


def copy_beds(results: Path, workdir: Path) -> None:
    """Give ``workdir`` the settled beds of a finished campaign's ``results``.

    For tests about runs: the tiny bed takes most of a minute to settle, and a copied
    bed is up to date for Snakemake (bed tests settle their own).
    """
    shutil.copytree(results / "beds", workdir / "results" / results.name / "beds")


def run_campaign(tmp_path_factory, config_dict: dict) -> tuple[Path, Path, Path]:
    """Run ``config_dict`` through Snakemake in a fresh folder: (workdir, config, results)."""
    if not yade_available():
        pytest.skip("YADE not installed")
    name = config_dict["campaign"]
    return _campaign_in(tmp_path_factory.mktemp(name), config_dict)


def _campaign_in(workdir: Path, config_dict: dict) -> tuple[Path, Path, Path]:
    name = config_dict["campaign"]
    config = write_config(workdir / f"{name}.yaml", config_dict)
    result = snakemake(workdir, config)
    assert result.returncode == 0, result.stderr[-4000:]
    return workdir, config, workdir / "results" / name


def shared_campaign(tmp_path_factory, config_dict: dict) -> tuple[Path, Path, Path]:
    """Run ``config_dict`` once for every xdist worker of this test run: (workdir, config, results).

    The first worker to ask runs it under a file lock in the folder the workers share; the
    others wait for it and read the same folder. A campaign that failed is not run again:
    every worker that asks fails with its error.
    """
    if not yade_available():
        pytest.skip("YADE not installed")
    # xdist names each worker in its environment; one process (no xdist) has nothing to share.
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return run_campaign(tmp_path_factory, config_dict)
    name = config_dict["campaign"]
    shared = tmp_path_factory.getbasetemp().parent / f"shared-{name}"
    done, failed = shared / "done", shared / "failed"
    with FileLock(str(shared) + ".lock"):
        if failed.exists():
            pytest.fail(f"the shared {name} campaign failed in another worker:\n{failed.read_text()}")
        if not done.exists():
            shared.mkdir(exist_ok=True)
            try:
                _campaign_in(shared, config_dict)
            except AssertionError as error:
                failed.write_text(str(error))
                raise
            done.touch()
    return shared, shared / f"{name}.yaml", shared / "results" / name


# A tiny screw-pontoon campaign: one bed, two sets, one speed.
TINY_SCREW_CONFIG = {
    **copy.deepcopy(TINY_CONFIG),
    "campaign": "tiny-screw",
    "rpm": [60],
    "bed": {**copy.deepcopy(TINY_CONFIG["bed"]), "length": 0.27, "width": 0.15},
    "vehicle": {
        "kind": "screw",
        "pitch": 0.025,
        "r_inner": 0.01,
        "r_outer": 0.02,
        "length": 0.08,
        "flight_thickness": 0.003,
        "separation": 0.045,
        "mass": 1.0,
        "segments": 16,
        "sets": [{"name": "1", "a": 1, "b": 1}, {"name": "heavy", "a": 1, "b": 1.1}],
    },
    # The law's length of a screw is its pitch: one tau is 0.05 s here, so the vehicle
    # needs more of them than a wheel to come to rest on the bed before driving.
    "simulation": {**copy.deepcopy(TINY_CONFIG["simulation"]), "lower_tau_max": 8.0},
}


PROVENANCE = {
    "campaign": "tiny",
    "config_hash": "abc",
    "campaign_config": "{}",
    "material": "BP-1",
    "material_source": "spec",
}


def synthetic(tiny_config, power_error=0.05, velocity_error=-0.02, seeds=2, seed_errors=None):
    """Run table and summaries where the scaled set misses the law by known fractions.

    ``seed_errors``: an extra power error per seed (index ``seed - 1``) of the scaled sets.
    """
    tiny_config["rpm"] = [20, 40]
    tiny_config["seeds"] = seeds
    kind = kinds.KINDS[tiny_config["vehicle"].get("kind", "wheel")].law
    moon = dict(zip(kind.scalar_names, (1, 1, 1 / 6), strict=True))
    tiny_config["vehicle"]["sets"].append({"name": "moon", **moon})
    c = campaign.expand(config.validate(tiny_config))
    table = pd.DataFrame(c.run_rows())
    summaries = {}
    for row in table.to_dict("records"):
        row = type("Row", (), row)
        p_ref = 0.1 * row.reference_rpm + 0.01 * row.seed
        v_ref = 0.002 * row.reference_rpm
        scalars = {k: getattr(row, k) for k in kind.scalar_names}
        p, v = kind.predict(power=p_ref, velocity=v_ref, **scalars)
        if row.set != "1":
            extra = seed_errors[row.seed - 1] if seed_errors else 0.0
            p, v = p * (1 + power_error + extra), v * (1 + velocity_error)
        summaries[row.run_id] = {
            "power_mean": p,
            "power_se": 0.01 * p,
            "velocity_mean": v,
            "velocity_se": 0.01 * v,
            "sinkage_mean": 0.02,
            "sinkage_se": 0.001,
            "sinkage_grains": 12.0 if row.set != "moon" else 4.0,
            "steady": True,
            "tolerance_met": True,
            "window_start_time": 0.1,
            "yade_version": "2023.02a",
            "seed": row.seed,
            "git_revision": "deadbeef",
            "host": "test",
        }
    return table, summaries


OUTLINES = {
    "smooth": {"type": "smooth"},
    "straight": {"type": "straight_grousers", "count": 12, "height": 0.005, "thickness": 0.002},
    "bihelix": {
        "type": "bihelix",
        "windings": 4,
        "height": 0.005,
        "thickness": 0.002,
        "sweep": 0.6,
        "band": 0.2,
    },
}


SCREW = {
    "kind": "screw",
    "pitch": 0.04,
    "r_inner": 0.015,
    "r_outer": 0.03,
    "length": 0.16,
    "flight_thickness": 0.003,
    "separation": 0.08,
    "mass": 3.0,
    "omega": 2.0,
    "segments": 24,
}


def fraction(lateral: str) -> float:
    """The part of a vehicle a bed of this lateral mode simulates (walls or symmetry)."""
    return section_fraction({"lateral": lateral, "width": math.nan}, math.nan)


def run_check(tmp_path, check: str, outline: str = "smooth", lateral: str = "walls", **extra) -> dict:
    """Run one check of tests/yade_checks/vehicle_checks.py on a 0.1 m wheel (or the screw pair).

    ``lateral``: the bed's lateral mode the vehicle is built for (``symmetry``: its half).
    """
    config = config_module.validate(TINY_CONFIG)
    wheel = {
        "kind": "wheel",
        "diameter": 0.1,
        "width": 0.04,
        "mass": 3.0,
        "omega": 2.0,
        "segments": 36,
        "outline": OUTLINES.get(outline),
        "lateral": lateral,
        "section_fraction": fraction(lateral),
    }
    params = {
        "check": check,
        "gravity": 9.81,
        "material": config["material"],
        "vehicle": {**SCREW, "lateral": lateral, "section_fraction": fraction(lateral)}
        if outline == "screw"
        else wheel,
        "outputs": {"result": str(tmp_path / "result.json")},
        **extra,
    }
    path = tmp_path / "params.json"
    path.write_text(json.dumps(params))
    run_yade(
        str(ROOT / "tests" / "yade_checks" / "vehicle_checks.py"),
        path,
        threads=1,
        log_path=tmp_path / "check.log",
    )
    return json.loads((tmp_path / "result.json").read_text())


def settle(tmp_path, config: dict) -> dict:
    """Settle the (only) bed of ``config`` in ``tmp_path`` through the YADE script; returns its spec."""
    spec = next(iter(campaign.expand(config_module.validate(config)).beds.values()))
    params = {
        **spec,
        "job_id": "tile",
        "outputs": {"bed": str(tmp_path / "tile.yade.gz"), "meta": str(tmp_path / "tile.json")},
        "checkpoint": {"path": str(tmp_path / "checkpoint.yade.gz"), "minutes": 60},
    }
    (tmp_path / "bed-params.json").write_text(json.dumps(params))
    run_yade("settle_bed.py", tmp_path / "bed-params.json", threads=1, log_path=tmp_path / "tile.log")
    return spec


# The tiny treadmill's window: tiles four grains long, the fewest the tiny wheel's clearances
# allow, five of them.
WINDOW = (0.06, 5)

# Provenance of the process, not of the physics: differs between any two campaigns.
PROCESS_VARIABLES = {"wall_time_s"}


def treadmill_config(tile_length: float, tiles: int) -> dict:
    config = copy.deepcopy(TINY_CONFIG)
    config["bed"].update(mode="treadmill", tile_length=tile_length, length=tiles * tile_length)
    return config


def drive(tmp_path, config: dict, bed=None, run_id: str = "set1_speed1_seed1", **extra) -> tuple[dict, dict]:
    """Drive ``config``'s run ``run_id`` (the reference's at its first speed): (run spec, summary).

    On the settled tile in ``bed``, or (None) on one settled here first; ``extra``: parameters
    added to the run's.
    """
    config["simulation"]["early_stop"]["enabled"] = False
    if bed is None:
        settle(tmp_path, config)
        bed = tmp_path
    run = campaign.expand(config_module.validate(config)).runs[run_id]
    params = {
        **run,
        **extra,
        "job_id": "run",
        "inputs": {"bed": str(bed / "tile.yade.gz"), "meta": str(bed / "tile.json")},
        "outputs": run_outputs(tmp_path),
        "checkpoint": {"path": str(tmp_path / "checkpoint.yade.gz"), "minutes": 60},
    }
    (tmp_path / "params.json").write_text(json.dumps(params))
    run_yade("run_vehicle.py", tmp_path / "params.json", threads=1, log_path=tmp_path / "run.log")
    return run, json.loads((tmp_path / "summary.json").read_text())


def assert_map_matches(summary, table) -> None:
    """Every panel of the validity map holds exactly the error table's points (x, |error|)."""
    from analysis.report.figure_checks import validity_map_problems

    assert validity_map_problems(summary, table) == []


def assert_every_contact_laid_as_settled(result: dict) -> None:
    """Every settled contact of the laid tiles found again (none missing) and given its history,
    at the build and at each move, with grains and with the floor and walls (and no floor or
    wall contact the settled bed did not have); and each window
    tile's floor and wall shear on its grains, as built, the settled bed's: a side mismatched
    or a sign turned would show in a tile's sum (the window's whole sum, at rest on a
    periodic soil, is near zero either way)."""
    laid, missing = result["contacts_laid"]
    assert missing == 0 and laid > result["contacts_laid_at_build"][0] > 0, result
    laid, missing, unmatched = result["boundary_contacts_laid"]
    assert missing == unmatched == 0 and laid > 0, result
    by_tile = result["floor_shear_by_tile"]
    scale = max(abs(v) for _, settled in by_tile for v in settled)
    assert scale > 0  # the settled floor held its grains by friction
    for now, settled in by_tile:
        np.testing.assert_allclose(now, settled, rtol=1e-9, atol=1e-9 * scale)


def watch_joins(tmp_path, folder, config: dict, *, moves: int) -> tuple[dict, dict]:
    """A window of ``config``'s reference run on the bed settled in ``folder``, moved on ``moves`` tiles.

    With no vehicle (``vehicle_checks.treadmill_join``). Returns its result and the bed's metadata.
    """
    run = campaign.expand(config_module.validate(config)).runs["set1_speed1_seed1"]
    inputs = {"bed": str(folder / "tile.yade.gz"), "meta": str(folder / "tile.json")}
    keys = ("material", "timestep_safety", "rolling_radius", "gravity", "bed")
    result = run_check(
        tmp_path,
        "treadmill_join",
        **{k: run[k] for k in keys},
        inputs=inputs,
        samples=20,
        sample_every=50,
        moves=moves,
    )
    return result, json.loads((folder / "tile.json").read_text())
