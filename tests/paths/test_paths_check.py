"""Path checks: Assumptions 5 and 7 and Remark 3 of the paper, on sampled points."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vfoadr.errors import PathError
from vfoadr.paths import ExpressionPath, PathCheck, check_path, check_point, line


def test_helix_is_ok_along_the_curve(helix_path: ExpressionPath) -> None:
    result = check_path(helix_path, along=([0.0, 1.0, 0.0], 10.0), n=501)
    assert result.ok and result.failures == ()
    assert result.n_points == 501
    assert min(result.min_grad_norm) == pytest.approx(1.0, abs=1e-9)
    # Constant inclination of the tangent (k, ..., 1)/sqrt(1 + k²) with k = 4.
    assert result.max_inclination_deg == pytest.approx(np.degrees(np.arcsin(1 / np.sqrt(17))))
    assert result.max_hessian_norm[0] == pytest.approx(16.0, rel=1e-3)
    assert "OK" in result.summary()


def test_circle_axis_reports_vanishing_gradient(circle_path: ExpressionPath) -> None:
    # The grid holds the axis x = 1, y = -0.5 (odd count, symmetric bounds around it).
    result = check_path(circle_path, region=((-5.0, 7.0), (-6.5, 5.5), (0.0, 4.0)), n=13)
    assert not result.ok
    assert result.n_points == 13**3
    assert result.min_grad_norm[0] == pytest.approx(0.0, abs=1e-12)
    x, y, _ = result.min_grad_norm_at[0]
    assert (x, y) == pytest.approx((1.0, -0.5), abs=1e-12)
    assert len(result.failures) == 1
    assert "Assumption 5" in result.failures[0] and "s1" in result.failures[0]
    assert "(1, -0.5," in result.failures[0]
    summary = result.summary()
    assert "FAILED" in summary and "FAIL: Assumption 5" in summary


def test_parallel_planes_fail_non_collinearity() -> None:
    path = ExpressionPath("z", "z - 1", name="parallel")
    result = check_path(path, region=((-1.0, 1.0), (-1.0, 1.0), (0.0, 1.0)), n=3)
    assert not result.ok
    assert result.min_angle_deg == pytest.approx(0.0, abs=1e-12)
    assert any("Assumption 7" in f and "collinear" in f for f in result.failures)
    assert not any("Assumption 5" in f for f in result.failures)
    assert np.isnan(result.max_inclination_deg)  # no tangent anywhere


def test_nearly_collinear_gradients_are_measured() -> None:
    # Planes at 0.5 degrees to each other.
    angle = np.radians(0.5)
    path = ExpressionPath("z", "c*z + s*x", params={"c": np.cos(angle), "s": np.sin(angle)})
    result = check_path(path, [[0.0, 0.0, 0.0]])
    assert result.min_angle_deg == pytest.approx(0.5, rel=1e-9)
    assert not result.ok
    assert check_path(path, [[0.0, 0.0, 0.0]], angle_min_deg=0.4).ok


def test_vertical_line_fails_remark_3() -> None:
    result = check_path(line(direction=(0.0, 0.0, 1.0)), along=([0.0, 0.0, 0.0], 2.0), n=5)
    assert not result.ok
    assert result.max_inclination_deg == pytest.approx(90.0)
    assert len(result.failures) == 1 and "Remark 3" in result.failures[0]
    assert check_path(line(direction=(1.0, 0.0, 0.2)), along=([0, 0, 0], 2.0), n=5).ok


def test_steep_but_not_vertical_line_passes_with_its_inclination() -> None:
    path = line(direction=(1.0, 0.0, 10.0))
    result = check_path(path, [[0.0, 0.0, 0.0]])
    assert result.max_inclination_deg == pytest.approx(np.degrees(np.arctan(10.0)))
    assert result.ok
    assert not check_path(path, [[0.0, 0.0, 0.0]], inclination_max_deg=80.0).ok


def test_non_finite_points_are_reported() -> None:
    path = ExpressionPath("sqrt(x) - 1", "y")
    result = check_path(path, [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert result.n_nonfinite == 1
    assert not result.ok and "not finite" in result.failures[0]


def test_check_point_raises_on_the_circle_axis(circle_path: ExpressionPath) -> None:
    with pytest.raises(PathError, match=r"not usable at \(1, -0.5, 2\).*Assumption 5"):
        check_point(circle_path, [1.0, -0.5, 2.0])


def test_check_point_raises_for_collinear_gradients() -> None:
    with pytest.raises(PathError, match="Assumption 7"):
        check_point(ExpressionPath("z", "2*z + x**2", name="touching"), [0.0, 0.0, 0.0])


def test_check_point_passes_at_paper_start(helix_path: ExpressionPath) -> None:
    result = check_point(helix_path, [1.0, 2.0, 0.5])
    assert isinstance(result, PathCheck) and result.ok and result.n_points == 1


def test_result_is_frozen(helix_path: ExpressionPath) -> None:
    result = check_path(helix_path, [[0.0, 1.0, 0.0]])
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.min_angle_deg = 0.0  # type: ignore[misc]


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"points": [[0.0, 0.0, 0.0]], "region": ((0, 1), (0, 1), (0, 1))},
        {"region": ((0, 1), (0, 1))},
        {"region": ((1, 0), (0, 1), (0, 1))},
        {"along": ([0.0, 1.0, 0.0], 0.0)},
        {"along": ([0.0, 1.0, 0.0],)},
        {"points": np.empty((0, 3))},
        {"points": [[0.0, 0.0, 0.0]], "n": 1},
    ],
)
def test_invalid_sampling_is_refused(helix_path: ExpressionPath, kwargs: dict) -> None:
    with pytest.raises(PathError):
        check_path(helix_path, **kwargs)
