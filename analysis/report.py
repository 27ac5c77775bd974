"""The campaign report: figures (PNG + PDF) and a self-contained HTML page.

``index.html`` embeds its figures as data URIs, so it opens from disk in any
browser without a server; ``runs.html`` beside it holds one time-series figure
per run with its averaging window shaded.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from analysis.errors import error_frame, reference_set, seed_mean  # noqa: E402
from analysis.windows import WINDOW_COLUMNS, window_notes, window_row_class, window_rows  # noqa: E402

MARKERS = "osD^v<>p*h"


def _save(fig, directory: Path, stem: str, formats: Sequence[str]) -> str:
    """Save ``fig`` in every format; return the PNG as a base64 data URI for embedding."""
    directory.mkdir(parents=True, exist_ok=True)
    for fmt in formats:
        fig.savefig(directory / f"{stem}.{fmt}", bbox_inches="tight")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()


def predicted_vs_measured(errors: xr.Dataset):
    """Measured against predicted power and velocity, with the line of perfect prediction."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for ax, quantity, unit in zip(axes, ("power", "velocity"), ("W", "m/s"), strict=True):
        everything = []
        for k, name in enumerate(errors["set"].values):
            sub = errors.sel(set=name)
            x, y = sub[f"{quantity}_predicted"].values, sub[f"{quantity}_measured"].values
            ax.errorbar(
                x,
                y,
                xerr=sub[f"{quantity}_predicted_se"].values,
                yerr=sub[f"{quantity}_measured_se"].values,
                fmt=MARKERS[k % len(MARKERS)],
                capsize=3,
                label=f"set {name}",
            )
            everything += [*x, *y]
        _perfect_line(ax, everything)
        ax.set_xlabel(f"predicted {quantity} [{unit}]")
        ax.set_ylabel(f"measured {quantity} [{unit}]")
        ax.set_title(f"{quantity.capitalize()}: scaling-law prediction")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _perfect_line(ax, values: list[float]) -> None:
    """Line of perfect prediction over the data; log axes when the data span a decade or more."""
    finite = [v for v in values if np.isfinite(v)]
    if not finite:
        return
    lo, hi = min(finite), max(finite)
    if lo > 0 and hi / lo >= 10:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ends = [lo / 1.3, hi * 1.3]
    else:
        pad = 0.1 * (hi - lo or hi or 1.0)
        ends = [lo - pad, hi + pad]
    ax.plot(ends, ends, "k--", lw=1, label="perfect prediction")


def ratio_plot(errors: xr.Dataset):
    """Measured power and velocity ratios P'/P, V'/V against the ratios the law predicts."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for ax, quantity, symbol in zip(axes, ("power", "velocity"), ("P", "V"), strict=True):
        everything = []
        for k, name in enumerate(errors["set"].values):
            sub = errors.sel(set=name)
            x = sub[f"{quantity}_ratio_predicted"].values
            y = sub[f"{quantity}_ratio_measured"].values
            # Relative uncertainty of a ratio of two independent means.
            rel = np.hypot(
                sub[f"{quantity}_measured_se"].values / sub[f"{quantity}_measured"].values,
                sub[f"{quantity}_predicted_se"].values / sub[f"{quantity}_predicted"].values,
            )
            ax.errorbar(
                x, y, yerr=np.abs(y) * rel, fmt=MARKERS[k % len(MARKERS)], capsize=3, label=f"set {name}"
            )
            everything += [*x, *y]
        _perfect_line(ax, everything)
        ax.set_xlabel(f"predicted ratio {symbol}'/{symbol}")
        ax.set_ylabel(f"measured ratio {symbol}'/{symbol}")
        ax.set_title(f"{quantity.capitalize()} ratio, scaled set over reference")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


def error_vs_rpm(errors: xr.Dataset):
    """Signed prediction errors (percent) against the reference speed, per set."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    rpm = errors["reference_rpm"].values
    for ax, quantity in zip(axes, ("power", "velocity"), strict=True):
        for k, name in enumerate(errors["set"].values):
            sub = errors.sel(set=name)
            ax.errorbar(
                rpm,
                sub[f"{quantity}_error"].values,
                yerr=sub[f"{quantity}_error_u"].values,
                fmt=MARKERS[k % len(MARKERS)] + "-",
                capsize=3,
                label=f"set {name}",
            )
        ax.axhline(0, color="k", lw=1)
        ax.set_xlabel("reference angular speed [rpm]")
        ax.set_ylabel(f"{quantity} error [%]")
        ax.set_title(f"{quantity.capitalize()} prediction error")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def power_velocity_vs_rpm(summary: xr.Dataset):
    """Measured power and velocity of every set against its own angular speed."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, quantity, unit in zip(axes, ("power", "velocity"), ("W", "m/s"), strict=True):
        mean, se = seed_mean(summary, quantity)
        for k, name in enumerate(summary["set"].values):
            ax.errorbar(
                summary["rpm"].sel(set=name).values,
                mean.sel(set=name).values,
                yerr=se.sel(set=name).values,
                fmt=MARKERS[k % len(MARKERS)] + "-",
                capsize=3,
                label=f"set {name}",
            )
        ax.set_xlabel("angular speed [rpm]")
        ax.set_ylabel(f"{quantity} [{unit}]")
        ax.set_title(f"Measured {quantity}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def run_series(timeseries: xr.Dataset, run_id: str, summary: xr.Dataset):
    """Power, velocity and sinkage of one run against time: the window shaded, its mean ± SE drawn."""
    run = timeseries.sel(run=run_id)
    stats = summary.where(summary["run_id"] == run_id, drop=True).squeeze()
    t = run["time"].values
    keep = np.isfinite(t)
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    start, end = float(run["window_start_time"]), float(t[keep].max())
    for ax, name in zip(axes, ("power", "velocity", "sinkage"), strict=True):
        ax.plot(t[keep], run[name].values[keep], lw=0.8)
        ax.axvspan(start, end, color="tab:green", alpha=0.12, label="averaging window")
        mean, se = float(stats[f"{name}_mean"]), float(stats[f"{name}_se"])
        ax.hlines(mean, start, end, color="k", lw=1.2, label="window mean ± SE")
        ax.fill_between([start, end], mean - se, mean + se, color="k", alpha=0.15, lw=0)
        ax.set_ylabel(f"{name} [{run[name].attrs['units']}]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time since drive start [s]")
    axes[0].set_title(
        f"run {run_id}: ended by {stats['termination'].values}, "
        f"n_eff P {float(stats['power_n_eff']):.0f}, V {float(stats['velocity_n_eff']):.0f}"
    )
    fig.tight_layout()
    return fig


STYLE = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;font-size:0.85em;margin:1em 0}
td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}
th{background:#f2f2f2} td.l,th.l{text-align:left}
.warn{background:#fff3cd} .bad{background:#f8d7da}
img{max-width:100%} code{background:#f4f4f4;padding:0 3px}
"""


def _table(rows: list[dict], columns: list[tuple[str, str]], warn=None) -> str:
    head = "".join(f"<th>{html.escape(label)}</th>" for _, label in columns)
    body = []
    for row in rows:
        cls = f' class="{warn(row)}"' if warn and warn(row) else ""
        cells = []
        for key, _ in columns:
            value = row[key]
            if isinstance(value, float | np.floating):
                text = f"{value:.4g}" if np.isfinite(value) else ""
            else:
                text = html.escape(str(value))
            cells.append(f"<td>{text}</td>")
        body.append(f"<tr{cls}>{''.join(cells)}</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _error_rows(errors: xr.Dataset) -> list[dict]:
    frame = error_frame(errors)
    rows = []
    for rec in frame.to_dict("records"):
        rec["power_error_txt"] = f"{rec['power_error']:+.1f} ± {rec['power_error_u']:.1f}"
        rec["velocity_error_txt"] = f"{rec['velocity_error']:+.1f} ± {rec['velocity_error_u']:.1f}"
        rec["sinkage_ok_txt"] = "yes" if rec["sinkage_ok"] else "no: too shallow"
        rec["steady_txt"] = "yes" if rec["steady"] else "NO"
        rows.append(rec)
    return rows


ERROR_COLUMNS = [
    ("set", "set"),
    ("reference_rpm", "ref. rpm"),
    ("rpm", "rpm"),
    ("power_measured", "P meas [W]"),
    ("power_predicted", "P pred [W]"),
    ("power_error_txt", "P error [%]"),
    ("power_seed_sd", "P seed sd [W]"),
    ("velocity_measured", "V meas [m/s]"),
    ("velocity_predicted", "V pred [m/s]"),
    ("velocity_error_txt", "V error [%]"),
    ("velocity_seed_sd", "V seed sd [m/s]"),
    ("power_ratio_measured", "P'/P meas"),
    ("power_ratio_predicted", "P'/P pred"),
    ("velocity_ratio_measured", "V'/V meas"),
    ("velocity_ratio_predicted", "V'/V pred"),
    ("sinkage_grains", "sinkage [grains]"),
    ("sinkage_ok_txt", "sinkage ok"),
    ("steady_txt", "steady"),
]


def _row_class(row: dict) -> str:
    if not row["steady"]:
        return "bad"
    return "" if row["sinkage_ok"] else "warn"


def failed_runs(summary: xr.Dataset) -> dict[str, str]:
    """Run id -> reason of every failed run in ``summary``."""
    if "completed" not in summary:
        return {}
    failed = summary["completed"].values == 0
    return {
        str(run): str(reason)
        for run, reason in zip(
            summary["run_id"].values[failed], summary["failure_reason"].values[failed], strict=True
        )
    }


def _failed_html(failed: dict[str, str]) -> str:
    if not failed:
        return ""
    rows = [{"run": r, "reason": why, "log": f"logs/runs/{r}.log"} for r, why in failed.items()]
    table = _table(rows, [("run", "run"), ("reason", "reason"), ("log", "log (under the results folder)")])
    return f"<h2>Failed runs</h2>{table.replace('<td>', '<td class=l>')}"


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
    images = {
        "predicted_vs_measured": _save(
            predicted_vs_measured(errors), figures, "predicted_vs_measured", formats
        ),
        "ratios": _save(ratio_plot(errors), figures, "ratios", formats),
        "error_vs_rpm": _save(error_vs_rpm(errors), figures, "error_vs_rpm", formats),
        "power_velocity_vs_rpm": _save(
            power_velocity_vs_rpm(summary), figures, "power_velocity_vs_rpm", formats
        ),
    }
    rows = _error_rows(errors)
    criterion = errors.attrs["sinkage_criterion_grains"]
    notes = []
    shallow = [r for r in rows if not r["sinkage_ok"]]
    if shallow:
        notes.append(
            f"{len(shallow)} of {len(rows)} comparisons sink less than {criterion:g} mean grain "
            "diameters: surface effects may break the continuum assumption of the law there."
        )
    unsteady = [r for r in rows if not r["steady"]]
    if unsteady:
        notes.append(
            f"{len(unsteady)} comparisons include a run whose window was not steady: treat them "
            "with suspicion."
        )
    unsettled = int((abs(summary["lowering_weight_ratio"] - 1) > 0.1).sum())
    if unsettled:
        notes.append(
            f"{unsettled} runs started driving before the vehicle carried its weight within 10 % "
            "(lowering_weight_ratio in summary.nc): lengthen simulation.lower_tau_max."
        )
    if "grouser_spacing_ok" in summary:
        sparse = int((summary["grouser_spacing_ok"] == 0).sum())
        if sparse:
            notes.append(
                f"{sparse} runs have straight grousers spaced wider than the spec's criterion at their "
                "measured slip and sinkage: the rim meets soil before the next grouser."
            )
    notes.extend(window_notes(summary))
    failed = failed_runs(summary)
    if failed:
        notes.append(
            f"{len(failed)} runs failed (listed below): their comparisons are missing or rest on "
            "the other seeds. The next campaign command retries them."
        )
    attrs = summary.attrs
    provenance = [
        ("campaign", attrs.get("campaign")),
        ("vehicle", attrs.get("vehicle_kind", "wheel")),
        ("reference set", reference_set(summary)),
        ("material", attrs.get("material")),
        ("YADE", attrs.get("yade_version")),
        ("git revision", attrs.get("git_revision")),
        ("config hash", attrs.get("config_hash")),
        ("seeds", attrs.get("seeds")),
        ("created", attrs.get("date_created")),
        ("prediction", errors.attrs.get("prediction_method")),
        ("averaging window", attrs.get("window_method")),
    ]
    prov_html = "".join(
        f"<tr><th class='l'>{html.escape(k)}</th><td class='l'>{html.escape(str(v))}</td></tr>"
        for k, v in provenance
    )
    notes_html = "".join(f"<li>{html.escape(n)}</li>" for n in notes) or "<li>none</li>"
    index = f"""<!DOCTYPE html><html><head><meta charset="utf-8">
<title>GSL campaign {html.escape(str(attrs.get("campaign")))}</title><style>{STYLE}</style></head><body>
<h1>Granular scaling-law campaign <code>{html.escape(str(attrs.get("campaign")))}</code></h1>
<table>{prov_html}</table>
<h2>Validity flags</h2><ul>{notes_html}</ul>
{_failed_html(failed)}
<h2>Prediction errors</h2>
<p>Error = (measured − predicted) / predicted, in percent, ± its standard uncertainty (the
autocorrelation-corrected standard errors of both steady-state means, see the runs table);
"seed sd" is the spread of the scaled set's run means over bed seeds (blank with one seed).
Rows in yellow: sinkage below {criterion:g} grain diameters; red: not steady.</p>
{_table(rows, ERROR_COLUMNS, warn=_row_class)}
<h2>Runs: averaging windows and the uncertainty of their means</h2>
<p>Window in t sqrt(g/l) since the drive started ({html.escape(str(attrs.get("window_method")))}) and
the vehicle's turns and distance driven (in grain diameters) in it; means ± standard errors corrected
for the correlation of successive samples; n_eff = samples / integrated autocorrelation time, the number
of independent samples the error rests on (signals decorrelate over a fraction of a grain diameter to
about one driven, so n_eff grows with the travel, not with the sampling rate). "ended by": converged
(the early-stop rule), duration (the maximum) or end_of_bed. "needed": the window the tolerance would
need, extrapolated from this one (errors falling as T^-1/2). Yellow: the means did not reach the
tolerance; red: the window is not steady.
Time series: <a href="runs.html">runs.html</a>.</p>
{_table(window_rows(summary), WINDOW_COLUMNS, warn=window_row_class)}
<h2>Predicted against measured</h2>
<img src="{images["predicted_vs_measured"]}" alt="predicted vs measured">
<h2>Measured against predicted ratios</h2><img src="{images["ratios"]}" alt="ratios">
<h2>Error against speed</h2><img src="{images["error_vs_rpm"]}" alt="error vs rpm">
<h2>Power and velocity against speed</h2>
<img src="{images["power_velocity_vs_rpm"]}" alt="power and velocity">
<p>Per-run time series: <a href="runs.html">runs.html</a>. Figures as PNG and PDF in <code>figures/</code>;
data in <code>summary.nc</code>, <code>errors.nc</code>, <code>errors.csv</code>,
<code>timeseries.nc</code>.</p>
</body></html>
"""
    run_sections = []
    for run_id in timeseries["run"].values:
        if str(run_id) in failed:
            continue
        uri = _save(run_series(timeseries, str(run_id), summary), figures / "runs", str(run_id), ("png",))
        run_sections.append(
            f"<h2 id='{html.escape(str(run_id))}'>{html.escape(str(run_id))}</h2>"
            f"<img src='{uri}' alt='{html.escape(str(run_id))}'>"
        )
    runs = f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>Runs</title><style>{STYLE}</style>
</head><body><h1>Runs of campaign <code>{html.escape(str(attrs.get("campaign")))}</code></h1>
<p><a href="index.html">back to the report</a></p>{"".join(run_sections)}</body></html>
"""
    index_path, runs_path = out / "index.html", out / "runs.html"
    index_path.write_text(index)
    runs_path.write_text(runs)
    return index_path, runs_path
