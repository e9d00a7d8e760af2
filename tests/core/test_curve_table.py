"""The compiled curve table: Hermite evaluation and windowed projection against independent oracles.

Oracles: scipy's CubicHermiteSpline for the segments, dense sampling for the nearest point, and
the closed forms of a circle and of a polyline.
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from vfoadr.core import curve_table as ct

RNG = np.random.default_rng(2024)


def wavy_table(n: int = 40) -> np.ndarray:
    """Knots of a smooth open 3-D curve (s need not be its arc length: only increasing)."""
    s = np.cumsum(np.r_[0.0, RNG.uniform(0.05, 0.15, n - 1)])
    pts = np.c_[np.cos(s), np.sin(2 * s) / 2, 0.3 * s]
    d = np.c_[-np.sin(s), np.cos(2 * s), np.full(n, 0.3)]
    t = d / np.linalg.norm(d, axis=1)[:, None]
    return np.c_[s, pts, t]


def circle_table(radius: float, n: int) -> np.ndarray:
    th = np.linspace(0.0, 2 * np.pi, n)
    pts = np.c_[radius * np.cos(th), radius * np.sin(th), np.zeros(n)]
    tg = np.c_[-np.sin(th), np.cos(th), np.zeros(n)]
    pts[-1], tg[-1] = pts[0], tg[0]
    return np.c_[radius * th, pts, tg]


def polyline_table(points: np.ndarray) -> np.ndarray:
    """Corners as repeated knots (same s and position, the outgoing tangent)."""
    rows = []
    s = 0.0
    for a, b in itertools.pairwise(points):
        d = (b - a) / np.linalg.norm(b - a)
        rows.append([s, *a, *d])
        s += float(np.linalg.norm(b - a))
        rows.append([s, *b, *d])
    return np.array(rows)


def seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    u = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + u * (b - a))))


def test_eval_matches_scipy_hermite_inside_and_straight_beyond_ends() -> None:
    tab = wavy_table()
    T = ct.flat(tab)
    spline = CubicHermiteSpline(tab[:, 0], tab[:, 1:4], tab[:, 4:7])
    s = np.r_[RNG.uniform(tab[0, 0], tab[-1, 0], 300), tab[:, 0]]
    out = np.empty((s.size, 6))
    ct.table_eval_many(T, 0, len(tab), 0.0, s, out)
    np.testing.assert_allclose(out[:, :3], spline(s), rtol=0, atol=1e-13)
    d = spline(s, 1)
    np.testing.assert_allclose(out[:, 3:], d / np.linalg.norm(d, axis=1)[:, None], atol=1e-13)
    # beyond the ends: straight along the end tangents
    for s_out, k, sign in ((tab[0, 0] - 0.7, 0, -1), (tab[-1, 0] + 0.4, -1, 1)):
        x = ct.table_eval(T, 0, len(tab), 0.0, s_out)
        dist = abs(s_out - tab[k, 0])
        np.testing.assert_allclose(x[:3], tab[k, 1:4] + sign * dist * tab[k, 4:7], atol=1e-14)
        np.testing.assert_allclose(x[3:], tab[k, 4:7], atol=1e-15)


def test_table_at_an_offset_in_a_longer_row() -> None:
    tab = wavy_table(12)
    row = np.r_[np.full(5, np.nan), ct.flat(tab), np.full(3, np.nan)]
    for s in (0.0, 0.31, tab[-1, 0]):
        assert ct.table_eval(row, 5, 12, 0.0, s) == pytest.approx(
            ct.table_eval(ct.flat(tab), 0, 12, 0.0, s), abs=0
        )
    p = (0.2, 0.3, 0.1)
    assert ct.table_locate(row, 5, 12, 0.0, *p, 0.0, -1.0) == ct.table_locate(
        ct.flat(tab), 0, 12, 0.0, *p, 0.0, -1.0
    )


def test_closed_eval_wraps_by_the_length() -> None:
    tab = circle_table(2.0, 101)
    T = ct.flat(tab)
    length = tab[-1, 0]
    for s in RNG.uniform(0.0, length, 20):
        ref = ct.table_eval(T, 0, 101, 1.0, s)
        for laps in (-3, -1, 1, 2):
            np.testing.assert_allclose(
                ct.table_eval(T, 0, 101, 1.0, s + laps * length), ref, atol=1e-12
            )


def test_locate_on_a_circle_matches_the_closed_form_distance() -> None:
    radius = 2.0
    T = ct.flat(circle_table(radius, 201))
    for p in RNG.normal(scale=2.0, size=(300, 3)):
        rho = np.hypot(p[0], p[1])
        if rho < 0.2:  # near the axis every point of the circle is (almost) nearest
            continue
        s, d = ct.table_locate(T, 0, 201, 1.0, *p, 0.0, -1.0)
        assert d == pytest.approx(np.hypot(rho - radius, p[2]), abs=1e-8)
        assert 0.0 <= s < 2 * np.pi * radius
        expected = (np.arctan2(p[1], p[0]) % (2 * np.pi)) * radius
        gap = (s - expected + np.pi * radius) % (2 * np.pi * radius) - np.pi * radius
        assert abs(gap) < 1e-5  # the Hermite fit's arc length is not exactly the circle's


def test_global_locate_matches_dense_sampling_of_the_spline() -> None:
    tab = wavy_table()
    T = ct.flat(tab)
    spline = CubicHermiteSpline(tab[:, 0], tab[:, 1:4], tab[:, 4:7])
    dense_s = np.linspace(tab[0, 0], tab[-1, 0], 200_001)
    dense = spline(dense_s)
    for p in RNG.uniform(-1.5, 1.5, size=(40, 3)) + np.array([0.0, 0.0, 0.6]):
        s, d = ct.table_locate(T, 0, len(tab), 0.0, *p, 0.0, -1.0)
        k = int(np.argmin(np.linalg.norm(dense - p, axis=1)))
        assert d <= np.linalg.norm(dense[k] - p) + 1e-12
        assert d == pytest.approx(np.linalg.norm(dense[k] - p), abs=1e-9)
        assert d == pytest.approx(np.linalg.norm(spline(s) - p), abs=1e-12)


def test_windowed_locate_equals_global_with_a_good_guess_and_stays_in_its_window() -> None:
    tab = wavy_table()
    T = ct.flat(tab)
    n = len(tab)
    for p in RNG.uniform(-1.0, 1.0, size=(30, 3)) + np.array([0.0, 0.0, 0.6]):
        s_g, d_g = ct.table_locate(T, 0, n, 0.0, *p, 0.0, -1.0)
        s_w, d_w = ct.table_locate(T, 0, n, 0.0, *p, s_g + 0.05, 0.3)
        assert s_w == pytest.approx(s_g, abs=1e-9)
        assert d_w == pytest.approx(d_g, abs=1e-12)
        # a window away from the nearest point: the result is the best point inside it
        s_far, d_far = ct.table_locate(T, 0, n, 0.0, *p, s_g + 1.0, 0.2)
        lo, hi = np.clip([s_g + 0.8, s_g + 1.2], tab[0, 0], tab[-1, 0])  # clipped to the curve
        assert lo - 1e-12 <= s_far <= hi + 1e-12
        assert d_far >= d_g - 1e-12


def test_windowed_locate_tracks_a_moving_point_over_laps_of_a_closed_curve() -> None:
    radius = 3.0
    tab = circle_table(radius, 121)
    T = ct.flat(tab)
    arc = np.linspace(0.0, 2.5 * 2 * np.pi * radius, 2000)  # two and a half laps
    wobble = 0.2 * np.sin(arc)
    rho = radius + wobble
    P = np.c_[rho * np.cos(arc / radius), rho * np.sin(arc / radius), 0.1 * np.cos(arc)]
    s_out = np.empty(len(P))
    d_out = np.empty(len(P))
    ct.table_track(T, 0, 121, 1.0, P, 0.05, s_out, d_out)
    np.testing.assert_allclose(s_out, arc, atol=1e-6)  # unwrapped over the laps
    np.testing.assert_allclose(d_out, np.hypot(wobble, P[:, 2]), atol=1e-7)


def test_polyline_with_corner_knots_matches_the_brute_force_segment_distance() -> None:
    way = np.array([[0, 0, 0], [2, 0, 0], [2, 1.5, 0.5], [0.5, 2, 1], [0.5, 2, 3.0]], dtype=float)
    tab = polyline_table(way)
    T = ct.flat(tab)
    n = len(tab)
    for p in RNG.uniform(-1, 3.5, size=(300, 3)):
        _, d = ct.table_locate(T, 0, n, 0.0, *p, 0.0, -1.0)
        brute = min(seg_dist(p, a, b) for a, b in itertools.pairwise(way))
        assert d == pytest.approx(brute, abs=1e-12)
    # at a corner's arc length the outgoing segment's tangent is used
    corner = tab[2]
    x = ct.table_eval(T, 0, n, 0.0, corner[0])
    np.testing.assert_allclose(x[:3], way[1], atol=1e-15)
    np.testing.assert_allclose(x[3:], tab[2, 4:], atol=1e-15)
    mid = ct.table_eval(T, 0, n, 0.0, 0.5 * (tab[2, 0] + tab[3, 0]))
    np.testing.assert_allclose(mid[:3], 0.5 * (way[1] + way[2]), atol=1e-14)


def test_non_finite_inputs_give_nan_not_an_exception() -> None:
    T = ct.flat(wavy_table(8))
    assert all(np.isnan(ct.table_eval(T, 0, 8, 0.0, np.nan)))
    _, d = ct.table_locate(T, 0, 8, 0.0, np.nan, 0.0, 0.0, 0.0, -1.0)
    assert np.isnan(d)


def test_plain_python_mode_agrees_with_compiled(tmp_path) -> None:
    tab = np.r_[wavy_table(15)]
    path = tmp_path / "tab.npy"
    np.save(path, tab)
    script = textwrap.dedent(
        """
        import sys
        import numpy as np
        from vfoadr.core._jit import JIT
        from vfoadr.core import curve_table as ct
        assert not JIT
        tab = np.load(sys.argv[1]); T = ct.flat(tab); n = len(tab)
        s = np.linspace(-0.5, tab[-1, 0] + 0.5, 57)
        rows = [ct.table_eval(T, 0, n, 0.0, v) for v in s]
        P = np.c_[np.cos(s), np.sin(s), 0.3 * s]
        loc = [ct.table_locate(T, 0, n, 0.0, *p, v, 0.4) for p, v in zip(P, s)]
        np.save(sys.argv[2], np.c_[np.array(rows), np.array(loc)])
        """
    )
    out = tmp_path / "plain.npy"
    env = dict(os.environ, VFOADR_JIT="0")
    proc = subprocess.run(
        [sys.executable, "-c", script, str(path), str(out)],
        env=env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    plain = np.load(out)
    T = ct.flat(tab)
    n = len(tab)
    s = np.linspace(-0.5, tab[-1, 0] + 0.5, 57)
    P = np.c_[np.cos(s), np.sin(s), 0.3 * s]
    rows = [ct.table_eval(T, 0, n, 0.0, v) for v in s]
    loc = [ct.table_locate(T, 0, n, 0.0, *p, v, 0.4) for p, v in zip(P, s, strict=True)]
    np.testing.assert_allclose(plain, np.c_[np.array(rows), np.array(loc)], rtol=0, atol=1e-12)


def test_track_falls_back_to_the_whole_curve_when_the_point_jumps() -> None:
    radius = 2.0
    T = ct.flat(circle_table(radius, 161))
    # near the centre, small moves swing the foot point far: jumps of up to 2.9 rad
    angles = np.array([0.1, 0.2, 3.0, 3.1, 5.5, 0.4, 2.0])
    P = np.c_[0.3 * np.cos(angles), 0.3 * np.sin(angles), np.full(angles.size, 0.2)]
    s_out = np.empty(angles.size)
    d_out = np.empty(angles.size)
    ct.table_track(T, 0, 161, 1.0, P, 0.01, s_out, d_out)
    np.testing.assert_allclose(d_out, np.hypot(1.7, 0.2), atol=1e-8)
    # unwrapped: each arc length on the lap nearest the previous one
    expected = radius * np.unwrap(angles, period=2 * np.pi)
    np.testing.assert_allclose(s_out, expected - expected[0] + radius * angles[0], atol=1e-5)
