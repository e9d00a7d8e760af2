"""Labels and units of the logged closed-loop signals, in the core loop's log order.

A log row is the plant's η and ν, then the logged head of the controller's output
(:data:`vfoadr.core.vfo_adr.OUT` up to ``LOGGED``), then t.
"""

from __future__ import annotations

from ..core import vfo_adr
from ..simulation.results import ETA, NU, TAU, Signal

__all__ = ["CLOSED_LOOP_SIGNALS"]

CLOSED_LOOP_SIGNALS: tuple[Signal, ...] = (
    ETA,
    NU,
    TAU,
    Signal(
        "nu_c",
        ("u_c", "v_c", "w_c", "p_c", "q_c", "r_c"),
        ("m/s",) * 3 + ("rad/s",) * 3,
        "commanded body velocity ν_c (after command scaling)",
    ),
    Signal("e_p", ("s1", "s2"), ("-", "-"), "position error e_p = [s₁(p), s₂(p)] (19)"),
    Signal(
        "e_o",
        ("e_phi", "e_theta", "e_psi"),
        ("rad",) * 3,
        "orientation error [φ_d − φ, θ_d − θ, wrap(ψ_d − ψ)] (20)",
    ),
    Signal(
        "e_aux", ("e_theta_a", "e_psi_a"), ("rad", "rad"), "auxiliary errors θ_a − θ, ψ_a − ψ (48)"
    ),
    Signal(
        "flags",
        ("frozen", "scale"),
        ("-", "-"),
        "Remark-8 freeze (1 = held) and the command scaling factor s",
    ),
    Signal(
        "eps_hat",
        ("x", "y", "z", "phi", "theta", "psi"),
        ("m/s",) * 3 + ("rad/s",) * 3,
        "ESO estimate ε̂ of the error velocity d(η_c − η)/dt",
    ),
    Signal(
        "d_hat",
        ("x", "y", "z", "phi", "theta", "psi"),
        ("m/s²",) * 3 + ("rad/s²",) * 3,
        "ESO estimate d̂ of the total disturbance",
    ),
    Signal("delta", ("delta_p", "delta_o"), ("-", "-"), "drift-compensation gains δ_p, δ_o"),
)

# the log layout and these labels must describe the same columns
assert sum(s.size for s in CLOSED_LOOP_SIGNALS) == 12 + vfo_adr.LOGGED
