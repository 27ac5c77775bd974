"""Snakemake script of the YADE rules: write the job's parameter file, then run the YADE script."""

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).resolve().parents[1]))  # noqa: F821

from workflows.scripts._setup import start  # noqa: E402

start(snakemake)  # noqa: F821

from analysis import failures  # noqa: E402
from analysis.atomic import write_json_atomic, write_text_atomic  # noqa: E402
from analysis.campaign import validate  # noqa: E402
from analysis.provenance import git_revision, utc_now  # noqa: E402
from workflows.yade_launch import run_yade  # noqa: E402

job = snakemake  # noqa: F821
params = dict(job.params.spec)
params["outputs"] = {key: str(Path(path).resolve()) for key, path in job.output.items()}
params["inputs"] = {key: str(Path(path).resolve()) for key, path in job.input.items()}
# Provenance only: kept out of Snakemake's params so a new commit re-runs nothing.
params["git_revision"] = git_revision()
out_dir = Path(job.output[0]).parent
# Read from the config, not the rule's params: how often to checkpoint changes no result.
simulation = validate(job.config)["simulation"]
settings = simulation["checkpoint"]
params["job_id"] = out_dir.name
params["checkpoint"] = {
    "path": str((out_dir / "checkpoint.yade.gz").resolve()),
    "minutes": settings["minutes"],
    "keep": settings["keep"],
}
params_path = out_dir / "params.json"
params_path.write_text(json.dumps(params, indent=2, sort_keys=True) + "\n")
with open(job.log[0], "a") as log:  # a resumed job's log says where it resumed
    log.write(f"=== attempt started {utc_now()} ===\n")
timeout = 60 * simulation["max_wall_minutes"] or None
is_run = hasattr(job.output, "summary")  # Snakemake output lists test membership by value


def leave_failure_record(record: dict, what: str) -> None:
    """Outputs that say the job failed, so that the campaign and its report go on without it."""
    print(f"{'run' if is_run else 'bed'} {params['job_id']} {what}: {record['reason']}", file=sys.stderr)
    data, record_path = (
        (job.output.series, job.output.summary) if is_run else (job.output.bed, job.output.meta)
    )
    write_text_atomic(data, "")
    write_json_atomic(record_path, record)


bed_record = json.loads(Path(job.input.meta).read_text()) if is_run else {}
if failures.is_failed(bed_record):  # its bed failed: say why, without starting YADE
    bed_id = Path(job.input.meta).parent.name
    leave_failure_record(failures.bed_failure(params["job_id"], bed_id, bed_record), "not started")
    sys.exit(0)
try:
    run_yade(job.params.script, params_path, threads=job.threads, log_path=job.log[0], timeout=timeout)
except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as error:
    leave_failure_record(failures.failure_record(params["job_id"], error, job.log[0]), "failed")
