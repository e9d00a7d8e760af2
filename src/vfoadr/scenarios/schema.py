"""Scenario files: a pydantic schema validated at the edge, and the objects it builds.

A scenario names a vehicle, a path, the initial condition, the controller gains and schedule,
disturbances, the horizon and step, the metric windows and the outputs. Unknown keys, wrong types
and out-of-range values are rejected with the dotted name of the field. Angles and other numbers
may be written as short arithmetic strings such as ``"pi/6"``.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import operator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    WithJsonSchema,
    create_model,
    model_serializer,
    model_validator,
)

from ..core.declare import MAX_MAGNITUDE, Param, check_value, spec_of
from ..core.nav_eskf_params import NavFilter, check_suite
from ..core.sensor_suite_params import CHANNELS, ImuChannel, SensorChannel
from ..core.vfo_adr_params import ControllerParams
from ..edges import PathName
from ..errors import ParameterError, PathError, ScenarioError
from .presets import controller_preset, preset_names

__all__ = [
    "BuiltScenario",
    "ControllerSpec",
    "CurrentSpec",
    "DisturbanceSpec",
    "MetricsSpec",
    "NoiseSpec",
    "OutputSpec",
    "PathSpec",
    "ScalingSpec",
    "Scenario",
    "ScheduleSpec",
    "SensorChannelSpec",
    "SensorsSpec",
    "SimulationSpec",
    "VehicleSpec",
    "WatchSpec",
]


_BINOPS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}


def _const_eval(node: ast.AST) -> float:
    # whitelist: numbers, pi, e, + - * / ** and parentheses; nothing is executed
    if (
        isinstance(node, ast.Constant)
        and isinstance(node.value, int | float)
        and not isinstance(node.value, bool)
    ):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in ("pi", "e"):
        return math.pi if node.id == "pi" else math.e
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        v = _const_eval(node.operand)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        left, right = _const_eval(node.left), _const_eval(node.right)
        if isinstance(node.op, ast.Pow) and abs(right) > 64:
            raise ValueError("exponent too large")
        return _BINOPS[type(node.op)](left, right)
    got = ast.unparse(node)[:40]
    raise ValueError(f"only numbers, pi, e and + - * / ** are allowed, got {got!r}")


def _number(value: Any) -> Any:
    """Accept a number or a constant arithmetic string (``"pi/6"``, ``"-pi/3"``)."""
    if isinstance(value, str):
        if len(value) > 200:
            raise ValueError("expression too long")
        try:
            tree = ast.parse(value.strip(), mode="eval")
            return _const_eval(tree.body)
        except SyntaxError:
            # the parser's own words ("<unknown>, line 0") are not the user's business
            why = "empty" if not value.strip() else "not valid arithmetic"
            raise ValueError(f"{value!r} is not a number or constant expression ({why})") from None
        except (ValueError, ZeroDivisionError, OverflowError) as exc:
            raise ValueError(f"{value!r} is not a number or constant expression ({exc})") from None
    return value


def _checker(
    gt: float | None = None,
    ge: float | None = None,
    allow_inf: bool = False,
    le: float | None = None,
    cap: bool = True,
) -> AfterValidator:
    # the check of a number in a scenario file: finite (or +inf where allowed), then its bounds
    def check(v: float) -> float:
        if not (math.isfinite(v) or (allow_inf and v == math.inf)):
            raise ValueError(f"must be a finite number, got {v!r}")
        if cap and le is None and math.isfinite(v) and abs(v) > MAX_MAGNITUDE:
            raise ValueError(
                f"must lie within ±{MAX_MAGNITUDE:g} (keeps the run finite), got {v!r}"
            )
        if gt is not None and not v > gt:
            raise ValueError(f"must be > {gt:g}, got {v!r}")
        if ge is not None and not v >= ge:
            raise ValueError(f"must be >= {ge:g}, got {v!r}")
        if le is not None and not v <= le:
            raise ValueError(f"must be <= {le:g}, got {v!r}")
        return v

    return AfterValidator(check)


def bounded(gt: float | None = None, ge: float | None = None, le: float | None = None) -> Any:
    """The type of a scenario number with its range (a number or a constant expression).

    Parameters
    ----------
    gt, ge, le : float, optional
        Exclusive lower, inclusive lower and inclusive upper bound.

    Returns
    -------
    typing.Annotated
    """
    extra = {} if le is None else {"maximum": le}
    return Annotated[
        float,
        BeforeValidator(_number),
        _checker(gt=gt, ge=ge, le=le),
        WithJsonSchema(_json(gt, ge, **extra)),
    ]


_TEXT = {"type": "string", "description": "a constant expression: numbers, pi, e, + - * / **"}


def _json(gt: float | None = None, ge: float | None = None, **extra: Any) -> dict[str, Any]:
    # JSON schema of a number that may also be written as an expression string ("-pi/4")
    number: dict[str, Any] = {"type": "number", **extra}
    if gt is not None:
        number["exclusiveMinimum"] = gt
    if ge is not None:
        number["minimum"] = ge
    return {"anyOf": [number, _TEXT]}


Num = Annotated[float, BeforeValidator(_number), _checker(), WithJsonSchema(_json())]
PosNum = Annotated[float, BeforeValidator(_number), _checker(gt=0), WithJsonSchema(_json(gt=0))]
NonNegNum = Annotated[float, BeforeValidator(_number), _checker(ge=0), WithJsonSchema(_json(ge=0))]
#: A number whose range a parameter declaration checks (+inf passes here).
AnyNum = Annotated[float, BeforeValidator(_number), _checker(allow_inf=True, cap=False)]

#: Range of a scenario's step h (s): a microsecond to a second.
MIN_STEP, MAX_STEP = 1e-6, 1.0
#: Longest horizon of a scenario (s): about 115 days.
MAX_T_FINAL = 1e7
#: Time constant of a sampled disturbance, rate of a schedule (s, 1/s): finite sample counts.
MIN_SAMPLE, MAX_RATE = 1e-4, 1e6

if TYPE_CHECKING:
    StepNum: TypeAlias = float
    HorizonNum: TypeAlias = float
    SampleNum: TypeAlias = float
    RateNum: TypeAlias = float
else:
    StepNum = bounded(ge=MIN_STEP, le=MAX_STEP)
    HorizonNum = bounded(gt=0, le=MAX_T_FINAL)
    SampleNum = bounded(ge=MIN_SAMPLE, le=MAX_T_FINAL)
    RateNum = bounded(gt=0, le=MAX_RATE)


def _six(name: str, v: list[float] | float, *, positive: bool = False) -> list[float]:
    vals = [float(v)] * 6 if isinstance(v, int | float) else list(v)
    if len(vals) != 6:
        raise ValueError(f"{name} needs 6 values (or one for all), got {len(vals)}")
    if any(not math.isfinite(x) for x in vals):
        raise ValueError(f"{name} values must be finite")
    if positive and any(x <= 0 for x in vals):
        raise ValueError(f"{name} values must be > 0, got {vals}")
    return vals


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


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


def _param_type(name: str, p: Param) -> Any:
    # the type of one declared parameter in a scenario file, checked by the declaration itself
    base: Any = (list[AnyNum] | AnyNum) if p.size > 1 else AnyNum
    if p.optional:
        base = base | None

    def check(v: Any) -> Any:
        try:
            check_value(name, v, p)
        except ParameterError as exc:
            where = exc.name[len(name) :]  # "[4]" for a vector entry
            msg = f"entry {where[1:-1]} {exc.problem}" if where else exc.problem
            raise ValueError(msg) from None
        return v

    choices: dict[str, Any] = {} if p.choices is None else {"enum": list(p.choices)}
    if p.le is not None:
        choices["maximum"] = p.le
    if p.lt is not None:
        choices["exclusiveMaximum"] = p.lt
    one = _json(p.gt, p.ge, **choices)
    schema: dict[str, Any] = (
        {"anyOf": [{"type": "array", "items": one, "minItems": p.size, "maxItems": p.size}, one]}
        if p.size > 1
        else one
    )
    if p.optional:
        schema = {"anyOf": [schema, {"type": "null"}]}
    return Annotated[base, AfterValidator(check), WithJsonSchema(schema)]


def params_model(cls: type, name: str, *, exclude: tuple[str, ...] = ()) -> type[BaseModel]:
    """The scenario-file table of a declared parameter class (:mod:`vfoadr.core.declare`).

    Each declared field becomes a key with its default, description and unit; its value is
    checked by the declaration's own :func:`~vfoadr.core.declare.check_value`. A group becomes a
    sub-table; an optional group gets an ``enabled`` key.

    Parameters
    ----------
    cls : dataclass type
    name : str
        Model name.
    exclude : tuple of str
        Fields given elsewhere in the file (the controller's step is ``simulation.h``).

    Returns
    -------
    type of BaseModel
    """
    fields: dict[str, Any] = {}
    defaults = cls()
    for f in dataclasses.fields(cls):
        p = spec_of(f)
        if p is None or f.name in exclude:
            continue
        desc = p.doc + (f" ({p.unit})" if p.unit else "")
        default = getattr(defaults, f.name)
        if p.nested is not None:
            sub = params_model(p.nested, f"{p.nested.__name__}Spec", exclude=())
            if p.optional:
                sub = create_model(
                    f"{p.nested.__name__}Spec",
                    __base__=sub,
                    __doc__=sub.__doc__,
                    enabled=(bool, Field(default is not None, description="switch it on")),
                )
            fields[f.name] = (sub, Field(default_factory=sub, description=desc or None))
            continue
        if isinstance(default, np.ndarray | tuple):
            default = [float(x) for x in default]
        fields[f.name] = (_param_type(f.name, p), Field(default, description=desc or None))
    doc = (cls.__doc__ or "").strip().split("\n\n")[0]
    return create_model(name, __base__=_Model, __doc__=doc, **fields)


def params_from_model(cls: type, model: BaseModel, **given: Any) -> Any:
    """The parameter object a :func:`params_model` table describes.

    Parameters
    ----------
    cls : dataclass type
    model : BaseModel
        A validated table.
    **given
        Fields given elsewhere (``h``).

    Returns
    -------
    cls instance

    Raises
    ------
    ParameterError
        For what only the whole object can check (ω_o h).
    """
    kwargs: dict[str, Any] = dict(given)
    for f in dataclasses.fields(cls):
        p = spec_of(f)
        if p is None or f.name in given:
            continue
        v = getattr(model, f.name)
        if p.nested is not None:
            if p.optional and not v.enabled:
                kwargs[f.name] = None
            else:
                kwargs[f.name] = params_from_model(p.nested, v)
        else:
            kwargs[f.name] = v
    return cls(**kwargs)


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
        _six("white_std", self.white_std)
        _six("bias", self.bias)
        return self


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


# --- [sensors]: the multi-channel sensor (vfoadr.sensors, SPEC "Sensor models") ---


def _channel_fields(cls: type, exclude: tuple[str, ...] = ()) -> dict[str, Any]:
    # every key optional with default None: "the suite's value" (survives a dump and reload)
    out: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        p = spec_of(f)
        if p is not None and f.name not in exclude:
            desc = p.doc + (f" ({p.unit})" if p.unit else "") + "; default: the suite's"
            typ = _param_type(f.name, dataclasses.replace(p, optional=True))
            out[f.name] = (typ, Field(None, description=desc))
    return out


if TYPE_CHECKING:
    SensorChannelSpec = _Model
    ImuChannelSpec = _Model
else:
    SensorChannelSpec = create_model(
        "SensorChannelSpec",
        __base__=_Model,
        __doc__="``[sensors.<channel>]``: changes to one channel of the suite (steps of h).",
        enabled=(bool, Field(True, description="false: the channel is exact (off)")),
        **_channel_fields(SensorChannel),
    )
    ImuChannelSpec = create_model(
        "ImuChannelSpec",
        __base__=_Model,
        __doc__="``[sensors.imu]``: changes to the suite's IMU (steps of h, per-sample std).",
        enabled=(bool, Field(True, description="false: no IMU")),
        **_channel_fields(ImuChannel),
    )

#: The channel tables of ``[sensors]`` and the parameter class each one builds.
_CHANNEL_CLASSES: dict[str, type] = {**dict.fromkeys(CHANNELS, SensorChannel), "imu": ImuChannel}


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
                getattr(self, c) is None or not getattr(self, c).enabled for c in _CHANNEL_CLASSES
            )
        )

    def build(self, h: float) -> Any:
        """The :class:`~vfoadr.core.sensor_suite_params.SensorSuite` for the step h.

        Parameters
        ----------
        h : float
            Controller step (s), the unit of every channel's period and delay.

        Returns
        -------
        SensorSuite
            The named suite bound to ``h``, with the channel tables' changes applied (a
            disabled table turns its channel off).

        Raises
        ------
        ScenarioError
            Naming the field (``sensors.position.delay: ...``).
        """
        from ..sensors import suite

        try:
            base = suite(self.suite, h, seed=self.seed, scale=self.scale, wrap_yaw=self.wrap_yaw)
        except ParameterError as exc:
            raise ScenarioError(f"{exc.name}: {exc.problem}") from None
        changes: dict[str, Any] = {}
        for c, cls in _CHANNEL_CLASSES.items():
            spec = getattr(self, c)
            if spec is None:
                continue
            if not spec.enabled:
                changes[c] = None
                continue
            ch = getattr(base, c) or cls()
            kw = {f.name: getattr(ch, f.name) for f in dataclasses.fields(cls)}
            kw.update({k: v for k in kw if (v := getattr(spec, k)) is not None})
            try:
                changes[c] = cls(**kw)
            except ParameterError as exc:
                raise ScenarioError(f"sensors.{c}.{exc.name}: {exc.problem}") from None
        return base.with_(**changes)


# --- [navigation]: the filter between the sensors and the controller (SPEC "Navigation filter") ---

#: The navigation filters a scenario may name.
NAVIGATION_FILTERS = ("none", "eskf")

if TYPE_CHECKING:
    _NavBase = _Model
else:
    _NavBase = create_model(
        "_NavBase",
        __base__=_Model,
        **_channel_fields(NavFilter, exclude=("h",)),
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

    def build(self, h: float, sensors: Any) -> Any:
        """The :class:`~vfoadr.core.nav_eskf_params.NavFilter` for the suite, or None.

        Raises
        ------
        ScenarioError
            Naming the field (``navigation.position_std: ...``), or the channel the suite lacks.
        """
        given = {
            f.name: v
            for f in dataclasses.fields(NavFilter)
            if f.name != "h"
            and f.name in type(self).model_fields
            and (v := getattr(self, f.name)) is not None
        }
        if self.filter == "none":
            if given:
                raise ScenarioError(
                    f"navigation.{next(iter(given))}: no filter to set (navigation.filter is "
                    f"'none'; choose from {', '.join(NAVIGATION_FILTERS)})"
                )
            return None
        if sensors is None:
            raise ScenarioError(
                "navigation.filter: the filter fuses a sensor suite; give [sensors] suite = "
                "'auv-nav', 'mocap-imu', ... (`vfoadr list`)"
            )
        try:
            nav = NavFilter.for_suite(sensors, **given)
            check_suite(nav, sensors)
        except ParameterError as exc:
            name = exc.name if exc.name.startswith("navigation") else f"navigation.{exc.name}"
            raise ScenarioError(f"{name}: {exc.problem}") from None
        return nav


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

    def resolve(self, t_final: float) -> tuple[Any, tuple[str, ...]]:
        """The metric windows of a run of horizon ``t_final``, and notes on what was adapted.

        Parameters
        ----------
        t_final : float
            Horizon (s).

        Returns
        -------
        windows : tuple
            ``(averages, sup)``: the averaging windows, a tuple of ``(t1, t2]`` pairs (s), and
            the window ``[t1, t2]`` of the ultimate bounds (s); the file's where given, else the
            paper's scaled to ``t_final``.
        notes : tuple of str
            What was adapted (the paper's windows scaled to a horizon other than 100 s).

        Raises
        ------
        ScenarioError
            For a window given in the file that reaches past the horizon.
        """
        T = float(t_final)
        notes: list[str] = []
        from ..simulation.metrics import Windows

        paper = Windows.paper(T)
        avg: tuple[tuple[float, float], ...] = tuple(paper.averages)
        if self.windows is not None:
            avg = tuple((float(a), float(b)) for a, b in self.windows)
        sup = paper.sup if self.sup is None else (float(self.sup[0]), float(self.sup[1]))
        given = [(f"windows[{i}]", w) for i, w in enumerate(avg)] if self.windows else []
        if self.sup is not None:
            given.append(("sup", sup))
        for name, (t1, t2) in given:
            if t2 > T * (1 + 1e-12):
                raise ScenarioError(
                    f"metrics.{name}: ({t1:g}, {t2:g}] ends after t_final = {T:g} s; give windows "
                    "inside the horizon, or leave them out for the paper's, scaled to it"
                )
        if (self.windows is None or self.sup is None) and T != 100.0:
            shown = ", ".join(f"({a:g}, {b:g}]" for a, b in avg)
            notes.append(
                f"metrics: the paper's windows scaled to the {T:g}-s horizon: {shown}, "
                f"sup [{sup[0]:g}, {sup[1]:g}]"
            )
        return (avg, sup), tuple(notes)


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

    def resolve(self, vehicle: str, u_d: float | None, windows: Any) -> Any:
        """The :class:`~vfoadr.simulation.metrics.PathWatch` of a run, or None when disabled.

        Parameters
        ----------
        vehicle : str
            Vehicle name (its defaults).
        u_d : float or None
            The controller's desired speed (m/s).
        windows : Windows
            The run's metric windows.

        Returns
        -------
        PathWatch or None
            The vehicle's criteria with the keys given here; None with ``enabled = false``.
        """
        from ..simulation.metrics import PathWatch

        if not self.enabled:
            return None
        base = PathWatch.default(vehicle, u_d, windows)
        given = {
            k: float(v) for k, v in self.model_dump(exclude={"enabled"}).items() if v is not None
        }
        if self.crawl_speed is not None:
            from ..vehicles.limits import check_speed

            # a floor faster than the vehicle goes would call every run a crawl
            check_speed(vehicle, float(self.crawl_speed), "watch.crawl_speed")
        return dataclasses.replace(base, **given)


class Scenario(_Model):
    """A complete scenario (TOML top level).

    Build the numeric objects with :meth:`build`; run with :func:`vfoadr.scenarios.run_scenario`.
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

    def build(self) -> BuiltScenario:
        """Validate across fields and build vehicle, path, controller and environment.

        Returns
        -------
        BuiltScenario
            Vehicle, path, controller parameters, initial state, environment, measurement,
            windows and sensor objects of the scenario.

        Raises
        ------
        ScenarioError
            Naming the field or the cause (ω_o h too large, a path whose gradients vanish or
            are collinear at the start, an unknown vehicle or path, ...).
        """
        from ..paths import ExpressionPath, check_point, get_path
        from ..simulation.metrics import Windows
        from ..vehicles import get_vehicle

        try:
            v = get_vehicle(self.vehicle.name)
        except ParameterError as exc:
            raise ScenarioError(f"vehicle.name: {exc.problem}") from None
        vs = self.vehicle
        scales = (vs.mass_scale, vs.inertia_scale, vs.added_mass_scale, vs.damping_scale)
        if scales != (1.0, 1.0, 1.0, 1.0):
            import dataclasses

            M_RB = v.M_RB.copy()
            M_RB[:3, :] *= vs.mass_scale
            M_RB[3:, :3] *= vs.mass_scale
            M_RB[3:, 3:] *= vs.inertia_scale
            cf = v.crossflow
            if cf is not None:
                cf = dataclasses.replace(cf, cd=cf.cd * vs.damping_scale)
            ld = v.lift_drag
            if ld is not None:
                ld = dataclasses.replace(ld, cd0=ld.cd0 * vs.damping_scale)
            try:
                # W and B scale together: the body stays as buoyant as the nominal one
                v = v.with_(
                    M_RB=M_RB,
                    M_A=v.M_A * vs.added_mass_scale,
                    D_l=v.D_l * vs.damping_scale,
                    D_q=v.D_q * vs.damping_scale,
                    W=v.W * vs.mass_scale,
                    B=v.B * vs.mass_scale,
                    crossflow=cf,
                    lift_drag=ld,
                )
            except ParameterError as exc:
                raise ScenarioError(f"vehicle: scaled parameters invalid: {exc}") from None
        if vs.delta_max is not None:
            v = _actuated_limits(v, vs.delta_max)
        if vs.propeller_schedule is not None:
            v = _actuated_schedule(v, vs.propeller_schedule)
        ps = self.path
        try:
            if ps.waypoints is not None:
                from ..paths import waypoint_path

                wp = ps.waypoints
                path = waypoint_path(wp.x, wp.y, wp.z, radius=wp.radius)
            elif ps.s1 is not None:
                path = ExpressionPath(ps.s1, ps.s2 or "", ps.params, name="custom", sigma=ps.sigma)
            else:
                path = get_path(str(ps.builtin), **ps.params, sigma=ps.sigma)
            eta0 = np.array(self.initial.eta, dtype=float)
            check_point(path, eta0[:3])
            if ps.s1 is not None:
                _check_surfaces_meet(path, eta0[:3])
        except PathError as exc:
            raise ScenarioError(f"path: {exc}") from None
        except TypeError as exc:
            raise ScenarioError(f"path.params: {exc}") from None
        c = self.controller
        preset = getattr(c, "preset", None)
        if preset is not None and controller_preset(preset).vehicle != self.vehicle.name:
            raise ScenarioError(
                f"controller.preset: {preset!r} is the block of vehicle "
                f"{controller_preset(preset).vehicle}, not of {self.vehicle.name} (give the "
                "controller keys instead)"
            )
        try:
            params = params_from_model(ControllerParams, c, h=self.simulation.h)
        except ParameterError as exc:
            raise ScenarioError(f"controller.{exc.name}: {exc.problem}") from None
        from ..vehicles.limits import check_speed

        check_speed(self.vehicle.name, params.u_d)
        (averages, sup), notes = self.metrics.resolve(self.simulation.t_final)
        sensors = None
        if self.sensors is not None and not self.sensors.is_default():
            if _measurement(self.disturbances.noise) is not None:
                raise ScenarioError(
                    "sensors: give either [sensors] or [disturbances.noise], not both (the "
                    "suite's channels take std and bias: sensors.position.std, ...)"
                )
            sensors = self.sensors.build(self.simulation.h)
        navigation = None
        if self.navigation is not None:
            navigation = self.navigation.build(self.simulation.h, sensors)
        windows = Windows(averages=averages, sup=sup, t_off=params.t_off)
        try:
            watch = self.watch.resolve(self.vehicle.name, params.u_d, windows)
        except ParameterError as exc:
            raise ScenarioError(f"{exc.name}: {exc.problem}") from None
        try:
            env = _environment(self.disturbances, self.simulation.t_final)
        except ParameterError as exc:
            raise ScenarioError(f"disturbances.{exc.name}: {exc.problem}") from None
        return BuiltScenario(
            scenario=self,
            vehicle=v,
            path=path,
            params=params,
            eta0=eta0,
            nu0=np.array(self.initial.nu, dtype=float),
            t_final=self.simulation.t_final,
            env=env,
            measurement=_measurement(self.disturbances.noise),
            windows=windows,
            decimation=self.simulation.decimation,
            notes=notes,
            sensors=sensors,
            navigation=navigation,
            watch=watch,
        )


def _actuated_schedule(v: Any, sched: list[float]) -> Any:
    # vehicle.propeller_schedule: an open-loop rpm ramp of an actuated vehicle
    act = getattr(v, "actuators", None)
    if act is None:
        raise ScenarioError(
            f"vehicle.propeller_schedule: {v.name!r} has no propeller (only actuated vehicles, "
            "such as remus100-actuated, take a schedule)"
        )
    n0, n1, rate = (float(x) for x in sched)
    if rate <= 0.0:
        raise ScenarioError(f"vehicle.propeller_schedule: the rate must be > 0 rpm/s, got {rate:g}")
    try:
        return v.with_(actuators=dataclasses.replace(act, rpm_start=n0, rpm_end=n1, rpm_rate=rate))
    except ParameterError as exc:
        raise ScenarioError(f"vehicle.propeller_schedule: {exc.problem}") from None


def _check_surfaces_meet(path: Any, p0: Any) -> None:
    # two surfaces that never meet (or only far from the start) give a path the vehicle cannot
    # reach: refused before the run, not found out as a run that goes nowhere
    try:
        path.project(p0, max_iter=500)
    except PathError as exc:
        raise PathError(
            f"the surfaces s1 = 0 and s2 = 0 do not meet near the initial position "
            f"({', '.join(f'{v:g}' for v in p0)}): {exc}; check [path] s1, s2 and [initial] eta"
        ) from None


def _actuated_limits(v: Any, delta_max: float) -> Any:
    # vehicle.delta_max: the fin limit of an actuated vehicle
    act = getattr(v, "actuators", None)
    if act is None:
        raise ScenarioError(
            f"vehicle.delta_max: {v.name!r} has no fins (only actuated vehicles, such as "
            "remus100-actuated, take a deflection limit)"
        )
    try:
        return v.with_(actuators=dataclasses.replace(act, delta_max=delta_max))
    except ParameterError as exc:
        raise ScenarioError(f"vehicle.delta_max: {exc.problem}") from None


def _environment(d: DisturbanceSpec, duration: float) -> Any:
    from ..environment import (
        ConstantCurrent,
        ConstantWrench,
        Environment,
        GaussMarkovCurrent,
        current_from_speed_direction,
    )

    current: Any = None
    if d.current is not None:
        cs = d.current
        if cs.type == "schedule":
            from ..scheduled_current import FirstOrderStep, ScheduledCurrent

            current = ScheduledCurrent(
                cs.speed or 0.0,
                cs.direction,
                cs.vertical_speed,
                None if cs.speed_step is None else FirstOrderStep(*cs.speed_step),
                None if cs.direction_step is None else FirstOrderStep(*cs.direction_step),
            )
        elif cs.type == "constant":
            vel = (
                np.array(cs.velocity, dtype=float)
                if cs.velocity is not None
                else current_from_speed_direction(cs.speed or 0.0, cs.direction, cs.vertical_angle)
            )
            current = ConstantCurrent(vel)
        else:
            current = GaussMarkovCurrent(
                cs.speed or 0.0,
                mu=cs.mu,
                sigma=cs.sigma,
                beta=cs.direction,
                alpha=cs.vertical_angle,
                direction_sigma=cs.direction_sigma,
                duration=duration + 1.0,
                dt=cs.dt,
                seed=cs.seed,
            )
    wrench = None if d.wrench is None else ConstantWrench(np.array(d.wrench, dtype=float))
    if current is None and wrench is None:
        return None
    return Environment(current=current, wrench=wrench)


def _measurement(n: NoiseSpec | None) -> Any:
    if n is None:
        return None
    std = np.array(_six("white_std", n.white_std), dtype=float)
    bias = np.array(_six("bias", n.bias), dtype=float)
    if not np.any(std) and not np.any(bias) and not n.wrap_yaw:
        return None
    # h is bound when the scenario is run (see BuiltScenario.measurement_for)
    return (std, bias, n.seed, n.wrap_yaw)


@dataclass(frozen=True)
class BuiltScenario:
    """The numeric objects of a validated scenario, ready to simulate.

    Built by :meth:`Scenario.build`, not by hand.

    Parameters
    ----------
    scenario : Scenario
        The validated scenario it was built from.
    vehicle : VehicleParams or ActuatedVehicleParams
        The vehicle, with the file's scale factors and actuator settings applied.
    path : path object
        The path to follow (a built-in path, an expression path or a waypoint route).
    params : ControllerParams
        The controller's VFO-ADR parameters, with the step ``simulation.h``.
    eta0 : ndarray, shape (6,)
        Initial configuration η(0) = [x, y, z, φ, θ, ψ] (m, rad).
    nu0 : ndarray, shape (6,)
        Initial body velocity ν(0) = [u, v, w, p, q, r] (m/s, rad/s).
    t_final : float
        Horizon (s).
    env : Environment or None
        Current and external wrench; ``None`` for still water and no wrench.
    measurement : tuple or None
        ``(white_std, bias, seed, wrap_yaw)`` of ``[disturbances.noise]``, bound to the step by
        :meth:`measurement_model`; ``None`` for exact measurement.
    windows : Windows
        Table-2 metric windows and the controller's ``t_off``.
    decimation : int
        Log every n-th sample (>= 1).
    notes : tuple of str
        What was adapted while building (scaled metric windows).
    sensors : SensorSuite or None
        The ``[sensors]`` suite bound to h; ``None``: the default sensor, ``measurement``
        applies.
    navigation : NavFilter or None
        The ``[navigation]`` filter's settings; ``None``: the controller reads the sensors.
    watch : PathWatch or None
        The ``[watch]`` criteria of a lost path and a crawl; ``None``: not watched.
    """

    scenario: Scenario
    vehicle: Any
    path: Any
    params: Any
    eta0: np.ndarray
    nu0: np.ndarray
    t_final: float
    env: Any
    measurement: Any
    windows: Any
    decimation: int
    notes: tuple[str, ...] = ()
    #: The ``[sensors]`` suite bound to h (None: the default sensor, ``measurement`` applies).
    sensors: Any = None
    #: The ``[navigation]`` filter's settings (None: the controller reads the sensors).
    navigation: Any = None
    #: The ``[watch]`` criteria (None: not watched).
    watch: Any = None

    @property
    def components(self) -> Any:
        """The default components, with the multi-channel sensor when ``[sensors]`` selects it
        and the filter ``[navigation]`` names."""
        from ..engine import Components

        if self.sensors is None:
            return Components()
        nav = getattr(self.navigation, "navigation_module", None)
        if nav is None:
            return Components(sensor="vfoadr.core.sensor_suite")
        return Components(sensor="vfoadr.core.sensor_suite", navigation=str(nav))

    def case(self, params: Any = None, components: Any = None) -> Any:
        """The scenario as one :class:`vfoadr.engine.Case` of the core loop.

        Parameters
        ----------
        params : parameter object, optional
            The controller's parameters (default: the scenario's VFO-ADR gains).
        components : Components, optional
            Plant, controller and sensor modules (default: VFO-ADR, the vehicle's plant, the
            scenario's sensor); components that keep the default sensor get the scenario's.

        Returns
        -------
        Case
            The vehicle, path, parameters, initial state, horizon, environment, windows,
            measurement model, components and navigation filter of one run.
        """
        from ..engine import Case, Components

        comp = self.components if components is None else components
        if comp.sensor == Components().sensor:
            comp = dataclasses.replace(comp, sensor=self.components.sensor)

        return Case(
            self.vehicle,
            self.path,
            self.params if params is None else params,
            self.eta0,
            self.nu0,
            self.t_final,
            self.env,
            self.windows,
            self.measurement_model(),
            comp,
            self.navigation,
            self.watch,
        )

    def measurement_model(self) -> Any:
        """The measurement model bound to the step (the ``[sensors]`` suite when given).

        Returns
        -------
        SensorSuite or MeasurementNoise or None
            The ``[sensors]`` suite; else the ``[disturbances.noise]`` model at the controller's
            step; ``None`` for exact measurements.
        """
        if self.sensors is not None:
            return self.sensors
        if self.measurement is None:
            return None
        from ..measurement import MeasurementNoise

        std, bias, seed, wrap = self.measurement
        return MeasurementNoise(std, bias, seed, self.params.h, wrap)
