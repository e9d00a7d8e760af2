"""Autopilots shared by the baseline guidance laws (SPEC "Baseline controllers"); one copy.

The guidance laws of :mod:`vfoadr.core.gvf` and :mod:`vfoadr.core.alos` produce a desired heading
ψ_d (with ψ̇_d, ψ̈_d), pitch θ_d (with θ̇_d) and surge speed u_d; the autopilots here turn them
into the six generalised forces held over the step, U = Γ ⊙ [X, 0, 0, K, M, N]:

heading, integral sliding mode on the first-order Nomoto model T ṙ + r = K N
    (Fossen 2021, eq. 16.479; MSS ``GNC/integralSMCheading.m`` @ 108ceda, PVS
    ``lib/control.py::integralSMC``):
    e_ψ = ssa(ψ − ψ_d), e_r = r − r_d,
    ṙ_r = a_d − 2λ e_r − λ² e_ψ, r_r = r_d − 2λ e_ψ − λ² ∫e_ψ, σ = r − r_r,
    N = (T ṙ_r + r_r − K_d σ − K_σ sat(σ/φ_b)) / K  (sat = sign outside the boundary layer).
    With an ideal yaw moment the Nomoto model of m₆₆ ṙ + d₆₆ r = N is T = m₆₆/d₆₆, K = 1/d₆₆.
heading reference (optional), third-order model
    (Fossen 2021 §12.1; PVS ``lib/guidance.py::refModel3``):
    j_d = ω³(ψ_ref − ψ_d) − (2ζ+1)ω² r_d − (2ζ+1)ω a_d, forward Euler, ``|r_d| ≤ r_max``.
pitch, PID on θ with q (MSS ``CRAFT/AUV/SIMremus100.m``, 2025-10 design):
    M = −K_p ssa(θ − θ_d) − K_d (q − q_d) − K_i ∫ssa(θ − θ_d); MSS passes q_d = 0.
surge, PI:
    X = −K_p,u (u − u_d) − K_i,u ∫(u − u_d).
roll, PD (only where Γ actuates roll):
    K = −K_p,φ φ − K_d,φ p.

The gains are parameters (:class:`AutopilotParams`); :meth:`AutopilotParams.for_vehicle` derives
them from a vehicle's inertia and damping and the stated bandwidths. The integrals and the
reference model live in the caller's state array at an offset (:data:`STATE`), the gains in the
caller's row at an offset (:data:`ROW`); :func:`step` is called with both offsets.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError
from ._jit import kernel
from .declare import check_fields, param, row_fields
from .layout import Layout

__all__ = [
    "ROW",
    "STATE",
    "AutopilotParams",
    "init",
    "ism_heading",
    "ref_model3",
    "ssa",
    "step",
]


@dataclass(frozen=True)
class AutopilotParams:
    """Gains of the heading, pitch, surge and roll autopilots.

    The defaults are :meth:`for_vehicle` of ``remus100(yaw_time_constant=5.0)`` at 1.5 m/s with the
    default bandwidths, rounded to four digits; build the parameters of another vehicle with
    :meth:`for_vehicle`.

    Parameters
    ----------
    T_yaw : float
        Nomoto time constant T = m₆₆/d₆₆ (s), > 0.
    K_yaw : float
        Nomoto gain K = 1/d₆₆ (rad/s/(N m)), > 0.
    lam : float
        Pole λ of the integral sliding surface (rad/s), > 0.
    K_d_yaw : float
        Linear gain K_d of the sliding-mode heading law on σ (rad/s), >= 0.
    K_sigma : float
        Switching gain K_σ of the sliding-mode heading law (rad/s), >= 0.
    phi_b : float
        Boundary-layer thickness φ_b of sat(σ/φ_b) (rad/s), > 0.
    ref_model : float
        1: ψ_d passes through the third-order reference model; 0 (default): used as guided.
    omega_ref : float
        Natural frequency ω of the reference model (rad/s), > 0.
    zeta_ref : float
        Damping ratio ζ of the reference model, > 0.
    r_max : float
        Yaw-rate limit of the reference model, ``abs(r_d) <= r_max`` (rad/s), > 0.
    Kp_theta : float
        Proportional gain K_p of the pitch PID (N m/rad), >= 0.
    Kd_theta : float
        Derivative gain K_d of the pitch PID, on q − q_d (N m s/rad), >= 0.
    Ki_theta : float
        Integral gain K_i of the pitch PID (N m/(rad s)), >= 0.
    Kp_u : float
        Proportional gain K_p,u of the surge PI (N s/m), >= 0.
    Ki_u : float
        Integral gain K_i,u of the surge PI (N/m), >= 0.
    Kp_phi : float
        Proportional gain K_p,φ of the roll PD (N m/rad), >= 0.
    Kd_phi : float
        Derivative gain K_d,φ of the roll PD (N m s/rad), >= 0.
    """

    T_yaw: float = param(5.0, gt=0, unit="s", doc="Nomoto time constant T = m66/d66")
    K_yaw: float = param(0.6708, gt=0, unit="rad/s/(N m)", doc="Nomoto gain K = 1/d66")
    lam: float = param(1.0, gt=0, unit="rad/s", doc="ISM sliding-surface pole λ")
    K_d_yaw: float = param(43.16, ge=0, unit="rad/s", doc="ISM linear gain K_d on σ")
    K_sigma: float = param(0.05, ge=0, unit="rad/s", doc="ISM switching gain K_σ")
    phi_b: float = param(0.1, gt=0, unit="rad/s", doc="ISM boundary-layer thickness φ_b")
    ref_model: float = param(
        0.0, choices=(0.0, 1.0), doc="1: ψ_d through the 3rd-order reference model; 0: as guided"
    )
    omega_ref: float = param(0.1, gt=0, unit="rad/s", doc="reference-model natural frequency")
    zeta_ref: float = param(1.0, gt=0, doc="reference-model damping ratio")
    r_max: float = param(0.08727, gt=0, unit="rad/s", doc="reference-model yaw-rate limit")
    Kp_theta: float = param(69.13, ge=0, unit="N m/rad", doc="pitch PID proportional gain")
    Kd_theta: float = param(9.557, ge=0, unit="N m s/rad", doc="pitch PID derivative gain")
    Ki_theta: float = param(5.530, ge=0, unit="N m/(rad s)", doc="pitch PID integral gain")
    Kp_u: float = param(31.87, ge=0, unit="N s/m", doc="surge PI proportional gain")
    Ki_u: float = param(7.967, ge=0, unit="N/m", doc="surge PI integral gain")
    Kp_phi: float = param(0.158, ge=0, unit="N m/rad", doc="roll PD proportional gain")
    Kd_phi: float = param(0.2528, ge=0, unit="N m s/rad", doc="roll PD derivative gain")

    def __post_init__(self) -> None:
        check_fields(self)

    @classmethod
    def for_vehicle(
        cls,
        vehicle: Any,
        *,
        speed: float = 1.5,
        omega_theta: float = 0.8,
        zeta_theta: float = 0.8,
        omega_u: float = 0.5,
        zeta_u: float = 1.0,
        omega_phi: float = 1.0,
        zeta_phi: float = 0.8,
        **overrides: float,
    ) -> AutopilotParams:
        """Gains from a vehicle's inertia M and linear damping D_l, and the stated bandwidths.

        Heading: Nomoto T = M₆₆/D₆₆, K = 1/D₆₆, and
        K_d = max(2λT − 1 − K_σ/φ_b, 2 max(0, M₂₂ − M₁₁) U²/(2λD₆₆)): the sliding variable
        decays at least at 2λ (T σ̇ = −(1 + K_d + K_σ/φ_b) σ inside the boundary layer), twice
        as fast as the surface's own double pole at −λ, and the heading stiffness 2λD₆₆K_d
        is twice the destabilising Munk yaw moment (M₂₂ − M₁₁) U² per radian of sideslip. Pitch (MSS
        ``SIMremus100.m``, plus the Munk term): K_p = M₅₅ω_θ² + max(0, M₃₃ − M₁₁) U²,
        K_d = 2ζ_θω_θM₅₅, K_i = K_pω_θ/10; the second term of K_p outweighs the destabilising
        added-mass (Munk) pitch moment (M₃₃ − M₁₁) u w ≈ (M₃₃ − M₁₁) U² α of a hull without fin
        lift at the design speed U. Surge K_p,u = 2ζ_uω_uM₁₁, K_i,u = ω_u²M₁₁; roll
        K_p,φ = M₄₄ω_φ², K_d,φ = 2ζ_φω_φM₄₄. The vehicle's own damping and restoring add to
        these.

        Parameters
        ----------
        vehicle : VehicleParams
            The vehicle whose inertia M = M_RB + M_A and linear damping D_l set the gains.
        speed : float
            Design speed U (m/s) of the Munk term.
        omega_theta, zeta_theta : float
            Pitch bandwidth (rad/s) and damping ratio (MSS: 0.8, 0.8).
        omega_u, zeta_u : float
            Surge bandwidth (rad/s) and damping ratio.
        omega_phi, zeta_phi : float
            Roll bandwidth (rad/s) and damping ratio.
        **overrides
            Any field of :class:`AutopilotParams` (for example ``lam`` or a gain).

        Returns
        -------
        AutopilotParams
            The derived gains, with ``overrides`` applied.

        Raises
        ------
        ParameterError
            For a bandwidth that is not positive, an unknown field or a vehicle without yaw
            damping.
        """
        for name, v in (
            ("speed", speed),
            ("omega_theta", omega_theta),
            ("zeta_theta", zeta_theta),
            ("omega_u", omega_u),
            ("zeta_u", zeta_u),
            ("omega_phi", omega_phi),
            ("zeta_phi", zeta_phi),
        ):
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ParameterError(name, f"must be a finite number > 0, got {v!r}")
        M, D = vehicle.M, vehicle.D_l
        d66 = float(D[5, 5])
        if not d66 > 0:
            raise ParameterError("vehicle.D_l[5,5]", f"yaw damping must be > 0, got {d66!r}")
        m11, m22, m33, m44, m55, m66 = (float(M[i, i]) for i in range(6))
        kp_theta = m55 * omega_theta**2 + max(0.0, m33 - m11) * speed**2
        T = m66 / d66
        lam = float(overrides.get("lam", cls.lam))
        k_sigma = float(overrides.get("K_sigma", cls.K_sigma))
        phi_b = float(overrides.get("phi_b", cls.phi_b))
        values: dict[str, float] = {
            "T_yaw": T,
            "K_yaw": 1.0 / d66,
            "K_d_yaw": max(
                0.0,
                2.0 * lam * T - 1.0 - k_sigma / phi_b,
                max(0.0, m22 - m11) * speed**2 / (lam * d66),
            ),
            "Kp_theta": kp_theta,
            "Kd_theta": 2.0 * zeta_theta * omega_theta * m55,
            "Ki_theta": kp_theta * omega_theta / 10.0,
            "Kp_u": 2.0 * zeta_u * omega_u * m11,
            "Ki_u": omega_u**2 * m11,
            "Kp_phi": m44 * omega_phi**2,
            "Kd_phi": 2.0 * zeta_phi * omega_phi * m44,
        }
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(overrides) - names
        if unknown:
            raise ParameterError(
                ", ".join(sorted(unknown)), f"unknown autopilot field; allowed: {sorted(names)}"
            )
        values.update(overrides)
        return cls(**values)


#: The autopilot section of a controller's row (its fields in declaration order).
ROW = Layout("Autopilot", row_fields(AutopilotParams))
#: The autopilot section of a controller's state: integrals and the reference model.
STATE = Layout("AutopilotState", [("PSI_INT", 1), ("THETA_INT", 1), ("U_INT", 1), ("REF", 3)])
A = ROW.at
Z = STATE.at
N_STATE = STATE.size


@kernel
def ssa(angle):  # type: ignore[no-untyped-def]
    """The angle wrapped to [−π, π) (MSS ``ssa``)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@kernel
def ref_model3(x_d, v_d, a_d, r, omega, zeta, v_max, h):  # type: ignore[no-untyped-def]
    """One forward-Euler step of the third-order reference model (PVS ``refModel3``).

    j_d = ω³(r − x_d) − (2ζ+1)ω² v_d − (2ζ+1)ω a_d, then x_d += h v_d, v_d += h a_d,
    a_d += h j_d and ``|v_d| ≤ v_max``: the poles of (s + ω)(s² + 2ζωs + ω²).

    Returns
    -------
    (x_d, v_d, a_d) : floats after the step
    """
    j_d = omega**3 * (r - x_d) - (2.0 * zeta + 1.0) * omega**2 * v_d
    j_d -= (2.0 * zeta + 1.0) * omega * a_d
    x_n = x_d + h * v_d
    v_n = v_d + h * a_d
    a_n = a_d + h * j_d
    v_n = min(max(v_n, -v_max), v_max)
    return x_n, v_n, a_n


@kernel
def ism_heading(psi, r, psi_d, r_d, a_d, psi_int, lam, K_d, K_sigma, phi_b, T, K):  # type: ignore[no-untyped-def]
    """Integral sliding-mode heading law (Fossen 2021 eq. 16.479; MSS integralSMCheading.m).

    Returns
    -------
    (N, sigma, e_psi) : the yaw command, the sliding variable and ssa(ψ − ψ_d)
    """
    e_psi = ssa(psi - psi_d)
    e_r = r - r_d
    r_r_dot = a_d - 2.0 * lam * e_r - lam * lam * e_psi
    r_r = r_d - 2.0 * lam * e_psi - lam * lam * psi_int
    sigma = r - r_r
    x = sigma / phi_b
    sat = math.copysign(1.0, x) if abs(x) > 1.0 else x
    return (T * r_r_dot + r_r - K_d * sigma - K_sigma * sat) / K, sigma, e_psi


@kernel
def init(P, po, cs, so, psi):  # type: ignore[no-untyped-def]
    """Zero integrals; the reference model at rest at the measured heading ψ."""
    for i in range(N_STATE):
        cs[so + i] = 0.0
    cs[so + Z.REF] = psi


@kernel
def step(P, po, g, cs, so, eta, psi_d, r_d, a_d, theta_d, q_d, u_d, h, out):  # type: ignore[no-untyped-def]
    """The autopilots' command U = Γ ⊙ [X, 0, 0, K, M, N] into ``out[0:6]``; integrals updated.

    Parameters
    ----------
    P : row; the autopilot section at ``po``, the actuated axes Γ at ``g``
    cs : state; the autopilot section at ``so``
    eta : measured η at [0:6] and ν at [6:12]
    psi_d, r_d, a_d, theta_d, q_d, u_d : references (rad, rad/s, rad/s², rad, rad/s, m/s)
    h : sample time

    Returns
    -------
    (psi_d, r_d, theta_d) : the heading and pitch references the autopilots tracked (ψ_d and
        r_d from the reference model when it is on)
    """
    phi, theta, psi = eta[3], eta[4], eta[5]
    u, p, q, r = eta[6], eta[9], eta[10], eta[11]
    if P[po + A.REF_MODEL] != 0.0:
        x_d = cs[so + Z.REF]
        v_d = cs[so + Z.REF + 1]
        acc = cs[so + Z.REF + 2]
        # the reference model follows the guided heading on the branch nearest its state
        x_n, v_n, a_n = ref_model3(
            x_d,
            v_d,
            acc,
            x_d + ssa(psi_d - x_d),
            P[po + A.OMEGA_REF],
            P[po + A.ZETA_REF],
            P[po + A.R_MAX],
            h,
        )
        cs[so + Z.REF] = x_n
        cs[so + Z.REF + 1] = v_n
        cs[so + Z.REF + 2] = a_n
        psi_d, r_d, a_d = x_d, v_d, acc
    N, _sigma, e_psi = ism_heading(
        psi,
        r,
        psi_d,
        r_d,
        a_d,
        cs[so + Z.PSI_INT],
        P[po + A.LAM],
        P[po + A.K_D_YAW],
        P[po + A.K_SIGMA],
        P[po + A.PHI_B],
        P[po + A.T_YAW],
        P[po + A.K_YAW],
    )
    e_theta = ssa(theta - theta_d)
    M = -P[po + A.KP_THETA] * e_theta - P[po + A.KD_THETA] * (q - q_d)
    M -= P[po + A.KI_THETA] * cs[so + Z.THETA_INT]
    e_u = u - u_d
    X = -P[po + A.KP_U] * e_u - P[po + A.KI_U] * cs[so + Z.U_INT]
    Kr = -P[po + A.KP_PHI] * phi - P[po + A.KD_PHI] * p
    out[0] = P[g] * X
    out[1] = 0.0
    out[2] = 0.0
    out[3] = P[g + 3] * Kr
    out[4] = P[g + 4] * M
    out[5] = P[g + 5] * N
    cs[so + Z.PSI_INT] += h * e_psi
    cs[so + Z.THETA_INT] += h * e_theta
    cs[so + Z.U_INT] += h * e_u
    return psi_d, r_d, theta_d
