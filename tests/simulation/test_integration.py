import math

import numpy as np
import pandas as pd
import pytest

from vfoadr.environment import (
    ConstantCurrent,
    Environment,
    GaussMarkovCurrent,
    TimeVaryingCurrent,
    current_from_speed_direction,
)
from vfoadr.errors import ParameterError, SingularityError
from vfoadr.simulation import SimulationResult, simulate, simulate_adaptive
from vfoadr.vehicles import kinetic_energy, paper_airship, paper_ellipsoid, remus100


def conservative(v):
    return v.with_(
        D_l=np.zeros(6),
        D_q=np.zeros(6),
        crossflow=None,
        r_g=np.zeros(3),
        r_b=np.zeros(3),
        M_RB=v.M_RB,
        B=v.W,
    )


def test_kinetic_energy_conserved_without_damping_or_restoring():
    v = conservative(paper_ellipsoid())
    nu0 = np.array([0.3, -0.2, 0.1, 0.4, -0.3, 0.2])
    r = simulate(v, np.zeros(6), nu0, t_final=100.0, h=0.01, decimation=100)
    E = kinetic_energy(v, r["nu"])
    assert np.max(np.abs(E / E[0] - 1)) < 1e-9
    # not trivially constant: the motion is genuinely three-dimensional
    assert np.ptp(r["nu"][:, 0]) > 0.05


def test_damping_dissipates_energy():
    v = remus100()
    v = v.with_(r_g=np.zeros(3))  # no restoring: only damping changes the energy
    nu0 = np.array([1.0, 0.3, -0.2, 0.5, -0.3, 0.2])
    r = simulate(v, np.zeros(6), nu0, t_final=5.0, h=0.01)
    E = kinetic_energy(v, r["nu"])
    assert np.all(np.diff(E) <= 1e-12)
    assert E[-1] < 0.5 * E[0]


@pytest.mark.parametrize("make", [paper_ellipsoid, remus100], ids=["ellipsoid", "remus"])
def test_rk4_converges_at_order_four(make):
    v = make()
    eta0 = np.array([0.0, 0.0, 0.0, 0.3, 0.2, 0.1])
    nu0 = np.array([0.5, 0.1, -0.1, 0.3, -0.2, 0.4])
    tau = np.array([0.5, 0.0, 0.0, 0.02, -0.03, 0.04]) * v.mass
    t_final = 2.0
    ref = simulate_adaptive(
        v, eta0, nu0, t_final=t_final, h=t_final, tau=tau, rtol=1e-13, atol=1e-14
    )
    x_ref = np.concatenate([ref["eta"][-1], ref["nu"][-1]])
    hs = np.array([0.04, 0.02, 0.01])
    errs = []
    for h in hs:
        r = simulate(v, eta0, nu0, t_final=t_final, h=float(h), tau=tau)
        errs.append(np.linalg.norm(np.concatenate([r["eta"][-1], r["nu"][-1]]) - x_ref))
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 3.7 < slope < 4.4, (slope, errs)


def test_restoring_rights_a_heeled_body_and_roll_decay_settles():
    v = remus100()  # CG 2 cm below CB
    eta0 = np.array([0, 0, 0, 0.5, 0.0, 0.0])
    r = simulate(v, eta0, t_final=60.0, h=0.02, decimation=5)
    phi = r.signal("eta", "phi")
    p = r.signal("nu", "p")
    assert p[5] < 0  # pushed back towards upright
    assert abs(phi[-1]) < 0.02 * 0.5  # decayed
    crossings = np.sum(np.diff(np.sign(phi)) != 0)
    assert crossings >= 2  # underdamped (ζ = 0.3): it swings through upright


def test_airship_restoring_pitch_direction():
    v = paper_airship()
    r = simulate(v, np.array([0, 0, 0, 0, 0.3, 0]), t_final=1.0, h=0.01)
    assert r.signal("nu", "q")[-1] < 0


@pytest.mark.parametrize("make", [paper_ellipsoid, remus100], ids=["ellipsoid", "remus"])
def test_current_drifts_body_with_it(make):
    v = make()
    Vc = current_from_speed_direction(0.2, math.radians(30.0))
    env = Environment(current=ConstantCurrent(Vc))
    r = simulate(v, np.zeros(6), t_final=200.0, h=0.05, env=env, decimation=20)
    vel_G = np.gradient(r["eta"][:, :3], r.t, axis=0)
    np.testing.assert_allclose(vel_G[-1], Vc, atol=2e-3)
    # relative velocity dies out: the body moves with the water
    assert np.linalg.norm(r["nu"][-1, :3]) == pytest.approx(0.2, abs=2e-3)


def test_axial_current_induces_no_rotation():
    # An oblique current turns an elongated body (Munk moment); one along its axis does not.
    v = paper_ellipsoid()
    env = Environment(current=ConstantCurrent([0.2, 0.0, 0.0]))
    r = simulate(v, np.zeros(6), t_final=50.0, h=0.05, env=env, decimation=20)
    assert np.max(np.abs(r["eta"][:, 3:])) < 1e-12
    assert r.signal("nu", "u")[-1] == pytest.approx(0.2, abs=2e-3)


def test_time_varying_current_with_and_without_exact_derivative_agree():
    v = paper_ellipsoid()
    vel = lambda t: np.array([0.1 * math.sin(0.2 * t), 0.05, 0.0])  # noqa: E731
    acc = lambda t: np.array([0.02 * math.cos(0.2 * t), 0.0, 0.0])  # noqa: E731
    r1 = simulate(
        v, np.zeros(6), t_final=10.0, h=0.05, env=Environment(current=TimeVaryingCurrent(vel, acc))
    )
    r2 = simulate(
        v, np.zeros(6), t_final=10.0, h=0.05, env=Environment(current=TimeVaryingCurrent(vel))
    )
    np.testing.assert_allclose(r1["eta"], r2["eta"], atol=1e-7)


def test_gauss_markov_current_reproducible_and_bounded():
    a = GaussMarkovCurrent(0.1, mu=0.2, sigma=0.02, direction_sigma=0.05, seed=3, duration=50)
    b = GaussMarkovCurrent(0.1, mu=0.2, sigma=0.02, direction_sigma=0.05, seed=3, duration=50)
    c = GaussMarkovCurrent(0.1, mu=0.2, sigma=0.02, direction_sigma=0.05, seed=4, duration=50)
    np.testing.assert_array_equal(a.samples, b.samples)
    assert not np.array_equal(a.samples, c.samples)
    speeds = np.linalg.norm(a.samples, axis=1)
    assert 0.0 <= speeds.min() and abs(speeds.mean() - 0.1) < 0.05
    v0, dv = a(12.34)
    v1, _ = a(12.34 + 1e-6)
    np.testing.assert_allclose((v1 - v0) / 1e-6, dv, rtol=1e-5, atol=1e-9)


def test_external_wrench_enters_dynamics():
    v = paper_ellipsoid()
    env = Environment(wrench=lambda t, eta, nu: np.array([0, 0.1, 0, 0, 0, 0]))
    r = simulate(v, np.zeros(6), t_final=1.0, h=0.01, env=env)
    # unactuated sway still responds to an external force
    assert r.signal("nu", "v")[-1] > 0.05


def test_pitch_singularity_stops_with_documented_error():
    v = paper_ellipsoid()
    eta0 = np.array([0, 0, 0, 0, 1.4, 0])
    with pytest.raises(SingularityError) as info:
        simulate(v, eta0, t_final=10.0, h=0.01, tau=[0, 0, 0, 0, 40.0, 0])
    err = info.value
    assert err.cause == "pitch-singularity"
    assert "t = " in str(err) and "cos θ" in str(err)
    assert 0 < err.time < 10
    part = err.result
    assert part.status == "stopped" and part.t[-1] < err.time
    assert np.all(np.abs(part["eta"][:, 4]) < math.pi / 2)


def test_bad_initial_pitch_and_step():
    v = paper_ellipsoid()
    with pytest.raises(ParameterError, match=r"eta0\[4\]"):
        simulate(v, [0, 0, 0, 0, 2.0, 0], t_final=1.0)
    with pytest.raises(ParameterError, match="h"):
        simulate(v, np.zeros(6), t_final=1.0, h=-1)
    with pytest.raises(ParameterError, match="tau"):
        simulate(v, np.zeros(6), t_final=1.0, tau=[1, 2])


def test_result_conversions_roundtrip(tmp_path):
    v = paper_ellipsoid()
    r = simulate(v, np.zeros(6), t_final=2.0, h=0.01, tau=[0.3, 0, 0, 0, 0, 0.05], decimation=10)
    assert len(r.t) == 21 and r.t[-1] == pytest.approx(2.0)
    ds = r.to_xarray()
    assert ds["eta"].attrs["units"].startswith("m")
    assert list(ds["eta_component"].values) == ["x", "y", "z", "phi", "theta", "psi"]
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and "nu.u" in df.columns
    np.testing.assert_allclose(df["tau.X"].to_numpy(), 0.3)
    r.to_netcdf(tmp_path / "r.nc")
    back = SimulationResult.from_netcdf(tmp_path / "r.nc")
    np.testing.assert_array_equal(back["eta"], r["eta"])
    assert back.specs["nu"].units == r.specs["nu"].units
    r.to_csv(tmp_path / "r.csv")
    df2 = pd.read_csv(tmp_path / "r.csv", index_col=0)
    np.testing.assert_allclose(df2["eta.psi"].to_numpy(), r.signal("eta", "psi"))
    assert not list(tmp_path.glob(".*.tmp"))
