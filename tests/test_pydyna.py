"""The pydyna facade runs the logic of the monograph's pydyna_simple node (appendix D.1) unchanged.

Oracle: the same commands through :class:`shipsim.simulator.Simulator` directly (bit-for-bit identical states),
and the sign stated in D.1: ``rudder.dem_angle = -self.rudder_angle`` with the interface rudder positive to port.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from shipsim import pydyna
from shipsim.environment import load_environment
from shipsim.errors import ConfigError, InputError
from shipsim.simulator import Simulator
from shipsim.state import ShipState
from shipsim.vessel import load_vessel


class PydynaSimpleLogic:
    """appendix D.1's PydynaSimpleNode with the ROS plumbing removed; the pydyna calls are verbatim."""

    TIME_STEP = 0.1

    def __init__(self, pkg_dir: Path, pkg_share_dir: Path, p3d_file: str) -> None:
        self.pkg_dir, self.pkg_share_dir, self.p3d_file = pkg_dir, pkg_share_dir, p3d_file
        self.num_simul = 0
        self.log: list[tuple[float, ...]] = []

    def callback_init_simul(self, req: SimpleNamespace) -> None:
        if self.num_simul != 0:
            pydyna.destroy_report(self.rpt)
        self.propeller_rotation = req.surge
        self.rudder_angle = req.yaw
        self.subscriptions_synced = False
        # (D.1 formats the file name with self.sim before it exists; the run number is used here)
        self.rpt = pydyna.create_text_report(
            self.pkg_share_dir / "logs" / "pydynamologs" / f"pydyna_log_{self.num_simul}")
        self.sim = pydyna.create_simulation(self.pkg_dir / "config" / self.p3d_file)
        self.ship = self.sim.vessels["104"]
        p, v = req.initial_state.position, req.initial_state.velocity
        x, y, theta = p.x, p.y, p.theta
        u, v_, r = v.u, v.v, v.r
        self.ship.linear_position = [x, y, 0]
        self.ship.angular_position = [0, 0, theta]
        self.ship.linear_velocity = [u, v_, 0]
        self.ship.angular_velocity = [0, 0, r]
        self.num_simul += 1
        self.state = SimpleNamespace(position=SimpleNamespace(x=x, y=y, theta=theta),
                                     velocity=SimpleNamespace(u=u, v=v_, r=r), time=0.0)

    def extrapolate_state(self) -> None:
        propeller = self.ship.thrusters["0"]
        propeller.dem_rotation = self.propeller_rotation
        rudder = self.ship.rudders["0"]
        # pydyna uses counterclockwise convention
        rudder.dem_angle = -self.rudder_angle
        self.sim.step()
        self.state.position.x = self.ship.linear_position[0]
        self.state.position.y = self.ship.linear_position[1]
        self.state.position.theta = self.ship.angular_position[2] % (2 * np.pi)
        self.state.velocity.u = self.ship.linear_velocity[0]
        self.state.velocity.v = self.ship.linear_velocity[1]
        self.state.velocity.r = self.ship.angular_velocity[2]
        self.state.time += self.TIME_STEP

    def publish_state(self) -> None:
        s = self.state
        self.log.append((s.position.x, s.position.y, s.position.theta, s.velocity.u, s.velocity.v, s.velocity.r))
        self.rpt.write(self.state.time, self.ship)


def _req(theta: float = 1.2, u: float = 2.0, surge: float = 1.2, yaw: float = 0.0) -> SimpleNamespace:
    return SimpleNamespace(
        surge=surge, yaw=yaw,
        initial_state=SimpleNamespace(position=SimpleNamespace(x=0.0, y=0.0, theta=theta),
                                      velocity=SimpleNamespace(u=u, v=0.0, r=0.0)),
    )


@pytest.fixture()
def pkg(tmp_path: Path) -> Path:
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "tanker.toml").write_text(
        'vessel = "tanker_l186"\nenvironment = "main"\ndt = 0.1\nseed = 3\nvessel_id = "104"\n')
    return tmp_path


def test_d1_logic_matches_the_simulator_bit_for_bit(pkg: Path) -> None:
    node = PydynaSimpleLogic(pkg, pkg, "tanker.toml")
    node.callback_init_simul(_req())
    commands = [(1.2, 0.1 * math.sin(0.05 * k)) for k in range(300)]
    for prop, rud in commands:
        node.propeller_rotation, node.rudder_angle = prop, rud  # callback_propeller / callback_rudder
        node.extrapolate_state()
        node.publish_state()
    ref = Simulator(load_vessel("tanker_l186"), load_environment("main"), dt=0.1, seed=3)
    ref.reset(ShipState(theta=1.2, u=2.0))
    expected = []
    for prop, rud in commands:
        s = ref.step(rud, prop)
        expected.append((s.x, s.y, s.theta % (2 * np.pi), s.u, s.v, s.r))
    assert node.log == expected
    assert node.state.time == pytest.approx(30.0)
    # a second init destroys the first report and starts a new one
    node.callback_init_simul(_req())
    node.extrapolate_state()
    node.publish_state()
    pydyna.destroy_report(node.rpt)
    logs = sorted((pkg / "logs" / "pydynamologs").iterdir())
    assert [p.name for p in logs] == ["pydyna_log_0", "pydyna_log_1"]
    lines = logs[0].read_text().splitlines()
    assert lines[0].startswith("# t_s x_m y_m theta_rad") and len(lines) == 301
    assert float(lines[-1].split()[0]) == pytest.approx(30.0)


def test_d1_sign_positive_rudder_angle_turns_counterclockwise(pkg: Path) -> None:
    """D.1 sends dem_angle = -rudder_angle: a positive /rudder_angle turns the ship counterclockwise."""
    node = PydynaSimpleLogic(pkg, pkg, "tanker.toml")
    node.callback_init_simul(_req(theta=0.0, u=5.0, surge=1.2, yaw=0.3))
    for _ in range(1200):
        node.extrapolate_state()
    assert node.state.velocity.r > 0
    assert 0.2 < node.state.position.theta < math.pi
    assert node.ship.rudders["0"].angle == pytest.approx(-0.3)  # achieved angle in pydyna's sign
    assert node.ship.thrusters["0"].rotation == pytest.approx(1.2)


def test_create_simulation_forms(tmp_path: Path) -> None:
    sim = pydyna.create_simulation("kvlcc2")
    assert list(sim.vessels) == ["104"] and sim.simulator.vessel.name == "kvlcc2"
    assert sim.simulator.environment.is_calm
    sim = pydyna.create_simulation("tanker_l186", environment="case11", dt=0.2, seed=9)
    assert (sim.simulator.dt, sim.simulator.seed, sim.simulator.environment.name) == (0.2, 9, "case11")
    bad = tmp_path / "bad.toml"
    bad.write_text('vessel = "tanker_l186"\nstep = 0.1\n')
    with pytest.raises(ConfigError, match="step"):
        pydyna.create_simulation(bad)
    ship = sim.vessels["104"]
    with pytest.raises(InputError, match="linear_position must be a sequence of three numbers"):
        ship.linear_position = [1.0, 2.0]
    sim.step()
    assert sim.time == pytest.approx(0.2)
