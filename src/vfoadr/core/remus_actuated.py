"""Plant: REMUS 100 with its real actuators, a propeller, a rudder and stern planes (SPEC §14).

The hull is the Fossen rigid body of :mod:`vfoadr.core.rigid_body`, called unchanged with Γ = I;
this module adds only what the actuators do. State x = [η, ν, n, δ_r, δ_s] (15): propeller
speed n (rpm), rudder and stern-plane angles (rad), each a first-order lag of its set-point,
saturated where it acts (Fossen's ``remus100.py``, PythonVehicleSimulator, file revision
7e1db8e of 2025-01-15, the newest at repository head c717e07)::

    ṅ = (n_c − n) / T_n,  δ̇ = (δ_c − δ) / T_δ,
    X_prop = ρ D⁴ (K_T0 n|n| + (K_Tmax − K_T0) / J_max · (V_a / D) |n|)   (n in rps, n > 0),
    K_prop = ρ D⁵ (K_Q0 n|n| + (K_Qmax − K_Q0) / J_max · (V_a / D) |n|),
    X_prop = ρ D⁴ K_T0 n|n|, K_prop = ρ D⁵ K_Q0 n|n|                      (n ≤ 0),
    V_a = 0.944 U, U = ‖ν₁‖ (speed over ground, as Fossen),
    Y_r = −½ ρ U_rh² A_r C_Lr δ_r, Z_s = −½ ρ U_rv² A_s C_Ls δ_s,
    X_r = −½ ρ U_rh² A_r C_Lr δ_r², X_s = −½ ρ U_rv² A_s C_Ls δ_s²,
    U_rh² = u_r² + v_r², U_rv² = u_r² + w_r²,
    τ = [(1 − t) X_prop + X_r + X_s, Y_r, Z_s, K_prop / 10, −x_s Z_s, x_r Y_r].

Roll has no actuator: the propeller torque (÷10, as Fossen) disturbs it and the restoring moment
holds it.

:func:`command` is the allocation, in closed form once per step from the controller's
generalised forces u = [X_c, ·, ·, ·, M_c, N_c] and the state at t_k: δ_r from the yaw moment,
δ_s from the pitch moment, both saturated at ±δ_max, then n from the surge force through the
inverse of the thrust model including the fins' drag at the saturated angles, saturated at
±n_max. Requests in sway, heave and roll cannot be produced and are dropped; both the
saturations and the drops are logged.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import rigid_body
from ._jit import kernel
from .kinematics import rotation
from .layout import Layout
from .rigid_body import _fluid, environment

__all__ = [
    "DELIVERED",
    "DEPENDS",
    "LOGGED",
    "NA",
    "NU",
    "NX",
    "N_WORK",
    "ROW",
    "SIGNALS",
    "actuator_forces",
    "allocate",
    "command",
    "environment",
    "init",
    "pack",
    "reach",
    "rhs",
]

Array = NDArray[np.float64]

#: Modules whose compiled code this one calls (their sources join the loop's cache key).
DEPENDS = ("vfoadr.core.rigid_body", "vfoadr.core.sea")

NX = 15
NU = 6
NA = 3
N_WORK = 1

ROW = Layout(
    "RemusActuated",
    [
        *rigid_body.ROW.fields,
        # propeller: ρ, D, thrust deduction t, wake factor V_a/U, K_T0, K_Tmax, K_Q0, K_Qmax,
        # J_max, n_max (rpm), T_n (s), roll-torque factor (1/10)
        ("RHO", 1),
        ("D_P", 1),
        ("T_DED", 1),
        ("WAKE", 1),
        ("KT0", 1),
        ("KTM", 1),
        ("KQ0", 1),
        ("KQM", 1),
        ("J_MAX", 1),
        ("N_MAX", 1),
        ("T_N", 1),
        ("K_FACTOR", 1),
        # fins: ½ ρ A C_L of the rudder and of the stern planes, their x positions, δ_max, T_δ
        ("K_R", 1),
        ("K_S", 1),
        ("X_R", 1),
        ("X_S", 1),
        ("DELTA_MAX", 1),
        ("T_DELTA", 1),
        # 1: cancel the added-mass Coriolis terms that Fossen's remus100.py zeroes (Munk)
        ("MUNK_OFF", 1),
        # open-loop propeller schedule (MSS SIMremus100): start rpm, end rpm, rate (rpm/s; 0: off)
        ("RPM_SCHED", 3),
    ],
)
R = ROW.at

_ACT = ("n", "delta_r", "delta_s")
_ACT_UNITS = ("rpm", "rad", "rad")
#: The plant's logged entries, after the controller's (name, components, units, description).
SIGNALS: tuple[tuple[str, tuple[str, ...], tuple[str, ...], str], ...] = (
    ("actuators", _ACT, _ACT_UNITS, "actual propeller speed and fin angles (states)"),
    ("setpoints", _ACT, _ACT_UNITS, "allocated set-points held over the step (saturated)"),
    ("requested", _ACT, _ACT_UNITS, "set-points the allocation asked for before saturation"),
    (
        "tau_act",
        ("X", "Y", "Z", "K", "M", "N"),
        ("N",) * 3 + ("N m",) * 3,
        "generalised force of the propeller and fins in {B}",
    ),
    (
        "crab",
        ("alpha", "beta"),
        ("rad", "rad"),
        "angle of attack atan2(w_r, u_r) and sideslip asin(v_r / U_r)",
    ),
    (
        "alloc",
        ("n_sat", "delta_r_sat", "delta_s_sat", "dropped"),
        ("-",) * 4,
        "allocation flags: saturated set-point, dropped request (1 = yes)",
    ),
    (
        "tau_dropped",
        ("Y", "Z", "K"),
        ("N", "N", "N m"),
        "requested sway, heave and roll the actuators cannot produce (dropped)",
    ),
)
LOGGED = 24
#: The delivered generalised force is ``tau_act`` (``lg[9:15]``): the propeller's and the fins'
#: τ at their actual (lagged, saturated) states at t_k, in {B}.
DELIVERED = 9


@kernel
def _clip(v, limit):  # type: ignore[no-untyped-def]
    return max(-limit, min(limit, v))


@kernel
def _relative(P, grid, t, X, xo):  # type: ignore[no-untyped-def]
    # ν_r = ν − Rᵀ V_c (linear part) and U = ‖ν₁‖, as the rigid body forms them
    u, v, w = X[xo + 6], X[xo + 7], X[xo + 8]
    U = math.sqrt(u * u + v * v + w * w)
    if P[R.CUR_TYPE] == rigid_body.CUR_NONE and P[R.SEA_REL] == 0.0:
        return u, v, w, U
    cphi, sphi = math.cos(X[xo + 3]), math.sin(X[xo + 3])
    cth, sth = math.cos(X[xo + 4]), math.sin(X[xo + 4])
    cpsi, spsi = math.cos(X[xo + 5]), math.sin(X[xo + 5])
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation(cphi, sphi, cth, sth, cpsi, spsi)
    vc0, vc1, vc2, _, _, _ = _fluid(P, grid, t)
    ur = u - (r00 * vc0 + r10 * vc1 + r20 * vc2)
    vr = v - (r01 * vc0 + r11 * vc1 + r21 * vc2)
    wr = w - (r02 * vc0 + r12 * vc1 + r22 * vc2)
    return ur, vr, wr, U


@kernel
def _thrust_coefficients(P, U):  # type: ignore[no-untyped-def]
    # X_prop = a n|n| + b |n| (n > 0) with n in rps; b < 0 when the propeller advances
    d = P[R.D_P]
    a = P[R.RHO] * d**4 * P[R.KT0]
    b = P[R.RHO] * d**3 * (P[R.KTM] - P[R.KT0]) / P[R.J_MAX] * (P[R.WAKE] * U)
    return a, b


@kernel
def actuator_forces(P, U, ur, vr, wr, n_rpm, delta_r, delta_s):  # type: ignore[no-untyped-def]
    """τ of the propeller at ``n_rpm`` and the fins at ``delta_r``, ``delta_s`` (all saturated).

    Returns the six components [X, Y, Z, K, M, N].
    """
    n = _clip(n_rpm, P[R.N_MAX]) / 60.0
    dr = _clip(delta_r, P[R.DELTA_MAX])
    ds = _clip(delta_s, P[R.DELTA_MAX])
    d = P[R.D_P]
    if n > 0.0:
        a, b = _thrust_coefficients(P, U)
        x_prop = a * n * abs(n) + b * abs(n)
        k_prop = (
            P[R.RHO]
            * d**5
            * (
                P[R.KQ0] * n * abs(n)
                + (P[R.KQM] - P[R.KQ0]) / P[R.J_MAX] * (P[R.WAKE] * U / d) * abs(n)
            )
        )
    else:
        x_prop = P[R.RHO] * d**4 * P[R.KT0] * n * abs(n)
        k_prop = P[R.RHO] * d**5 * P[R.KQ0] * n * abs(n)
    urh2 = ur * ur + vr * vr
    urv2 = ur * ur + wr * wr
    y_r = -P[R.K_R] * urh2 * dr
    z_s = -P[R.K_S] * urv2 * ds
    x_r = -P[R.K_R] * urh2 * dr * dr
    x_s = -P[R.K_S] * urv2 * ds * ds
    return (
        (1.0 - P[R.T_DED]) * x_prop + x_r + x_s,
        y_r,
        z_s,
        P[R.K_FACTOR] * k_prop,
        -P[R.X_S] * z_s,
        P[R.X_R] * y_r,
    )


@kernel
def _munk_terms(P, ur, vr, wr, p, q, r):  # type: ignore[no-untyped-def]
    # the part of C_A(ν_r) ν_r from the entries C_A[4,0], [0,4], [4,2], [2,4], [5,0], [0,5],
    # [5,1], [1,5] of Fossen's m2c (diagonal M_A = diag{A₁, ..., A₆}): the Munk moments in
    # pitch and yaw and their force partners, which remus100.py sets to zero
    a1, a2, a3 = P[R.M_A], P[R.M_A + 7], P[R.M_A + 14]
    return (
        a3 * wr * q - a2 * vr * r,
        a1 * ur * r,
        -a1 * ur * q,
        0.0,
        (a1 - a3) * ur * wr,
        (a2 - a1) * ur * vr,
    )


@kernel
def _rpm_for(P, U, x_prop):  # type: ignore[no-untyped-def]
    # the inverse of the thrust model: the rising branch n > 0 where it reaches x_prop, else
    # the braking branch n < 0 (rpm, not yet saturated)
    a, b = _thrust_coefficients(P, U)
    disc = b * b + 4.0 * a * x_prop
    if x_prop > 0.0 or (b < 0.0 and disc >= 0.0):
        return 60.0 * (-b + math.sqrt(max(disc, 0.0))) / (2.0 * a)
    return -60.0 * math.sqrt(-x_prop / a)


@kernel
def allocate(P, U, ur, vr, wr, X_c, M_c, N_c):  # type: ignore[no-untyped-def]
    """Set-points for the surge force ``X_c``, pitch moment ``M_c`` and yaw moment ``N_c``.

    Returns (n_c, δ_r,c, δ_s,c, n_req, δ_r,req, δ_s,req): the saturated set-points and the ones
    asked for before saturation (rpm, rad, rad).
    """
    dmax = P[R.DELTA_MAX]
    # N = x_r Y_r = −x_r k_r U_rh² δ_r and M = −x_s Z_s = x_s k_s U_rv² δ_s
    gr = -P[R.X_R] * P[R.K_R] * (ur * ur + vr * vr)
    gs = P[R.X_S] * P[R.K_S] * (ur * ur + wr * wr)
    # with no flow over a fin it has no authority: twice the limit in the wanted direction
    # (gr >= 0 >= gs) stands for "beyond reach" and saturates
    if gr > 0.0:
        dr_req = N_c / gr
    else:
        dr_req = 0.0 if N_c == 0.0 else math.copysign(2.0 * dmax, N_c)
    if gs < 0.0:
        ds_req = M_c / gs
    else:
        ds_req = 0.0 if M_c == 0.0 else math.copysign(2.0 * dmax, -M_c)
    dr = _clip(dr_req, dmax)
    ds = _clip(ds_req, dmax)
    # the surge force the propeller must add to the fins' drag at the angles they will hold
    x_fins = -P[R.K_R] * (ur * ur + vr * vr) * dr * dr - P[R.K_S] * (ur * ur + wr * wr) * ds * ds
    n_req = _rpm_for(P, U, (X_c - x_fins) / (1.0 - P[R.T_DED]))
    return _clip(n_req, P[R.N_MAX]), dr, ds, n_req, dr_req, ds_req


@kernel
def reach(P, m, box):  # type: ignore[no-untyped-def]
    """The box of Γτ the allocation can deliver at the body velocity ``m[6:12]`` (SPEC §14.8).

    The fins' moments from :func:`allocate`'s closed form at δ = ±δ_max,
    ``|N| ≤ −x_r k_r U_rh² δ_max`` and ``|M| ≤ x_s k_s U_rv² δ_max`` (−x_s here, x_s < 0), the
    surge force from the thrust
    model at n = ±n_max with the fins' drag left out, (1 − t) X_prop(−n_max) ≤ X ≤
    (1 − t) X_prop(n_max); sway, heave and roll cannot be produced on request (0). The
    velocity is the one the controller reads, taken as relative to the water: the current is
    not known to it. With a scheduled propeller the surge request is dropped anyway: unbounded.
    """
    u, v, w = m[6], m[7], m[8]
    U = math.sqrt(u * u + v * v + w * w)
    dmax = P[R.DELTA_MAX]
    n_reach = abs(-P[R.X_R] * P[R.K_R] * (u * u + v * v) * dmax)
    m_reach = abs(P[R.X_S] * P[R.K_S] * (u * u + w * w) * dmax)
    ns = P[R.N_MAX] / 60.0
    a, b = _thrust_coefficients(P, U)
    x_hi = (1.0 - P[R.T_DED]) * (a * ns * ns + b * ns)
    x_lo = -(1.0 - P[R.T_DED]) * a * ns * ns
    if P[R.RPM_SCHED + 2] > 0.0:
        x_lo, x_hi = -math.inf, math.inf
    box[0], box[6] = x_lo, x_hi
    for i in (1, 2, 3):
        box[i] = 0.0
        box[6 + i] = 0.0
    box[4], box[10] = -m_reach, m_reach
    box[5], box[11] = -n_reach, n_reach


@kernel
def init(P, grid, x):  # type: ignore[no-untyped-def]
    """Fins at zero; the propeller at the rpm that holds the initial surge speed (trim)."""
    rigid_body.init(P, grid, x)
    ur, _, _, U = _relative(P, grid, 0.0, x, 0)
    drag = -rigid_body.hydrodynamics(P, ur, 0.0, 0.0, 0.0, 0.0, 0.0)[0]
    n = _rpm_for(P, U, drag / (1.0 - P[R.T_DED])) if drag > 0.0 else 0.0
    if P[R.RPM_SCHED + 2] > 0.0:
        n = P[R.RPM_SCHED]  # a scheduled propeller starts where its schedule does
    x[12] = _clip(n, P[R.N_MAX])
    x[13] = 0.0
    x[14] = 0.0


@kernel
def command(P, grid, t, x, u, ua, lg):  # type: ignore[no-untyped-def]
    """Allocation at t_k: set-points ``ua`` = [n_c, δ_r,c, δ_s,c] from u, and the logged entries."""
    ur, vr, wr, U = _relative(P, grid, t, x, 0)
    n_c, dr_c, ds_c, n_q, dr_q, ds_q = allocate(P, U, ur, vr, wr, u[0], u[4], u[5])
    scheduled = P[R.RPM_SCHED + 2] > 0.0
    if scheduled:
        # the propeller follows its ramp; the surge request is dropped (and reported)
        n0, n1, rate = P[R.RPM_SCHED], P[R.RPM_SCHED + 1], P[R.RPM_SCHED + 2]
        n_c = min(n1, n0 + rate * t) if n1 >= n0 else max(n1, n0 - rate * t)
        n_q = n_c
    ua[0] = n_c
    ua[1] = dr_c
    ua[2] = ds_c
    for i in range(3):
        lg[i] = x[12 + i]
    lg[3] = n_c
    lg[4] = dr_c
    lg[5] = ds_c
    lg[6] = n_q
    lg[7] = dr_q
    lg[8] = ds_q
    f0, f1, f2, f3, f4, f5 = actuator_forces(P, U, ur, vr, wr, x[12], x[13], x[14])
    lg[9] = f0
    lg[10] = f1
    lg[11] = f2
    lg[12] = f3
    lg[13] = f4
    lg[14] = f5
    Ur = math.sqrt(ur * ur + vr * vr + wr * wr)
    lg[15] = math.atan2(wr, ur)
    lg[16] = math.asin(max(-1.0, min(1.0, vr / Ur))) if Ur > 0.0 else 0.0
    lg[17] = 1.0 if n_q != n_c else 0.0
    lg[18] = 1.0 if dr_q != dr_c else 0.0
    lg[19] = 1.0 if ds_q != ds_c else 0.0
    lg[20] = 1.0 if (u[1] != 0.0 or u[2] != 0.0 or u[3] != 0.0) else 0.0
    if scheduled and u[0] != 0.0:
        lg[20] = 1.0
    lg[21] = u[1]
    lg[22] = u[2]
    lg[23] = u[3]


@kernel
def rhs(P, grid, t, X, xo, u, D, do, w):  # type: ignore[no-untyped-def]
    """ẋ of ``X[xo:xo+15]`` with the held set-points ``u`` = [n_c, δ_r,c, δ_s,c]."""
    ur, vr, wr, U = _relative(P, grid, t, X, xo)
    f0, f1, f2, f3, f4, f5 = actuator_forces(P, U, ur, vr, wr, X[xo + 12], X[xo + 13], X[xo + 14])
    if P[R.MUNK_OFF] != 0.0:
        # the hull subtracts C_A(ν_r) ν_r whole; adding these terms back removes them
        m0, m1, m2, m3, m4, m5 = _munk_terms(P, ur, vr, wr, X[xo + 9], X[xo + 10], X[xo + 11])
        f0 += m0
        f1 += m1
        f2 += m2
        f3 += m3
        f4 += m4
        f5 += m5
    tau = np.empty(6)
    tau[0] = f0
    tau[1] = f1
    tau[2] = f2
    tau[3] = f3
    tau[4] = f4
    tau[5] = f5
    # the hull: the rigid body with Γ = I (its row's GAMMA), driven by the actuators' τ
    rigid_body.rhs(P, grid, t, X, xo, tau, D, do, w)
    D[do + 12] = (u[0] - X[xo + 12]) / P[R.T_N]
    D[do + 13] = (u[1] - X[xo + 13]) / P[R.T_DELTA]
    D[do + 14] = (u[2] - X[xo + 14]) / P[R.T_DELTA]


def pack(
    vehicle: Any, env: Any = None, h: float = 1e-3, t_final: float = 0.0
) -> tuple[Array, Array]:
    """The parameter row and the environment grid of one run.

    Parameters
    ----------
    vehicle : ActuatedVehicleParams
        The hull (its ``gamma`` is what the controller assumes; the plant applies τ whole) and
        ``vehicle.actuators`` (:class:`~vfoadr.vehicles.actuated.RemusActuators`).
    env : Environment, optional
        Current and external wrench, as :func:`vfoadr.core.rigid_body.pack` (None: none).
    h, t_final : float
        As :func:`vfoadr.core.rigid_body.pack`.

    Returns
    -------
    row : ndarray, shape (ROW.size,)
        The rigid body's row, then Γ = 1 (the plant applies τ whole) and the propeller, fin
        and propeller-schedule constants of ``vehicle.actuators``.
    grid : ndarray, shape (n, 6)
        Sampled current, as :func:`vfoadr.core.rigid_body.pack`.

    Raises
    ------
    ParameterError
        For a vehicle without ``actuators``.
    """
    from ..errors import ParameterError

    act = getattr(vehicle, "actuators", None)
    if act is None:
        raise ParameterError(
            "vehicle", f"{vehicle.name!r} has no actuators; the actuated plant needs one"
        )
    base, grid = rigid_body.pack(vehicle, env, h, t_final)
    P = ROW.zeros()
    P[: base.size] = base
    ROW.put(P, "GAMMA", np.ones(6))
    P[R.RHO] = act.rho
    P[R.D_P] = act.diameter
    P[R.T_DED] = act.thrust_deduction
    P[R.WAKE] = act.wake
    P[R.KT0], P[R.KTM] = act.K_T0, act.K_Tmax
    P[R.KQ0], P[R.KQM] = act.K_Q0, act.K_Qmax
    P[R.J_MAX] = act.J_max
    P[R.N_MAX] = act.n_max
    P[R.T_N] = act.T_n
    P[R.K_FACTOR] = act.roll_torque_factor
    P[R.K_R] = 0.5 * act.rho * act.A_r * act.CL_r
    P[R.K_S] = 0.5 * act.rho * act.A_s * act.CL_s
    P[R.X_R] = act.x_r
    P[R.X_S] = act.x_s
    P[R.DELTA_MAX] = act.delta_max
    P[R.T_DELTA] = act.T_delta
    P[R.MUNK_OFF] = 0.0 if getattr(vehicle, "munk_moments", True) else 1.0
    ROW.put(P, "RPM_SCHED", (act.rpm_start, act.rpm_end, act.rpm_rate))
    return P, grid
