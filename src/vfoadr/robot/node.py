"""The controller node's core, free of any transport: a measurement in, a command out.

:class:`ControllerNode` wraps :class:`vfoadr.control.VfoAdrController` (the compiled step) with
what a real-time loop needs around it:

* one controller step per accepted measurement, at the controller time
  ``t = (stamp − stamp₀) / 10⁹`` of its timestamp (the first accepted one is t = 0, where the
  controller state is initialised from it, as in the simulation loop);
* a measurement with a non-finite number (or a zero quaternion) is **rejected**: logged, the
  controller not stepped, the command in force answered again under the new timestamp (held);
* a **duplicate** timestamp (a resent sample) is counted and not answered again: its command
  went out once, reliably; an **out-of-order** (older) timestamp is dropped without an answer;
* when no good measurement has come for ``timeout`` seconds of the node's clock, the command
  falls to **zero** (reported once, and answered by :meth:`ControllerNode.poll` as long as it
  lasts); the next good measurement resumes control (reported).

Command stamps
--------------
Every published command carries a stamp strictly greater than the one before it, so a consumer
that drops repeated or older stamps (as this node drops repeated or older measurements) applies
every command. The stamps are on the measurements' time base, never the node's own clock (with
``use_sim_time`` or a replayed log the measurement time does not follow the node's clock, and a
stamp ahead of the measurements would make their answers look old):

* an answer (``ok``, ``failed``, ``held``) carries the stamp of the measurement it answers;
  only where that stamp was already published (the good resend of a rejected measurement) it
  carries the stamp 1 ns after the previous command;
* a timeout's zero command carries the stamp 1 ns after the previous command (no measurement
  time has passed on that base; 1 ns per command, every ``timeout / 5`` at most 50 ms, keeps the
  zero commands well behind the next real measurement);
* a good measurement is not answered when its stamp is that of the newest good one (a
  duplicate) or older than the newest measurement answered; a rejected one, when its stamp is
  not newer than the newest measurement answered.

The controller assumes samples ``h`` apart (its ESO and filters integrate with the scenario's
``h``); intervals more than 50 % off ``h`` are counted in :attr:`ControllerNode.stats`.

Actuator set-points
-------------------
A vehicle driven by actuators rather than by generalised forces needs an allocation τ → set-points.
:class:`ActuatorAllocator` is the contract: give one to :class:`ControllerNode` and every command
carries ``actuators`` (its set-points), which the DDS transport publishes as
``std_msgs/Float64MultiArray`` on the actuator topic. :meth:`ControllerNode.from_built` gives an
actuated vehicle (``remus100-actuated``) its own, :class:`PlantAllocator`: the plant's allocation
(:func:`vfoadr.core.remus_actuated.allocate`, the one the simulation runs) at the measured body
velocity of the sample (the velocity through the water is taken as the measured one: the node
knows no current).

Actuator-aware options
----------------------
``PlantAllocator`` is also an :class:`ActuatorModel`: it runs the plant module's actuator model
(its ``init``, ``command``, ``rhs`` and ``reach``) beside the controller, so that the options
``eso_delivered`` and ``command_limit`` get the measured vector's ``DELIVERED`` block (τ_del
estimated from the set-points sent, the lags integrated as the plant integrates them, the forces
at the measured velocity) and its ``REACH`` block (the plant's ``reach`` at the measured
velocity), as the simulation loop gives them (SPEC §14.9). Without a current the lock-step node
gives the in-process commands; with one, τ_del is an estimate (the node knows no current).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError, SimulationError

__all__ = [
    "ActuatorAllocator",
    "ActuatorModel",
    "Command",
    "ControllerNode",
    "PlantAllocator",
    "Sample",
]

Array = NDArray[np.float64]
LOG = logging.getLogger("vfoadr.robot")

#: Rejections of each kind logged one by one before they are only counted.
LOG_FIRST = 5


@dataclass(frozen=True)
class Sample:
    """A pose measurement as the node's core takes it.

    Attributes
    ----------
    stamp_ns : int
        Measurement time (ns), from the message header.
    eta : ndarray, shape (6,)
        Measured configuration in vfoadr's frames (NED position, ZYX Euler angles of FRD).
    nu : ndarray, shape (6,) or None
        Body velocity (FRD) when the message carries one: read by the controller only with
        ``measured_nu``, by an actuated vehicle's allocation and actuator model always.
    """

    stamp_ns: int
    eta: Array
    nu: Array | None = None


@dataclass(frozen=True)
class Command:
    """The node's answer.

    Attributes
    ----------
    stamp_ns : int
        The timestamp of the measurement it answers, or 1 ns after the previous command's (a
        timeout command; an answer whose measurement's stamp went out already): strictly
        greater than the previous command's (module notes).
    tau : ndarray, shape (6,)
        Generalised forces Γτ in FRD (X, Y, Z, K, M, N).
    status : str
        ``ok`` (a controller step), ``held`` (a rejected measurement: the command in force),
        ``timeout`` (zero command) or ``failed`` (the
        controller returned a non-finite command: zero).
    t : float
        Controller time of the answer (s).
    logged : ndarray or None
        The logged head of the controller output (the signals after η, ν of
        :data:`vfoadr.engine.CLOSED_LOOP_SIGNALS`) for a controller step.
    actuators : ndarray or None
        Actuator set-points from the :class:`ActuatorAllocator`, when there is one.
    """

    stamp_ns: int
    tau: Array
    status: str
    t: float
    logged: Array | None = None
    actuators: Array | None = None


class ActuatorAllocator(Protocol):
    """The contract for actuated vehicles: generalised forces to actuator set-points."""

    names: tuple[str, ...]

    def allocate(self, tau: Array, nu: Array | None) -> Array:
        """Set-points (len(names),) realising the generalised forces τ (6,) (FRD) at the
        measured body velocity ν (6,) (FRD; None when the input carries none).

        Parameters
        ----------
        tau : ndarray, shape (6,)
            Generalised forces Γτ in FRD (X, Y, Z in N; K, M, N in N m).
        nu : ndarray, shape (6,) or None
            The last good measured body velocity (FRD; m/s and rad/s), or None when the
            measurements carry none.

        Returns
        -------
        ndarray, shape (len(names),)
            The actuator set-points, in the order of ``names``.
        """
        ...


@runtime_checkable
class ActuatorModel(ActuatorAllocator, Protocol):
    """An allocator that also models the actuators, for the actuator-aware options.

    Around each controller step the node calls :meth:`observe` (before: the delivered force
    and the reachable box, the measured vector's ``DELIVERED`` and ``REACH`` blocks) and
    :meth:`commit` (after: the set-points of the new command).
    """

    def observe(self, eta: Array, nu: Array | None, t: float) -> tuple[Array | None, Array]:
        """τ_del of the previous step (None before the first) and the box of Γτ (12,) now.

        Parameters
        ----------
        eta : ndarray, shape (6,)
            Measured configuration of this sample (NED, ZYX Euler angles).
        nu : ndarray, shape (6,) or None
            The last good measured body velocity (FRD), or None.
        t : float
            Controller time of this sample (s).

        Returns
        -------
        delivered : ndarray, shape (6,) or None
            The generalised force (FRD) the actuators delivered over the previous step.
        box : ndarray, shape (12,)
            Lower (6) then upper (6) bounds of Γτ per body axis.
        """
        ...

    def commit(self, tau: Array, t: float) -> Array:
        """The set-points (len(names),) of the command τ (6,) answered at time t (s).

        Parameters
        ----------
        tau : ndarray, shape (6,)
            The controller's Γτ (FRD).
        t : float
            Controller time of the sample it answers (s).

        Returns
        -------
        ndarray, shape (len(names),)
            The set-points, in the order of ``names``.
        """
        ...


class PlantAllocator:
    """The allocation of an actuated vehicle's plant module, and its actuator model, for the node.

    The node runs the plant module's own functions (SPEC §14.7-§14.8, node side): the
    allocation (``command``, with its saturation and a scheduled propeller), the actuator lags
    integrated over each step as the plant integrates them (classic RK4 of the module's ``rhs``
    with the set-points held, :func:`vfoadr.simulation.integrators.module_rk4_step`), the
    actuators' generalised force at the model's states (``command``'s logged ``tau_act``, the
    module's ``DELIVERED``) and the reachable box (``reach``). Every velocity is the measured
    body velocity, taken as the velocity through the water (the node knows no current): the
    module is packed without an environment.

    Parameters
    ----------
    vehicle : ActuatedVehicleParams
        A vehicle with ``plant_module`` (``vfoadr.core.remus_actuated``) and actuators.
    speed : float
        Surge speed (m/s) assumed while no measured velocity has arrived.
    h : float, optional
        The controller's sample period (s): the step of the actuator model. Without it the
        allocator only allocates (:meth:`observe` and :meth:`commit` refuse).

    Raises
    ------
    ParameterError
        When ``h`` is given and is not a finite number > 0.
    """

    names = ("n_rpm", "delta_r", "delta_s")

    def __init__(self, vehicle: Any, speed: float, h: float | None = None) -> None:
        import importlib

        self.plant = importlib.import_module(vehicle.plant_module)
        self.P, self.grid = self.plant.pack(vehicle)
        self.speed = float(speed)
        if h is not None and not (isinstance(h, int | float) and math.isfinite(h) and h > 0):
            raise ParameterError("h", f"must be a positive number of seconds, got {h}")
        self.h = None if h is None else float(h)
        #: the model's state [η, ν (measured), actuator states (modelled)]; None before a sample
        self.x: Array | None = None
        self._t: float | None = None  # the time of the model's state
        self._ua = np.zeros(self.plant.NA)  # the set-points the vehicle holds (the last sent)
        self._lg = np.zeros(self.plant.LOGGED)
        # a gap of more than 20 time constants of the slowest lag is integrated over those 20
        # only (the lags have settled to e⁻²⁰ of the step): a long outage costs bounded time
        lag = max(self.P[self.plant.ROW.at.T_N], self.P[self.plant.ROW.at.T_DELTA])
        self._max_steps = max(1, math.ceil(20.0 * lag / self.h)) if self.h else 1
        self._next: Array | None = None  # τ_del of the last commit, for the next step
        #: τ_del (6,) and the box (12,) the last :meth:`observe` gave (None before one)
        self.delivered: Array | None = None
        self.box: Array | None = None

    def _velocity(self, nu: Array | None) -> Array:
        v = np.zeros(6)
        if nu is None:
            v[0] = self.speed
        else:
            v[:] = nu
        return v

    def allocate(self, tau: Array, nu: Array | None) -> Array:
        """[n (rpm), δ_r (rad), δ_s (rad)], saturated as the plant saturates them.

        The vehicle holds them from now on: the actuator model integrates them until the next
        set-points.

        Parameters
        ----------
        tau : ndarray, shape (6,)
            Generalised forces Γτ in FRD; only X (N), M and N (N m) are allocated, the
            other entries are not used.
        nu : ndarray, shape (6,) or None
            Measured body velocity (FRD); its (u, v, w) (m/s) set the flow speed. None: (u,
            v, w) = (``speed``, 0, 0).

        Returns
        -------
        ndarray, shape (3,)
            Propeller speed n (rpm), rudder angle δ_r (rad) and stern-plane angle δ_s (rad).
        """
        u, v, w = (float(x) for x in self._velocity(nu)[:3])
        U = math.sqrt(u * u + v * v + w * w)
        got = self.plant.allocate(self.P, U, u, v, w, float(tau[0]), float(tau[4]), float(tau[5]))
        self._ua[:] = got[:3]
        return np.array(got[:3], dtype=float)

    def observe(self, eta: Array, nu: Array | None, t: float) -> tuple[Array | None, Array]:
        """Before the controller's step at t: the model brought to t, τ_del and the box.

        On the first call the actuator states start as the plant's ``init`` starts them (fins
        at zero, the propeller at the trim rpm of the measured surge speed); later the held
        set-points are integrated from the previous sample's time to t in steps of ``h``
        (round((t − t_prev) / h) steps, at least one, at most those of 20 time constants of the
        slowest lag), the measured η, ν of the previous sample held over them (they do not enter
        the lags).

        Parameters
        ----------
        eta : ndarray, shape (6,)
            Measured configuration (NED position, ZYX Euler angles).
        nu : ndarray, shape (6,) or None
            The last good measured body velocity (FRD); None: (``speed``, 0, 0, 0, 0, 0).
        t : float
            Controller time of the sample (s).

        Returns
        -------
        delivered : ndarray, shape (6,) or None
            The actuators' generalised force (FRD) at the model's states and the measured
            velocity of the previous step (the plant's ``tau_act`` there), None before the
            first :meth:`commit`.
        box : ndarray, shape (12,)
            The plant's ``reach`` at the measured velocity: lower (6), upper (6) bounds of Γτ.

        Raises
        ------
        ParameterError
            For an allocator made without ``h``.
        """
        if self.h is None:
            raise ParameterError("h", "the actuator model needs the sample period h (s)")
        if self.x is None:
            self.x = np.zeros(self.plant.NX)
            self.x[:6] = eta
            self.x[6:12] = self._velocity(nu)
            self.plant.init(self.P, self.grid, self.x)
        else:
            from ..simulation.integrators import module_rk4_step

            assert self._t is not None
            steps = min(max(1, round((t - self._t) / self.h)), self._max_steps)
            for i in range(steps):
                module_rk4_step(
                    self.plant, self.P, self.grid, self._t + i * self.h, self.h, self.x, self._ua
                )
            self.x[:6] = eta
            self.x[6:12] = self._velocity(nu)
        self._t = float(t)
        box = np.zeros(12)
        self.plant.reach(self.P, self.x, box)
        self.delivered, self.box = self._next, box
        return self._next, box

    def commit(self, tau: Array, t: float) -> Array:
        """After the controller's step at t: the plant's ``command`` on the model's state.

        Parameters
        ----------
        tau : ndarray, shape (6,)
            The controller's Γτ (FRD).
        t : float
            Controller time of the sample (s), as given to :meth:`observe`.

        Returns
        -------
        ndarray, shape (3,)
            The saturated set-points [n (rpm), δ_r (rad), δ_s (rad)], held by the vehicle
            (and integrated by the model) from now on.
        """
        assert self.x is not None, "observe comes first"
        u = np.ascontiguousarray(tau, dtype=float).reshape(6)
        self.plant.command(self.P, self.grid, float(t), self.x, u, self._ua, self._lg)
        d = self.plant.DELIVERED
        self._next = np.array(self._lg[d : d + 6])
        return self._ua.copy()


@dataclass
class NodeStats:
    """Counters of a node's life (reported at its end)."""

    received: int = 0
    steps: int = 0
    rejected_nonfinite: int = 0
    duplicates: int = 0
    out_of_order: int = 0
    timeouts: int = 0
    failed: int = 0
    irregular_intervals: int = 0
    intervals: list[float] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        """The counters (and the interval statistics) as plain numbers."""
        d = {k: v for k, v in self.__dict__.items() if k != "intervals"}
        if self.intervals:
            a = np.asarray(self.intervals)
            d["interval_mean_s"] = float(a.mean())
            d["interval_std_s"] = float(a.std())
        return d


class ControllerNode:
    """The transport-agnostic controller node (see the module notes).

    Parameters
    ----------
    params : ControllerParams
        Gains and settings; ``params.h`` is the expected sample period.
    path : Path
        Path to follow.
    gamma : array_like, shape (6,)
        Diagonal of the vehicle's Γ.
    timeout : float
        Seconds without a good measurement before the command falls to zero (> 0).
    actuators : ActuatorAllocator, optional
        Allocation to actuator set-points (the hook for actuated vehicles).
    clock : callable, optional
        Monotonic clock in seconds (default :func:`time.monotonic`; tests pass their own).
    logger : logging.Logger, optional
        Where rejected measurements, timeouts and failures are logged as warnings (the first
        ``LOG_FIRST`` of each kind; default the ``vfoadr.robot`` logger).

    Raises
    ------
    ParameterError
        When ``timeout`` is not a finite number > 0.
    """

    def __init__(
        self,
        params: Any,
        path: Any,
        gamma: ArrayLike,
        *,
        timeout: float = 0.5,
        actuators: ActuatorAllocator | None = None,
        clock: Callable[[], float] = time.monotonic,
        logger: logging.Logger = LOG,
    ) -> None:
        if not (isinstance(timeout, int | float) and math.isfinite(timeout) and timeout > 0):
            raise ParameterError("timeout", f"must be a positive number of seconds, got {timeout}")
        self.params, self.path = params, path
        self.gamma = np.asarray(gamma, dtype=float).reshape(6)
        self.h = float(params.h)
        self.timeout = float(timeout)
        self.actuators = actuators
        self.clock = clock
        self.log = logger
        self.stats = NodeStats()
        self._ctrl: Any = None
        self._stamp0: int | None = None
        self._last_stamp: int | None = None
        self._nu: Array | None = None  # the last good measured body velocity (for allocation)
        # a controller whose step reads ν (measured_nu, the velocity-aided observer) is handed
        # it; command_limit's box comes from the actuator model, which takes ν as it comes
        self.reads_nu = bool(getattr(params, "measured_nu", 0.0)) or (
            getattr(params, "observer", 0.0) == 2.0
        )
        self._last_rx: float | None = None
        self._last: Command | None = None
        self._timed_out = False
        self._floor: int | None = None  # the newest command stamp published (the next is above)
        self._answered: int | None = None  # the newest measurement stamp answered (good or not)
        #: the pose and body velocity the run starts from (:meth:`from_built`), for
        #: :meth:`prepare`
        self.start_eta: Array | None = None
        self.start_nu: Array | None = None

    @classmethod
    def from_built(cls, built: Any, **kwargs: Any) -> ControllerNode:
        """A node for a built scenario (:meth:`vfoadr.scenarios.Scenario.build`).

        Parameters
        ----------
        built : BuiltScenario
            The built scenario: its controller parameters, path, vehicle Γ and start pose.
        **kwargs
            As for :class:`ControllerNode`; without ``actuators``, an actuated vehicle gets a
            :class:`PlantAllocator` at the desired surge speed ``u_d``.

        Returns
        -------
        ControllerNode
            The node, its :attr:`start_eta` set to the scenario's start pose.
        """
        if "actuators" not in kwargs and getattr(built.vehicle, "plant_module", None):
            kwargs["actuators"] = PlantAllocator(
                built.vehicle, built.params.u_d, float(built.params.h)
            )
        node = cls(built.params, built.path, built.vehicle.gamma, **kwargs)
        node.start_eta = np.array(built.eta0, dtype=float).reshape(6)
        node.start_nu = np.array(built.nu0, dtype=float).reshape(6)
        return node

    def prepare(self, eta: ArrayLike | None = None) -> None:
        """Compile (or load from the cache) the controller's step now, not on the first sample.

        The warm-up step runs at ``eta`` (default :attr:`start_eta`, the scenario's start: where
        ``vfoadr run`` evaluates the controller first), never at a made-up pose; with neither,
        nothing is evaluated and the step compiles on the first sample.

        Parameters
        ----------
        eta : array_like, shape (6,), optional
            The pose of the warm-up step (NED position in m, ZYX Euler angles in rad);
            default :attr:`start_eta`.
        """
        from ..control.controller import VfoAdrController

        pose = self.start_eta if eta is None else np.asarray(eta, dtype=float).reshape(6)
        if pose is None:
            return
        # a controller that reads ν (measured_nu, the velocity-aided observer) needs one at
        # every update: the start's, or rest
        nu = None
        if self.reads_nu:
            nu = self.start_nu if self.start_nu is not None else np.zeros(6)
        VfoAdrController(self.params, self.path, self.gamma, pose).update(pose, 0.0, nu)

    @property
    def status(self) -> str:
        """``waiting`` (nothing yet), ``timeout`` (zero command) or ``ok``."""
        if self._last is None:
            return "waiting"
        return "timeout" if self._timed_out else "ok"

    @property
    def last(self) -> Command | None:
        """The last command answered."""
        return self._last

    def _warn(self, kind: str, count: int, message: str) -> None:
        if count <= LOG_FIRST:
            self.log.warning(message + ("" if count < LOG_FIRST else " (further ones counted)"))

    def _stamp(self, stamp_ns: int | None) -> int:
        # the stamp of the next command: its measurement's, unless not above the last published
        if self._floor is None:
            assert stamp_ns is not None
            return stamp_ns
        return self._floor + 1 if stamp_ns is None or stamp_ns <= self._floor else stamp_ns

    def _answer(self, stamp_ns: int, status: str, tau: Array) -> Command:
        t = (stamp_ns - (self._stamp0 or 0)) / 1e9
        act = None if self.actuators is None else self._allocate(tau)
        return self._emit(Command(self._stamp(stamp_ns), tau, status, t, None, act))

    def _emit(self, cmd: Command) -> Command:
        # every command goes out through here: its stamp strictly above the one before
        assert self._floor is None or cmd.stamp_ns > self._floor
        self._floor = cmd.stamp_ns
        return cmd

    def _allocate(self, tau: Array) -> Array:
        assert self.actuators is not None
        return np.asarray(self.actuators.allocate(tau, self._nu), dtype=float)

    def on_sample(self, sample: Sample) -> Command | None:
        """Take one measurement; the command to publish, or None (nothing to answer).

        Parameters
        ----------
        sample : Sample
            The measurement (stamp, pose and optionally body velocity in vfoadr's frames).

        Returns
        -------
        Command or None
            None before the first good measurement when this one is rejected, for a duplicate
            or out-of-order timestamp, and for a rejected measurement not newer than the newest
            one answered (module notes).
        """
        st = self.stats
        st.received += 1
        stamp = int(sample.stamp_ns)
        eta = np.asarray(sample.eta, dtype=float).reshape(6)
        finite = bool(np.all(np.isfinite(eta))) and (
            sample.nu is None or bool(np.all(np.isfinite(sample.nu)))
        )
        # a controller that reads ν cannot step on a measurement without one (a pose message)
        missing = self.reads_nu and sample.nu is None
        if not finite or missing:
            st.rejected_nonfinite += 1
            why = "no body velocity (the controller reads it)" if missing else "a non-finite number"
            self._warn(
                "nan",
                st.rejected_nonfinite,
                f"measurement at stamp {stamp} ns rejected: {why}; the last good command is held",
            )
            if self._last is None:
                return None
            if self._answered is not None and stamp <= self._answered:
                return None  # not newer than a measurement answered: nothing new to answer
            self._answered = stamp
            return self._answer(stamp, "held", self._last.tau.copy())
        if self._last_stamp is not None and stamp == self._last_stamp:
            st.duplicates += 1
            self._warn("dup", st.duplicates, f"duplicate stamp {stamp} ns: not answered again")
            return None
        older = self._answered is not None and stamp < self._answered
        if older or (self._last_stamp is not None and stamp < self._last_stamp):
            st.out_of_order += 1
            self._warn(
                "ooo",
                st.out_of_order,
                f"out-of-order stamp {stamp} ns (newest {self._answered} ns) dropped",
            )
            return None
        now = self.clock()
        if self._timed_out:
            self.log.warning(f"measurements resumed at stamp {stamp} ns: control resumes")
            self._timed_out = False
        if self._last_stamp is not None:
            dt = (stamp - self._last_stamp) / 1e9
            st.intervals.append(dt)
            if abs(dt - self.h) > 0.5 * self.h:
                st.irregular_intervals += 1
        if self._ctrl is None:
            from ..control.controller import VfoAdrController

            self._stamp0 = stamp
            self._ctrl = VfoAdrController(self.params, self.path, self.gamma, eta)
        self._last_stamp, self._last_rx = stamp, now
        if sample.nu is not None:
            self._nu = np.asarray(sample.nu, dtype=float).reshape(6)
        t = (stamp - (self._stamp0 or 0)) / 1e9
        model = self.actuators if isinstance(self.actuators, ActuatorModel) else None
        delivered = reach = None
        if model is not None:
            delivered, reach = model.observe(eta, self._nu, t)
        nu = self._nu if self.reads_nu else None
        try:
            tau = self._ctrl.update(eta, t, nu, delivered=delivered, reach=reach)
            status = "ok"
        except SimulationError as exc:
            st.failed += 1
            self._warn("fail", st.failed, f"controller failed at t = {t:g} s: {exc}; zero command")
            tau, status = np.zeros(6), "failed"
        from ..core.vfo_adr import LOGGED

        logged = np.array(self._ctrl._out[:LOGGED]) if status == "ok" else None
        if model is not None:
            act: Array | None = np.asarray(model.commit(tau, t), dtype=float)
        else:
            act = None if self.actuators is None else self._allocate(tau)
        st.steps += 1
        self._answered = stamp
        self._last = self._emit(Command(self._stamp(stamp), tau, status, t, logged, act))
        return self._last

    def poll(self) -> Command | None:
        """The watchdog: a zero command while no good measurement came for ``timeout`` s.

        Call it periodically (the DDS transport does, every ``timeout / 5``).

        Returns
        -------
        Command or None
            A ``timeout`` command (zero) while the measurements are stale, else None.
        """
        if self._last_rx is None or self._last_stamp is None:
            return None
        elapsed = self.clock() - self._last_rx
        if elapsed <= self.timeout:
            return None
        if not self._timed_out:
            self._timed_out = True
            self.stats.timeouts += 1
            self.log.warning(
                f"no good measurement for {elapsed:.3g} s (timeout {self.timeout:g} s): "
                "zero command"
            )
        tau = np.zeros(6)
        act = None if self.actuators is None else self._allocate(tau)
        t = self._last.t if self._last else 0.0
        zero = self._emit(Command(self._stamp(None), tau, "timeout", t, None, act))
        self._last = Command(zero.stamp_ns, zero.tau, "timeout", t)
        return zero
