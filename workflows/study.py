"""``python -m workflows.study check|cost|run|collect|status STUDY``: a convergence study, a campaign a rung.

``run`` writes each rung's campaign config (``results/studies/<study>/configs/``), runs by
Snakemake every rung run not yet recorded (a rung is a campaign like any other: resumable,
``--profile profiles/slurm`` for a cluster, ``make status CONFIG=<its config>``), keeps
each finished run's record in the repository (``studies/records/<study>/<rung>/<run>/``:
summary, parameters, bed; not the series) and then does ``collect``: ``study.nc`` and the
study's page (``results/studies/<study>/``; ``--publish`` copies the page and its figure into
``docs/studies/``). A run whose record is there and was made with the same run parameters is
not run again, on this machine or another; one recorded with other parameters is refused,
naming them. ``check`` and ``cost`` validate every rung and price it before anything runs;
``status`` says how many of each rung's runs are recorded, and follows the others' jobs.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

from analysis.campaign import converged_ranges, failures
from analysis.campaign.config import ConfigError
from analysis.campaign.expand import Campaign
from analysis.datasets.cf import checker_failures
from analysis.datasets.summary import write_netcdf
from analysis.studies import page
from analysis.studies.config import Study, load_study, write_rung_configs
from analysis.studies.dataset import converged_record, finished, study_dataset
from studies import records
from workflows import status as workflow_status
from workflows.describe import study_lines

ROOT = Path(__file__).resolve().parents[1]
RECORDS = records.RECORDS
DOCS = ROOT / "docs" / "studies"


def record_folder(records_root: Path, study: Study, label: str, run_id: str) -> Path:
    """Where a study's run is recorded: ``<records>/<study>/<rung label>/<run id>/``."""
    return records_root / study.name / label / run_id


def _run_folder(workdir: Path, campaign: Campaign, run_id: str) -> Path:
    return workdir / Path(campaign.results) / "runs" / run_id


def pending_runs(study: Study, records_root: Path) -> dict[str, list[str]]:
    """Each rung's runs with no whole record (a partial one is removed); refuses, naming the
    keys, a record made with other parameters."""
    pending = {}
    for rung in study.rungs:
        missing = []
        for run_id, run in rung.campaign.runs.items():
            record = record_folder(records_root, study, rung.label, run_id)
            if not records.whole(record):
                shutil.rmtree(record, ignore_errors=True)
                missing.append(run_id)
                continue
            stale = records.stale_keys(record, run)
            if stale:
                raise ValueError(
                    f"{record}: recorded with other run parameters ({', '.join(stale)}); delete it to rerun"
                )
        pending[rung.label] = missing
    return pending


def reuse_recorded(study: Study, records_root: Path) -> list[str]:
    """Copy into an unrecorded rung run the whole record of the same run from another rung or study.

    Two runs are the same when every run parameter is (:func:`studies.records.stale_keys`,
    where and by which revision each ran aside): a rung that is the base itself, or a rung
    another study shares, is run once.
    """
    recorded = [path.parent for path in records_root.glob("*/*/*/summary.json") if records.whole(path.parent)]
    reused = []
    for rung in study.rungs:
        for run_id, run in rung.campaign.runs.items():
            record = record_folder(records_root, study, rung.label, run_id)
            if records.whole(record):
                continue
            same = next((other for other in recorded if not records.stale_keys(other, run)), None)
            if same is not None:
                shutil.rmtree(record, ignore_errors=True)
                shutil.copytree(same, record)
                reused.append(f"{rung.label}/{run_id} from {same.relative_to(records_root)}")
    return reused


def keep_finished(study: Study, workdir: Path, records_root: Path) -> list[str]:
    """Record every finished, successful rung run of this study's parameters that has no record yet."""
    kept = []
    for rung in study.rungs:
        for run_id, run in rung.campaign.runs.items():
            record = record_folder(records_root, study, rung.label, run_id)
            folder = _run_folder(workdir, rung.campaign, run_id)
            summary = folder / "summary.json"
            if records.whole(record) or not summary.exists() or summary.stat().st_size == 0:
                continue
            # A run left in the rung's folder by another version of the study is not this one.
            if failures.is_failed(json.loads(summary.read_text())) or records.stale_keys(
                folder, run, "params.json"
            ):
                continue
            files = {
                "summary.json": summary,
                "run.params.json": folder / "params.json",
                "bed.json": workdir / Path(rung.campaign.results) / "beds" / run["bed_id"] / "bed.json",
                records.SERIES: folder / records.SERIES,
            }
            records.keep_files(files, record)
            kept.append(f"{rung.label}/{run_id}")
    return kept


def _snakemake(workdir: Path, config: Path, targets: list[str], cores: str, profile: str | None) -> int:
    python = sys.executable
    common = ["--configfile", str(config.resolve())]
    for tool in ("workflows.unlock", "workflows.retry_failed"):
        step = subprocess.run([python, "-m", tool, *common, "--workdir", str(workdir)], cwd=ROOT, check=False)
        if step.returncode:
            return step.returncode
    command = [
        str(Path(python).with_name("snakemake")),
        "-s",
        str(ROOT / "Snakefile"),
        "--directory",
        str(workdir),
    ]
    command += [*common, "--rerun-incomplete", "--keep-going", "--printshellcmds"]
    command += ["--profile", profile] if profile else ["--cores", cores]
    return subprocess.run([*command, *targets], cwd=ROOT, check=False).returncode


def run(
    study: Study,
    *,
    workdir: Path,
    records_root: Path,
    cores: str,
    profile: str | None,
    only: list[str] | None = None,
) -> int:
    """Run every rung's unrecorded runs (``only``: those of the rungs so labelled), record them,
    then collect; non-zero if a rung failed."""
    configs = write_rung_configs(study, workdir)
    print(study_lines("cost", study)[-1], flush=True)
    for kept in keep_finished(study, workdir, records_root):  # finished before an interruption
        print(f"recorded {kept}")
    for reused in reuse_recorded(study, records_root):
        print(f"reused the record of {reused}")
    failed = []
    unknown = sorted(set(only or ()) - {rung.label for rung in study.rungs})
    if unknown:
        raise ValueError(
            f"--only {', '.join(unknown)}: no such rung (rungs: {', '.join(r.label for r in study.rungs)})"
        )
    for rung, config in zip(study.rungs, configs, strict=True):
        if only and rung.label not in only:
            continue
        missing = pending_runs(study, records_root)[rung.label]
        if not missing:
            print(f"{rung.name}: every run recorded")
            continue
        print(f"{rung.name}: {len(missing)} run(s) to run ({config})", flush=True)
        targets = [str(Path(rung.campaign.results) / "runs" / run_id / "summary.json") for run_id in missing]
        if _snakemake(workdir, config, targets, cores, profile):
            failed.append(rung.name)
        for kept in keep_finished(study, workdir, records_root):
            print(f"recorded {kept}")
    collect(study, workdir=workdir, records_root=records_root)
    if failed:
        print(f"rungs with failed runs: {', '.join(failed)} (the next run retries them)", file=sys.stderr)
    return 1 if failed else 0


def collect(
    study: Study, *, workdir: Path, records_root: Path, publish: bool = False, command: str = ""
) -> Path:
    """``study.nc`` and the study page from the records (the runs finished in ``workdir`` recorded
    first, a rung's finished runs included when the rest of it is still to run, and the identical
    runs other rungs or studies recorded copied); with ``publish``, the page into docs/studies/."""
    for kept in keep_finished(study, workdir, records_root):
        print(f"recorded {kept}")
    for reused in reuse_recorded(study, records_root):
        print(f"reused the record of {reused}")
    out = workdir / study.results
    out.mkdir(parents=True, exist_ok=True)
    ds = study_dataset(study, records_root / study.name)
    write_netcdf(ds, out / "study.nc")
    problems = checker_failures(out / "study.nc")
    if problems:
        raise RuntimeError(f"{out / 'study.nc'} fails the CF check: {problems}")
    # Only a finished study says what converged; a study that is not (rungs added, runs
    # failed) withdraws what it said before.
    converged = records_root / study.name / converged_ranges.FILE
    if finished(ds):
        converged.write_text(json.dumps(converged_record(study, ds), indent=1) + "\n")
    else:
        converged.unlink(missing_ok=True)
    figure = f"{study.name}.png"
    page.figure(ds, out / figure)
    command = command or f"make study STUDY={study.path}"
    (out / "index.md").write_text(page.page(ds, command=command, figure_path=figure))
    if publish:
        (DOCS / study.name).mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / figure, DOCS / study.name / figure)
        text = page.page(ds, command=command, figure_path=f"{study.name}/{figure}")
        (DOCS / f"{study.name}.md").write_text(text)
    print(f"{study.name}: {out / 'study.nc'}, {out / 'index.md'}")
    return out


def status(study: Study, *, workdir: Path, records_root: Path) -> int:
    """Each rung's recorded runs, and ``make status`` of every rung not wholly recorded."""
    pending = pending_runs(study, records_root)
    for rung in study.rungs:
        total = len(rung.campaign.runs)
        print(f"{rung.name}: {total - len(pending[rung.label])} of {total} runs recorded")
        config = workdir / study.rung_config_path(rung)
        if pending[rung.label] and config.exists():
            workflow_status.main(["--configfile", str(config), "--workdir", str(workdir)])
    return 0


def main(argv: list[str] | None = None) -> int:
    """The command-line entry; exit 2 naming the key of a bad study or rung."""
    parser = argparse.ArgumentParser(prog="workflows.study")
    parser.add_argument("command", choices=("check", "cost", "run", "collect", "status"))
    parser.add_argument("study", help="the study config file")
    parser.add_argument("--cores", default="all", help="Snakemake --cores of each rung (default all)")
    parser.add_argument(
        "--profile", help="a Snakemake profile (profiles/slurm: the rungs' jobs on a cluster)"
    )
    parser.add_argument("--workdir", default=str(ROOT), help="Snakemake working directory (default: project)")
    parser.add_argument("--records", default=str(RECORDS), help="records folder (default: studies/records)")
    parser.add_argument("--publish", action="store_true", help="collect: the page into docs/studies/ too")
    parser.add_argument("--only", action="append", metavar="RUNG", help="run: only this rung (repeatable)")
    args = parser.parse_args(argv)
    try:
        study = load_study(args.study)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    workdir, records_root = Path(args.workdir), Path(args.records)
    if args.command in ("check", "cost"):
        print("\n".join(study_lines(args.command, study)))
    elif args.command == "run":
        try:
            return run(
                study,
                workdir=workdir,
                records_root=records_root,
                cores=args.cores,
                profile=args.profile,
                only=args.only,
            )
        except ValueError as exc:  # a stale record or an unknown rung, named before its rung runs
            print(f"error: {exc}", file=sys.stderr)
            return 2
    elif args.command == "status":
        return status(study, workdir=workdir, records_root=records_root)
    else:
        collect(study, workdir=workdir, records_root=records_root, publish=args.publish)
    return 0


if __name__ == "__main__":
    sys.exit(main())
