"""scipy reference for the closed-loop benchmark: the same hybrid system (dumped by
`cargo bench -p resetlab-core --bench sim -- --dump FILE`) integrated with solve_ivp(Radau,
rtol=1e-10, atol=1e-14) and a terminal zero-crossing event on e, restarted after each reset.
Usage: python3 bench/sim_scipy.py FILE [T_END]   (needs numpy and scipy)."""
import json
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

d = json.load(open(sys.argv[1]))
t_end = float(sys.argv[2]) if len(sys.argv) > 2 else d["t_end"]
M = np.array(d["m"]); q = np.array(d["q_e"]); Ar = np.array(d["a_rho"]); z = np.array(d["z0"])
k = Ar.shape[0]


def rhs(t, z):
    return M @ z


def ev(t, z):
    return q @ z


ev.terminal = True
t, resets, t0 = 0.0, [], time.perf_counter()
sign = np.sign(q @ z) or 1.0
while t < t_end:
    # the next crossing leaves the current sign: keeps one crossing from resetting twice
    ev.direction = -sign
    sol = solve_ivp(rhs, (t, t_end), z, method="Radau", rtol=1e-10, atol=1e-14, jac=M,
                    events=ev)
    if sol.status == 1 and len(sol.t_events[0]) > 0:
        te = sol.t_events[0][0]
        ze = sol.y_events[0][0].copy()
        ze[:k] = Ar @ ze[:k]
        resets.append(te)
        t, z, sign = te, ze, -sign
    else:
        break
dt = time.perf_counter() - t0
print(f"scipy Radau rtol 1e-10: {t_end} s simulated in {dt:.2f} s wall, {len(resets)} resets")
ours = [t for t in d.get("reset_times", []) if t <= t_end]
if ours:
    n = min(len(ours), len(resets))
    diff = max(abs(a - b) for a, b in zip(ours[:n], resets[:n])) if n else float("nan")
    print(f"resetlab: {len(ours)} resets in the same window; max |difference| of the first {n}: {diff:.3e} s")
