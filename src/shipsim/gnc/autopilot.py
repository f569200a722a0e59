"""The whole autopilot of one 0.1 s step as one compiled kernel, and the Python :class:`Autopilot` that owns
the six blocks and calls it (so the node graph, the tests and a fast loop run the same composition).

Kernel (``@numba.njit(cache=True)``)::

    autopilot_step(sp, ss, fp, fs, gp, gs, waypoints, yp, ys, up, us, ap, as_,
                   true6, z6, sensed6, filt6, gout, cmd) -> int

* ``sp, ss`` sensor params/state; ``fp, fs`` filter; ``gp, gs`` guidance (+ ``waypoints`` float64[n, 3]);
  ``yp, ys`` yaw; ``up, us`` surge; ``ap, as_`` allocation (each block's ``params_array``/``state_array``).
* ``true6`` float64[6] the true (reported) state x, y, theta, u, v, r; ``z6`` float64[6] standard-normal draws.
* Outputs written in place: ``sensed6``, ``filt6`` (float64[6]), ``gout`` (float64[GUIDANCE_NOUT], see
  :mod:`shipsim.gnc.guidance`), ``cmd`` float64[AP_NCMD=3] = [rudder delta (rad), propeller n (rev/s),
  thrust tau (N)].
* Returns the guidance status: 1 when the ship has finished, else 0.

Order: sensor -> filter -> guidance -> yaw -> surge -> allocation (module :mod:`shipsim.gnc`).  Guidance, the
controllers and the allocation all see the filtered state, as in the monograph's graph (figure 26).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from shipsim.gnc.control import (
    AllocationParams,
    SurgeController,
    SurgeParams,
    ThrustAllocation,
    YawController,
    YawParams,
    allocation_step,
    surge_step,
    yaw_step,
)
from shipsim.gnc.guidance import (
    GO_IDX,
    GO_LEG_ANGLE,
    GO_LEG_LENGTH,
    GO_THETA_D,
    GO_U_D,
    GuidanceOutput,
    GuidanceParams,
    LosGuidance,
    guidance_step,
)
from shipsim.gnc.navigation import (
    NCHAN,
    FilterParams,
    GpsImuSensor,
    SensorParams,
    StateFilter,
    filter_step,
    sensor_step,
)

AP_DELTA, AP_N, AP_TAU = range(3)
AP_NCMD = 3


@numba.njit(cache=True)
def autopilot_step(
    sp: np.ndarray, ss: np.ndarray, fp: np.ndarray, fs: np.ndarray, gp: np.ndarray, gs: np.ndarray,
    waypoints: np.ndarray, yp: np.ndarray, ys: np.ndarray, up: np.ndarray, us: np.ndarray,
    ap: np.ndarray, as_: np.ndarray, true6: np.ndarray, z6: np.ndarray,
    sensed6: np.ndarray, filt6: np.ndarray, gout: np.ndarray, cmd: np.ndarray,
) -> int:
    """One autopilot step; see the module docstring."""
    sensor_step(sp, ss, true6, z6, sensed6)
    filter_step(fp, fs, sensed6, filt6)
    status = guidance_step(gp, gs, waypoints, filt6[0], filt6[1], filt6[2], filt6[3], filt6[4], gout)
    delta = yaw_step(yp, ys, filt6[2], filt6[5], gout[GO_THETA_D])
    tau = surge_step(up, us, filt6[3], filt6[4], filt6[2], gout[GO_U_D], gout[GO_IDX], gout[GO_LEG_LENGTH],
                     gout[GO_LEG_ANGLE])
    n = allocation_step(ap, as_, tau, filt6[3])
    cmd[AP_DELTA] = delta
    cmd[AP_N] = n
    cmd[AP_TAU] = tau
    return status


class AutopilotOutput(NamedTuple):
    """One autopilot step: commands, the sensed and filtered states, and the guidance outputs."""

    rudder: float
    """Rudder command, rad (positive turns to port)."""
    propeller: float
    """Propeller command, rev/s."""
    thrust: float
    """Thrust demanded by the surge controller, N."""
    sensed: np.ndarray
    """Sensed x, y, theta, u, v, r."""
    filtered: np.ndarray
    """Filtered x, y, theta, u, v, r."""
    guidance: GuidanceOutput
    """Setpoints and waypoint-manager flags."""


class Autopilot:
    """Sensor, filter, guidance, yaw, surge and allocation blocks run in order by :func:`autopilot_step`."""

    def __init__(
        self, guidance: LosGuidance, sensor: GpsImuSensor | None = None, state_filter: StateFilter | None = None,
        yaw: YawController | None = None, surge: SurgeController | None = None,
        allocation: ThrustAllocation | None = None,
    ) -> None:
        self.guidance = guidance
        self.sensor = sensor if sensor is not None else GpsImuSensor()
        self.filter = state_filter if state_filter is not None else StateFilter()
        self.yaw = yaw if yaw is not None else YawController()
        self.surge = surge if surge is not None else SurgeController()
        self.allocation = allocation if allocation is not None else ThrustAllocation()
        self._sensed = np.zeros(NCHAN)
        self._filt = np.zeros(NCHAN)
        self._cmd = np.zeros(AP_NCMD)
        self._z = np.zeros(NCHAN)

    @classmethod
    def from_settings(
        cls, vessel: object, waypoints: object, *, R_w: float = 50.0, R_w_final: float = 50.0,
        sensor_noise: bool = True, seed: int | None = 0, R_los: float | None = None,
        yaw_Kp: float | None = None, yaw_Kd: float | None = None, yaw_Ki: float | None = None,
        surge_phi: float | None = None, surge_F: float | None = None,
        wave_filter: bool = True, lowpass_filter: bool = True, dt: float = 0.1,
    ) -> Autopilot:
        """The monograph's autopilot for ``vessel`` (L_pp, mass, X_udot, X_uu, propeller, rudder) and a
        waypoint table (start point first); ``None`` keeps each default.  The names follow the scenario's
        ``[autopilot]`` table."""
        gkw: dict[str, object] = {"R_w": R_w, "R_w_final": R_w_final}
        if R_los is not None:
            gkw["R_los"] = R_los
        ykw = {k: v for k, v in (("Kp", yaw_Kp), ("Kd", yaw_Kd), ("Ki", yaw_Ki)) if v is not None}
        skw = {k: v for k, v in (("phi", surge_phi), ("F", surge_F)) if v is not None}
        return cls(
            guidance=LosGuidance(waypoints, GuidanceParams.from_vessel(vessel, **gkw)),
            sensor=GpsImuSensor(SensorParams(enabled=sensor_noise), seed=seed),
            state_filter=StateFilter(FilterParams(notch=wave_filter, lowpass=lowpass_filter, dt=dt)),
            yaw=YawController(YawParams.from_vessel(vessel, dt=dt, **ykw)),
            surge=SurgeController(SurgeParams.from_vessel(vessel, **skw)),
            allocation=ThrustAllocation(AllocationParams.from_vessel(vessel)),
        )

    def kernel_args(self) -> tuple[np.ndarray, ...]:
        """(sp, ss, fp, fs, gp, gs, waypoints, yp, ys, up, us, ap, as_) for :func:`autopilot_step`."""
        return (
            self.sensor.params_array, self.sensor.state_array, self.filter.params_array, self.filter.state_array,
            self.guidance.params_array, self.guidance.state_array, self.guidance.waypoints,
            self.yaw.params_array, self.yaw.state_array, self.surge.params_array, self.surge.state_array,
            self.allocation.params_array, self.allocation.state_array,
        )

    def reset(self, seed: int | None = None) -> None:
        """Reset every block (the sensor's stream from ``seed`` if given)."""
        self.sensor.reset(seed)
        self.filter.reset()
        self.guidance.reset()
        self.yaw.reset()
        self.surge.reset()
        self.allocation.reset()

    def step(self, true6: np.ndarray) -> AutopilotOutput:
        """Commands for the true state (x, y, theta, u, v, r); draws ``standard_normal(6)`` from the sensor's rng."""
        t = np.ascontiguousarray(true6, dtype=np.float64)
        if t.shape != (NCHAN,) or not np.all(np.isfinite(t)):
            raise ValueError(f"true6: expected 6 finite values (x, y, theta, u, v, r), got {t!r}")
        self._z[:] = self.sensor.rng.standard_normal(NCHAN)
        args = (*self.kernel_args(), t, self._z, self._sensed, self._filt, self.guidance.out_array, self._cmd)
        autopilot_step(*args)  # type: ignore[call-arg]
        g = GuidanceOutput.from_array(self.guidance.out_array)
        return AutopilotOutput(
            rudder=float(self._cmd[AP_DELTA]), propeller=float(self._cmd[AP_N]), thrust=float(self._cmd[AP_TAU]),
            sensed=self._sensed.copy(), filtered=self._filt.copy(), guidance=g,
        )
