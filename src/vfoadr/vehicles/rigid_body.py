"""Parameters of the generic 6-DoF rigid-body vehicle (SPEC §2; Fossen 2021, ch. 3, 6 and 10).

    M ν̇ + C(ν) ν + D(ν) ν + g(η) = Γ τ + τ_ext,

with M = M_RB + M_A. The parameters are a frozen :class:`VehicleParams`; the equations are the
plant of the compiled core, :func:`vfoadr.core.rigid_body.rhs`. With an ocean current the model
is Fossen's (2021, eq. 10.1)

    M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = Γ τ + τ_ext,

ν_r = ν − ν_c, which for a constant irrotational current equals M ν̇_r + C(ν_r) ν_r + D(ν_r) ν_r + g
(Fossen's Property 10.1) and reduces to the equation above without a current.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..geometry import Hmtrx

if TYPE_CHECKING:
    pass

__all__ = [
    "CrossFlowDrag",
    "HullLiftDrag",
    "SpheroidHull",
    "VehicleParams",
    "kinetic_energy",
    "rigid_body_mass_matrix",
]

Array = NDArray[np.float64]


def _finite_array(name: str, value: ArrayLike, shape: tuple[int, ...]) -> Array:
    arr = np.array(value, dtype=float)
    if arr.shape != shape:
        raise ParameterError(name, f"expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, "must be finite (got NaN or inf)")
    arr.setflags(write=False)
    return arr


def _check_symmetric(name: str, M: Array) -> None:
    if not np.allclose(M, M.T, rtol=1e-10, atol=1e-12 * max(1.0, float(np.abs(M).max()))):
        raise ParameterError(name, "must be symmetric")


def _check_pd(name: str, M: Array, *, semi: bool) -> None:
    eig = np.linalg.eigvalsh(0.5 * (M + M.T))
    if semi:
        if eig.min() < -1e-12 * max(1.0, float(np.abs(eig).max())):
            raise ParameterError(
                name, f"must be positive semi-definite (smallest eigenvalue {eig.min():.3g} < 0)"
            )
    elif eig.min() <= 0.0:
        raise ParameterError(
            name, f"must be symmetric positive definite (smallest eigenvalue {eig.min():.3g} <= 0)"
        )


def rigid_body_mass_matrix(mass: float, inertia_cg: ArrayLike, r_g: ArrayLike) -> Array:
    """Rigid-body mass matrix about the body origin (Fossen 2021, eq. 3.44).

    Parameters
    ----------
    mass : float
        Mass m > 0 (kg).
    inertia_cg : array_like, shape (3,) or (3, 3)
        Inertia about the CG in body axes (kg m²); a 3-vector is the diagonal.
    r_g : array_like, shape (3,)
        CG position in {B} (m).

    Returns
    -------
    ndarray, shape (6, 6)
        ``H(r_g)ᵀ blkdiag(m I, I_g) H(r_g)``.

    Raises
    ------
    ParameterError
        For a non-positive or non-finite mass, or an inertia that is not SPD.
    """
    if not (math.isfinite(mass) and mass > 0.0):
        raise ParameterError("mass", f"must be a finite number > 0 kg, got {mass!r}")
    Ig = np.array(inertia_cg, dtype=float)
    if Ig.shape == (3,):
        Ig = np.diag(Ig)
    Ig = _finite_array("inertia", Ig, (3, 3))
    _check_symmetric("inertia", Ig)
    _check_pd("inertia", Ig, semi=False)
    rg = _finite_array("r_g", r_g, (3,))
    M_cg = np.zeros((6, 6))
    M_cg[:3, :3] = mass * np.eye(3)
    M_cg[3:, 3:] = Ig
    H = Hmtrx(rg)
    return H.T @ M_cg @ H


@dataclass(frozen=True)
class CrossFlowDrag:
    """Cross-flow drag of a slender body of revolution by strip theory (Fossen 2021, §6.5.2).

    Each strip at x ∈ [−L/2, L/2] sees the cross-flow velocity (v + x r, w − x q) and feels
    ``−½ ρ D C_d |U_cf| (v_cf, w_cf) dx``, summed into sway, heave, pitch and yaw.

    Parameters
    ----------
    length : float
        Body length L (m).
    diameter : float
        Body diameter D (m).
    cd : float
        2-D cross-flow drag coefficient (Hoerner's curve gives about 1.2 for a circular section).
    rho : float
        Fluid density (kg/m³).
    n_strips : int
        Number of strips.
    scheme : {"midpoint", "fossen"}
        ``"midpoint"``: the midpoints of ``n_strips`` strips, cross-flow in sway and heave as above.
        ``"fossen"``: as Fossen's ``gnc.crossFlowDrag`` (PythonVehicleSimulator) integrates it:
        the ``n_strips + 1`` nodes x = −L/2 + i L/n (both ends included), each weighted L/n,
        the sway cross-flow v + x r alone, into sway and yaw only (SPEC §14.6).
    """

    length: float
    diameter: float
    cd: float = 1.2
    rho: float = 1026.0
    n_strips: int = 20
    scheme: str = "midpoint"
    _x: Array = field(init=False, repr=False, compare=False)
    _k: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("length", "diameter", "rho"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"crossflow.{name}", f"must be finite and > 0, got {v!r}")
        if not (math.isfinite(self.cd) and self.cd >= 0):
            raise ParameterError("crossflow.cd", f"must be finite and >= 0, got {self.cd!r}")
        if self.n_strips < 1:
            raise ParameterError("crossflow.n_strips", f"must be >= 1, got {self.n_strips}")
        if self.scheme not in ("midpoint", "fossen"):
            raise ParameterError(
                "crossflow.scheme", f"must be 'midpoint' or 'fossen', got {self.scheme!r}"
            )
        dx = self.length / self.n_strips
        x = -0.5 * self.length + dx * (np.arange(self.n_strips) + 0.5)
        x.setflags(write=False)
        object.__setattr__(self, "_x", x)
        object.__setattr__(self, "_k", 0.5 * self.rho * self.diameter * self.cd * dx)


@dataclass(frozen=True)
class HullLiftDrag:
    """Lift and drag of the hull as a wing at angle of attack α (Fossen's ``gnc.forceLiftDrag``).

    With U_r = ‖ν_r,1‖, α = atan2(w_r, u_r), AR = b² / S, C_Lα = π AR / (1 + √(1 + (AR/2)²)),
    C_L = C_Lα α, C_D = C_D0 + C_L² / (π e AR), F_D = ½ ρ U_r² S C_D, F_L = ½ ρ U_r² S C_L:
    X = −cos α F_D + sin α F_L, Z = −sin α F_D − cos α F_L (Beard and McLain 2012; SPEC §14.6).

    Parameters
    ----------
    span : float
        Wing span b (m); the hull diameter for REMUS 100.
    area : float
        Wing area S (m²).
    cd0 : float
        Parasitic drag coefficient C_D0 on S (>= 0).
    oswald : float
        Oswald efficiency e, in (0, 1].
    rho : float
        Fluid density (kg/m³).
    """

    span: float
    area: float
    cd0: float
    oswald: float = 0.7
    rho: float = 1026.0

    def __post_init__(self) -> None:
        for name in ("span", "area", "rho"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"lift_drag.{name}", f"must be finite and > 0, got {v!r}")
        if not (math.isfinite(self.cd0) and self.cd0 >= 0):
            raise ParameterError("lift_drag.cd0", f"must be finite and >= 0, got {self.cd0!r}")
        if not (math.isfinite(self.oswald) and 0.0 < self.oswald <= 1.0):
            raise ParameterError("lift_drag.oswald", f"must be in (0, 1], got {self.oswald!r}")

    @property
    def aspect_ratio(self) -> float:
        """AR = b² / S."""
        return self.span**2 / self.area

    @property
    def cl_alpha(self) -> float:
        """Lift slope C_Lα = π AR / (1 + √(1 + (AR/2)²)) (per rad)."""
        ar = self.aspect_ratio
        return math.pi * ar / (1.0 + math.sqrt(1.0 + (0.5 * ar) ** 2))


@dataclass(frozen=True)
class SpheroidHull:
    """The submerged prolate spheroid a sea's first-order loads act on (SPEC §22.2).

    Centred at the body origin with its axis along x_B.

    Parameters
    ----------
    a, b : float
        Semi-axes a > b > 0 (m): half the length and the radius.
    rho : float
        Water density (kg/m³).
    """

    a: float
    b: float
    rho: float = 1026.0

    def __post_init__(self) -> None:
        a, b, rho = float(self.a), float(self.b), float(self.rho)
        if not (math.isfinite(a) and math.isfinite(b) and 0.0 < b < a <= 1e4):
            raise ParameterError(
                "spheroid", f"semi-axes must be 0 < b < a <= 1e4 m, got {a!r}, {b!r}"
            )
        if not (math.isfinite(rho) and 0.0 < rho <= 1e5):
            raise ParameterError("spheroid.rho", f"must be in (0, 1e5] kg/m³, got {rho!r}")
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "rho", rho)


@dataclass(frozen=True)
class VehicleParams:
    """Frozen parameters of a 6-DoF vehicle, all expressed at the body origin in {B}.

    Parameters
    ----------
    name : str
        Human-readable name.
    M_RB : array_like, shape (6, 6)
        Rigid-body mass matrix (symmetric positive definite); see :func:`rigid_body_mass_matrix`.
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
        Diagonal of the input matrix Γ of SPEC §2 (entries 0 or 1).
    crossflow : CrossFlowDrag or None
        Optional strip-theory cross-flow drag.
    D_l_fade : array_like, shape (6,)
        Rates c_i >= 0 (s/m): row i of the linear damping acts as e^{−c_i U_r} D_l[i, :] ν_r, with
        U_r = ‖ν_r,1‖ (Fossen's ``remus100.py`` fades surge and sway with c = 3); zeros: no fading.
    lift_drag : HullLiftDrag or None
        Optional lift and drag of the hull at angle of attack.
    spheroid : SpheroidHull or None
        The submerged spheroid a sea's loads act on (None: waves cannot act on this vehicle).
    description : str
        Free text (source of the numbers, caveats).

    Notes
    -----
    ``M``, ``M_inv`` and ``D_l`` as a matrix are derived once at construction. Invalid values raise
    :class:`~vfoadr.errors.ParameterError` naming the field and the allowed range.
    """

    name: str
    M_RB: Array
    M_A: Array
    D_l: Array
    D_q: Array
    W: float
    B: float
    r_g: Array
    r_b: Array
    gamma: Array
    crossflow: CrossFlowDrag | None = None
    description: str = ""
    D_l_fade: Array = field(default_factory=lambda: np.zeros(6))
    lift_drag: HullLiftDrag | None = None
    spheroid: SpheroidHull | None = None
    M: Array = field(init=False, repr=False, compare=False)
    M_inv: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        M_RB = _finite_array("M_RB", self.M_RB, (6, 6))
        _check_symmetric("M_RB", M_RB)
        if M_RB[0, 0] <= 0:
            raise ParameterError("mass", f"must be > 0 kg, got M_RB[0,0] = {M_RB[0, 0]!r}")
        _check_pd("M_RB", M_RB, semi=False)
        M_A = _finite_array("M_A", self.M_A, (6, 6))
        _check_symmetric("M_A", M_A)
        _check_pd("M_A", M_A, semi=True)
        D_l = np.array(self.D_l, dtype=float)
        if D_l.shape == (6,):
            if np.any(D_l < 0):
                i = int(np.argmin(D_l))
                raise ParameterError(f"D_l[{i}]", f"linear damping must be >= 0, got {D_l[i]!r}")
            D_l = np.diag(D_l)
        D_l = _finite_array("D_l", D_l, (6, 6))
        _check_pd("D_l", D_l, semi=True)
        D_q = _finite_array("D_q", self.D_q, (6,))
        if np.any(D_q < 0):
            i = int(np.argmin(D_q))
            raise ParameterError(f"D_q[{i}]", f"quadratic damping must be >= 0, got {D_q[i]!r}")
        fade = _finite_array("D_l_fade", self.D_l_fade, (6,))
        if np.any(fade < 0):
            i = int(np.argmin(fade))
            raise ParameterError(f"D_l_fade[{i}]", f"fading rate must be >= 0 s/m, got {fade[i]!r}")
        fade.setflags(write=False)
        set_(self, "D_l_fade", fade)
        for nm in ("W", "B"):
            v = float(getattr(self, nm))
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(nm, f"must be a finite force >= 0 N, got {v!r}")
            set_(self, nm, v)
        gamma = _finite_array("gamma", self.gamma, (6,))
        if not np.all((gamma == 0.0) | (gamma == 1.0)):
            raise ParameterError("gamma", f"entries of Γ must be 0 or 1, got {gamma.tolist()}")
        M = M_RB + M_A
        _check_pd("M", M, semi=False)
        M.setflags(write=False)
        M_inv = np.linalg.inv(M)
        M_inv.setflags(write=False)
        set_(self, "M_RB", M_RB)
        set_(self, "M_A", M_A)
        set_(self, "D_l", D_l)
        set_(self, "D_q", D_q)
        set_(self, "r_g", _finite_array("r_g", self.r_g, (3,)))
        set_(self, "r_b", _finite_array("r_b", self.r_b, (3,)))
        set_(self, "gamma", gamma)
        set_(self, "M", M)
        set_(self, "M_inv", M_inv)

    @property
    def mass(self) -> float:
        """Rigid-body mass m (kg)."""
        return float(self.M_RB[0, 0])

    def with_(self, **changes: object) -> VehicleParams:
        """A copy with some fields replaced (validated again).

        Parameters
        ----------
        **changes
            Field names and new values.

        Returns
        -------
        VehicleParams
            The copy, validated as a new vehicle (M and M⁻¹ derived again).

        Raises
        ------
        ParameterError
            For an unknown field name or an invalid value.
        """
        fields = {
            k: getattr(self, k)
            for k in (
                "name",
                "M_RB",
                "M_A",
                "D_l",
                "D_q",
                "W",
                "B",
                "r_g",
                "r_b",
                "gamma",
                "crossflow",
                "description",
                "D_l_fade",
                "lift_drag",
                "spheroid",
            )
        }
        unknown = set(changes) - set(fields)
        if unknown:
            raise ParameterError(
                ", ".join(sorted(unknown)), f"unknown field; allowed: {sorted(fields)}"
            )
        fields.update(changes)
        return VehicleParams(**fields)


def kinetic_energy(params: VehicleParams, nu: ArrayLike) -> Array | float:
    """Kinetic energy ½ νᵀ M ν (J) of the body and its added fluid.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.
    nu : array_like, shape (..., 6)
        Body velocity (or a time series of them).

    Returns
    -------
    float or ndarray
        The energy (J): a float for one ν, else an array of shape ``nu.shape[:-1]``.
    """
    nu = np.asarray(nu, dtype=float)
    e = 0.5 * np.einsum("...i,ij,...j->...", nu, params.M, nu)
    return float(e) if np.ndim(e) == 0 else e
