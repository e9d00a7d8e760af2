"""Scenario files: what a scenario is, as pydantic models validated at the edge.

A scenario names a vehicle, a path, the initial condition, the controller gains and schedule,
disturbances, the horizon and step, the metric windows and the outputs. Unknown keys, wrong types
and out-of-range values are rejected with the dotted name of the field. Angles and other numbers
may be written as short arithmetic strings such as ``"pi/6"`` (:mod:`vfoadr.scenarios.numbers`).

The building of a run from these models is :mod:`vfoadr.scenarios.build`; the object it builds
is :class:`vfoadr.scenarios.built.BuiltScenario`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias

from pydantic import Field, WithJsonSchema, create_model, model_serializer, model_validator

from ..core.nav_eskf_params import NavFilter
from ..core.sensor_suite_params import CHANNELS, ImuChannel, SensorChannel
from ..core.vfo_adr_params import ControllerParams
from ..edges import PathName
from ..errors import ParameterError
from ..waves import MAX_COMPONENTS
from .numbers import (
    HorizonNum,
    NonNegNum,
    Num,
    PosNum,
    RateNum,
    SampleNum,
    StepNum,
    bounded,
    six,
)
from .presets import preset_names
from .tables import Model as _Model
from .tables import channel_fields, params_model

__all__ = [
    "CHANNEL_CLASSES",
    "NAVIGATION_FILTERS",
    "ControllerSpec",
    "CurrentSpec",
    "DisturbanceSpec",
    "ImuChannelSpec",
    "InitialSpec",
    "MetricsSpec",
    "NavigationSpec",
    "NoiseSpec",
    "OutputSpec",
    "PathSpec",
    "ScalingSpec",
    "ScenarioSpec",
    "ScheduleSpec",
    "SensorChannelSpec",
    "SensorsSpec",
    "SimulationSpec",
    "VehicleSpec",
    "WatchSpec",
    "WavesSpec",
    "WaypointSpec",
]


class VehicleSpec(_Model):
    """``[vehicle]``: a built-in vehicle, optionally with scale factors (for robustness studies)."""

    name: str = Field("paper-airship", description="built-in vehicle name (vfoadr list)")
    mass_scale: PosNum = Field(
        1.0, description="scales the mass: the translational and coupling blocks of M_RB, W and B"
    )
    inertia_scale: PosNum = Field(1.0, description="scales the rotational block of M_RB")
    added_mass_scale: NonNegNum = Field(1.0, description="scales M_A")
    damping_scale: NonNegNum = Field(
        1.0, description="scales D_l, D_q, the cross-flow drag and the hull's C_D0"
    )
    # --- actuated vehicles (remus100-actuated) ---
    delta_max: PosNum | None = Field(
        None, description="fin deflection limit of an actuated vehicle (rad), e.g. 'pi/9' (MSS)"
    )
    propeller_schedule: list[NonNegNum] | None = Field(
        None,
        min_length=3,
        max_length=3,
        description="open-loop propeller [start rpm, end rpm, rate rpm/s] of an actuated vehicle "
        "(MSS SIMremus100: [1000, 1300, 2]); the controller's surge force is then dropped",
    )


class WaypointSpec(_Model):
    """``[path.waypoints]``: a route through waypoints, kinks rounded (SPEC §14.4)."""

    x: list[Num] = Field(min_length=2, description="x of the waypoints (m), in order of travel")
    y: list[Num] = Field(min_length=2, description="y of the waypoints (m)")
    z: list[Num] = Field(min_length=2, description="z of the waypoints (m, down)")
    radius: PosNum = Field(20.0, description="rounding length of each kink (m)")


class PathSpec(_Model):
    """``[path]``: a built-in path with parameters, two expression strings, or waypoints."""

    builtin: str | None = Field("helix", description="helix, line or circle")
    s1: str | None = Field(None, description="first level surface, e.g. '-x + sin(k*z)'")
    s2: str | None = Field(None, description="second level surface")
    params: dict[str, Num] = Field(default_factory=dict, description="named parameters")
    sigma: Literal[1, -1] = Field(1, description="direction of motion along the curve")
    waypoints: WaypointSpec | None = Field(
        None, description="a route through waypoints (builtin and sigma are then unused)"
    )

    @model_validator(mode="after")
    def _one_kind(self) -> PathSpec:
        if self.waypoints is not None and self.s1 is not None:
            raise ValueError("give waypoints or s1 and s2, not both")
        if (self.s1 is None) != (self.s2 is None):
            raise ValueError("give both s1 and s2 (or neither, with builtin)")
        if self.s1 is None and self.builtin is None:
            raise ValueError("give builtin or s1 and s2")
        return self


class InitialSpec(_Model):
    """``[initial]``: initial configuration and body velocity."""

    eta: list[Num] = Field(description="[x, y, z, φ, θ, ψ] (m, rad)", min_length=6, max_length=6)
    nu: list[Num] = Field([0.0] * 6, description="[u, v, w, p, q, r]", min_length=6, max_length=6)

    @model_validator(mode="after")
    def _pitch(self) -> InitialSpec:
        if any(not math.isfinite(v) for v in (*self.eta, *self.nu)):
            raise ValueError("initial values must be finite")
        if not abs(self.eta[4]) < math.pi / 2:
            raise ValueError(
                f"eta[4] (initial pitch θ) = {self.eta[4]:.4g} rad must lie in (-π/2, π/2) "
                "(Remark 1: Euler angles are singular at ±π/2)"
            )
        return self


if TYPE_CHECKING:  # generated below; a type checker sees a plain table
    ControllerSpec = _Model
    ScheduleSpec = _Model
    ScalingSpec = _Model
else:
    _ControllerTable = params_model(ControllerParams, "ControllerSpec", exclude=("h",))

    class ControllerSpec(_ControllerTable):
        """``[controller]``: VFO-ADR gains (defaults: the paper's Table 1).

        ``preset`` names a block of :mod:`vfoadr.scenarios.presets` whose values are the base of
        the table: the keys the file gives override them (a sub-table key by key).
        """

        preset: Annotated[
            str | None,
            WithJsonSchema(
                {"anyOf": [{"type": "string", "enum": list(preset_names())}, {"type": "null"}]}
            ),
        ] = Field(
            None,
            description="a named controller block as the base of this table (vfoadr list); the "
            "keys given here override it",
        )

        @model_validator(mode="before")
        @classmethod
        def _apply_preset(cls, data: Any) -> Any:
            from .presets import with_preset

            if isinstance(data, dict):
                return with_preset(data)
            return data

        @model_serializer(mode="wrap")
        def _dump(self, handler: Any) -> Any:
            # no preset: the table dumps as before the key existed
            out = handler(self)
            if self.preset is None and isinstance(out, dict):
                out.pop("preset", None)
            return out

    ScheduleSpec = ControllerSpec.model_fields["schedule"].annotation
    ScalingSpec = ControllerSpec.model_fields["scaling"].annotation


class CurrentSpec(_Model):
    """``[disturbances.current]``: an ocean current in {G}."""

    type: Literal["constant", "gauss-markov", "schedule"] = Field(
        "constant",
        description="constant (velocity, or speed with direction), gauss-markov (a first-order "
        "Gauss-Markov speed, Fossen 2021 §10.3.1) or schedule (first-order steps of speed and "
        "direction)",
    )
    velocity: list[Num] | None = Field(None, min_length=3, max_length=3, description="m/s in {G}")
    speed: NonNegNum | None = Field(None, description="m/s (with direction)")
    direction: Num = Field(0.0, description="horizontal direction β_c (rad)")
    vertical_angle: Num = Field(0.0, description="angle below the horizontal α_c (rad)")
    mu: NonNegNum = Field(
        0.1, description="gauss-markov: inverse time constant μ of the speed process (1/s)"
    )
    sigma: NonNegNum = Field(
        0.01, description="gauss-markov: intensity σ of the speed's white noise (m/s/√s)"
    )
    direction_sigma: NonNegNum = Field(
        0.0, description="gauss-markov: random-walk intensity of both direction angles (rad/√s)"
    )
    dt: SampleNum = Field(0.1, description="gauss-markov: sample time of the process (s)")
    seed: int = Field(0, ge=0, lt=2**63, description="gauss-markov: seed of the drawn process")
    # --- type "schedule": first-order steps of speed and direction (MSS SIMremus100) ---
    vertical_speed: Num = Field(0.0, description="schedule: vertical current w_c in {G} (m/s)")
    speed_step: tuple[NonNegNum, Num, RateNum] | None = Field(
        None, description="schedule: [t_switch (s), final speed (m/s), rate ω (1/s)]"
    )
    direction_step: tuple[NonNegNum, Num, RateNum] | None = Field(
        None, description="schedule: [t_switch (s), final direction (rad), rate ω (1/s)]"
    )

    @model_validator(mode="after")
    def _given(self) -> CurrentSpec:
        if self.type == "schedule" and self.velocity is not None:
            raise ValueError("a schedule current takes speed and direction, not velocity")
        if self.velocity is not None and self.speed is not None:
            raise ValueError("give either velocity or speed (with direction), not both")
        if self.type == "gauss-markov" and self.velocity is not None:
            raise ValueError("a gauss-markov current takes speed and direction, not velocity")
        return self


class NoiseSpec(_Model):
    """``[disturbances.noise]``: measurement noise on η."""

    white_std: list[NonNegNum] | NonNegNum = Field(0.0, description="std of white noise per axis")
    bias: list[Num] | Num = Field(0.0, description="constant bias per axis")
    seed: int = Field(
        0,
        ge=0,
        lt=2**53,
        description="noise stream (below 2**53, as every seed of a counter-based stream)",
    )
    wrap_yaw: bool = Field(False, description="report yaw wrapped to [-π, π)")

    @model_validator(mode="after")
    def _six_each(self) -> NoiseSpec:
        six("white_std", self.white_std)
        six("bias", self.bias)
        return self


#: The spectrum parameters each ``[disturbances.waves]`` spectrum takes, by their keys here.
WAVE_SPECTRUM_KEYS: dict[str, tuple[str, ...]] = {
    "jonswap": ("hs", "tp", "gamma"),
    "torsethaugen": ("hs", "tp"),
    "ittc-t0": ("hs", "tp"),
    "ittc-t1": ("hs", "t1"),
    "ittc-tz": ("hs", "tz"),
    "pierson-moskowitz": ("v20",),
    "jonswap-fetch": ("v10", "fetch"),
    "bretschneider": ("a", "b"),
}

if TYPE_CHECKING:
    HsNum: TypeAlias = float
    PeriodNum: TypeAlias = float
    GammaNum: TypeAlias = float
    WindNum: TypeAlias = float
    FetchNum: TypeAlias = float
    CoefNum: TypeAlias = float
    OmegaMaxNum: TypeAlias = float
    HeadingNum: TypeAlias = float
else:
    HsNum = bounded(gt=0, le=30.0)
    PeriodNum = bounded(ge=0.5, le=40.0)
    GammaNum = bounded(ge=1.0, le=20.0)
    WindNum = bounded(gt=0, le=100.0)
    FetchNum = bounded(gt=0, le=1e7)
    CoefNum = bounded(gt=0, le=1e6)
    OmegaMaxNum = bounded(ge=0.1, le=100.0)
    HeadingNum = bounded(ge=-100.0, le=100.0)


class WavesSpec(_Model):
    """``[disturbances.waves]``: a sea acting on the hull (SPEC §22)."""

    spectrum: Literal[
        "jonswap",
        "torsethaugen",
        "ittc-t0",
        "ittc-t1",
        "ittc-tz",
        "pierson-moskowitz",
        "jonswap-fetch",
        "bretschneider",
    ] = Field("jonswap", description="wave spectrum (MSS's waveSpectrum.m)")
    hs: HsNum | None = Field(None, description="significant wave height H_s (m)")
    tp: PeriodNum | None = Field(None, description="peak (modal) period T_p = 2π/ω₀ (s)")
    w0: OmegaMaxNum | None = Field(None, description="peak frequency ω₀ (rad/s), instead of tp")
    gamma: GammaNum = Field(3.3, description="jonswap: peak enhancement γ")
    t1: PeriodNum | None = Field(None, description="ittc-t1: mean period T₁ (s)")
    tz: PeriodNum | None = Field(None, description="ittc-tz: zero-crossing period T_z (s)")
    v20: WindNum | None = Field(None, description="pierson-moskowitz: wind at 20 m (m/s)")
    v10: WindNum | None = Field(None, description="jonswap-fetch: wind at 10 m (m/s)")
    fetch: FetchNum | None = Field(None, description="jonswap-fetch: fetch (m)")
    a: CoefNum | None = Field(None, description="bretschneider: A (m² s⁻⁴)")
    b: CoefNum | None = Field(None, description="bretschneider: B (s⁻⁴)")
    heading: HeadingNum = Field(
        0.0, description="direction the waves travel toward, from north (rad, within ±100)"
    )
    spreading: bool = Field(False, description="spread the energy over ±π/2 (cos²)")
    components: int = Field(100, ge=2, le=5000, description="frequencies N")
    directions: int = Field(16, ge=2, le=360, description="directions M with spreading")
    omega_max: OmegaMaxNum = Field(4.0, description="highest frequency (rad/s)")
    seed: int = Field(0, ge=0, lt=2**63, description="seed of the frequencies, directions, phases")
    model: Literal["relative", "loads"] = Field(
        "relative",
        description="relative: the particle velocity in the relative velocity (drag, fins, "
        "propeller; added mass sees its acceleration) plus the Froude-Krylov loads; loads: the "
        "first-order loads only (MSS's force RAOs)",
    )
    froude_krylov: bool = Field(True, description="the hull's Froude-Krylov force and moment")
    diffraction: bool = Field(
        True, description="loads model: the long-wave diffraction M_A u̇ (relative: always)"
    )

    @model_validator(mode="after")
    def _params(self) -> WavesSpec:
        need = WAVE_SPECTRUM_KEYS[self.spectrum]
        given = {
            k
            for k in ("hs", "tp", "w0", "t1", "tz", "v20", "v10", "fetch", "a", "b")
            if getattr(self, k) is not None
        }
        if self.tp is not None and self.w0 is not None:
            raise ValueError("give either tp or w0, not both")
        if self.spreading and self.components * self.directions > MAX_COMPONENTS:
            raise ValueError(
                f"components × directions must be at most {MAX_COMPONENTS} with spreading (the "
                f"step's cost grows with it), got {self.components} × {self.directions}"
            )
        if "tp" in need and self.w0 is not None:
            given = (given - {"w0"}) | {"tp"}
        missing = [k for k in need if k != "gamma" and k not in given]
        extra = sorted(given - set(need))
        if missing:
            alt = " (or w0)" if "tp" in missing else ""
            raise ValueError(f"spectrum {self.spectrum!r} needs {', '.join(missing)}{alt}")
        if extra:
            raise ValueError(
                f"spectrum {self.spectrum!r} takes {', '.join(k for k in need)}, not "
                f"{', '.join(extra)}"
            )
        return self

    def spectrum_params(self) -> tuple[float, ...]:
        """The parameters of :func:`vfoadr.waves.spectrum` in its order (ω₀ from T_p).

        Returns
        -------
        tuple of float
            The spectrum's parameters (``ittc-t0``: H_s and the modal period itself).
        """
        w0 = self.w0 if self.w0 is not None else (2.0 * math.pi / self.tp if self.tp else 0.0)
        values = {
            "hs": self.hs,
            "tp": w0,
            "gamma": self.gamma,
            "t1": self.t1,
            "tz": self.tz,
            "v20": self.v20,
            "v10": self.v10,
            "fetch": self.fetch,
            "a": self.a,
            "b": self.b,
        }
        keys = WAVE_SPECTRUM_KEYS[self.spectrum]
        if self.spectrum == "ittc-t0":
            # MSS's ITTC T0 form takes the modal period itself
            return (float(self.hs or 0.0), 2.0 * math.pi / w0)
        return tuple(float(values[k] or 0.0) for k in keys)


class DisturbanceSpec(_Model):
    """``[disturbances]``."""

    current: CurrentSpec | None = Field(
        None, description="an ocean current in {G} (omitted: still water)"
    )
    wrench: list[Num] | None = Field(
        None, min_length=6, max_length=6, description="constant external wrench in {B} (N, N m)"
    )
    noise: NoiseSpec | None = Field(
        None, description="measurement noise on η (omitted: exact measurement)"
    )
    waves: WavesSpec | None = Field(None, description="a sea acting on the hull (omitted: calm)")


if TYPE_CHECKING:
    SensorChannelSpec = _Model
    ImuChannelSpec = _Model
else:
    SensorChannelSpec = create_model(
        "SensorChannelSpec",
        __base__=_Model,
        __doc__="``[sensors.<channel>]``: changes to one channel of the suite (steps of h).",
        enabled=(bool, Field(True, description="false: the channel is exact (off)")),
        **channel_fields(SensorChannel),
    )
    ImuChannelSpec = create_model(
        "ImuChannelSpec",
        __base__=_Model,
        __doc__="``[sensors.imu]``: changes to the suite's IMU (steps of h, per-sample std).",
        enabled=(bool, Field(True, description="false: no IMU")),
        **channel_fields(ImuChannel),
    )

#: The channel tables of ``[sensors]`` and the parameter class each one builds.
CHANNEL_CLASSES: dict[str, type] = {**dict.fromkeys(CHANNELS, SensorChannel), "imu": ImuChannel}


class SensorsSpec(_Model):
    """``[sensors]``: a sensor suite (rates, latency, noise, drift, dropouts per channel).

    A channel table changes only the keys it gives, on top of the suite's channel (or of an exact
    channel with no noise when the suite has none).
    """

    suite: str = Field("ideal", description="ideal | mocap | mocap-imu | auv-nav (`vfoadr list`)")
    seed: int = Field(0, ge=0, lt=2**53, description="noise stream")
    scale: NonNegNum = Field(1.0, description="factor on every noise std and drift intensity")
    wrap_yaw: bool = Field(False, description="report yaw wrapped to [-π, π)")
    position: SensorChannelSpec | None = Field(
        None, description="changes to the position channel: x, y, z (m); omitted: the suite's"
    )
    attitude: SensorChannelSpec | None = Field(
        None, description="changes to the attitude channel: φ, θ, ψ (rad); omitted: the suite's"
    )
    depth: SensorChannelSpec | None = Field(
        None, description="changes to the depth channel: z only (m); omitted: the suite's"
    )
    dvl: SensorChannelSpec | None = Field(
        None,
        description="changes to the Doppler velocity log: u, v, w (m/s); omitted: the suite's",
    )
    gyro: SensorChannelSpec | None = Field(
        None, description="changes to the rate gyros: p, q, r (rad/s); omitted: the suite's"
    )
    imu: ImuChannelSpec | None = Field(
        None,
        description="changes to the IMU (gyros and accelerometers, read by a navigation "
        "filter); omitted: the suite's",
    )

    @model_validator(mode="after")
    def _known(self) -> SensorsSpec:
        from ..sensors import builtin_suites

        if self.suite not in builtin_suites():
            raise ValueError(
                f"suite: unknown suite {self.suite!r}; choose from {', '.join(builtin_suites())}"
            )
        return self

    def is_default(self) -> bool:
        """Whether it asks for exact measurement (``ideal``, no channel: the default sensor).

        Returns
        -------
        bool
            True for the ``ideal`` suite without ``wrap_yaw`` and with every channel table
            absent or disabled.
        """
        return (
            self.suite == "ideal"
            and not self.wrap_yaw
            and all(
                getattr(self, c) is None or not getattr(self, c).enabled for c in CHANNEL_CLASSES
            )
        )


# --- [navigation]: the filter between the sensors and the controller (SPEC "Navigation filter") ---

#: The navigation filters a scenario may name.
NAVIGATION_FILTERS = ("none", "eskf")

if TYPE_CHECKING:
    _NavBase = _Model
else:
    _NavBase = create_model(
        "_NavBase",
        __base__=_Model,
        **channel_fields(NavFilter, exclude=("h",)),
    )


class NavigationSpec(_NavBase):  # type: ignore[misc,valid-type]
    """``[navigation]``: the navigation filter between the sensors and the controller.

    ``filter = "eskf"`` puts the error-state Kalman filter there, told the figures of the
    scenario's ``[sensors]`` suite (:meth:`~vfoadr.core.nav_eskf_params.NavFilter.for_suite`);
    any other key replaces one of them. ``"none"`` (the default): the controller reads the
    sensors as they are.
    """

    filter: Literal["none", "eskf"] = Field(
        "none", description="none | eskf (error-state Kalman filter, SPEC §18)"
    )


class SimulationSpec(_Model):
    """``[simulation]``: horizon and step."""

    t_final: HorizonNum = Field(100.0, description="horizon (s)")
    h: StepNum = Field(1e-3, description="controller and plant step (s)")
    decimation: int = Field(10, ge=1, le=10**9, description="log every n-th sample")

    @model_validator(mode="after")
    def _whole(self) -> SimulationSpec:
        from ..simulation.integrators import step_count

        try:
            step_count(self.t_final, self.h)
        except ParameterError as exc:
            raise ValueError(exc.problem) from None
        return self


class MetricsSpec(_Model):
    """``[metrics]``: Table-2 windows (default: the paper's, scaled to the horizon)."""

    windows: list[tuple[Num, Num]] | None = Field(
        None,
        description="averaging windows (t1, t2] in s, 1 to 4, inside the horizon; default the "
        "paper's (40, 50] and (90, 100] scaled to t_final",
    )
    sup: tuple[Num, Num] | None = Field(
        None,
        description="window [t1, t2] of the ultimate bounds, inside the horizon; default the last "
        "tenth of it",
    )

    @model_validator(mode="after")
    def _ordered(self) -> MetricsSpec:
        from ..core.metrics import MAX_WINDOWS

        if self.windows is not None and not 0 < len(self.windows) <= MAX_WINDOWS:
            raise ValueError(f"windows: give 1 to {MAX_WINDOWS} windows, got {len(self.windows)}")
        named = [(f"windows[{i}]", w) for i, w in enumerate(self.windows or [])]
        if self.sup is not None:
            named.append(("sup", self.sup))
        for name, (t1, t2) in named:
            if not 0 <= t1 < t2:
                raise ValueError(f"{name}: need 0 <= t1 < t2 (s), got ({t1:g}, {t2:g})")
        return self


class OutputSpec(_Model):
    """``[output]``: what a CLI run writes."""

    figures: bool = Field(True, description="write the figures (PNG files)")
    netcdf: bool = Field(True, description="write the logged signals to results.nc (NetCDF)")
    csv: bool = Field(False, description="write the logged signals to results.csv")


class WatchSpec(_Model):
    """``[watch]``: when a run has lost its path or is crawling (SPEC §6.2).

    Each key left out takes the vehicle's default (:data:`vfoadr.vehicles.limits.WATCH`; the
    settling time: the start of the first averaging window, or the vehicle's shortest when
    later; the crawl speed: half of u_d).
    """

    enabled: bool = Field(True, description="judge the run (false: never lost, never crawling)")
    settle: NonNegNum | None = Field(
        None,
        description="settling time (s): nothing is judged before it; default the start "
        "of the first averaging window, or the vehicle's shortest (REMUS 100: 60 s, the "
        "paper's vehicles: 20 s) when later",
    )
    lost_distance: NonNegNum | None = Field(
        None,
        description="true ‖e_p‖ above which the vehicle is off its path (m); 0: no "
        "lost-path check; default the vehicle's (REMUS 100: 2 m, the paper's vehicles: 1 m)",
    )
    lost_time: NonNegNum | None = Field(
        None,
        description="how long ‖e_p‖ must stay above it (s); default the vehicle's "
        "(REMUS 100: 10 s, the paper's vehicles: 10 s)",
    )
    crawl_speed: NonNegNum | None = Field(
        None,
        description="smallest mean speed along the path over a block (m/s); default half "
        "of the controller's u_d",
    )
    crawl_time: NonNegNum | None = Field(
        None,
        description="length of a crawl block (s); 0: no crawl check; default the "
        "vehicle's (REMUS 100: 20 s, the paper's vehicles: 10 s)",
    )
    every: NonNegNum | None = Field(
        None,
        description="the samples judged are this far apart (s, a whole number of steps, at "
        "least one); default 0.1 s; 0: every sample",
    )


class ScenarioSpec(_Model):
    """A complete scenario (TOML top level), as the file says it: validated, nothing built.

    :class:`vfoadr.scenarios.Scenario` is this with :meth:`~vfoadr.scenarios.Scenario.build`.
    """

    name: PathName = Field(
        "custom",
        description="scenario name: 1 to 64 ASCII letters, digits, '.', '_' and '-', starting "
        "with a letter or a digit (it may become part of a file name)",
    )
    description: str = Field("", description="free text about the scenario")
    vehicle: VehicleSpec = Field(
        default_factory=VehicleSpec, description="the vehicle and its scale factors"
    )
    path: PathSpec = Field(default_factory=PathSpec, description="the path to follow")
    initial: InitialSpec = Field(description="initial configuration η and body velocity ν")
    controller: ControllerSpec = Field(
        default_factory=ControllerSpec, description="VFO-ADR gains (defaults: the paper's Table 1)"
    )
    disturbances: DisturbanceSpec = Field(
        default_factory=DisturbanceSpec, description="current, external wrench and noise"
    )
    sensors: SensorsSpec | None = Field(
        None, description="a sensor suite (omitted: exact measurement, or disturbances.noise)"
    )
    navigation: NavigationSpec | None = Field(
        None, description="a navigation filter (omitted: the controller reads the sensors)"
    )
    simulation: SimulationSpec = Field(
        default_factory=SimulationSpec, description="horizon, step and logging decimation"
    )
    metrics: MetricsSpec = Field(
        default_factory=MetricsSpec, description="Table-2 averaging windows and sup window"
    )
    output: OutputSpec = Field(
        default_factory=OutputSpec, description="which files a CLI run writes"
    )
    watch: WatchSpec = Field(
        default_factory=WatchSpec,
        description="when a run has lost its path or is crawling (defaults: the vehicle's)",
    )
