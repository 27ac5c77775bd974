"""``fields.nc``: every run's steady fields under the vehicle, and the field-level test of the law.

Each run's sums (``fields.npz``, :class:`analysis.core.field_sums.SteadyFields`) become mean fields
(:func:`analysis.core.field_sums.mean_fields`) on ``(set, speed, seed, x, z)`` and the rim's on
``(set, speed, seed, angle)``. The grid's coordinates are the law's: ``x / l`` along
travel from the axle and ``z / l`` from the undisturbed mean surface (up positive), ``l``
the vehicle length of the set (wheel diameter, screw pitch); the dimensional fields sit
beside dimensionless ones (velocities over ``sqrt(g l)``, stresses over
``rho_bulk g l``, the bed's bulk density ``rho_bulk`` = grain density times one minus its
porosity), which the law says coincide between sets at one speed index.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import xarray as xr

from analysis.campaign import failures
from analysis.core import field_sums as fields
from analysis.core.field_sums import contact_arc
from analysis.datasets import summary as dataset
from analysis.stats.uncertainty import student_t_quantile

# Field variables on (set, speed, seed, x, z): units and long names.
GRID_VARIABLES = {
    "grain_samples": ("1", "grain samples binned in the cell over the window"),
    "velocity_x": ("m s-1", "mean grain velocity along travel (ground frame)"),
    "velocity_z": ("m s-1", "mean grain velocity upwards (ground frame)"),
    "volume_fraction": ("1", "grain volume fraction (grains binned whole at their centres)"),
    "stress_xx": ("Pa", "coarse-grained (Love-Weber) stress xx, compression positive"),
    "stress_yy": ("Pa", "coarse-grained (Love-Weber) stress yy (across), compression positive"),
    "stress_zz": ("Pa", "coarse-grained (Love-Weber) stress zz, compression positive"),
    "stress_xz": ("Pa", "coarse-grained (Love-Weber) shear stress xz"),
    "mean_pressure": ("Pa", "mean pressure p = tr(sigma)/3"),
    "deviatoric_stress": ("Pa", "deviatoric stress q = sqrt(3/2 s:s)"),
    "mobilised_friction": ("1", "mobilised friction q/p"),
    "major_principal_angle": (
        "rad",
        "angle of the major (most compressive) principal stress in the x-z plane from the x axis",
    ),
    "volumetric_strain_rate": ("s-1", "volumetric strain rate tr D (positive: dilating)"),
    "shear_strain_rate": ("s-1", "shear strain rate sqrt(2 e:e)"),
    "dilatancy_ratio": ("1", "dilatancy ratio: volumetric over shear strain rate"),
    "velocity_x_number": ("1", "velocity along travel relative to the axle over sqrt(g l)"),
    "velocity_z_number": ("1", "upward velocity relative to the axle over sqrt(g l)"),
    "pressure_number": ("1", "mean pressure over rho_bulk g l"),
    "deviatoric_number": ("1", "deviatoric stress over rho_bulk g l"),
}
RIM_VARIABLES = {
    "rim_contacts": ("1", "rim contacts per sample in the angle bin"),
    "rim_normal_stress": ("Pa", "rim normal stress (the soil's push towards the axle)"),
    "rim_shear_stress": ("Pa", "rim shear stress (the soil's pull against the rim's motion)"),
    "rim_normal_number": ("1", "rim normal stress over rho_bulk g l"),
    "rim_shear_number": ("1", "rim shear stress over rho_bulk g l"),
}
RUN_VARIABLES = {
    "field_samples": ("1", "field samples in the window"),
    "axle_velocity_x": ("m s-1", "mean axle velocity along travel over the field samples"),
    "axle_velocity_z": ("m s-1", "mean axle velocity upwards over the field samples"),
    "axle_height": ("1", "mean height of the axle above the undisturbed mean surface over l"),
    "bulk_density": ("kg m-3", "bulk density of the bed: grain density times (1 - porosity)"),
    "measured_load": ("N", "mean vertical contact force on the simulated section"),
    "measured_drawbar_pull": ("N", "mean forward contact force on the simulated section"),
    "measured_drive_torque": ("N m", "mean drive torque of the simulated section"),
    "rim_load": ("N", "vertical load from the rim stresses (Wong-Reece integral over the bins)"),
    "rim_drawbar_pull": ("N", "drawbar pull from the rim stresses"),
    "rim_torque": ("N m", "torque from the rim shear stress at the rim's radius"),
    "rim_entry_angle": ("rad", "entry angle theta_1: where the rim's normal stress rises from zero in front"),
    "rim_exit_angle": ("rad", "exit angle theta_2: where the rim's normal stress falls to zero behind"),
    "rim_peak_angle": ("rad", "angle of the peak normal stress theta_m"),
    "flow_depth": (
        "1",
        "depth under the undisturbed mean surface over l to which the grains flow: the lowest cell centre "
        "whose mean grain velocity exceeds 5 % of the rim speed, connected to such cells up to the surface",
    ),
    "surface_layer_depth": (
        "1",
        "depth of a graded bed's surface layer (the material's clumps) as settled, under the mean surface "
        "down to the highest tenth of the next layer's clump tops, over l; NaN on a uniform bed",
    ),
}

# A cell flows where its mean grain speed (ground frame) exceeds this fraction of the rim speed,
# omega times the wheel's radius (a screw's outer radius).
FLOW_SPEED_FRACTION = 0.05


def rim_speed(vehicle: dict) -> float:
    """The vehicle's rim speed (m/s): its spin times a wheel's radius or a screw's outer radius."""
    radius = vehicle["diameter"] / 2 if "diameter" in vehicle else vehicle["r_outer"]
    return vehicle["omega"] * radius


def _layout_and_sums(spec: dict, arrays: Mapping[str, np.ndarray]) -> fields.SteadyFields | None:
    if int(arrays.get("samples", 0)) == 0:
        return None
    return fields.SteadyFields.from_arrays(fields.FieldLayout.from_params(spec["fields"]), arrays)


def _grid_coordinates(specs: Mapping[str, dict]) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """The dimensionless grid every run shares (``x / l``, ``z / l`` cell centres, rim angles)."""
    grids = []
    for spec in specs.values():
        layout = fields.FieldLayout.from_params(spec["fields"])
        x, z = layout.grid.centres
        length = spec["fields"]["length"]
        rim = None if layout.rim_edges is None else 0.5 * (layout.rim_edges[1:] + layout.rim_edges[:-1])
        grids.append((x / length, z / length, rim))
    x, z, rim = grids[0]
    for other in grids[1:]:
        if other[0].shape != x.shape or not np.allclose(other[0], x) or not np.allclose(other[1], z):
            raise ValueError("runs of the campaign bin their fields on different grids in x/l, z/l")
    return x, z, rim


def build_fields(
    table,
    summaries: Mapping[str, dict],
    arrays: Mapping[str, Mapping],
    specs: Mapping[str, dict],
    provenance: Mapping,
) -> xr.Dataset:
    """The fields dataset of a campaign.

    ``table``: the run table; ``summaries``, ``arrays``, ``specs``: each run's summary, field
    sums (``fields.npz``) and parameters, by run id.
    """
    sets = list(dict.fromkeys(table["set"].astype(str)))
    speeds = sorted(table["speed"].unique())
    seeds = sorted(table["seed"].unique())
    x, z, angle = _grid_coordinates(specs)
    shape = (len(sets), len(speeds), len(seeds))
    grid = {name: np.full((*shape, len(x), len(z)), np.nan) for name in GRID_VARIABLES}
    rim = {name: np.full((*shape, len(angle)), np.nan) for name in RIM_VARIABLES} if angle is not None else {}
    run = {name: np.full(shape, np.nan) for name in RUN_VARIABLES}
    run["field_samples"] = np.zeros(shape, dtype=np.int32)
    lengths = {}
    for row in table.itertuples():
        summary, spec = summaries[row.run_id], specs[row.run_id]
        lengths[str(row.set)] = spec["fields"]["length"]
        if failures.is_failed(summary):
            continue
        sums = _layout_and_sums(spec, arrays[row.run_id])
        if sums is None:
            continue
        at = (sets.index(str(row.set)), speeds.index(row.speed), seeds.index(row.seed))
        length, gravity = spec["fields"]["length"], spec["gravity"]
        bulk = spec["material"]["grain"]["density"] * (1 - summary["bed_porosity"])
        speed_scale, stress_scale = math.sqrt(gravity * length), bulk * gravity * length
        maps = fields.mean_fields(sums)
        axle = maps.axle_velocity
        values = {
            "grain_samples": maps.grain_samples,
            "velocity_x": maps.vx,
            "velocity_z": maps.vz,
            "volume_fraction": maps.volume_fraction,
            "stress_xx": maps.sigma[..., 0, 0],
            "stress_yy": maps.sigma[..., 1, 1],
            "stress_zz": maps.sigma[..., 2, 2],
            "stress_xz": maps.sigma[..., 0, 2],
            "mean_pressure": maps.pressure,
            "deviatoric_stress": maps.deviatoric,
            "mobilised_friction": maps.mobilised_friction,
            "major_principal_angle": 0.5
            * np.arctan2(2 * maps.sigma[..., 0, 2], maps.sigma[..., 0, 0] - maps.sigma[..., 2, 2]),
            "volumetric_strain_rate": maps.rates.volumetric,
            "shear_strain_rate": maps.rates.shear,
            "dilatancy_ratio": maps.rates.dilatancy,
            "velocity_x_number": (maps.vx - axle[0]) / speed_scale,
            "velocity_z_number": (maps.vz - axle[1]) / speed_scale,
            "pressure_number": maps.pressure / stress_scale,
            "deviatoric_number": maps.deviatoric / stress_scale,
        }
        for name, value in values.items():
            grid[name][at] = value
        measured = sums.measured / sums.samples
        run["field_samples"][at] = sums.samples
        run["axle_velocity_x"][at], run["axle_velocity_z"][at] = axle
        run["axle_height"][at] = maps.axle_height / length
        run["bulk_density"][at] = bulk
        if "vehicle" in spec:
            threshold = FLOW_SPEED_FRACTION * rim_speed(spec["vehicle"])
            run["flow_depth"][at] = fields.flow_depth(maps, sums.layout.grid.z_edges, threshold) / length
            run["surface_layer_depth"][at] = summary.get("bed_surface_layer_depth", math.nan) / length
        run["measured_drawbar_pull"][at], run["measured_load"][at], run["measured_drive_torque"][at] = (
            measured
        )
        if rim and sums.layout.rim_edges is not None:
            stresses, integrals = fields.rim_forces(sums)
            rim["rim_contacts"][at] = sums.rim[:, fields.RIM_VALUES.index("contacts")] / sums.samples
            rim["rim_normal_stress"][at], rim["rim_shear_stress"][at] = stresses.normal, stresses.shear
            rim["rim_normal_number"][at] = stresses.normal / stress_scale
            rim["rim_shear_number"][at] = stresses.shear / stress_scale
            run["rim_load"][at], run["rim_drawbar_pull"][at] = integrals.load, integrals.drawbar_pull
            run["rim_torque"][at] = integrals.torque
            try:
                run["rim_exit_angle"][at], run["rim_entry_angle"][at] = contact_arc(
                    stresses.theta, stresses.normal
                )
                run["rim_peak_angle"][at] = stresses.theta[int(np.nanargmax(stresses.normal))]
            except ValueError:
                pass  # no positive normal stress: the angles stay NaN
    dims = ("set", "speed", "seed")
    data_vars = {
        **{k: ((*dims, "x", "z"), v, _attrs(GRID_VARIABLES[k])) for k, v in grid.items()},
        **{k: ((*dims, "angle"), v, _attrs(RIM_VARIABLES[k])) for k, v in rim.items()},
        **{k: (dims, v, _attrs(RUN_VARIABLES[k])) for k, v in run.items()},
        "length": (
            ("set",),
            np.array([lengths[s] for s in sets]),
            _attrs(("m", "the law's vehicle length l")),
        ),
    }
    coords = {
        "set": ("set", np.array(sets, dtype=object), {"long_name": "set name"}),
        "speed": ("speed", np.array(speeds, dtype=np.int32), {"units": "1", "long_name": "speed index"}),
        "seed": ("seed", np.array(seeds, dtype=np.int32), {"units": "1", "long_name": "bed replicate"}),
        "x": ("x", x, {"units": "1", "long_name": "distance along travel from the axle over l"}),
        "z": ("z", z, {"units": "1", "long_name": "height above the undisturbed mean surface over l"}),
    }
    if angle is not None:
        coords["angle"] = (
            "angle",
            angle,
            {"units": "rad", "long_name": "rim angle from the bottom dead centre, positive forward"},
        )
    attrs = dataset.global_attrs(
        provenance, summaries, f"steady fields under the vehicle, campaign {provenance['campaign']}"
    )
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def _attrs(meta: tuple[str, str]) -> dict:
    return {"units": meta[0], "long_name": meta[1]}


# The dimensionless fields the field-level test compares, and the norm's name for each.
COMPARED_FIELDS = {
    "pressure_number": "mean pressure",
    "deviatoric_number": "deviatoric stress",
    "velocity_x_number": "velocity along travel",
    "velocity_z_number": "upward velocity",
    "volume_fraction": "volume fraction",
}


def relative_rms_difference(a: np.ndarray, b: np.ndarray) -> float:
    """Root-mean-square of ``a - b`` over the cells both hold, over that of ``b`` (NaN if none)."""
    both = np.isfinite(a) & np.isfinite(b)
    if both.sum() == 0:
        return math.nan
    return math.sqrt(float(np.mean((a[both] - b[both]) ** 2)) / float(np.mean(b[both] ** 2)))


def _signed_root(value: float) -> float:
    return math.copysign(math.sqrt(abs(value)), value)


def shared_difference(maps: list[np.ndarray], references: list[np.ndarray]) -> dict[str, float]:
    """The part of a set's difference from the reference that every seed shares, with a 95 % interval.

    ``maps[k]`` and ``references[k]``: seed ``k``'s map of the set and of the reference
    (same bed). With ``d_k`` the difference over the cells every map reports, the mean
    over pairs of seeds ``j != k`` of ``mean(d_j d_k)``, over the reference's mean
    square, is an unbiased estimate of the squared relative size of the mean difference
    (a U-statistic): a difference that is noise, independent from seed to seed, averages
    to zero in it, and one the law would make, shared by every seed, does not. Unlike a
    norm it can be negative, so it can be consistent with zero: the known-answer
    control's test. Its standard error is the jackknife's over seeds (three or more) and
    the interval Student's t with ``seeds - 1`` degrees of freedom. Returned as signed
    square roots (relative root-mean-square; negative: below what noise alone gives):
    ``shared``, ``low``, ``high``, and ``seeds`` (NaN without two seeds or a common cell).
    """
    seeds = len(maps)
    empty = {"shared": math.nan, "low": math.nan, "high": math.nan, "seeds": seeds}
    if seeds < 2:
        return empty
    common = np.logical_and.reduce(
        [np.isfinite(m) & np.isfinite(r) for m, r in zip(maps, references, strict=True)]
    )
    if not common.any():
        return empty
    differences = np.array([(m - r)[common] for m, r in zip(maps, references, strict=True)])
    scale = float(np.mean([np.mean(r[common] ** 2) for r in references]))
    products = differences @ differences.T / common.sum() / scale

    def pairs_mean(kept: np.ndarray) -> float:
        block = products[np.ix_(kept, kept)]
        n = len(kept)
        return float((block.sum() - np.trace(block)) / (n * (n - 1)))

    estimate = pairs_mean(np.arange(seeds))
    if seeds < 3:
        return {**empty, "shared": _signed_root(estimate)}
    leave_one_out = np.array([pairs_mean(np.delete(np.arange(seeds), k)) for k in range(seeds)])
    se = math.sqrt((seeds - 1) / seeds * float(np.sum((leave_one_out - leave_one_out.mean()) ** 2)))
    half = student_t_quantile(0.975, seeds - 1) * se
    return {
        "shared": _signed_root(estimate),
        "low": _signed_root(estimate - half),
        "high": _signed_root(estimate + half),
        "seeds": seeds,
    }


def field_differences(ds: xr.Dataset, reference: str) -> list[dict]:
    """Per scaled set and speed, how far its dimensionless fields are from the reference's.

    Per seed (the sets share the bed seed), the relative root-mean-square difference of a
    field over the cells both runs report (:func:`relative_rms_difference`); then the mean
    over seeds with its standard error and a 95 % Student-t half-width (NaN with one seed:
    the spread is unknown). The law says zero, and the exact-similarity control gives
    zero to round-off. A norm is never negative, and noise alone makes it positive: its
    scale is ``reference_spread``, the same norm between the reference's own seeds (other
    packings, same law), which a set within the law should not exceed by much. What can be
    consistent with zero is ``shared`` (:func:`shared_difference`): the part of the
    difference every seed shares, with its 95 % interval ``shared_low`` to ``shared_high``.
    """
    rows = []
    for name in ds["set"].values:
        if name == reference:
            continue
        for speed in ds["speed"].values:
            row = {"set": str(name), "speed": int(speed)}
            for field, label in COMPARED_FIELDS.items():
                values = ds[field].sel(speed=speed)
                per_seed = [
                    d
                    for seed in ds["seed"].values
                    if math.isfinite(
                        d := relative_rms_difference(
                            values.sel(set=name, seed=seed).values,
                            values.sel(set=reference, seed=seed).values,
                        )
                    )
                ]
                seeds = list(ds["seed"].values)
                spread = [
                    relative_rms_difference(
                        values.sel(set=reference, seed=j).values, values.sel(set=reference, seed=k).values
                    )
                    for i, j in enumerate(seeds)
                    for k in seeds[i + 1 :]
                ]
                spread = [d for d in spread if math.isfinite(d)]
                row[f"{field}_reference_spread"] = float(np.mean(spread)) if spread else math.nan
                n = len(per_seed)
                mean = float(np.mean(per_seed)) if n else math.nan
                se = float(np.std(per_seed, ddof=1) / math.sqrt(n)) if n >= 2 else math.nan
                row[f"{field}_difference"] = mean
                row[f"{field}_se"] = se
                row[f"{field}_ci95"] = student_t_quantile(0.975, n - 1) * se if n >= 2 else math.nan
                row[f"{field}_seeds"] = n
                row[f"{field}_label"] = label
                shared = shared_difference(
                    [values.sel(set=name, seed=seed).values for seed in seeds],
                    [values.sel(set=reference, seed=seed).values for seed in seeds],
                )
                row[f"{field}_shared"] = shared["shared"]
                row[f"{field}_shared_low"], row[f"{field}_shared_high"] = shared["low"], shared["high"]
            rows.append(row)
    return rows
