"""The baseline controllers (GVF, ALOS) in the unchanged closed loop.

Each follows a straight line and a circle from an offset start (REMUS 100, ideal τ, h = 0.05 s;
GVF also on the paper airship, h = 1 ms, where Γ actuates roll); ALOS's crab-angle estimate
converges to the sideslip a constant cross current imposes; compiled and ``VFOADR_JIT=0`` runs
agree.

Crab angle by hand: on a straight line along x with a constant current V_c along y, in steady
state r = 0 and no sway force acts, so the water-relative sway v_r = v − V_c cos ψ is zero;
the ground velocity points along x, u sin ψ + v cos ψ = 0, and the surge PI holds u = u_d.
With β = −ψ (course 0 = ψ + β): u_d sin β = V_c cos² β, i.e.
sin β = (√(u_d² + 4V_c²) − u_d)/(2V_c).
"""

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from vfoadr.core.alos import AlosParams
from vfoadr.core.autopilots import AutopilotParams
from vfoadr.core.gvf import GvfParams
from vfoadr.engine import Case, Components, run_batch, run_case
from vfoadr.environment import ConstantCurrent, Environment
from vfoadr.paths import circle, line
from vfoadr.paths.twin import ParametricTwin, trace_twin
from vfoadr.vehicles import paper_airship, remus100

pytestmark = pytest.mark.slow  # closed-loop runs: CI's second step

GVF = Components(controller="vfoadr.core.gvf")
ALOS = Components(controller="vfoadr.core.alos")
U_D = 1.5
NU0 = (U_D, 0, 0, 0, 0, 0)
# one path object each, so every test of a controller on it shares one compiled loop
LINE = line()
CIRCLE = circle(radius=20.0, depth=5.0)
LINE_START = (0.0, 5.0, 3.0, 0.0, 0.0, 0.3)
CIRCLE_START = (25.0, 0.0, 0.0, 0.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def remus():
    return remus100()


@pytest.fixture(scope="module")
def auto(remus):
    return AutopilotParams.for_vehicle(remus, speed=U_D)


@pytest.fixture(scope="module")
def twins():
    line_twin = ParametricTwin.from_waypoints([[-10.0, 0.0, 0.0], [400.0, 0.0, 0.0]])
    circle_twin = trace_twin(CIRCLE, (20.0, 0.0, 5.0), length=200.0, ds=0.5)
    assert circle_twin.closed
    return {"line": line_twin, "circle": circle_twin}


def _gvf(auto, **kw):
    return GvfParams(h=0.05, u_d=U_D, k1=0.2, k2=0.2, autopilot=auto, **kw)


def _alos(auto, twin, **kw):
    return AlosParams(twin=twin, h=0.05, u_d=U_D, delta_h=10.0, delta_v=10.0, autopilot=auto, **kw)


def _late(r, t0):
    return r.t >= t0


@pytest.mark.parametrize(
    ("name", "path", "start"), [("line", LINE, LINE_START), ("circle", CIRCLE, CIRCLE_START)]
)
def test_gvf_converges_to_the_path_on_remus(remus, auto, name, path, start):
    p = _gvf(auto, crab=1.0)
    r = run_case(Case(remus, path, p, start, NU0, 120.0, components=GVF), decimation=10)
    ep = r["e_p"]
    assert np.abs(ep[0]).max() > 3.0  # an offset start
    # both surfaces are (close to) distances here: within 1 cm over the last 20 s
    late = _late(r, 100.0)
    assert np.abs(ep[late]).max() < 0.01, np.abs(ep[late]).max(axis=0)
    # moving along the path at the commanded speed, in its direction (σ = +1)
    assert np.abs(r["nu"][late, 0] - U_D).max() < 0.01
    assert np.all(np.abs(r["e_o"][late, 2]) < 0.1)
    # errors to the field's own angles (logged), and to the tangent (along +x for the line)
    eta, g = r["eta"], r["gvf"]
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    np.testing.assert_allclose(r["e_aux"][:, 0], g[:, 1] - eta[:, 4], atol=1e-12)
    np.testing.assert_allclose(wrap(r["e_aux"][:, 1] - (g[:, 0] - eta[:, 5])), 0, atol=1e-12)
    if name == "line":
        np.testing.assert_allclose(r["e_o"], np.c_[-eta[:, 3:5], wrap(-eta[:, 5])], atol=1e-12)


def test_gvf_plain_course_leaves_the_turn_offset_that_crab_compensation_removes(remus, auto):
    plain = run_case(
        Case(remus, CIRCLE, _gvf(auto), CIRCLE_START, NU0, 120.0, components=GVF),
        decimation=10,
    )
    late = _late(plain, 100.0)
    # ψ_d = course of the field (the default): the hull's sideslip in the turn puts it outside
    # the circle, at a steady offset
    assert plain["e_p"][late, 0].min() > 0.1
    assert np.ptp(plain["e_p"][late, 0]) < 0.01
    assert np.abs(plain["e_p"][late, 1]).max() < 0.01


def test_gvf_on_the_airship_with_roll_held():
    v = paper_airship()
    u_d = 0.3
    ap = AutopilotParams.for_vehicle(v, speed=u_d)
    p = GvfParams(h=1e-3, u_d=u_d, k1=0.5, k2=0.5, autopilot=ap)
    start = (0.0, 1.0, 0.5, 0.1, 0.0, 0.2)
    case = Case(v, LINE, p, start, (u_d, 0, 0, 0, 0, 0), 80.0, components=GVF)
    r = run_case(case, decimation=100)
    late = _late(r, 75.0)
    assert np.abs(r["e_p"][late]).max() < 0.01, np.abs(r["e_p"][late]).max(axis=0)
    assert np.abs(r["eta"][late, 3]).max() < 1e-3  # roll PD (Γ₄ = 1)
    assert np.abs(r["tau"][:, 3]).max() > 0.0


@pytest.mark.parametrize(
    ("name", "path", "start"), [("line", LINE, LINE_START), ("circle", CIRCLE, CIRCLE_START)]
)
def test_alos_converges_to_the_curve_on_remus(remus, auto, twins, name, path, start):
    p = _alos(auto, twins[name], gamma_h=0.004, gamma_v=0.004)
    r = run_case(Case(remus, path, p, start, NU0, 160.0, components=ALOS), decimation=10)
    a = r["alos"]
    assert a[0, 1] > 5.0  # distance to the curve at the start
    late = _late(r, 145.0)  # PVS's hull (1-s yaw damping, faded sway) settles the line by 145 s
    assert a[late, 1].max() < 0.01, a[late, 1].max()
    # the curve and the level surfaces agree: e_p of the case's path is as small
    assert np.abs(r["e_p"][late]).max() < 0.01
    # s* advances at about the speed
    ds = np.diff(a[late, 0]) / np.diff(r.t[late])
    assert np.abs(ds - U_D).max() < 0.05


def test_alos_crab_estimate_converges_to_the_sideslip_of_a_cross_current(remus, auto, twins):
    vc = 0.3
    env = Environment(current=ConstantCurrent([0.0, vc, 0.0]))
    p = _alos(auto, twins["line"], gamma_h=0.004, gamma_v=0.004)
    case = Case(remus, LINE, p, (0.0,) * 6, NU0, 250.0, env=env, components=ALOS)
    r = run_case(case, decimation=10)
    beta = math.asin((math.sqrt(U_D**2 + 4 * vc**2) - U_D) / (2 * vc))  # module notes
    a = r["alos"]
    assert a[-1, 5] == pytest.approx(beta, abs=2e-3)
    assert abs(a[-1, 3]) < 0.01  # y_e → 0
    # the heading is the crab angle off the path, and α̂ stays 0 (no vertical current)
    assert -r["eta"][-1, 5] == pytest.approx(beta, abs=2e-3)
    assert abs(a[-1, 6]) < 1e-3


def test_alos_follows_a_3d_waypoint_list_through_its_twin(remus, auto):
    # legs: level, descending 20 m over 128 m, climbing 10 m over 80 m (corners as knots)
    wp = [[0, 0, 0], [120, 0, 0], [220, 80, 20], [300, 80, 10]]
    twin = ParametricTwin.from_waypoints(wp)
    p = _alos(auto, twin, gamma_h=0.004, gamma_v=0.004)
    r = run_case(
        Case(remus, LINE, p, (0, 4, 2, 0, 0, 0), NU0, 220.0, components=ALOS), decimation=20
    )
    a = r["alos"]
    for t_end, leg in ((80.0, 0), (160.0, 1), (220.0, 2)):  # just before each leg's end
        k = int(np.searchsorted(r.t, t_end))
        d = np.subtract(wp[leg + 1], wp[leg])
        pi_v = math.atan2(-d[2], math.hypot(d[0], d[1]))
        pi_h = math.atan2(d[1], d[0])
        assert a[k, 1] < 0.1, (t_end, a[k, 1])
        # on a leg the vehicle points along it (no current: no crab, hardly any angle of attack)
        assert r["eta"][k, 4] == pytest.approx(pi_v, abs=0.01)
        assert r["eta"][k, 5] == pytest.approx(pi_h, abs=0.01)
        assert r["e_o"][k, 1] == pytest.approx(pi_v - r["eta"][k, 4], abs=1e-12)
    assert np.all(np.diff(a[:, 0]) > 0) and a[-1, 0] > twin.length - 10.0  # near the end


def test_alos_rows_of_different_curves_run_in_one_batch(remus, auto, twins):
    a = _alos(auto, twins["line"])
    b = _alos(auto, ParametricTwin.from_waypoints([[-10.0, 0.0, 0.0], [50, 0, 0], [400, 1, 0]]))
    cases = [Case(remus, LINE, p, LINE_START, NU0, 5.0, components=ALOS) for p in (a, b)]
    br = run_batch(cases, log=True, decimation=1)
    assert br.status == ["completed", "completed"]
    single = run_case(cases[1], decimation=1)
    np.testing.assert_array_equal(br.results[1]["alos"], single["alos"])


_PLAIN = textwrap.dedent(
    """
    import sys
    import numpy as np
    from vfoadr.core._jit import JIT
    from vfoadr.core.alos import AlosParams
    from vfoadr.core.autopilots import AutopilotParams
    from vfoadr.core.gvf import GvfParams
    from vfoadr.engine import Case, Components, run_case
    from vfoadr.paths import circle
    from vfoadr.paths.twin import trace_twin
    from vfoadr.vehicles import remus100
    assert not JIT
    v = remus100()
    ap = AutopilotParams.for_vehicle(v, speed=1.5)
    c = circle(radius=20.0, depth=5.0)
    twin = trace_twin(c, (20.0, 0.0, 5.0), length=200.0, ds=0.5)
    start, nu0 = (25.0, 0.0, 0.0, 0.0, 0.0, 1.0), (1.5, 0, 0, 0, 0, 0)
    out = {}
    for name, p in (
        ("gvf", GvfParams(h=0.05, u_d=1.5, k1=0.2, k2=0.2, autopilot=ap)),
        ("alos", AlosParams(twin=twin, h=0.05, u_d=1.5, delta_h=10.0, delta_v=10.0,
                            gamma_h=0.004, gamma_v=0.004, autopilot=ap)),
    ):
        comp = Components(controller="vfoadr.core." + name)
        r = run_case(Case(v, c, p, start, nu0, 4.0, components=comp))
        for s in r.signals:
            out[name + "." + s] = r[s]
    np.savez(sys.argv[1], **out)
    """
)


def test_plain_python_runs_agree_with_compiled(remus, auto, twins, tmp_path):
    out = tmp_path / "plain.npz"
    env = dict(os.environ, VFOADR_JIT="0")
    proc = subprocess.run(
        [sys.executable, "-c", _PLAIN, str(out)], env=env, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    plain = np.load(out)
    params = {
        "gvf": (_gvf(auto), GVF),
        "alos": (_alos(auto, twins["circle"], gamma_h=0.004, gamma_v=0.004), ALOS),
    }
    for name, (p, comp) in params.items():
        r = run_case(Case(remus, CIRCLE, p, CIRCLE_START, NU0, 4.0, components=comp))
        assert r.attrs["engine"] == "fast"
        for s in r.signals:
            got = plain[name + "." + s]
            scale = np.abs(r[s]).max() + 1.0
            np.testing.assert_allclose(got, r[s], rtol=0, atol=1e-9 * scale, err_msg=s)
