#!/usr/bin/python3
"""ref_fit.py: the SciPy reference of the fit benchmark.  scipy.optimize.
curve_fit (default method "lm", MINPACK with forward-difference Jacobian,
default tolerances) of friction b and production_decay q to the same 50
points and from the same start as bench_fit (the file it writes with
data=FILE), with the same model u(z) evaluated two ways:

  closed   the closed form u(z) = (C/m)(h z - z^2/2) + 4 z0 s (1 - exp(-z/(2 z0))),
           s = sqrt(q R0/m): only this law and this R(z) have one, so it is
           the user's best case, not a like-for-like comparison;
  numeric  u by numerical integration of gdot(z), as for any other law or
           R(z) (what the kit does): scipy.integrate.quad (default
           tolerances) on [0, z_1] and every [z_i, z_i+1], summed; on
           intervals this short quad's first 21-point Gauss-Kronrod pass
           is already exact to rounding, so the fit lands on the same b, q.

    ref_fit.py data=FILE [mode=closed|numeric] [min_time=S]

Prints one JSON object per row: seconds per fit (over enough repeated fits
to last min_time/6), the fitted b and q and the model evaluations.
"""
import json
import math
import sys
import time
import warnings

import numpy as np
from scipy.integrate import quad
from scipy.optimize import curve_fit

RHO, G, M = 350.0, 9.81, 200.0


def rows_of(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    for r in np.unique(d["row"]):
        yield int(r), d[d["row"] == r]


def main(argv):
    opt = dict(a.split("=", 1) for a in argv[1:])
    mode = opt.get("mode", "closed")
    min_time = float(opt.get("min_time", 1.0))
    for row, d in rows_of(opt["data"]):
        angle, h, z0, rm, u0 = (float(d[k][0]) for k in ("angle", "height", "depth", "mean_rke", "slip"))
        start = (float(d["b_start"][0]), float(d["q_start"][0]))
        z, u = np.asarray(d["z"]), np.asarray(d["u"])
        phi = math.radians(angle)
        R0 = rm * h / (z0 * -math.expm1(-h / z0))
        calls = [0]

        if mode == "closed":
            def model(zz, b, q):
                calls[0] += 1
                C = RHO * G * (math.sin(phi) - b * math.cos(phi))
                s = math.sqrt(q * R0 / M)
                return u0 + C / M * (h * zz - 0.5 * zz * zz) + 4 * z0 * s * -np.expm1(-zz / (2 * z0))
        else:
            edges = np.concatenate(([0.0], z))

            def model(zz, b, q):
                calls[0] += 1
                C = RHO * G * (math.sin(phi) - b * math.cos(phi))
                mq = M * q
                exp, sqrt = math.exp, math.sqrt

                def gdot(x):
                    return max(C * (h - x) + 2.0 * sqrt(mq * R0 * exp(-x / z0)), 0.0) / M
                steps = [quad(gdot, edges[i], edges[i + 1])[0]
                         for i in range(len(zz))]
                return u0 + np.cumsum(steps)

        def fit():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")   # covariance of an exact fit
                return curve_fit(model, z, u, p0=start)[0]

        popt = fit()
        one_calls = calls[0]
        t0 = time.process_time()
        reps = 0
        while True:
            fit()
            reps += 1
            t = time.process_time() - t0
            if t >= min_time / 6 or reps >= 1000:
                break
        print(json.dumps({"mode": "curve_fit", "model": mode, "row": row, "seconds": t / reps,
                          "repeats": reps, "b": popt[0], "q": popt[1],
                          "model_evaluations": one_calls}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
