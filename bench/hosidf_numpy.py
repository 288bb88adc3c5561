"""Straightforward numpy/scipy HOSIDF of the fig-fosre element (the paper's formula with
Θ_D = −(2ω²/π) Δ (Γ_r − Λ⁻¹) and scipy's expm), for comparison with `cargo bench --bench hosidf`.
Usage: python3 bench/hosidf_numpy.py   (needs numpy and scipy)."""
import time
import numpy as np
from scipy.linalg import expm

HZ = 2 * np.pi
w_ra, beta, gamma, lam, w_l = HZ * 3.18, 1.0, 0.2, -0.1, HZ * 0.8
w_h, N = 1e4 * w_l, 5
zeros = [w_l * (w_h / w_l) ** ((2 * m - 1 - lam) / (2 * N)) for m in range(1, N + 1)]
poles = [w_l * (w_h / w_l) ** ((2 * m - 1 + lam) / (2 * N)) for m in range(1, N + 1)]
# CRONE cascade (same sections as resetlab: a = -p, b = p, c = 1 - p/z, d = p/z)
Ab, Bb, Cb, Db = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[1.0]])
for z, p in zip(zeros, poles):
    a, b, c, d = -p, p, 1 - p / z, p / z
    n = Ab.shape[0]
    A2 = np.zeros((n + 1, n + 1)); A2[:n, :n] = Ab; A2[n, :n] = b * Cb; A2[n, n] = a
    B2 = np.vstack([Bb, b * Db]); C2 = np.hstack([d * Cb, [[c]]]); D2 = d * Db
    Ab, Bb, Cb, Db = A2, B2, C2, D2
n = N + 1
A = np.zeros((n, n)); A[0, 0] = -2 * beta * w_ra - w_ra**2 * Db[0, 0]
A[0, 1:] = -w_ra**2 * Cb[0]; A[1:, 0] = Bb[:, 0]; A[1:, 1:] = Ab
B = np.zeros((n, 1)); B[0, 0] = 1
C = w_ra**2 * np.hstack([Db, Cb]); D = 0.0
Ar = np.eye(n); Ar[0, 0] = gamma
I = np.eye(n)

def hosidf(w, ns):
    Lam = w**2 * I + A @ A
    E = expm(np.pi / w * A)
    Delta = I + E
    Delta_r = I + Ar @ E
    Gamma_r = np.linalg.inv(Delta_r) @ Ar @ Delta @ np.linalg.inv(Lam)
    Theta = -2 * w**2 / np.pi * Delta @ (Gamma_r - np.linalg.inv(Lam))
    out = []
    for k in ns:
        if k == 1:
            out.append((C @ np.linalg.inv(1j * w * I - A) @ (I + 1j * Theta) @ B)[0, 0] + D)
        elif k % 2 == 0:
            out.append(0.0)
        else:
            out.append((C @ np.linalg.inv(1j * k * w * I - A) @ (1j * Theta) @ B)[0, 0])
    return out

freqs = HZ * np.logspace(-1, 3, 1000)
t0 = time.perf_counter()
res = [hosidf(w, range(1, 10)) for w in freqs]
dt = time.perf_counter() - t0
print(f"numpy/scipy hosidf sweep fig-fosre: {dt * 1e3:.1f} ms per sweep, {dt * 1e6 / 1000:.1f} us per frequency")
print("G1 at 1 Hz:", hosidf(HZ * 1.0, [1])[0])
