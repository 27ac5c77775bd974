# The workflow profile Snakemake reads on every call of this Snakefile (`make campaign`, a bare
# `snakemake`, and under `--profile profiles/slurm` too; `--workflow-profile none` turns it off).
#
# What makes a finished simulation stale: its inputs' times and contents, its parameters (the
# resolved config every job gets) and its software environment. Not Snakemake's `code` trigger:
# for a rule with a `script:` it re-runs every job whose script file is newer than its outputs,
# so a `git pull` or checkout that touches workflows/scripts/run_job.py, even a comment in it,
# would re-run every finished simulation of a campaign; and the physics (yade_scripts/,
# analysis/) is not in that trigger anyway. To run a rule again on purpose: `--forcerun RULE`.
rerun-triggers: [mtime, params, input, software-env]
