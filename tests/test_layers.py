"""The layers: the import contracts of analysis/ hold, its core imports under YADE's python, and so
does every module of yade_scripts/ in the environment YADE's jobs run in."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import ROOT, yade_available

# The interpreter Debian's YADE runs its scripts with.
DEBIAN_PYTHON = Path("/usr/bin/python3")


def core_modules() -> list[str]:
    """Every module of analysis.core, dotted."""
    return sorted(f"analysis.core.{p.stem}" for p in (ROOT / "analysis" / "core").glob("*.py"))


def test_the_import_contracts_hold():
    lint = Path(sys.executable).with_name("lint-imports")
    result = subprocess.run([str(lint)], cwd=ROOT, capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    assert "0 broken" in result.stdout


@pytest.mark.skipif(not DEBIAN_PYTHON.exists(), reason="no Debian python3 (YADE's interpreter)")
def test_every_core_module_imports_under_the_python_yade_runs():
    """Isolated (-I: no user site, no PYTHONPATH), with only the project root added, as YADE's jobs."""
    modules = core_modules()
    assert "analysis.core.laws" in modules
    code = f"import sys; sys.path.insert(0, {str(ROOT)!r})\nfor m in {modules!r}: __import__(m)"
    result = subprocess.run(
        [str(DEBIAN_PYTHON), "-I", "-c", code], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr[-3000:]


@pytest.mark.skipif(not DEBIAN_PYTHON.exists(), reason="no Debian python3 (YADE's interpreter)")
def test_a_core_module_that_needed_pandas_would_fail_there(tmp_path):
    """The check above can fail: Debian's python3 as YADE runs it has no pandas."""
    result = subprocess.run(
        [str(DEBIAN_PYTHON), "-I", "-c", "import pandas"], capture_output=True, text=True, check=False
    )
    assert result.returncode != 0 and "No module named 'pandas'" in result.stderr


def yade_script_modules() -> list[str]:
    """Every module of yade_scripts (its treadmill package's too), dotted."""
    found = (ROOT / "yade_scripts").rglob("*.py")
    return sorted(".".join(p.relative_to(ROOT).with_suffix("").parts) for p in found if p.stem != "__init__")


@pytest.mark.skipif(not yade_available(), reason="YADE not installed")
def test_every_yade_script_module_imports_in_the_environment_yade_jobs_run_in():
    """Under Debian's python3 with YADE's and the project's paths (workflows.yade_launch), as a job
    starts: a module only a study or a test reaches (controls, faults) imports too."""
    from workflows.yade_launch import YADE_PYTHON, yade_environment

    modules = yade_script_modules()
    assert {"yade_scripts.run_vehicle", "yade_scripts.treadmill.window"} <= set(modules)
    code = f"import yade\nfor m in {modules!r}: __import__(m)"
    result = subprocess.run(
        [YADE_PYTHON, "-c", code], env=yade_environment(1), capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr[-3000:]
