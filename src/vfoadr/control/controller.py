"""The VFO-ADR controller's parameters and its faces over the one compiled step.

The step itself (SPEC §5) is :func:`vfoadr.core.vfo_adr.step`. :func:`controller_step` is its
pure face ``(params, path, state, η_k, t_k) -> StepOutput`` (applied τ, ν_c, new state,
diagnostics); :class:`VfoAdrController` is the stateful face for a vehicle loop
(``update(eta, t) -> tau``), calling the same compiled step as the simulation loop through
preallocated arrays. The controller sees only the measured configuration η (output feedback).

State (:class:`ControllerState`, a view of the core's state array)
------------------------------------------------------------------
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
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import vfo_adr as _core
from ..core.status import STATUS_OK, stop_message
from ..errors import DivergenceError, ParameterError
from .eso import EULER_LIMIT, eso_gains
from .scaling import CommandScaling
from .schedule import DeltaSchedule

__all__ = [
    "ControllerParams",
    "ControllerState",
    "LevelSurfacePath",
    "StepDiagnostics",
    "StepOutput",
    "VfoAdrController",
    "controller_step",
    "initial_state",
]

Array = NDArray[np.float64]


class LevelSurfacePath(Protocol):
    """What the controller needs of a path: exact s, ∇s, H at a point, and the direction σ."""

    sigma: float

    def evaluate(self, p: Array) -> tuple[Array, Array, Array]:
        """(s (2,), grad (2, 3), hess (2, 3, 3)) at the point p (3,)."""
        ...


def _vec(name: str, value: ArrayLike, n: int, *, positive: bool) -> Array:
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ParameterError(name, f"must be {n} finite numbers (or one), got {value!r}")
    if positive and np.any(arr <= 0):
        i = int(np.argmin(arr))
        raise ParameterError(f"{name}[{i}]", f"must be > 0, got {arr[i]!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class ControllerParams:
    """Frozen parameters of the VFO-ADR controller (Table 1 of the paper by default).

    Parameters
    ----------
    h : float
        Sample time (s); the ESO and η_c are integrated with it (explicit Euler).
    K : array_like, shape (6,)
        ADR feedback gains (diagonal of K, in {B}).
    B_hat : array_like, shape (6,)
        Diagonal of B̂, the rough estimate of M⁻¹.
    omega_o : array_like, shape (6,) or float
        ESO bandwidths (rad/s); ω_o h must stay below :data:`~vfoadr.control.eso.EULER_LIMIT`.
    k_phi, k_p, k_theta, k_psi : float
        Roll, convergence, pitch and yaw gains (> 0).
    xi_d : float
        Motion strategy, +1 forward, −1 backward.
    u_d : float
        Desired speed along the path (m/s, > 0).
    schedule : DeltaSchedule
        Ramp-in of the drift compensation δ_p, δ_o.
    t_off : float
        The applied input is zero while t < t_off (s).
    scaling : CommandScaling or None
        Command scaling of §5.1, or ``None`` (off).
    eps_freeze : float
        Remark-8 threshold on ĥ*_x² + ĥ*_y².
    """

    h: float = 1e-3
    K: Array = (6.0, 6.0, 6.0, 15.0, 15.0, 15.0)  # type: ignore[assignment]
    B_hat: Array = (2.5, 0.75, 0.75, 0.3, 0.3, 0.3)  # type: ignore[assignment]
    omega_o: Array = 80.0  # type: ignore[assignment]
    k_phi: float = 5.0
    k_p: float = 2.0
    k_theta: float = 4.0
    k_psi: float = 4.0
    xi_d: float = 1.0
    u_d: float = 0.1
    schedule: DeltaSchedule = field(default_factory=DeltaSchedule)
    t_off: float = 1.0
    scaling: CommandScaling | None = None
    eps_freeze: float = 1e-6
    eso_gains: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if not (math.isfinite(self.h) and self.h > 0):
            raise ParameterError("h", f"sample time must be > 0 s, got {self.h!r}")
        set_(self, "K", _vec("K", self.K, 6, positive=True))
        set_(self, "B_hat", _vec("B_hat", self.B_hat, 6, positive=True))
        w = _vec("omega_o", self.omega_o, 6, positive=True)
        if np.any(w * self.h >= EULER_LIMIT):
            i = int(np.argmax(w))
            raise ParameterError(
                f"omega_o[{i}]",
                f"ω_o·h = {w[i] * self.h:.3g} is too large for the explicit (Euler) ESO: need "
                f"ω_o·h < {EULER_LIMIT:g} (poles 1 − ω_o h; unstable beyond 2), i.e. "
                f"ω_o < {EULER_LIMIT / self.h:.4g} rad/s at h = {self.h:g} s",
            )
        set_(self, "omega_o", w)
        for name in ("k_phi", "k_p", "k_theta", "k_psi", "u_d"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(name, f"must be a finite number > 0, got {v!r}")
            set_(self, name, v)
        if self.xi_d not in (1.0, -1.0):
            raise ParameterError(
                "xi_d", f"must be +1 (forward) or -1 (backward), got {self.xi_d!r}"
            )
        sch = self.schedule
        for name in ("delta_p", "delta_o"):
            v = getattr(sch, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"schedule.{name}", f"must be finite and >= 0, got {v!r}")
        if not (sch.time_constant > 0 and sch.t_switch >= 0):
            raise ParameterError("schedule", "need time_constant > 0 and t_switch >= 0")
        if not (math.isfinite(self.t_off) and self.t_off >= 0):
            raise ParameterError("t_off", f"must be >= 0 s, got {self.t_off!r}")
        if self.scaling is not None:
            sc = self.scaling
            if len(sc.nu_max) != 3 or any(not (v > 0 and math.isfinite(v)) for v in sc.nu_max):
                raise ParameterError("scaling.nu_max", f"need 3 finite limits > 0, got {sc.nu_max}")
            if sc.a_max is not None and (
                len(sc.a_max) != 3 or any(not (v > 0 and math.isfinite(v)) for v in sc.a_max)
            ):
                raise ParameterError("scaling.a_max", f"need 3 finite limits > 0, got {sc.a_max}")
            if not sc.T_f > 0:
                raise ParameterError("scaling.T_f", f"must be > 0 s, got {sc.T_f!r}")
        set_(self, "eso_gains", eso_gains(w))

    def with_(self, **changes: object) -> ControllerParams:
        """A validated copy with some fields replaced.

        Parameters
        ----------
        **changes
            Field names and values.

        Returns
        -------
        ControllerParams
        """
        return replace(self, **changes)  # type: ignore[arg-type]


@dataclass(frozen=True)
class ControllerState:
    """Explicit state of the controller between steps: a read-only view of the core's array.

    Parameters
    ----------
    array : ndarray, shape (vfoadr.core.vfo_adr.STATE.size,)
        The state (layout in the module docstring); copied, never changed in place.
    """

    array: Array

    def __post_init__(self) -> None:
        a = np.array(self.array, dtype=float)
        if a.shape != (_core.STATE.size,):
            raise ParameterError("state", f"must have {_core.STATE.size} entries, got {a.shape}")
        a.setflags(write=False)
        object.__setattr__(self, "array", a)

    def _get(self, name: str) -> Array:
        return self.array[_core.STATE.slice(name)]

    @property
    def started(self) -> bool:
        """Whether a step has run."""
        return bool(self._get("STARTED")[0] != 0.0)

    @property
    def x_hat(self) -> Array:
        """ESO state (6, 3): row i is coordinate i of η, columns [x̂₁, ε̂, d̂]."""
        return self._get("X_HAT").reshape(6, 3)

    @property
    def eta_c(self) -> Array:
        """Commanded configuration η_c (6,)."""
        return self._get("ETA_C")

    @property
    def psi_meas(self) -> float | None:
        """Previous unwrapped yaw measurement (None before the first step)."""
        return float(self._get("PSI_MEAS")[0]) if self.started else None

    @property
    def theta_a(self) -> float:
        """Auxiliary pitch θ_a of the previous step."""
        return float(self._get("AUX")[0])

    @property
    def psi_a(self) -> float | None:
        """Auxiliary yaw ψ_a of the previous step (None before the first step)."""
        return float(self._get("AUX")[1]) if self.started else None

    @property
    def theta_a_dot(self) -> float:
        """θ̇_a of the previous step."""
        return float(self._get("AUX")[2])

    @property
    def psi_a_dot(self) -> float:
        """ψ̇_a of the previous step."""
        return float(self._get("AUX")[3])

    @property
    def nu_bar_prev(self) -> Array:
        """Unscaled [u_c, q_c, r_c] of the previous step."""
        return self._get("NU_BAR_PREV")

    @property
    def nu_bar_dot_f(self) -> Array:
        """Filtered derivative of the unscaled command (§5.1)."""
        return self._get("NU_BAR_DOT_F")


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
    eta = np.array(eta0, dtype=float).reshape(6)
    cs = np.zeros(_core.STATE.size)
    _core.init(np.zeros(_core.ROW.size), eta, cs)
    return ControllerState(cs)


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

    @classmethod
    def from_output(cls, out: Array) -> StepDiagnostics:
        """Decode the core's output array (:data:`vfoadr.core.vfo_adr.OUT`).

        Parameters
        ----------
        out : ndarray

        Returns
        -------
        StepDiagnostics
        """
        O = _core.OUT

        def g(name: str) -> Array:
            return np.array(out[O.slice(name)])

        aux, flags, delta = g("E_AUX"), g("FLAGS"), g("DELTA")
        return cls(
            tau=g("TAU"),
            e_p=g("E_P"),
            e_o=g("E_O"),
            e_theta_a=float(aux[0]),
            e_psi_a=float(aux[1]),
            theta_a=float(out[O.at.THETA_A]),
            psi_a=float(out[O.at.PSI_A]),
            eps_hat=g("EPS_HAT"),
            d_hat=g("D_HAT"),
            delta_p=float(delta[0]),
            delta_o=float(delta[1]),
            frozen=bool(flags[0] != 0.0),
            scale=float(flags[1]),
            eta=g("ETA"),
        )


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


_PATH_EVALS: dict[int, tuple[Any, Callable[..., Any]]] = {}


def _path_eval(path: LevelSurfacePath) -> Callable[..., Any]:
    """The ``path_eval(x, y, z, pe)`` the simulation loop of this path uses (cached per path)."""
    hit = _PATH_EVALS.get(id(path))
    if hit is not None and hit[0]() is path:
        return hit[1]
    from ..engine._codegen import compile_path, python_loop

    if getattr(path, "sympy_expressions", None) is not None:
        fn = compile_path(path).module.path_eval
    else:
        fn = python_loop(path).module.path_eval
    try:
        ref: Any = weakref.ref(path)
    except TypeError:  # an object without weak references: keep it alive
        ref = lambda p=path: p  # noqa: E731
    _PATH_EVALS[id(path)] = (ref, fn)
    return fn


def _raise_if_stopped(out: Array, t: float) -> None:
    from ..core.status import output_status

    if output_status(out, 12) != STATUS_OK:
        raise DivergenceError(
            stop_message("controller-non-finite", t), time=t, cause="controller-non-finite"
        )


def controller_step(
    params: ControllerParams,
    path: LevelSurfacePath,
    gamma: ArrayLike,
    state: ControllerState,
    eta_meas: ArrayLike,
    t: float,
) -> StepOutput:
    """One VFO-ADR step at sample time t_k (SPEC §5), as a pure function.

    Parameters
    ----------
    params : ControllerParams
        Gains and settings.
    path : LevelSurfacePath
        Path given by two level surfaces.
    gamma : array_like, shape (6,)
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

    Raises
    ------
    DivergenceError
        When the output is not finite (the path has no defined tangent at the measured
        position); the same error and message as a simulation that stops there.
    """
    P = _core.pack(params, float(path.sigma), gamma)
    cs = np.array(state.array)
    eta = np.array(eta_meas, dtype=float).reshape(6)
    pe = np.zeros(26)
    out = np.zeros(_core.OUT.size)
    _path_eval(path)(eta[0], eta[1], eta[2], pe)
    with np.errstate(all="ignore"):
        _core.step(P, float(t), eta, pe, cs, out)
    _raise_if_stopped(out, float(t))
    O = _core.OUT
    return StepOutput(
        np.array(out[O.slice("U")]),
        np.array(out[O.slice("NU_C")]),
        ControllerState(cs),
        StepDiagnostics.from_output(out),
    )


class VfoAdrController:
    """Stateful VFO-ADR controller for a real vehicle loop, on the compiled step.

    ``update`` calls the same compiled ``controller_update`` (path evaluation and step) as the
    simulation loop, through arrays allocated once: the same numbers, bit for bit, as a
    simulated run fed the same measurements.

    Parameters
    ----------
    params : ControllerParams
        Gains and settings (``params.h`` must be the loop's sample time).
    path : LevelSurfacePath
        Path to follow (an expression path is compiled; any other runs its ``evaluate``).
    gamma : array_like, shape (6,)
        Diagonal of the vehicle's Γ.
    eta0 : array_like, shape (6,)
        Configuration measured at t = 0.

    Examples
    --------
    >>> ctrl = VfoAdrController(params, path, vehicle.gamma, eta0)  # doctest: +SKIP
    >>> tau = ctrl.update(eta_measured, t)                          # doctest: +SKIP
    """

    def __init__(
        self, params: ControllerParams, path: LevelSurfacePath, gamma: ArrayLike, eta0: ArrayLike
    ) -> None:
        from ..engine._codegen import compile_path, python_loop

        self.params = params
        self.path = path
        self.gamma = np.asarray(gamma, dtype=float)
        loop = (
            compile_path(path)
            if getattr(path, "sympy_expressions", None) is not None
            else python_loop(path)
        )
        self._update = loop.module.controller_update
        self._P = _core.pack(params, float(path.sigma), self.gamma)
        self._cs = np.array(initial_state(eta0).array)
        self._eta = np.zeros(6)
        self._pe = np.zeros(26)
        self._out = np.zeros(_core.OUT.size)

    @property
    def state(self) -> ControllerState:
        """A copy of the current state."""
        return ControllerState(self._cs)

    @property
    def last(self) -> StepOutput:
        """What the last :meth:`update` computed (decoded on demand)."""
        O = _core.OUT
        return StepOutput(
            np.array(self._out[O.slice("U")]),
            np.array(self._out[O.slice("NU_C")]),
            self.state,
            StepDiagnostics.from_output(self._out),
        )

    def update(self, eta: ArrayLike, t: float) -> Array:
        """Advance one sample and return the input to apply until the next one.

        Parameters
        ----------
        eta : array_like, shape (6,)
            Measured configuration.
        t : float
            Sample time (s); call at t = k h.

        Returns
        -------
        ndarray, shape (6,)
            Γτ (zero during the off-window).

        Raises
        ------
        DivergenceError
            When the output is not finite (see :func:`controller_step`).
        """
        e = self._eta
        e[:] = eta
        if self._update(self._P, t, e, self._pe, self._cs, self._out) != STATUS_OK:
            raise DivergenceError(
                stop_message("controller-non-finite", t), time=t, cause="controller-non-finite"
            )
        return self._out[:6].copy()
