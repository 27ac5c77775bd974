"""Shared start of every Snakemake script: its stderr to the rule's log."""

from __future__ import annotations

import sys


def start(snakemake) -> None:
    """Send this script's stderr to the rule's log."""
    if snakemake.log:
        sys.stderr = open(snakemake.log[0], "a")  # noqa: SIM115 - lives as long as the script
