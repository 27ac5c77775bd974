"""Before a campaign starts: clear a Snakemake lock left by a killed campaign, or refuse if one runs.

A ``kill -9`` leaves ``.snakemake/locks`` behind and the next Snakemake would
refuse to start. When no Snakemake process is working in this directory, the
lock is stale: say so and run ``snakemake --unlock``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import psutil

ROOT = Path(__file__).resolve().parents[1]


def running_snakemakes(workdir: Path = ROOT) -> list[int]:
    """Pids of Snakemake processes (other than this one) whose working directory is ``workdir``."""
    found = []
    for proc in psutil.process_iter(["pid", "cmdline", "cwd"]):
        try:
            cmdline = proc.info["cmdline"] or []
            if proc.info["pid"] == os.getpid() or not any("snakemake" in part for part in cmdline[:2]):
                continue
            if any(flag in cmdline for flag in ("--unlock", "--dry-run", "-n")):
                continue
            if proc.info["cwd"] and Path(proc.info["cwd"]).resolve() == workdir.resolve():
                found.append(proc.info["pid"])
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
    return found


def main(argv: list[str] | None = None) -> int:
    """Exit 0 when the campaign may start (after unlocking a stale lock), 1 when one is running."""
    parser = argparse.ArgumentParser(prog="unlock")
    parser.add_argument("--configfile", required=True)
    parser.add_argument("--workdir", default=str(ROOT), help="Snakemake working directory (default: project)")
    args = parser.parse_args(argv)
    workdir = Path(args.workdir)
    locks = workdir / ".snakemake" / "locks"
    if not locks.is_dir() or not any(locks.iterdir()):
        return 0
    pids = running_snakemakes(workdir)
    if pids:
        print(
            f"A campaign is already running in {workdir} (Snakemake pid {', '.join(map(str, pids))}); "
            "wait for it or stop it first.",
            file=sys.stderr,
        )
        return 1
    print(
        "Found a Snakemake lock with no Snakemake running: an earlier campaign was interrupted. "
        "Unlocking, then resuming (finished runs are kept)."
    )
    snakemake = Path(sys.executable).with_name("snakemake")
    command = [str(snakemake), "-s", str(ROOT / "Snakefile"), "--directory", str(workdir), "--unlock"]
    command += ["--configfile", str(Path(args.configfile).resolve()), "--cores", "1"]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return 0


if __name__ == "__main__":
    sys.exit(main())
