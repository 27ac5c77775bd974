"""``python -m workflows.config_reference [--check]``: docs/config.md, the campaign and study configs.

Every key a campaign config can set, with its type, default and meaning, is rendered
from the config schema (``workflows/schemas/config.schema.yaml``), whose descriptions
are the one place the keys are explained: the reference cannot disagree with what
:mod:`analysis.campaign.config` validates. ``--check`` exits 1 when docs/config.md
differs from what the schema gives now, so a schema change cannot leave the reference
behind.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

from analysis.campaign import config as config_module

ROOT = Path(__file__).resolve().parents[1]
OUTPUT = ROOT / "docs" / "config.md"
SCHEMA_FILE = config_module.SCHEMA_PATH.relative_to(config_module.ROOT)
LOADER_FILE = Path(config_module.__file__).resolve().relative_to(ROOT)
COMMAND = "python -m workflows.config_reference"

# Plain words YAML would read as something other than a string.
_YAML_WORDS = {"true", "false", "yes", "no", "on", "off", "null", "y", "n"}
_BARE = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")


@dataclass(frozen=True)
class Property:
    """One settable key: its dotted path, its schema (references resolved) and how it is required.

    ``requirement`` is ``required``, a condition (``required when kind is `screw```) or
    empty; ``labels`` name the ``oneOf``/``anyOf`` alternatives it belongs to (empty
    when it belongs to every one, or to no alternative at all).
    """

    path: str
    schema: Mapping
    requirement: str = ""
    labels: tuple[str, ...] = ()


def resolve(node: Mapping, root: Mapping) -> dict:
    """``node`` with its local ``$ref`` chain merged in; the node's own keys win over the target's."""
    node = dict(node)
    seen: set[str] = set()
    while "$ref" in node:
        ref = node.pop("$ref")
        if not ref.startswith("#/") or ref in seen:
            raise ValueError(f"unsupported or circular $ref {ref!r}")
        seen.add(ref)
        target: object = root
        for part in ref[2:].split("/"):
            target = target[part.replace("~1", "/").replace("~0", "~")]  # JSON pointer escapes
        node = {**target, **node}
    return node


def inline(value: object) -> str:
    """``value`` as compact inline YAML that PyYAML reads back to the same value."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _number(value)
    if isinstance(value, str):
        bare = _BARE.fullmatch(value) and value.lower() not in _YAML_WORDS
        return value if bare else json.dumps(value, ensure_ascii=False)
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{inline(k)}: {inline(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(inline(v) for v in value) + "]"
    return json.dumps(value)


def _number(value: float) -> str:
    # Exponents in the YAML 1.1 form (a dot and a signed exponent: 7.3e+7), which PyYAML,
    # hence Snakemake, reads as a number rather than a string.
    if value == 0 or not math.isfinite(value) or 1e-3 <= abs(value) < 1e5:
        return repr(value)
    mantissa, exponent = f"{value:.15e}".split("e")
    mantissa = mantissa.rstrip("0")
    mantissa += "0" if mantissa.endswith(".") else ""
    return f"{mantissa}e{int(exponent):+d}"


def _code(text: str) -> str:
    return f"`{text}`"


def _range(node: Mapping) -> str:
    """The bounds of a number as an interval (``in (0, 1]``) or a one-sided bound (``> 0``)."""
    low = ("[", node["minimum"]) if "minimum" in node else ("(", node.get("exclusiveMinimum"))
    high = ("]", node["maximum"]) if "maximum" in node else (")", node.get("exclusiveMaximum"))
    if low[1] is not None and high[1] is not None:
        return f" in {low[0]}{inline(low[1])}, {inline(high[1])}{high[0]}"
    if low[1] is not None:
        return f" {'>=' if low[0] == '[' else '>'} {inline(low[1])}"
    if high[1] is not None:
        return f" {'<=' if high[0] == ']' else '<'} {inline(high[1])}"
    return ""


def _items(node: Mapping) -> str:
    low, high = node.get("minItems"), node.get("maxItems")
    if low is not None and low == high:
        count = f"exactly {low} items"
    elif low is not None and high is not None:
        count = f"{low} to {high} items"
    elif low is not None:
        count = f"at least {low} item{'s' if low != 1 else ''}"
    elif high is not None:
        count = f"at most {high} item{'s' if high != 1 else ''}"
    else:
        count = ""
    parts = [count] if count else []
    if node.get("uniqueItems"):
        parts.append("unique")
    return ", ".join(parts)


def type_text(node: Mapping, root: Mapping) -> str:
    """What a key takes: its type with its bounds, allowed values, pattern or alternatives."""
    if "const" in node:
        return _code(inline(node["const"]))
    if "enum" in node:
        return "one of " + ", ".join(_code(inline(v)) for v in node["enum"])
    alternatives = node.get("oneOf") or node.get("anyOf")
    if alternatives:
        return "one of: " + "; ".join(type_text(resolve(alt, root), root) for alt in alternatives)
    kind = node.get("type")
    if isinstance(kind, list):
        return " or ".join(kind)
    if kind == "array":
        text = "array"
        if "items" in node:
            item = type_text(resolve(node["items"], root), root)
            text += f" of ({item})" if ("," in item or ";" in item) else f" of {item}"
        count = _items(node)
        return f"{text}, {count}" if count else text
    if kind in ("number", "integer"):
        return kind + _range(node)
    if kind == "string":
        return f"string matching {_code(node['pattern'])}" if "pattern" in node else "string"
    if kind == "object":
        fixed = _constants(node, root)
        if fixed:
            return "object with " + " and ".join(fixed)
        if node.get("minProperties") == node.get("maxProperties") == 1:
            return "object of exactly one key"
        return "object"
    return kind or "any"


def _constants(node: Mapping, root: Mapping) -> list[str]:
    """The keys an object alternative fixes to a constant (``type `smooth```): what tells it apart."""
    return [
        f"{name} {_code(inline(sub['const']))}"
        for name, sub in ((n, resolve(s, root)) for n, s in node.get("properties", {}).items())
        if "const" in sub
    ]


def _conditions(node: Mapping, root: Mapping) -> dict[str, str]:
    """Keys required under an ``allOf`` ``if``/``then``/``else`` on constant values, with the condition."""
    out: dict[str, str] = {}
    for rule in node.get("allOf", []):
        if "if" not in rule:
            continue
        condition = " and ".join(
            f"{name} is {_code(inline(sub['const']))}"
            for name, sub in rule["if"].get("properties", {}).items()
            if "const" in sub
        )
        for branch, word in (("then", "when"), ("else", "unless")):
            for name in rule.get(branch, {}).get("required", []):
                out.setdefault(name, f"required {word} {condition}")
    return out


def iter_properties(schema: Mapping, root: Mapping | None = None, path: str = "") -> Iterator[Property]:
    """Every key ``schema`` lets a config set, depth first in the schema's order, by dotted path.

    Nested objects give ``a.b``, array items ``a[].b``; the keys of ``oneOf``/``anyOf``
    alternatives are listed once per distinct schema, labelled with the alternatives they
    belong to. ``root`` resolves ``$ref`` (default: ``schema`` itself).
    """
    root = schema if root is None else root
    node = resolve(schema, root)
    required = set(node.get("required", []))
    conditional = _conditions(node, root)
    for name, sub in node.get("properties", {}).items():
        child = resolve(sub, root)
        key = f"{path}.{name}" if path else name
        requirement = "required" if name in required else conditional.get(name, "")
        yield Property(key, child, requirement)
        yield from iter_properties(child, root, key)
    if isinstance(node.get("items"), Mapping):
        yield from iter_properties(node["items"], root, f"{path}[]")
    alternatives = node.get("oneOf") or node.get("anyOf") or []
    merged: dict[str, list] = {}  # one entry per distinct (path, schema, requirement)
    for i, alternative in enumerate(alternatives):
        resolved = resolve(alternative, root)
        label = " and ".join(_constants(resolved, root)) or f"alternative {i + 1}"
        for prop in iter_properties(resolved, root, path):
            identity = json.dumps([prop.path, prop.schema, prop.requirement], sort_keys=True, default=str)
            merged.setdefault(identity, [prop, []])[1].append(label)
    for prop, labels in merged.values():
        shared = len(labels) == len(alternatives)  # in every alternative: no label needed
        yield Property(prop.path, prop.schema, prop.requirement, () if shared else tuple(labels))


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _row(prop: Property, root: Mapping) -> str:
    node = prop.schema
    default = _code(inline(node["default"])) if "default" in node else prop.requirement or "optional"
    meaning = node.get("description", "")
    if prop.labels and "const" not in node:
        meaning = f"*With {' or '.join(prop.labels)}:* {meaning}"
    cells = (_code(prop.path), type_text(node, root), default, meaning)
    return "| " + " | ".join(_cell(c) for c in cells) + " |"


def render(schema: dict) -> str:
    """The Markdown reference of the config ``schema``: a section and table per top-level key."""
    lines = [
        "# Campaign config reference",
        "",
        f"<!-- Generated from {SCHEMA_FILE} by `{COMMAND}`; do not edit by hand. -->",
        "",
        f"A campaign config is one YAML file, validated against the JSON schema `{SCHEMA_FILE}` "
        f"by `{LOADER_FILE}` before anything runs: a key the schema does not list, or a value "
        "out of its type or range, stops the campaign with a message naming the key. A key left "
        "out takes the default below (a block left out takes its own default, whose keys then "
        "take theirs); *required* keys must be given whenever their enclosing block is, and "
        "*optional* keys without a default are not set unless given.",
        "",
        _cell(schema.get("description", "")),
        "",
        "A duration given as `{tau: t}` is in the law's dimensionless time t sqrt(g/l), l the "
        "law's length (a wheel's rim diameter, a screw's pitch) and g the set's gravity; as "
        "`{turns: n}`, in revolutions of the vehicle at the run's speed. Keys ending in `_tau` "
        "state their time unit in their meaning.",
    ]
    header = ["| key | type | default | meaning |", "| --- | --- | --- | --- |"]
    top_keys = set(resolve(schema, schema).get("properties", {}))
    for prop in iter_properties(schema):
        if prop.path in top_keys:
            lines += ["", f"## {prop.path}", "", *header]
        lines.append(_row(prop, schema))
    return "\n".join(lines) + "\n"


STUDY_SCHEMA_FILE = Path("workflows") / "schemas" / "study.schema.yaml"


def render_study(schema: dict) -> str:
    """The Markdown reference of the study config ``schema``: one table of its keys."""
    lines = [
        "",
        "# Study config reference",
        "",
        f"A study config (`make study STUDY=...`, `workflows/study.py`) is validated against "
        f"`{STUDY_SCHEMA_FILE}`, and each rung's campaign against the campaign schema above, before "
        "anything runs; a bad key stops it with a message naming the key (or the rung and the key).",
        "",
        "| key | type | default | meaning |",
        "| --- | --- | --- | --- |",
    ]
    lines += [_row(prop, schema) for prop in iter_properties(schema)]
    return "\n".join(lines) + "\n"


def reference_text() -> str:
    """docs/config.md as the schemas give it now: the campaign config's keys, then the study config's."""
    study = yaml.safe_load((ROOT / STUDY_SCHEMA_FILE).read_text())
    return render(config_module.load_schema()) + render_study(study)


def main(argv: list[str] | None = None) -> int:
    """Write docs/config.md, or with ``--check`` exit 1 when it is not what the schema gives."""
    parser = argparse.ArgumentParser(prog=COMMAND, description=__doc__.splitlines()[0])
    parser.add_argument(
        "--check", action="store_true", help="exit 1 if docs/config.md differs from the schema's rendering"
    )
    args = parser.parse_args(argv)
    text = reference_text()
    shown = OUTPUT.relative_to(ROOT) if OUTPUT.is_relative_to(ROOT) else OUTPUT
    if args.check:
        current = OUTPUT.read_text() if OUTPUT.exists() else None
        if current != text:
            print(
                f"{shown} is out of date with {SCHEMA_FILE}: run `{COMMAND}` to regenerate it",
                file=sys.stderr,
            )
            return 1
        print(f"{shown} is up to date")
        return 0
    Path(OUTPUT).write_text(text)
    print(f"wrote {shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
