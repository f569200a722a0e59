"""Scenario model and loader: vessel, environment, initial state, waypoints, radii, autopilot, seed, limits.

Scenario files are TOML (see ``src/shipsim/data/cases/case01.toml``); unknown keys are rejected.  Units are SI;
angles in radians except keys ending in ``_deg``.  Positions are metres in the earth frame (x east, y north) and
the waypoints do not include the start point, which the guidance adds as waypoint 0.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from shipsim import resources
from shipsim.environment.config import Environment, load_environment
from shipsim.errors import ConfigError
from shipsim.models import Finite, StrictModel
from shipsim.state import ShipState


class InitialState(StrictModel):
    """Initial state in the interface frame (m, rad, m/s, rad/s)."""

    x: Finite = 0.0
    y: Finite = 0.0
    theta: Finite = Field(default=0.0, description="yaw from east counterclockwise, rad")
    u: Finite = Field(default=0.0, ge=-10.0, le=15.0, description="surge velocity, m/s")
    v: Finite = Field(default=0.0, ge=-5.0, le=5.0, description="sway velocity (positive to port), m/s")
    r: Finite = Field(default=0.0, ge=-0.1, le=0.1, description="yaw rate (positive counterclockwise), rad/s")
    propeller: Finite = Field(
        default=0.0, ge=-10.0, le=10.0,
        description="propeller rate at the start, rev/s (0, the monograph's start: the propeller spins up from rest; "
        "a ship underway has its self-propulsion rate); within the vessel's limits")

    def ship_state(self) -> ShipState:
        """The simulator's initial state."""
        return ShipState(x=self.x, y=self.y, theta=self.theta, u=self.u, v=self.v, r=self.r, propeller=self.propeller)


class Waypoint(StrictModel):
    """A waypoint: position (m) and the desired surge speed on the leg that ends at it (m/s)."""

    x: Finite
    y: Finite
    speed: Finite = Field(gt=0.0, le=12.0, description="desired surge velocity, m/s")


class AutopilotSettings(StrictModel):
    """The autopilot profile and overrides of the monograph profile's GNC defaults; ``None`` keeps the default."""

    profile: Literal["monograph", "robust"] = Field(
        default="monograph",
        description="monograph: the monograph's GNC stack (faithful); robust: observer + ILOS with turn anticipation "
        "+ Nomoto heading control + speed control (docs/gnc.md). The gain overrides below apply to monograph only")

    R_los: Finite | None = Field(default=None, gt=0.0, description="LOS circle radius, m (default 2 L_pp)")
    yaw_Kp: Finite | None = Field(default=None, ge=0.0, description="yaw PID proportional gain, -")
    yaw_Kd: Finite | None = Field(default=None, ge=0.0, description="yaw PID derivative gain, s")
    yaw_Ki: Finite | None = Field(default=None, ge=0.0, description="yaw PID integral gain, 1/s")
    surge_phi: Finite | None = Field(default=None, gt=0.0, description="sliding-mode boundary layer, m/s")
    surge_F: Finite | None = Field(default=None, ge=0.0, description="sliding-mode uncertainty bound, m/s^2")
    wave_filter: bool = Field(default=True, description="notch wave filter on")
    end_at_final_line: bool = Field(
        default=False, description="the run also finishes once the ship passes the line through the final waypoint "
        "orthogonal to the last leg (channel studies); the monograph's runs need R_w_final")
    lowpass_filter: bool | None = Field(
        default=None,
        description="Butterworth low-pass noise filter on; default (None): on exactly when sensor_noise is on, as "
        "the monograph ran it (appendix E.7: 'comment line below when gps_imu_simul is not activated')",
    )

    def lowpass_on(self, sensor_noise: bool) -> bool:
        """Whether the low-pass filter runs, given the scenario's sensor-noise switch."""
        return sensor_noise if self.lowpass_filter is None else self.lowpass_filter


class ReportedResults(StrictModel):
    """What the monograph reported for this scenario (chapter 6.1), for side-by-side tables."""

    reached_final: bool
    runs: list[Annotated[list[Finite], Field(min_length=4, max_length=4)]] = Field(
        default_factory=list, description="per run [cte_mean, cte_max, we_mean, we_max], m"
    )

    @property
    def cte_mean(self) -> float:
        """Mean over the reported runs of the mean cross-track error, m."""
        return sum(r[0] for r in self.runs) / len(self.runs) if self.runs else float("nan")


class Scenario(StrictModel):
    """One path-following run: everything needed to reproduce it."""

    name: str = "scenario"
    description: str = ""
    vessel: str = "tanker_l186"
    environment: str | Environment = Field(
        default="main",
        description="a built-in environment's name, a TOML file's path, or the environment itself (a table)",
    )
    initial: InitialState = InitialState()
    waypoints: list[Waypoint] = Field(min_length=1)
    R_w: Finite = Field(default=50.0, ge=0.0, description="acceptance radius, m")
    R_w_final: Finite = Field(default=50.0, ge=0.0, description="acceptance radius of the final waypoint, m")
    sensor_noise: bool = True
    seed: int = Field(default=0, ge=0, lt=2**63)
    time_limit_s: Finite = Field(default=3600.0, gt=0.0, le=86400.0)
    dt: Finite = Field(default=0.1, gt=0.0, le=1.0)
    autopilot: AutopilotSettings = AutopilotSettings()
    success_rule: Literal["monograph", "path", "recovery"] = Field(
        default="monograph",
        description="how a suite judges the scenario: 'monograph' (eq. 5.1-5.2: the final waypoint reached and the "
        "mean cte below half the beam), 'path' (the same with the distance to the route, cte_path), 'recovery' "
        "(start-off scenarios: the final waypoint reached, the overshoot below half the beam and the mean distance "
        "to the route after settling below a quarter of it)")
    reported: ReportedResults | None = None

    @field_validator("environment", mode="before")
    @classmethod
    def _environment_table(cls, value: object) -> object:
        """A table is an environment: validate it as one, so its errors name its own fields (not also the name
        branch of the union: 'environment.str: Input should be a valid string')."""
        return Environment.model_validate(value) if isinstance(value, dict) else value

    @field_validator("waypoints")
    @classmethod
    def _legs_have_length(cls, wps: list[Waypoint]) -> list[Waypoint]:
        for i in range(1, len(wps)):
            if math.hypot(wps[i].x - wps[i - 1].x, wps[i].y - wps[i - 1].y) < 1e-6:
                raise ValueError(f"waypoints[{i}] repeats waypoints[{i - 1}]: legs must have a length > 0 m")
        return wps

    @model_validator(mode="after")
    def _checks(self) -> Scenario:
        first = self.waypoints[0]
        if math.hypot(first.x - self.initial.x, first.y - self.initial.y) < 1e-6:
            raise ValueError("waypoints[0] is the start point: the first leg must have a length > 0 m")
        if self.R_w_final > self.R_w and self.R_w > 0:
            raise ValueError(f"R_w_final ({self.R_w_final} m) must be <= R_w ({self.R_w} m) (monograph eq. 5.4)")
        return self

    @property
    def max_rows(self) -> int:
        """Rows of a run that reaches its time limit: steps t = 0, dt, ..., time_limit_s (the one place this is
        computed; the in-process loop and the node graph both stop there)."""
        return math.floor(self.time_limit_s / self.dt + 1e-9) + 1

    def environment_config(self) -> Environment:
        """The scenario's environment: the table itself, or the built-in or file it names, loaded."""
        env = self.environment
        return env if isinstance(env, Environment) else load_environment(env)

    def waypoint_array(self) -> list[tuple[float, float, float]]:
        """Waypoints with the start point as waypoint 0: [(x, y, speed)], speed of waypoint 0 = initial u."""
        rows = [(self.initial.x, self.initial.y, self.initial.u)]
        rows += [(w.x, w.y, w.speed) for w in self.waypoints]
        return rows


AUTOPILOT_PROFILES: tuple[str, ...] = ("monograph", "robust")
"""The ``[autopilot] profile`` names (``--autopilot NAME``)."""


def with_autopilot(scenario: Scenario, profile: str | None) -> Scenario:
    """``scenario`` sailed by the autopilot ``profile`` (``None`` keeps its own); ConfigError naming the allowed
    profiles otherwise."""
    if profile is None:
        return scenario
    if profile not in AUTOPILOT_PROFILES:
        raise ConfigError(f"autopilot: unknown profile {profile!r}; allowed: {', '.join(AUTOPILOT_PROFILES)}")
    return scenario.model_copy(update={"autopilot": scenario.autopilot.model_copy(update={"profile": profile})})


def suite_files(suite: str) -> list[Path]:
    """The scenario files of a built-in suite (``robustness``: ``cases/robustness/*.toml``), sorted by name; a
    ``SHIPSIM_DATA`` folder's ``cases/SUITE/`` files come first and hide built-ins of the same name."""
    found: dict[str, Path] = {}
    for d in resources.search_dirs("cases"):
        if (d / suite).is_dir():
            for p in (d / suite).glob("*.toml"):
                found.setdefault(p.stem, p)
    if not found:
        suites = sorted({p.name for d in resources.search_dirs("cases") if d.is_dir() for p in d.iterdir()
                         if p.is_dir() and any(p.glob("*.toml"))})
        raise ConfigError(f"suite: unknown suite {suite!r}; allowed: {', '.join(suites) or 'none found'}")
    return [found[k] for k in sorted(found)]


def scenario_from_dict(data: dict[str, Any], source: str = "scenario") -> Scenario:
    """Validate a mapping into a :class:`Scenario`; :class:`ConfigError` names each bad field."""
    return resources.validate(Scenario, data, "scenario", source)


def load_scenario(name_or_path: str | os.PathLike[str]) -> Scenario:
    """Load a scenario from a TOML file or a built-in case name (``case03``, ``3``)."""
    key = str(name_or_path)
    if key.isdigit():
        key = f"case{int(key):02d}"
    path = resources.resolve("cases", key)
    return scenario_from_dict(resources.read_toml(Path(path), "scenario"), source=str(path))


def builtin_cases() -> list[str]:
    """Names of the built-in cases (``case01`` ... ``case11``).

    Raises :class:`ConfigError` naming the folders searched when there are none (a broken install).
    """
    return resources.builtin_names("cases", required=True)


def case_scenario(n: int) -> Scenario:
    """The monograph's case ``n`` (1-11)."""
    if not 1 <= int(n) <= 11:
        raise ConfigError(f"case: {n} is not a monograph case (allowed 1 to 11)")
    return load_scenario(f"case{int(n):02d}")
