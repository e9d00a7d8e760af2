"""Study definitions: a base scenario and what varies across runs (TOML, validated by pydantic).

.. code-block:: toml

    [study]
    name = "my-study"
    base = "paper-helix"          # built-in scenario or a TOML file (relative to this file)
    runs = 100
    seed = 2024                   # master seed: every draw of every run derives from it

    [overrides]                   # fixed changes to the base scenario (dotted keys)
    "disturbances.current.speed" = 0.05

    [[vary]]
    param = "vehicle.mass_scale"  # any numeric scenario key; ".N" picks a list element
    dist = "uniform"              # normal | uniform | log-uniform | list | sobol | lhs
    low = 0.5
    high = 1.5

``mode = "scale"`` multiplies the base value (element-wise for vectors) instead of setting it.
``sobol`` and ``lhs`` draw all such parameters jointly as one scrambled quasi-random design over
their [low, high] boxes.
"""

from __future__ import annotations

import math
import typing
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..edges import PathName, builtin_names, parse_number, read_named, referred_path
from ..errors import ScenarioError
from ..scenarios.build import Scenario
from ..scenarios.loader import builtin_scenarios, format_validation_error
from ..scenarios.numbers import Num

__all__ = ["StudySpec", "VarySpec", "check_param", "load_study", "study_from_dict"]

DISTRIBUTIONS = ("normal", "uniform", "log-uniform", "list", "sobol", "lhs")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class VarySpec(_Model):
    """One varied parameter (``[[vary]]``)."""

    param: str = Field(description="dotted scenario key, e.g. vehicle.mass_scale or initial.eta.5")
    dist: Literal["normal", "uniform", "log-uniform", "list", "sobol", "lhs"] = Field(
        description="distribution of the drawn value: normal (mean, std), uniform, log-uniform "
        "(low > 0), sobol or lhs (joint quasi-random design) on [low, high], or list (values)"
    )
    low: Num | None = Field(
        None,
        description="lower end of the range (uniform, log-uniform, sobol, lhs: required, "
        "finite, < high); for normal an optional clip bound",
    )
    high: Num | None = Field(
        None,
        description="upper end of the range (uniform, log-uniform, sobol, lhs: required, "
        "finite, > low); for normal an optional clip bound",
    )
    mean: Num | None = Field(None, description="normal: the mean (required, finite)")
    std: Num | None = Field(
        None, description="normal: the standard deviation (required, finite, >= 0)"
    )
    values: list[Any] | None = Field(None, description="for dist = 'list'")
    cycle: bool = Field(True, description="list: run i takes values[i % n] (else random)")
    mode: Literal["set", "scale"] = Field("set", description="set the value or scale the base")

    @model_validator(mode="after")
    def _bounds(self) -> VarySpec:
        d = self.dist
        if d in ("uniform", "log-uniform", "sobol", "lhs"):
            if self.low is None or self.high is None:
                raise ValueError(f"{d} needs low and high")
            if not (math.isfinite(self.low) and math.isfinite(self.high)):
                raise ValueError("low and high must be finite")
            if not self.low < self.high:
                raise ValueError(f"need low < high, got low = {self.low}, high = {self.high}")
            if d == "log-uniform" and self.low <= 0:
                raise ValueError(f"log-uniform needs low > 0, got {self.low}")
        elif d == "normal":
            if self.mean is None or self.std is None:
                raise ValueError("normal needs mean and std")
            if not (math.isfinite(self.mean) and math.isfinite(self.std) and self.std >= 0):
                raise ValueError(f"normal needs a finite mean and std >= 0, got std = {self.std}")
            if self.low is not None and self.high is not None and not self.low < self.high:
                raise ValueError("clip bounds need low < high")
        elif d == "list":
            if not self.values:
                raise ValueError("list needs a non-empty values array")
            object.__setattr__(self, "values", _list_values(self.values))
        return self


def _list_values(values: list[Any]) -> list[Any]:
    # arithmetic text ("pi/4") is the number it names, as anywhere in a scenario (an infinite
    # one too: inf is a value some keys take, the scenario's checks judge each run); a list is
    # all numbers or all other values, so the study's table holds one type per column
    out: list[Any] = []
    for v in values:
        if isinstance(v, str):
            try:
                v = parse_number(v)
            except ValueError:
                pass
        out.append(v)
    numbers = [isinstance(v, int | float) and not isinstance(v, bool) for v in out]
    if any(numbers) and not all(numbers):
        raise ValueError(
            "values: give all numbers or all names, not both (got "
            f"{', '.join(repr(v) for v in out[:4])}{', ...' if len(out) > 4 else ''})"
        )
    return out


class StudyHeader(_Model):
    """``[study]``."""

    name: PathName = "study"
    description: str = ""
    base: str = Field(description="built-in scenario name or TOML file")
    runs: int = Field(ge=1, le=1_000_000)
    seed: int = Field(0, ge=0, description="master seed (numpy SeedSequence)")
    chunk: int = Field(8, ge=1, le=10_000, description="runs per task (one compiled batch)")
    series_every: float = Field(
        0.1,
        ge=1e-4,
        le=1e6,
        allow_inf_nan=False,
        description="sampling of the saved e_p(t) series (s)",
    )
    trajectories: bool = Field(False, description="also save decimated trajectories (NetCDF)")
    mcap: bool = Field(
        False,
        description="also save each run's decimated trajectory as MCAP (ROS 2 message encoding, "
        "opens in Foxglove and ros2 bag; needs pip install 'vfoadr[robot]')",
    )


class StudySpec(_Model):
    """A complete study file."""

    study: StudyHeader = Field(description="the [study] table: name, base scenario, runs, seed")
    overrides: dict[str, Any] = Field(
        default_factory=dict,
        description="fixed changes to the base scenario, dotted key -> value, applied to every run",
    )
    vary: list[VarySpec] = Field(
        default_factory=list, description="the varied parameters, one [[vary]] table each"
    )


def _unwrap(tp: Any) -> Any:
    args = [a for a in typing.get_args(tp) if a is not type(None)]
    origin = typing.get_origin(tp)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)) and args:
        models = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
        return models[0] if models else args[0]
    return tp


def check_param(param: str) -> None:
    """Raise :class:`ScenarioError` unless ``param`` names a numeric scenario key.

    Parameters
    ----------
    param : str
        Dotted key; a trailing integer selects an element of a list-valued key.
    """
    parts = param.split(".")
    model: Any = Scenario
    for i, part in enumerate(parts):
        if isinstance(model, type) and issubclass(model, BaseModel):
            fields = model.model_fields
            if part not in fields:
                raise ScenarioError(
                    f"vary.param {param!r}: unknown parameter {part!r}; allowed here: "
                    f"{', '.join(sorted(fields))}"
                )
            model = _unwrap(fields[part].annotation)
        elif part.isdigit() and i == len(parts) - 1:
            return
        else:
            raise ScenarioError(f"vary.param {param!r}: {'.'.join(parts[:i])} has no field {part}")
    if isinstance(model, type) and issubclass(model, BaseModel):
        raise ScenarioError(f"vary.param {param!r} is a table, not a number")


def study_from_dict(
    data: dict[str, Any], *, source: str = "study", folder: Path | None = None
) -> StudySpec:
    """Validate a study given as a dict.

    Parameters
    ----------
    data : dict
        The study's tables (``study``, optionally ``overrides`` and ``vary``), as parsed from
        TOML.
    source : str
        For messages.
    folder : Path, optional
        Folder of the study file: a ``base`` that is not a built-in scenario is then a file
        in that folder (:func:`vfoadr.edges.referred_path`).

    Returns
    -------
    StudySpec
        The validated study; with ``folder``, a ``base`` file is made absolute.

    Raises
    ------
    ScenarioError
        For an invalid table or value, a varied or indexed key that is not a numeric
        scenario key, or a ``base`` file outside the rule of :func:`vfoadr.edges.referred_path`.
    """
    try:
        spec = StudySpec.model_validate(data)
    except ValidationError as exc:
        hint = "examples/small-study.toml and docs/guide/studies.md show the study keys"
        raise ScenarioError(f"{source}:\n{format_validation_error(exc, hint=hint)}") from None
    for v in spec.vary:
        check_param(v.param)
    for key in spec.overrides:
        check_param(key) if key.split(".")[-1].isdigit() else None
    if folder is not None and spec.study.base not in builtin_scenarios():
        base = referred_path(spec.study.base, folder, f"{source}: study.base", "study file")
        # absolute: the plan, the output folder's study.json and resume read it from anywhere
        header = spec.study.model_copy(update={"base": str(base.resolve())})
        spec = spec.model_copy(update={"study": header})
    return spec


def load_study(spec: str | Path) -> StudySpec:
    """Load a built-in study by name or a TOML file.

    Parameters
    ----------
    spec : str or Path
        The name of a built-in study (a name is never read as a path into the package), else
        the path of a TOML study file.

    Returns
    -------
    StudySpec
        The validated study.

    Raises
    ------
    ScenarioError
        When ``spec`` is neither a built-in study nor a readable file, or the file is not a
        valid study.
    """
    got = read_named(spec, "study", "study file")
    assert got is not None  # only a document that refers to a scenario may be None
    return study_from_dict(got.data, source=got.source, folder=got.folder)


def builtin_studies() -> tuple[str, ...]:
    """Names of the built-in studies."""
    return builtin_names("study")
