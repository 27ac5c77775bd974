"""From a campaign config to the static tables of beds and runs that drive the workflow.

The config is validated against ``workflows/schemas/config.schema.yaml``
(defaults filled in), then checked for what a schema cannot say: the reference
set, the law (via :mod:`analysis.gsl`), a box large enough for every set. Every
error names the offending key and is raised before any job starts.

Usage: ``python -m analysis.campaign name|check|runs CONFIG``.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import sys
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import jsonschema
import yaml

from analysis import cost, gsl
from yade_scripts.geometry import generated_sphere_count, mean_grain_size, smallest_member_radius

ROOT = Path(__file__).resolve().parents[1]
SCHEMA_PATH = ROOT / "workflows" / "schemas" / "config.schema.yaml"
REL_TOL = 1e-6


class ConfigError(ValueError):
    """A campaign config that cannot be run; the message names the key."""


def _key_path(path) -> str:
    parts = []
    for item in path:
        if isinstance(item, int):
            parts[-1] = f"{parts[-1]}[{item}]" if parts else f"[{item}]"
        else:
            parts.append(str(item))
    return ".".join(parts) or "(top level)"


def _fill_defaults(validator_class):
    """A validator that writes schema ``default`` values into the instance as it validates."""
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if "default" in subschema and name not in instance:
                    instance[name] = copy.deepcopy(subschema["default"])
        yield from validate_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(validator_class, {"properties": set_defaults})


def load_schema() -> dict:
    """The campaign config JSON schema."""
    return yaml.safe_load(SCHEMA_PATH.read_text())


_YAML11_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def _yaml11_floats(value):
    """``1.8e9`` as a number: YAML 1.1 loaders (PyYAML, hence Snakemake) read it as a string."""
    if isinstance(value, str) and _YAML11_FLOAT.match(value):
        return float(value)
    if isinstance(value, dict):
        return {k: _yaml11_floats(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_yaml11_floats(v) for v in value]
    return value


def validate(config: dict) -> dict:
    """Validated copy of ``config`` with defaults filled in; raises :class:`ConfigError`."""
    instance = _yaml11_floats(copy.deepcopy(config))
    validator = _fill_defaults(jsonschema.Draft202012Validator)(load_schema())
    # Two passes: defaults filled by the first (e.g. a whole `material` block)
    # are validated, with their own nested defaults, by the second.
    for _ in range(2):
        errors = sorted(validator.iter_errors(instance), key=lambda e: (len(e.absolute_path), e.message))
        if errors:
            error = jsonschema.exceptions.best_match(errors)
            raise ConfigError(f"config key {_key_path(error.absolute_path)}: {error.message}")
    return instance


def load_config(path: str | Path) -> dict:
    """Read and validate a campaign config file."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"config file {path}: {exc}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"config file {path}: expected a mapping at the top level")
    return validate(raw)


def config_hash(config: dict) -> str:
    """SHA-256 of the validated config in canonical JSON (provenance)."""
    return hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()


# The grammar of run and bed ids (see `expand`), for Snakemake's wildcard constraints.
RUN_ID_PATTERN = r"set[A-Za-z0-9-]+_speed[0-9]+_seed[0-9]+"
BED_ID_PATTERN = r"g[0-9.e+-]+_seed[0-9]+"


# Per-kind shape data a run needs beyond the law's geometry keys.
SHAPE_KEYS = {"wheel": ("outline",), "screw": ("flight_thickness", "separation")}


def _set_shape(vehicle: dict, geometry: dict, length_scalar: float) -> dict:
    """A set's shape beyond the law's keys, every length scaled by the length scalar, and its footprint."""
    if vehicle["kind"] == "wheel":
        outline = dict(vehicle["outline"])
        for key in ("height", "thickness"):
            if key in outline:
                outline[key] = vehicle["outline"][key] * length_scalar
        outer = geometry["diameter"] + 2 * outline.get("height", 0.0)
        return {"outline": outline, "footprint_width": geometry["width"], "footprint_length": outer}
    separation = vehicle["separation"] * length_scalar
    return {
        "flight_thickness": vehicle["flight_thickness"] * length_scalar,
        "separation": separation,
        "footprint_width": separation + 2 * geometry["r_outer"],
        "footprint_length": geometry["length"],
    }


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

    @cached_property
    def _run_ranks(self) -> dict[str, int]:
        return _rank(self.runs, cost.run_sphere_steps)

    @cached_property
    def _bed_ranks(self) -> dict[str, int]:
        return _rank(self.beds, lambda b: 1.0 / math.sqrt(b["gravity"]))

    def run_cost_rank(self, run_id: str) -> int:
        """Scheduling priority of a run: its rank by work (longest first keeps every core busy to the end)."""
        return self._run_ranks[run_id]

    def _runtime_minutes(self, sphere_steps: float, attempt: int) -> int:
        cluster = self.config["cluster"]
        return cost.runtime_minutes(
            sphere_steps,
            threads=self.config["simulation"]["threads"],
            attempt=attempt,
            rate=cluster["sphere_steps_per_second"],
            margin=cluster["runtime_margin"],
        )

    def run_runtime_minutes(self, run_id: str, attempt: int) -> int:
        """Wall-time request of a run on a cluster (see :mod:`analysis.cost`)."""
        return self._runtime_minutes(cost.run_sphere_steps(self.runs[run_id]), attempt)

    def run_memory_mb(self, run_id: str, attempt: int) -> int:
        """Memory request of a run."""
        return cost.memory_mb(cost.run_spheres(self.runs[run_id]), attempt=attempt)

    def bed_runtime_minutes(self, bed_id: str, attempt: int) -> int:
        """Wall-time request of a bed's settling on a cluster."""
        return self._runtime_minutes(cost.bed_sphere_steps(self.beds[bed_id]), attempt)

    def bed_cost_rank(self, bed_id: str) -> int:
        """Scheduling priority of a bed: settling time scales as sqrt(depth/g)."""
        return self._bed_ranks[bed_id]

    def bed_memory_mb(self, bed_id: str, attempt: int) -> int:
        """Memory request of a bed's settling."""
        bed = self.beds[bed_id]
        return cost.memory_mb(generated_sphere_count(bed["bed"], bed["material"]["clumps"]), attempt=attempt)

    def run_rows(self) -> list[dict]:
        """One flat row per run (the run table): ids, scalars, speeds, gravity and geometry."""
        kind = vehicle_kind(self.config)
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
                **{key: run["vehicle"][key] for key in kind.geometry_keys},
            }
            for run_id, run in self.runs.items()
        ]


def _rank(items: dict[str, dict], cost) -> dict[str, int]:
    """Rank (0 = cheapest) of every item by ``cost``; ties keep their order."""
    order = sorted(items, key=lambda key: cost(items[key]))
    return {key: rank for rank, key in enumerate(order)}


def seeds_of(config: dict) -> list[int]:
    """The replicate seeds: ``1..n`` for a count, else the list as given."""
    seeds = config["seeds"]
    return list(range(1, seeds + 1)) if isinstance(seeds, int) else list(seeds)


def bed_seed(config: dict, replicate: int) -> int:
    """The random seed of a replicate's bed packing, derived from the config.

    A hash of the material, the bed box and the replicate number, so two
    campaigns of the same material and box share their packings and any change
    of either gives new ones. Gravity is left out on purpose: the sets compared
    at different gravities settle the same generated packing (common random
    numbers), so their difference is not blurred by packing-to-packing noise.
    """
    parts = {"material": config["material"], "bed": config["bed"], "replicate": replicate}
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()
    return int(digest[:8], 16)


def vehicle_kind(config: dict) -> gsl.VehicleKind:
    """The law parameterisation of the config's vehicle."""
    return gsl.KINDS[config["vehicle"]["kind"]]


def set_scalars(config: dict, index: int) -> dict[str, float]:
    """Scalars of ``vehicle.sets[index]`` under the vehicle kind's names, gravity scalar defaulting to 1."""
    kind = vehicle_kind(config)
    item = config["vehicle"]["sets"][index]
    length_name, mass_name, gravity_name = kind.scalar_names
    other = set(gsl.ALL_SCALAR_NAMES) - set(kind.scalar_names)
    stray = sorted(other & set(item))
    if stray:
        raise ConfigError(
            f"config key vehicle.sets[{index}].{stray[0]}: a {config['vehicle']['kind']} set takes "
            f"the scalars {', '.join(kind.scalar_names)}"
        )
    for key in (length_name, mass_name):
        if key not in item:
            raise ConfigError(f"config key vehicle.sets[{index}]: '{key}' is a required property")
    return {
        length_name: item[length_name],
        mass_name: item[mass_name],
        gravity_name: item.get(gravity_name, 1.0),
    }


def _check_sets(config: dict) -> None:
    vehicle = config["vehicle"]
    kind = vehicle_kind(config)
    sets = vehicle["sets"]
    if any(v != 1 for v in set_scalars(config, 0).values()):
        names = " = ".join(kind.scalar_names)
        raise ConfigError(
            f"config key vehicle.sets[0]: the first set is the reference and must have {names} = 1"
        )
    names = [s["name"] for s in sets]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ConfigError(f"config key vehicle.sets: set names must be unique, repeated: {duplicates}")
    if vehicle["kind"] == "screw" and vehicle["r_inner"] >= vehicle["r_outer"]:
        raise ConfigError("config key vehicle.r_inner: must be smaller than vehicle.r_outer")
    reference = {k: vehicle[k] for k in kind.geometry_keys}
    for i, item in enumerate(sets):
        scalars = set_scalars(config, i)
        law = kind.scale(**reference, omega=1.0, gravity=config["gravity"], **scalars)
        for key in kind.geometry_keys:
            if key in item and not math.isclose(item[key], law[key], rel_tol=REL_TOL):
                given = ", ".join(f"{k} = {v}" for k, v in scalars.items())
                raise ConfigError(
                    f"config key vehicle.sets[{i}].{key}: {item[key]} does not follow the scaling law "
                    f"({given} give {law[key]:.6g})"
                )


def _check_material(config: dict) -> None:
    clumps = config["material"]["clumps"]
    total = clumps["bisphere_fraction"] + clumps["tetrasphere_fraction"]
    if not math.isclose(total, 1.0, rel_tol=1e-9):
        raise ConfigError(
            f"config key material.clumps: bisphere_fraction + tetrasphere_fraction must be 1, got {total}"
        )


def _check_design(config: dict, sets: list[dict]) -> None:
    """A designer table included in the config must agree with what the law derives now."""
    by_name = {s["name"]: s for s in sets}
    for i, row in enumerate(config.get("design", [])):
        name = str(row.get("set"))
        if name not in by_name:
            raise ConfigError(f"config key design[{i}].set: no set named {name!r} in vehicle.sets")
        derived = by_name[name]
        for key in (*vehicle_kind(config).geometry_keys, "gravity"):
            if key in row and not math.isclose(row[key], derived[key], rel_tol=REL_TOL):
                raise ConfigError(
                    f"config key design[{i}].{key}: {row[key]} differs from the law's {derived[key]:.6g}"
                )
        if "rpm" in row:
            rpms = list(row["rpm"])
            if len(rpms) != len(derived["rpm"]) or not all(
                math.isclose(a, b, rel_tol=REL_TOL) for a, b in zip(rpms, derived["rpm"], strict=False)
            ):
                raise ConfigError(
                    f"config key design[{i}].rpm: {rpms} differs from the law's {derived['rpm']}"
                )


def _check_box(config: dict, sets: list[dict], grain: float) -> None:
    bed = config["bed"]
    for i, s in enumerate(sets):
        if bed["width"] < s["footprint_width"] + 4 * grain:
            raise ConfigError(
                f"config key bed.width: {bed['width']} m is too narrow for set {s['name']} "
                f"(vehicle.sets[{i}]): the vehicle is {s['footprint_width']:.4g} m wide and needs two grain "
                f"sizes ({grain:.3g} m) of clearance to each side wall"
            )
        if bed["length"] < 3 * s["footprint_length"]:
            raise ConfigError(
                f"config key bed.length: {bed['length']} m leaves no room to drive set {s['name']} "
                f"(vehicle.sets[{i}], {s['footprint_length']:.4g} m long); use at least 3 vehicle lengths"
            )
    if bed["depth"] < 3 * grain:
        raise ConfigError(
            f"config key bed.depth: {bed['depth']} m is under three grain sizes ({grain:.3g} m)"
        )


def expand(config: dict) -> Campaign:
    """Expand a validated config into beds and runs; raises :class:`ConfigError`."""
    _check_sets(config)
    _check_material(config)
    vehicle, sim = config["vehicle"], config["simulation"]
    material = config["material"]
    grain = mean_grain_size(material["clumps"])
    kind = vehicle_kind(config)
    reference = {k: vehicle[k] for k in kind.geometry_keys}
    sets = []
    for i, item in enumerate(vehicle["sets"]):
        scalars = set_scalars(config, i)
        scaled = [
            kind.scale(**reference, omega=gsl.rpm_to_rad_per_s(rpm), gravity=config["gravity"], **scalars)
            for rpm in config["rpm"]
        ]
        sets.append(
            {
                "name": item["name"],
                "scalars": scalars,
                **{k: scaled[0][k] for k in kind.geometry_keys},
                "gravity": scaled[0]["gravity"],
                "omega": [x["omega"] for x in scaled],
                "rpm": [gsl.rad_per_s_to_rpm(x["omega"]) for x in scaled],
                **_set_shape(vehicle, scaled[0], scalars[kind.scalar_names[0]]),
            }
        )
    _check_design(config, sets)
    _check_box(config, sets, grain)

    campaign = Campaign(config=config, name=config["campaign"], sets=sets)
    bed_common = {
        "material": material,
        "bed": config["bed"],
        "timestep_safety": sim["timestep_safety"],
        "rolling_radius": smallest_member_radius(material["clumps"]),
        "safe_point_steps": sim["checkpoint"]["safe_point_steps"],
    }
    for seed in seeds_of(config):
        rng_seed = bed_seed(config, seed)
        for s in sets:
            bed_id = f"g{s['gravity']:.6g}_seed{seed}"
            campaign.beds.setdefault(
                bed_id, {**bed_common, "seed": rng_seed, "replicate": seed, "gravity": s["gravity"]}
            )
            for k, (ref_rpm, rpm, omega) in enumerate(zip(config["rpm"], s["rpm"], s["omega"], strict=True)):
                run_id = f"set{s['name']}_speed{k + 1}_seed{seed}"
                length, g = s[kind.length_key], s["gravity"]
                campaign.runs[run_id] = {
                    "set": s["name"],
                    "scalars": s["scalars"],
                    "speed": k + 1,
                    "seed": seed,
                    "bed_seed": rng_seed,
                    "bed_id": bed_id,
                    "reference_rpm": ref_rpm,
                    "rpm": rpm,
                    "gravity": g,
                    "grain_size": grain,
                    "rolling_radius": bed_common["rolling_radius"],
                    "timestep_safety": sim["timestep_safety"],
                    "material": material,
                    "bed": config["bed"],
                    "vehicle": {
                        "kind": vehicle["kind"],
                        **{key: s[key] for key in kind.geometry_keys},
                        **{key: s[key] for key in SHAPE_KEYS[vehicle["kind"]]},
                        "omega": omega,
                        "segments": vehicle["segments"],
                    },
                    "drive": {
                        "lower_tau_min": sim["lower_tau_min"],
                        "lower_tau_max": sim["lower_tau_max"],
                        "lower_damping": sim["lower_damping"],
                        "lower_still_velocity": sim["lower_still_velocity"],
                        "lower_weight_tolerance": sim["lower_weight_tolerance"],
                        "drive_tau": sim["drive_tau"],
                        "steady_start_tau": sim["steady_start_tau"],
                        "steady_method": sim["steady_method"],
                        "early_stop": sim["early_stop"],
                        "min_window_samples": sim["min_window_samples"],
                        "sample_interval_tau": sim["sample_interval_tau"],
                        "safe_point_steps": sim["checkpoint"]["safe_point_steps"],
                        "sample_interval": gsl.time_from_dimensionless(
                            tau=sim["sample_interval_tau"], gravity=g, length=length
                        ),
                    },
                }
    return campaign


def load(path: str | Path) -> Campaign:
    """Load, validate and expand a campaign config file."""
    return expand(load_config(path))


def main(argv: list[str] | None = None) -> int:
    """``name CONFIG`` prints the campaign name; ``check CONFIG`` validates; ``runs CONFIG`` lists runs."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in ("name", "check", "runs"):
        print("usage: python -m analysis.campaign name|check|runs CONFIG", file=sys.stderr)
        return 2
    try:
        campaign = load(argv[1])
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if argv[0] == "name":
        print(campaign.name)
    elif argv[0] == "check":
        print(f"{argv[1]}: campaign {campaign.name}: {len(campaign.beds)} beds, {len(campaign.runs)} runs")
    else:
        for run_id in campaign.runs:
            print(run_id)
    return 0


if __name__ == "__main__":
    sys.exit(main())
