"""Built-in vehicles: the paper's two bodies (SPEC §2.1-2.2) and REMUS 100 (Fossen 2021, §8.4.2)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from ..errors import ParameterError
from .actuated import ActuatedVehicleParams, RemusActuators
from .ellipsoid import damping_from_time_constants, ellipsoid_vehicle
from .rigid_body import CrossFlowDrag, HullLiftDrag, SpheroidHull, VehicleParams

__all__ = [
    "builtin_vehicles",
    "get_vehicle",
    "paper_airship",
    "paper_ellipsoid",
    "remus100",
    "remus100_actuated",
]

GRAVITY = 9.81


def paper_ellipsoid() -> VehicleParams:
    """Synthetic prolate spheroid of SPEC §2.1 (``paper-ellipsoid``).

    A mathematical test body: semi-axes 5, 2.5, 2.5 m, m = 0.5 kg, neutrally buoyant with
    CG = CB = origin (no restoring), Lamb/Imlay added mass for a displaced mass equal to m (its
    density is far below any real fluid's), D_l = diag{0.3, 0.1, 0.1, 0.5, 1, 1},
    D_q = diag{0.3, 0.3, 0.3, 0.5, 1, 1}, Γ = diag{1, 0, 0, 1, 1, 1}. The paper's B̂ is a rough but
    not exact estimate of its M⁻¹.

    Returns
    -------
    VehicleParams
        The ``paper-ellipsoid`` test body.
    """
    return ellipsoid_vehicle(
        "paper-ellipsoid",
        5.0,
        2.5,
        2.5,
        displaced_mass=0.5,
        mass=0.5,
        D_l=(0.3, 0.1, 0.1, 0.5, 1.0, 1.0),
        D_q=(0.3, 0.3, 0.3, 0.5, 1.0, 1.0),
        gamma=(1, 0, 0, 1, 1, 1),
        description="Synthetic neutrally buoyant solid prolate spheroid (SPEC §2.1); a test body.",
    )


def paper_airship() -> VehicleParams:
    """Indoor ellipsoidal airship of SPEC §2.2 (``paper-airship``).

    ρ = 1.225 kg/m³, semi-axes 1.6, 0.8, 0.8 m, neutrally buoyant, CB 2 mm above the CG, roll added
    inertia 0.3 I_x, linear damping from time constants (15, 9, 9, —, —, 5 s) and damping ratio 0.8
    in roll and pitch, Γ = diag{1, 0, 0, 1, 1, 1}.

    Returns
    -------
    VehicleParams
        The ``paper-airship`` blimp.
    """
    BG = 0.002
    base = ellipsoid_vehicle(
        "paper-airship",
        1.6,
        0.8,
        0.8,
        rho=1.225,
        r_b=(0.0, 0.0, -BG),
        g=GRAVITY,
        roll_added_inertia_ratio=0.3,
        gamma=(1, 0, 0, 1, 1, 1),
    )
    M = base.M
    w4 = math.sqrt(base.W * BG / M[3, 3])
    w5 = math.sqrt(base.W * BG / M[4, 4])
    D_l = damping_from_time_constants(
        M,
        (15.0, 9.0, 9.0, None, None, 5.0),
        damping_ratios=(None, None, None, 0.8, 0.8, None),
        natural_frequencies=(None, None, None, w4, w5, None),
    )
    return base.with_(
        D_l=D_l,
        description="Neutrally buoyant indoor ellipsoidal blimp in air (SPEC §2.2).",
    )


#: Hoerner's 2-D cross-flow drag coefficient at B / 2T = 0.5 (a circular section), interpolated in
#: Fossen's digitised curve (``gnc.Hoerner``: the points (0.4933, 1.2108) and (0.5585, 1.0836)).
HOERNER_CIRCLE = 1.2108 + (0.5 - 0.4933) / (0.5585 - 0.4933) * (1.0836 - 1.2108)


def remus100(yaw_time_constant: float = 1.0) -> VehicleParams:
    """REMUS 100 AUV: the hull of Fossen's ``remus100.py`` (SPEC §14.6), ideal force actuation.

    Prolate-spheroid hull L = 1.6 m, D = 0.19 m in sea water (ρ = 1026 kg/m³), neutrally buoyant,
    CG 2 cm below the CB (the body origin), spheroid added mass with roll added inertia 0.3 I_x,
    linear damping from time constants 20 s (surge, sway, heave) and 1 s (yaw) and damping ratios
    0.3 (roll) and 0.8 (pitch), surge and sway faded by e^{−3 U_r}; the hull's lift and drag at
    angle of attack (``forceLiftDrag``: S = 0.7 L D, span D, C_D0 = 0.42 π (D/2)² / S, Oswald
    0.7; Allen et al. 2000) and Fossen's strip-theory cross-flow drag (``crossFlowDrag``, Hoerner's
    C_d,2D at B/2T = 0.5, 21 nodes). Actuation is ideal: Γ = diag{1, 0, 0, 0, 1, 1} (surge force,
    pitch and yaw moments). The added-mass Munk moments are kept here (the ideal actuation holds
    them); ``remus100-actuated`` removes them as Fossen does.

    Parameters
    ----------
    yaw_time_constant : float
        T_yaw of the linear yaw damping D₆₆ = M₆₆ / T_yaw at rest (s); 1 s as Fossen's current
        ``remus100.py`` (an older revision had 5 s).

    Returns
    -------
    VehicleParams
        The ``remus100`` hull with ideal actuation of surge, pitch and yaw.
    """
    L, D, rho = 1.6, 0.19, 1026.0
    a, b = L / 2, D / 2
    zg = 0.02
    base = ellipsoid_vehicle(
        "remus100",
        a,
        b,
        b,
        rho=rho,
        r_g=(0.0, 0.0, zg),
        g=GRAVITY,
        roll_added_inertia_ratio=0.3,
        gamma=(1, 0, 0, 0, 1, 1),
    )
    M = base.M
    w4 = math.sqrt(base.W * zg / M[3, 3])
    w5 = math.sqrt(base.W * zg / M[4, 4])
    D_l = damping_from_time_constants(
        M,
        (20.0, 20.0, 20.0, None, None, yaw_time_constant),
        damping_ratios=(None, None, None, 0.3, 0.8, None),
        natural_frequencies=(None, None, None, w4, w5, None),
    )
    S = 0.7 * L * D
    return base.with_(
        D_l=D_l,
        D_q=np.zeros(6),
        D_l_fade=(3.0, 3.0, 0.0, 0.0, 0.0, 0.0),
        lift_drag=HullLiftDrag(span=D, area=S, cd0=0.42 * math.pi * b * b / S, rho=rho),
        crossflow=CrossFlowDrag(
            length=L, diameter=D, cd=HOERNER_CIRCLE, rho=rho, n_strips=20, scheme="fossen"
        ),
        # the prolate spheroid Fossen's model is built from, for a sea's loads (SPEC §22.2)
        spheroid=SpheroidHull(a, b, rho),
        description="REMUS 100, the hull of Fossen's remus100.py (PVS c717e07), ideal actuation.",
    )


def remus100_actuated(delta_max: float = math.radians(15.0)) -> ActuatedVehicleParams:
    """REMUS 100 with propeller, rudder and stern planes (``remus100-actuated``).

    The hull of :func:`~vfoadr.vehicles.remus100` (Fossen's ``remus100.py``: T_yaw = 1 s,
    D₆₆ = M₆₆ ≈ 7.454 at rest, faded surge and sway damping, hull lift and drag, cross-flow
    drag), without the Munk moments as Fossen, driven by :class:`RemusActuators`. The
    controller sees Γ = diag{1, 0, 0, 0, 1, 1}: roll has no actuator.

    Parameters
    ----------
    delta_max : float
        Fin deflection limit (rad); 15° as Fossen's ``remus100.py``, MSS uses 20°.

    Returns
    -------
    ActuatedVehicleParams
        The hull of :func:`~vfoadr.vehicles.remus100` named ``remus100-actuated``, with
        :class:`RemusActuators` of this fin limit.
    """
    hull = remus100()
    kept = {f.name: getattr(hull, f.name) for f in dataclasses.fields(hull) if f.init}
    kept["name"] = "remus100-actuated"
    kept["description"] = (
        "REMUS 100 with propeller (rpm lag 1 s), rudder and stern planes (lag 0.1 s, "
        f"±{math.degrees(delta_max):g}°) after Fossen's remus100.py; roll unactuated."
    )
    return ActuatedVehicleParams(**kept, actuators=RemusActuators(delta_max=delta_max))  # type: ignore[arg-type]


_CATALOGUE: dict[str, Callable[[], VehicleParams]] = {
    "paper-ellipsoid": paper_ellipsoid,
    "paper-airship": paper_airship,
    "remus100": remus100,
    "remus100-actuated": remus100_actuated,
}


def builtin_vehicles() -> tuple[str, ...]:
    """Names of the built-in vehicles.

    Returns
    -------
    tuple of str
        The names :func:`get_vehicle` accepts, in catalogue order.
    """
    return tuple(_CATALOGUE)


def get_vehicle(name: str) -> VehicleParams:
    """A built-in vehicle by name.

    Parameters
    ----------
    name : str
        One of :func:`builtin_vehicles`.

    Returns
    -------
    VehicleParams
        A new instance of the named vehicle (``remus100-actuated`` is an
        :class:`~vfoadr.vehicles.actuated.ActuatedVehicleParams`).

    Raises
    ------
    ParameterError
        For an unknown name (the message lists the known ones).
    """
    try:
        return _CATALOGUE[name]()
    except KeyError:
        raise ParameterError(
            "vehicle", f"unknown vehicle {name!r}; built-ins: {', '.join(_CATALOGUE)}"
        ) from None
