"""``make status``: the state of every run of a campaign, from Snakemake's own bookkeeping.

States: ``done`` (outputs present and recorded in ``.snakemake/metadata``),
``incomplete`` (Snakemake marked the job started in ``.snakemake/incomplete``
and it has not finished: running now, or killed), ``failed`` (the run left a
failure record, see ``analysis.failures``, or its job ran, left its log, and
Snakemake removed its outputs), ``to run`` (never started).
"""

from __future__ import annotations

import argparse
import base64
import sys
from pathlib import Path

from analysis import failures
from analysis.campaign import load
from analysis.config import ConfigError

ROOT = Path(__file__).resolve().parents[1]

STATES = ("done", "incomplete", "failed", "to run")


def _marker(path: str) -> str:
    return base64.b64encode(path.encode()).decode()


def run_states(config_path: str, workdir: Path = ROOT) -> tuple[dict[str, str], dict[str, dict]]:
    """State of each run id of the campaign in ``config_path``, and the failure records by run id."""
    campaign = load(config_path)
    meta = workdir / ".snakemake" / "metadata"
    incomplete = workdir / ".snakemake" / "incomplete"
    states = {}
    failed = failures.failed_summaries(workdir / campaign.results, list(campaign.runs))
    for run_id in campaign.runs:
        summary = f"{campaign.results}/runs/{run_id}/summary.json"
        log = workdir / campaign.results / "logs" / "runs" / f"{run_id}.log"
        if (incomplete / _marker(summary)).exists():
            states[run_id] = "incomplete"
        elif run_id in failed:
            states[run_id] = "failed"
        elif (workdir / summary).exists() and (meta / _marker(summary)).exists():
            states[run_id] = "done"
        elif log.exists():
            states[run_id] = "failed"
        else:
            states[run_id] = "to run"
    return states, failed


def main(argv: list[str] | None = None) -> int:
    """Print one line per state with its count, then the unfinished runs.

    ``--final`` (after a campaign command): silent when every run is done, else the
    listing and exit 1.
    """
    parser = argparse.ArgumentParser(prog="make status")
    parser.add_argument("--configfile", required=True)
    parser.add_argument("--workdir", default=str(ROOT), help="Snakemake working directory (default: project)")
    parser.add_argument(
        "--final", action="store_true", help="silent when every run is done, else list and exit 1"
    )
    args = parser.parse_args(argv)
    try:
        states, failed = run_states(args.configfile, Path(args.workdir))
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    unfinished = [(r, s) for r, s in states.items() if s != "done"]
    if args.final and not unfinished:
        return 0
    for state in STATES:
        print(f"{state:>10}: {sum(1 for s in states.values() if s == state)}")
    if unfinished:
        print("unfinished runs:")
        for run_id, state in unfinished:
            record = failed.get(run_id, {})
            reason = f": {record['reason']} (log: {record.get('log')})" if record else ""
            print(f"  {run_id}  ({state}{reason})")
        if args.final:
            print("The campaign is not complete: run the same command again to retry the runs above.")
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
