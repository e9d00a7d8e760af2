"""The update rows H against finite differences of the measurement functions, written here.

An update adds Hᵀ R⁻¹ H to the information matrix: P⁺⁻¹ − P⁻¹ = Hᵀ R⁻¹ H exactly, whatever the
prior P (sequential scalar updates add their rows' information one by one). So the filter's H is
read off its covariance update and compared with H from central differences of y(x ⊕ δx), the
measurement function evaluated with scipy's rotations at the perturbed state
(p + δp, v + δv, R exp([δθ]×)). Also checked here: the innovation (y − h(x̂)) the update uses,
through the correction it makes with a known gain.
"""

import numpy as np
import pytest
from nav_synth import get_cov, set_cov
from scipy.spatial.transform import Rotation

from vfoadr.core import nav_eskf as nav
from vfoadr.core.measured import AGE, FRESH, N_MEASURED, ON, Y, raw_block
from vfoadr.core.nav_eskf_params import NavFilter

SIG = {"position": np.array([0.1, 0.2, 0.3]), "attitude": np.array([0.01, 0.02, 0.03])}
SIG["dvl"] = np.array([0.05, 0.04, 0.03])
SIG["depth"] = np.array([0.07])


def _y(name: str, x: np.ndarray) -> np.ndarray:
    """Measurement of the error-state perturbation x = (δp, δv, δθ, ...) of the nominal state."""
    p, v, rot = P0 + x[0:3], V0 + x[3:6], ROT0 * Rotation.from_rotvec(x[6:9])
    if name == "position":
        return p
    if name == "depth":
        return p[2:3]
    if name == "attitude":
        return rot.as_euler("ZYX")[::-1]
    return rot.as_matrix().T @ v


P0 = np.array([1.0, -2.0, 3.0])
V0 = np.array([1.2, -0.4, 0.3])
ROT0 = Rotation.from_euler("ZYX", [2.5, 0.4, -0.6])  # ψ, θ, φ: far from level


def _numeric_h(name: str) -> np.ndarray:
    eps = 1e-6
    y0 = _y(name, np.zeros(15))
    H = np.zeros((y0.size, 15))
    for j in range(15):
        d = np.zeros(15)
        d[j] = eps
        H[:, j] = (_y(name, d) - _y(name, -d)) / (2 * eps)
    return H


def _state(prior: np.ndarray, *, consider: bool = False) -> np.ndarray:
    ns = np.zeros(nav.STATE.size)
    ns[nav.S.POS : nav.S.POS + 3] = P0
    ns[nav.S.VEL : nav.S.VEL + 3] = V0
    x, y, z, w = ROT0.as_quat()
    ns[nav.S.QUAT : nav.S.QUAT + 4] = (w, x, y, z)
    ns[nav.S.CL] = 1.0
    ns[nav.S.MODE] = 1.0
    if consider:
        ns[nav.S.CONSIDER] = 1.0
    set_cov(ns, prior)
    return ns


UPDATES = {
    "position": nav._update_position,
    "depth": nav._update_depth,
    "attitude": nav._update_attitude,
    "dvl": nav._update_dvl,
}


@pytest.mark.parametrize("name", list(UPDATES))
def test_update_rows_are_the_jacobians(name: str) -> None:
    f = NavFilter(
        position_std=SIG["position"],
        attitude_std=SIG["attitude"],
        dvl_std=SIG["dvl"],
        depth_std=float(SIG["depth"][0]),
    )
    P = nav.pack(f)
    rng = np.random.default_rng(4)
    A = rng.standard_normal((15, 15))
    prior = A @ A.T / 15 + 0.1 * np.eye(15)
    H = _numeric_h(name)
    y_true = _y(name, np.zeros(15))
    eta = np.zeros(N_MEASURED)
    b = raw_block(name)
    eta[b + ON], eta[b + FRESH], eta[b + AGE] = 1.0, 1.0, 0.0
    eta[b + Y : b + Y + y_true.size] = y_true
    ns = _state(prior)
    UPDATES[name](P, 1, eta, ns)
    post = get_cov(ns)
    info = np.linalg.inv(post) - np.linalg.inv(prior)
    Rinv = np.diag(1.0 / SIG[name] ** 2)
    np.testing.assert_allclose(info, H.T @ Rinv @ H, rtol=1e-6, atol=1e-6 * np.abs(info).max())
    # a measurement equal to h(x̂) corrects nothing; an offset one corrects by the gain
    np.testing.assert_allclose(ns[nav.S.POS : nav.S.POS + 3], P0, atol=1e-12)
    off = rng.normal(scale=SIG[name])
    eta[b + Y : b + Y + y_true.size] = y_true + off
    ns = _state(prior)
    UPDATES[name](P, 1, eta, ns)
    K = prior @ H.T @ np.linalg.inv(H @ prior @ H.T + np.diag(SIG[name] ** 2))
    dx = K @ off
    np.testing.assert_allclose(ns[nav.S.POS : nav.S.POS + 3], P0 + dx[0:3], atol=1e-9)
    np.testing.assert_allclose(ns[nav.S.VEL : nav.S.VEL + 3], V0 + dx[3:6], atol=1e-9)
    np.testing.assert_allclose(ns[nav.S.BA : nav.S.BA + 3], dx[9:12], atol=1e-9)
    np.testing.assert_allclose(ns[nav.S.BG : nav.S.BG + 3], dx[12:15], atol=1e-9)
    w, x, y, z = ns[nav.S.QUAT : nav.S.QUAT + 4]
    dth = (ROT0.inv() * Rotation.from_quat([x, y, z, w])).as_rotvec()
    np.testing.assert_allclose(dth, dx[6:9], atol=1e-3 * np.abs(dx[6:9]).max() + 1e-12)
    # the NIS record: the vector innovation's rᵀ S⁻¹ r, with its dof
    S = H @ prior @ H.T + np.diag(SIG[name] ** 2)
    c = nav.CHANNEL_NIS.index(name)
    rec = ns[nav.S.NIS + 3 * c : nav.S.NIS + 3 * c + 3]
    np.testing.assert_allclose(rec, [off @ np.linalg.solve(S, off), y_true.size, 1.0], rtol=1e-9)


def test_attitude_innovation_wraps() -> None:
    """A heading sample 2π away from the estimate is the same heading: no correction."""
    P = nav.pack(NavFilter(attitude_std=SIG["attitude"]))
    eta = np.zeros(N_MEASURED)
    b = raw_block("attitude")
    eta[b + ON], eta[b + FRESH] = 1.0, 1.0
    eta[b + Y : b + Y + 3] = _y("attitude", np.zeros(15)) + np.array([2 * np.pi, 0.0, -2 * np.pi])
    ns = _state(np.eye(15) * 0.01)
    UPDATES["attitude"](P, 1, eta, ns)
    w, x, y, z = ns[nav.S.QUAT : nav.S.QUAT + 4]
    dth = (ROT0.inv() * Rotation.from_quat([x, y, z, w])).as_rotvec()
    assert np.abs(dth).max() < 1e-12
    assert ns[nav.S.NIS + 6] < 1e-20
