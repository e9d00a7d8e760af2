"""The common head of every controller's output array.

A controller step writes its outputs into one float array ``out``. Its first sections are the
same for every controller, so that the loop, the plant and the metrics can read them without
knowing which controller ran:

``U`` (6)
    The command held over the next step (for VFO-ADR, the applied Γτ); the plant reads it.
``NU_C`` (6)
    Commanded body velocity (zeros for a controller that has none).
``E_P`` (2), ``E_O`` (3)
    Position error [s₁, s₂] and orientation error [φ_d − φ, θ_d − θ, wrap(ψ_d − ψ)] (19)-(20).
``E_AUX`` (2)
    Errors to the controller's own orientation references (VFO-ADR: θ_a − θ, ψ_a − ψ).
``FLAGS`` (2)
    [held reference (Remark-8 freeze), command scaling factor].

A controller appends its own sections after these (:func:`extend`).
"""

from __future__ import annotations

from collections.abc import Sequence

from .layout import Layout

__all__ = ["COMMON", "extend"]

COMMON_FIELDS: tuple[tuple[str, int], ...] = (
    ("U", 6),
    ("NU_C", 6),
    ("E_P", 2),
    ("E_O", 3),
    ("E_AUX", 2),
    ("FLAGS", 2),
)
COMMON = Layout("Common", COMMON_FIELDS)


def extend(name: str, fields: Sequence[tuple[str, int]]) -> Layout:
    """A controller's output layout: :data:`COMMON` followed by ``fields``.

    Parameters
    ----------
    name : str
    fields : sequence of (str, int)

    Returns
    -------
    Layout
    """
    return Layout(name, list(COMMON_FIELDS) + list(fields))
