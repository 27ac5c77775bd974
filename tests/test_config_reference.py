"""docs/config.md, the config reference, against the config schema it is rendered from."""

from __future__ import annotations

import math

import pytest
import yaml

from analysis.campaign import config as config_module
from workflows import config_reference

# A schema small enough to write its reference by hand: a nested object with a local $ref,
# an enum, a default, a bounded number, an array of objects and oneOf alternatives.
TINY_SCHEMA = {
    "$defs": {"positive": {"type": "number", "exclusiveMinimum": 0}},
    "description": "A tiny campaign.",
    "type": "object",
    "required": ["wheel"],
    "properties": {
        "wheel": {
            "type": "object",
            "required": ["diameter"],
            "description": "the wheel",
            "properties": {
                "diameter": {"$ref": "#/$defs/positive", "description": "rim diameter, m"},
                "mode": {"enum": ["fixed", "treadmill"], "default": "fixed", "description": "bed mode"},
                "drive": {
                    "type": "object",
                    "default": {"turns": 4.0},
                    "description": "how long",
                    "properties": {
                        "turns": {"type": "number", "minimum": 0, "maximum": 10, "description": "revolutions"}
                    },
                },
            },
        },
        "sets": {
            "type": "array",
            "minItems": 2,
            "description": "the sets",
            "items": {
                "type": "object",
                "properties": {
                    "r": {"$ref": "#/$defs/positive", "default": 1, "description": "length scalar"}
                },
            },
        },
        "seeds": {
            "description": "a count or a list",
            "default": 1,
            "oneOf": [{"type": "integer", "minimum": 1}, {"type": "array", "items": {"type": "integer"}}],
        },
        "outline": {
            "description": "the rim",
            "oneOf": [
                {"type": "object", "properties": {"type": {"const": "smooth", "description": "plain"}}},
                {
                    "type": "object",
                    "properties": {
                        "type": {"const": "grousers", "description": "with plates"},
                        "height": {"$ref": "#/$defs/positive", "description": "plate height, m"},
                    },
                },
            ],
        },
    },
}

TINY_ROWS = [
    "## wheel",
    "| `wheel` | object | required | the wheel |",
    "| `wheel.diameter` | number > 0 | required | rim diameter, m |",
    "| `wheel.mode` | one of `fixed`, `treadmill` | `fixed` | bed mode |",
    "| `wheel.drive` | object | `{turns: 4.0}` | how long |",
    "| `wheel.drive.turns` | number in [0, 10] | optional | revolutions |",
    "## sets",
    "| `sets` | array of object, at least 2 items | optional | the sets |",
    "| `sets[].r` | number > 0 | `1` | length scalar |",
    "## seeds",
    "| `seeds` | one of: integer >= 1; array of integer | `1` | a count or a list |",
    "## outline",
    "| `outline` | one of: object with type `smooth`; object with type `grousers` | optional | the rim |",
    "| `outline.type` | `smooth` | optional | plain |",
    "| `outline.type` | `grousers` | optional | with plates |",
    "| `outline.height` | number > 0 | optional | *With type `grousers`:* plate height, m |",
]


def test_docs_config_md_is_what_the_schema_renders():
    expected = config_reference.reference_text()
    output = config_reference.OUTPUT
    current = output.read_text() if output.exists() else ""
    assert current == expected, (
        f"docs/config.md is stale against {config_reference.SCHEMA_FILE}: "
        f"regenerate it with `{config_reference.COMMAND}`"
    )


def _undescribed(node, path: str = "") -> list[str]:
    """Every key under ``properties`` anywhere in ``node`` that has no description, by dotted path.

    Walked on the schema as written (references not followed), so every definition a
    reference reaches is checked where it is written; ``if`` conditions are not keys.
    """
    if isinstance(node, list):
        return [key for item in node for key in _undescribed(item, path)]
    if not isinstance(node, dict):
        return []
    missing = []
    for keyword, value in node.items():
        if keyword == "properties":
            for name, sub in value.items():
                key = f"{path}.{name}" if path else name
                if not (isinstance(sub, dict) and str(sub.get("description", "")).strip()):
                    missing.append(key)
                missing += _undescribed(sub, key)
        elif keyword == "items":
            missing += _undescribed(value, f"{path}[]")
        elif keyword == "$defs":
            missing += [key for name, sub in value.items() for key in _undescribed(sub, f"$defs.{name}")]
        elif keyword != "if" and isinstance(value, dict | list):
            missing += _undescribed(value, path)
    return missing


def test_every_key_of_the_schema_has_a_description():
    missing = _undescribed(config_module.load_schema())
    assert not missing, f"config schema keys without a description: {', '.join(missing)}"


def test_every_rendered_key_has_a_meaning():
    blank = [
        prop.path
        for prop in config_reference.iter_properties(config_module.load_schema())
        if not str(prop.schema.get("description", "")).strip()
    ]
    assert not blank, f"config reference rows without a meaning: {', '.join(blank)}"


def test_a_tiny_schema_renders_the_expected_rows():
    text = config_reference.render(TINY_SCHEMA)
    lines = text.splitlines()
    assert lines[0] == "# Campaign config reference"
    assert "A tiny campaign." in lines
    rows = [line for line in lines if line.startswith(("## ", "| `"))]
    assert rows == TINY_ROWS
    assert config_reference.render(TINY_SCHEMA) == text  # deterministic


@pytest.mark.parametrize(
    "value", [7.3e7, 1.8e9, 1.0e-4, 0.00375, 45.0, 3150, "BP-1", "1", "yes", ["png", "pdf"]]
)
def test_inline_defaults_read_back_as_the_same_value(value):
    text = config_reference.inline(value)
    assert yaml.safe_load(text) == value, text
    if isinstance(value, float) and not 1e-3 <= abs(value) < 1e5:
        assert "e" in text and math.isclose(float(text), value)


def test_check_names_the_stale_file_and_the_command(tmp_path, monkeypatch, capsys):
    output = tmp_path / "config.md"
    monkeypatch.setattr(config_reference, "OUTPUT", output)
    output.write_text("stale\n")
    assert config_reference.main(["--check"]) == 1
    assert config_reference.COMMAND in capsys.readouterr().err
    assert config_reference.main([]) == 0
    assert output.read_text() == config_reference.reference_text()
    assert config_reference.main(["--check"]) == 0
