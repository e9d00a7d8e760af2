"""The compiled engine against the numpy reference (the oracle)."""

import numpy as np
import pytest

from vfoadr.cli import main
from vfoadr.control import ControllerParams
from vfoadr.engine import Case, run_batch, simulate_fast, unsupported_reason
from vfoadr.environment import (
    ConstantCurrent,
    ConstantWrench,
    Environment,
    GaussMarkovCurrent,
)
from vfoadr.errors import SingularityError
from vfoadr.paths import CallablePath, ExpressionPath, line
from vfoadr.scenarios import load_scenario
from vfoadr.simulation.closed_loop import simulate_closed_loop
from vfoadr.simulation.metrics import Windows
from vfoadr.vehicles import remus100

SHORT = Windows(averages=((4.0, 5.0), (9.0, 10.0)), sup=(9.0, 10.0))


def assert_signals_close(ref, fast, names=("eta", "nu", "tau", "nu_c"), rtol=1e-9, atol=1e-10):
    np.testing.assert_array_equal(ref.t, fast.t)
    for name in names:
        a, b = ref[name], fast[name]
        scale = np.abs(a).max(axis=0)
        excess = np.abs(a - b) - (rtol * scale + atol)
        assert np.all(excess <= 0), (name, float(np.abs(a - b).max()), scale)


def assert_metrics_close(m_ref, m_fast, rel=1e-8):
    for win, vals in m_ref["window_means"].items():
        assert m_fast["window_means"][win] == pytest.approx(vals, rel=rel, abs=1e-15)
    for key in ("e_2pi", "e_p"):
        assert m_fast["sup"][key] == pytest.approx(m_ref["sup"][key], rel=rel)
    assert m_fast["freeze_count"] == m_ref["freeze_count"]


@pytest.fixture(scope="module")
def paper_10s():
    b = load_scenario("paper-helix").build()
    args = (b.vehicle, b.path, b.params, b.eta0, b.nu0)
    ref = simulate_closed_loop(*args, t_final=10.0, windows=SHORT)
    fast = simulate_fast(*args, t_final=10.0, windows=SHORT)
    return b, ref, fast


def test_fast_matches_reference_on_paper_scenario(paper_10s):
    _, ref, fast = paper_10s
    assert fast.attrs["engine"] == "fast" and ref.attrs["engine"] == "reference"
    assert_signals_close(ref, fast)
    assert_signals_close(ref, fast, names=("e_p", "e_o", "e_aux", "eps_hat", "d_hat"), rtol=1e-8)
    # the scaling transient is violent: the comparison is not trivial
    assert ref["flags"][:, 1].max() > 5.0


def test_fast_metrics_match_reference(paper_10s):
    _, ref, fast = paper_10s
    assert_metrics_close(ref.attrs["metrics"], fast.attrs["metrics"])


def test_batch_equals_single_runs(paper_10s):
    b, _, _ = paper_10s
    rng = np.random.default_rng(0)
    cases = []
    for i in range(8):
        eta0 = b.eta0 + rng.normal(scale=0.05, size=6)
        params = b.params.with_(k_p=2.0 + 0.1 * i)
        cases.append(Case(b.vehicle, b.path, params, eta0, b.nu0, 10.0, None, SHORT))
    batch = run_batch(cases, log=True, decimation=7)
    for i, c in enumerate(cases):
        single = run_batch([c], log=True, decimation=7)
        assert batch.status[i] == single.status[0]
        for name in ("eta", "nu", "tau", "nu_c", "e_p"):
            np.testing.assert_array_equal(batch.results[i][name], single.results[0][name])
        assert batch.metrics[i] == single.metrics[0]
    # different inputs gave different runs
    assert not np.array_equal(batch.results[0]["eta"], batch.results[1]["eta"])


def test_string_path_with_disturbances_and_crossflow_matches_reference():
    path = ExpressionPath(
        "x**2/a**2 + y**2/b**2 - 1", "z - c*x - 2", {"a": 6.0, "b": 4.0, "c": 0.1}
    )
    v = remus100()
    params = ControllerParams(h=2e-3, B_hat=(0.03, 0.02, 0.02, 3.0, 0.13, 0.13), u_d=0.5)
    eta0 = np.array([6.5, 0.0, 2.6, 0.1, 0.0, -1.2])
    envs = [
        Environment(
            current=ConstantCurrent([0.05, -0.02, 0.01]),
            wrench=ConstantWrench([0.2, 0.5, 0.0, 0.0, 0.01, 0.02]),
        ),
        Environment(
            current=GaussMarkovCurrent(
                0.05, sigma=0.02, direction_sigma=0.05, duration=10.0, seed=4
            )
        ),
    ]
    for env in envs:
        args = (v, path, params, eta0)
        ref = simulate_closed_loop(*args, t_final=6.0, env=env, windows=SHORT)
        fast = simulate_fast(*args, t_final=6.0, env=env, windows=SHORT)
        assert_signals_close(ref, fast)
        assert np.abs(ref["tau"]).max() > 0.1


def test_fast_engine_stops_at_the_same_singularity():
    b = load_scenario("paper-helix", {"controller.scaling.enabled": False}).build()
    args = (b.vehicle, b.path, b.params, b.eta0, b.nu0)
    with pytest.raises(SingularityError) as ref_err:
        simulate_closed_loop(*args, t_final=10.0, decimation=50)
    with pytest.raises(SingularityError) as fast_err:
        simulate_fast(*args, t_final=10.0, decimation=50)
    assert fast_err.value.time == pytest.approx(ref_err.value.time, abs=1e-9)
    assert fast_err.value.result.status == "stopped"
    np.testing.assert_allclose(
        fast_err.value.result["eta"][:-1],
        ref_err.value.result["eta"][: len(fast_err.value.result.t) - 1],
        rtol=1e-6,
        atol=1e-8,
    )


def test_unsupported_cases_are_named():
    helix_like = CallablePath(
        lambda p: np.zeros(2), lambda p: np.zeros((2, 3)), lambda p: np.zeros((2, 3, 3))
    )
    assert "callable" in unsupported_reason(helix_like, None, None, None)
    assert "measurement" in unsupported_reason(line(), None, lambda t, e: e, None)
    assert "callable" in unsupported_reason(helix_like, None, None, None)
    env = Environment(wrench=lambda t, eta, nu: np.zeros(6))
    assert "wrench" in unsupported_reason(line(), env, None, None)
    assert unsupported_reason(line(), None, None, None) is None
    with pytest.raises(ValueError, match="cannot run"):
        run_batch([Case(None, helix_like, ControllerParams(), np.zeros(6))])


def test_cli_engine_choice(tmp_path, capsys):
    text = (
        'name = "t"\n[vehicle]\nname = "paper-ellipsoid"\n[path]\nbuiltin = "helix"\n'
        "[initial]\neta = [1.0, 2.0, 0.5, 0.1, 0.1, 0.1]\n[simulation]\nt_final = 0.5\n"
        "[disturbances.noise]\nwhite_std = 0.001\n"
    )
    f = tmp_path / "noisy.toml"
    f.write_text(text)
    assert main(["run", str(f), "--out", str(tmp_path / "o1"), "--no-figures"]) == 0
    assert "engine: fast" in capsys.readouterr().out
    text_callable = text.replace('builtin = "helix"', 'builtin = "helix"\nsigma = -1')
    f.write_text(text_callable)
    assert (
        main(
            ["run", str(f), "--out", str(tmp_path / "o3"), "--engine", "reference", "--no-figures"]
        )
        == 0
    )
    assert "engine: reference" in capsys.readouterr().out


def test_counter_based_noise_is_identical_in_both_engines():
    from vfoadr.engine._kernel import normal_at as nb_normal
    from vfoadr.measurement import normal_at

    vals = [normal_at(123, k, i) for k in range(2000) for i in range(6)]
    assert vals == [nb_normal(123.0, k, i) for k in range(2000) for i in range(6)]
    arr = np.array(vals)
    assert abs(arr.mean()) < 0.05 and abs(arr.std() - 1) < 0.05
    assert normal_at(124, 5, 0) != normal_at(123, 5, 0)


def test_noisy_measurement_matches_reference():
    from vfoadr.measurement import MeasurementNoise

    b = load_scenario("paper-helix-synthetic").build()
    meas = MeasurementNoise(
        np.array([0.01, 0.01, 0.01, 0.002, 0.002, 0.002]),
        np.array([0.0, 0.02, 0.0, 0.0, 0.0, 0.01]),
        seed=77,
        h=b.params.h,
        wrap_yaw=True,
    )
    args = (b.vehicle, b.path, b.params, b.eta0, b.nu0)
    ref = simulate_closed_loop(*args, t_final=3.0, measurement=meas, windows=SHORT)
    fast = simulate_fast(*args, t_final=3.0, measurement=meas, windows=SHORT)
    assert_signals_close(ref, fast, rtol=1e-8)
    clean = simulate_fast(*args, t_final=3.0, windows=SHORT)
    assert np.abs(clean["tau"] - fast["tau"]).max() > 1e-3  # the noise did something


@pytest.mark.parametrize(
    ("sigma", "xi_d", "a_max"),
    [(-1, 1.0, (0.2, 0.5, 0.5)), (1, -1.0, None), (1, 1.0, None)],
    ids=["sigma-", "backward", "velocity-only-scaling"],
)
def test_options_agree_with_reference(sigma, xi_d, a_max):
    from vfoadr.control import CommandScaling
    from vfoadr.paths import circle
    from vfoadr.vehicles import paper_ellipsoid

    path = circle(radius=5.0, depth=2.0, sigma=sigma)
    params = ControllerParams(xi_d=xi_d, scaling=CommandScaling((0.3, 1.0, 1.0), a_max, 0.05))
    eta0 = np.array([6.0, 0.5, 2.2, 0.1, -0.1, 2.5])
    args = (paper_ellipsoid(), path, params, eta0)
    ref = simulate_closed_loop(*args, t_final=4.0, windows=SHORT)
    fast = simulate_fast(*args, t_final=4.0, windows=SHORT)
    assert_signals_close(ref, fast)
    assert np.abs(ref["nu_c"][:, 0]).max() > 0.05
