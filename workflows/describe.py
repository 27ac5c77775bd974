"""``python -m workflows.describe name|check|runs CONFIG``: what a campaign config is, before it runs.

``name`` prints the campaign name (its results go to ``results/<name>/``),
``check`` validates and expands it and prints how many beds and runs it has,
``runs`` lists its run ids: the same config reading and expansion as the
workflow's, so the two always agree.
"""

from __future__ import annotations

import sys

from analysis.campaign import load
from analysis.config import ConfigError


def main(argv: list[str] | None = None) -> int:
    """Print what was asked of the config; exit 2 naming the key on a bad one."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in ("name", "check", "runs"):
        print("usage: python -m workflows.describe name|check|runs CONFIG", file=sys.stderr)
        return 2
    try:
        campaign = load(argv[1])
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if argv[0] == "name":
        print(campaign.name)
    elif argv[0] == "check":
        print(f"{argv[1]}: campaign {campaign.name}: {len(campaign.beds)} beds, {len(campaign.runs)} runs")
    else:
        for run_id in campaign.runs:
            print(run_id)
    return 0


if __name__ == "__main__":
    sys.exit(main())
