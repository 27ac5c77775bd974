"""Shared test fixtures: configs and the project paths."""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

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


# Field sums that differ in their last bit between runs whose series and other sums agree to
# the bit (a resumed run, a repeated one): the axle's summed height above the mean surface.
# Not explained yet (not numpy's mean of the surface: an exact sum did not change it);
# held to 1e-12 where the rest is held to the bit.
UNEXPLAINED_LAST_BIT = frozenset({"axle_height"})


# Seconds each slow test file took on 2 cores (session 21's `--durations=0`, benchmarks
# running at nice 19 beside it; the tiny treadmill's run since halved). `make test` hands
# whole files to its two workers (`--dist loadfile`) in collection order
# (`--no-loadscope-reorder`), so the slowest files go first and the quick ones fill in
# behind them (longest first). A stale figure costs only that balance, never a verdict.
FILE_SECONDS = {
    "test_resilience.py": 595,
    "test_tiles.py": 550,
    "test_fields.py": 260,
    "test_workflow.py": 250,
    "test_physics.py": 190,
    "test_slurm.py": 180,
    "test_screw_thrust.py": 150,
    "test_similarity.py": 145,
}


def pytest_collection_modifyitems(config, items) -> None:
    """The slowest test files first (:data:`FILE_SECONDS`), each file's tests in their own order."""
    items.sort(key=lambda item: -FILE_SECONDS.get(item.path.name, 0))


@pytest.fixture
def tiny_config() -> dict:
    """A fresh copy of the tiny campaign config."""
    return copy.deepcopy(TINY_CONFIG)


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


def _run_campaign(tmp_path_factory, config_dict: dict) -> tuple[Path, Path, Path]:
    if not yade_available():
        pytest.skip("YADE not installed")
    name = config_dict["campaign"]
    workdir = tmp_path_factory.mktemp(name)
    config = write_config(workdir / f"{name}.yaml", config_dict)
    result = snakemake(workdir, config)
    assert result.returncode == 0, result.stderr[-4000:]
    return workdir, config, workdir / "results" / name


@pytest.fixture(scope="session")
def tiny_campaign(tmp_path_factory):
    """The tiny campaign run once through Snakemake with real YADE: (workdir, config, results)."""
    return _run_campaign(tmp_path_factory, TINY_CONFIG)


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


@pytest.fixture(scope="session")
def tiny_screw_campaign(tmp_path_factory):
    """The tiny screw campaign run once through Snakemake with real YADE: (workdir, config, results)."""
    return _run_campaign(tmp_path_factory, TINY_SCREW_CONFIG)


@pytest.fixture
def tiny_screw_config() -> dict:
    """A fresh copy of the tiny screw campaign config."""
    return copy.deepcopy(TINY_SCREW_CONFIG)
