"""Software-in-the-loop: ``vfoadr node`` and ``vfoadr sim-node`` as two processes over loopback DDS.

The lock-step SIL run of the paper scenario on the synthetic body (h = 5 ms, 10 s: 2000 steps)
converges to the helix and matches the in-process run to 1e-9 m (in fact to the rounding of the
ENU ↔ NED and quaternion ↔ Euler conversions, ~1e-15 m); the node's MCAP log holds the same
commands.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("cyclonedds")
pytest.importorskip("mcap_ros2")

from _procs import domain, interrupt, kill, spawn

from vfoadr.scenarios import load_scenario, parse_overrides, run_scenario
from vfoadr.simulation.mcap import read_mcap_signals
from vfoadr.simulation.results import SimulationResult

SETS = ["simulation.t_final=10", "simulation.h=0.005"]
#: Largest position difference allowed between the SIL and the in-process trajectories (m).
TOLERANCE = 1e-9


def _sets() -> list[str]:
    return [a for s in SETS for a in ("--set", s)]


@pytest.mark.slow
def test_two_process_sil_converges_and_matches_in_process(tmp_path):
    dom = str(domain())
    nc, log = tmp_path / "sil.nc", tmp_path / "node.mcap"
    node = spawn("node", "paper-helix-synthetic", *_sets(), "--domain", dom, "--mcap", str(log))
    sim = spawn("sim-node", "paper-helix-synthetic", *_sets(), "--domain", dom, "--result", str(nc))
    try:
        out, err = sim.communicate(timeout=90)
        assert sim.returncode == 0, err
        rc, nout, nerr = interrupt(node)
    finally:
        kill(sim)
        kill(node)
    assert rc == 0, nerr
    summary = json.loads(out.strip().splitlines()[-1])
    assert summary["steps"] == 2001 and summary["stopped"] is None
    stats = json.loads(nout.strip().splitlines()[-1])
    assert stats["steps"] == 2001 and stats["rejected_nonfinite"] == 0

    sil = SimulationResult.from_netcdf(nc)
    sc = load_scenario("paper-helix-synthetic", parse_overrides(SETS))
    b = sc.build()
    ref = run_scenario(sc, built=b).result
    assert np.array_equal(sil.t, ref.t)
    # converges: ‖s(p)‖ at the end a tenth of the start, as in-process
    e0 = np.linalg.norm(b.path.evaluate(sil["eta"][0, :3])[0])
    e1 = np.linalg.norm(b.path.evaluate(sil["eta"][-1, :3])[0])
    assert e1 < 0.1 * e0
    assert np.isclose(e1, np.linalg.norm(ref["e_p"][-1]), atol=1e-9)
    # matches the in-process run
    assert np.abs(sil["eta"][:, :3] - ref["eta"][:, :3]).max() < TOLERANCE
    assert np.abs(sil["eta"][:, 3:] - ref["eta"][:, 3:]).max() < TOLERANCE
    assert np.allclose(sil["tau"], ref["tau"], rtol=1e-9, atol=1e-6)

    # the node's own MCAP log: every step, the commands the vehicle applied
    sig = read_mcap_signals(log)
    t, tau = sig["tau"]
    assert len(t) == 2001
    rows = np.searchsorted(t, sil.t - 1e-7)
    assert np.array_equal(tau[rows], sil["tau"])
    assert np.allclose(sig["e_p"][1][rows], ref["e_p"], atol=1e-9)


@pytest.mark.slow
def test_sil_with_the_actuator_aware_options_matches_in_process_in_calm_water():
    """``vfoadr sil``'s run (``run_sil``: the node a child process over loopback DDS) of
    ``remus-helix`` with the recommended ``eso_delivered`` and ``command_limit`` (10 s, current
    off) equals the in-process run: the node's actuator model (SPEC §14.7-§14.8, node side)
    gives the controller the DELIVERED and REACH blocks the loop gives it, the measured velocity
    being the plant's velocity through the water. Measured: 1.8e-14 m, 1.1e-12 in Γτ over 20 s.
    With the current on the node's τ_del is an estimate at the velocity over ground; that bound
    is measured and asserted in ``test_node_core.py`` (same numbers, without the transport)."""
    from test_node_core import RECOMMENDED

    from vfoadr.robot.dds import DdsSettings
    from vfoadr.robot.sil import run_sil

    sets = [
        *RECOMMENDED,
        "simulation.t_final=10",
        "metrics.windows=[[2, 5], [5, 10]]",
        "metrics.sup=[5, 10]",
        "disturbances.current.speed=0.0",
    ]
    sc = load_scenario("remus-helix", parse_overrides(sets))
    o = run_sil(sc, "remus-helix", sets, DdsSettings(domain_id=domain()), wait=60.0)
    assert o.result.status == "completed" and o.reference is not None
    assert o.comparison["samples"] == len(o.reference.t) > 10
    assert o.comparison["position_m"] < TOLERANCE
    assert o.comparison["attitude_rad"] < TOLERANCE
    assert o.comparison["tau"] < TOLERANCE
    stats = json.loads(o.node_stats.splitlines()[-1])
    assert stats["steps"] == 501 and stats["rejected_nonfinite"] == 0
