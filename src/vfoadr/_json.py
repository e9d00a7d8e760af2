"""JSON helpers shared by the writers of run and study outputs."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["finite_or_none"]


def finite_or_none(o: Any) -> Any:
    """A copy of ``o`` with NaN and inf replaced by ``None`` (JSON has no NaN) and numpy scalars
    turned into Python numbers; dicts, lists and tuples are walked.

    Parameters
    ----------
    o : object

    Returns
    -------
    object
    """
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: finite_or_none(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [finite_or_none(v) for v in o]
    return o
