"""Shared start of every Snakemake script: project on sys.path, stderr to the rule's log."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def start(snakemake) -> None:
    """Make the project importable and send this script's stderr to the rule's log."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    if snakemake.log:
        sys.stderr = open(snakemake.log[0], "a")  # noqa: SIM115 - lives as long as the script
