"""The anchor of the open-loop speed: the simulator's MMG + RK4 written bare, as one compiled function.

:func:`bare_run` is the same physics as :func:`shipsim.simulator.simulate` in calm deep water (MMG standard method,
Yasukawa & Yoshimura 2015, with the same coefficients, the same RK4 at the same step, the same saturated and
rate-limited rudder and propeller, the same small-angle heading rotation of the RK4 stages), written as one
``numba.njit`` function over scalar locals: no records, no named tuples, no calls, the six states (x, y, theta,
u, v, r) stored per step.  It is what the hot loop would cost with nothing around it, so ``Simulator.run`` over it
is the share of the loop the simulator's structure costs (issue 21's goal: >= 0.9).

It agrees with ``Simulator.run`` to 1e-9 (relative, every state at every step; ``tests/test_bare_mmg.py``).  Only
calm deep water and the Yasukawa wake model: no current, wind, waves, banks or squat (the benchmark's case).

    .venv/bin/python benchmarks/bare_mmg.py [--vessel kvlcc2] [--steps 100000] [--rounds 3]

Prints the two rates, measured interleaved (best of ``--rounds``), pinned to one core, and as its last line a JSON
object with ``ratio_to_bare``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

import numba
import numpy as np

from shipsim.environment import load_environment
from shipsim.numerics import rotate, sincos
from shipsim.simulator import Simulator
from shipsim.state import ShipState
from shipsim.vessel import Vessel, load_vessel

U_MIN = 0.05  # the MMG kernel's floor of U in the non-dimensional terms (shipsim.vessel.mmg.U_MIN)

COEFFICIENTS = (
    "L", "d", "rho", "m", "x_G", "I_zG", "m_x", "m_y", "J_z",
    "R_0", "X_vv", "X_vr", "X_rr", "X_vvvv", "Y_v", "Y_r", "Y_vvv", "Y_vvr", "Y_vrr", "Y_rrr",
    "N_v", "N_r", "N_vvv", "N_vvr", "N_vrr", "N_rrr",
    "D", "k0", "k1", "k2", "t_P", "w_P0", "x_P", "C1", "C2_plus", "C2_minus", "astern_kt",
    "A_R", "eta", "f_alpha", "epsilon", "kappa", "t_R", "a_H", "x_H", "x_R", "l_R", "gamma_plus", "gamma_minus",
    "delta_max", "delta_rate", "n_max", "n_min", "n_rate",
)


def coefficients(vessel: Vessel) -> np.ndarray:
    """The vessel's dimensional MMG coefficients in :data:`COEFFICIENTS` order, straight from the vessel file's
    values (the same conversions as the simulator's records: added masses from q2 = rho L^2 d / 2, rudder
    positions in metres)."""
    v = vessel
    if v.propeller.wake_model == "hirano":
        raise SystemExit("bare_mmg: only the Yasukawa wake model is written here")
    q2 = 0.5 * v.rho * v.L_pp**2 * v.draft
    h, p, rud = v.hull, v.propeller, v.rudder
    values = {
        "L": v.L_pp, "d": v.draft, "rho": v.rho, "m": v.mass, "x_G": v.x_G, "I_zG": v.I_zG,
        "m_x": v.added_mass.m_x_dash * q2, "m_y": v.added_mass.m_y_dash * q2,
        "J_z": v.added_mass.J_z_dash * q2 * v.L_pp**2,
        "R_0": h.R_0_dash, "X_vv": h.X_vv, "X_vr": h.X_vr, "X_rr": h.X_rr, "X_vvvv": h.X_vvvv,
        "Y_v": h.Y_v, "Y_r": h.Y_r, "Y_vvv": h.Y_vvv, "Y_vvr": h.Y_vvr, "Y_vrr": h.Y_vrr, "Y_rrr": h.Y_rrr,
        "N_v": h.N_v, "N_r": h.N_r, "N_vvv": h.N_vvv, "N_vvr": h.N_vvr, "N_vrr": h.N_vrr, "N_rrr": h.N_rrr,
        "D": p.diameter, "k0": p.k0, "k1": p.k1, "k2": p.k2, "t_P": p.t_P, "w_P0": p.w_P0, "x_P": p.x_P_dash,
        "C1": p.C1, "C2_plus": p.C2_plus, "C2_minus": p.C2_minus, "astern_kt": p.astern_kt,
        "A_R": rud.area, "eta": v.eta, "f_alpha": rud.f_alpha, "epsilon": rud.epsilon, "kappa": rud.kappa,
        "t_R": rud.t_R, "a_H": rud.a_H, "x_H": rud.x_H_dash * v.L_pp, "x_R": rud.x_R_dash * v.L_pp,
        "l_R": rud.l_R_dash, "gamma_plus": rud.gamma_R_plus, "gamma_minus": rud.gamma_R_minus,
        "delta_max": rud.max_angle, "delta_rate": rud.max_rate, "n_max": p.max_rev_s, "n_min": p.min_rev_s,
        "n_rate": p.max_rate,
    }
    return np.array([values[k] for k in COEFFICIENTS], dtype=np.float64)


@numba.njit(cache=True)
def bare_run(c: np.ndarray, x0: np.ndarray, dt: float, rudder_cmds: np.ndarray, propeller_cmds: np.ndarray,
             out: np.ndarray) -> int:
    """RK4 of the MMG model from ``x0`` (x, y, theta, u, v, r, rudder, propeller; interface frame: v to port,
    r and rudder positive to port) over the command arrays (rad, rev/s); writes (x, y, theta, u, v, r) of every
    step into ``out`` (n+1 rows, row 0 the start) and returns the steps done.  ``c``: :func:`coefficients`."""
    L, d, rho, m, xg, izg, mx, my, jz = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]
    R0, Xvv, Xvr, Xrr, Xvvvv = c[9], c[10], c[11], c[12], c[13]
    Yv, Yr, Yvvv, Yvvr, Yvrr, Yrrr = c[14], c[15], c[16], c[17], c[18], c[19]
    Nv, Nr, Nvvv, Nvvr, Nvrr, Nrrr = c[20], c[21], c[22], c[23], c[24], c[25]
    D, k0, k1, k2, tP, wP0, xP, C1, C2p, C2m, astern_kt = (c[26], c[27], c[28], c[29], c[30], c[31], c[32],
                                                          c[33], c[34], c[35], c[36])
    AR, eta, fa, eps, kap, tR, aH, xH, xR, lR, gp, gm = (c[37], c[38], c[39], c[40], c[41], c[42], c[43], c[44],
                                                        c[45], c[46], c[47], c[48])
    dmax, drate, nmax, nmin, nrate = c[49], c[50], c[51], c[52], c[53]
    izz = izg + xg * xg * m + jz
    a11 = m + my
    a12 = xg * m
    det = a11 * izz - a12 * a12
    D2 = D * D
    x, y, th, u, v, r, dl, n = x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], x0[6], x0[7]
    out[0, 0], out[0, 1], out[0, 2], out[0, 3], out[0, 4], out[0, 5] = x, y, th, u, v, r
    h = 0.5 * dt
    two_pi = 2.0 * math.pi
    steps = rudder_cmds.shape[0]
    dstep = drate * dt
    nstep = nrate * dt
    for i in range(steps):
        dc = min(max(rudder_cmds[i], -dmax), dmax)
        d1 = dl + min(max(dc - dl, -dstep), dstep)
        nc = min(max(propeller_cmds[i], nmin), nmax)
        n1 = n + min(max(nc - n, -nstep), nstep)
        dm = 0.5 * (dl + d1)
        nm = 0.5 * (n + n1)
        s0, c0 = sincos(th)
        ax = ay = at = au = av = ar = 0.0  # the weighted sums of the four stages' derivatives
        cs, ss = c0, s0
        us, vs, rs, ds, ns = u, v, r, dl, n  # (calm deep water: the position does not enter the loads)
        for k in range(4):
            # --- one right-hand side, model frame (v to starboard, r clockwise), sway at midship
            ur_s = us
            r_s = -rs
            v_m = -vs - xg * r_s
            delta = -ds
            U = math.sqrt(ur_s * ur_s + v_m * v_m)
            Us = max(U, U_MIN)
            vd = v_m / Us
            rd = r_s * L / Us
            q = 0.5 * rho * L * d * Us * Us
            v2 = vd * vd
            r2 = rd * rd
            r0 = R0 if ur_s >= 0.0 else -R0
            xh = q * (-r0 + Xvv * v2 + Xvr * vd * rd + Xrr * r2 + Xvvvv * v2 * v2)
            yh = q * (Yv * vd + Yr * rd + Yvvv * v2 * vd + Yvvr * v2 * rd + Yvrr * vd * r2 + Yrrr * r2 * rd)
            nh = q * L * (Nv * vd + Nr * rd + Nvvv * v2 * vd + Nvvr * v2 * rd + Nvrr * vd * r2 + Nrrr * r2 * rd)
            if U < U_MIN:
                f = U / U_MIN
                xh *= f
                yh *= f
                nh *= f
            beta = math.atan2(-v_m, ur_s) if U > 0.0 else 0.0
            if ur_s >= 0.0:
                bp = beta - xP * rd
                c2 = C2p if bp > 0.0 else C2m
                omw = (1.0 - wP0) * (1.0 + (1.0 - math.exp(-C1 * abs(bp))) * (c2 - 1.0))
            else:
                omw = 1.0
            up = omw * ur_s
            if ns > 0.0:
                J = up / (ns * D)
                kt = k0 + k1 * J + k2 * J * J
                xp = (1.0 - tP) * rho * ns * ns * D2 * D2 * kt
            elif ns < 0.0:
                kt = 0.0
                if up > 0.0:
                    xp = -astern_kt * rho * ns * ns * D2 * D2
                else:
                    ja = up / (ns * D)
                    xp = -max(k0 + k1 * ja + k2 * ja * ja, 0.0) * astern_kt / k0 * rho * ns * ns * D2 * D2
            else:
                kt = 0.0
                xp = 0.0
            if ns > 0.0 and up >= 0.0:
                jet = math.sqrt(up * up + (8.0 / math.pi) * max(kt, 0.0) * ns * ns * D * D)
                usl = up + kap * (jet - up)
                u_r = eps * math.sqrt(eta * usl * usl + (1.0 - eta) * up * up)
            else:
                u_r = eps * up
            if ur_s >= 0.0:
                br = beta - lR * rd
                v_r = U * (gm if br < 0.0 else gp) * br
            else:
                v_r = -(v_m + xR * r_s)
            sd, cd = sincos(delta)
            f_n = 0.5 * rho * AR * fa * math.sqrt(u_r * u_r + v_r * v_r) * (u_r * sd - v_r * cd)
            X = xh + xp - (1.0 - tR) * f_n * sd
            Y = yh - (1.0 + aH) * f_n * cd
            N = nh - (xR + aH * xH) * f_n * cd
            du = (X + (m + my) * v_m * r_s + xg * m * r_s * r_s) / (m + mx)
            b1 = Y - (m + mx) * ur_s * r_s
            b2 = N - xg * m * ur_s * r_s
            dvm = (izz * b1 - a12 * b2) / det
            dr_s = (a11 * b2 - a12 * b1) / det
            # --- back to the interface frame
            kx = us * cs - vs * ss
            ky = us * ss + vs * cs
            kth = rs
            kv = -(dvm + xg * dr_s)
            kr = -dr_s
            w = 1.0 if k == 0 or k == 3 else 2.0
            ax += w * kx
            ay += w * ky
            at += w * kth
            au += w * du
            av += w * kv
            ar += w * kr
            if k < 3:
                hk = h if k < 2 else dt
                cs, ss = rotate(c0, s0, hk * kth)
                us = u + hk * du
                vs = v + hk * kv
                rs = r + hk * kr
                ds = dm if k < 2 else d1
                ns = nm if k < 2 else n1
        s = dt / 6.0
        x = x + s * ax
        y = y + s * ay
        th = th + s * at
        u = u + s * au
        v = v + s * av
        r = r + s * ar
        th = np.fmod(th, two_pi)
        if th < 0.0:
            th += two_pi
        dl = d1
        n = n1
        out[i + 1, 0], out[i + 1, 1], out[i + 1, 2] = x, y, th
        out[i + 1, 3], out[i + 1, 4], out[i + 1, 5] = u, v, r
    return steps


def turn_inputs(vessel: Vessel, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(start state, rudder commands, propeller commands) of the benchmark: a 35 deg turn to port from the
    service speed at the self-propulsion rate."""
    n_sp = vessel.self_propulsion_rev_s(vessel.service_speed)
    x0 = np.array([0.0, 0.0, 0.0, vessel.service_speed, 0.0, 0.0, 0.0, n_sp])
    return x0, np.full(steps, math.radians(35.0)), np.full(steps, n_sp)


def api_simulator(vessel: Vessel, x0: np.ndarray, dt: float = 0.1) -> Simulator:
    """A ``Simulator`` of ``vessel`` in calm deep water reset to ``x0`` (the public API, as a user makes one)."""
    sim = Simulator(vessel, load_environment("calm"), dt=dt, seed=1, record=False)
    names = ("x", "y", "theta", "u", "v", "r", "rudder", "propeller")
    sim.reset(ShipState(**dict(zip(names, (float(a) for a in x0), strict=True))))
    return sim


def simulator_run(vessel: Vessel, x0: np.ndarray, rudder: np.ndarray, prop: np.ndarray, dt: float = 0.1
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``Simulator.run`` of the same inputs in calm deep water: (LF records, reported records)."""
    return api_simulator(vessel, x0, dt).run(rudder, prop)


def main(vessel_name: str = "kvlcc2", steps: int = 100_000, rounds: int = 3) -> dict[str, object]:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, as the goal is stated
    vessel = load_vessel(vessel_name)
    c = coefficients(vessel)
    x0, rudder, prop = turn_inputs(vessel, steps)
    out = np.empty((steps + 1, 6))
    bare_run(c, x0, 0.1, rudder[:10], prop[:10], out)  # compile or load the cache
    simulator_run(vessel, x0, rudder[:10], prop[:10])
    bare, api = math.inf, math.inf
    for _ in range(rounds):  # interleaved, so that a change of the machine's speed hits both alike
        t0 = time.perf_counter()
        out = np.empty((steps + 1, 6))
        bare_run(c, x0, 0.1, rudder, prop, out)
        bare = min(bare, time.perf_counter() - t0)
        sim = api_simulator(vessel, x0)  # made and reset outside the timing: run() is what is measured
        t0 = time.perf_counter()
        sim.run(rudder, prop)
        api = min(api, time.perf_counter() - t0)
    res = {"benchmark": "bare_mmg", "vessel": vessel.name, "steps": steps, "bare_steps_per_s": steps / bare,
           "simulator_run_steps_per_s": steps / api, "ratio_to_bare": bare / api}
    print(f"{vessel.name}, 35 deg turn, calm deep water, {steps} steps, one core, best of {rounds}: bare "
          f"{steps / bare:,.0f} steps/s, Simulator.run {steps / api:,.0f} steps/s, ratio {bare / api:.3f}")
    print(json.dumps(res))
    return res


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vessel", default="kvlcc2")
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    main(a.vessel, a.steps, a.rounds)
