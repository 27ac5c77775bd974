# gsl-campaigns: one campaign config in, every YADE run it implies, a dataset and an error report out.
# Run with `make campaign` (or `snakemake --configfile CONFIG --cores N`). No `configfile:` here on
# purpose: Snakemake would deep-merge a user's config into it, so that every key the user's campaign
# leaves out came from the default campaign instead of the schema. common.smk reads the default
# campaign only when no config is given.


report: "workflows/report/workflow.rst"


include: "workflows/rules/common.smk"
include: "workflows/rules/beds.smk"
include: "workflows/rules/runs.smk"
include: "workflows/rules/collect.smk"
include: "workflows/rules/report.smk"


# On a cluster (profiles/slurm) only the YADE jobs are submitted; the rest is light.
localrules:
    all,
    run_table,
    collect,
    collect_fields,
    errors,
    report,
    fields_report,


rule all:
    default_target: True
    input:
        f"{RESULTS}/summary.nc",
        f"{RESULTS}/timeseries.nc",
        f"{RESULTS}/fields.nc",
        f"{RESULTS}/errors.nc",
        f"{RESULTS}/errors.csv",
        f"{RESULTS}/report/index.html",
        f"{RESULTS}/report/fields.html",
