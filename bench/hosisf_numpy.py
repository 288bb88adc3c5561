"""Independent numpy implementation of the closed-loop frequency analysis (HOSISFs and
pseudo-sensitivity), for comparison with `cargo bench -p resetlab-core --bench hosisf`, which
writes the loop's matrices and frequencies to a JSON file and runs this script on it.

Formulas (the reference code's, vectorised over all frequencies at once):
  HOSIDF of the reset element with Θ_D B = −(2/π) Δ Δ_r⁻¹ (A_ρ − I) ω²(A − jωI)⁻¹(A + jωI)⁻¹ B,
  e^{πA/ω} by Padé-13 scaling and squaring (numpy has no expm);
  paper loop in Lur'e form: G_wz = G_wy = 1, G_uz = G_uy = −L_lin;
  S_1 = G_wy/(1 − G_uy H_1), S_1^z = G_wz + G_uz H_1 S_1;
  X_n = H_n S_1 e^{j(n−1)∠S_1}/(1 − G_uy(jnω) R_bl(jnω)), S_n = G_uz(jnω) X_n;
  |S_∞| = max |e(t)| on 100 samples per period of the highest harmonic (the reference code's
  grid), crossings = sign changes of y_R on the same grid, σ₂ in %.
Timed twice: vectorised over all frequencies at once (numpy at its best), and frequency by
frequency, harmonic by harmonic, as the reference code is organised.
Usage: python3 bench/hosisf_numpy.py INPUT.json  (prints a RESULT line with JSON)."""
import json
import sys
import time

try:
    import numpy as np
except ImportError:
    sys.exit("numpy is not installed (pip install numpy)")

PADE13 = [64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
          129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
          40840800.0, 960960.0, 16380.0, 182.0, 1.0]
THETA13 = 5.371920351148152


def expm_batch(m):
    """e^{M} for a stack of real matrices (Higham 2005, Padé 13 with per-matrix scaling)."""
    n = m.shape[-1]
    norms = np.abs(m).sum(axis=-2).max(axis=-1)
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norms, 1e-300) / THETA13))).astype(int)
    a = m / (2.0 ** s)[:, None, None]
    ident = np.broadcast_to(np.eye(n), a.shape)
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a4 @ a2
    b = PADE13
    u = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * ident)
    v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * ident
    r = np.linalg.solve(v - u, v + u)
    for k in range(int(s.max(initial=0))):
        sel = s > k
        r[sel] = r[sel] @ r[sel]
    return r


def tf_batch(a, b, c, d, s):
    """C (sI − A)⁻¹ B + D for an array of complex s (any shape)."""
    n = a.shape[0]
    flat = s.reshape(-1)
    m = flat[:, None, None] * np.eye(n) - a
    x = np.linalg.solve(m, np.broadcast_to(b.astype(complex), (flat.size, n))[..., None])[..., 0]
    return (x @ c + d).reshape(s.shape)


def analyse(el, tail, w, nmax):
    a, b, c, d, ar = el
    n = a.shape[0]
    orders = np.arange(1, nmax + 1, 2)
    ident = np.eye(n)
    jw = 1j * w
    # HOSIDF of the element.
    e = expm_batch((np.pi / w)[:, None, None] * a)
    delta = ident + e
    delta_r = ident + ar @ e
    m_minus = a - jw[:, None, None] * ident
    m_plus = a + jw[:, None, None] * ident
    bb = np.broadcast_to(b.astype(complex), (w.size, n))[..., None]
    lam_b = (w**2)[:, None] * np.linalg.solve(m_minus, np.linalg.solve(m_plus, bb))[..., 0].real
    rhs = ((ar - ident) @ lam_b[..., None])
    theta_b = -2.0 / np.pi * (delta @ np.linalg.solve(delta_r, rhs))[..., 0]
    s_all = 1j * w[:, None] * orders[None, :]
    h = np.empty(s_all.shape, dtype=complex)
    for k, order in enumerate(orders):
        mk = s_all[:, k][:, None, None] * ident - a
        if order == 1:
            x = np.linalg.solve(mk, (b + 1j * theta_b)[..., None])[..., 0]
            h[:, k] = x @ c + d
        else:
            x = np.linalg.solve(mk, (1j * theta_b)[..., None])[..., 0]
            h[:, k] = x @ c
    r_bl = tf_batch(a, b, c, d, s_all)
    l_lin = tf_batch(*tail, s_all)
    # Lur'e form of the paper's loop.
    g_wz = np.ones_like(l_lin)
    g_wy = np.ones_like(l_lin)
    g_uz = -l_lin
    g_uy = -l_lin
    s1y = g_wy[:, 0] / (1 - g_uy[:, 0] * h[:, 0])
    s1z = g_wz[:, 0] + g_uz[:, 0] * h[:, 0] * s1y
    sz = np.empty_like(h)
    sy = np.empty_like(h)
    sz[:, 0], sy[:, 0] = s1z, s1y
    ph = np.angle(s1y)
    for k, order in enumerate(orders[1:], start=1):
        x = h[:, k] * s1y * np.exp(1j * (order - 1) * ph) / (1 - g_uy[:, k] * r_bl[:, k])
        sz[:, k] = g_uz[:, k] * x
        sy[:, k] = g_uy[:, k] * x
    # e(t) and y_R(t) on 100 samples per period of the highest harmonic.
    m = 100 * int(orders[-1])
    th = 2 * np.pi * np.arange(m) / m
    sin_t = np.sin(np.outer(orders, th))
    cos_t = np.cos(np.outer(orders, th))
    e_t = sz.real @ sin_t + sz.imag @ cos_t
    y_t = sy.real @ sin_t + sy.imag @ cos_t
    pseudo = np.abs(e_t).max(axis=1)
    pos = y_t > 0
    crossings = (pos != np.roll(pos, -1, axis=1)).sum(axis=1)
    total = np.sqrt((np.abs(sz) ** 2).sum(axis=1))
    sigma2 = (total - np.abs(s1z)) / np.abs(s1z) * 100
    return sz, pseudo, crossings, sigma2


def expm_one(m):
    return expm_batch(m[None])[0]


def analyse_loop(el, tail, w, nmax):
    """The same formulas frequency by frequency, harmonic by harmonic, as the reference code is
    organised (its dense time grid included)."""
    a, b, c, d, ar = el
    at, bt, ct, dt = tail
    n = a.shape[0]
    ident = np.eye(n)
    it = np.eye(at.shape[0])
    orders = list(range(1, nmax + 1, 2))
    m = 100 * orders[-1]
    th = 2 * np.pi * np.arange(m) / m
    pseudo = np.empty(w.size)
    crossings = np.empty(w.size, dtype=int)
    sz_all = np.empty((w.size, len(orders)), dtype=complex)
    for i, wi in enumerate(w):
        e = expm_one(np.pi / wi * a)
        delta = ident + e
        delta_r = ident + ar @ e
        lam_b = (wi**2 * np.linalg.solve(a - 1j * wi * ident, np.linalg.solve(a + 1j * wi * ident, b))).real
        theta_b = -2.0 / np.pi * delta @ np.linalg.solve(delta_r, (ar - ident) @ lam_b)
        sz = np.empty(len(orders), dtype=complex)
        sy = np.empty(len(orders), dtype=complex)
        for k, order in enumerate(orders):
            s = 1j * order * wi
            l_lin = ct @ np.linalg.solve(s * it - at, bt) + dt
            g_wz, g_wy, g_uz, g_uy = 1.0, 1.0, -l_lin, -l_lin
            if order == 1:
                h1 = c @ np.linalg.solve(s * ident - a, b + 1j * theta_b) + d
                s1y = g_wy / (1 - g_uy * h1)
                sy[k] = s1y
                sz[k] = g_wz + g_uz * h1 * s1y
            else:
                hn = c @ np.linalg.solve(s * ident - a, 1j * theta_b)
                r_bl = c @ np.linalg.solve(s * ident - a, b) + d
                x = hn * s1y * np.exp(1j * (order - 1) * np.angle(s1y)) / (1 - g_uy * r_bl)
                sz[k] = g_uz * x
                sy[k] = g_uy * x
        e_t = np.zeros(m)
        y_t = np.zeros(m)
        for k, order in enumerate(orders):
            e_t += np.abs(sz[k]) * np.sin(order * th + np.angle(sz[k]))
            y_t += np.abs(sy[k]) * np.sin(order * th + np.angle(sy[k]))
        pseudo[i] = np.abs(e_t).max()
        pos = y_t > 0
        crossings[i] = (pos != np.roll(pos, -1)).sum()
        sz_all[i] = sz
    return sz_all, pseudo, crossings


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        inp = json.load(f)
    el = inp["element"]
    el = (np.array(el["a"], float), np.array(el["b"], float), np.array(el["c"], float),
          float(el["d"]), np.array(el["a_rho"], float))
    tl = inp["tail"]
    tail = (np.array(tl["a"], float), np.array(tl["b"], float), np.array(tl["c"], float),
            float(tl["d"]))
    w = np.array(inp["freq"], float)
    nmax = int(inp["max_harmonic"])
    analyse(el, tail, w, nmax)  # warm-up
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        sz, pseudo, crossings, sigma2 = analyse(el, tail, w, nmax)
        times.append(time.perf_counter() - t0)
    per = float(np.median(times))
    best = float(np.min(times))
    print(f"numpy {np.__version__}: {per * 1e3:.1f} ms per sweep (median of 5), "
          f"{per * 1e6 / w.size:.1f} us per frequency", file=sys.stderr)
    t0 = time.perf_counter()
    sz_l, pseudo_l, crossings_l = analyse_loop(el, tail, w, nmax)
    per_loop = time.perf_counter() - t0
    loop_diff = float(np.max(np.abs(sz_l - sz) / np.abs(sz[:, :1])))
    out = {
        "numpy": np.__version__,
        "method": "vectorised over frequencies, dense max on 100 samples per highest-harmonic period",
        "seconds_per_sweep": per,
        "best_seconds_per_sweep": best,
        "loop_seconds_per_sweep": per_loop,
        "loop_vs_vectorised_max_rel_diff": loop_diff,
        "s_re": sz.real.T.tolist(),
        "s_im": sz.imag.T.tolist(),
        "pseudo_sensitivity": pseudo.tolist(),
        "crossings": crossings.astype(int).tolist(),
        "sigma2_percent": sigma2.tolist(),
    }
    print("RESULT " + json.dumps(out))


if __name__ == "__main__":
    main()
