"""Loading scenarios from TOML files, built-in names or dicts, with one-line error messages."""

from __future__ import annotations

import copy
import json
import tomllib
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..errors import ScenarioError
from .schema import Scenario

__all__ = [
    "builtin_scenarios",
    "format_validation_error",
    "load_scenario",
    "scenario_from_dict",
    "scenario_json_schema",
]


def builtin_scenarios() -> tuple[str, ...]:
    """Names of the scenarios shipped with vfoadr.

    Returns
    -------
    tuple of str
    """
    folder = resources.files("vfoadr.scenarios") / "builtin"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))


def format_validation_error(exc: ValidationError) -> str:
    """One line per problem: ``field.path: message``.

    Parameters
    ----------
    exc : pydantic.ValidationError

    Returns
    -------
    str
    """
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"] if not str(p).startswith("function-"))
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; `vfoadr schema` lists the allowed keys)"
        elif err["type"] == "missing":
            msg = "required key is missing"
        msg = msg.removeprefix("Value error, ")
        lines.append(f"{loc or 'scenario'}: {msg}")
    return "\n".join(dict.fromkeys(lines))


def _set_dotted(data: dict[str, Any], key: str, value: Any) -> None:
    node = data
    parts = key.split(".")
    for p in parts[:-1]:
        if node.get(p) is None:  # an absent or null (defaulted) table
            node[p] = {}
        node = node[p]
        if not isinstance(node, dict):
            raise ScenarioError(f"{key}: {p} is not a table")
    node[parts[-1]] = value


def scenario_from_dict(
    data: Mapping[str, Any], overrides: Mapping[str, Any] | None = None, *, source: str = "scenario"
) -> Scenario:
    """Validate a scenario given as a dict (as read from TOML).

    Parameters
    ----------
    data : mapping
        The scenario tables.
    overrides : mapping, optional
        Dotted keys to set before validation (``{"simulation.h": 0.002}``).
    source : str
        Name of the origin, for messages.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        With one line per invalid field.
    """
    d = copy.deepcopy(dict(data))
    for k, v in (overrides or {}).items():
        _set_dotted(d, k, v)
    try:
        return Scenario.model_validate(d)
    except ValidationError as exc:
        raise ScenarioError(f"{source}:\n{format_validation_error(exc)}") from None


def load_scenario(spec: str | Path, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Load a built-in scenario by name or a TOML file by path.

    Parameters
    ----------
    spec : str or Path
        A built-in name (:func:`builtin_scenarios`) or a ``.toml`` file.
    overrides : mapping, optional
        Dotted keys to set (see :func:`scenario_from_dict`).

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        For an unknown name, an unreadable or malformed file, or invalid content.
    """
    name = str(spec)
    if name in builtin_scenarios():
        text = (resources.files("vfoadr.scenarios") / "builtin" / f"{name}.toml").read_text("utf-8")
        source = f"built-in scenario {name}"
    else:
        path = Path(name)
        if not path.is_file():
            raise ScenarioError(
                f"{name}: no such scenario file, and not a built-in "
                f"({', '.join(builtin_scenarios())})"
            )
        try:
            text = path.read_text("utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(f"{name}: cannot read: {exc}") from None
        source = name
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {exc}") from None
    return scenario_from_dict(data, overrides, source=source)


def scenario_json_schema() -> str:
    """The JSON schema of scenario files, as indented JSON text.

    Returns
    -------
    str
    """
    return json.dumps(Scenario.model_json_schema(), indent=2, ensure_ascii=False)


def parse_override(text: str) -> tuple[str, Any]:
    """Parse a ``key=value`` command-line override; the value is read as TOML when it can be.

    Parameters
    ----------
    text : str

    Returns
    -------
    (str, value)
    """
    if "=" not in text:
        raise ScenarioError(f"--set {text!r}: expected key=value, e.g. simulation.h=0.002")
    key, raw = text.split("=", 1)
    key = key.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """Parse several ``key=value`` overrides.

    Parameters
    ----------
    items : sequence of str

    Returns
    -------
    dict
    """
    return dict(parse_override(t) for t in items)
