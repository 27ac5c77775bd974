"""``study.nc``: a study's runs in the law's units, their rung means, the rung-to-rung changes,
the fit to the limit and the prediction errors along the axis, from the study's run records.

A run's record (``summary.json``, ``run.params.json``, ``bed.json``, kept by
``workflows.study`` under ``<records>/<rung label>/<run id>/``) is all this reads, so a study
is rebuilt on any machine from what the repository keeps.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from analysis.campaign import failures
from analysis.campaign.config import canonical_json, config_hash
from analysis.core import laws
from analysis.core.vehicle_kinds import kind_of
from analysis.datasets import cf
from analysis.datasets.provenance import git_revision, utc_now
from analysis.stats.seeds import over_seeds, seed_mean_se
from analysis.stats.uncertainty import interval95, paired_error
from analysis.studies import convergence
from analysis.studies.config import Study

# Each followed quantity in the law's units: its name in study.nc and its long name.
NUMBERS = {
    "power": ("power_number", "steady power over M g sqrt(g l)"),
    "velocity": ("velocity_number", "steady forward velocity over sqrt(g l)"),
    "sinkage": ("sinkage_number", "steady sinkage over l"),
}


def _number(quantity: str, value: float, params: dict) -> float:
    vehicle = params["vehicle"]
    length = vehicle[kind_of(vehicle["kind"]).law.length_key]
    gravity = params["gravity"]
    if quantity == "power":
        return laws.power_number(power=value, mass=vehicle["mass"], gravity=gravity, length=length)
    if quantity == "velocity":
        return laws.velocity_number(velocity=value, gravity=gravity, length=length)
    return laws.sinkage_number(sinkage=value, length=length)


def read_record(folder: Path) -> dict | None:
    """A recorded run's summary, parameters and bed (None if it is not whole or failed)."""
    names = {"summary": "summary.json", "params": "run.params.json", "bed": "bed.json"}
    if not all((folder / name).exists() for name in names.values()):
        return None
    record = {key: json.loads((folder / name).read_text()) for key, name in names.items()}
    return None if failures.is_failed(record["summary"]) else record


def runs_dataset(study: Study, records: Path) -> xr.Dataset:
    """The recorded runs on ``(rung, set, speed, seed)``, in the law's units (NaN where none is recorded)."""
    first = study.rungs[0].campaign
    sets = [s["name"] for s in first.sets]
    speeds = sorted({run["speed"] for run in first.runs.values()})
    seeds = sorted({run["seed"] for run in first.runs.values()})
    shape = (len(study.rungs), len(sets), len(speeds), len(seeds))
    names = [f"{NUMBERS[q][0]}_{part}" for q in study.config["quantities"] for part in ("mean", "se")]
    extra = (
        "limit_variable",
        "kappa",
        "stiffness_number",
        "bed_porosity",
        "cpu_hours",
        "sphere_steps_per_sample",
        "steady",
    )
    data = {name: np.full(shape, np.nan) for name in (*names, *extra)}
    provenance: dict[str, set] = {"yade_version": set(), "git_revision": set(), "host": set()}
    for i, rung in enumerate(study.rungs):
        for run_id, run in rung.campaign.runs.items():
            record = read_record(records / rung.label / run_id)
            if record is None:
                continue
            summary, params, bed = record["summary"], record["params"], record["bed"]
            at = (i, sets.index(run["set"]), speeds.index(run["speed"]), seeds.index(run["seed"]))
            for q in study.config["quantities"]:
                number = NUMBERS[q][0]
                data[f"{number}_mean"][at] = _number(q, summary[f"{q}_mean"], params)
                data[f"{number}_se"][at] = _number(q, summary[f"{q}_se"], params)
            grain = params["material"]["grain"]
            length = params["vehicle"][kind_of(params["vehicle"]["kind"]).law.length_key]
            run_view = {
                "bed_mean_overlap": bed["grain_contacts"]["mean_overlap"],
                "grain_size": params["grain_size"],
                "length": length,
                "bed_width": params["bed"]["width"],
            }
            data["limit_variable"][at] = study.axis.limit_of_run(rung.value, run_view)
            weight_stress = grain["density"] * params["gravity"]
            data["kappa"][at] = grain["young"] / (weight_stress * params["grain_size"])
            data["stiffness_number"][at] = grain["young"] / (weight_stress * length)
            data["bed_porosity"][at] = bed["porosity"]
            data["cpu_hours"][at] = summary["cpu_time_s"] / 3600
            # What an effective sample of the power cost, its bed's settling included.
            work = summary["sphere_steps_total"] + bed["sphere_steps"]
            data["sphere_steps_per_sample"][at] = work / summary["power_n_eff"]
            data["steady"][at] = float(bool(summary["steady"]))
            for key in provenance:
                provenance[key].add(str(summary.get(key)))
    dims = ("rung", "set", "speed", "seed")
    ds = xr.Dataset(
        {name: (dims, values) for name, values in data.items()},
        coords={
            "rung": [rung.value for rung in study.rungs],
            "set": sets,
            "speed": speeds,
            "seed": seeds,
            "rung_label": ("rung", [rung.label for rung in study.rungs]),
        },
    )
    ds.attrs.update({key: " ".join(sorted(values)) for key, values in provenance.items()})
    return ds


def study_dataset(study: Study, records: Path) -> xr.Dataset:
    """``study.nc``: :func:`runs_dataset` with rung means, changes, limit fits, errors and verdicts."""
    runs = runs_dataset(study, records)
    out = runs.copy()
    tolerance = study.config["tolerance"]
    steps = np.arange(1, runs.sizes["rung"])
    out = out.assign_coords(step=("step", steps))
    for q in study.config["quantities"]:
        number, long_name = NUMBERS[q]
        out[f"{number}_rung_mean"] = over_seeds(runs[f"{number}_mean"])
        out[f"{number}_rung_se"] = seed_mean_se(runs, number)
        shape_sets = (runs.sizes["set"], runs.sizes["speed"])
        change = {
            key: np.full((len(steps), *shape_sets), np.nan) for key in ("change", "change_u", "change_ci95")
        }
        error = {
            key: np.full((runs.sizes["rung"], *shape_sets), np.nan)
            for key in ("error", "error_u", "error_ci95")
        }
        fit = {
            key: np.full(shape_sets, np.nan)
            for key in ("limit", "limit_u", "limit_ci95", "limit_slope", "converged_from")
        }
        states = np.full(shape_sets, "", dtype=object)
        for j in range(runs.sizes["set"]):
            for k in range(runs.sizes["speed"]):
                values = runs[f"{number}_mean"].values[:, j, k, :]
                ses = runs[f"{number}_se"].values[:, j, k, :]
                rung_steps = convergence.changes(values, ses)
                for s, step in enumerate(rung_steps):
                    change["change"][s, j, k] = step.error
                    change["change_u"][s, j, k] = step.u
                    change["change_ci95"][s, j, k] = convergence.change_interval(step)
                judged = convergence.verdict(
                    rung_steps, convergence.changes_to_finest(values, ses), tolerance
                )
                states[j, k] = judged.describe(list(runs["rung_label"].values), tolerance)
                if judged.from_rung is not None:
                    fit["converged_from"][j, k] = runs["rung"].values[judged.from_rung]
                fitted = convergence.fit_to_limit(runs["limit_variable"].values[:, j, k, :], values)
                if fitted is not None:
                    fit["limit"][j, k], fit["limit_u"][j, k] = fitted.limit, fitted.limit_u
                    fit["limit_ci95"][j, k], fit["limit_slope"][j, k] = fitted.limit_ci95, fitted.slope
                if j == 0:
                    continue
                reference = runs[f"{number}_mean"].values[:, 0, k, :]
                reference_se = runs[f"{number}_se"].values[:, 0, k, :]
                for i in range(runs.sizes["rung"]):
                    paired = paired_error(values[i], ses[i], reference[i], reference_se[i], 1.0)
                    error["error"][i, j, k], error["error_u"][i, j, k] = paired.error, paired.u
                    error["error_ci95"][i, j, k] = interval95(paired.u, paired.ci95, paired.seeds)
        axis = study.axis.long_name
        for key, values in change.items():
            out[f"{number}_{key}"] = (("step", "set", "speed"), values)
        for key, values in error.items():
            out[f"{number}_{key}"] = (("rung", "set", "speed"), values)
        for key, values in fit.items():
            out[f"{number}_{key}"] = (("set", "speed"), values)
        out[f"{number}_verdict"] = (("set", "speed"), states.astype(str))
        attributes = {
            f"{number}_mean": (f"{long_name}, a run's steady mean", "1"),
            f"{number}_se": (f"standard error of a run's {long_name} (within the run)", "1"),
            f"{number}_rung_mean": (f"{long_name}, mean over seeds", "1"),
            f"{number}_rung_se": (f"standard error of the seed mean of {long_name}", "1"),
            f"{number}_change": (
                f"relative change of {long_name} from the previous rung (paired over seeds)",
                "1",
            ),
            f"{number}_change_u": (f"standard uncertainty of the relative change of {long_name}", "1"),
            f"{number}_change_ci95": (f"half-width of the 95 % interval of the change of {long_name}", "1"),
            f"{number}_error": (
                f"scaling-law prediction error of {long_name} against the reference set",
                "1",
            ),
            f"{number}_error_u": (f"standard uncertainty of the prediction error of {long_name}", "1"),
            f"{number}_error_ci95": (
                f"half-width of the 95 % interval of the prediction error of {long_name}",
                "1",
            ),
            f"{number}_limit": (f"{long_name} fitted to the limit of the axis ({axis})", "1"),
            f"{number}_limit_u": (f"standard error over seeds of the fitted limit of {long_name}", "1"),
            f"{number}_limit_slope": (
                f"slope of the fit to the limit of {long_name} in the limit variable",
                "1",
            ),
            f"{number}_limit_ci95": (
                f"half-width of the 95 % interval of the fitted limit of {long_name} (over seeds)",
                "1",
            ),
            f"{number}_converged_from": (
                f"{axis} from which {long_name} has converged within the tolerance",
                "1",
            ),
            f"{number}_verdict": (f"convergence verdict of {long_name} along the axis", None),
        }
        for name, (text, units) in attributes.items():
            out[name].attrs.update({"long_name": text, **({"units": units} if units else {})})
    out["rung"].attrs.update(long_name=study.axis.long_name, units=study.axis.units)
    out["step"].attrs.update(long_name="index of the finer rung of a rung-to-rung change", units="1")
    out["speed"].attrs.update(long_name="index of the speed in the base campaign's rpm list", units="1")
    out["seed"].attrs.update(long_name="bed replicate number", units="1")
    for name, text, units in (
        ("limit_variable", study.axis.limit_long_name, "1"),
        ("kappa", "grain stiffness number E / (rho g d)", "1"),
        (
            "stiffness_number",
            "stiffness at the vehicle's scale E / (rho g l), which sets the contact overlap over d",
            "1",
        ),
        ("bed_porosity", "porosity of the run's settled bed", "1"),
        ("cpu_hours", "CPU time of the run", "h"),
        (
            "sphere_steps_per_sample",
            "sphere-steps of the run and its bed's settling per effective sample of the power",
            "1",
        ),
        ("steady", "whether the run's window passed its steadiness test (1) or not (0)", "1"),
    ):
        out[name].attrs.update(long_name=text, units=units)
    out.attrs.update(
        {
            "Conventions": cf.CONVENTIONS,
            "title": f"Convergence study {study.name}: {study.axis.long_name}",
            "source": f"YADE {runs.attrs['yade_version']} discrete-element simulations run by gsl-campaigns",
            "history": f"{utc_now()} created by analysis.studies.dataset",
            "study": study.name,
            "axis": study.axis.name,
            "tolerance": tolerance,
            "study_config": canonical_json(study.config),
            "config_hash": config_hash(study.config),
            "git_revision": git_revision(),
            "run_git_revisions": runs.attrs["git_revision"],
            "hosts": runs.attrs["host"],
            "seeds": " ".join(str(s) for s in runs["seed"].values),
            "date_created": utc_now(),
        }
    )
    return out


def finished(ds: xr.Dataset) -> bool:
    """Whether every run of the study is recorded."""
    first = next(iter(name for name in ds.data_vars if name.endswith("_number_mean")))
    return bool(np.isfinite(ds[first].values).all())


def converged_record(study: Study, ds: xr.Dataset) -> dict:
    """What a campaign is judged by (``analysis.campaign.converged_ranges``): the study's
    measure at each rung (for stiffness the reference's E / (rho g l): under Hertz contacts the
    relative overlap goes with it, whatever the grain size), the value from which every followed
    quantity of every set and speed converged (None when one did not), and the study config's
    hash (a record of another config is not this study's)."""
    if study.axis.name == "stiffness":
        measures = [float(v) for v in ds["stiffness_number"].isel(set=0).mean(("speed", "seed")).values]
    else:
        measures = [float(v) for v in ds["rung"].values]
    numbers = [NUMBERS[q][0] for q in study.config["quantities"]]
    froms = np.concatenate([ds[f"{n}_converged_from"].values.ravel() for n in numbers])
    verdicts = sorted({f"{n}: {v}" for n in numbers for v in np.ravel(ds[f"{n}_verdict"].values)})
    converged_from = None
    if np.isfinite(froms).all():
        latest = max(list(ds["rung"].values).index(v) for v in froms)
        converged_from = measures[latest]
    return {
        "study": study.name,
        "axis": study.axis.name,
        "rungs": measures,
        "converged_from": converged_from,
        "tolerance": study.config["tolerance"],
        "verdicts": verdicts,
        "config_hash": ds.attrs["config_hash"],
        "date": ds.attrs["date_created"][:10],
        "git_revision": ds.attrs["git_revision"],
    }
