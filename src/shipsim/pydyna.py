"""A pydyna-style facade, so the monograph's ``pydyna_simple`` node (appendix D.1) runs with only the import changed.

    from shipsim import pydyna
    sim = pydyna.create_simulation("tanker_l186")          # or a simulation TOML (below), or a vessel TOML
    ship = sim.vessels["104"]
    ship.linear_position = [x, y, 0]; ship.angular_position = [0, 0, theta]
    ship.linear_velocity = [u, v, 0]; ship.angular_velocity = [0, 0, r]
    ship.thrusters["0"].dem_rotation = n                    # rev/s
    ship.rudders["0"].dem_angle = -rudder_angle             # pydyna's sign: positive turns to STARBOARD
    sim.step()                                              # one dt (0.1 s)
    x = ship.linear_position[0]; theta = ship.angular_position[2] % (2 * pi)
    rpt = pydyna.create_text_report(path); rpt.write(t, ship); pydyna.destroy_report(rpt)

Sign: pydyna's ``dem_angle`` is the opposite of the interface rudder (docs/conventions.md), i.e. the model frame's
sign; this module converts it with :func:`shipsim.conventions.model_rudder_to_interface` and nothing else does.
Reads return the REPORTED state (with wave-frequency motion); writes set the low-frequency state.

A simulation file is TOML with the keys ``vessel`` (name or path), ``environment`` (default ``calm``), ``dt``
(default 0.1), ``seed`` (default 0) and ``vessel_id`` (default ``"104"``, the monograph's), nothing else.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import IO

from pydantic import Field, ValidationError

from shipsim.conventions import interface_rudder_to_model, model_rudder_to_interface
from shipsim.environment import load_environment
from shipsim.errors import ConfigError, InputError
from shipsim.models import StrictModel
from shipsim.simulator import Simulator
from shipsim.vessel import load_vessel

__all__ = ["Simulation", "TextReport", "Vessel", "create_simulation", "create_text_report", "destroy_report"]


class SimulationFile(StrictModel):
    """The facade's simulation file (the role of pydyna's .p3d)."""

    vessel: str
    environment: str = "calm"
    dt: float = Field(default=0.1, gt=0.0, le=10.0)
    seed: int = Field(default=0, ge=0)
    vessel_id: str = "104"


class Thruster:
    """``thrusters['0']``: the demanded and achieved propeller rotation, rev/s."""

    def __init__(self) -> None:
        self.dem_rotation: float = 0.0
        self.rotation: float = 0.0


class Rudder:
    """``rudders['0']``: demanded and achieved angle, rad, in pydyna's sign (positive turns to starboard)."""

    def __init__(self) -> None:
        self.dem_angle: float = 0.0
        self.angle: float = 0.0


def _vec3(name: str, value: Sequence[float]) -> tuple[float, float, float]:
    try:
        a, b, c = (float(x) for x in value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of three numbers, got {value!r}") from None
    return a, b, c


class Vessel:
    """``sim.vessels[id]``: pose and velocities as 3-vectors (x east, y north, z; theta about z, CCW).

    Reading gives the REPORTED state (the manoeuvring state plus the first-order wave motion, what a sensor
    sees, as :attr:`shipsim.simulator.Simulator.state`); writing sets the manoeuvring (low-frequency) state, as
    an initial condition does.  In waves, writing back a value just read therefore adds the wave displacement
    of that instant to the manoeuvring state.
    """

    def __init__(self, sim: Simulator, vessel_id: str) -> None:
        self._sim = sim
        self.id = vessel_id
        self.thrusters: dict[str, Thruster] = {"0": Thruster()}
        self.rudders: dict[str, Rudder] = {"0": Rudder()}

    def _update(self, **changes: float) -> None:
        self._sim.set_lf_state(dataclasses.replace(self._sim.lf_state, **changes))

    @property
    def linear_position(self) -> list[float]:
        s = self._sim.state
        return [s.x, s.y, 0.0]

    @linear_position.setter
    def linear_position(self, value: Sequence[float]) -> None:
        x, y, _ = _vec3("linear_position", value)
        self._update(x=x, y=y)

    @property
    def angular_position(self) -> list[float]:
        return [0.0, 0.0, self._sim.state.theta]

    @angular_position.setter
    def angular_position(self, value: Sequence[float]) -> None:
        _, _, theta = _vec3("angular_position", value)
        self._update(theta=theta)

    @property
    def linear_velocity(self) -> list[float]:
        s = self._sim.state
        return [s.u, s.v, 0.0]

    @linear_velocity.setter
    def linear_velocity(self, value: Sequence[float]) -> None:
        u, v, _ = _vec3("linear_velocity", value)
        self._update(u=u, v=v)

    @property
    def angular_velocity(self) -> list[float]:
        return [0.0, 0.0, self._sim.state.r]

    @angular_velocity.setter
    def angular_velocity(self, value: Sequence[float]) -> None:
        _, _, r = _vec3("angular_velocity", value)
        self._update(r=r)


class Simulation:
    """``create_simulation(...)``'s result: ``vessels``, ``step()``, ``time`` and the underlying ``simulator``."""

    def __init__(self, simulator: Simulator, vessel_id: str = "104") -> None:
        self.simulator = simulator
        self.vessels: dict[str, Vessel] = {vessel_id: Vessel(simulator, vessel_id)}

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return self.simulator.time

    def step(self) -> None:
        """Advance one dt with each vessel's demanded rotation and angle (pydyna's rudder sign flipped here)."""
        for ship in self.vessels.values():
            # pydyna's rudder sign is the model frame's (positive turns to starboard)
            rudder = model_rudder_to_interface(float(ship.rudders["0"].dem_angle))
            self.simulator.step(rudder, float(ship.thrusters["0"].dem_rotation))
            reported = self.simulator.state
            ship.rudders["0"].angle = interface_rudder_to_model(reported.rudder)
            ship.thrusters["0"].rotation = reported.propeller


def create_simulation(
    path: str | os.PathLike[str], *, environment: str | None = None, dt: float | None = None, seed: int | None = None
) -> Simulation:
    """A simulation from a simulation TOML file, a vessel TOML file or a built-in vessel name.

    Keyword arguments override the file's ``environment``, ``dt`` and ``seed``.
    """
    p = Path(path)
    cfg: SimulationFile
    if p.suffix == ".toml" and p.is_file():
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as err:
            raise ConfigError(f"simulation file {p} is not valid TOML: {err}") from None
        if "L_pp" in data:  # a vessel file
            cfg = SimulationFile(vessel=str(p))
        else:
            try:
                cfg = SimulationFile.model_validate(data)
            except ValidationError as err:
                msgs = "; ".join(f"{'.'.join(str(x) for x in e['loc'])}: {e['msg']}" for e in err.errors())
                raise ConfigError(f"invalid simulation file {p}: {msgs}") from None
            if not Path(cfg.vessel).is_absolute() and (p.parent / cfg.vessel).is_file():
                cfg = cfg.model_copy(update={"vessel": str(p.parent / cfg.vessel)})
    else:
        cfg = SimulationFile(vessel=str(path))
    updates: dict[str, object] = {}
    if environment is not None:
        updates["environment"] = environment
    if dt is not None:
        updates["dt"] = dt
    if seed is not None:
        updates["seed"] = seed
    cfg = cfg.model_copy(update=updates)
    sim = Simulator(load_vessel(cfg.vessel), load_environment(cfg.environment), dt=cfg.dt, seed=cfg.seed)
    return Simulation(sim, cfg.vessel_id)


class TextReport:
    """A text log: one line per ``write(t, ship)`` with t, x, y, theta, u, v, r (SI, interface frame)."""

    HEADER = "# t_s x_m y_m theta_rad u_m_s v_m_s r_rad_s rudder_rad propeller_rev_s\n"

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh: IO[str] | None = self.path.open("w", encoding="utf-8")
        self._fh.write(self.HEADER)

    def write(self, t: float, ship: Vessel) -> None:
        """Append the ship's reported state at time t (s)."""
        if self._fh is None:
            raise InputError(f"report {self.path} was destroyed")
        x, y, _ = ship.linear_position
        theta = ship.angular_position[2]
        u, v, _ = ship.linear_velocity
        r = ship.angular_velocity[2]
        reported = ship._sim.state
        self._fh.write(f"{t:.3f} {x:.6f} {y:.6f} {theta:.9f} {u:.6f} {v:.6f} {r:.9f} {reported.rudder:.6f} "
                       f"{reported.propeller:.6f}\n")

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def create_text_report(path: str | os.PathLike[str]) -> TextReport:
    """Open a text report at ``path`` (parent folders are created)."""
    return TextReport(path)


def destroy_report(report: TextReport) -> None:
    """Close a report made by :func:`create_text_report`."""
    report.close()
