"""``make status``: the state of every run of a campaign, from Snakemake's own bookkeeping.

States: ``done`` (outputs present and recorded in ``.snakemake/metadata``),
``incomplete`` (Snakemake marked the job started in ``.snakemake/incomplete``
and it has not finished: running now, or killed), ``failed`` (the job ran,
left its log, and Snakemake removed its outputs), ``to run`` (never started).
"""

from __future__ import annotations

import argparse
import base64
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analysis.campaign import ConfigError, load  # noqa: E402

STATES = ("done", "incomplete", "failed", "to run")


def _marker(path: str) -> str:
    return base64.b64encode(path.encode()).decode()


def run_states(config_path: str, workdir: Path = ROOT) -> dict[str, str]:
    """State of each run id of the campaign in ``config_path``."""
    campaign = load(config_path)
    meta = workdir / ".snakemake" / "metadata"
    incomplete = workdir / ".snakemake" / "incomplete"
    states = {}
    for run_id in campaign.runs:
        summary = f"{campaign.results}/runs/{run_id}/summary.json"
        log = workdir / campaign.results / "logs" / "runs" / f"{run_id}.log"
        if (incomplete / _marker(summary)).exists():
            states[run_id] = "incomplete"
        elif (workdir / summary).exists() and (meta / _marker(summary)).exists():
            states[run_id] = "done"
        elif log.exists():
            states[run_id] = "failed"
        else:
            states[run_id] = "to run"
    return states


def main(argv: list[str] | None = None) -> int:
    """Print one line per state with its count, then the unfinished runs."""
    parser = argparse.ArgumentParser(prog="make status")
    parser.add_argument("--configfile", required=True)
    parser.add_argument("--workdir", default=str(ROOT), help="Snakemake working directory (default: project)")
    args = parser.parse_args(argv)
    try:
        states = run_states(args.configfile, Path(args.workdir))
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for state in STATES:
        print(f"{state:>10}: {sum(1 for s in states.values() if s == state)}")
    unfinished = [(r, s) for r, s in states.items() if s != "done"]
    if unfinished:
        print("unfinished runs:")
        for run_id, state in unfinished:
            print(f"  {run_id}  ({state})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
