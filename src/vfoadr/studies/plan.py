"""Planning a study: every run's drawn inputs and seed, derived from one master seed.

``numpy.random.SeedSequence(master).spawn(runs + 1)`` gives one child per run (its generator
draws that run's independent parameters and seeds its noise and Gauss-Markov current) and one
for the joint quasi-random (Sobol / LHS) design. A run's draws therefore depend only on the
master seed and its index: the plan is the same whatever executes it.

Two fingerprints identify a plan. :attr:`StudyPlan.fingerprint` hashes the definition (the spec
and the resolved base scenario): it names the study in its folder. :attr:`StudyPlan.draws`
hashes what that definition drew (every run's index, seed, inputs and overrides, floats written
with 12 significant digits so the last bits of a platform's ``exp`` do not count): a resume
recomputes the plan and compares it, so another numpy, scipy or vfoadr that draws differently
from the same definition is refused instead of mixing two plans in one folder.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..scenarios.loader import load_scenario, scenario_from_dict
from .spec import StudySpec, VarySpec

__all__ = ["RunPlan", "StudyPlan", "canonical", "draws_fingerprint", "json_dump", "plan_study"]


@dataclass(frozen=True)
class RunPlan:
    """One planned run.

    Attributes
    ----------
    index : int
        The run's position in the study, from 0.
    seed : int
        The run's own seed (noise stream, Gauss-Markov current), from the master seed.
    inputs : dict
        The drawn value of each varied parameter (after ``mode = "scale"``).
    overrides : dict
        Dotted keys applied to the base scenario for this run.
    """

    index: int
    seed: int
    inputs: dict[str, Any]
    overrides: dict[str, Any]


@dataclass(frozen=True)
class StudyPlan:
    """All runs of a study and the base scenario they modify.

    Attributes
    ----------
    spec : StudySpec
        The study definition.
    base : dict
        The base scenario's tables (resolved, so a resume does not need the original file).
    runs : tuple of RunPlan
        Every run, in index order.
    fingerprint : str
        Hash of the spec and the base: identifies the study in its output folder.
    draws : str
        Hash of the drawn runs (:func:`draws_fingerprint`): checked on resume.
    """

    spec: StudySpec
    base: dict[str, Any]
    runs: tuple[RunPlan, ...]
    fingerprint: str
    draws: str = ""


def _restore_nonfinite(as_json: Any, as_python: Any) -> Any:
    if isinstance(as_python, float) and not math.isfinite(as_python) and as_json is None:
        return as_python
    if isinstance(as_json, dict) and isinstance(as_python, dict):
        return {k: _restore_nonfinite(v, as_python.get(k)) for k, v in as_json.items()}
    if isinstance(as_json, list) and isinstance(as_python, list | tuple):
        if len(as_json) == len(as_python):
            return [_restore_nonfinite(a, b) for a, b in zip(as_json, as_python, strict=True)]
    return as_json


def json_dump(model: Any) -> dict[str, Any]:
    """``model.model_dump(mode="json")``, but inf, -inf and nan kept (pydantic writes None).

    Parameters
    ----------
    model : pydantic.BaseModel
        A validated model (a scenario, a study).

    Returns
    -------
    dict
        The model's fields as JSON-compatible data, except that non-finite floats are kept as
        Python floats.
    """
    out: dict[str, Any] = _restore_nonfinite(model.model_dump(mode="json"), model.model_dump())
    return out


def canonical(value: Any) -> str:
    """A value as canonical text: floats to 12 significant digits, dict keys sorted.

    Parameters
    ----------
    value : object
        Numbers, strings, lists, dicts (JSON-like data).

    Returns
    -------
    str
        Equal for equal data: floats formatted with ``.12g``, lists and tuples alike as
        ``[...]``, dicts as ``{...}`` with sorted keys, anything else by ``repr``.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return format(value, ".12g")  # inf, -inf and nan included
    if isinstance(value, list | tuple):
        return "[" + ",".join(canonical(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(f"{k!r}:{canonical(value[k])}" for k in sorted(value)) + "}"
    return repr(value)


def draws_fingerprint(runs: tuple[RunPlan, ...] | list[RunPlan]) -> str:
    """Hash of every run's index, seed, inputs and overrides (see the module docstring).

    Parameters
    ----------
    runs : sequence of RunPlan
        The planned runs, in index order (the order counts).

    Returns
    -------
    str
        16 hex digits of a sha256.
    """
    h = hashlib.sha256()
    for r in runs:
        h.update(f"{r.index}|{r.seed}|{canonical(r.inputs)}|{canonical(r.overrides)}\n".encode())
    return h.hexdigest()[:16]


def _get(data: dict[str, Any], dotted: str) -> Any:
    node: Any = data
    for part in dotted.split("."):
        if isinstance(node, list) and part.isdigit():
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    return node


def _scaled(base_value: Any, factor: float, param: str) -> Any:
    if isinstance(base_value, list):
        return [float(v) * factor for v in base_value]
    if isinstance(base_value, int | float) and not isinstance(base_value, bool):
        return float(base_value) * factor
    raise ScenarioError(
        f"vary.param {param!r}: mode = 'scale' needs a numeric base value, got {base_value!r}"
    )


def _draw(v: VarySpec, rng: np.random.Generator, index: int) -> Any:
    # VarySpec's validator guarantees the bounds / moments each distribution needs.
    if v.dist == "uniform":
        assert v.low is not None and v.high is not None
        return float(rng.uniform(v.low, v.high))
    if v.dist == "log-uniform":
        assert v.low is not None and v.high is not None
        return float(math.exp(rng.uniform(math.log(v.low), math.log(v.high))))
    if v.dist == "normal":
        assert v.mean is not None and v.std is not None
        x = float(rng.normal(v.mean, v.std))
        if v.low is not None:
            x = max(x, v.low)
        if v.high is not None:
            x = min(x, v.high)
        return x
    if v.dist == "list":
        vals = v.values or []
        return vals[index % len(vals)] if v.cycle else vals[int(rng.integers(len(vals)))]
    raise AssertionError(v.dist)


def _fingerprint(spec: StudySpec, base: dict[str, Any]) -> str:
    blob = json.dumps(
        {"spec": spec.model_dump(mode="json"), "base": base}, sort_keys=True, default=str
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def plan_study(spec: StudySpec, base: dict[str, Any] | None = None) -> StudyPlan:
    """Draw every run of a study.

    Parameters
    ----------
    spec : StudySpec
        The study definition: runs, master seed, overrides and varied parameters.
    base : dict, optional
        Base scenario tables; by default loaded from ``spec.study.base``.

    Returns
    -------
    StudyPlan
        Every run's seed, drawn inputs and overrides, with the two fingerprints.

    Raises
    ------
    ScenarioError
        If the base scenario with the fixed overrides is invalid, both ``sobol`` and ``lhs``
        are used, ``mode = "scale"`` meets a base value that is not numeric, or a list index
        is out of range.
    """
    if base is None:
        base = json_dump(load_scenario(spec.study.base))
    base = copy.deepcopy(base)
    effective = scenario_from_dict(base, spec.overrides, source="study base + overrides")
    eff = effective.model_dump(mode="json")
    n = spec.study.runs
    children = np.random.SeedSequence(spec.study.seed).spawn(n + 1)
    joint = [v for v in spec.vary if v.dist in ("sobol", "lhs")]
    design = None
    if joint:
        from scipy.stats import qmc

        kinds = {v.dist for v in joint}
        if len(kinds) > 1:
            raise ScenarioError("vary: use either sobol or lhs for the joint design, not both")
        qrng = np.random.default_rng(children[n])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Sobol balance warning for non-powers of 2
            sampler = (
                qmc.Sobol(len(joint), scramble=True, seed=qrng)
                if "sobol" in kinds
                else qmc.LatinHypercube(len(joint), seed=qrng)
            )
            unit = sampler.random(n)
        lows = np.array([v.low for v in joint], dtype=float)
        highs = np.array([v.high for v in joint], dtype=float)
        design = qmc.scale(unit, lows, highs)
    has_noise = _get(eff, "disturbances.noise") is not None
    gm_current = _get(eff, "disturbances.current.type") == "gauss-markov"
    has_sensors = _get(eff, "sensors") is not None
    runs = []
    for i in range(n):
        rng = np.random.default_rng(children[i])
        seed = int(children[i].generate_state(1, dtype=np.uint32)[0])
        inputs: dict[str, Any] = {}
        ji = 0
        for v in spec.vary:
            if v.dist in ("sobol", "lhs"):
                x: Any = float(design[i, ji])  # type: ignore[index]
                ji += 1
            else:
                x = _draw(v, rng, i)
            if v.mode == "scale":
                x = _scaled(_get(eff, v.param), float(x), v.param)
            inputs[v.param] = x
        overrides = dict(spec.overrides)
        overrides.update(_expand(inputs, eff))
        # each run its own noise streams, except where the study varies or sets a seed itself:
        # what a user asks for is never replaced
        mine = set(overrides)
        for key, wanted in (
            ("disturbances.noise.seed", has_noise),
            ("disturbances.current.seed", gm_current),
            ("sensors.seed", has_sensors),
        ):
            if wanted and key not in mine:
                overrides[key] = seed
        runs.append(RunPlan(i, seed, inputs, overrides))
    drawn = tuple(runs)
    return StudyPlan(spec, base, drawn, _fingerprint(spec, base), draws_fingerprint(drawn))


def _expand(inputs: dict[str, Any], eff: dict[str, Any]) -> dict[str, Any]:
    # "initial.eta.5" = v becomes the whole list with element 5 replaced
    out: dict[str, Any] = {}
    lists: dict[str, list[Any]] = {}
    for key, val in inputs.items():
        head, _, last = key.rpartition(".")
        if last.isdigit():
            cur = lists.setdefault(head, list(_get(eff, head) or []))
            idx = int(last)
            if idx >= len(cur):
                raise ScenarioError(
                    f"vary.param {key!r}: index {idx} out of range (length {len(cur)})"
                )
            cur[idx] = val
        else:
            out[key] = val
    out.update(lists)
    return out
