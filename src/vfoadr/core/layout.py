"""Flat float rows: named sections at fixed offsets, declared once per owner.

The compiled core never sees Python objects: each component (plant, controller, sensor, metrics)
reads its parameters from its own float row and keeps its state in its own float array. A
:class:`Layout` turns one ordered declaration ``(name, size)`` into the offsets, as a named tuple
that numba freezes into the machine code (``P[R.K + i]``), and into the row size.
"""

from __future__ import annotations

from collections import namedtuple
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Layout"]


class Layout:
    """Offsets of named sections of one flat float array.

    Parameters
    ----------
    name : str
        Name of the row (for messages and the named tuple's type).
    fields : sequence of (str, int)
        Section names (upper case, valid identifiers) and sizes, in order.

    Attributes
    ----------
    size : int
        Length of the row.
    at : namedtuple
        ``at.NAME`` is the offset of section ``NAME``; a compile-time constant in numba code.
    """

    def __init__(self, name: str, fields: Sequence[tuple[str, int]]) -> None:
        self.name = name
        self.fields = tuple((str(n), int(s)) for n, s in fields)
        offsets: dict[str, int] = {}
        o = 0
        for n, s in self.fields:
            if n in offsets:
                raise ValueError(f"layout {name}: duplicate section {n}")
            if s < 1:
                raise ValueError(f"layout {name}: section {n} has size {s}")
            offsets[n] = o
            o += s
        self._offsets = offsets
        self.sizes = dict(self.fields)
        self.size = o
        self.at: Any = namedtuple(f"{name}Offsets", list(offsets))(**offsets)  # type: ignore[misc]

    def __len__(self) -> int:
        return self.size

    def slice(self, name: str) -> slice:
        """The slice of section ``name``.

        Parameters
        ----------
        name : str
            A section name of the layout.

        Returns
        -------
        slice
            ``slice(offset, offset + size)`` of the section in the row.

        Raises
        ------
        KeyError
            For a name the layout does not have.
        """
        o = self._offsets[name]
        return slice(o, o + self.sizes[name])

    def zeros(self) -> NDArray[np.float64]:
        """A zero row.

        Returns
        -------
        ndarray, shape (size,)
            A new float64 row of zeros.
        """
        return np.zeros(self.size)

    def put(self, row: NDArray[np.float64], name: str, value: ArrayLike) -> None:
        """Write ``value`` (flattened, of the section's size) into section ``name`` of ``row``.

        Parameters
        ----------
        row : ndarray
            The row, written in place.
        name : str
            A section name of the layout.
        value : array_like
            The section's values, flattened; a single value fills a vector section.
        """
        v = np.asarray(value, dtype=float).reshape(-1)
        if v.size == 1 and self.sizes[name] > 1:
            v = np.full(self.sizes[name], float(v[0]))
        row[self.slice(name)] = v

    def get(self, row: NDArray[np.float64], name: str) -> NDArray[np.float64]:
        """Section ``name`` of ``row`` (a view).

        Parameters
        ----------
        row : ndarray
            A row, or an array of rows along its last axis.
        name : str
            A section name of the layout.

        Returns
        -------
        ndarray
            A view of the section's entries along the last axis.
        """
        return row[..., self.slice(name)]

    def describe(self) -> dict[str, tuple[int, int]]:
        """Name → (offset, size) of every section.

        Returns
        -------
        dict of str to (int, int)
            Offset and size of each section, in order.
        """
        return {n: (self._offsets[n], s) for n, s in self.fields}
