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

FIGURE = "convergence.png"


def _interval(se: float, seeds: int) -> float:
    """95 % half-width of a rung mean from its standard error over ``seeds`` seeds."""
    return se * (student_t_quantile(0.975, seeds - 1) if seeds >= 2 else NORMAL_95)


def _quantities(ds: xr.Dataset) -> list[tuple[str, str, str]]:
    return [(q, number, long_name) for q, (number, long_name) in NUMBERS.items() if f"{number}_mean" in ds]


def figure(ds: xr.Dataset, path: Path) -> None:
    """Each law-unit quantity of the reference set against the limit variable, with 95 % bars and the fit."""
    quantities = _quantities(ds)
    fig, axes = plt.subplots(1, len(quantities), figsize=(4.2 * len(quantities), 3.6), squeeze=False)
    x = ds["limit_variable"].mean(("set", "seed"), skipna=True)
    for ax, (_, number, long_name) in zip(axes[0], quantities, strict=True):
        for k, speed in enumerate(ds["speed"].values):
            reference = ds.isel(set=0, speed=k)
            seeds = int(reference[f"{number}_mean"].notnull().sum("seed").max())
            means = reference[f"{number}_rung_mean"].values
            bars = np.array([_interval(se, seeds) for se in reference[f"{number}_rung_se"].values])
            xs = x.isel(speed=k).values
            shown = ax.errorbar(xs, means, yerr=bars, fmt="o", capsize=3, label=f"speed {speed}")
            limit = float(reference[f"{number}_limit"])
            if math.isfinite(limit):
                u = float(reference[f"{number}_limit_u"])
                ax.errorbar(
                    [0.0], [limit], yerr=[NORMAL_95 * u], fmt="s", mfc="none", color=shown[0].get_color()
                )
                line_x = np.array([0.0, np.nanmax(xs)])
                slope = float(reference[f"{number}_limit_slope"])
                ax.plot(line_x, limit + slope * line_x, ":", color=shown[0].get_color())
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


def _fmt(value: float, u: float | None = None, percent: bool = False) -> str:
    if not math.isfinite(value):
        return "not run"
    if percent:
        return (
            f"{100 * value:+.1f} % ± {100 * u:.1f} %"
            if u is not None and math.isfinite(u)
            else f"{100 * value:+.1f} %"
        )
    return f"{value:.4g} ± {u:.2g}" if u is not None and math.isfinite(u) else f"{value:.4g}"


def page(ds: xr.Dataset, *, command: str, figure_path: str) -> str:
    """The study's Markdown page."""
    labels = [str(label) for label in ds["rung_label"].values]
    quantities = _quantities(ds)
    rows, changes, errors, verdicts, fits = [], [], [], [], []
    for k, speed in enumerate(ds["speed"].values):
        for j, name in enumerate(ds["set"].values):
            at = ds.isel(set=j, speed=k)
            for i, label in enumerate(labels):
                rung = at.isel(rung=i)
                seeds = int(rung[f"{quantities[0][1]}_mean"].notnull().sum())
                cells = [
                    _fmt(float(rung[f"{n}_rung_mean"]), _interval(float(rung[f"{n}_rung_se"]), seeds))
                    for _, n, _ in quantities
                ]
                rows.append(
                    [
                        str(name),
                        str(speed),
                        label,
                        str(seeds),
                        f"{float(rung['kappa'].mean()):.3g}",
                        f"{float(rung['limit_variable'].mean()):.3g}",
                        *cells,
                        f"{float(rung['bed_porosity'].mean()):.4f}",
                        f"{float(rung['cpu_hours'].sum()):.2f}",
                    ]
                )
            for s, step in enumerate(ds["step"].values):
                changes.append(
                    [str(name), str(speed), f"{labels[step - 1]} → {labels[step]}"]
                    + [
                        _fmt(
                            float(at[f"{n}_change"].isel(step=s)),
                            float(at[f"{n}_change_ci95"].isel(step=s)),
                            True,
                        )
                        for _, n, _ in quantities
                    ]
                )
            verdicts.append(
                [str(name), str(speed)] + [str(at[f"{n}_verdict"].values) for _, n, _ in quantities]
            )
            fits.append(
                [str(name), str(speed)]
                + [
                    _fmt(float(at[f"{n}_limit"]), NORMAL_95 * float(at[f"{n}_limit_u"]))
                    + (
                        f" (χ²/dof {float(at[f'{n}_limit_reduced_chi2']):.2g})"
                        if math.isfinite(float(at[f"{n}_limit"]))
                        else ""
                    )
                    for _, n, _ in quantities
                ]
            )
            if j > 0:
                for i, label in enumerate(labels):
                    errors.append(
                        [str(name), str(speed), label]
                        + [
                            _fmt(
                                float(at[f"{n}_error"].isel(rung=i)),
                                float(at[f"{n}_error_ci95"].isel(rung=i)),
                                True,
                            )
                            for _, n, _ in quantities
                        ]
                    )
    return render(
        "study.md",
        ds=ds,
        description=json.loads(ds.attrs["study_config"])["description"],
        attrs=ds.attrs,
        command=command,
        figure=figure_path,
        names=[long_name for _, _, long_name in quantities],
        rows=rows,
        changes=changes,
        errors=errors,
        verdicts=verdicts,
        fits=fits,
        has_fit=any(math.isfinite(float(ds[f"{n}_limit"].isel(set=0, speed=0))) for _, n, _ in quantities),
        complete=bool(np.isfinite(ds[f"{quantities[0][1]}_mean"].values).all()),
    )
