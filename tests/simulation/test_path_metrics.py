"""Common path metrics against closed forms on synthetic runs, and on a real closed-loop run."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from vfoadr.errors import ParameterError
from vfoadr.paths import ParametricTwin, circle, trace_twin
from vfoadr.simulation.metrics import distance_to_path
from vfoadr.simulation.path_metrics import common_metrics, track_path, twin_for_result
from vfoadr.simulation.results import ETA, TAU, Signal, SimulationResult

H = 0.05
T = np.arange(1201) * H  # 0 .. 60 s
R, DEPTH = 4.0, 1.0
SAT = Signal("saturated", ("rudder", "thrust"), ("-", "-"), "actuator at its limit")


def result_of(positions: np.ndarray, **signals: np.ndarray) -> SimulationResult:
    n = positions.shape[0]
    eta = np.c_[positions, np.zeros((n, 3))]
    specs = {"eta": ETA, "tau": TAU, "saturated": SAT}
    data = {"eta": eta, **signals}
    return SimulationResult(T[:n].copy(), data, {k: specs[k] for k in data if k in specs})


def circle_run() -> tuple[SimulationResult, np.ndarray, np.ndarray]:
    """Around the circle, off it radially and vertically; (result, closed-form distance, arc)."""
    # sigma = +1 runs clockwise in (x, y) (tangent (0, -1, 0) at (R, 0)): the angle decreases
    arc_angle = 0.3 * T + 0.2 * np.sin(T)
    rho = R + 0.6 * np.exp(-0.1 * T) * np.cos(0.7 * T)
    z = DEPTH + 0.3 * np.cos(1.3 * T)
    p = np.c_[rho * np.cos(-arc_angle), rho * np.sin(-arc_angle), z]
    return result_of(p), np.hypot(rho - R, z - DEPTH), R * arc_angle


@pytest.fixture(scope="module")
def circle_twin() -> ParametricTwin:
    return trace_twin(circle(radius=R, depth=DEPTH), [R, 0.0, DEPTH], length=100.0, ds=0.05)


def test_tracked_distance_on_a_circle_matches_the_closed_form(circle_twin) -> None:
    result, exact, arc = circle_run()
    s_star, dist = track_path(result, circle_twin)
    np.testing.assert_allclose(dist, exact, rtol=0, atol=1e-8)
    np.testing.assert_allclose(s_star, arc, rtol=0, atol=1e-5)  # unwrapped over ~3 laps


def test_distance_of_random_points_to_a_circle(circle_twin) -> None:
    rng = np.random.default_rng(5)
    p = rng.normal(scale=3.0, size=(400, 3)) + np.array([0.0, 0.0, DEPTH])
    rho = np.hypot(p[:, 0], p[:, 1])
    p = p[rho > 0.3]  # away from the axis, where every circle point is nearly nearest
    rho = rho[rho > 0.3]
    # jumps put the nearest point outside the tracking window: the whole curve is searched
    _, dist = track_path(result_of(p), circle_twin)
    np.testing.assert_allclose(dist, np.hypot(rho - R, p[:, 2] - DEPTH), rtol=0, atol=1e-8)


def test_window_statistics_progress_and_along_track_speed(circle_twin) -> None:
    result, exact, arc = circle_run()
    m = common_metrics(result, circle_twin, window=(20.0, 50.0), threshold=0.2)
    sel = (T > 20.0) & (T <= 50.0)
    assert m["samples"] == sel.sum() == 600
    assert m["distance_mean"] == pytest.approx(exact[sel].mean(), abs=1e-8)
    assert m["distance_rms"] == pytest.approx(math.sqrt(np.mean(exact[sel] ** 2)), abs=1e-8)
    assert m["distance_max"] == pytest.approx(exact[sel].max(), abs=1e-8)
    assert m["progress"] == pytest.approx(arc[sel][-1] - arc[sel][0], abs=1e-5)
    # ds*/dt = R (0.3 + 0.2 cos t); its time mean over the window, to the sampling error
    t0, t1 = 20.0, 50.0
    mean_speed = R * (0.3 + 0.2 * (math.sin(t1) - math.sin(t0)) / (t1 - t0))
    assert m["along_track_speed"] == pytest.approx(mean_speed, abs=2e-3)
    # the vertical offset 0.3 cos(1.3 t) never settles below 0.2 m
    assert math.isnan(m["convergence_time"])
    assert not m["saturation_logged"] and math.isnan(m["saturated_time"])
    assert math.isnan(m["tau_mean"])
    assert m["status"] == "completed" and m["stop_reason"] is None
    row = pd.DataFrame([m])
    assert row.shape == (1, len(m))


def line_twin() -> ParametricTwin:
    return ParametricTwin.from_waypoints([[-1.0, 0.0, 0.0], [100.0, 0.0, 0.0]])


def test_convergence_time_is_the_start_of_the_last_stay_below_threshold() -> None:
    offset = 0.5 * np.exp(-T / 2.0)
    p = np.c_[T, offset, np.zeros_like(T)]
    m = common_metrics(result_of(p), line_twin(), threshold=0.1)
    # 0.5 exp(-t/2) < 0.1 from t > 2 ln 5: the first sample after that
    assert m["convergence_time"] == pytest.approx(T[T > 2 * math.log(5.0)][0], abs=1e-12)
    assert m["along_track_speed"] == pytest.approx(1.0, abs=1e-9)
    spiked = p.copy()
    spiked[160:165, 1] += 0.3  # t = 8.0 .. 8.2
    m = common_metrics(result_of(spiked), line_twin(), threshold=0.1)
    assert m["convergence_time"] == pytest.approx(8.25, abs=1e-9)
    always = common_metrics(result_of(p), line_twin(), threshold=1.0)
    assert always["convergence_time"] == 0.0


def test_control_effort_and_saturated_time() -> None:
    p = np.c_[T, np.full_like(T, 0.05), np.zeros_like(T)]
    a = 0.5
    # ‖τ‖ = a t, spread over two components: 0.6 and 0.8 of it
    tau = np.zeros((T.size, 6))
    tau[:, 0] = 0.6 * a * T
    tau[:, 5] = 0.8 * a * T
    sat = np.zeros((T.size, 2))
    sat[(T >= 10.0 - 1e-9) & (T < 12.0 - 1e-9), 1] = 1.0  # 40 samples
    m = common_metrics(result_of(p, tau=tau, saturated=sat), line_twin(), window=(5.0, 20.0))
    sel = (T > 5.0) & (T <= 20.0)
    assert m["tau_mean"] == pytest.approx(a * T[sel].mean(), rel=1e-12)
    # ∫ a² t² dt over [5, 20], with the trapezoid rule's error a² h² (t1 - t0) / 6
    exact = a * a * (20.0**3 - 5.0**3) / 3.0
    assert m["tau_sq_integral"] == pytest.approx(exact, abs=a * a * H * H * 15.0 / 6.0 + 1e-9)
    assert m["saturation_logged"]
    assert m["saturated_time"] == pytest.approx(2.0, abs=1e-9)
    assert m["saturated_fraction"] == pytest.approx(2.0 / 15.0, abs=1e-9)
    assert m["distance_max"] == pytest.approx(0.05, abs=1e-12)


def test_stop_status_is_reported() -> None:
    p = np.c_[T[:50], np.zeros(50), np.zeros(50)]
    result = result_of(p)
    result.attrs.update(status="stopped", stop_reason="pitch-singularity", stop_time=2.45)
    m = common_metrics(result, line_twin())
    assert (m["status"], m["stop_reason"], m["stop_time"]) == ("stopped", "pitch-singularity", 2.45)
    assert (m["t0"], m["t1"]) == (0.0, pytest.approx(2.45))


def test_a_path_is_traced_into_a_twin_that_covers_the_run(circle_twin) -> None:
    result, _, _ = circle_run()
    twin = twin_for_result(result, circle(radius=R, depth=DEPTH))
    assert twin.closed
    m = common_metrics(result, circle(radius=R, depth=DEPTH), window=(10.0, 60.0))
    ref = common_metrics(result, circle_twin, window=(10.0, 60.0))
    for key in ("distance_mean", "distance_rms", "distance_max", "progress"):
        assert m[key] == pytest.approx(ref[key], abs=1e-6)


def test_a_closed_loop_run_agrees_with_the_path_projection() -> None:
    from vfoadr.scenarios import load_scenario, run_scenario

    run = run_scenario(load_scenario("circle-synthetic", {"simulation.t_final": 10.0}))
    path = run.built.path
    m = common_metrics(run.result, path, window=(5.0, 10.0), threshold=0.5)
    # an independent distance: Path.project (Gauss-Newton on the surfaces) from each sample
    d = distance_to_path(run.result, path)
    sel = (run.result.t > 5.0) & (run.result.t <= 10.0)
    assert m["distance_max"] == pytest.approx(d[sel].max(), abs=1e-7)
    assert m["distance_mean"] == pytest.approx(d[sel].mean(), abs=1e-7)
    tau = np.linalg.norm(run.result["tau"], axis=1)
    assert m["tau_mean"] == pytest.approx(tau[sel].mean(), rel=1e-12)
    assert m["along_track_speed"] > 0.0  # moving along the path's direction


def test_bad_arguments_are_refused_in_one_line() -> None:
    p = np.c_[T[:20], np.zeros(20), np.zeros(20)]
    result = result_of(p)
    cases = [
        ({"window": (3.0, 2.0)}, "t0 < t1"),
        ({"window": (10.0, 20.0)}, "holds no samples"),
        ({"threshold": 0.0}, "threshold"),
        ({"threshold": math.nan}, "threshold"),
    ]
    for kwargs, match in cases:
        with pytest.raises(ParameterError, match=match) as info:
            common_metrics(result, line_twin(), **kwargs)
        assert "\n" not in str(info.value)
    no_eta = SimulationResult(T[:3].copy(), {"tau": np.zeros((3, 6))}, {"tau": TAU})
    with pytest.raises(ParameterError, match="eta"):
        common_metrics(no_eta, line_twin())
    bad = p.copy()
    bad[4, 1] = np.nan
    with pytest.raises(ParameterError, match="sample 4"):
        common_metrics(result_of(bad), line_twin())


def test_nav_cross_error_on_a_circle_against_the_closed_form(circle_twin) -> None:
    from vfoadr.simulation.path_metrics import nav_cross_error

    nav = Signal("nav_error", tuple("abcdefghijkl"), ("m",) * 12, "read minus true")

    # on the circle at angle a (clockwise), with a position error of radial ρ, tangential τ and
    # vertical ζ parts: the part across the path has length √(ρ² + ζ²), whatever τ is
    a = 0.3 * T
    p = np.c_[R * np.cos(-a), R * np.sin(-a), np.full(T.size, DEPTH)]
    rho, tau, zeta = 0.2 * np.sin(T), 0.5 + 0.1 * T, 0.1 * np.cos(2 * T)
    radial = np.c_[np.cos(-a), np.sin(-a), np.zeros(T.size)]
    tangent = np.c_[np.sin(-a), -np.cos(-a), np.zeros(T.size)]
    dp = rho[:, None] * radial + tau[:, None] * tangent + np.c_[0 * T, 0 * T, zeta]
    err = np.c_[dp, np.zeros((T.size, 9))]
    res = result_of(p, nav_error=err)
    res.specs["nav_error"] = nav
    exact = np.hypot(rho, zeta)
    sel = (T > 10.0) & (T <= 40.0)
    got = nav_cross_error(res, circle_twin, (10.0, 40.0))
    assert got == pytest.approx(float(np.mean(exact[sel])), rel=1e-5)
    # no navigation error logged: NaN; an empty window: NaN
    assert math.isnan(nav_cross_error(result_of(p), circle_twin, (10.0, 40.0)))
    assert math.isnan(nav_cross_error(res, circle_twin, (100.0, 200.0)))
