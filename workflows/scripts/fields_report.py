"""Snakemake script: the report's fields page (``report/fields.html``) and its figures."""

from workflows.scripts._setup import start

start(snakemake)  # noqa: F821 - stderr to the log before anything can fail

from pathlib import Path  # noqa: E402

import xarray as xr  # noqa: E402

from analysis.comparisons.prediction_errors import reference_set  # noqa: E402
from analysis.report.field_figures import write_fields_page  # noqa: E402

job = snakemake  # noqa: F821
with xr.open_dataset(job.input.fields) as fields, xr.open_dataset(job.input.summary) as summary:
    summary = summary.load()
    write_fields_page(
        fields.load(),
        summary,
        reference_set(summary),
        Path(job.output.html).parent,
        formats=job.params.options["figure_formats"],
    )
