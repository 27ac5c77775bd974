"""Snakemake script: the campaign's run table as CSV (an explicit input of the collect rule)."""

from workflows.scripts._setup import start

start(snakemake)  # noqa: F821 - stderr to the log before anything can fail

import pandas as pd  # noqa: E402

pd.DataFrame(snakemake.params.rows).to_csv(snakemake.output[0], index=False)  # noqa: F821
