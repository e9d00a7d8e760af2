"""``command_limit``: Γτ clipped to what the plant can deliver before it is applied (SPEC §14.8)."""

from __future__ import annotations

import numpy as np
import pytest

from control.test_eso_delivered import _runs, _yaw_channel

#: Attitude ω_o 8 rad/s: today's ESO winds up at it on REMUS (fins saturated all the time).
OMEGA = (2.0,) * 3 + (8.0,) * 3


def test_rigid_body_never_saturates_so_the_limit_changes_nothing_bit_for_bit():
    _, (off, on) = _runs("paper-helix", [{}, {"command_limit": 1.0}], 20.0)
    assert off.signals.keys() == on.signals.keys()
    for name in off.signals:
        assert np.asarray(off[name]).tobytes() == np.asarray(on[name]).tobytes(), name


@pytest.fixture(scope="module")
def remus_start():
    return _runs(
        "remus-helix", [{"omega_o": OMEGA}, {"omega_o": OMEGA, "command_limit": 1.0}], 10.0
    )


def test_the_applied_command_stays_in_the_box_the_plant_can_deliver(remus_start):
    _, (off, on) = remus_start
    tau, act = np.asarray(on["tau"]), np.asarray(on["tau_act"])
    # with the limit the fins are asked for no more than they give: the request stays within
    # 1e-9 rad of the limit (the box is taken at the measured velocity, without the current,
    # so the plant's own saturation still acts a little)
    req = np.asarray(on["requested"])[:, 1:3]
    assert np.max(np.abs(req)) < 2.0 * np.radians(15.0)
    assert np.max(np.abs(np.asarray(off["requested"])[:, 1:3])) > 10.0 * np.radians(15.0)
    # after the start the yaw moment applied is what the fins deliver, up to their 0.1 s lag,
    # against tens of N m of what today's command asks beyond them
    m = np.asarray(on.t) > 2.0
    gap_on = np.sqrt(np.mean((tau[m, 5] - act[m, 5]) ** 2))
    gap_off = np.sqrt(
        np.mean((np.asarray(off["tau"])[m, 5] - np.asarray(off["tau_act"])[m, 5]) ** 2)
    )
    assert gap_on < 0.15
    assert gap_off > 20.0


@pytest.mark.slow
def test_saturated_fins_leave_the_disturbance_estimate_bounded_and_true(remus_start):
    b, (off, on) = remus_start
    bh = np.asarray(b.params.B_hat)
    today = (0.0,) * 6  # the ESO's known input: the applied (with the limit: clipped) Γτ
    t, dh_on, _ = _yaw_channel(on, bh, today)
    _, dh_off, _ = _yaw_channel(off, bh, today)
    # the true lumped disturbance of the yaw channel with the actuators' logged tau_act as the
    # input: what the ESO should estimate if it knew the delivered moment
    _, _, d_on = _yaw_channel(on, bh, (1.0,) * 6)
    _, _, d_off = _yaw_channel(off, bh, (1.0,) * 6)
    m = (t > 2.0) & (t <= 10.0)  # after the start's transient of the ESO (x̂₁(0) = −η(0))
    sat_off = (np.asarray(off["alloc"])[m, 1:3] != 0.0).any(axis=1).mean()
    sat_on = (np.asarray(on["alloc"])[m, 1:3] != 0.0).any(axis=1).mean()
    assert sat_off > 0.99  # today: the fins sit at their limits the whole window
    assert sat_on > 0.1  # with the limit they still reach them: a saturated step
    assert np.max(np.abs(dh_off[m])) > 8.0  # today's estimate grows
    assert np.sqrt(np.mean((dh_off[m] - d_off[m]) ** 2)) > 3.0  # and is not the disturbance
    assert np.max(np.abs(dh_on[m])) < 2.0  # the limit's stays bounded, an order below
    # and matches the true lumped disturbance within 0.3 rad/s² rms (the fins' lag)
    assert np.sqrt(np.mean((dh_on[m] - d_on[m]) ** 2)) < 0.3
