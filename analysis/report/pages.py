"""The campaign report: a self-contained HTML page of the figures, error table, runs table and notes.

``index.html`` embeds its figures (:mod:`analysis.report.figures`) as data URIs, so it
opens from disk in any browser without a server; ``runs.html`` beside it holds
one time-series figure per run with its averaging window shaded. The validity
notes are :mod:`analysis.report.validity_notes`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from analysis.comparisons import criteria
from analysis.comparisons.averaging_windows import WINDOW_COLUMNS, window_row_class, window_rows
from analysis.comparisons.prediction_errors import error_frame, reference_set, stiffness_effects
from analysis.core import quantities
from analysis.report import figures as figures_module
from analysis.report.templating import render
from analysis.report.validity_notes import failed_runs, validity_notes
from analysis.stats.uncertainty import consistent_with_zero


def error_bar(row: dict, name: str) -> float:
    """The bar an error is shown with: its 95 % interval over seeds, or with one seed its within-run u."""
    return row[f"{name}_error_ci95"] if int(row["seeds_paired"]) >= 2 else row[f"{name}_error_u"]


def error_text(row: dict, name: str) -> str:
    """A comparison's error as the report prints it: its 95 % interval, or a within-run bar that says so."""
    error, seeds = row[f"{name}_error"], int(row["seeds_paired"])
    if not np.isfinite(error):
        return "no paired seeds"
    if seeds >= 2:
        return f"{error:+.1f} ± {error_bar(row, name):.1f} (95 %, {seeds} seeds)"
    return f"{error:+.1f} ± {error_bar(row, name):.1f} (within-run only: 1 seed, spread unknown)"


def _error_rows(errors: xr.Dataset) -> list[dict]:
    frame = error_frame(errors)
    rows = []
    for rec in frame.to_dict("records"):
        for q in quantities.COMPARED:
            rec[f"{q.name}_error_txt"] = error_text(rec, q.name)
        rec["sinkage_ok_txt"] = "yes" if rec["sinkage_ok"] else "no: too shallow"
        rec["steady_txt"] = "yes" if rec["steady"] else "NO"
        rec["tolerance_txt"] = "yes" if rec["tolerance_met"] else "no"
        rows.append(rec)
    return rows


ERROR_COLUMNS = [
    ("set", "set"),
    ("stiffness", "stiffness"),
    ("reference_rpm", "ref. rpm"),
    ("rpm", "rpm"),
    *quantities.compared_columns(
        ("{q.name}_measured", "{q.symbol} meas [{q.units}]"),
        ("{q.name}_predicted", "{q.symbol} pred [{q.units}]"),
        ("{q.name}_error_txt", "{q.symbol} error [%]"),
        ("{q.name}_seed_sd", "{q.symbol} seed sd [{q.units}]"),
    ),
    *quantities.compared_columns(
        ("{q.name}_ratio_measured", "{q.symbol}'/{q.symbol} meas"),
        ("{q.name}_ratio_predicted", "{q.symbol}'/{q.symbol} pred"),
    ),
    ("sinkage_grains", "sinkage [grains]"),
    ("sinkage_ok_txt", "sinkage ok"),
    ("steady_txt", "steady"),
    ("tolerance_txt", "both met tolerance"),
]


def _row_class(row: dict) -> str:
    if not row["steady"]:
        return "bad"
    return "" if row["sinkage_ok"] else "warn"


STIFFNESS_COLUMNS = [
    ("set", "real material"),
    ("similar_set", "similar twin"),
    ("reference_rpm", "ref. rpm"),
    ("quantity", "quantity"),
    ("effect_txt", "real / similar - 1 [%]"),
]


def stiffness_rows(summary: xr.Dataset) -> list[dict]:
    """The stiffness effect of each real-material set against its similar twin (none without twins)."""
    rows = stiffness_effects(summary)
    for row in rows:
        bar = (
            f"{row['ci95']:.1f} (95 %, {row['seeds']} seeds)"
            if row["seeds"] >= 2
            else (f"{row['u']:.1f} (within-run only: 1 seed)")
        )
        row["effect_txt"] = f"{row['effect']:+.1f} ± {bar}"
    return rows


def _criteria_of(errors: xr.Dataset) -> tuple[criteria.Criterion, ...]:
    return criteria.criteria(
        sinkage_criterion_grains=float(errors.attrs["sinkage_criterion_grains"]),
        min_window_turns=float(errors.attrs.get("min_window_turns", 2.0)),
    )


def verdict_text(rows: list[dict], checks: Sequence[criteria.Criterion]) -> list[str]:
    """The report's opening sentences: how many comparisons are valid, their errors, what fails the rest."""
    valid = [r for r in rows if r["valid"]]
    out = [f"{len(valid)} of {len(rows)} comparisons are valid by every criterion."]
    for row in valid:
        errors_txt = "; ".join(f"{q.symbol} {error_text(row, q.name)} %" for q in quantities.COMPARED)
        out.append(f"Set {row['set']} at {row['reference_rpm']:g} rpm of the reference: {errors_txt}.")
    out.extend(control_text(row) for row in rows if row.get("stiffness") == "similar")
    failing = {c.heading: sum(1 for r in rows if not r[c.name]) for c in checks}
    failing = {heading: n for heading, n in failing.items() if n}
    if failing:
        listed = ", ".join(
            f"{heading} ({n})" for heading, n in sorted(failing.items(), key=lambda kv: -kv[1])
        )
        out.append(f"Criteria not met, with the number of comparisons each fails: {listed}.")
    return out


def control_text(row: dict) -> str:
    """The verdict on an exact-similarity control: its errors and whether their 95 % intervals hold zero.

    A ``stiffness: similar`` set is the reference's own dimensionless problem, so its
    error is zero up to noise whatever the validity criteria say of the comparison; an
    error outside its interval is a hidden absolute scale or a too-narrow bar.
    """
    parts = []
    for q in quantities.COMPARED:
        zero = consistent_with_zero(
            row[f"{q.name}_error"],
            row[f"{q.name}_error_u"],
            row[f"{q.name}_error_ci95"],
            int(row["seeds_paired"]),
        )
        verdict = "its 95 % interval holds zero" if zero else "its 95 % interval does NOT hold zero"
        parts.append(f"{q.symbol} {error_text(row, q.name)} %, {verdict}")
    return (
        f"Known-answer control {row['set']} at {row['reference_rpm']:g} rpm of the reference "
        f"(stiffness scaled by q: the reference's own dimensionless problem, so its error must be "
        f"zero up to noise): {'; '.join(parts)}."
    )


def _criteria_rows(rows: list[dict], checks: Sequence[criteria.Criterion]) -> list[dict]:
    return [
        {
            "set": r["set"],
            "reference_rpm": r["reference_rpm"],
            **{c.name: "yes" if r[c.name] else "NO" for c in checks},
            "valid": "valid" if r["valid"] else "not valid",
        }
        for r in rows
    ]


def _criteria_columns(checks: Sequence[criteria.Criterion]) -> list[tuple[str, str]]:
    return [
        ("set", "set"),
        ("reference_rpm", "ref. rpm"),
        *((c.name, c.heading) for c in checks),
        ("valid", "every criterion"),
    ]


FAILED_COLUMNS = [("run", "run"), ("reason", "reason"), ("log", "log (under the results folder)")]


def write_report(
    summary: xr.Dataset,
    timeseries: xr.Dataset,
    errors: xr.Dataset,
    out_dir: str | Path,
    *,
    formats: Sequence[str] = ("png", "pdf"),
) -> tuple[Path, Path]:
    """Write figures, ``index.html`` and ``runs.html`` into ``out_dir``; returns the two HTML paths."""
    out = Path(out_dir)
    figures = out / "figures"
    with figures_module.paper_style():
        images = {
            stem: figures_module.save(draw(summary, errors), figures, stem, formats)
            for stem, draw in figures_module.CAMPAIGN_FIGURES.items()
        }
    rows = _error_rows(errors)
    checks = _criteria_of(errors)
    criterion = errors.attrs["sinkage_criterion_grains"]
    notes = validity_notes(summary, rows, criterion)
    failed = failed_runs(summary)
    attrs = summary.attrs
    provenance = [
        ("campaign", attrs.get("campaign")),
        ("vehicle", attrs.get("vehicle_kind")),
        ("reference set", reference_set(summary)),
        ("material", attrs.get("material")),
        ("YADE", attrs.get("yade_version")),
        ("git revision", attrs.get("git_revision")),
        ("config hash", attrs.get("config_hash")),
        ("seeds", attrs.get("seeds")),
        ("created", attrs.get("date_created")),
        ("prediction", errors.attrs.get("prediction_method")),
        ("error and interval", errors.attrs.get("error_method")),
        ("averaging window", attrs.get("window_method")),
    ]
    index = render(
        "index.html",
        campaign=attrs.get("campaign"),
        window_method=attrs.get("window_method"),
        verdict=verdict_text(rows, checks),
        images=images,
        criteria_rows=_criteria_rows(rows, checks),
        criteria_columns=_criteria_columns(checks),
        criteria_row_class=lambda r: "" if r["valid"] == "valid" else "warn",
        provenance=provenance,
        notes=notes,
        failed_rows=[{"run": r, "reason": why, "log": f"logs/runs/{r}.log"} for r, why in failed.items()],
        failed_columns=FAILED_COLUMNS,
        criterion=criterion,
        error_rows=rows,
        error_columns=ERROR_COLUMNS,
        error_row_class=_row_class,
        stiffness_rows=stiffness_rows(summary),
        stiffness_columns=STIFFNESS_COLUMNS,
        window_rows=window_rows(summary),
        window_columns=WINDOW_COLUMNS,
        window_row_class=window_row_class,
    )
    runs = []
    for run_id in timeseries["run"].values:
        run_id = str(run_id)
        figure = (
            figures_module.failed_run(run_id, failed[run_id])
            if run_id in failed
            else figures_module.run_series(timeseries, run_id, summary)
        )
        runs.append((run_id, figures_module.save(figure, figures / "runs", run_id, ("png",))))
    runs_page = render("runs.html", campaign=attrs.get("campaign"), runs=runs)
    index_path, runs_path = out / "index.html", out / "runs.html"
    index_path.write_text(index)
    runs_path.write_text(runs_page)
    return index_path, runs_path
