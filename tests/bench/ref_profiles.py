#!/usr/bin/python3
"""ref_profiles.py: the Python references of the profile benchmark, written
as a user of NumPy or SciPy would write them (Debian's python3-numpy and
python3-scipy).  Same law, same sets, same 201 output heights as the kit.

    ref_profiles.py MODE sets=FILE out=FILE [limit=N] [refine=K]
                    [dump_u=FILE dump_k=K] [ref=FILE]

MODE
  numpy        a loop over the sets, vectorised over z: gdot on the uniform
               grid of 201 points (200 intervals), u by the cumulative
               trapezoid, U_m = trapz(u)/h.  refine=K evaluates on K times
               as many intervals and keeps every K-th point as the output.
  numpy_batch  the same trapezoid, vectorised over z *and* the sets (chunks
               of 1000 sets): not what the issue asks, shown for honesty.
  quad         scipy.integrate.quad (default tolerances) on every output
               interval, u as their running sum, and U_m = (1/h) int (h-z)
               gdot dz (u integrated by parts) by one more quad.
  ivp          scipy.integrate.solve_ivp (DOP853, rtol 1e-10, atol 1e-12)
               on (u, int u)' = (gdot, u), output at the 201 heights.
  refine       untimed: the smallest K for which the numpy trapezoid's U_m
               agrees with the reference (ref=FILE, one U_m a line, the
               closed form) to 1e-6 on every set.

Timed modes run the first `limit` sets (all by default) after a warm-up,
print one JSON line and write U_m (one a line) to `out`; dump_u writes the
u profiles of the first dump_k sets for bench.py's comparison with the kit.
"""
import json
import math
import sys
import time

import numpy as np

RHO, G, M = 350.0, 9.81, 200.0   # the paper's density, gravity, viscosity
POINTS = 201                     # output heights: 200 intervals, as the kit's default


def load_sets(path):
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def base_rke(mean, z0, h):
    """R0 from the mean R_m (eq. 51)."""
    return mean * h / (z0 * -math.expm1(-h / z0))


# ---- NumPy, vectorised over z ---------------------------------------------

def profile_numpy(angle, h, b, q, rm, z0, refine=1):
    phi = math.radians(angle)
    z = np.linspace(0.0, h, (POINTS - 1) * refine + 1)
    R = base_rke(rm, z0, h) * np.exp(-z / z0)
    D = RHO * G * (math.sin(phi) - b * math.cos(phi)) * (h - z)
    gdot = np.maximum(D + 2.0 * np.sqrt(M * q * R), 0.0) / M
    u = np.empty_like(z)
    u[0] = 0.0
    np.cumsum(0.5 * (gdot[1:] + gdot[:-1]) * np.diff(z), out=u[1:])
    um = np.trapz(u, z) / h
    return u[::refine], um


def run_numpy(sets, refine, keep):
    ums = np.empty(len(sets))
    kept = []
    for i, (angle, h, b, q, rm, z0) in enumerate(sets):
        u, ums[i] = profile_numpy(angle, h, b, q, rm, z0, refine)
        if i < keep:
            kept.append(u)
    return ums, kept


def run_numpy_batch(sets, keep):
    """Both axes at once: sets x heights arrays, in chunks."""
    ums = np.empty(len(sets))
    kept = []
    t = np.linspace(0.0, 1.0, POINTS)
    for s in range(0, len(sets), 1000):
        c = sets[s:s + 1000]
        angle, h, b, q, rm, z0 = (c[:, k:k + 1] for k in range(6))
        phi = np.radians(angle)
        z = h * t
        R0 = rm * h / (z0 * -np.expm1(-h / z0))
        D = RHO * G * (np.sin(phi) - b * np.cos(phi)) * (h - z)
        gdot = np.maximum(D + 2.0 * np.sqrt(M * q * R0 * np.exp(-z / z0)), 0.0) / M
        dz = h / (POINTS - 1)
        u = np.zeros_like(z)
        np.cumsum(0.5 * dz * (gdot[:, 1:] + gdot[:, :-1]), axis=1, out=u[:, 1:])
        ums[s:s + len(c)] = (0.5 * dz * (u[:, 1:] + u[:, :-1])).sum(axis=1) / h[:, 0]
        for k in range(len(c)):
            if s + k < keep:
                kept.append(u[k])
    return ums, kept


# ---- SciPy ----------------------------------------------------------------

def law(angle, h, b, q, rm, z0):
    """gdot(z) as a plain scalar function (math, not NumPy: faster per call)."""
    phi = math.radians(angle)
    C = RHO * G * (math.sin(phi) - b * math.cos(phi))
    R0 = base_rke(rm, z0, h)
    mq = M * q
    exp, sqrt = math.exp, math.sqrt

    def gdot(z):
        return max(C * (h - z) + 2.0 * sqrt(mq * R0 * exp(-z / z0)), 0.0) / M
    return gdot


def run_quad(sets, keep):
    from scipy.integrate import quad
    ums = np.empty(len(sets))
    kept = []
    for i, s in enumerate(sets):
        h = s[1]
        gdot = law(*s)
        z = np.linspace(0.0, h, POINTS)
        u = np.zeros(POINTS)
        for j in range(1, POINTS):
            u[j] = u[j - 1] + quad(gdot, z[j - 1], z[j])[0]
        ums[i] = quad(lambda x: (h - x) * gdot(x), 0.0, h, limit=200)[0] / h
        if i < keep:
            kept.append(u)
    return ums, kept


def run_ivp(sets, keep):
    from scipy.integrate import solve_ivp
    ums = np.empty(len(sets))
    kept = []
    for i, s in enumerate(sets):
        h = s[1]
        gdot = law(*s)
        z = np.linspace(0.0, h, POINTS)
        sol = solve_ivp(lambda x, y: (gdot(x), y[0]), (0.0, h), [0.0, 0.0], method="DOP853",
                        t_eval=z, rtol=1e-10, atol=1e-12)
        ums[i] = sol.y[1, -1] / h
        if i < keep:
            kept.append(sol.y[0].copy())
    return ums, kept


# ---- driver ---------------------------------------------------------------

def main(argv):
    mode = argv[1]
    opt = dict(a.split("=", 1) for a in argv[2:])
    sets = load_sets(opt["sets"])
    if "limit" in opt:
        sets = sets[:int(opt["limit"])]
    keep = int(opt.get("dump_k", 0))
    refine = int(opt.get("refine", 1))

    if mode == "refine":
        # Untimed.  The trapezoid's error falls like K^-2 and its ranking of
        # the sets hardly changes, so the search runs on the 200 worst sets
        # at K = 1 (doubling, then bisection) and the K found is verified,
        # and raised if need be, on every set.
        ref = np.loadtxt(opt["ref"])[:len(sets)]

        def worst(ss, rr, k):
            ums, _ = run_numpy(ss, k, 0)
            return np.abs(ums / rr - 1)
        e1 = worst(sets, ref, 1)
        pick = np.argsort(e1)[-200:]
        ws, wr = sets[pick], ref[pick]
        hi = 1
        while worst(ws, wr, hi).max() >= 1e-6 and hi < 4096:
            hi *= 2
        lo = max(1, hi // 2)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if worst(ws, wr, mid).max() < 1e-6:
                hi = mid
            else:
                lo = mid
        k = hi if worst(ws, wr, 1).max() >= 1e-6 else 1
        while True:
            err = worst(sets, ref, k).max()
            if err < 1e-6 or k >= 4096:
                break
            k += 1
        print(json.dumps({"mode": "refine", "refine": k, "points": (POINTS - 1) * k + 1,
                          "max_error": float(err), "max_error_at_1": float(e1.max())}), flush=True)
        return 0

    runs = {"numpy": lambda s, kp: run_numpy(s, refine, kp),
            "numpy_batch": run_numpy_batch, "quad": run_quad, "ivp": run_ivp}
    run = runs[mode]
    run(sets[:min(len(sets), 20 if mode in ("quad", "ivp") else 200)], 0)   # warm-up
    t0 = time.process_time()
    ums, _ = run(sets, 0)
    t = time.process_time() - t0
    np.savetxt(opt["out"], ums, fmt="%.17g")
    if keep:
        _, kept = run(sets[:keep], keep)
        np.savetxt(opt["dump_u"], np.array(kept), fmt="%.17g")
    import scipy
    print(json.dumps({"mode": mode, "refine": refine, "sets": len(sets), "seconds": t,
                      "points": POINTS, "numpy": np.__version__, "scipy": scipy.__version__}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
