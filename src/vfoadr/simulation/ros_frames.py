"""World and body frames of ROS (REP 103/105: ENU world, FLU body) and of vfoadr (NED, FRD).

vfoadr works in a north-east-down world frame {G} and a forward-right-down body frame {B}
(Fossen), with the attitude as ZYX Euler angles (φ, θ, ψ). ROS messages carry an east-north-up
world frame (``map``/``odom``) and a forward-left-up body frame (``base_link``), with the
attitude as a unit quaternion (x, y, z, w). SPEC §13 states the conversions:

* world vectors: ``p_NED = T p_ENU`` with ``T = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]`` (x and y
  swapped, z negated); T is its own inverse;
* body vectors (velocities, forces, torques): ``v_FRD = B v_FLU`` with ``B = diag(1, -1, -1)``,
  its own inverse too;
* attitude: ``R_NED←FRD = T R_ENU←FLU B``, as quaternions ``q_NED = q_T ⊗ q_ENU ⊗ q_B`` with
  ``q_T`` the half-turn about (1, 1, 0)/√2 and ``q_B`` the half-turn about x.

A level vehicle heading north has ψ = 0 in NED and yaw +π/2 in ENU; ψ_NED = π/2 − ψ_ENU in
general for level attitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError

__all__ = [
    "CONVENTIONS",
    "Frames",
    "body_flip",
    "euler_from_quaternion",
    "quaternion_from_euler",
    "quaternion_multiply",
    "quaternion_ned_from_enu",
    "world_swap",
]

Array = NDArray[np.float64]

#: Frame conventions of the messages: ``enu`` (ROS REP 103: ENU world, FLU body) or ``ned``
#: (the messages already carry NED world and FRD body, as some marine stacks do).
CONVENTIONS = ("enu", "ned")

_H = math.sqrt(0.5)
#: q_T: the half-turn about (1, 1, 0)/√2 taking ENU axes to NED axes, (x, y, z, w).
Q_T = (_H, _H, 0.0, 0.0)
#: q_B: the half-turn about x taking FRD axes to FLU axes, (x, y, z, w).
Q_B = (1.0, 0.0, 0.0, 0.0)


def quaternion_multiply(a: ArrayLike, b: ArrayLike) -> Array:
    """Hamilton product a ⊗ b of quaternions stored (x, y, z, w).

    Parameters
    ----------
    a, b : array_like, shape (4,)
        Quaternions (x, y, z, w), left and right factor.

    Returns
    -------
    ndarray, shape (4,)
        The product (x, y, z, w); a unit quaternion when both factors are.
    """
    ax, ay, az, aw = np.asarray(a, dtype=float)
    bx, by, bz, bw = np.asarray(b, dtype=float)
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quaternion_from_euler(phi: float, theta: float, psi: float) -> Array:
    """Unit quaternion (x, y, z, w) of R = Rz(ψ) Ry(θ) Rx(φ) (the rotation of SPEC §1).

    Parameters
    ----------
    phi, theta, psi : float
        ZYX Euler angles (rad).

    Returns
    -------
    ndarray, shape (4,)
        The unit quaternion (x, y, z, w) of the same rotation (w may be negative).
    """
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return np.array(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ]
    )


def euler_from_quaternion(q: ArrayLike) -> Array:
    """ZYX Euler angles (φ, θ, ψ) of a quaternion (x, y, z, w); normalised first.

    Parameters
    ----------
    q : array_like, shape (4,)
        Any non-zero quaternion (the sign does not matter).

    Returns
    -------
    ndarray, shape (3,)
        φ, ψ in (−π, π], θ in [−π/2, π/2].

    Raises
    ------
    ParameterError
        For a zero or non-finite quaternion.
    """
    x, y, z, w = np.asarray(q, dtype=float).reshape(4)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(n) or n < 1e-9:
        raise ParameterError("orientation", f"must be a non-zero finite quaternion, got {q!r}")
    x, y, z, w = x / n, y / n, z / n, w / n
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.array([phi, theta, psi])


def quaternion_ned_from_enu(q: ArrayLike) -> Array:
    """The attitude q_NED←FRD of an attitude q_ENU←FLU, or back (the map is its own inverse).

    Parameters
    ----------
    q : array_like, shape (4,)
        (x, y, z, w).

    Returns
    -------
    ndarray, shape (4,)
        ``q_T ⊗ q ⊗ q_B`` (the same rotation, up to the quaternion's sign, either way).
    """
    return quaternion_multiply(quaternion_multiply(Q_T, q), Q_B)


def world_swap(p: ArrayLike) -> Array:
    """A world vector between ENU and NED: (x, y, z) → (y, x, −z), either way.

    Parameters
    ----------
    p : array_like, shape (3,)
        A vector in the world frame, ENU or NED.

    Returns
    -------
    ndarray, shape (3,)
        The same vector in the other convention, (y, x, −z).
    """
    x, y, z = np.asarray(p, dtype=float).reshape(3)
    return np.array([y, x, -z])


def body_flip(v: ArrayLike) -> Array:
    """A body 6-vector (twist or wrench) between FLU and FRD: y, z components negated.

    Parameters
    ----------
    v : array_like, shape (6,)
        [linear (3), angular (3)], or [force (3), torque (3)].

    Returns
    -------
    ndarray, shape (6,)
        A copy with entries 1, 2, 4 and 5 negated.
    """
    a = np.array(v, dtype=float).reshape(6)
    a[[1, 2, 4, 5]] *= -1.0
    return a


@dataclass(frozen=True)
class Frames:
    """The frame convention of the messages and the conversions to and from vfoadr's η.

    Parameters
    ----------
    convention : {"enu", "ned"}
        ``enu``: messages in ROS REP 103/105 frames (ENU world, FLU body); ``ned``: messages
        already in NED world and FRD body.
    world_frame : str
        ``header.frame_id`` of poses (``map`` by default).
    body_frame : str
        ``child_frame_id`` of odometry and ``header.frame_id`` of wrenches (``base_link``).
    """

    convention: str = "enu"
    world_frame: str = "map"
    body_frame: str = "base_link"

    def __post_init__(self) -> None:
        if self.convention not in CONVENTIONS:
            raise ParameterError(
                "frames", f"must be one of {', '.join(CONVENTIONS)}, got {self.convention!r}"
            )
        for name in ("world_frame", "body_frame"):
            value = getattr(self, name)
            if not value or not value.isprintable() or any(c.isspace() for c in value):
                raise ParameterError(
                    name, f"must be a non-empty frame id without spaces, got {value!r}"
                )

    def eta_from_pose(self, position: ArrayLike, orientation: ArrayLike) -> Array:
        """vfoadr's η = [x, y, z, φ, θ, ψ] (NED, FRD) from a message pose.

        Parameters
        ----------
        position : array_like, shape (3,)
            Position in the message's world frame (m; ENU for ``enu``, NED for ``ned``).
        orientation : array_like, shape (4,)
            Quaternion (x, y, z, w).

        Returns
        -------
        ndarray, shape (6,)
            η = [x, y, z, φ, θ, ψ] in NED (m) with ZYX Euler angles of the FRD body (rad).
        """
        p = np.asarray(position, dtype=float).reshape(3)
        q = np.asarray(orientation, dtype=float).reshape(4)
        if self.convention == "enu":
            p, q = world_swap(p), quaternion_ned_from_enu(q)
        return np.concatenate([p, euler_from_quaternion(q)])

    def pose_from_eta(self, eta: ArrayLike) -> tuple[Array, Array]:
        """Message position and quaternion (x, y, z, w) of vfoadr's η.

        Parameters
        ----------
        eta : array_like, shape (6,)
            vfoadr's η = [x, y, z, φ, θ, ψ] (NED, m; ZYX Euler angles, rad).

        Returns
        -------
        position : ndarray, shape (3,)
            Position in the message's world frame (m).
        orientation : ndarray, shape (4,)
            Quaternion (x, y, z, w) of the message's body frame, with w ≥ 0.
        """
        e = np.asarray(eta, dtype=float).reshape(6)
        p, q = e[:3].copy(), quaternion_from_euler(e[3], e[4], e[5])
        if self.convention == "enu":
            p, q = world_swap(p), quaternion_ned_from_enu(q)
        return p, (q if q[3] >= 0.0 else -q)

    def body_to_message(self, v: ArrayLike) -> Array:
        """A body 6-vector (FRD) as the message carries it (FLU for ``enu``).

        Parameters
        ----------
        v : array_like, shape (6,)
            A twist [linear (3), angular (3)] or wrench [force (3), torque (3)] in FRD.

        Returns
        -------
        ndarray, shape (6,)
            The vector in the message's body frame (a copy).
        """
        return body_flip(v) if self.convention == "enu" else np.array(v, dtype=float).reshape(6)

    def body_from_message(self, v: ArrayLike) -> Array:
        """A body 6-vector of a message as vfoadr's FRD.

        Parameters
        ----------
        v : array_like, shape (6,)
            A twist or wrench in the message's body frame (FLU for ``enu``).

        Returns
        -------
        ndarray, shape (6,)
            The vector in FRD (a copy).
        """
        return self.body_to_message(v)
