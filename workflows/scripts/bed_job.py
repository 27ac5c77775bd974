"""Snakemake script of the settle_bed rule: one bed settled by YADE (``yade_scripts/settle_bed.py``)."""

from workflows.scripts._setup import start

start(snakemake)  # noqa: F821 - stderr to the log before anything can fail

from workflows import yade_job  # noqa: E402

job = snakemake  # noqa: F821
params_path = yade_job.write_params(job)
yade_job.run(job, "settle_bed.py", params_path, data=job.output.bed, record_path=job.output.meta)
