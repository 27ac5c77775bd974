"""How a YADE script is started: the one place to change when that changes.

YADE's ``yade`` launcher opens a TCP Python console and an XML-RPC server on
all interfaces for every process, with no option to turn them off. Campaign
runs therefore never use it: they run the script with Debian's python3, which
YADE's package is built for, and import ``yade`` as a module, which starts
neither server.
"""

from __future__ import annotations

import glob
import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
YADE_SCRIPTS = ROOT / "yade_scripts"
YADE_PYTHON = os.environ.get("GSL_YADE_PYTHON", "/usr/bin/python3")


class YadeNotFound(RuntimeError):
    """YADE's Python package is not installed where Debian puts it."""


def yade_package_dir() -> str:
    """Directory holding Debian's ``yade`` package (double precision build)."""
    found = sorted(glob.glob("/usr/lib/*/yade-double/py"))
    if not found:
        raise YadeNotFound("YADE is not installed: run `make setup` (apt-get install yade)")
    return found[0]


def yade_environment(threads: int) -> dict[str, str]:
    """Environment of a YADE process: OpenMP threads, import path, nothing from the venv.

    The project root goes on the path so that the YADE scripts import the project's
    numpy-only modules as packages (``analysis.core.steady_state``, ``yade_scripts.job``): the one
    deliberate path entry of the project, for Debian's python3, which has no venv.
    """
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONHOME", "PYTHONPATH")}
    env["OMP_NUM_THREADS"] = str(int(threads))
    env["PYTHONPATH"] = os.pathsep.join([yade_package_dir(), str(ROOT)])
    env["PYTHONHASHSEED"] = "0"
    env["PYTHONUNBUFFERED"] = "1"
    return env


def yade_command(script: str, params_path: str | os.PathLike) -> list[str]:
    """Argument vector running ``yade_scripts/<script>`` on a parameter file."""
    return [YADE_PYTHON, str((YADE_SCRIPTS / script).resolve()), str(Path(params_path).resolve())]


# How long a YADE job told to stop may take to write its checkpoint before it is killed.
STOP_GRACE_S = 60.0


def run_yade(
    script: str,
    params_path: str | os.PathLike,
    *,
    threads: int,
    log_path: str | os.PathLike,
    timeout: float | None = None,
) -> None:
    """Run a YADE script to completion, its stdout and stderr appended to ``log_path``.

    Raises ``subprocess.CalledProcessError`` on a non-zero exit, with the log's tail
    in the message so a failing job shows why without opening the log, and
    ``subprocess.TimeoutExpired`` after ``timeout`` seconds. A job out of time is
    sent SIGTERM first, so that it writes its last safe point as a checkpoint,
    and killed only if it has not exited ``STOP_GRACE_S`` later.
    """
    command = yade_command(script, params_path)
    with open(log_path, "a") as log:
        log.write(f"$ {' '.join(command)}\n")
        log.flush()
        process = subprocess.Popen(
            command,
            env=yade_environment(threads),
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
        )
        try:
            returncode = process.wait(timeout=timeout)
        except BaseException:  # out of time, or the launcher itself interrupted: never leave YADE running
            _stop(process)
            raise
    if returncode != 0:
        tail = Path(log_path).read_text().splitlines()[-15:]
        raise subprocess.CalledProcessError(returncode, command, output="\n".join(tail))


def _stop(process: subprocess.Popen) -> None:
    """SIGTERM, then SIGKILL if the process has not exited within the grace period."""
    process.terminate()
    try:
        process.wait(timeout=STOP_GRACE_S)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
