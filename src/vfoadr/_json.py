"""JSON helpers shared by the writers of run and study outputs."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["finite_or_none", "json_data"]


def json_data(o: Any, nonfinite: Callable[[float], Any]) -> Any:
    """A copy of ``o`` that standard JSON can hold.

    Numpy scalars and arrays become Python numbers and lists, dicts, lists and tuples are
    walked, and every non-finite float is replaced by ``nonfinite(value)``.

    Parameters
    ----------
    o : object
    nonfinite : callable
        What a NaN or an infinity becomes.

    Returns
    -------
    object
    """
    if isinstance(o, np.ndarray):
        o = o.tolist()
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return nonfinite(o)
    if isinstance(o, dict):
        return {k: json_data(v, nonfinite) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [json_data(v, nonfinite) for v in o]
    return o


def finite_or_none(o: Any) -> Any:
    """:func:`json_data` with NaN and inf as ``None`` (JSON has no NaN), for reports.

    Parameters
    ----------
    o : object

    Returns
    -------
    object
    """
    return json_data(o, lambda v: None)
