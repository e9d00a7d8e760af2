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


def _type_of(node: dict[str, Any], defs: dict[str, Any]) -> tuple[str, str]:
    """A short type and the allowed range of one schema node."""
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        return f"table ([{_table_name(defs[name])}](#{name.lower()}))", ""
    if "anyOf" in node:
        kinds, ranges = [], []
        for alt in node["anyOf"]:
            if alt.get("type") == "string" and "expression" in alt.get("description", ""):
                continue  # every number may be written as a constant expression
            if alt.get("type") == "null":
                kinds.append("off (omitted)")
                continue
            k, r = _type_of(alt, defs)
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
        item_kind, item_range = _type_of(node.get("items", {}), defs)
        n_min, n_max = node.get("minItems"), node.get("maxItems")
        size = f"{n_min}" if n_min == n_max and n_min is not None else "n"
        return f"array of {size} {item_kind}", item_range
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


def _table_name(node: dict[str, Any]) -> str:
    doc = node.get("description", "")
    if doc.startswith("``[") and "]``" in doc:
        return doc[2 : doc.index("]``") + 1]
    return node.get("title", "")


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _properties_table(node: dict[str, Any], defs: dict[str, Any]) -> list[str]:
    rows = ["| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
    required = set(node.get("required", []))
    for key, prop in node.get("properties", {}).items():
        kind, allowed = _type_of(prop, defs)
        if "default" in prop:
            default = f"`{json.dumps(prop['default'])}`"
        elif key in required:
            default = "required"
        else:
            default = "—"
        rows.append(
            f"| `{key}` | {_cell(kind)} | {_cell(default)} | {_cell(allowed)} | "
            f"{_cell(prop.get('description', ''))} |"
        )
    return rows


def scenario_markdown() -> str:
    """The reference of the scenario file, from the JSON schema."""
    from vfoadr.scenarios import scenario_json_schema

    schema = json.loads(scenario_json_schema())
    defs = schema.get("$defs", {})
    lines = [
        "# Scenario-file reference",
        "",
        "Generated from the JSON schema the loader validates every scenario file against "
        "(`vfoadr schema` prints it). Every number may also be written as a constant expression "
        "(numbers, `pi`, `e`, `+ - * / **`); units are in the meaning column. A key outside these "
        "tables is refused with one line naming it.",
        "",
        "## Top level",
        "",
        _cell(schema.get("description", "")),
        "",
        *_properties_table(schema, defs),
        "",
    ]
    for name in sorted(defs):
        node = defs[name]
        lines.extend(
            [
                f"## {name}",
                "",
                _cell(node.get("description", "")).replace("``", "`"),
                "",
            ]
        )
        if node.get("properties"):
            lines.extend(_properties_table(node, defs))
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
