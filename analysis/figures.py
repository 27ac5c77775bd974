"""The report's figures: scaling-law predictions against measurements, and every run's series.

Each figure is a function of the campaign's datasets returning a matplotlib
figure; :data:`CAMPAIGN_FIGURES` names the campaign-level ones (the report
rule declares them as outputs, in every configured format) and
:func:`save` writes one in every format and returns the PNG for embedding.
The quantities drawn are those :mod:`analysis.quantities` declares compared
(power, velocity) or judging steadiness (the run series).
"""

from __future__ import annotations

import base64
import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from analysis import quantities  # noqa: E402
from analysis.errors import seed_mean  # noqa: E402

MARKERS = "osD^v<>p*h"


def save(fig, directory: Path, stem: str, formats: Sequence[str]) -> str:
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
    for ax, declared in zip(axes, quantities.COMPARED, strict=True):
        quantity, unit = declared.name, declared.units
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
    for ax, declared in zip(axes, quantities.COMPARED, strict=True):
        quantity, symbol = declared.name, declared.symbol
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
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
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
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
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
    "predicted_vs_measured": lambda summary, errors: predicted_vs_measured(errors),
    "ratios": lambda summary, errors: ratio_plot(errors),
    "error_vs_rpm": lambda summary, errors: error_vs_rpm(errors),
    "power_velocity_vs_rpm": lambda summary, errors: power_velocity_vs_rpm(summary),
}
