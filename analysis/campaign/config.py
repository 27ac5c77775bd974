"""A campaign config: read from its file, validated against the schema, defaults filled in.

A campaign is exactly its own file plus the schema's defaults
(``workflows/schemas/config.schema.yaml``): never another campaign's values.
The default campaign (``config/config.yaml``) is used only when no config is
given at all. Snakemake, ``make status``, the retry and unlock steps and the
campaign tool all read a config through this module, so they agree on what a
campaign is.
"""

from __future__ import annotations

import copy
import hashlib
import json
import re
from pathlib import Path

import jsonschema
import yaml

ROOT = Path(__file__).resolve().parents[2]
SCHEMA_PATH = ROOT / "workflows" / "schemas" / "config.schema.yaml"
DEFAULT_CONFIG_PATH = ROOT / "config" / "config.yaml"


class ConfigError(ValueError):
    """A campaign config that cannot be run; the message names the key or the file."""


def _key_path(path) -> str:
    parts: list[str] = []
    for item in path:
        if isinstance(item, int):
            parts[-1:] = [f"{parts[-1]}[{item}]" if parts else f"[{item}]"]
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


def validate(config: dict, schema: dict | None = None) -> dict:
    """Validated copy of ``config`` with defaults filled in; raises :class:`ConfigError`.

    ``schema``: another schema than the campaign config's (a study's, say).
    """
    instance = _yaml11_floats(copy.deepcopy(config))
    validator = _fill_defaults(jsonschema.Draft202012Validator)(schema or load_schema())
    # Two passes: defaults filled by the first (e.g. a whole `material` block)
    # are validated, with their own nested defaults, by the second.
    for _ in range(2):
        errors = sorted(validator.iter_errors(instance), key=lambda e: (len(e.absolute_path), e.message))
        if errors:
            error = jsonschema.exceptions.best_match(errors)
            raise ConfigError(f"config key {_key_path(error.absolute_path)}: {error.message}")
    return instance


def read_config_file(path: str | Path) -> dict:
    """The mapping a config file holds, as written (not validated)."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"config file {path}: {exc}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"config file {path}: expected a mapping at the top level")
    return raw


def load_config(path: str | Path) -> dict:
    """Read and validate a campaign config file."""
    return validate(read_config_file(path))


def campaign_file(configfiles, overrides=None) -> Path:
    """The one config file a workflow runs: the file given, else the default campaign's.

    ``configfiles`` and ``overrides`` are what Snakemake was given (``--configfile``,
    ``--config``). Several files, or overrides on the command line, would make a campaign
    that no file holds and the tools cannot read: both are refused.
    """
    files = [Path(f) for f in configfiles or ()]
    if overrides:
        raise ConfigError(
            f"--config {' '.join(f'{k}=...' for k in overrides)}: command-line overrides are not "
            "read by the campaign tools; write them into the campaign file"
        )
    if len(files) > 1:
        raise ConfigError(f"--configfile {' '.join(map(str, files))}: a campaign is one config file")
    return files[0] if files else DEFAULT_CONFIG_PATH


def config_hash(config: dict) -> str:
    """SHA-256 of the validated config in canonical JSON (provenance)."""
    return hashlib.sha256(canonical_json(config).encode()).hexdigest()


def canonical_json(config: dict) -> str:
    """The config as key-sorted JSON: what :func:`config_hash` hashes and datasets carry."""
    return json.dumps(config, sort_keys=True)
