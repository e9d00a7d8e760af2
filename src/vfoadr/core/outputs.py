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

__all__ = ["COMMON", "common_signals", "extend"]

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
        Name of the layout (of the controller's output).
    fields : sequence of (str, int)
        The controller's own sections after the common head: names (upper case) and sizes.

    Returns
    -------
    Layout
        The sections ``U``, ``NU_C``, ``E_P``, ``E_O``, ``E_AUX``, ``FLAGS``, then ``fields``.
    """
    return Layout(name, list(COMMON_FIELDS) + list(fields))


#: Components and units of the common head's signals (``SIGNALS`` of a controller, in order).
_COMMON_SIGNALS: tuple[tuple[str, tuple[str, ...], tuple[str, ...]], ...] = (
    ("tau", ("X", "Y", "Z", "K", "M", "N"), ("N",) * 3 + ("N m",) * 3),
    ("nu_c", ("u_c", "v_c", "w_c", "p_c", "q_c", "r_c"), ("m/s",) * 3 + ("rad/s",) * 3),
    ("e_p", ("s1", "s2"), ("-", "-")),
    ("e_o", ("e_phi", "e_theta", "e_psi"), ("rad",) * 3),
)


def common_signals(
    tau: str,
    nu_c: str,
    e_p: str,
    e_o: str,
    e_aux: tuple[tuple[str, str], str],
    flags: tuple[tuple[str, str], str],
) -> tuple[tuple[str, tuple[str, ...], tuple[str, ...], str], ...]:
    """The ``SIGNALS`` entries of the :data:`COMMON` head, with a controller's own descriptions.

    Parameters
    ----------
    tau, nu_c, e_p, e_o : str
        What the controller puts there.
    e_aux, flags : ((str, str), str)
        Component names and description of the controller's own auxiliary errors (rad) and
        flags.

    Returns
    -------
    tuple
        (name, components, units, description) of each common signal, in order.
    """
    out = [
        (n, c, u, d) for (n, c, u), d in zip(_COMMON_SIGNALS, (tau, nu_c, e_p, e_o), strict=True)
    ]
    out.append(("e_aux", e_aux[0], ("rad", "rad"), e_aux[1]))
    out.append(("flags", flags[0], ("-", "-"), flags[1]))
    return tuple(out)
