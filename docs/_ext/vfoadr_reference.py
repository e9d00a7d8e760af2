"""Generate the CLI and scenario-file reference pages at build time.

The CLI page is the help of every ``vfoadr`` command, taken from the argparse parsers the console
script itself builds; the scenario-file page is the JSON schema the loader validates against,
table by table (key, type, default, allowed values, meaning with its unit). Nothing is copied by
hand, so the pages cannot drift from the code.
"""

from __future__ import annotations

import argparse
import json
import os
import re
from pathlib import Path
from typing import Any

GENERATED = ("reference/cli.md", "reference/scenario-file.md")


def _subcommands(parser: argparse.ArgumentParser) -> list[tuple[str, argparse.ArgumentParser]]:
    out = []
    for action in parser._actions:  # argparse keeps its sub-parsers here only
        if isinstance(action, argparse._SubParsersAction):
            out.extend(action.choices.items())
    return out


def cli_markdown() -> str:
    """The reference of every ``vfoadr`` command, from the parsers."""
    from vfoadr.cli import _parser

    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal: fix it for the page
    root = _parser()
    lines = [
        "# Command-line reference",
        "",
        "Generated from the parsers of the `vfoadr` console script at build time "
        "(`vfoadr <command> --help` prints the same).",
        "",
        "```text",
        root.format_help().rstrip(),
        "```",
        "",
    ]

    def walk(prefix: str, parser: argparse.ArgumentParser, depth: int) -> None:
        for name, sub in _subcommands(parser):
            full = f"{prefix} {name}"
            lines.extend([f"{'#' * depth} `{full}`", "", "```text", sub.format_help().rstrip()])
            lines.extend(["```", ""])
            walk(full, sub, min(depth + 1, 4))

    walk("vfoadr", root, 2)
    return "\n".join(lines) + "\n"


def _resolve(node: dict[str, Any], defs: dict[str, Any]) -> dict[str, Any]:
    ref = node.get("$ref")
    return defs[ref.rsplit("/", 1)[-1]] if ref else node


def _refs(node: dict[str, Any]) -> list[tuple[str, bool]]:
    """The definitions a property refers to (name, whether as an array of tables)."""
    if "$ref" in node:
        return [(node["$ref"].rsplit("/", 1)[-1], False)]
    out: list[tuple[str, bool]] = []
    for alt in node.get("anyOf", []):
        out += _refs(alt)
    if node.get("type") == "array":
        out += [(name, True) for name, _ in _refs(node.get("items", {}))]
    return out


def _tables(schema: dict[str, Any]) -> dict[str, str]:
    """Each definition's table names in a file (``[controller]``, ``[[path.waypoints]]``; a
    definition used by several keys lists them all), in the order a reader meets them."""
    defs = schema.get("$defs", {})
    names: dict[str, list[str]] = {}
    queue: list[tuple[str, dict[str, Any]]] = [("", schema)]
    while queue:
        prefix, node = queue.pop(0)
        for key, prop in node.get("properties", {}).items():
            for name, many in _refs(prop):
                dotted = f"{prefix}.{key}" if prefix else key
                first = name not in names
                names.setdefault(name, []).append(f"[[{dotted}]]" if many else f"[{dotted}]")
                if first:
                    queue.append((dotted, defs[name]))
    for name in defs:  # a definition reached only through another schema form
        names.setdefault(name, [name])
    return {name: ", ".join(paths) for name, paths in names.items()}


def _label(name: str) -> str:
    return "scenario-" + name.lower()


def _type_of(node: dict[str, Any], tables: dict[str, str]) -> tuple[str, str]:
    """A short type and the allowed range of one schema node."""
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        return f"table {{ref}}`{tables[name].split(', ')[0]} <{_label(name)}>`", ""
    if "anyOf" in node:
        kinds, ranges = [], []
        for alt in node["anyOf"]:
            if alt.get("type") == "string" and "expression" in alt.get("description", ""):
                continue  # every number may be written as a constant expression
            if alt.get("type") == "null":
                kinds.append("omitted: off")
                continue
            k, r = _type_of(alt, tables)
            kinds.append(k)
            if r:
                ranges.append(r)
        return " or ".join(dict.fromkeys(kinds)), "; ".join(dict.fromkeys(ranges))
    kind = node.get("type", "any")
    if "enum" in node:
        return "string", "one of " + ", ".join(f"`{v}`" for v in node["enum"])
    if "const" in node:
        return "string", f"`{node['const']}`"
    if kind == "array":
        item_kind, item_range = _type_of(node.get("items", {}), tables)
        n_min, n_max = node.get("minItems"), node.get("maxItems")
        size = f"{n_min}" if n_min == n_max and n_min is not None else "n"
        return f"array of {size} × {item_kind}", item_range
    bounds = []
    for key, sym in (
        ("exclusiveMinimum", ">"),
        ("minimum", "≥"),
        ("exclusiveMaximum", "<"),
        ("maximum", "≤"),
    ):
        if key in node:
            bounds.append(f"{sym} {node[key]:g}")
    if kind == "string" and "pattern" in node:
        bounds.append(f"matches `{node['pattern']}`")
    return kind, ", ".join(bounds)


def _plain(text: str) -> str:
    """One line of Markdown from a docstring's reST: roles and double backticks as code."""
    text = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", str(text)).replace("``", "`")
    return " ".join(text.split()).replace("|", "\\|")


def _properties_table(node: dict[str, Any], tables: dict[str, str]) -> list[str]:
    rows = ["| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
    required = set(node.get("required", []))
    for key, prop in node.get("properties", {}).items():
        kind, allowed = _type_of(prop, tables)
        if "default" in prop:
            default = f"`{json.dumps(prop['default'])}`"
        elif key in required:
            default = "required"
        else:
            default = "its table's defaults"
        rows.append(
            f"| `{key}` | {kind} | {_plain(default)} | {_plain(allowed)} | "
            f"{_plain(prop.get('description', ''))} |"
        )
    return rows


def scenario_markdown() -> str:
    """The reference of the scenario file, from the JSON schema."""
    from vfoadr.scenarios import scenario_json_schema

    schema = json.loads(scenario_json_schema())
    defs = schema.get("$defs", {})
    tables = _tables(schema)
    lines = [
        "# Scenario-file reference",
        "",
        "Generated from the JSON schema the loader validates every scenario file against "
        "(`vfoadr schema` prints it). Every number may also be written as a constant expression "
        "(numbers, `pi`, `e`, `+ - * / **`); units are in the meaning column. A key outside these "
        "tables is refused with one line naming it.",
        "",
        "## The top level",
        "",
        _plain(schema.get("description", "")),
        "",
        *_properties_table(schema, tables),
        "",
    ]
    for name, table in tables.items():
        node = defs[name]
        heading = ", ".join(f"`{t}`" for t in table.split(", "))
        lines.extend(
            [f"({_label(name)})=", f"## {heading}", "", _plain(node.get("description", ""))]
        )
        lines.append("")
        if node.get("properties"):
            lines.extend(_properties_table(node, tables))
        lines.append("")
    return "\n".join(lines) + "\n"


def write_generated(docs: Path) -> None:
    """Write the generated pages (only when their text changed, so rebuilds stay incremental)."""
    for rel, text in zip(GENERATED, (cli_markdown(), scenario_markdown()), strict=True):
        target = docs / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        if not target.exists() or target.read_text("utf-8") != text:
            target.write_text(text, "utf-8")


def _on_init(app: Any) -> None:
    write_generated(Path(app.srcdir))


def setup(app: Any) -> dict[str, Any]:
    app.connect("builder-inited", _on_init)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
