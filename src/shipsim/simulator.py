"""The simulator: the compiled RK4 kernels and the public :class:`Simulator` (the open pydyna).

Kernels (``numba.njit(cache=True)``, arrays and floats only, no allocation), shared by every caller:

* :func:`advance` — one RK4 step of the low-frequency (LF) state in place, actuators included;
* :func:`observe` — the REPORTED pose and velocities: LF state plus first-order wave-frequency motion;
* :func:`simulate` — an open-loop run over command arrays (manoeuvres, benchmark).

The state vector layout is :mod:`shipsim.state` (interface frame).  The parameter vectors are
``vp`` (vessel, :func:`shipsim.vessel.mmg.pack_vessel`), ``ep`` (environment for this vessel, indices ``EP_*``)
and ``waves`` (wave components, :func:`shipsim.environment.waves.wave_components`).

Physics of the right-hand side (docs/vessel-model.md): the MMG model acts on the velocity relative to the water
(u - u_c, v - v_c, r) for a uniform steady current; the rigid-body and added-mass equations hold in the relative
velocity for such a current (Fossen 2011, property 8.1), and the ground-frame velocity derivative adds the rotation
of the current vector in the body frame, d(u_c, v_c)/dt = (r v_c, -r u_c).  Wind (Blendermann 1994) acts on the
velocity relative to the air, as the change from still air (the resistance R'_0 / X_|u|u is that in still air),
wave drift on the wave direction relative to the bow.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import IntEnum

import numba
import numpy as np

from shipsim.conventions import (
    interface_body_to_model,
    interface_rudder_to_model,
    model_body_to_interface,
    wrap_2pi,
)
from shipsim.environment.config import Environment
from shipsim.environment.waves import drift_loads, drift_sum, hull_tables, wave_components, wf_motion
from shipsim.environment.wind import wind_loads
from shipsim.errors import InputError, SimulationDivergedError
from shipsim.state import NSTATE, PROPELLER, RUDDER, ShipState
from shipsim.vessel.config import Vessel
from shipsim.vessel.fastmath import sincos
from shipsim.vessel.mmg import (
    VP_B,
    VP_DELTA_MAX,
    VP_DELTA_RATE,
    VP_L,
    VP_N_MAX,
    VP_N_MIN,
    VP_N_RATE,
    VP_R_LIMIT,
    VP_RHO,
    VP_U_LIMIT,
    VP_XG,
    mmg_accelerations,
    mmg_forces,
    pack_vessel,
)

# ---- indices into the packed environment vector ep ----
EP_CUR_E = 0  #: current velocity, east component, m/s
EP_CUR_N = 1  #: current velocity, north component, m/s
EP_WIND_E = 2  #: wind velocity (toward), east component, m/s
EP_WIND_N = 3  #: wind velocity (toward), north component, m/s
EP_RHO_AIR = 4  #: air density, kg/m^3
EP_WAVE_DIR = 5  #: wave travel direction, rad from east CCW
EP_DRIFT_S = 6  #: mean-drift weight sum A_k^2 (1 - exp(-2 k d)), m^2
EP_WAVE_COS = 7  #: cos of the wave direction
EP_WAVE_SIN = 8  #: sin of the wave direction
NEP = 9


class SimStatus(IntEnum):
    """Status of a run; the integer is the kernels' return code."""

    OK = 0
    DIVERGED_NAN = 1
    """A state became NaN or infinite."""
    DIVERGED_BOUNDS = 2
    """A speed or yaw rate left the physical bounds (see :func:`shipsim.vessel.mmg.pack_vessel`)."""


# the single definitions of the frame conversions (shipsim.conventions), compiled for the kernels
_rudder_to_model = numba.njit(cache=True)(interface_rudder_to_model)
_body_to_model = numba.njit(cache=True)(interface_body_to_model)
_body_to_interface = numba.njit(cache=True)(model_body_to_interface)


@numba.njit(cache=True)
def rhs(
    ct: float, st: float, u: float, v: float, r: float, delta: float, n: float, vp: np.ndarray, ep: np.ndarray
) -> tuple[float, float, float, float, float, float]:
    """Time derivatives (dx, dy, dtheta, du, dv, dr) of the LF state, interface frame.

    ``ct``, ``st``: cos and sin of the yaw theta; ``delta``: achieved rudder angle (rad, positive turns to port);
    ``n``: achieved propeller rev/s.
    """
    # current in the body frame (interface: forward, port)
    ce = ep[EP_CUR_E]
    cn = ep[EP_CUR_N]
    u_c = ce * ct + cn * st
    v_c = -ce * st + cn * ct
    ur = u - u_c
    vr = v - v_c
    # to the model frame (starboard, clockwise), sway at midship
    xg = vp[VP_XG]
    ur_s, vr_s, r_s = _body_to_model(ur, vr, r)
    v_m = vr_s - xg * r_s
    delta_s = _rudder_to_model(delta)
    X, Y, N = mmg_forces(ur_s, v_m, r_s, delta_s, n, vp)
    # environment loads, computed in the interface frame, moments about midship
    wx = ep[EP_WIND_E]
    wy = ep[EP_WIND_N]
    if wx != 0.0 or wy != 0.0:
        # the change from still air: X_|u|u (R'_0) is the resistance in still air, which already holds the
        # air drag of the ship's own motion, so F(apparent) - F(-u, -v); continuous as the wind -> 0
        ua = wx * ct + wy * st - u
        va = -wx * st + wy * ct - v
        xw, yw, nw = wind_loads(ua, va, ep[EP_RHO_AIR], vp)
        x0, y0, n0 = wind_loads(-u, -v, ep[EP_RHO_AIR], vp)
        xw_s, yw_s, nw_s = _body_to_model(xw - x0, yw - y0, nw - n0)
        X += xw_s
        Y += yw_s
        N += nw_s
    if ep[EP_DRIFT_S] > 0.0:
        # wave direction relative to the bow, chi = mu - theta, from cos/sin of both
        cchi = ep[EP_WAVE_COS] * ct + ep[EP_WAVE_SIN] * st
        schi = ep[EP_WAVE_SIN] * ct - ep[EP_WAVE_COS] * st
        xd, yd = drift_loads(cchi, schi, ep[EP_DRIFT_S], vp[VP_RHO], vp[VP_L], vp[VP_B])
        xd_s, yd_s, _ = _body_to_model(xd, yd, 0.0)
        X += xd_s
        Y += yd_s
    du_s, dvm_s, dr_s = mmg_accelerations(ur_s, v_m, r_s, X, Y, N, vp)
    dvg_s = dvm_s + xg * dr_s
    dur, dvr, dr = _body_to_interface(du_s, dvg_s, dr_s)
    du = dur + r * v_c
    dv = dvr - r * u_c
    dx = u * ct - v * st
    dy = u * st + v * ct
    return dx, dy, r, du, dv, dr


@numba.njit(cache=True)
def _rotate(c0: float, s0: float, d: float) -> tuple[float, float]:
    """(cos, sin) of theta0 + d from those of theta0: Taylor for |d| <= 0.05 rad (error < 2e-13), else exact.

    Keeps the stage headings of RK4 off the transcendental critical path (|d| = |r| dt/2 is about 1e-3).
    """
    if abs(d) > 0.05:
        sd, cd = sincos(d)
    else:
        d2 = d * d
        cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0))
        sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 / 5040.0)))
    return c0 * cd - s0 * sd, s0 * cd + c0 * sd


@numba.njit(cache=True)
def _clip(a: float, lo: float, hi: float) -> float:
    return lo if a < lo else (hi if a > hi else a)


@numba.njit(cache=True)
def advance(
    state: np.ndarray, t: float, dt: float, rudder_cmd: float, propeller_cmd: float,
    vp: np.ndarray, ep: np.ndarray, waves: np.ndarray,
) -> int:
    """Advance ``state`` (float64[8], :mod:`shipsim.state` layout) in place by one RK4 step of ``dt`` seconds.

    The commands (rad, positive to port; rev/s) are saturated and rate-limited per ``vp``; within the step the
    achieved rudder and propeller move linearly to their end-of-step values.  Returns 0 (:class:`SimStatus`.OK),
    or 1 (NaN) / 2 (out of physical bounds), in which case ``state`` is left as it was before the step.
    ``t`` and ``waves`` are accepted for a stable signature (the LF loads are steady in time).
    """
    x0 = state[0]
    y0 = state[1]
    th0 = state[2]
    u0 = state[3]
    v0 = state[4]
    r0 = state[5]
    d0 = state[6]
    n0 = state[7]
    if not (math.isfinite(rudder_cmd) and math.isfinite(propeller_cmd)):
        return 1
    dmax = vp[VP_DELTA_MAX]
    dstep = vp[VP_DELTA_RATE] * dt
    d1 = d0 + _clip(_clip(rudder_cmd, -dmax, dmax) - d0, -dstep, dstep)
    nstep = vp[VP_N_RATE] * dt
    n1 = n0 + _clip(_clip(propeller_cmd, vp[VP_N_MIN], vp[VP_N_MAX]) - n0, -nstep, nstep)
    dm = 0.5 * (d0 + d1)
    nm = 0.5 * (n0 + n1)
    h = 0.5 * dt
    s0, c0 = sincos(th0)
    k1x, k1y, k1t, k1u, k1v, k1r = rhs(c0, s0, u0, v0, r0, d0, n0, vp, ep)
    c2, s2 = _rotate(c0, s0, h * k1t)
    k2x, k2y, k2t, k2u, k2v, k2r = rhs(c2, s2, u0 + h * k1u, v0 + h * k1v, r0 + h * k1r, dm, nm, vp, ep)
    c3, s3 = _rotate(c0, s0, h * k2t)
    k3x, k3y, k3t, k3u, k3v, k3r = rhs(c3, s3, u0 + h * k2u, v0 + h * k2v, r0 + h * k2r, dm, nm, vp, ep)
    c4, s4 = _rotate(c0, s0, dt * k3t)
    k4x, k4y, k4t, k4u, k4v, k4r = rhs(c4, s4, u0 + dt * k3u, v0 + dt * k3v, r0 + dt * k3r, d1, n1, vp, ep)
    s = dt / 6.0
    x1 = x0 + s * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
    y1 = y0 + s * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
    th1 = th0 + s * (k1t + 2.0 * k2t + 2.0 * k3t + k4t)
    u1 = u0 + s * (k1u + 2.0 * k2u + 2.0 * k3u + k4u)
    v1 = v0 + s * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    r1 = r0 + s * (k1r + 2.0 * k2r + 2.0 * k3r + k4r)
    if not (math.isfinite(x1) and math.isfinite(y1) and math.isfinite(th1) and math.isfinite(u1)
            and math.isfinite(v1) and math.isfinite(r1)):
        return 1
    ulim = vp[VP_U_LIMIT]
    if abs(u1) > ulim or abs(v1) > ulim or abs(r1) > vp[VP_R_LIMIT]:
        return 2
    state[0] = x1
    state[1] = y1
    state[2] = wrap_2pi(th1)
    state[3] = u1
    state[4] = v1
    state[5] = r1
    state[6] = d1
    state[7] = n1
    return 0


@numba.njit(cache=True)
def observe(state: np.ndarray, t: float, vp: np.ndarray, ep: np.ndarray, waves: np.ndarray, out: np.ndarray) -> None:
    """Write the reported (x, y, theta, u, v, r) into ``out[0:6]``: LF state plus first-order wave motion.

    theta is wrapped to [0, 2 pi).  With no wave components the LF values are copied.
    """
    x = state[0]
    y = state[1]
    th = state[2]
    u = state[3]
    v = state[4]
    r = state[5]
    if waves.shape[0] == 0:
        out[0] = x
        out[1] = y
        out[2] = wrap_2pi(th)
        out[3] = u
        out[4] = v
        out[5] = r
        return
    st, ct = sincos(th)
    xdot = u * ct - v * st
    ydot = u * st + v * ct
    sx, sy, sp, vx, vy, vpsi = wf_motion(x, y, th, xdot, ydot, t, ep[EP_WAVE_DIR], vp[VP_L], waves)
    out[0] = x + sx * ct - sy * st
    out[1] = y + sx * st + sy * ct
    out[2] = wrap_2pi(th + sp)
    out[3] = u + vx
    out[4] = v + vy
    out[5] = r + vpsi


@numba.njit(cache=True)
def simulate(
    state: np.ndarray, t0: float, dt: float, rudder_cmds: np.ndarray, propeller_cmds: np.ndarray,
    vp: np.ndarray, ep: np.ndarray, waves: np.ndarray, lf_out: np.ndarray, obs_out: np.ndarray,
) -> tuple[int, int]:
    """Open-loop run: step i uses ``rudder_cmds[i]``, ``propeller_cmds[i]``; ``state`` is advanced in place.

    ``lf_out`` (n+1, 8) receives the LF states and ``obs_out`` (n+1, 6) the reported ones, row 0 the initial
    state.  Returns (number of steps done, status code); on divergence the rows after the last good step are
    left untouched.
    """
    n = rudder_cmds.shape[0]
    lf_out[0, :] = state
    observe(state, t0, vp, ep, waves, obs_out[0])
    t = t0
    for i in range(n):
        code = advance(state, t, dt, rudder_cmds[i], propeller_cmds[i], vp, ep, waves)
        if code != 0:
            return i, code
        t = t0 + (i + 1) * dt
        lf_out[i + 1, :] = state
        observe(state, t, vp, ep, waves, obs_out[i + 1])
    return n, 0


def pack_environment(environment: Environment, vessel: Vessel, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The environment as (ep float64[NEP], waves float64[N, NW + 2 N_TABLE]) for ``vessel`` and ``seed``.

    ``waves`` rows are the harmonic components (omega, k, amplitude, phase) followed by their hull transfer
    tables for this vessel's length (:func:`shipsim.environment.waves.hull_tables`).
    """
    env = environment
    ep = np.zeros(NEP)
    c, w = env.current, env.wind
    ep[EP_CUR_E] = c.speed * math.cos(c.direction)
    ep[EP_CUR_N] = c.speed * math.sin(c.direction)
    ep[EP_WIND_E] = w.speed * math.cos(w.direction)
    ep[EP_WIND_N] = w.speed * math.sin(w.direction)
    ep[EP_RHO_AIR] = w.air_density
    ep[EP_WAVE_DIR] = env.waves.direction
    ep[EP_WAVE_COS] = math.cos(env.waves.direction)
    ep[EP_WAVE_SIN] = math.sin(env.waves.direction)
    comps = wave_components(env.waves, seed)
    ep[EP_DRIFT_S] = drift_sum(comps, vessel.draft)
    waves = np.ascontiguousarray(hull_tables(comps, vessel.L_pp))
    return ep, waves


def _check_finite(name: str, value: float) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(f):
        raise InputError(f"{name} must be finite, got {value!r}")
    return f


class Simulator:
    """A ship in an environment, stepped with fixed-step RK4 (the open pydyna).

    ``step(rudder_cmd, propeller_cmd)`` takes the commanded rudder angle (rad, positive turns the ship to PORT,
    counterclockwise) and propeller rotation (rev/s) and returns the REPORTED state (low-frequency manoeuvring
    state plus first-order wave motion); :attr:`lf_state` is the manoeuvring state alone.  Commands outside the
    actuator limits are saturated, and rate-limited; non-finite commands raise :class:`InputError`.
    A step that diverges (NaN, speeds beyond physical bounds) sets :attr:`status`, keeps the state and history
    computed so far and raises :class:`SimulationDivergedError`.
    """

    def __init__(
        self, vessel: Vessel, environment: Environment, dt: float = 0.1, seed: int = 0, *, record: bool = True
    ) -> None:
        dt_f = _check_finite("dt", dt)
        if not 0.0 < dt_f <= 10.0:
            raise InputError(f"dt must be in (0, 10] s, got {dt!r}")
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise InputError(f"seed must be a non-negative integer, got {seed!r}")
        self.vessel = vessel
        self.environment = environment
        self.dt = dt_f
        self.seed = int(seed)
        self.record = record
        self._vp = pack_vessel(vessel)
        self._ep, self._waves = pack_environment(environment, vessel, self.seed)
        self._x = np.zeros(NSTATE)
        self._obs = np.zeros(6)
        self._time = 0.0
        self._steps = 0
        self._status = SimStatus.OK
        self.history: list[ShipState] = []
        """Reported states, one per step, starting with the initial state (when ``record``)."""
        self.lf_history: list[ShipState] = []
        """Low-frequency states, aligned with :attr:`history` (when ``record``)."""
        self.reset()

    # ---- kernel access ----
    def kernel_args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(vp, ep, waves): the packed arrays for :func:`advance`, :func:`observe` and :func:`simulate`."""
        return self._vp, self._ep, self._waves

    # ---- state ----
    def reset(self, initial_state: ShipState | None = None) -> ShipState:
        """Start again from ``initial_state`` (interface frame; default: at rest at the origin heading east).

        The achieved rudder and propeller start at the state's values (clipped to their limits).
        Returns the reported initial state.
        """
        s = initial_state if initial_state is not None else ShipState()
        for name in ("x", "y", "theta", "u", "v", "r", "time", "rudder", "propeller"):
            _check_finite(f"initial_state.{name}", getattr(s, name))
        x = s.as_array()
        x[2] = wrap_2pi(x[2])
        x[RUDDER] = min(max(x[RUDDER], -self._vp[VP_DELTA_MAX]), self._vp[VP_DELTA_MAX])
        x[PROPELLER] = min(max(x[PROPELLER], self._vp[VP_N_MIN]), self._vp[VP_N_MAX])
        self._x[:] = x
        self._time = float(s.time)
        self._steps = 0
        self._t0 = self._time
        self._status = SimStatus.OK
        self.history = []
        self.lf_history = []
        observe(self._x, self._time, self._vp, self._ep, self._waves, self._obs)
        rep = self.state
        if self.record:
            self.history.append(rep)
            self.lf_history.append(self.lf_state)
        return rep

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return self._time

    @property
    def status(self) -> SimStatus:
        """OK, or why the run stopped."""
        return self._status

    @property
    def state(self) -> ShipState:
        """The reported state (LF + wave-frequency motion) at :attr:`time`."""
        o = self._obs
        x = self._x
        return ShipState(
            x=float(o[0]), y=float(o[1]), theta=float(o[2]), u=float(o[3]), v=float(o[4]), r=float(o[5]),
            time=self._time, rudder=float(x[RUDDER]), propeller=float(x[PROPELLER]),
        )

    @property
    def lf_array(self) -> np.ndarray:
        """The live packed LF state float64[8] (:mod:`shipsim.state` layout) that :func:`advance` updates in place.

        For compiled loops that drive this simulator's state directly (e.g. :mod:`shipsim.run`); writing to it
        bypasses the checks of :meth:`set_lf_state`.
        """
        return self._x

    @property
    def lf_state(self) -> ShipState:
        """The low-frequency manoeuvring state at :attr:`time`."""
        return ShipState.from_array(self._x, self._time)

    def set_lf_state(self, state: ShipState) -> None:
        """Overwrite the current LF state (pose, velocities and actuators) without resetting time or history."""
        for name in ("x", "y", "theta", "u", "v", "r", "rudder", "propeller"):
            _check_finite(f"state.{name}", getattr(state, name))
        self._x[:] = state.as_array()
        self._x[2] = wrap_2pi(self._x[2])
        observe(self._x, self._time, self._vp, self._ep, self._waves, self._obs)

    def advanced_externally(self, steps: int, status: SimStatus = SimStatus.OK) -> None:
        """Record that a compiled loop advanced :attr:`lf_array` by ``steps`` steps of ``dt`` (ending with
        ``status``): updates :attr:`time`, :attr:`status` and the reported state.  History is not recorded."""
        self._steps += int(steps)
        self._time = self._t0 + self._steps * self.dt
        self._status = status
        observe(self._x, self._time, self._vp, self._ep, self._waves, self._obs)

    def step(self, rudder_cmd: float, propeller_cmd: float) -> ShipState:
        """Advance one ``dt`` with the commanded rudder (rad, positive to port) and propeller (rev/s).

        Returns the reported state.  Raises :class:`InputError` for non-finite commands and
        :class:`SimulationDivergedError` (after setting :attr:`status`) when the integration diverges.
        """
        d = _check_finite("rudder_cmd", rudder_cmd)
        n = _check_finite("propeller_cmd", propeller_cmd)
        if self._status is not SimStatus.OK:
            raise SimulationDivergedError(f"the run has stopped ({self._status.name}); call reset() first")
        code = advance(self._x, self._time, self.dt, d, n, self._vp, self._ep, self._waves)
        if code != 0:
            self._status = SimStatus(code)
            raise SimulationDivergedError(
                f"simulation diverged at t = {self._time:.1f} s ({self._status.name}); the state and history are "
                f"kept up to that time"
            )
        self._steps += 1
        self._time = self._t0 + self._steps * self.dt
        observe(self._x, self._time, self._vp, self._ep, self._waves, self._obs)
        rep = self.state
        if self.record:
            self.history.append(rep)
            self.lf_history.append(self.lf_state)
        return rep

    def run(self, rudder_cmds: Sequence[float] | np.ndarray, propeller_cmds: Sequence[float] | np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
        """Open-loop run through the compiled :func:`simulate`; returns (lf (n+1, 8), reported (n+1, 6)).

        Rows after a divergence are NaN, and :attr:`status` says why.  History is not recorded by this method.
        """
        rc = np.ascontiguousarray(rudder_cmds, dtype=np.float64)
        pc = np.ascontiguousarray(propeller_cmds, dtype=np.float64)
        if rc.shape != pc.shape or rc.ndim != 1:
            raise InputError(f"rudder_cmds and propeller_cmds must be 1-D and equal length, got {rc.shape}, {pc.shape}")
        if not (np.all(np.isfinite(rc)) and np.all(np.isfinite(pc))):
            raise InputError("rudder_cmds and propeller_cmds must be finite")
        if self._status is not SimStatus.OK:
            raise SimulationDivergedError(f"the run has stopped ({self._status.name}); call reset() first")
        lf = np.full((rc.size + 1, NSTATE), np.nan)
        obs = np.full((rc.size + 1, 6), np.nan)
        done, code = simulate(self._x, self._time, self.dt, rc, pc, self._vp, self._ep, self._waves, lf, obs)
        self._steps += done
        self._time = self._t0 + self._steps * self.dt
        self._status = SimStatus(code)
        observe(self._x, self._time, self._vp, self._ep, self._waves, self._obs)
        return lf, obs
