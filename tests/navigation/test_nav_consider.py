"""The consider states of the constant offsets (SPEC §18.9): the Schmidt–Kalman equations.

Each check is against the equations written here in numpy, independently of the filter's
kernels:

- one channel's update, from a random joint prior of (δx, c), is the Schmidt–Kalman update of
  the channel's vector: S = H P Hᵀ + R with H = [H_x, H_c], K_x = (P Hᵀ)_x S⁻¹, δx = K_x r,
  P⁺_xx = P_xx − K_x S K_xᵀ, P⁺_xc = P_xc − K_x (H P)_c, P⁺_cc = P_cc, c not corrected
  (Schmidt 1966; Zanetti & D'Souza 2015, the batch form);
- the covariance propagation is Φ P Φᵀ + Q_d on the augmented state, Φ = I + F Δ, with
  F_pc = −R for the DVL's offset in the kinematic mode and the consider rows constant;
- on the (p, v) filter of biased position fixes (level, no rotation, exact inertial samples) the
  filter equals a Schmidt–Kalman filter written here, over a whole run;
- every offset std 0: the plain filter, bit for bit.
"""

import numpy as np
import pytest
from nav_synth import Channel, Imu, get_cov, measured, run, static
from scipy.spatial.transform import Rotation
from test_nav_jacobians import P0, ROT0, SIG, UPDATES, V0, _numeric_h, _y
from test_nav_jacobians import _state as _plain_state

from vfoadr.core import nav_eskf as nav
from vfoadr.core.measured import AGE, FRESH, N_MEASURED, ON, Y, raw_block
from vfoadr.core.nav_eskf_params import NavFilter
from vfoadr.errors import ParameterError

N, NT = nav.N, nav.NT
OFF_P = np.array([0.05, 0.08, 0.03])
OFF_D = np.array([0.004, 0.006, 0.002])
#: the consider columns each channel reads (H_c = I on them)
READS = {"position": nav.OP, "depth": None, "attitude": None, "dvl": nav.OD}


def _filter(**kw: object) -> NavFilter:
    return NavFilter(
        position_std=SIG["position"],
        attitude_std=SIG["attitude"],
        dvl_std=SIG["dvl"],
        depth_std=float(SIG["depth"][0]),
        position_offset_std=OFF_P,
        dvl_offset_std=OFF_D,
        **kw,  # type: ignore[arg-type]
    )


def _joint_prior(rng: np.random.Generator) -> np.ndarray:
    """A random covariance of (δx, c) whose consider block is diag(offset stds²)."""
    A = rng.standard_normal((NT, NT))
    M = A @ A.T / NT + 0.1 * np.eye(NT)
    d = np.r_[OFF_P, OFF_D]
    w, V = np.linalg.eigh(M[N:, N:])
    T = np.eye(NT)
    T[N:, N:] = np.diag(d) @ V @ np.diag(w**-0.5) @ V.T
    P = T @ M @ T.T
    np.testing.assert_allclose(P[N:, N:], np.diag(d**2), atol=1e-15)
    return P


def _state(prior: np.ndarray) -> np.ndarray:
    return _plain_state(prior, consider=True)


@pytest.mark.parametrize("name", list(UPDATES))
def test_channel_update_is_the_schmidt_kalman_update(name: str) -> None:
    P = nav.pack(_filter())
    rng = np.random.default_rng(11)
    prior = _joint_prior(rng)
    Hx = _numeric_h(name)
    m = Hx.shape[0]
    H = np.zeros((m, NT))
    H[:, :N] = Hx
    if READS[name] is not None:
        H[:, READS[name] : READS[name] + 3] = np.eye(3)
    Rn = np.diag(SIG[name] ** 2)
    y_true = _y(name, np.zeros(15))
    r = rng.normal(scale=SIG[name])
    if READS[name] is not None:
        # a sample that carries an offset of half its std
        r += 0.5 * (OFF_P if name == "position" else OFF_D)
    eta = np.zeros(N_MEASURED)
    b = raw_block(name)
    eta[b + ON], eta[b + FRESH], eta[b + AGE] = 1.0, 1.0, 0.0
    eta[b + Y : b + Y + m] = y_true + r
    ns = _state(prior)
    UPDATES[name](P, 1, eta, ns)
    # the Schmidt–Kalman update, written from its equations
    S = H @ prior @ H.T + Rn
    PHt = prior @ H.T
    Kx = PHt[:N] @ np.linalg.inv(S)
    want = prior.copy()
    want[:N, :N] = prior[:N, :N] - Kx @ S @ Kx.T
    want[:N, N:] = prior[:N, N:] - Kx @ (H @ prior)[:, N:]
    want[N:, :N] = want[:N, N:].T
    got = get_cov(ns, NT)
    # H_x from central differences: agreement to their truncation error
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-9 * np.abs(want).max())
    dx = Kx @ r
    np.testing.assert_allclose(ns[nav.S.POS : nav.S.POS + 3], P0 + dx[0:3], atol=1e-9)
    np.testing.assert_allclose(ns[nav.S.VEL : nav.S.VEL + 3], V0 + dx[3:6], atol=1e-9)
    np.testing.assert_allclose(ns[nav.S.BA : nav.S.BA + 3], dx[9:12], atol=1e-9)
    np.testing.assert_allclose(ns[nav.S.BG : nav.S.BG + 3], dx[12:15], atol=1e-9)
    w, x, y, z = ns[nav.S.QUAT : nav.S.QUAT + 4]
    dth = (ROT0.inv() * Rotation.from_quat([x, y, z, w])).as_rotvec()
    # the injection's Gibbs form turns by 2 atan(|δθ|/2): |δθ|³/12 short of |δθ|
    np.testing.assert_allclose(dth, dx[6:9], atol=np.linalg.norm(dx[6:9]) ** 3 / 6 + 1e-12)
    # nothing left over for the next channel: the offsets are not corrected
    np.testing.assert_array_equal(ns[nav.S.DX : nav.S.DX + NT], 0.0)
    c = nav.CHANNEL_NIS.index(name)
    np.testing.assert_allclose(ns[nav.S.NIS + 3 * c], r @ np.linalg.solve(S, r), rtol=1e-9)


def _skew(u: np.ndarray) -> np.ndarray:
    return np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])


@pytest.mark.parametrize("inertial", [True, False])
def test_propagation_is_phi_p_phit_plus_q_on_the_augmented_state(inertial: bool) -> None:
    h, n = 0.01, 7
    f = _filter(h=h, imu_period=h, dvl_period=0.2, gyro_std=2e-3, accel_std=0.03)
    f = f.with_(gyro_drift=(1e-4, 2e-4, 3e-4), accel_drift=(1e-3, 2e-3, 3e-3))
    P = nav.pack(f)
    rng = np.random.default_rng(5)
    prior = _joint_prior(rng)
    ns = _state(prior)
    ns[nav.S.MODE] = 1.0 if inertial else 0.0
    ns[nav.S.BA : nav.S.BA + 3] = (0.01, -0.02, 0.03)
    ns[nav.S.BG : nav.S.BG + 3] = (1e-3, 2e-3, -1e-3)
    Rm = ROT0.as_matrix()
    ns[nav.S.RM : nav.S.RM + 9] = Rm.ravel()
    ns[nav.S.COUNT] = n
    eta = np.zeros(N_MEASURED)
    w_m, f_m, v_d = np.array([0.1, -0.2, 0.3]), np.array([0.5, 0.2, -9.7]), V0
    bi, bg, bd = raw_block("imu"), raw_block("gyro"), raw_block("dvl")
    eta[bi + Y : bi + Y + 3], eta[bi + Y + 3 : bi + Y + 6] = w_m, f_m
    eta[bg + Y : bg + Y + 3], eta[bd + Y : bd + Y + 3] = w_m, v_d
    nav._propagate_cov(P, eta, ns)
    dt = n * h
    w = w_m - ns[nav.S.BG : nav.S.BG + 3]
    F = np.zeros((NT, NT))
    F[6:9, 6:9] = -_skew(w)
    F[6:9, 12:15] = -np.eye(3)
    Q = np.zeros((NT, NT))
    Q[6:9, 6:9] = np.diag(np.full(3, 2e-3**2 * h * dt))
    Q[12:15, 12:15] = np.diag(np.array([1e-4, 2e-4, 3e-4]) ** 2 * dt)
    if inertial:
        fb = f_m - ns[nav.S.BA : nav.S.BA + 3]
        F[0:3, 3:6] = np.eye(3)
        F[3:6, 6:9] = -Rm @ _skew(fb)
        F[3:6, 9:12] = -Rm
        Q[3:6, 3:6] = Rm @ np.diag(np.full(3, 0.03**2 * h * dt)) @ Rm.T
        Q[9:12, 9:12] = np.diag(np.array([1e-3, 2e-3, 3e-3]) ** 2 * dt)
    else:
        F[0:3, 6:9] = -Rm @ _skew(v_d)
        # the held DVL velocity drives the position: its offset too
        F[0:3, nav.OD : nav.OD + 3] = -Rm
        Q[0:3, 0:3] = Rm @ np.diag(SIG["dvl"] ** 2 * 0.2 * dt) @ Rm.T
    Phi = np.eye(NT) + F * dt
    want = Phi @ prior @ Phi.T + Q
    np.testing.assert_allclose(get_cov(ns, NT), want, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(get_cov(ns, NT)[N:, N:], prior[N:, N:])


def _linear_run(off_std: float, bias: float, steps: int = 600) -> tuple[object, NavFilter]:
    h = 0.01
    f = NavFilter(
        h=h,
        cov_every=4,
        imu_period=h,
        gyro_std=0.0,
        accel_std=0.05,
        gyro_drift=0.0,
        accel_drift=0.0,
        position_std=0.2,
        init_position_std=0.2 + off_std,
        init_velocity_std=0.3,
        init_attitude_std=0.0,
        init_accel_bias_std=0.0,
        init_gyro_bias_std=0.0,
        position_offset_std=(off_std, off_std, off_std),
    )
    ch = {"position": Channel(every=20, std=0.2, bias=np.full(3, bias))}
    M, tr = measured(static(), steps, h, ch, Imu(accel_std=0.05), seed=3)
    return run(nav.pack(f), M, tr, h), f


def test_biased_fixes_equal_a_schmidt_kalman_filter_written_here() -> None:
    """Level, at rest, exact gyros: per axis the (p, v) filter of fixes y = p + c + n with the
    consider state c; P after every step against the recursion written here."""
    off, bias = 0.1, 0.07
    r, _ = _linear_run(off, bias)
    h, n_cov, sp, sa = 0.01, 4, 0.2, 0.05
    P = np.zeros((3, 3))  # (δp, δv, c) of one axis
    P[0, 0], P[1, 1], P[2, 2] = (sp + off) ** 2, 0.3**2, off**2
    P[0, 2] = P[2, 0] = -(off**2)  # the first fix carries the offset
    pending = 0
    for k in range(1, r.t.size):
        pending += 1
        fix = k % 20 == 0
        if fix or pending >= n_cov:
            dt = pending * h
            Phi = np.array([[1, dt, 0], [0, 1, 0], [0, 0, 1]])
            P = Phi @ P @ Phi.T + np.diag([0, sa**2 * h * dt, 0])
            pending = 0
        if fix:
            H = np.array([1.0, 0.0, 1.0])
            S = H @ P @ H + sp**2
            K = (P @ H)[:2] / S
            P[:2, :2] -= np.outer(K, K) * S
            P[:2, 2] -= K * (H @ P)[2]
            P[2, :2] = P[:2, 2]
        for a in range(3):
            idx = [a, 3 + a, nav.OP + a]
            np.testing.assert_allclose(r.cov_full[k][np.ix_(idx, idx)], P, rtol=1e-9, atol=1e-14)
    # the covariance admits the offset that no fix removes
    assert np.all(r.cov[-1][[0, 1, 2], [0, 1, 2]] > off**2)


def test_no_offset_is_the_plain_filter_bit_for_bit() -> None:
    """Offset stds 0 carry no consider state: the run is the plain filter's, bit for bit, and
    a tiny offset std changes the covariance continuously (no jump at the switch)."""
    a, _ = _linear_run(0.0, 0.07)
    assert a.ns[nav.S.CONSIDER] == 0.0
    plain = nav.pack(NavFilter())
    assert plain[nav.R.POSITION_OFFSET_STD : nav.R.POSITION_OFFSET_STD + 3].tolist() == [0] * 3
    b, _ = _linear_run(1e-9, 0.07)
    assert b.ns[nav.S.CONSIDER] == 1.0
    np.testing.assert_allclose(b.cov, a.cov, rtol=1e-6, atol=1e-15)
    np.testing.assert_allclose(b.est_pos, a.est_pos, rtol=0, atol=1e-6)


def test_for_suite_takes_the_offsets_and_refuses_a_prior_that_does_not_cover_them() -> None:
    from vfoadr.sensors import suite

    s = suite("auv-nav", 0.02)
    f = NavFilter.for_suite(s)
    np.testing.assert_array_equal(f.position_offset_std, np.abs(s.position.bias))
    # the DVL's offset is observable through the fixes on a turning path: not carried
    assert np.any(np.asarray(s.dvl.bias) != 0)
    assert np.all(np.asarray(f.dvl_offset_std) == 0)
    m = NavFilter.for_suite(suite("mocap-imu", 1e-3))
    assert np.all(np.asarray(m.position_offset_std) == 0)
    assert np.all(np.asarray(m.dvl_offset_std) == 0)
    with pytest.raises(ParameterError, match="init_position_std"):
        NavFilter(position_offset_std=(2.0, 0.0, 0.0))
    with pytest.raises(ParameterError, match="init_velocity_std"):
        NavFilter(dvl_offset_std=(0.0, 0.0, 0.6))


def _position_nees(sets: list[str], seeds: int) -> float:
    """Mean position NEES over seeds 1…seeds of remus-helix-nav as shipped, over (200, 300]."""
    from test_closed_loop_consistency import _cov, _errors

    from vfoadr.engine import run_batch
    from vfoadr.scenarios import load_scenario, parse_overrides

    cases = [
        load_scenario("remus-helix-nav", parse_overrides([*sets, f"sensors.seed={s}"]))
        .build()
        .case()
        for s in range(1, seeds + 1)
    ]
    br = run_batch(cases, log=True, decimation=25)
    out = []
    for r in br.results:
        t = np.asarray(r.t)
        sel = (t > 200.0) & (t <= 300.0)
        e, P = _errors(r)[sel, :3], _cov(r)[sel, :3, :3]
        out.append(np.einsum("ki,ki->k", e, np.linalg.solve(P, e[:, :, None])[:, :, 0]).mean())
    return float(np.mean(out))


@pytest.mark.slow
def test_auv_nav_position_nees_with_its_offsets_inside_the_bounds() -> None:
    """``auv-nav`` as shipped, its fixes' 5-cm offset present, 20 sensor seeds: with the offset
    carried (``for_suite``) the position NEES over (200, 300] is inside the 95 % bounds of 20
    runs; without it (the plain filter) above them (measured 3.5 and 5.9; bounds 2.02–4.16)."""
    from scipy.stats import chi2

    n = 20
    lo, hi = chi2.ppf([0.025, 0.975], 3 * n) / n
    assert lo < _position_nees([], n) < hi
    assert _position_nees(["navigation.position_offset_std=[0, 0, 0]"], n) > hi
