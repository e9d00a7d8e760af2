"""Oracle: the numpy VFO-ADR controller step (SPEC §5), frozen, independent of the core.

:func:`controller_step` is the one implementation: a pure function
``(params, path, state, η_k, t_k) -> StepOutput`` (applied τ, ν_c, new state, diagnostics).
:class:`VfoAdrController` wraps it for embedding in a vehicle loop (``update(eta, t) -> tau``).
The controller sees only the measured configuration η (output feedback).

State layout (:class:`ControllerState`)
---------------------------------------
``x_hat`` (6, 3)
    ESO state; row i is coordinate i of η, columns [x̂₁, x̂₂, x̂₃] (error, error velocity ε̂,
    total disturbance d̂).
``eta_c`` (6,)
    Commanded configuration, integrated from ν_c (eq. 29).
``psi_meas`` float or None
    Previous (unwrapped) yaw measurement: wrapped measurements are unwrapped against it.
``theta_a, psi_a, theta_a_dot, psi_a_dot`` float (``psi_a`` None before the first step)
    Auxiliary orientation of the previous step: Atan2c reference and Remark-8 memory.
``nu_bar_prev, nu_bar_dot_f`` (3,)
    Unscaled [u_c, q_c, r_c] of the previous step and its filtered derivative (§5.1).
``started`` bool
    Whether a step has run (the scaling filter starts at zero on the first one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vfoadr.geometry import J, J_inv, unwrap_to, wrap_angle

from .adr import adr_law
from .eso import eso_derivative
from .roll import roll_command
from .scaling import scale_command
from .schedule import schedule
from .vfo import (
    auxiliary_orientation,
    auxiliary_orientation_rates,
    desired_orientation,
    field_derivative,
    path_frame,
)

Array = NDArray[np.float64]


class LevelSurfacePath(Protocol):
    """What the controller needs of a path: exact s, ∇s, H at a point, and the direction σ."""

    sigma: float

    def evaluate(self, p: Array) -> tuple[Array, Array, Array]:
        """(s (2,), grad (2, 3), hess (2, 3, 3)) at the point p (3,)."""
        ...


@dataclass(frozen=True)
class ControllerState:
    """Explicit state of the controller between steps (layout in the module docstring)."""

    x_hat: Array
    eta_c: Array
    psi_meas: float | None = None
    theta_a: float = 0.0
    psi_a: float | None = None
    theta_a_dot: float = 0.0
    psi_a_dot: float = 0.0
    nu_bar_prev: Array = field(default_factory=lambda: np.zeros(3))
    nu_bar_dot_f: Array = field(default_factory=lambda: np.zeros(3))
    started: bool = False


def initial_state(eta0: ArrayLike) -> ControllerState:
    """Controller state at t = 0 (SPEC §6): η_c(0) = η(0), x̂ᵢ(0) = [−ηᵢ(0), 0, 0].

    Parameters
    ----------
    eta0 : array_like, shape (6,)
        Initial measured configuration.

    Returns
    -------
    ControllerState
    """
    eta0 = np.array(eta0, dtype=float)
    x_hat = np.zeros((6, 3))
    x_hat[:, 0] = -eta0
    return ControllerState(x_hat=x_hat, eta_c=eta0.copy())


@dataclass(frozen=True)
class StepDiagnostics:
    """Everything a controller step computed that a user may want to inspect or log.

    Attributes
    ----------
    tau : ndarray (6,)
        ADR output τ before Γ and the off-window.
    e_p : ndarray (2,)
        Position error [s₁, s₂] (19).
    e_o : ndarray (3,)
        Orientation error [φ_d − φ, θ_d − θ, wrap(ψ_d − ψ)] (20).
    e_theta_a, e_psi_a : float
        Auxiliary errors θ_a − θ, ψ_a − ψ (48), not wrapped.
    theta_a, psi_a : float
        Auxiliary orientation.
    eps_hat, d_hat : ndarray (6,)
        ESO estimates used in this step.
    delta_p, delta_o : float
        Drift-compensation gains in force.
    frozen : bool
        Whether Remark 8 held the auxiliary orientation.
    scale : float
        Command scaling factor s (1 when scaling is off).
    eta : ndarray (6,)
        The measured configuration as used (yaw unwrapped).
    """

    tau: Array
    e_p: Array
    e_o: Array
    e_theta_a: float
    e_psi_a: float
    theta_a: float
    psi_a: float
    eps_hat: Array
    d_hat: Array
    delta_p: float
    delta_o: float
    frozen: bool
    scale: float
    eta: Array


@dataclass(frozen=True)
class StepOutput:
    """Result of one controller step.

    Attributes
    ----------
    tau_applied : ndarray (6,)
        Γτ, or zero during the off-window: what goes to the vehicle, held over the step.
    nu_c : ndarray (6,)
        Commanded body velocity [u_c, 0, 0, p_c, q_c, r_c] (after scaling).
    state : ControllerState
        State for the next step.
    diagnostics : StepDiagnostics
    """

    tau_applied: Array
    nu_c: Array
    state: ControllerState
    diagnostics: StepDiagnostics


def controller_step(
    params,
    path: LevelSurfacePath,
    gamma: Array,
    state: ControllerState,
    eta_meas: ArrayLike,
    t: float,
) -> StepOutput:
    """One VFO-ADR step at sample time t_k (SPEC §5, with the pinned details of §5.2).

    Parameters
    ----------
    params : ControllerParams
        Gains and settings.
    path : LevelSurfacePath
        Path given by two level surfaces.
    gamma : ndarray, shape (6,)
        Diagonal of the vehicle's input matrix Γ (which axes are actuated).
    state : ControllerState
        Controller state from the previous step (or :func:`initial_state`).
    eta_meas : array_like, shape (6,)
        Measured configuration η_k (yaw may be wrapped).
    t : float
        Sample time t_k = k h (s).

    Returns
    -------
    StepOutput
    """
    eta = np.array(eta_meas, dtype=float)
    if state.psi_meas is not None:
        eta[5] = unwrap_to(eta[5], state.psi_meas)
    phi, theta, psi = eta[3], eta[4], eta[5]
    h = params.h
    x_hat = state.x_hat
    eps_hat = x_hat[:, 1]
    d_hat = x_hat[:, 2]
    Jm = J(eta)
    Jinv = J_inv(eta)

    # ADR (27)-(28); off-window zeroes only the applied input (§5.2)
    tau = adr_law(eps_hat, d_hat, Jinv, params.K, params.B_hat)
    tau_applied = gamma * tau if t >= params.t_off else np.zeros(6)

    # ESO (32)-(33) right-hand side, with the state before this step's update
    y = state.eta_c - eta
    u_in = Jm @ (params.B_hat * tau_applied)
    x_hat_dot = eso_derivative(x_hat, y, u_in, params.eso_gains)

    # VFO (44)-(61)
    delta_p, delta_o = schedule(params.schedule, t)
    s, grad, hess = path.evaluate(eta[:3])
    frame = path_frame(s, grad, hess, path.sigma)
    h_p = params.u_d * frame.tangent + params.k_p * (s[0] * frame.theta[0] + s[1] * frame.theta[1])
    eps_p = eps_hat[:3]
    h_star = h_p + delta_p * eps_p
    gam = Jm[:3, 0]  # x_B in {G}: [cθcψ, cθsψ, −sθ]
    u_c = float(h_star @ gam)
    v_hat = u_c * gam - eps_p
    h_star_dot = field_derivative(frame, v_hat, params.u_d, params.k_p) + delta_p * x_hat_dot[:3, 1]

    frozen = state.psi_a is not None and h_star[0] ** 2 + h_star[1] ** 2 < params.eps_freeze
    if frozen:
        theta_a, psi_a = state.theta_a, float(state.psi_a)  # type: ignore[arg-type]
        theta_a_dot, psi_a_dot = state.theta_a_dot, state.psi_a_dot
    else:
        theta_a, psi_a = auxiliary_orientation(h_star, params.xi_d, state.psi_a)
        theta_a_dot, psi_a_dot = auxiliary_orientation_rates(h_star, h_star_dot, psi_a)
    e_theta_a = theta_a - theta
    e_psi_a = psi_a - psi
    q_c = theta_a_dot + params.k_theta * e_theta_a + delta_o * eps_hat[4]
    r_c = (psi_a_dot + params.k_psi * e_psi_a + delta_o * eps_hat[5]) * math.cos(theta)

    nu_bar = np.array([u_c, q_c, r_c])
    if params.scaling is not None:
        nu_bar_s, dot_f, scale = scale_command(
            nu_bar, state.nu_bar_prev, state.nu_bar_dot_f, not state.started, h, params.scaling
        )
    else:
        nu_bar_s, dot_f, scale = nu_bar, state.nu_bar_dot_f, 1.0
    p_c = roll_command(phi, theta, nu_bar_s[1], nu_bar_s[2], params.k_phi)
    nu_c = np.array([nu_bar_s[0], 0.0, 0.0, p_c, nu_bar_s[1], nu_bar_s[2]])

    new_state = ControllerState(
        x_hat=x_hat + h * x_hat_dot,
        eta_c=state.eta_c + h * (Jm @ nu_c),
        psi_meas=psi,
        theta_a=theta_a,
        psi_a=psi_a,
        theta_a_dot=theta_a_dot,
        psi_a_dot=psi_a_dot,
        nu_bar_prev=nu_bar,
        nu_bar_dot_f=dot_f,
        started=True,
    )

    theta_d, psi_d = desired_orientation(frame.tangent, params.xi_d)
    e_o = np.array([-phi, theta_d - theta, wrap_angle(psi_d - psi)])
    diag = StepDiagnostics(
        tau=tau,
        e_p=np.asarray(s, dtype=float),
        e_o=e_o,
        e_theta_a=e_theta_a,
        e_psi_a=e_psi_a,
        theta_a=theta_a,
        psi_a=psi_a,
        eps_hat=eps_hat.copy(),
        d_hat=d_hat.copy(),
        delta_p=delta_p,
        delta_o=delta_o,
        frozen=frozen,
        scale=scale,
        eta=eta,
    )
    return StepOutput(tau_applied, nu_c, new_state, diag)
