"""The report's figures: scaling-law predictions against measurements, and every run's series.

Each figure is a function of the campaign's datasets returning a matplotlib
figure; :data:`CAMPAIGN_FIGURES` names the campaign-level ones (the report
rule declares them as outputs, in every configured format) and
:func:`save` writes one in every format and returns the PNG for embedding.
The quantities drawn are those :mod:`analysis.core.quantities` declares compared
(power, velocity) or judging steadiness (the run series).
"""

from __future__ import annotations

import base64
import contextlib
import io
from collections.abc import Iterator, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib import ticker  # noqa: E402

from analysis.core import quantities  # noqa: E402
from analysis.core import vehicle_kinds as kinds  # noqa: E402
from analysis.stats.seeds import seed_mean, seed_mean_se  # noqa: E402

MARKERS = "osD^v<>p*h"

# Journal widths in inches (a single column and the full page of a two-column journal).
COLUMN_WIDTH = 3.5
PAGE_WIDTH = 7.2

# One style for every campaign figure: 8 pt text at print size, thin lines, no chart junk.
PAPER_STYLE = {
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 1.0,
    "lines.markersize": 4,
    "errorbar.capsize": 2,
    "axes.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "savefig.dpi": 300,
    "pdf.fonttype": 42,  # TrueType in the PDF: text a journal's production can edit
}


@contextlib.contextmanager
def paper_style() -> Iterator[None]:
    """Draw inside this to get the campaign figures' journal style (:data:`PAPER_STYLE`)."""
    with plt.rc_context(PAPER_STYLE):
        yield


def save(fig, directory: Path, stem: str, formats: Sequence[str]) -> str:
    """Save ``fig`` in every format; return the PNG as a base64 data URI for embedding.

    PDF and SVG are vector; PNG at 300 dpi.
    """
    directory.mkdir(parents=True, exist_ok=True)
    for fmt in formats:
        fig.savefig(directory / f"{stem}.{fmt}", bbox_inches="tight")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()


def predicted_vs_measured(summary: xr.Dataset, errors: xr.Dataset):
    """Measured against predicted power and velocity, with the line of perfect prediction.

    Bars: standard errors of the seed means (:func:`seed_mean_se`), the prediction's
    carried through the law from the reference's.
    """
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 3.2))
    for ax, declared in zip(axes, quantities.COMPARED, strict=True):
        quantity, unit = declared.name, declared.units
        everything = []
        for k, name in enumerate(errors["set"].values):
            sub = errors.sel(set=name)
            x, y = sub[f"{quantity}_predicted"].values, sub[f"{quantity}_measured"].values
            xerr, yerr = seed_mean_errors(summary, errors, quantity, str(name))
            ax.errorbar(
                x,
                y,
                xerr=xerr,
                yerr=yerr,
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
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 3.2))
    for ax, declared in zip(axes, quantities.COMPARED, strict=True):
        quantity, symbol = declared.name, declared.symbol
        everything = []
        for k, name in enumerate(errors["set"].values):
            sub = errors.sel(set=name)
            x = sub[f"{quantity}_ratio_predicted"].values
            y = sub[f"{quantity}_ratio_measured"].values
            # The measured ratio is the predicted one times (1 + the paired error): its bar is
            # the error's standard uncertainty (the seeds' spread with two or more seeds).
            bar = np.abs(x) * sub[f"{quantity}_error_u"].values / 100
            ax.errorbar(x, y, yerr=bar, fmt=MARKERS[k % len(MARKERS)], capsize=3, label=f"set {name}")
            everything += [*x, *y]
        _perfect_line(ax, everything)
        ax.set_xlabel(f"predicted ratio {symbol}'/{symbol}")
        ax.set_ylabel(f"measured ratio {symbol}'/{symbol}")
        ax.set_title(f"{quantity.capitalize()} ratio, scaled set over reference")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


def error_bars(errors: xr.Dataset, quantity: str) -> tuple[xr.DataArray, bool]:
    """The bars a comparison's error is drawn with: its 95 % interval, or (one seed) its within-run u.

    Returns the bars and whether they are intervals over seeds everywhere.
    """
    over_seeds = bool((errors["seeds_paired"] >= 2).all())
    return (errors[f"{quantity}_error_ci95"] if over_seeds else errors[f"{quantity}_error_u"]), over_seeds


def error_vs_rpm(errors: xr.Dataset):
    """Signed prediction errors (percent) against the reference speed, per set.

    Bars: 95 % intervals over the paired seeds; with a single seed, the within-run standard
    uncertainty, drawn with open markers and said so in the title.
    """
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 3.0))
    rpm = errors["reference_rpm"].values
    for ax, quantity in zip(axes, (q.name for q in quantities.COMPARED), strict=True):
        bars, over_seeds = error_bars(errors, quantity)
        for k, name in enumerate(errors["set"].values):
            sub = errors.sel(set=name)
            ax.errorbar(
                rpm,
                sub[f"{quantity}_error"].values,
                yerr=bars.sel(set=name).values,
                fmt=MARKERS[k % len(MARKERS)] + "-",
                capsize=3,
                label=f"set {name}",
                **({} if over_seeds else {"mfc": "none"}),
            )
        ax.axhline(0, color="k", lw=1)
        if not over_seeds:
            ax.text(
                0.02,
                0.02,
                "bars: within-run u only (one seed: spread unknown)",
                transform=ax.transAxes,
                fontsize=7,
            )
        ax.set_xlabel("reference angular speed [rpm]")
        ax.set_ylabel(f"{quantity} error [%]")
        ax.set_title(f"{quantity.capitalize()} prediction error")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def power_velocity_vs_rpm(summary: xr.Dataset):
    """Measured power and velocity of every set against its own angular speed."""
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 3.0))
    for ax, declared in zip(axes, quantities.COMPARED, strict=True):
        quantity, unit = declared.name, declared.units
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


def seed_mean_errors(summary: xr.Dataset, errors: xr.Dataset, quantity: str, name: str) -> tuple:
    """The bars of set ``name``'s prediction and measurement at each speed (errors' speed order).

    The prediction's: the reference's seed-mean standard error carried through the law
    (the same relative error); the measurement's: the set's own (:func:`seed_mean_se`).
    """
    se = seed_mean_se(summary, quantity)
    mean, _ = seed_mean(summary, quantity)
    reference = str(errors.attrs["reference_set"])
    relative = np.abs((se / mean).sel(set=reference).values)  # a mean may be negative (a screw backing)
    predicted = errors[f"{quantity}_predicted"].sel(set=name).values
    return np.abs(predicted) * relative, se.sel(set=name).values


def law_against_speed(summary: xr.Dataset, errors: xr.Dataset):
    """Per scaled set, its power and velocity against its angular speed, beside the law's prediction.

    The line is what the scaling law predicts from the reference set at each speed, its
    band ±1 standard error of the reference's seed mean carried through the law; the
    points are what the set measured, ±1 standard error of its seed mean
    (:func:`seed_mean_se`). One column per scaled set, a row per compared quantity.
    """
    sets = [str(s) for s in errors["set"].values]
    rows = quantities.COMPARED
    fig, axes = plt.subplots(
        len(rows),
        len(sets),
        figsize=(COLUMN_WIDTH * min(len(sets), 2), 2.2 * len(rows)),
        squeeze=False,
        sharex="col",
    )
    for j, name in enumerate(sets):
        sub = errors.sel(set=name)
        rpm = sub["rpm"].values
        order = np.argsort(rpm)
        for i, declared in enumerate(rows):
            ax, q = axes[i, j], declared.name
            band, measured_bar = (bar[order] for bar in seed_mean_errors(summary, errors, q, name))
            predicted = sub[f"{q}_predicted"].values[order]
            ax.plot(rpm[order], predicted, "k-", marker="_", ms=10, label="law, from the reference")
            ax.fill_between(rpm[order], predicted - band, predicted + band, color="k", alpha=0.15, lw=0)
            # The band at each speed as a thick bar too, so a single speed still shows it.
            ax.errorbar(rpm[order], predicted, yerr=band, fmt="none", ecolor="0.75", elinewidth=5, capsize=0)
            ax.errorbar(
                rpm[order],
                sub[f"{q}_measured"].values[order],
                yerr=measured_bar,
                fmt="o",
                color="tab:blue",
                label="measured",
            )
            ax.set_ylabel(f"{declared.symbol} [{declared.units}]")
            if i == 0:
                ax.set_title(f"set {name}")
            if i == len(rows) - 1:
                ax.set_xlabel("angular speed [rpm]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=2, bbox_to_anchor=(0.5, 1.04))
    fig.tight_layout()
    return fig


# The validity map's horizontal axes: (context variable, label, log scale); then the mass scalar.
MAP_AXES = (
    ("sinkage_grains", "sinkage [grain diameters]", True),
    ("slip", "slip", False),
    ("froude_number", "Froude number g/(L ω²)", True),
    ("window_turns", "window [turns]", False),
    ("grain_to_length", "grain diameter / L", True),
)


def map_axes(errors: xr.Dataset) -> tuple[tuple[str, str, bool], ...]:
    """The validity map's axes for the campaign of ``errors``: :data:`MAP_AXES` and its mass scalar."""
    mass_scalar = kinds.KINDS[errors.attrs["vehicle_kind"]].law.scalar_names[1]  # wheel s, screw b
    return (*MAP_AXES, (mass_scalar, f"mass scalar {mass_scalar}", True))


def validity_map(summary: xr.Dataset, errors: xr.Dataset):
    """Absolute prediction error against what the law's validity may depend on, every comparison a point.

    Columns: sinkage in grain diameters (the criterion's line drawn), slip, Froude number,
    window length in turns (its minimum drawn), grain diameter over ``L`` and the mass scalar (where a
    campaign spans several grain sizes or masses, the trend); rows: the compared quantities.
    Filled markers meet every criterion (:mod:`analysis.comparisons.criteria`), open ones do not; bars
    as in the error table (95 % over seeds, else within-run u).
    """
    axes_drawn = map_axes(errors)
    fig, axes = plt.subplots(
        len(quantities.COMPARED), len(axes_drawn), figsize=(PAGE_WIDTH, 3.2), sharey="row", squeeze=False
    )
    lines = {
        "sinkage_grains": float(errors.attrs.get("sinkage_criterion_grains", np.nan)),
        "window_turns": float(errors.attrs.get("min_window_turns", np.nan)),
    }
    for i, declared in enumerate(quantities.COMPARED):
        q = declared.name
        bars, _ = error_bars(errors, q)
        for j, (key, label, log) in enumerate(axes_drawn):
            ax = axes[i, j]
            for k, name in enumerate(errors["set"].values):
                sub = errors.sel(set=name)
                valid = sub["valid"].values == 1
                y, e = np.abs(sub[f"{q}_error"].values), bars.sel(set=name).values
                x = np.broadcast_to(sub[key].values, y.shape)  # a set's scalar: the same at every speed
                legend = f"set {name}"
                for mask, fill in ((valid, None), (~valid, "none")):
                    if mask.any():
                        ax.errorbar(
                            x[mask],
                            y[mask],
                            yerr=e[mask],
                            fmt=MARKERS[k % len(MARKERS)],
                            color=f"C{k}",
                            mfc=fill,
                            label=legend,
                        )
                        legend = None
            if np.isfinite(lines.get(key, np.nan)):
                ax.axvline(lines[key], color="k", ls="--", lw=0.8)
            values = np.asarray(errors[key].values, dtype=float)
            values = values[np.isfinite(values)]
            if log and values.size and np.all(values > 0) and values.max() > values.min():
                ax.set_xscale("log")
            _readable_x(ax)
            ax.set_ylim(bottom=0)
            if i == len(quantities.COMPARED) - 1:
                ax.set_xlabel(label)
            if j == 0:
                ax.set_ylabel(f"|{declared.symbol} error| [%]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=max(len(labels), 1), bbox_to_anchor=(0.5, 0.95))
    fig.suptitle("Where the law holds: filled markers meet every criterion, open ones do not", fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    return fig


def _readable_x(ax) -> None:
    """Plain tick labels on a map panel: no offset, no crowded minor labels, room around one value.

    A campaign's panels often hold one value (every set at 2 turns, one grain size) or a
    span under a decade on a log axis, where matplotlib's defaults print an offset
    ("+2") or overlapping minor labels.
    """
    if ax.get_xscale() == "log":
        low, high = ax.get_xlim()
        # Under a decade a log locator falls back to crowded linear ticks: three plain ones instead.
        locator = ticker.MaxNLocator(3) if high < 10 * low else ticker.LogLocator(subs=(1.0, 2.0, 5.0))
        ax.xaxis.set_major_locator(locator)
        ax.xaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(ticker.NullFormatter())
        return
    low, high = ax.get_xlim()
    scale = max(abs(low), abs(high)) or 1.0
    if high - low < 0.1 * scale:
        ax.set_xlim(low - 0.1 * scale, high + 0.1 * scale)
    ax.xaxis.set_major_locator(ticker.MaxNLocator(3))
    ax.xaxis.set_major_formatter(ticker.ScalarFormatter(useOffset=False))


def run_series(timeseries: xr.Dataset, run_id: str, summary: xr.Dataset):
    """Power, velocity and sinkage of one run against time: the window shaded, its mean ± SE drawn."""
    run = timeseries.sel(run=run_id)
    stats = summary.where(summary["run_id"] == run_id, drop=True).squeeze()
    t = run["time"].values
    keep = np.isfinite(t)
    fig, axes = plt.subplots(len(quantities.STEADINESS), 1, figsize=(8, 6.5), sharex=True)
    start, end = float(run["window_start_time"]), float(t[keep].max())
    for ax, name in zip(axes, quantities.STEADINESS, strict=True):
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
        "n_eff " + ", ".join(f"{q.symbol} {float(stats[f'{q.name}_n_eff']):.0f}" for q in quantities.COMPARED)
    )
    fig.tight_layout()
    return fig


def failed_run(run_id: str, reason: str):
    """The place of a failed run's series: its id and why it failed."""
    fig, ax = plt.subplots(figsize=(8, 1.5))
    ax.axis("off")
    ax.text(0.01, 0.5, f"run {run_id} failed: {reason}", va="center", wrap=True)
    return fig


# Campaign-level figures (file stems under report/figures/) and what draws each.
CAMPAIGN_FIGURES = {
    "predicted_vs_measured": predicted_vs_measured,
    "ratios": lambda summary, errors: ratio_plot(errors),
    "error_vs_rpm": lambda summary, errors: error_vs_rpm(errors),
    "power_velocity_vs_rpm": lambda summary, errors: power_velocity_vs_rpm(summary),
    "law_vs_speed": law_against_speed,
    "validity_map": validity_map,
}
