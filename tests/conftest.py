"""Test fixtures (the tiny configs and campaigns) and the two tiers' markers."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from hypothesis import settings

from tests import tiers
from tests.helpers import TINY_CONFIG, TINY_SCREW_CONFIG, shared_campaign

# No test verdict may depend on how fast the machine is: hypothesis's per-example deadline
# (200 ms) fails a property test on a loaded machine, so it is off for every test.
settings.register_profile("no-deadline", deadline=None)
settings.load_profile("no-deadline")


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items) -> None:
    """Mark each test ``fast`` or ``slow`` from the measured durations (tests/tiers.py), and
    order the test files slowest first.

    ``make test`` runs the fast ones; ``make test-all`` all. The workers take whole files in
    collection order (``--dist loadfile --no-loadscope-reorder``), so the slowest files go
    first and the quick ones fill in behind them. A stale figure costs only the balance and
    the fast tier's length, never a verdict.
    """
    durations = tiers.load()
    fast = tiers.fast_tests(durations, {item.nodeid: _needs(item) for item in items})
    for item in items:
        item.add_marker(pytest.mark.fast if item.nodeid in fast else pytest.mark.slow)
    seconds = tiers.file_seconds(durations)
    items.sort(key=lambda item: -seconds.get(item.path.name, 0.0))


def _needs(item) -> tiers.Needs:
    """Whether ``item`` requests the shared campaign, and the fixtures its file's tests share."""
    info = getattr(item, "_fixtureinfo", None)
    definitions = info.name2fixturedefs if info else {}
    shared_in_file = frozenset(
        f"{item.path.name}::{name}"
        for name, defs in definitions.items()
        if defs and defs[-1].scope in ("module", "class", "package")
    )
    other_session = any(
        defs and defs[-1].scope == "session" and name != tiers.SHARED_FIXTURE and _ours(defs[-1])
        for name, defs in definitions.items()
    )
    return tiers.Needs(tiers.SHARED_FIXTURE in item.fixturenames, shared_in_file, other_session)


def _ours(definition) -> bool:
    """Whether a fixture is the project's own (not pytest's or a plugin's)."""
    code = getattr(definition.func, "__code__", None)
    return code is not None and Path(code.co_filename).parent == Path(__file__).parent


@pytest.fixture
def tiny_config() -> dict:
    """A fresh copy of the tiny campaign config."""
    return copy.deepcopy(TINY_CONFIG)


@pytest.fixture(scope="session")
def tiny_campaign(tmp_path_factory):
    """The tiny campaign run once through Snakemake with real YADE, for every worker: (workdir,
    config, results). Tests read it; only one file's tests run Snakemake in its folder."""
    return shared_campaign(tmp_path_factory, TINY_CONFIG)


@pytest.fixture(scope="session")
def tiny_screw_campaign(tmp_path_factory):
    """The tiny screw campaign run once through Snakemake with real YADE, for every worker:
    (workdir, config, results). Tests only read it."""
    return shared_campaign(tmp_path_factory, TINY_SCREW_CONFIG)


@pytest.fixture
def tiny_screw_config() -> dict:
    """A fresh copy of the tiny screw campaign config."""
    return copy.deepcopy(TINY_SCREW_CONFIG)
