"""Snakemake script: the campaign's run table as CSV (an explicit input of the collect rule)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).resolve().parents[1]))  # noqa: F821

from workflows.scripts._setup import start  # noqa: E402

start(snakemake)  # noqa: F821

import pandas as pd  # noqa: E402

pd.DataFrame(snakemake.params.rows).to_csv(snakemake.output[0], index=False)  # noqa: F821
