#!/usr/bin/env python3
"""Peers of trajectory-bench: TOPP-RA (velocity + acceleration limits along a path) and Ruckig
(jerk-limited point-to-point motions between rest states).

Reads one JSON object on stdin:
  {"gridpoints": N, "repeat": R,
   "paths": [{"moves": [[q_a, q_b], ...], "vel": [...], "acc": [...]}],
   "ptp":   [{"q0": [...], "q1": [...], "vel": [...], "acc": [...], "jerk": [...]}]}
and writes one JSON object on stdout:
  {"toppra_version": .., "ruckig_version": .., "paths": [{"duration_s": .., "us": ..}],
   "ptp": [{"phase_duration_s": .., "time_duration_s": .., "line_duration_s": .., "us": ..}]}

Ruckig's phase synchronisation keeps the straight line only when every joint's profile is a
scaled copy of the limiting one; otherwise Ruckig falls back to time synchronisation (each joint
on its own profile, off the line). `line_duration_s` is Ruckig on the straight line itself: one
DOF s: 0 -> 1 with the scalar limits min_i limit_i/|q1_i - q0_i| (computed here).

A path is handed to TOPP-RA as it is timed by mgp with exact stops: every straight move
separately, as the linear path q(s) = q_a + s (q_b - q_a), s in [0, 1], from rest to rest, with
`gridpoints` + 1 uniform grid points; the durations are summed. Times are time.perf_counter
around the peer's calls (best of `repeat` runs), in microseconds.
"""
import json
import sys
import time

import numpy as np


def toppra_path(moves, vel, acc, gridpoints):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    vlim = np.array([[-v, v] for v in vel])
    alim = np.array([[-a, a] for a in acc])
    pc_vel = constraint.JointVelocityConstraint(vlim)
    pc_acc = constraint.JointAccelerationConstraint(alim)
    total = 0.0
    grid = np.linspace(0.0, 1.0, gridpoints + 1)
    for qa, qb in moves:
        qa = np.array(qa)
        qb = np.array(qb)
        path = ta.interpolator.PolynomialPath(np.stack([qa, qb - qa], axis=1))
        inst = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        traj = inst.compute_trajectory(0.0, 0.0)
        if traj is None:
            return None
        total += traj.duration
    return total


def ruckig_ptp(m, sync):
    from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory

    n = len(m["q0"])
    otg = Ruckig(n)
    inp = InputParameter(n)
    inp.current_position = m["q0"]
    inp.current_velocity = [0.0] * n
    inp.current_acceleration = [0.0] * n
    inp.target_position = m["q1"]
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    inp.max_velocity = m["vel"]
    inp.max_acceleration = m["acc"]
    inp.max_jerk = m["jerk"]
    inp.synchronization = Synchronization.Phase if sync == "phase" else Synchronization.Time
    traj = Trajectory(n)
    res = otg.calculate(inp, traj)
    if res not in (Result.Working, Result.Finished):
        return None
    return traj.duration


def ruckig_line(m):
    """Ruckig on the straight line: the path parameter s from 0 to 1 under the scalar limits."""
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    d = [abs(b - a) for a, b in zip(m["q0"], m["q1"])]
    lim = [min(l / x for l, x in zip(m[k], d) if x > 0) for k in ("vel", "acc", "jerk")]
    otg = Ruckig(1)
    inp = InputParameter(1)
    inp.current_position = [0.0]
    inp.target_position = [1.0]
    inp.max_velocity = [lim[0]]
    inp.max_acceleration = [lim[1]]
    inp.max_jerk = [lim[2]]
    traj = Trajectory(1)
    res = otg.calculate(inp, traj)
    if res not in (Result.Working, Result.Finished):
        return None
    return traj.duration


def best_time(f, repeat):
    best = None
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    return out, best * 1e6


def main():
    req = json.load(sys.stdin)
    g = req.get("gridpoints", 1000)
    rep = max(1, req.get("repeat", 3))
    out = {"paths": [], "ptp": []}
    import importlib.metadata as md

    for name in ("toppra", "ruckig"):
        try:
            out[name + "_version"] = md.version(name)
        except md.PackageNotFoundError:
            out[name + "_version"] = None
    for p in req.get("paths", []):
        d, us = best_time(lambda: toppra_path(p["moves"], p["vel"], p["acc"], g), rep)
        out["paths"].append({"duration_s": d, "us": us})
    for m in req.get("ptp", []):
        d, us = best_time(lambda: ruckig_ptp(m, "phase"), rep)
        dt = ruckig_ptp(m, "time")
        out["ptp"].append(
            {"phase_duration_s": d, "time_duration_s": dt, "line_duration_s": ruckig_line(m), "us": us}
        )
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
