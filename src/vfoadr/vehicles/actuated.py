"""REMUS 100 with a propeller, a rudder and stern planes (SPEC §14; Fossen's ``remus100.py``).

The numbers are those of Fossen's PythonVehicleSimulator ``vehicles/remus100.py`` (file revision
7e1db8e, 2025-01-15; repository head c717e07, 2025-05-13), which MSS ``CRAFT/AUV/models/
remus100.m`` shares except for a 20° fin limit and no actuator lags. The equations are the plant
:mod:`vfoadr.core.remus_actuated`; this module holds the frozen parameters and the built-in.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from .rigid_body import VehicleParams

__all__ = ["ActuatedVehicleParams", "RemusActuators", "b_hat_of"]

Array = NDArray[np.float64]

#: Fin area of one fin (m²); rudder and stern planes are two fins each.
S_FIN = 0.00665


@dataclass(frozen=True)
class RemusActuators:
    """Propeller and fins of REMUS 100 (defaults: Fossen's ``remus100.py``).

    Parameters
    ----------
    rho : float
        Water density (kg/m³).
    diameter : float
        Propeller diameter D (m), 5.5 in.
    thrust_deduction : float
        t in (1 − t) X_prop.
    wake : float
        V_a / U (1 − w = 0.944, Allen et al. 2000).
    K_T0, K_Q0, K_Tmax, K_Qmax : float
        Thrust and torque coefficients at J = 0 and J = J_max (Wageningen B, 3 blades, 0.718).
    J_max : float
        Advance ratio at 2.5 m/s and 1525 rpm, 0.944 · 2.5 / (0.14 · 1525 / 60).
    n_max : float
        Propeller speed limit (rpm).
    T_n : float
        Time constant of the propeller speed (s).
    roll_torque_factor : float
        K_prop enters roll scaled by this factor (Fossen: 1/10, "to match exp. results").
    A_r, A_s : float
        Rudder and stern-plane areas (m²), two fins of 0.00665 m² each.
    CL_r, CL_s : float
        Lift coefficients (per rad).
    x_r, x_s : float
        x positions of rudder and stern planes in {B} (m), −L/2.
    delta_max : float
        Deflection limit of both fin pairs (rad); 15° (MSS ``remus100.m``: 20°).
    T_delta : float
        Time constant of the fin angles (s).
    rpm_start, rpm_end, rpm_rate : float
        An open-loop propeller schedule (MSS ``SIMremus100.m``: 1000 → 1300 rpm at 2 rpm/s): the
        propeller speed set-point ramps from ``rpm_start`` to ``rpm_end`` at ``rpm_rate`` (rpm/s)
        and the controller's surge force is dropped (reported as a dropped request); the
        propeller starts at ``rpm_start``. ``rpm_rate = 0`` (default): the allocation sets the
        rpm from the surge force.
    """

    rho: float = 1026.0
    diameter: float = 0.14
    thrust_deduction: float = 0.1
    wake: float = 0.944
    K_T0: float = 0.4566
    K_Q0: float = 0.0700
    K_Tmax: float = 0.1798
    K_Qmax: float = 0.0312
    J_max: float = 0.6632
    n_max: float = 1525.0
    T_n: float = 1.0
    roll_torque_factor: float = 0.1
    A_r: float = 2 * S_FIN
    A_s: float = 2 * S_FIN
    CL_r: float = 0.5
    CL_s: float = 0.7
    x_r: float = -0.8
    x_s: float = -0.8
    delta_max: float = math.radians(15.0)
    T_delta: float = 0.1
    rpm_start: float = 0.0
    rpm_end: float = 0.0
    rpm_rate: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"actuators.{f.name}", f"must be a finite number, got {v!r}")
            object.__setattr__(self, f.name, float(v))
        positive: tuple[str, ...] = ("rho", "diameter", "wake", "K_T0", "K_Q0", "J_max", "n_max")
        positive += ("T_n", "A_r", "A_s", "CL_r", "CL_s", "T_delta")
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ParameterError(f"actuators.{name}", f"must be > 0, got {getattr(self, name)}")
        if not 0.0 <= self.thrust_deduction < 1.0:
            raise ParameterError(
                "actuators.thrust_deduction", f"must be in [0, 1), got {self.thrust_deduction}"
            )
        if not 0.0 < self.delta_max < 0.5 * math.pi:
            raise ParameterError(
                "actuators.delta_max", f"must be in (0, π/2) rad, got {self.delta_max!r}"
            )
        if self.rpm_rate < 0.0:
            raise ParameterError("actuators.rpm_rate", f"must be >= 0 rpm/s, got {self.rpm_rate}")
        if self.rpm_rate > 0.0:
            for name in ("rpm_start", "rpm_end"):
                v = getattr(self, name)
                if not 0.0 <= v <= self.n_max:
                    raise ParameterError(
                        f"actuators.{name}", f"must be in [0, n_max = {self.n_max:g}] rpm, got {v}"
                    )
        for name in ("x_r", "x_s"):
            if not getattr(self, name) < 0.0:
                raise ParameterError(
                    f"actuators.{name}", f"the fins sit aft of the origin (< 0 m), got {name}"
                )


@dataclass(frozen=True)
class ActuatedVehicleParams(VehicleParams):
    """A rigid body with real actuators: its plant is :attr:`plant_module`, not the ideal τ.

    ``gamma`` is the actuated axes the controller assumes; the plant turns the controller's
    generalised forces into actuator set-points (allocation) and applies the force the actuators
    really produce.

    Parameters
    ----------
    name : str
        Human-readable name.
    M_RB : array_like, shape (6, 6)
        Rigid-body mass matrix (symmetric positive definite).
    M_A : array_like, shape (6, 6)
        Added-mass matrix (symmetric positive semi-definite).
    D_l : array_like, shape (6,) or (6, 6)
        Linear damping (positive semi-definite); a 6-vector is the diagonal.
    D_q : array_like, shape (6,)
        Quadratic damping coefficients (>= 0), element-wise ``D_q * abs(ν_r) * ν_r``.
    W, B : float
        Weight and buoyancy (N), >= 0.
    r_g, r_b : array_like, shape (3,)
        CG and CB in {B} (m).
    gamma : array_like, shape (6,)
        Diagonal of Γ (entries 0 or 1): the actuated axes the controller assumes.
    crossflow : CrossFlowDrag or None
        Optional strip-theory cross-flow drag.
    description : str
        Free text (source of the numbers, caveats).
    D_l_fade : array_like, shape (6,)
        Fading rates c_i >= 0 (s/m) of the rows of the linear damping, as
        :class:`~vfoadr.vehicles.rigid_body.VehicleParams`; zeros: no fading.
    lift_drag : HullLiftDrag or None
        Optional lift and drag of the hull at angle of attack.
    spheroid : SpheroidHull or None
        The submerged spheroid a sea's loads act on (SPEC §22.2).
    actuators : RemusActuators
        Propeller and fins.
    munk_moments : bool
        Keep the added-mass Coriolis terms that Fossen's ``remus100.py`` zeroes (the Munk
        moments in pitch and yaw and their force partners, C_A[4,0], [0,4], [4,2], [2,4], [5,0],
        [0,5], [5,1], [1,5]). False (default, as Fossen): without fin lift from the angle of
        attack they make the bare hull violently unstable in yaw (an open-loop eigenvalue of
        about +2.9 1/s at 2.4 m/s), more than the fins can hold.
    """

    actuators: RemusActuators = field(default_factory=RemusActuators)
    munk_moments: bool = False
    #: The core plant module that simulates this vehicle.
    plant_module: ClassVar[str] = "vfoadr.core.remus_actuated"

    def with_(self, **changes: object) -> ActuatedVehicleParams:
        """A copy with some fields replaced (validated again), actuators included.

        Parameters
        ----------
        **changes
            Field names and new values (``actuators`` among them).

        Returns
        -------
        ActuatedVehicleParams
            The copy, validated as a new vehicle, with the given or the current actuators and
            ``munk_moments``.
        """
        act = changes.pop("actuators", self.actuators)
        munk = changes.pop("munk_moments", self.munk_moments)
        base = VehicleParams.with_(self, **changes)
        kept = {f.name: getattr(base, f.name) for f in dataclasses.fields(base) if f.init}
        return ActuatedVehicleParams(**kept, actuators=act, munk_moments=munk)  # type: ignore[arg-type]


def b_hat_of(vehicle: VehicleParams) -> Array:
    """B̂ = diag(M)⁻¹ of a vehicle: the controller's estimate of M⁻¹ from the vehicle's inertia.

    Parameters
    ----------
    vehicle : VehicleParams
        The vehicle; its inertia M = M_RB + M_A.

    Returns
    -------
    ndarray, shape (6,)
        1 / M[i, i] for each axis (1/kg, 1/(kg m²)).
    """
    return 1.0 / np.diag(vehicle.M)
