"""Snakemake script: gather run summaries and series into summary.nc and timeseries.nc."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).resolve().parents[1]))  # noqa: F821

from workflows.scripts._setup import start  # noqa: E402

start(snakemake)  # noqa: F821

import pandas as pd  # noqa: E402

from analysis import dataset, failures  # noqa: E402

job = snakemake  # noqa: F821
table = pd.read_csv(job.input.table, dtype={"set": str})
summaries = dataset.load_summaries(list(job.input.summaries))
series = {
    Path(p).parent.name: dataset.read_series(p)
    for p in job.input.series
    if not failures.is_failed(summaries[Path(p).parent.name])
}
provenance = dict(job.params.provenance)
dataset.write_netcdf(dataset.build_summary(table, summaries, provenance), job.output.summary)
dataset.write_netcdf(
    dataset.build_timeseries(table, series, summaries, provenance), job.output.timeseries, compress=True
)
