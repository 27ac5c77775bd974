"""A study's page: its question, command, date and revision, the law-unit quantities along
the axis with their intervals, the rung-to-rung changes and the verdicts (Markdown, from
``analysis/report/templates/study.md``), and one figure.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from analysis.report.templating import render  # noqa: E402
from analysis.stats.uncertainty import NORMAL_95, student_t_quantile  # noqa: E402
from analysis.studies.dataset import NUMBERS  # noqa: E402


def _interval(se: float, seeds: int) -> float:
    """95 % half-width of a rung mean from its standard error over ``seeds`` seeds."""
    return se * (student_t_quantile(0.975, seeds - 1) if seeds >= 2 else NORMAL_95)


def _quantities(ds: xr.Dataset) -> list[tuple[str, str]]:
    return [(number, long_name) for number, long_name in NUMBERS.values() if f"{number}_mean" in ds]


def _rung_bars(at: xr.Dataset, number: str) -> np.ndarray:
    """Each rung mean's 95 % half-width, with that rung's own count of seeds."""
    seeds = at[f"{number}_mean"].notnull().sum("seed").values
    return np.array(
        [_interval(se, int(n)) for se, n in zip(at[f"{number}_rung_se"].values, seeds, strict=True)]
    )


def figure(ds: xr.Dataset, path: Path) -> None:
    """Each law-unit quantity of the reference set against the limit variable, with 95 % bars and the fit."""
    quantities = _quantities(ds)
    fig, axes = plt.subplots(1, len(quantities), figsize=(4.2 * len(quantities), 3.6), squeeze=False)
    for ax, (number, long_name) in zip(axes[0], quantities, strict=True):
        for k, speed in enumerate(ds["speed"].values):
            reference = ds.isel(set=0, speed=k)
            means = reference[f"{number}_rung_mean"].values
            xs = reference["limit_variable"].mean("seed", skipna=True).values
            shown = ax.errorbar(
                xs, means, yerr=_rung_bars(reference, number), fmt="o", capsize=3, label=f"speed {speed}"
            )
            colour = shown[0].get_color()
            limit = float(reference[f"{number}_limit"])
            if math.isfinite(limit):
                half = float(reference[f"{number}_limit_ci95"])
                ax.errorbar(
                    [0.0],
                    [limit],
                    yerr=[half if math.isfinite(half) else 0.0],
                    fmt="s",
                    mfc="none",
                    color=colour,
                )
                line_x = np.array([0.0, np.nanmax(xs)])
                ax.plot(line_x, limit + float(reference[f"{number}_limit_slope"]) * line_x, ":", color=colour)
            for value, mean, label in zip(xs, means, ds["rung_label"].values, strict=True):
                if math.isfinite(value) and math.isfinite(mean):
                    ax.annotate(
                        str(label), (value, mean), textcoords="offset points", xytext=(4, 4), fontsize=7
                    )
        ax.set_xlabel(str(ds["limit_variable"].attrs["long_name"]), fontsize=8)
        ax.set_ylabel(long_name, fontsize=8)
        ax.set_xlim(left=0.0)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"{ds.attrs['study']}: reference set, seed means with 95 % intervals", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _plain(value: float, spec: str) -> str:
    """A table cell of a mean over runs: blank (–) where no run is recorded."""
    return format(value, spec) if math.isfinite(value) else "–"


def _value(value: float, half: float) -> str:
    if not math.isfinite(value):
        return "not run"
    return f"{value:.4g} ± {half:.2g}" if math.isfinite(half) else f"{value:.4g}"


def _percent(value: float, half: float) -> str:
    if not math.isfinite(value):
        return "not run"
    if not math.isfinite(half):
        return f"{100 * value:+.1f} % (one seed: no interval)"
    return f"{100 * value:+.1f} % ± {100 * half:.1f} %"


def _tables(ds: xr.Dataset) -> dict[str, list[list[str]]]:
    labels = [str(label) for label in ds["rung_label"].values]
    quantities = _quantities(ds)
    tables: dict[str, list[list[str]]] = {
        key: [] for key in ("rows", "changes", "errors", "verdicts", "fits")
    }
    for k, speed in enumerate(ds["speed"].values):
        for j, name in enumerate(ds["set"].values):
            at = ds.isel(set=j, speed=k)
            head = [str(name), str(speed)]
            bars = {number: _rung_bars(at, number) for number, _ in quantities}
            for i, label in enumerate(labels):
                rung = at.isel(rung=i)
                seeds = int(rung[f"{quantities[0][0]}_mean"].notnull().sum())
                cells = [_value(float(rung[f"{n}_rung_mean"]), bars[n][i]) for n, _ in quantities]
                tables["rows"].append(
                    [
                        *head,
                        label,
                        str(seeds),
                        _plain(float(rung["kappa"].mean()), ".3g"),
                        _plain(float(rung["limit_variable"].mean()), ".3g"),
                        *cells,
                        _plain(float(rung["bed_porosity"].mean()), ".4f"),
                        str(int((rung["steady"] == 0).sum())),
                        f"{float(rung['cpu_hours'].sum()):.2f}",
                        _plain(float(rung["sphere_steps_per_sample"].mean()), ".3g"),
                    ]
                )
            for s, step in enumerate(ds["step"].values):
                step_at = at.isel(step=s)
                tables["changes"].append(
                    [*head, f"{labels[step - 1]} → {labels[step]}"]
                    + [
                        _percent(float(step_at[f"{n}_change"]), float(step_at[f"{n}_change_ci95"]))
                        for n, _ in quantities
                    ]
                )
            tables["verdicts"].append([*head] + [str(at[f"{n}_verdict"].values) for n, _ in quantities])
            tables["fits"].append(
                [*head]
                + [_value(float(at[f"{n}_limit"]), float(at[f"{n}_limit_ci95"])) for n, _ in quantities]
            )
            if j > 0:
                for i, label in enumerate(labels):
                    rung = at.isel(rung=i)
                    tables["errors"].append(
                        [*head, label]
                        + [
                            _percent(float(rung[f"{n}_error"]), float(rung[f"{n}_error_ci95"]))
                            for n, _ in quantities
                        ]
                    )
    return tables


def page(ds: xr.Dataset, *, command: str, figure_path: str) -> str:
    """The study's Markdown page."""
    quantities = _quantities(ds)
    return render(
        "study.md",
        ds=ds,
        description=json.loads(ds.attrs["study_config"])["description"],
        attrs=ds.attrs,
        command=command,
        figure=figure_path,
        names=[long_name for _, long_name in quantities],
        has_fit=bool(np.isfinite(ds[f"{quantities[0][0]}_limit"].values).any()),
        complete=bool(np.isfinite(ds[f"{quantities[0][0]}_mean"].values).all()),
        **_tables(ds),
    )
