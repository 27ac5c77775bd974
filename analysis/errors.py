"""Scaling-law predictions of every scaled set from the reference set, and their errors.

For each scaled set and speed, the reference set's measured steady-state power
and velocity at the same speed index are scaled with :func:`analysis.gsl.predict_wheel`
(the set's angular speeds are derived from the law, so they match the
prescribed ``omega'`` exactly and no interpolation is needed), and compared with
what the scaled set measured: signed error ``(measured - predicted) / predicted``
in percent, with its first-order uncertainty.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from analysis import gsl, validity
from analysis.provenance import utc_now


def seed_mean(summary: xr.Dataset, name: str) -> tuple[xr.DataArray, xr.DataArray]:
    """Mean over seeds and its standard error (within-run errors combined, independent seeds)."""
    mean = summary[f"{name}_mean"].mean("seed")  # over the completed seeds (NaN skipped)
    n = summary[f"{name}_mean"].notnull().sum("seed")
    se = np.sqrt((summary[f"{name}_se"] ** 2).sum("seed", min_count=1)) / n
    return mean, se


def seed_spread(summary: xr.Dataset, name: str) -> xr.DataArray:
    """Seed-to-seed standard deviation of the run means (NaN with a single seed)."""
    if summary.sizes["seed"] < 2:
        return xr.full_like(summary[f"{name}_mean"].isel(seed=0, drop=True), np.nan)
    return summary[f"{name}_mean"].std("seed", ddof=1)


def vehicle_kind(summary: xr.Dataset) -> gsl.VehicleKind:
    """The law parameterisation of the campaign behind ``summary``."""
    return gsl.KINDS[summary.attrs.get("vehicle_kind", "wheel")]


def reference_set(summary: xr.Dataset) -> str:
    """Name of the reference set (all scalars 1)."""
    names = vehicle_kind(summary).scalar_names
    ref = [str(s) for s in summary["set"].values if all(float(summary[k].sel(set=s)) == 1 for k in names)]
    if not ref:
        raise ValueError(f"summary has no reference set with {' = '.join(names)} = 1")
    return ref[0]


def _attrs(units: str, long_name: str) -> dict:
    return {"units": units, "long_name": long_name}


def error_table(summary: xr.Dataset, *, sinkage_criterion_grains: float) -> xr.Dataset:
    """Predicted vs measured power and velocity of each scaled set, on ``(set, speed)``."""
    kind = vehicle_kind(summary)
    ref = reference_set(summary)
    scaled = [str(s) for s in summary["set"].values if str(s) != ref]
    power, power_se = seed_mean(summary, "power")
    velocity, velocity_se = seed_mean(summary, "velocity")
    sinkage_grains = summary["sinkage_grains"].mean("seed")
    power_sd, velocity_sd = seed_spread(summary, "power"), seed_spread(summary, "velocity")
    steady = summary["steady"].astype(bool).all("seed")
    shape = (len(scaled), summary.sizes["speed"])
    out = {
        k: np.full(shape, np.nan)
        for k in (
            "power_measured",
            "power_measured_se",
            "power_seed_sd",
            "velocity_seed_sd",
            "power_predicted",
            "power_predicted_se",
            "power_error",
            "power_error_u",
            "velocity_measured",
            "velocity_measured_se",
            "velocity_predicted",
            "velocity_predicted_se",
            "velocity_error",
            "velocity_error_u",
            "power_ratio_measured",
            "power_ratio_predicted",
            "velocity_ratio_measured",
            "velocity_ratio_predicted",
            "sinkage_grains",
            "reference_sinkage_grains",
        )
    }
    flags = {k: np.zeros(shape, dtype=np.int8) for k in ("sinkage_ok", "steady")}
    for i, name in enumerate(scaled):
        scalars = {k: float(summary[k].sel(set=name)) for k in kind.scalar_names}
        for j, speed in enumerate(summary["speed"].values):
            p_ref, v_ref = float(power.sel(set=ref, speed=speed)), float(velocity.sel(set=ref, speed=speed))
            p_ref_se = float(power_se.sel(set=ref, speed=speed))
            v_ref_se = float(velocity_se.sel(set=ref, speed=speed))
            p_pred, v_pred = kind.predict(power=p_ref, velocity=v_ref, **scalars)
            p_factor, v_factor = kind.predict(power=1.0, velocity=1.0, **scalars)
            p_meas, v_meas = (
                float(power.sel(set=name, speed=speed)),
                float(velocity.sel(set=name, speed=speed)),
            )
            p_meas_se = float(power_se.sel(set=name, speed=speed))
            v_meas_se = float(velocity_se.sel(set=name, speed=speed))
            row = {
                "power_measured": p_meas,
                "power_measured_se": p_meas_se,
                "power_seed_sd": float(power_sd.sel(set=name, speed=speed)),
                "velocity_seed_sd": float(velocity_sd.sel(set=name, speed=speed)),
                "power_predicted": p_pred,
                "power_predicted_se": p_ref_se * p_factor,
                "velocity_measured": v_meas,
                "velocity_measured_se": v_meas_se,
                "velocity_predicted": v_pred,
                "velocity_predicted_se": v_ref_se * v_factor,
                "power_ratio_measured": p_meas / p_ref if p_ref else math.nan,
                "power_ratio_predicted": p_factor,
                "velocity_ratio_measured": v_meas / v_ref if v_ref else math.nan,
                "velocity_ratio_predicted": v_factor,
                "sinkage_grains": float(sinkage_grains.sel(set=name, speed=speed)),
                "reference_sinkage_grains": float(sinkage_grains.sel(set=ref, speed=speed)),
            }
            for quantity in ("power", "velocity"):
                meas, pred = row[f"{quantity}_measured"], row[f"{quantity}_predicted"]
                if pred and math.isfinite(pred) and math.isfinite(meas):
                    row[f"{quantity}_error"] = 100 * gsl.prediction_error(measured=meas, predicted=pred)
                    row[f"{quantity}_error_u"] = 100 * gsl.prediction_error_uncertainty(
                        measured=meas,
                        predicted=pred,
                        measured_se=row[f"{quantity}_measured_se"],
                        predicted_se=row[f"{quantity}_predicted_se"],
                    )
            for key, value in row.items():
                out[key][i, j] = value
            flags["sinkage_ok"][i, j] = int(
                validity.sinkage_ok(
                    sinkage_grains=min(row["sinkage_grains"], row["reference_sinkage_grains"]),
                    criterion_grains=sinkage_criterion_grains,
                )
            )
            flags["steady"][i, j] = int(
                bool(steady.sel(set=name, speed=speed)) and bool(steady.sel(set=ref, speed=speed))
            )
    meta = {
        "power_measured": _attrs("W", "measured steady-state power of the scaled set (mean over seeds)"),
        "power_measured_se": _attrs("W", "standard error of the measured power"),
        "power_seed_sd": _attrs("W", "seed-to-seed standard deviation of the scaled set's run means"),
        "velocity_seed_sd": _attrs("m s-1", "seed-to-seed standard deviation of the scaled set's run means"),
        "power_predicted": _attrs("W", "power predicted by the scaling law from the reference set"),
        "power_predicted_se": _attrs("W", "standard error of the predicted power"),
        "power_error": _attrs("percent", "signed power prediction error (measured - predicted)/predicted"),
        "power_error_u": _attrs("percent", "standard uncertainty of the power prediction error"),
        "velocity_measured": _attrs("m s-1", "measured steady-state velocity of the scaled set"),
        "velocity_measured_se": _attrs("m s-1", "standard error of the measured velocity"),
        "velocity_predicted": _attrs("m s-1", "velocity predicted by the scaling law from the reference set"),
        "velocity_predicted_se": _attrs("m s-1", "standard error of the predicted velocity"),
        "velocity_error": _attrs(
            "percent", "signed velocity prediction error (measured - predicted)/predicted"
        ),
        "velocity_error_u": _attrs("percent", "standard uncertainty of the velocity prediction error"),
        "power_ratio_measured": _attrs("1", "measured power ratio P'/P (scaled over reference)"),
        "power_ratio_predicted": _attrs("1", "power ratio P'/P the scaling law predicts"),
        "velocity_ratio_measured": _attrs("1", "measured velocity ratio V'/V"),
        "velocity_ratio_predicted": _attrs("1", "velocity ratio V'/V the scaling law predicts"),
        "sinkage_grains": _attrs("1", "mean sinkage of the scaled set in mean grain diameters"),
        "reference_sinkage_grains": _attrs("1", "mean sinkage of the reference set in mean grain diameters"),
        "sinkage_ok": {
            **_attrs("1", f"both sets sink at least {sinkage_criterion_grains} grain diameters"),
            "flag_values": np.array([0, 1], dtype=np.int8),
            "flag_meanings": "too_shallow ok",
        },
        "steady": {
            **_attrs("1", "all runs of both sets were steady in the averaging window"),
            "flag_values": np.array([0, 1], dtype=np.int8),
            "flag_meanings": "not_steady steady",
        },
    }
    data_vars = {k: (("set", "speed"), v, meta[k]) for k, v in {**out, **flags}.items()}
    coords = {
        "set": ("set", np.array(scaled, dtype=object), {"long_name": "scaled vehicle set", "units": "1"}),
        "speed": summary["speed"],
        "reference_rpm": summary["reference_rpm"],
        "rpm": summary["rpm"].sel(set=scaled),
        **{k: summary[k].sel(set=scaled) for k in kind.scalar_names},
    }
    ds = xr.Dataset(data_vars, coords=coords)
    ds.attrs = {
        **{k: v for k, v in summary.attrs.items() if k != "history"},
        "title": "Granular scaling-law prediction errors",
        "history": f"{utc_now()} created by analysis.errors from summary.nc",
        "reference_set": ref,
        "prediction_method": f"reference set's seed-mean at the same speed index, scaled by analysis.gsl."
        f"{kind.predict.__name__}; speeds derived by the law, so no interpolation",
        "sinkage_criterion_grains": float(sinkage_criterion_grains),
    }
    return ds


def error_frame(errors: xr.Dataset):
    """The error table as a flat pandas DataFrame, one row per (set, speed)."""
    frame = errors.to_dataframe().reset_index()
    scalars = [k for k in gsl.ALL_SCALAR_NAMES if k in errors.coords]
    return frame[["set", "speed", "reference_rpm", "rpm", *scalars, *[k for k in errors.data_vars]]]
