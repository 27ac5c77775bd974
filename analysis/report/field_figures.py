"""The report's fields page: maps under the vehicle, rim stresses, stress-dilatancy, the field-level test.

Reads ``fields.nc`` (:mod:`analysis.datasets.fields`); every map is in the law's variables
(``x / l``, ``z / l``), the seed mean of a set at one speed, so that the sets' maps can be
laid side by side. Writes ``report/fields.html`` and its figures.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from analysis.comparisons import wong_reece_prediction as reduced_order  # noqa: E402
from analysis.datasets import fields as fields_dataset  # noqa: E402
from analysis.report.figures import COLUMN_WIDTH, MARKERS, PAGE_WIDTH, paper_style, save  # noqa: E402
from analysis.report.templating import render  # noqa: E402
from analysis.stats.seeds import over_seeds  # noqa: E402

# The maps drawn per set and speed: variable, colour-bar label, colour map. The first, the
# grains' speed in the axle's frame (the stress paper's follower camera), carries the arrows.
SPEED_MAP = "speed_number"
MAPS = (
    (SPEED_MAP, "|v - v_axle| / √(g l)", "plasma"),
    ("pressure_number", "p / (ρ_bulk g l)", "viridis"),
    ("mobilised_friction", "q / p", "magma"),
    ("dilatancy_ratio", "tr D / shear rate", "coolwarm"),
    ("volume_fraction", "volume fraction", "cividis"),
)


def _seed_mean(ds: xr.Dataset, name: str, **where) -> np.ndarray:
    return over_seeds(ds[name].sel(**where)).values


def _column_limits(variable: str, panels: list[np.ndarray]) -> dict[str, float]:
    """One colour scale for a column, so that the sets' maps compare by eye (2-98 % of all values).

    The dilatancy ratio is centred on zero (dilation against contraction).
    """
    finite = np.concatenate([values[np.isfinite(values)] for values in panels])
    if finite.size == 0:
        return {}
    if variable == "dilatancy_ratio":
        bound = float(np.percentile(np.abs(finite), 95)) or 1.0
        return {"vmin": -bound, "vmax": bound}
    low, high = (float(v) for v in np.percentile(finite, [2, 98]))
    return {"vmin": low, "vmax": high} if high > low else {}


def maps_figure(ds: xr.Dataset, speed: int):
    """Rows of sets, columns of :data:`MAPS` on one colour scale a column; arrows on the speed
    map: the grains' velocity relative to the axle."""
    sets = [str(s) for s in ds["set"].values]
    fig, axes = plt.subplots(
        len(sets), len(MAPS), figsize=(PAGE_WIDTH, 0.8 * len(sets) + 1.0), squeeze=False, layout="constrained"
    )
    x, z = ds["x"].values, ds["z"].values
    arrows, heights, panels = [], [], {variable: [] for variable, _, _ in MAPS}
    for name in sets:
        where = {"set": name, "speed": speed}
        u, w = (_seed_mean(ds, f"velocity_{axis}_number", **where) for axis in "xz")
        arrows.append((u, w))
        heights.append(float(np.nanmean(ds["axle_height"].sel(**where).values)))
        for variable, _, _ in MAPS:
            values = np.hypot(u, w) if variable == SPEED_MAP else _seed_mean(ds, variable, **where)
            panels[variable].append(values)
    for column, (variable, label, cmap) in enumerate(MAPS):
        limits = _column_limits(variable, panels[variable])
        for row, name in enumerate(sets):
            ax = axes[row][column]
            mesh = ax.pcolormesh(x, z, panels[variable][row].T, shading="nearest", cmap=cmap, **limits)
            if row == 0:
                column_axes = [axes[k][column] for k in range(len(sets))]
                bar = fig.colorbar(mesh, ax=column_axes, label=label, location="top", shrink=0.9, aspect=25)
                bar.locator = matplotlib.ticker.MaxNLocator(3)
                bar.update_ticks()
                bar.ax.tick_params(labelsize=7)
            if variable == SPEED_MAP:
                u, w = arrows[row]
                ax.quiver(x, z, u.T, w.T, color="white", scale=None, width=0.004)
            if column == 0:
                ax.set_ylabel("z / l")
                ax.text(
                    0.02,
                    0.05,
                    f"set {name}",
                    transform=ax.transAxes,
                    fontsize=7,
                    bbox={"facecolor": "white", "alpha": 0.8, "pad": 1, "lw": 0},
                )
            if math.isfinite(heights[row]):
                ax.add_patch(plt.Circle((0.0, heights[row]), 0.5, fill=False, color="k", lw=0.8))
            ax.set_aspect("equal")
            ax.set_xlim(x[0], x[-1])
            ax.set_ylim(z[0], z[-1])
            ax.xaxis.set_major_locator(matplotlib.ticker.MultipleLocator(0.5))
            ax.tick_params(labelsize=7)
            if row == len(sets) - 1:
                ax.set_xlabel("x / l (travel →)")
    fig.suptitle(f"speed {speed}: seed means in the law's variables (circle: the rim at its mean height)")
    return fig


def rim_figure(ds: xr.Dataset):
    """Rim normal and shear stress over rho_bulk g l against the angle from the bottom dead centre."""
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 3.0))
    degrees = np.degrees(ds["angle"].values)
    for k, name in enumerate(str(s) for s in ds["set"].values):
        for speed in ds["speed"].values:
            where = {"set": name, "speed": speed}
            for ax, variable in zip(axes, ("rim_normal_number", "rim_shear_number"), strict=True):
                ax.plot(
                    degrees,
                    _seed_mean(ds, variable, **where),
                    marker=MARKERS[k % len(MARKERS)],
                    markersize=3,
                    label=f"set {name}, speed {int(speed)}",
                )
    for ax, label in zip(
        axes, ("normal stress / (rho_bulk g l)", "shear stress / (rho_bulk g l)"), strict=True
    ):
        ax.set_xlabel("angle from the bottom dead centre (deg, positive forward)")
        ax.set_ylabel(label)
        ax.set_xlim(-90, 90)
        ax.axvline(0, color="0.7", lw=0.8)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def stress_dilatancy_figure(ds: xr.Dataset):
    """Mobilised friction against dilatancy ratio, cell by cell (the relation the stress paper relies on)."""
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 3.0))
    for k, name in enumerate(str(s) for s in ds["set"].values):
        a = ds["dilatancy_ratio"].sel(set=name).values.ravel()
        b = ds["mobilised_friction"].sel(set=name).values.ravel()
        keep = np.isfinite(a) & np.isfinite(b)
        ax.scatter(a[keep], b[keep], s=6, marker=MARKERS[k % len(MARKERS)], alpha=0.5, label=f"set {name}")
    ax.set_xlabel("dilatancy ratio tr D / shear rate")
    ax.set_ylabel("mobilised friction q / p")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _percent(value: float, ci: float) -> str:
    if not math.isfinite(value):
        return "–"
    return f"{100 * value:.1f} ± {100 * ci:.1f} %" if math.isfinite(ci) else f"{100 * value:.1f} % (one seed)"


def _shared(row: dict, field: str) -> str:
    """The shared part of a difference with its interval, and whether that holds zero."""
    shared, low, high = (row[f"{field}_shared{key}"] for key in ("", "_low", "_high"))
    if not math.isfinite(shared):
        return "–"
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"{100 * shared:+.1f} % (under three seeds: no interval)"
    verdict = "holds zero" if low <= 0.0 <= high else "does NOT hold zero"
    return f"{100 * shared:+.1f} % [{100 * low:+.1f}, {100 * high:+.1f}], {verdict}"


DIFFERENCE_COLUMNS = [
    ("set", "set"),
    ("speed", "speed"),
    ("field", "field"),
    ("difference", "difference"),
    ("reference_spread", "reference seeds' own"),
    ("shared", "shared by every seed (95 %)"),
]


def difference_rows(rows: list[dict]) -> list[dict]:
    """The field-level test's table: a row per set, speed and field compared, as printed."""
    table = []
    for row in rows:
        for field, label in fields_dataset.COMPARED_FIELDS.items():
            spread = row[f"{field}_reference_spread"]
            table.append(
                {
                    "set": row["set"],
                    "speed": str(row["speed"]),
                    "field": label,
                    "difference": _percent(row[f"{field}_difference"], row[f"{field}_ci95"]),
                    "reference_spread": f"{100 * spread:.1f} %" if math.isfinite(spread) else "–",
                    "shared": _shared(row, field),
                }
            )
    return table


FLOW_COLUMNS = [
    ("set", "set"),
    ("speed", "speed"),
    ("flow_depth", "flow depth / l (seeds' range)"),
    ("surface_layer", "surface layer / l"),
    ("inside", "flow inside it"),
]


def flow_rows(ds: xr.Dataset) -> list[dict]:
    """How deep the grains flow, per set and speed, against a graded bed's surface layer."""
    if "flow_depth" not in ds:
        return []
    lowest = -float(ds["z"].min())  # the lowest row's centre: the deepest a flow can be seen
    rows = []
    for name in ds["set"].values:
        for speed in ds["speed"].values:
            depth = ds["flow_depth"].sel(set=name, speed=speed).values
            layer = ds["surface_layer_depth"].sel(set=name, speed=speed).values
            if not np.isfinite(depth).any():
                continue
            low, high = float(np.nanmin(depth)), float(np.nanmax(depth))
            surface = float(np.nanmin(layer)) if np.isfinite(layer).any() else math.nan
            at_bottom = high >= lowest - 1e-9
            if not math.isfinite(surface):
                inside = "–"
            elif high > surface:
                inside = "NO"
            else:
                inside = "unknown: the grid ends above the layer's bottom" if at_bottom else "yes"
            text = f"{float(np.nanmean(depth)):.3f} ({low:.3f}-{high:.3f})"
            rows.append(
                {
                    "set": str(name),
                    "speed": str(int(speed)),
                    "flow_depth": f"{text}, at the grid's lowest row" if at_bottom else text,
                    "surface_layer": f"{surface:.3f}" if math.isfinite(surface) else "uniform bed",
                    "inside": inside,
                }
            )
    return rows


REDUCED_ORDER_COLUMNS = [
    ("set", "set"),
    ("speed", "speed"),
    ("measured_torque", "torque measured"),
    ("law_torque", "law"),
    ("wong_reece_torque", "Wong-Reece"),
    ("measured_sinkage", "sinkage measured"),
    ("law_sinkage", "law"),
    ("wong_reece_sinkage", "Wong-Reece"),
    ("note", "note"),
]


def reduced_order_rows(rows: list[dict]) -> list[dict]:
    """Wong-Reece and the law against the measured torque and sinkage, as printed."""

    def cell(value: float, error: float, unit: str, scale: float) -> str:
        if not math.isfinite(value):
            return "–"
        text = f"{value * scale:.4g} {unit}"
        return f"{text} ({100 * error:+.1f} %)" if math.isfinite(error) else text

    return [
        {
            "set": row["set"],
            "speed": str(row["speed"]),
            "measured_torque": f"{row['measured_torque']:.4g} N m",
            "law_torque": cell(row["law_torque"], row["law_torque_error"], "N m", 1.0),
            "wong_reece_torque": cell(row["wong_reece_torque"], row["wong_reece_torque_error"], "N m", 1.0),
            "measured_sinkage": f"{1000 * row['measured_sinkage']:.3g} mm",
            "law_sinkage": cell(row["law_sinkage"], row["law_sinkage_error"], "mm", 1000.0),
            "wong_reece_sinkage": cell(
                row["wong_reece_sinkage"], row["wong_reece_sinkage_error"], "mm", 1000.0
            ),
            "note": row["note"],
        }
        for row in rows
    ]


def write_fields_page(
    ds: xr.Dataset,
    summary: xr.Dataset,
    reference: str,
    out_dir: str | Path,
    *,
    formats: Sequence[str] = ("png", "pdf"),
) -> Path:
    """Write ``fields.html`` and its figures into ``out_dir`` (the report's folder); returns its path."""
    out = Path(out_dir)
    figures = out / "figures" / "fields"
    sampled = int((ds["field_samples"] > 0).sum())
    sections = []
    if sampled:
        with paper_style():
            for speed in ds["speed"].values:
                uri = save(maps_figure(ds, int(speed)), figures, f"maps_speed{int(speed)}", formats)
                sections.append((f"Speed {int(speed)}", uri, f"maps at speed {int(speed)}"))
            if "angle" in ds.dims:
                uri = save(rim_figure(ds), figures, "rim_stresses", formats)
                sections.append(("Rim stresses", uri, "rim stresses"))
            uri = save(stress_dilatancy_figure(ds), figures, "stress_dilatancy", formats)
            sections.append(("Stress and dilatancy", uri, "stress-dilatancy"))
    rows = fields_dataset.field_differences(ds, reference) if sampled else []
    wheel = sampled and "angle" in ds.dims
    page = render(
        "fields.html",
        campaign=ds.attrs.get("campaign"),
        reference=reference,
        sampled=sampled,
        sections=sections,
        difference_rows=difference_rows(rows),
        difference_columns=DIFFERENCE_COLUMNS,
        reduced_rows=reduced_order_rows(reduced_order.compare(summary, ds, reference)) if wheel else None,
        reduced_columns=REDUCED_ORDER_COLUMNS,
        flow_rows=flow_rows(ds) if sampled else [],
        flow_columns=FLOW_COLUMNS,
        flow_fraction=fields_dataset.FLOW_SPEED_FRACTION,
    )
    path = out / "fields.html"
    path.write_text(page)
    return path
