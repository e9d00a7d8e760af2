"""One declaration per parameter: dataclass fields carrying their size, bounds, unit and meaning.

A parameter object of the core (for example :class:`~vfoadr.core.vfo_adr_params.ControllerParams`)
declares each field once with :func:`param`. From that declaration come:

- the checks of its value (:func:`check_value`), run by the dataclass itself and, field by field,
  by the scenario schema, so a bad value gets the same message from Python and from a file;
- its section of the compiled parameter row (:func:`row_fields`, :func:`pack_fields`);
- its entry in the TOML/JSON schema, with its description and unit (``vfoadr.scenarios``).

A field that holds a nested parameter object is declared with :func:`group` (optionally ``None``,
which the row records as a presence flag ``<NAME>_ON``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import MISSING, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError

__all__ = ["Param", "check_fields", "check_value", "group", "pack_fields", "param", "row_fields"]

_KEY = "vfoadr"


@dataclass(frozen=True)
class Param:
    """What a parameter field is: size, allowed values, unit and meaning.

    Attributes
    ----------
    size : int
        1 for a scalar, n for a vector (one value given for a vector is broadcast).
    gt, ge : float or None
        Exclusive / inclusive lower bound.
    choices : tuple of float or None
        The only allowed values.
    allow_inf : bool
        Whether +inf is allowed (a time that never comes).
    unit : str
    doc : str
        One line for the schema and the docs.
    row : bool
        Whether the value is a section of the compiled row.
    nested : type or None
        For a group: the parameter class it holds.
    optional : bool
        Whether the value may be None (off); the row then has a presence flag ``<NAME>_ON``.
    le, lt : float or None
        Inclusive / exclusive upper bound; without one a finite value must lie within
        ±:data:`MAX_MAGNITUDE`, which keeps the arithmetic of a run finite.
    """

    size: int = 1
    gt: float | None = None
    ge: float | None = None
    choices: tuple[float, ...] | None = None
    allow_inf: bool = False
    unit: str = ""
    doc: str = ""
    row: bool = True
    nested: type | None = None
    optional: bool = False
    le: float | None = None
    lt: float | None = None


def param(
    default: Any = MISSING,
    *,
    size: int = 1,
    gt: float | None = None,
    ge: float | None = None,
    choices: Sequence[float] | None = None,
    allow_inf: bool = False,
    optional: bool = False,
    unit: str = "",
    doc: str = "",
    row: bool = True,
    le: float | None = None,
    lt: float | None = None,
) -> Any:
    """A dataclass field declared as a parameter.

    Parameters
    ----------
    default : float or tuple
        Default value (a vector default is a tuple).
    size, gt, ge, choices, allow_inf, optional, unit, doc, row, le, lt
        See :class:`Param`.

    Returns
    -------
    dataclasses.Field
        A field with ``default`` whose metadata carries the :class:`Param` (read back by
        :func:`spec_of`).
    """
    meta = {
        _KEY: Param(
            size,
            gt,
            ge,
            None if choices is None else tuple(choices),
            allow_inf,
            unit,
            doc,
            row,
            optional=optional,
            le=le,
            lt=lt,
        )
    }
    return dataclasses.field(default=default, metadata=meta)


def group(cls: type, *, optional: bool = False, default_none: bool = False, doc: str = "") -> Any:
    """A dataclass field holding a nested parameter object of the class ``cls``.

    ``cls`` (the first argument, a type) is the nested parameter class; its defaults give the
    default object.

    Parameters
    ----------
    optional : bool
        Whether the field may be None (switched off).
    default_none : bool
        Whether the default is None (off) rather than ``cls()``.
    doc : str
        One line for the schema and the docs (:attr:`Param.doc`).

    Returns
    -------
    dataclasses.Field
        A field whose default is ``cls()`` (or None with ``default_none``) and whose metadata
        carries a :class:`Param` with ``nested=cls``.
    """
    meta = {_KEY: Param(doc=doc, nested=cls, optional=optional)}
    if default_none:
        return dataclasses.field(default=None, metadata=meta)
    return dataclasses.field(default_factory=cls, metadata=meta)


def spec_of(f: dataclasses.Field[Any]) -> Param | None:
    """The :class:`Param` of a field, or None for a field that is not a declared parameter."""
    p = f.metadata.get(_KEY)
    return p if isinstance(p, Param) else None


#: Largest magnitude of a declared parameter without its own upper bound: far beyond any
#: physical gain, speed, time or rate, and small enough that products of a few stay finite.
MAX_MAGNITUDE = 1e9


def _bounds_text(p: Param) -> str:
    parts = []
    if p.gt is not None:
        parts.append(f"> {p.gt:g}")
    if p.ge is not None:
        parts.append(f">= {p.ge:g}")
    if p.lt is not None:
        parts.append(f"< {p.lt:g}")
    if p.le is not None:
        parts.append(f"<= {p.le:g}")
    return " and ".join(parts)


def _in_bounds(v: float, p: Param) -> bool:
    if (p.gt is not None and not v > p.gt) or (p.ge is not None and not v >= p.ge):
        return False
    return (p.lt is None or v < p.lt) and (p.le is None or v <= p.le)


def check_value(name: str, value: Any, p: Param) -> float | tuple[float, ...] | None:
    """The validated value of one parameter: a float, or a tuple of ``p.size`` floats.

    Parameters
    ----------
    name : str
        Field name for the message.
    value : float or sequence
        The value given: a number, or for a vector ``p.size`` numbers (one is broadcast).
    p : Param
        The declaration the value is checked against.

    Returns
    -------
    float or tuple of float or None
        The value as a float, or a tuple of ``p.size`` floats for a vector; None for an
        optional parameter given as None.

    Raises
    ------
    ParameterError
        Naming the field (and the index of a vector entry), what was wrong and what is allowed.
    """
    if value is None and p.optional:
        return None
    what = "a finite number" if not p.allow_inf else "a number (inf allowed)"
    if p.size > 1:
        try:
            arr = np.array(value, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterError(
                name, f"must be {p.size} numbers (or one for all), got {value!r}"
            ) from None
        if arr.size == 1:
            arr = np.full(p.size, float(arr[0]))
        if arr.shape != (p.size,):
            raise ParameterError(name, f"must be {p.size} numbers (or one for all), got {arr.size}")
        vals = [float(v) for v in arr]
    else:
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise ParameterError(name, f"must be {what}, got {value!r}")
        vals = [float(value)]
    out = []
    for i, v in enumerate(vals):
        where = f"{name}[{i}]" if p.size > 1 else name
        ok_inf = p.allow_inf and v == math.inf
        if not (math.isfinite(v) or ok_inf):
            raise ParameterError(where, f"must be {what}, got {v!r}")
        if p.choices is not None and v not in p.choices:
            allowed = " or ".join(f"{c:g}" for c in p.choices)
            raise ParameterError(where, f"must be {allowed}, got {v!r}")
        if not _in_bounds(v, p):
            raise ParameterError(where, f"must be {_bounds_text(p)}, got {v!r}")
        if p.le is None and p.lt is None and math.isfinite(v) and abs(v) > MAX_MAGNITUDE:
            raise ParameterError(
                where, f"must lie within ±{MAX_MAGNITUDE:g} (keeps the run finite), got {v!r}"
            )
        out.append(v)
    return tuple(out) if p.size > 1 else out[0]


def check_fields(obj: Any) -> None:
    """Validate and normalise every declared field of a frozen parameter dataclass, in place.

    Vectors become read-only float arrays, scalars floats; nested groups are checked by their
    own class. Call it first in ``__post_init__``.

    Parameters
    ----------
    obj : dataclass instance
        A frozen parameter dataclass whose fields were declared with :func:`param` or
        :func:`group`.
    """
    for f in dataclasses.fields(obj):
        p = spec_of(f)
        if p is None:
            continue
        v = getattr(obj, f.name)
        if p.nested is not None:
            if v is None:
                if not p.optional:
                    raise ParameterError(f.name, f"must be a {p.nested.__name__}, got None")
                continue
            if not isinstance(v, p.nested):
                raise ParameterError(f.name, f"must be a {p.nested.__name__} or None, got {v!r}")
            continue
        checked = check_value(f.name, v, p)
        if checked is None:
            object.__setattr__(obj, f.name, None)
        elif p.size > 1:
            arr = np.array(checked, dtype=float)
            arr.setflags(write=False)
            object.__setattr__(obj, f.name, arr)
        else:
            object.__setattr__(obj, f.name, checked)


def row_fields(cls: type) -> list[tuple[str, int]]:
    """The row sections of a parameter class: ``NAME`` per field (size), groups flattened.

    ``cls`` (a dataclass type) is the parameter class. An optional group adds a presence flag
    ``<GROUP>_ON`` before its fields; fields declared with ``row=False`` are left out.

    Returns
    -------
    list of (str, int)
        Section name (the field name upper-cased) and size, in declaration order.
    """
    out: list[tuple[str, int]] = []
    for f in dataclasses.fields(cls):
        p = spec_of(f)
        if p is None or not p.row:
            continue
        if p.nested is not None:
            if p.optional:
                out.append((f"{f.name.upper()}_ON", 1))
            out.extend(row_fields(p.nested))
        else:
            if p.optional:
                out.append((f"{f.name.upper()}_ON", 1))
            out.append((f.name.upper(), p.size))
    return out


def pack_fields(obj: Any, layout: Any, row: NDArray[np.float64]) -> None:
    """Write the declared fields of ``obj`` into their sections of ``row``.

    A +inf value (a time that never comes) is stored as 1e300, which compares the same and keeps
    the row finite.

    Parameters
    ----------
    obj : dataclass instance
        A parameter object whose fields were declared with :func:`param` or :func:`group`.
    layout : Layout
        A layout that contains :func:`row_fields` of ``type(obj)``.
    row : ndarray
        The parameter row written in place (float64, at least ``layout.size`` long).
    """
    for f in dataclasses.fields(obj):
        p = spec_of(f)
        if p is None or not p.row:
            continue
        v = getattr(obj, f.name)
        if p.nested is not None:
            if p.optional:
                row[layout.slice(f"{f.name.upper()}_ON")] = 0.0 if v is None else 1.0
            if v is not None:
                pack_fields(v, layout, row)
            continue
        if p.optional:
            row[layout.slice(f"{f.name.upper()}_ON")] = 0.0 if v is None else 1.0
            if v is None:
                continue
        arr = np.asarray(v, dtype=float).reshape(-1)
        row[layout.slice(f.name.upper())] = np.where(arr == math.inf, 1e300, arr)
