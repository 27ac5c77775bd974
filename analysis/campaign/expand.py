"""From a validated campaign config to the static tables of beds and runs that drive the workflow.

The config comes from :mod:`analysis.campaign.config` (its file plus the schema's
defaults) and is checked by :mod:`analysis.campaign.checks`; every set's
geometry, speeds and gravity are derived by the law (:mod:`analysis.core.laws`
through the kind registry :mod:`analysis.core.vehicle_kinds`). What a job costs and what
it asks of a cluster is :mod:`analysis.campaign.resources`.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from analysis.campaign import checks as config_checks
from analysis.campaign import clearance, grading_checks
from analysis.campaign.config import load_config
from analysis.core import field_sums as fields
from analysis.core import grading, lateral
from analysis.core import laws as gsl
from analysis.core.clumps import mean_grain_size, smallest_member_radius, soil_length

# The grammar of run and bed ids (see `expand`), for Snakemake's wildcard constraints.
RUN_ID_PATTERN = r"set[A-Za-z0-9-]+_speed[0-9]+_seed[0-9]+"
BED_ID_PATTERN = r"g[0-9.e+-]+(_m[0-9a-f]{8})?_seed[0-9]+"


@dataclass
class Campaign:
    """A validated, expanded campaign: the static tables the workflow runs."""

    config: dict
    name: str
    sets: list[dict] = field(default_factory=list)
    beds: dict[str, dict] = field(default_factory=dict)
    runs: dict[str, dict] = field(default_factory=dict)

    @property
    def results(self) -> str:
        """Results directory of the campaign, relative to the project root."""
        return f"results/{self.name}"

    def run_rows(self) -> list[dict]:
        """One flat row per run (the run table): ids, scalars, speeds, gravity and geometry."""
        law = config_checks.vehicle_kind(self.config).law
        return [
            {
                "run_id": run_id,
                "kind": run["vehicle"]["kind"],
                "set": run["set"],
                **run["scalars"],
                "speed": run["speed"],
                "seed": run["seed"],
                "bed_seed": run["bed_seed"],
                "bed_id": run["bed_id"],
                "reference_rpm": run["reference_rpm"],
                "rpm": run["rpm"],
                "omega": run["vehicle"]["omega"],
                "gravity": run["gravity"],
                "stiffness": run["stiffness"],
                "grain_young": run["material"]["grain"]["young"],
                "wheel_young": run["material"]["wheel"]["young"],
                **{key: run["vehicle"][key] for key in law.geometry_keys},
            }
            for run_id, run in self.runs.items()
        ]


def seeds_of(config: dict) -> list[int]:
    """The replicate seeds: ``1..n`` for a count, else the list as given."""
    seeds = config["seeds"]
    return list(range(1, seeds + 1)) if isinstance(seeds, int) else list(seeds)


def bed_seed(config: dict, replicate: int, material: dict | None = None) -> int:
    """The random seed of a replicate's bed packing, derived from the config.

    A hash of the bed's material (:func:`bed_material`), the bed box (its clearances aside) and
    the replicate number, so two
    campaigns of the same material and box share their packings and any change
    of either gives new ones. Gravity is left out on purpose: the sets compared
    at different gravities settle the same generated packing (common random
    numbers), so their difference is not blurred by packing-to-packing noise.
    ``material``: a set's own packing material (:func:`set_material` unscaled), by default
    the campaign's; a stiffness scaled with gravity is left out with gravity.
    With ``packing_seed: replicate``, the replicate number alone: every campaign draws the
    same initial grain positions for it, whatever its material or gravity.
    """
    if config["packing_seed"] == "replicate":
        parts: dict = {"replicate": replicate}
    else:
        # Clearances say where vehicles drive, not how the bed packs.
        box = {key: value for key, value in config["bed"].items() if key != "clearance"}
        parts = {"material": bed_material(material or config["material"]), "bed": box, "replicate": replicate}
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()
    return int(digest[:8], 16)


def merged(base: dict, changes: dict) -> dict:
    """``base`` with ``changes`` merged in key by key (nested dicts merged, not replaced)."""
    out = copy.deepcopy(base)
    for key, value in changes.items():
        nested = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = merged(out[key], value) if nested else value
    return out


def set_material(config: dict, index: int, *, scaled: bool = True) -> dict:
    """The material ``vehicle.sets[index]`` runs with: the campaign's, its own changes merged in,
    and (``stiffness: similar``, unless ``scaled`` is False) both Young's moduli times its
    gravity scalar: every contact force then scales with the weights, as the law's
    similarity asks, and the overlaps stay the reference's.
    """
    item = config["vehicle"]["sets"][index]
    material = merged(config["material"], item.get("material", {}))
    if scaled and config_checks.set_stiffness(config, index) == "similar":
        gravity_name = config_checks.vehicle_kind(config).law.scalar_names[2]
        factor = config_checks.set_scalars(config, index)[gravity_name]
        for body in ("grain", "wheel"):
            material[body]["young"] = material[body]["young"] * factor
    return material


BED_MATERIAL_KEYS = ("grain", "grain_grain", "clumps")


def bed_material(material: dict) -> dict:
    """What of a material a bed is made of: the grains, their contacts, their clumps (not the vehicle's)."""
    return {key: material[key] for key in BED_MATERIAL_KEYS}


def material_tag(config: dict, material: dict) -> str:
    """A bed id's mark of a bed material other than the campaign's (empty for the campaign's own).

    A set that changes only the vehicle's material (``wheel``, ``grain_wheel``) shares the bed.
    """
    if bed_material(material) == bed_material(config["material"]):
        return ""
    return "_m" + hashlib.sha256(json.dumps(bed_material(material), sort_keys=True).encode()).hexdigest()[:8]


def bed_gravity_and_material(config: dict, derived_set: dict) -> tuple[float, dict]:
    """The gravity and material a set's bed settles at: its own, except a similar set's treadmill bed.

    A treadmill bed is geometry only (its run lays the tiles anew with the run's own
    material, every contact fresh). A ``stiffness: similar`` set's settled bed is the
    reference's in the law's units (the same overlaps, every force times q), so it drives
    on the reference's bed itself: the control then shares its packing with the reference
    exactly, where one settled at q g would differ from it by the settling's chaos.
    """
    if config["bed"]["mode"] == "treadmill" and derived_set["stiffness"] == "similar":
        return config["gravity"], derived_set["packing_material"]
    return derived_set["gravity"], derived_set["material"]


def settled_bed(bed: dict) -> dict:
    """What a bed job settles: the bed itself, or for a treadmill its soil, ``bed.settled_length`` long.

    The tiles a treadmill window is laid from and moves ahead are cut from this soil
    (``yade_scripts/treadmill/``), so the soil comes round after that much travel.
    """
    if bed["mode"] != "treadmill":
        return bed
    return {**bed, "length": soil_length(bed)}


def derive_sets(config: dict) -> list[dict]:
    """Every set's scalars, geometry, gravity, speeds, shape and footprint, by the law."""
    vehicle = config["vehicle"]
    kind = config_checks.vehicle_kind(config)
    law = kind.law
    reference = {k: vehicle[k] for k in law.geometry_keys}
    sets = []
    for i, item in enumerate(vehicle["sets"]):
        scalars = config_checks.set_scalars(config, i)
        scaled = [
            law.scale(**reference, omega=gsl.rpm_to_rad_per_s(rpm), gravity=config["gravity"], **scalars)
            for rpm in config["rpm"]
        ]
        geometry = {k: scaled[0][k] for k in law.geometry_keys}
        shape = kind.shape(vehicle, scalars[law.scalar_names[0]])
        sets.append(
            {
                "name": item["name"],
                "scalars": scalars,
                **geometry,
                "gravity": scaled[0]["gravity"],
                "omega": [x["omega"] for x in scaled],
                "rpm": [gsl.rad_per_s_to_rpm(x["omega"]) for x in scaled],
                "shape": shape,
                "footprint": kind.footprint(geometry, shape),
                "stiffness": config_checks.set_stiffness(config, i),
                "material": set_material(config, i),
                # The packing's own material: a similar set's stiffness scaling left out.
                "packing_material": set_material(config, i, scaled=False),
            }
        )
    return sets


def duration_tau(duration: dict, *, omega: float, gravity: float, length: float) -> float:
    """A config duration (``{turns: n}`` or ``{tau: t}``) as ``t sqrt(g/l)`` for a run at ``omega``."""
    ((unit, value),) = duration.items()
    if unit == "tau":
        return float(value)
    return gsl.tau_of_turns(turns=value, omega=omega, gravity=gravity, length=length)


def _drive(sim: dict, *, omega: float, gravity: float, length: float) -> dict:
    """A run's driving-phase parameters (lowering, drive, steady window, early stop, sampling).

    Every duration of the drive is given to the run as ``tau`` (``t sqrt(g/l)``), whatever
    unit the config states it in.
    """
    keys = (
        "lower_tau_min",
        "lower_tau_max",
        "lower_damping",
        "lower_still_velocity",
        "lower_weight_tolerance",
    )

    def tau(duration: dict) -> float:
        return duration_tau(duration, omega=omega, gravity=gravity, length=length)

    rule = sim["early_stop"]
    return {
        **{key: sim[key] for key in keys},
        "drive_tau": tau(sim["drive"]),
        "steady_start_tau": tau(sim["steady_start"]),
        "steady_method": sim["steady_method"],
        "early_stop": {
            "enabled": rule["enabled"],
            "tolerance": rule["tolerance"],
            "min_effective_samples": rule["min_effective_samples"],
            "check_every_tau": tau(rule["check_every"]),
            "min_window_tau": tau(rule["min_window"]),
        },
        "min_window_samples": sim["min_window_samples"],
        "sample_interval_tau": sim["sample_interval_tau"],
        "safe_point_steps": sim["checkpoint"]["safe_point_steps"],
        "sample_interval": gsl.time_from_dimensionless(
            tau=sim["sample_interval_tau"], gravity=gravity, length=length
        ),
    }


# The files a run writes in its folder, by the name its parameters' ``outputs`` give them.
RUN_OUTPUTS = {"series": "timeseries.csv", "summary": "summary.json", "fields": "fields.npz"}


def run_outputs(folder) -> dict[str, str]:
    """A run's ``outputs`` parameters for a run written into ``folder``."""
    return {name: str(Path(folder) / file) for name, file in RUN_OUTPUTS.items()}


def field_grid(config: dict, sets: list[dict], grain: float) -> dict:
    """The fields' grid (``x``, ``z``, ``spacing``): the config's keys, the kind's defaults for the rest.

    Derived like the sets, not written into the config: the campaign's resolved config
    (and its hash) is the same in every job; the grid binned is in each run's parameters
    and in ``fields.nc``'s coordinates.
    """
    given = {key: config["fields"][key] for key in ("x", "z", "spacing") if key in config["fields"]}
    return {**config_checks.vehicle_kind(config).field_grid(sets, grain), **given}


def _fields(config: dict, s: dict, grid: dict, *, omega: float, length: float, grain: float) -> dict:
    """A run's field-sampling parameters (``fields`` of the config, in metres and samples).

    The grid is laid out in the law's length ``length``, so that with ``spacing`` in
    vehicle lengths every set's grid is the same in ``x / l`` and ``z / l``.
    """
    spec, bed, sim = {**config["fields"], **grid}, config["bed"], config["simulation"]
    every_tau = duration_tau(spec["every"], omega=omega, gravity=s["gravity"], length=length)
    ((unit, size),) = spec["spacing"].items()
    grid = fields.Grid.spanning(
        (spec["x"][0] * length, spec["x"][1] * length),
        (spec["z"][0] * length, spec["z"][1] * length),
        size * (length if unit == "lengths" else grain),
    )
    band_width = spec["band_grains"] * grain
    screw = config["vehicle"]["kind"] == "screw"
    # Through the middle of a pontoon (the pair straddles y = 0) or of the wheel.
    centre = s["shape"]["separation"] / 2 if screw else 0.0
    if lateral.is_periodic_across(bed):
        band, band_width = None, lateral.simulated_width(bed)
    elif bed["lateral"] == "symmetry" and not screw:
        band = (0.0, band_width)  # next to the plane, the stress paper's glass wall
    else:
        band = (centre - band_width / 2, centre + band_width / 2)
    rim = None
    if not screw:
        rim = {
            "edges": [-math.pi + 2 * math.pi * k / spec["rim_bins"] for k in range(spec["rim_bins"] + 1)],
            "radius": s["diameter"] / 2,
            "width": s["width"] * lateral.section_fraction(bed, s["footprint"].width),
        }
    return {
        "enabled": spec["enabled"],
        "every_samples": max(1, round(every_tau / sim["sample_interval_tau"])),
        "x_edges": grid.x_edges.tolist(),
        "z_edges": grid.z_edges.tolist(),
        "band": band,
        "band_width": band_width,
        "min_samples": spec["min_samples"],
        "length": length,
        "rim": rim,
    }


def expand(config: dict) -> Campaign:
    """Expand a validated config into beds and runs; raises :class:`analysis.campaign.config.ConfigError`."""
    config_checks.check_sets(config)
    config_checks.check_material(config)
    vehicle, sim = config["vehicle"], config["simulation"]
    material = config["material"]
    grain = mean_grain_size(material["clumps"])
    law = config_checks.vehicle_kind(config).law
    sets = derive_sets(config)
    config_checks.check_design(config, sets)
    config_checks.check_box(config, sets, grain)
    grading_checks.check_grading(config, vehicle[law.length_key])
    grid = field_grid(config, sets, grain)
    config_checks.check_fields(config, sets, grid)

    campaign = Campaign(config=config, name=config["campaign"], sets=sets)
    # A graded bed's layers in metres, from its grading in the reference vehicle's lengths.
    bed = grading.resolve(config["bed"], vehicle[law.length_key])
    bed_common = {
        # A treadmill's bed is settled periodic along x at the window's length; its run cuts it
        # into the tiles it moves (yade_scripts/treadmill/).
        "bed": settled_bed(bed),
        **({"periodic_x": True} if config["bed"]["mode"] == "treadmill" else {}),
        "timestep_safety": sim["timestep_safety"],
        "rolling_radius": smallest_member_radius(material["clumps"]),
        "safe_point_steps": sim["checkpoint"]["safe_point_steps"],
    }
    for seed in seeds_of(config):
        for s in sets:
            rng_seed = bed_seed(config, seed, s["packing_material"])
            gravity, bed_material_of_set = bed_gravity_and_material(config, s)
            bed_id = f"g{gravity:.6g}{material_tag(config, bed_material_of_set)}_seed{seed}"
            campaign.beds.setdefault(
                bed_id,
                {
                    **bed_common,
                    "material": bed_material_of_set,
                    "seed": rng_seed,
                    "replicate": seed,
                    "gravity": gravity,
                },
            )
            for k, (ref_rpm, rpm, omega) in enumerate(zip(config["rpm"], s["rpm"], s["omega"], strict=True)):
                run_id = f"set{s['name']}_speed{k + 1}_seed{seed}"
                campaign.runs[run_id] = {
                    "set": s["name"],
                    "scalars": s["scalars"],
                    "speed": k + 1,
                    "seed": seed,
                    "bed_seed": rng_seed,
                    "bed_id": bed_id,
                    "reference_rpm": ref_rpm,
                    "rpm": rpm,
                    "gravity": s["gravity"],
                    "grain_size": grain,
                    "rolling_radius": bed_common["rolling_radius"],
                    "timestep_safety": sim["timestep_safety"],
                    "material": s["material"],
                    "stiffness": s["stiffness"],
                    "bed": bed,
                    "vehicle": {
                        "kind": vehicle["kind"],
                        **{key: s[key] for key in law.geometry_keys},
                        **s["shape"],
                        "omega": omega,
                        "segments": vehicle["segments"],
                        "lateral": config["bed"]["lateral"],
                        "section_fraction": lateral.section_fraction(config["bed"], s["footprint"].width),
                    },
                    "drive": _drive(sim, omega=omega, gravity=s["gravity"], length=s[law.length_key]),
                    "fields": _fields(config, s, grid, omega=omega, length=s[law.length_key], grain=grain),
                    "track": dataclasses.asdict(clearance.track(config["bed"], s["footprint"])),
                }
    return campaign


def load(path: str | Path) -> Campaign:
    """Load, validate and expand a campaign config file."""
    return expand(load_config(path))
