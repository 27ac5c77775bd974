"""A study config: a base campaign, the changes made to it, and one axis with its rungs.

Every rung is a campaign of its own (``<study>-<rung>``), validated and expanded like any
other before anything runs, so a study's bad rung is refused naming its key. The rungs draw
their packings by replicate (``packing_seed: replicate``): replicate ``k`` starts from the
same generated grains on every rung, and neighbouring rungs are compared seed by seed.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

import yaml

from analysis.campaign.config import ROOT, ConfigError, read_config_file, validate
from analysis.campaign.expand import Campaign, expand, merged
from analysis.studies.axes import AXES, Axis

SCHEMA_PATH = ROOT / "workflows" / "schemas" / "study.schema.yaml"
STUDIES_RESULTS = Path("results") / "studies"


@dataclass(frozen=True)
class Rung:
    """One rung: its value on the axis, its label (``stiffness6``) and its expanded campaign."""

    value: float
    label: str
    campaign: Campaign

    @property
    def name(self) -> str:
        """The rung campaign's name (its results are ``results/<name>/``)."""
        return self.campaign.name


@dataclass(frozen=True)
class Study:
    """A validated study: its config as given (defaults filled), its axis and its rungs."""

    name: str
    path: Path
    config: dict
    axis: Axis
    rungs: tuple[Rung, ...]

    @property
    def results(self) -> Path:
        """Where the study's own outputs go: ``results/studies/<study>/``."""
        return STUDIES_RESULTS / self.name

    def rung_config_path(self, rung: Rung) -> Path:
        """The campaign config file a rung runs from (written by :func:`write_rung_configs`)."""
        return self.results / "configs" / f"{rung.label}.yaml"


def rung_label(axis: str, value: float) -> str:
    """``stiffness6``, ``timestep_safety0p5``: a campaign-name-safe label of a rung."""
    return f"{axis}{value:.12g}".replace(".", "p").replace("+", "")


def is_study(raw: dict) -> bool:
    """Whether a config file's mapping is a study's (it names a ``study``), not a campaign's."""
    return "study" in raw


def load_study(path: str | Path) -> Study:
    """Read, validate and expand a study config file and every rung campaign it implies."""
    path = Path(path)
    raw = read_config_file(path)
    try:
        study = validate(raw, yaml.safe_load(SCHEMA_PATH.read_text()))
    except ConfigError as exc:
        raise ConfigError(f"study file {path}: {str(exc).replace('config key', 'study key', 1)}") from None
    base_path = (path.parent / study["base"]).resolve()
    base = read_config_file(base_path)
    if is_study(base):
        raise ConfigError(f"study key base: {study['base']} is a study, not a campaign config")
    changed = merged(base, study["changes"])
    try:
        changed = validate({**changed, "packing_seed": "replicate"})
    except ConfigError as exc:
        raise ConfigError(
            f"study file {path}: base {study['base']} with the study's changes: {exc}"
        ) from None
    axis = AXES[study["axis"]["name"]]
    values = study["axis"]["rungs"]
    if values != sorted(values, reverse=not axis.increasing):
        way = "increase" if axis.increasing else "decrease"
        raise ConfigError(
            f"study file {path}: study key axis.rungs: {axis.name} rungs step toward the limit, "
            f"so they must {way}: {values}"
        )
    if changed["simulation"]["early_stop"]["enabled"]:
        raise ConfigError(
            f"study file {path}: base {study['base']} with the study's changes: config key "
            "simulation.early_stop.enabled must be false in a study (every rung is averaged over "
            "the same window)"
        )
    rungs = []
    for value in study["axis"]["rungs"]:
        label = rung_label(axis.name, value)
        try:
            config = axis.apply(copy.deepcopy(changed), value)
            config["campaign"] = f"{study['study']}-{label}"
            campaign = expand(validate(config))
        except ConfigError as exc:
            raise ConfigError(f"study file {path}: rung {value:g} of axis {axis.name}: {exc}") from None
        rungs.append(Rung(value=value, label=label, campaign=campaign))
    return Study(name=study["study"], path=path, config=study, axis=axis, rungs=tuple(rungs))


def write_rung_configs(study: Study, root: Path = Path(".")) -> list[Path]:
    """Write each rung's campaign config (validated, defaults filled) under the study's results."""
    paths = []
    for rung in study.rungs:
        target = root / study.rung_config_path(rung)
        target.parent.mkdir(parents=True, exist_ok=True)
        header = f"# Rung {rung.value:g} of study {study.name} (axis {study.axis.name}): workflows.study.\n"
        text = header + yaml.safe_dump(rung.campaign.config, sort_keys=False)
        if not target.exists() or target.read_text() != text:
            target.write_text(text)
        paths.append(target)
    return paths
