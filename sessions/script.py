"""Impulse scripts: what an operator does in a replayed session, as validated YAML.

A script says where the robot starts, how long to run, and which nudges to give: at a time,
or when the end effector passes near a point. Validation is pydantic's; a bad script is a
`ScriptError` whose message names every bad field (`impulses.2.force: ...`), never a
traceback.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    model_validator,
)

from nudge.sim.sensor_faults import Fault


class ScriptError(ValueError):
    """An impulse script that cannot be used; the message lists each problem by field."""


# Every number in a script: a real, finite number. Not a boolean (YAML's `true` would be 1),
# not a string, not .inf or .nan (they would run, and put NaN into the log).
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Count = Annotated[int, Field(strict=True)]
TIMESTEP = 0.001  # [s] the plants' step: an impulse shorter than this could fall between


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Start(BaseModel):
    """The family to start on and any parameter values [SI]; the rule files' defaults for
    the rest. Which families and parameters exist is the rule files' business, so they are
    checked against the loaded rules when the run is assembled."""

    model_config = ConfigDict(extra="allow", frozen=True)
    shape: str = Field(description="trajectory family to start on")

    @model_validator(mode="after")
    def _numbers(self) -> Start:
        for name, value in (self.model_extra or {}).items():
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0 \
                    or not math.isfinite(value):
                raise ValueError(f"'{name}' must be a positive, finite number [m], "
                                 f"got {value!r}")
        return self

    @property
    def params(self) -> dict[str, float]:
        return {name: float(value) for name, value in (self.model_extra or {}).items()}


# [N] the largest force component a script may give: ten times a protective stop's limit,
# a blow no person gives with a hand; beyond it the plant's numbers would mean nothing.
MAX_FORCE = 5000.0
MAX_PUSH = 5.0  # [s] the longest nudge-like push; a `hold` (a lean) may last the whole run
MAX_HOLD = 3600.0  # [s]
HOLD_RAMP = 0.2  # [s] a hold builds up and lets go over this long (sessions/operator.py)
Force = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_FORCE, le=MAX_FORCE)]


class Impulse(_Strict):
    """One nudge: a force in the path plane for `duration`, at `at` or near a point."""

    force: tuple[Force, Force] = Field(description="[N] (fx, fz): x to the right, z up")
    duration: Real = Field(0.3, ge=TIMESTEP, le=MAX_HOLD, description="[s]")
    profile: Literal["half_sine", "square", "triangle", "ramp", "hold"] = "half_sine"
    at: Real | None = Field(None, ge=0, description="[s] start time")
    near: tuple[Real, Real] | None = Field(
        None, description="[m] path point: fire as the end effector passes closest to it")
    after: Real | None = Field(None, ge=0, description="[s] with `near`: first pass after")
    within: Real = Field(0.02, gt=0, description="[m] with `near`: how close a pass counts")
    label: str | None = None

    @model_validator(mode="after")
    def _one_trigger(self) -> Impulse:
        if self.profile == "hold" and self.duration < 2 * HOLD_RAMP:
            raise ValueError(f"duration {self.duration:g} s: a hold builds up and lets go over "
                             f"{HOLD_RAMP:g} s each, so it lasts at least {2 * HOLD_RAMP:g} s")
        if self.profile != "hold" and self.duration > MAX_PUSH:
            raise ValueError(f"duration {self.duration:g} s: a push lasts at most {MAX_PUSH:g} s;"
                             " for a longer lean, give it `profile: hold`")
        if (self.at is None) == (self.near is None):
            raise ValueError("give exactly one of 'at' (a time) or 'near' (a point)")
        if self.after is not None and self.near is None:
            raise ValueError("'after' goes with 'near'")
        return self


class Directive(_Strict):
    """Reconfigure the network while it runs (the paper's Onika)."""

    at: Real = Field(ge=0, description="[s]")
    remove: str | None = Field(None, description="name of a running agent to stop")
    add: str | None = Field(None, description="rule file whose agents to add or replace")

    @model_validator(mode="after")
    def _one_action(self) -> Directive:
        if (self.remove is None) == (self.add is None):
            raise ValueError("give exactly one of 'remove' (an agent) or 'add' (a rule file)")
        return self


class Script(_Strict):
    start: Start
    period: Real = Field(8.0, gt=0, le=3600, description="[s] per lap")
    duration: Real = Field(gt=0, le=3600, description="[s] of simulated time")
    seed: Count = Field(0, ge=0, lt=2**63, description="of the sensor noise and jitter")
    backend: Literal["kinematic", "mujoco"] | None = None
    rules: str | None = Field(None, description="folder of rule files (default: shipped)")
    noise: Real = Field(0.0, ge=0, description="[N] standard deviation of sensor noise")
    input: Literal["force", "trackball"] = Field(
        "force", description="nudge the tool (wrist sensor) or a trackball on the table")
    jitter: Real = Field(0.0, ge=0, lt=0.5, description="fraction of each agent period")
    impulses: tuple[Impulse, ...] = ()
    directives: tuple[Directive, ...] = ()
    faults: tuple[Fault, ...] = ()  # injected into the sensor's reading (sim/sensor_faults.py)
    description: str | None = None
    _source: str = PrivateAttr("script")  # where the script came from: a path, or a name

    @model_validator(mode="after")
    def _within_the_run(self) -> Script:
        """Timed things that could never happen are mistakes, not silent no-ops."""
        for k, impulse in enumerate(self.impulses):
            for name in ("at", "after"):
                when = getattr(impulse, name)
                if when is not None and when >= self.duration:
                    raise ValueError(f"impulses.{k}.{name}: {when:g} s is not before the "
                                     f"run's end ({self.duration:g} s)")
        for k, directive in enumerate(self.directives):
            if directive.at >= self.duration:
                raise ValueError(f"directives.{k}.at: {directive.at:g} s is not before the "
                                 f"run's end ({self.duration:g} s)")
        for k, fault in enumerate(self.faults):
            if fault.at >= self.duration:
                raise ValueError(f"faults.{k}.at: {fault.at:g} s is not before the run's end "
                                 f"({self.duration:g} s)")
        return self

    @property
    def source(self) -> str:
        """The file the script was read from (as given), or the name it was parsed under."""
        return self._source

    def resolve(self, base: Path) -> Path | None:
        """The rules folder, relative to the script's own folder."""
        return None if self.rules is None else (base / self.rules)


class _Loader(yaml.SafeLoader):
    """YAML as people write it: `1e-3` is a number (YAML 1.1 would read it as a string),
    and a key given twice is an error (YAML would keep the last one silently)."""

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"'{key}' is given twice (first on line {seen[key] + 1})",
                    key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _describe(error: ValidationError) -> str:
    lines = []
    for problem in error.errors():
        where = ".".join(str(part) for part in problem["loc"])
        message = problem["msg"].removeprefix("Value error, ")  # pydantic's, not ours
        if problem["type"] in ("float_type", "int_type", "finite_number", "float_parsing",
                               "int_parsing"):
            message += f", got {problem['input']!r}"
        lines.append(f"{where}: {message}" if where else message)  # ours name their field
    return "\n".join(lines)


def parse_script(text: str, *, name: str = "script") -> Script:
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        raise ScriptError(f"{name}{where}: not valid YAML: "
                          f"{getattr(error, 'problem', None) or error}") from None
    if not isinstance(data, dict):
        raise ScriptError(f"{name}: a script is a mapping with 'start', 'duration', ...")
    try:
        script = Script.model_validate(data)
    except ValidationError as error:
        raise ScriptError(f"{name}: invalid script\n{_describe(error)}") from None
    script._source = name
    return script


def load_script(path: str | Path) -> Script:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ScriptError(f"{path}: cannot read: {error}") from None
    return parse_script(text, name=str(path))
