#!/usr/bin/python3
"""bench.py: every benchmark of issue 7, side by side in one run, as a table.

    tests/bench/bench.py [--build DIR] [--sets N] [--scipy-sets N]
                         [--rounds R] [--seed S] [--only SECTIONS]
                         [--methods KEYS] [--threads N] [--markdown FILE]

Needs a build with the C benchmark programs (DIR/bench/, CMake option
AVA_BENCH=ON, see tests/bench/CMakeLists.txt), the host program
DIR/bin/avashear, and Debian's python3-numpy and python3-scipy (run by
/usr/bin/python3).  scripts/bench.sh does all of that and calls this.

Method.  Every figure is measured in R rounds; a round runs every method
once, in an order rotated from round to round, each in its own process
that times only its loop (after a warm-up) in CPU time of the process
(clock_gettime(CLOCK_PROCESS_CPUTIME_ID) in C, time.process_time() in
Python, os.clock() in Lua): every loop is single-threaded, so on an idle
machine this is the wall time, and on a shared one it leaves out the time
other processes held the core.  The parallel sweep row (threads = N,
--threads) is timed by a monotonic wall clock instead, and its speedup is
against the same sweep on one thread by the same clock in the same round:
on a shared machine it says how many cores the run got as much as what the
threads do.  A figure is the median over the rounds, its spread is
(max - min)/median over the rounds, and a ratio is the median of the
per-round ratios (both sides measured in the same round).  Every profile
method writes U_m for every set it ran, and its relative error against the
closed form (tests/c/fixture.h, bb_ref_mean) is stated next to its speed.
The Python references are checked against the kit (U_m and u(z) at the 201
heights, to 1e-6) before they are timed; the 201-point trapezoid cannot
pass and its error is stated instead.

This script uses the Python standard library only; NumPy and SciPy run in
the reference processes, which get the environment without
OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE (both unset together, in those
commands only).
"""
import argparse
import concurrent.futures
import json
import math
import os
import platform
import random
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PY = "/usr/bin/python3"                 # Debian's, with python3-numpy/scipy
RHO, G, M = 350.0, 9.81, 200.0          # the paper's constants (fixture.h)
POINTS = 201                            # output heights: 200 intervals


# ---- helpers ----------------------------------------------------------------

def run_json(cmd, env=None, check=True):
    """Runs cmd, returns the JSON objects it printed, one a line."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    if check and p.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s%s" % (" ".join(cmd), p.returncode, p.stdout, p.stderr))
    out = []
    for line in p.stdout.splitlines():
        line = line.strip()
        if line.startswith("{"):
            out.append(json.loads(line))
    return out


def py_env():
    env = dict(os.environ)
    env.pop("OPENBLAS_CORETYPE", None)
    env.pop("OPENBLAS_L2_SIZE", None)
    return env


def read_values(path):
    with open(path) as f:
        return [float(x) for x in f.read().split()]


def read_rows(path):
    with open(path) as f:
        return [[float(x) for x in line.split()] for line in f if line.strip()]


def median(xs):
    return statistics.median(xs)


def spread(xs):
    m = median(xs)
    return (max(xs) - min(xs)) / m if m else float("nan")


def rel_errors(got, want):
    e = sorted(abs(g / w - 1) if w else abs(g) for g, w in zip(got, want))
    return e[-1], e[len(e) // 2]


def fmt_e(x):
    return "%.1e" % x if x >= 1e-16 else "<1e-16"


def fmt_rate(x):
    return "{:,.0f}".format(x) if x >= 100 else "%.3g" % x


def fmt_time(s):
    if s < 1e-3:
        return "%.3g us" % (s * 1e6)
    if s < 1:
        return "%.3g ms" % (s * 1e3)
    return "%.3g s" % s


def fmt_pct(x):
    return "%.0f%%" % (100 * x) if x >= 0.01 else "%.1f%%" % (100 * x)


def table(headers, rows):
    """A Markdown table, columns padded so that it also reads as text."""
    w = [max(len(str(r[i])) for r in [headers] + rows) for i in range(len(headers))]
    line = lambda r: "| " + " | ".join(str(c).ljust(w[i]) for i, c in enumerate(r)) + " |"
    return "\n".join([line(headers), "|" + "|".join("-" * (x + 2) for x in w) + "|"] +
                     [line(r) for r in rows])


# ---- the parameter sets -------------------------------------------------------

def table1():
    rows = []
    with open(os.path.join(ROOT, "data", "vdls_table1.csv")) as f:
        head = None
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            if head is None:
                head = line.strip().split(",")
                continue
            d = dict(zip(head, line.strip().split(",")))
            rows.append({k: float(v) for k, v in d.items()})
    return rows


def make_sets(n, seed):
    """Table 1's six rows at 18 and 27 deg first (u0 = 0 for all), then random
    sets within Table 1's ranges: b, q, h uniform, R_m and z0 log-uniform,
    the angle uniform from atan(b) + 0.5 deg (fully sheared: the closed form
    holds) to 30 deg."""
    t1 = table1()
    sets = []
    for angle in (18.0, 27.0):
        for r in t1:
            sets.append((angle, r["height"], r["friction"], r["production_decay"],
                         1000 * r["mean_rke_kJ"], r["z0"]))
    lo = {k: min(r[k] for r in t1) for k in ("friction", "production_decay", "mean_rke_kJ", "z0", "height")}
    hi = {k: max(r[k] for r in t1) for k in lo}
    rnd = random.Random(seed)
    lu = lambda a, b: math.exp(rnd.uniform(math.log(a), math.log(b)))
    while len(sets) < n:
        b = rnd.uniform(lo["friction"], hi["friction"])
        q = rnd.uniform(lo["production_decay"], hi["production_decay"])
        rm = lu(1000 * lo["mean_rke_kJ"], 1000 * hi["mean_rke_kJ"])
        z0 = lu(lo["z0"], hi["z0"])
        h = rnd.uniform(lo["height"], hi["height"])
        angle = rnd.uniform(math.degrees(math.atan(b)) + 0.5, 30.0)
        sets.append((angle, h, b, q, rm, z0))
    return sets[:n], (lo, hi)


def closed_form_mean(angle, h, b, q, rm, z0):
    """bb_ref_mean of tests/c/fixture.h with u0 = 0."""
    phi = math.radians(angle)
    C = RHO * G * (math.sin(phi) - b * math.cos(phi))
    R0 = rm * h / (z0 * -math.expm1(-h / z0))
    s = math.sqrt(q * R0 / M)
    w = 2 * z0 / h
    return C * h * h / (3 * M) + 4 * z0 * s * (1 - w * -math.expm1(-h / (2 * z0)))


def closed_form_u(angle, h, b, q, rm, z0, z):
    phi = math.radians(angle)
    C = RHO * G * (math.sin(phi) - b * math.cos(phi))
    R0 = rm * h / (z0 * -math.expm1(-h / z0))
    s = math.sqrt(q * R0 / M)
    return C / M * (h * z - 0.5 * z * z) + 4 * z0 * s * -math.expm1(-z / (2 * z0))


def write_sets(path, sets):
    with open(path, "w") as f:
        f.write("angle,height,friction,production_decay,mean_rke,depth\n")
        for s in sets:
            f.write(",".join("%.17g" % v for v in s) + "\n")


# ---- machine --------------------------------------------------------------------

def machine(build):
    info = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        info["cpu"] = platform.processor()
    info["cores"] = os.cpu_count()
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
        info["memory"] = "%.0f GiB" % (kb / 2 ** 20)
    except (OSError, ValueError, IndexError):
        info["memory"] = "?"
    try:
        with open("/etc/os-release") as f:
            d = dict(l.rstrip("\n").split("=", 1) for l in f if "=" in l)
        info["os"] = d.get("PRETTY_NAME", "?").strip('"')
    except OSError:
        info["os"] = platform.platform()
    info["kernel"] = platform.release()
    cc = "?"
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith("CMAKE_C_COMPILER:"):
                    cc = line.split("=", 1)[1].strip()
                if line.startswith("CMAKE_BUILD_TYPE:"):
                    info["build_type"] = line.split("=", 1)[1].strip()
        v = subprocess.run([cc, "--version"], stdout=subprocess.PIPE, text=True).stdout.splitlines()
        info["compiler"] = v[0] if v else cc
    except (OSError, IndexError):
        info["compiler"] = cc
    try:
        info["commit"] = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"],
                                        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                        text=True).stdout.strip() or "?"
    except OSError:
        info["commit"] = "?"
    info["load"] = os.getloadavg()
    return info


# ---- 1. steady profiles -----------------------------------------------------

class Method:
    def __init__(self, key, label, cmd, nsets, env=None, out=None, kit=False, clock="cpu"):
        self.key, self.label, self.cmd, self.nsets = key, label, cmd, nsets
        self.env, self.out, self.kit, self.clock = env, out, kit, clock
        self.seconds = []       # per round, for the whole run (CPU, or wall for clock "wall")
        self.walls = []         # per round, wall time where the program reports it
        self.info = {}


def section_profiles(a, work, sets, refs, log):
    B = a.build
    sets_csv = os.path.join(work, "sets.csv")
    write_sets(sets_csv, sets)
    ns = min(a.scipy_sets, len(sets))
    bp = os.path.join(B, "bench", "bench_profiles")
    host = os.path.join(B, "bin", "avashear")
    lua = os.path.join(HERE, "bench_lua.lua")
    ref = os.path.join(HERE, "ref_profiles.py")
    env = py_env()
    o = lambda name: os.path.join(work, name + ".txt")
    refs_txt = os.path.join(work, "closed_form.txt")
    with open(refs_txt, "w") as f:
        f.write("".join("%.17g\n" % r for r in refs))

    # -- checks, before anything is timed --
    K = min(50, len(sets))
    log("checks: the kit against the closed form, the references against the kit")
    kit_u_path = os.path.join(work, "kit_u.txt")
    run_json([bp, "api", "sets=" + sets_csv, "out=" + o("check_kit"), "dump_u=" + kit_u_path,
              "dump_k=%d" % K])
    kit_um = read_values(o("check_kit"))
    kit_u = read_rows(kit_u_path)
    checks = []
    e_kit = rel_errors(kit_um, refs)[0]
    zs = [[s[1] * j / (POINTS - 1) for j in range(POINTS)] for s in sets[:K]]
    e_kit_u = max(max(abs(u - closed_form_u(*sets[i], z)) for u, z in zip(kit_u[i], zs[i])) /
                  max(abs(x) for x in kit_u[i]) for i in range(K))
    checks.append(("kit (C API) vs closed form", "U_m on all %d sets" % len(sets), e_kit,
                   "u(z) on %d sets" % K, e_kit_u, "yes" if e_kit <= 1e-9 and e_kit_u <= 1e-9 else "NO"))
    want = a.methods
    ok = {}
    refine = 0
    if want is None or "numpy_fine" in want:
        log("  refining the NumPy trapezoid until U_m is within 1e-6 everywhere")
        r = run_json([PY, ref, "refine", "sets=" + sets_csv, "ref=" + refs_txt], env=env)[-1]
        refine = r["refine"]
    for key, extra, must in (("numpy", ["refine=1"], False), ("numpy_fine", ["refine=%d" % refine], True),
                             ("quad", [], True), ("ivp", [], True)):
        if want is not None and key not in want and not (key == "numpy" and "numpy_batch" in want):
            continue
        mode = "numpy" if key.startswith("numpy") else key
        du = os.path.join(work, "check_%s_u.txt" % key)
        run_json([PY, ref, mode, "sets=" + sets_csv, "out=" + o("check_" + key), "limit=%d" % K,
                  "dump_u=" + du, "dump_k=%d" % K] + extra, env=env)
        um = read_values(o("check_" + key))
        uu = read_rows(du)
        eu = rel_errors(um, kit_um[:K])[0]
        eprof = max(max(abs(x - y) for x, y in zip(uu[i], kit_u[i])) / max(abs(y) for y in kit_u[i])
                    for i in range(K))
        passed = eu <= 1e-6 and eprof <= 1e-6
        ok[key] = passed or not must
        checks.append(("%s vs kit" % key, "U_m on %d sets" % K, eu, "u(z) on %d sets" % K, eprof,
                       ("yes" if passed else "NO") if must else "not required (error stated)"))

    # -- the methods --
    M_ = []
    M_.append(Method("api", "(a) C API: ava_solve loop, tolerance {tol:g} (default)",
                     [bp, "api", "sets=" + sets_csv, "out=" + o("api")], len(sets), out=o("api"), kit=True))
    M_.append(Method("api10", "(a) C API: ava_solve loop, tolerance 1e-10",
                     [bp, "api", "sets=" + sets_csv, "out=" + o("api10"), "tol=1e-10"], len(sets),
                     out=o("api10"), kit=True))
    M_.append(Method("api6", "(a) C API: ava_solve loop, tolerance 1e-6",
                     [bp, "api", "sets=" + sets_csv, "out=" + o("api6"), "tol=1e-6"], len(sets),
                     out=o("api6"), kit=True))
    M_.append(Method("lua", "(b) Lua: loop of ava.solve (host avashear, default tolerance)",
                     [host, lua, "solve", sets_csv, o("lua")], len(sets), out=o("lua"), kit=True))
    M_.append(Method("sweep", "(b) Lua: ava.sweep over the sets' index, run = ava.solve",
                     [host, lua, "sweep", sets_csv, o("sweep")], len(sets), out=o("sweep"), kit=True))
    M_.append(Method("problem", "(b) Lua: ava.sweep, problem = the options of ava.solve",
                     [host, lua, "problem", sets_csv, o("problem")], len(sets), out=o("problem"), kit=True))
    M_.append(Method("threads", "(b) Lua: ava.sweep, problem =, threads = %d (wall time)" % a.threads,
                     [host, lua, "threads", sets_csv, o("threads"), str(a.threads)], len(sets),
                     out=o("threads"), kit=True, clock="wall"))
    M_.append(Method("base", "(b) Lua: ava.sweep, base = the options of ava.solve, cases = the sets (varied in C), "
                     "results = U_m",
                     [host, lua, "base", sets_csv, o("base")], len(sets), out=o("base"), kit=True))
    M_.append(Method("base_all", "(b) Lua: ava.sweep, base =, cases =, every scalar result in the rows",
                     [host, lua, "base_all", sets_csv, o("base_all")], len(sets), out=o("base_all"), kit=True))
    M_.append(Method("base_threads", "(b) Lua: ava.sweep, base =, cases =, results = U_m, threads = %d (wall time)" % a.threads,
                     [host, lua, "base_threads", sets_csv, o("base_threads"), str(a.threads)], len(sets),
                     out=o("base_threads"), kit=True, clock="wall"))
    M_.append(Method("construct", "(b) Lua, diagnostic: building slope, law and R only, no solve",
                     [host, lua, "construct", sets_csv, o("construct")], len(sets)))
    M_.append(Method("prebuilt", "(b) Lua, diagnostic: ava.solve alone on prebuilt objects",
                     [host, lua, "prebuilt", sets_csv, o("prebuilt")], len(sets), out=o("prebuilt"), kit=True))
    M_.append(Method("numpy", "(c) NumPy: trapezoid on the 201 points",
                     [PY, ref, "numpy", "sets=" + sets_csv, "out=" + o("numpy")], len(sets), env=env,
                     out=o("numpy")))
    M_.append(Method("numpy_fine", "(c) NumPy: trapezoid refined %dx (%d points)" % (refine, 200 * refine + 1),
                     [PY, ref, "numpy", "sets=" + sets_csv, "out=" + o("numpy_fine"), "refine=%d" % refine],
                     len(sets), env=env, out=o("numpy_fine")))
    M_.append(Method("numpy_batch", "(c) NumPy: trapezoid, vectorised over sets too",
                     [PY, ref, "numpy_batch", "sets=" + sets_csv, "out=" + o("numpy_batch")], len(sets),
                     env=env, out=o("numpy_batch")))
    M_.append(Method("quad", "(d) SciPy: quad per output interval (first %d sets)" % ns,
                     [PY, ref, "quad", "sets=" + sets_csv, "out=" + o("quad"), "limit=%d" % ns], ns, env=env,
                     out=o("quad")))
    M_.append(Method("ivp", "(d) SciPy: solve_ivp DOP853 rtol 1e-10 (first %d sets)" % ns,
                     [PY, ref, "ivp", "sets=" + sets_csv, "out=" + o("ivp"), "limit=%d" % ns], ns, env=env,
                     out=o("ivp")))
    M_.append(Method("trap", "(e) minimal C loop: 1 exp + 1 sqrt per point, trapezoid",
                     [bp, "minimal", "sets=" + sets_csv, "out=" + o("trap"), "rule=trap"], len(sets),
                     out=o("trap")))
    M_.append(Method("lobatto2", "(e) minimal C loop: 5-point Lobatto per 2 intervals (2 evaluations/point)",
                     [bp, "minimal", "sets=" + sets_csv, "out=" + o("lobatto2"), "rule=lobatto2"], len(sets),
                     out=o("lobatto2")))
    M_.append(Method("lobatto", "(e) minimal C loop: 5-point Lobatto per interval (4 evaluations/point)",
                     [bp, "minimal", "sets=" + sets_csv, "out=" + o("lobatto"), "rule=lobatto"], len(sets),
                     out=o("lobatto")))
    by = {m.key: m for m in M_}
    timed = [m for m in M_ if ok.get(m.key.replace("_batch", ""), True) or m.key == "numpy_batch"]
    if want is not None:
        timed = [m for m in timed if m.key in want or m.key == "api"]
    for k in ("numpy_fine", "quad", "ivp"):
        if not ok.get(k, True):
            log("  CHECK FAILED for %s: not timed" % k)

    for r in range(a.rounds):
        order = timed[r % len(timed):] + timed[:r % len(timed)]
        log("profiles: round %d of %d" % (r + 1, a.rounds))
        for m in order:
            res = run_json(m.cmd, env=m.env)[-1]
            m.seconds.append(res["wall"] if m.clock == "wall" else res["seconds"])
            m.walls.append(res.get("wall", res["seconds"]))
            m.info = res

    # -- errors against the closed form --
    thin = [i for i, s in enumerate(sets[:12]) if abs(s[5] - 0.034) < 1e-12]
    for m in timed:
        if not m.out:
            continue
        um = read_values(m.out)
        m.err_max, m.err_med = rel_errors(um, refs[:len(um)])
        m.err_thin = max(abs(um[i] / refs[i] - 1) for i in thin if i < len(um))

    api = by["api"]
    api_best = min(s / api.nsets for s in api.seconds)
    rows = []
    for m in timed:
        per = [s / m.nsets for s in m.seconds]
        ratio = [ (s / m.nsets) / (t / api.nsets) for s, t in zip(m.seconds, api.seconds)]
        m.per, m.ratio = per, ratio
        # the least disturbed round of each side: on a shared machine the
        # best estimate of what the code costs (the median, of what it
        # cost here)
        m.best_ratio = min(per) / api_best
        rows.append([m.label.format(tol=m.info.get("tolerance", float("nan"))), fmt_rate(1 / median(per)), fmt_time(median(per)), fmt_pct(spread(per)),
                     "%.3g" % median(ratio), fmt_pct(spread(ratio)), fmt_time(min(per)), "%.3g" % m.best_ratio,
                     (fmt_e(m.err_max) + " (" + fmt_e(m.err_med) + ")") if m.out else "-",
                     fmt_e(m.err_thin) if m.out else "-"])
    text = table(["method", "profiles/s", "per profile", "spread", "time / C API", "spread",
                  "best round", "best / best C API", "U_m error max (median)", "U_m error 8448"], rows)
    if "threads" in by and by["threads"].seconds and "problem" in by and by["problem"].walls:
        # the parallel row against the same sweep on one thread, wall times of the same round
        sp = [p / t for p, t in zip(by["problem"].walls, by["threads"].seconds)]
        by["threads"].speedup = sp
        text += ("\n\nParallel sweep: threads = %d against threads = 1 (both the problem form, wall time "
                 "of the same round): speedup %.2fx (spread %s, %d online processors, load average "
                 "%.2f at the end); the CPU time of all threads was %.2f times the wall time in the "
                 "last round." % (a.threads, median(sp), fmt_pct(spread(sp)), os.cpu_count() or 0,
                                  os.getloadavg()[0], by["threads"].info["seconds"] / by["threads"].info["wall"]))
    if "base_threads" in by and by["base_threads"].seconds and "base" in by and by["base"].walls:
        sp = [p / t for p, t in zip(by["base"].walls, by["base_threads"].seconds)]
        by["base_threads"].speedup = sp
        text += ("\n\nParallel base sweep: threads = %d against threads = 1 (both the base form, wall "
                 "time of the same round): speedup %.2fx (spread %s); the CPU time of all threads was "
                 "%.2f times the wall time in the last round." %
                 (a.threads, median(sp), fmt_pct(spread(sp)),
                  by["base_threads"].info["seconds"] / by["base_threads"].info["wall"]))
    api_info = api.info
    notes = ("Kit work per point (evaluations of the law, accepted panels per output interval): "
             + "; ".join("tolerance %g: %.2f, %.2f" % (by[k].info["tolerance"], by[k].info["evaluations_per_point"],
                                                       by[k].info["panels_per_interval"])
                         for k in ("api", "api10", "api6") if by[k].info) + ".")
    ctext = table(["check", "what", "max rel. difference", "what", "max rel. difference", "passed"],
                  [[c[0], c[1], fmt_e(c[2]), c[3], fmt_e(c[4]), c[5]] for c in checks])
    return {"text": text, "checks": ctext, "notes": notes, "by": by, "refine": refine, "ns": ns}


# ---- 2. fit -------------------------------------------------------------------

def section_fit(a, work, log):
    bf = os.path.join(a.build, "bench", "bench_fit")
    ref = os.path.join(HERE, "ref_fit.py")
    data = os.path.join(work, "fitdata.csv")
    env = py_env()
    log("fit: checks")
    kit = run_json([bf, "data=" + data, "min_time=0.01"])
    checks = []
    for model in ("closed", "numeric"):
        sp = run_json([PY, ref, "data=" + data, "mode=" + model, "min_time=0.01"], env=env)
        d = max(max(abs(s["b"] / k["b"] - 1), abs(s["q"] / k["q"] - 1)) for s, k in zip(sp, kit))
        checks.append((model, d))
    e_kit = max(max(abs(k["b"] / k["b_true"] - 1), abs(k["q"] / k["q_true"] - 1)) for k in kit)
    times = {"kit": [], "closed": [], "numeric": []}
    info = {}
    for r in range(a.rounds):
        log("fit: round %d of %d" % (r + 1, a.rounds))
        jobs = [("kit", [bf, "min_time=%g" % a.fit_time], None),
                ("closed", [PY, ref, "data=" + data, "mode=closed", "min_time=%g" % a.fit_time], env),
                ("numeric", [PY, ref, "data=" + data, "mode=numeric", "min_time=%g" % a.fit_time], env)]
        jobs = jobs[r % 3:] + jobs[:r % 3]
        for key, cmd, e in jobs:
            res = run_json(cmd, env=e)
            times[key].append(sum(x["seconds"] for x in res) / len(res))
            info[key] = res
    solves = sum(x["solves"] for x in info["kit"]) / len(info["kit"])
    iters = sum(x["iterations"] for x in info["kit"]) / len(info["kit"])
    mev = {k: sum(x["model_evaluations"] for x in info[k]) / len(info[k]) for k in ("closed", "numeric")}
    rows = []
    errs = {"kit": e_kit}
    for key, label in (("kit", "ava_fit (GSL LM, Jacobian from sensitivities), the kit's solver as model"),
                       ("numeric", "curve_fit, model integrated by quad (like for like)"),
                       ("closed", "curve_fit, closed-form model (only this law has one)")):
        t = times[key]
        ratio = [x / k for x, k in zip(t, times["kit"])]
        work_ = ("%.1f solves, %.1f iterations" % (solves, iters) if key == "kit"
                 else "%.0f model evaluations" % mev[key])
        diff = fmt_e(e_kit) + " vs truth" if key == "kit" else fmt_e(dict(checks)[key]) + " vs kit"
        rows.append([label, fmt_time(median(t)), fmt_pct(spread(t)), "%.3g" % median(ratio),
                     fmt_pct(spread(ratio)), work_, diff])
    text = table(["method (mean over Table 1's 6 rows, 50 points, 18 deg)", "per fit", "spread",
                  "time / ava_fit", "spread", "work per fit", "b, q rel. difference"], rows)
    return {"text": text, "times": times, "checks": checks}


# ---- 3. column ------------------------------------------------------------------

def section_column(a, work, log):
    bc = os.path.join(a.build, "bench", "bench_column")
    cells = [100, 200, 1000, 3000, 10000]
    durations = [1, 10, 100]
    log("column: the requested flow (Buser-Bartelt, alpha 0.3, beta 0.7)")
    first = run_json([bc, "flow=bb", "cells=200", "duration=10"])[-1]
    flows = ["bb", "bb_b0", "cv"]      # the requested flow and two that isolate its parts
    failure = None if first["status"] == 0 else first
    names = {"bb": "Buser-Bartelt b = 0.2554, alpha 0.3, beta 0.7, k_R 0.01",
             "bb_b0": "the same with b = 0 (R produced, decaying, diffusing, thinning)",
             "cv": "the same law without R (alpha = beta = 0): Coulomb-viscous yield"}
    # Converged references: 500 cells at tolerance 1e-8 (and 1e-7 at 10 s, to
    # show how far the reference itself is from its limit); not timed, so
    # they run two at a time.
    jobs = [(f, d, tol) for f in flows for d in durations for tol in (("1e-8", "1e-7") if d == 10 else ("1e-8",))]
    log("column: %d reference runs (500 cells, tolerance 1e-8)" % len(jobs))
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, min(2, os.cpu_count() or 1))) as ex:
        got = dict(zip(jobs, ex.map(lambda j: run_json([bc, "flow=" + j[0], "cells=500", "duration=%g" % j[1],
                                                           "tol=" + j[2]])[-1], jobs)))
    refs = {}
    for f in flows:
        for d in durations:
            r8, r7 = got[f, d, "1e-8"], got.get((f, d, "1e-7"))
            if r8["status"] == 0:
                unc = abs(r7["mean_velocity"] / r8["mean_velocity"] - 1) if r7 and r7["status"] == 0 else float("nan")
                refs[f, d] = (r8["mean_velocity"], "1e-8", unc)
            else:
                refs[f, d] = (float("nan"), "failed: " + r8.get("message", "?"), float("nan"))
    # The rows; a run that takes more than 5 s is not repeated.
    todo = [(f, c, 10) for f in flows for c in cells] + [(f, 200, d) for f in flows for d in durations if d != 10]
    res = {}
    for r in range(a.rounds):
        log("column: round %d of %d" % (r + 1, a.rounds))
        for key in todo:
            if r > 0 and (res[key][0]["status"] != 0 or res[key][0]["seconds"][0] > 5):
                continue
            f, c, d = key
            res.setdefault(key, []).append(run_json([bc, "flow=" + f, "cells=%d" % c, "duration=%g" % d])[-1])
    rows = []
    for f in flows:
        keys = [(f, c, 10) for c in cells] + [(f, 200, 1), (f, 200, 100)]
        keys.sort(key=lambda k: (k[2] != 10, k[2], k[1]))
        for key in keys:
            runs = res.get(key, [])
            bad = [x for x in runs if x["status"] != 0]
            once = len(runs) == 1 and a.rounds > 1
            if bad or not runs:
                rows.append([f, key[1], "%g s" % key[2], "FAILED (status %s): %s" % (
                    bad[0]["status"], bad[0]["message"] or "(no message)") if bad else "no run"]
                            + [""] * 6)
                continue
            t = [x["seconds"][0] for x in runs]
            x = runs[-1]
            ref_u = refs[f, key[2]][0]
            steps = x["steps"] + x["rejected"]
            rows.append([f, key[1], "%g s" % key[2], fmt_time(median(t)), "1 run" if once else fmt_pct(spread(t)),
                         "%.4g" % (key[2] / median(t)), "%d (+%d rejected)" % (x["steps"], x["rejected"]),
                         "%.3g" % (x["newton_iterations"] / steps),
                         "%.3g" % (median(t) / (steps * key[1]) * 1e9),
                         fmt_e(abs(x["mean_velocity"] / ref_u - 1)) if ref_u == ref_u else "no reference"])
    text = table(["flow", "cells", "duration", "time", "spread", "simulated s per s", "steps",
                  "Newton its / step", "ns per cell-step", "U_m(end) error"], rows)
    legend = "\n".join("- `%s`: %s" % (f, names[f]) for f in flows)
    refnote = "; ".join("%s %g s: U_m = %.8g m/s at tolerance %s%s" %
                        (f, d, refs[f, d][0], refs[f, d][1],
                         " (1e-7 differs by %s)" % fmt_e(refs[f, d][2]) if refs[f, d][2] == refs[f, d][2] else "")
                        for f in flows for d in durations)
    return {"text": text, "failure": failure, "legend": legend, "refnote": refnote}


# ---- 4. scaling -----------------------------------------------------------------

def section_scaling(a, log):
    bp = os.path.join(a.build, "bench", "bench_profiles")
    res = {}
    for r in range(a.rounds):
        log("scaling: round %d of %d" % (r + 1, a.rounds))
        for line in run_json([bp, "scaling", "min_time=%g" % a.scaling_time]):
            res.setdefault(line["points"], []).append(line)
    rows = []
    base = None
    for n in sorted(res):
        t = [x["seconds"] for x in res[n]]
        per = median(t) / n
        if base is None and n >= 1000:
            base = per
        x = res[n][-1]
        rows.append([n, fmt_time(median(t)), fmt_pct(spread(t)), "%.1f" % (per * 1e9),
                     "%.2f" % x["evaluations_per_point"], "%.3f" % x["panels_per_interval"],
                     fmt_e(x["error"])])
    for row, n in zip(rows, sorted(res)):
        row.insert(4, "%.2f" % ((median([x["seconds"] for x in res[n]]) / n) / base))
    text = table(["points", "per solve", "spread", "ns per point", "vs 10^3 points", "evaluations / point",
                  "panels / interval", "U_m error"], rows)
    return {"text": text, "res": res, "tolerance": res[min(res)][-1]["tolerance"]}


# ---- main -----------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build-bench"))
    ap.add_argument("--sets", type=int, default=10000)
    ap.add_argument("--scipy-sets", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=20261214)
    ap.add_argument("--fit-time", type=float, default=0.6)
    ap.add_argument("--scaling-time", type=float, default=0.5)
    ap.add_argument("--only", default="profiles,fit,column,scaling")
    ap.add_argument("--methods", help="profiles: only these rows (comma-separated keys: api, api10, api6, "
                    "lua, sweep, problem, threads, base, base_all, base_threads, construct, prebuilt, numpy, numpy_fine, numpy_batch, quad, "
                    "ivp, trap, lobatto2, lobatto; api is always run)")
    ap.add_argument("--threads", type=int, default=2, help="threads of the parallel sweep row (default 2)")
    ap.add_argument("--markdown", help="also write the report to this file")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    a.build = os.path.abspath(a.build)
    a.methods = set(a.methods.split(",")) if a.methods else None
    only = set(a.only.split(","))
    work = os.path.join(a.build, "bench-work")
    os.makedirs(work, exist_ok=True)
    t_start = time.time()
    log = (lambda s: None) if a.quiet else (lambda s: print("bench: " + s, file=sys.stderr, flush=True))

    mach = machine(a.build)
    sets, (lo, hi) = make_sets(a.sets, a.seed)
    refs = [closed_form_mean(*s) for s in sets]
    out = []
    out.append("# avashear benchmarks\n")
    out.append("Machine: %s, %d cores, %s, %s (kernel %s); %s, CMake build type %s; avashear %s; "
               "load average %.2f %.2f %.2f at the start." %
               (mach["cpu"], mach["cores"], mach["memory"], mach["os"], mach["kernel"], mach["compiler"],
                mach.get("build_type", "?"), mach["commit"], *mach["load"]))
    out.append("Method: %d rounds, every method once per round in rotated order, each timing its own loop "
               "after a warm-up; figures are medians over the rounds, spread = (max - min)/median, ratios "
               "are medians of per-round ratios." % a.rounds)
    targets = []

    if "profiles" in only:
        P = section_profiles(a, work, sets, refs, log)
        by = P["by"]
        out.append("\n## 1. Steady profiles\n")
        out.append("Buser-Bartelt law (n = 1, a = 0, m = 200 Pa s), R = R0 exp(-z/z0) given by R_m, u0 = 0, "
                   "rho = 350 kg/m^3, g = 9.81 m/s^2; points = 201 (200 intervals) at uniform heights. "
                   "%d parameter sets: Table 1's six rows at 18 and 27 deg, then random sets with b in "
                   "[%.4g, %.4g], q in [%.4g, %.4g] 1/s, h in [%.3g, %.3g] m (uniform), R_m in [%g, %g] "
                   "J/m^3, z0 in [%.3g, %.3g] m (log-uniform), angle from atan(b) + 0.5 deg to 30 deg "
                   "(fully sheared, so the closed form holds; seed %d). Errors are relative errors of U_m "
                   "against the closed form (tests/c/fixture.h, bb_ref_mean): max (median) over the sets "
                   "the method ran, and at Table 1's thinnest layer (8448: z0 = 0.034 m in h = 3.3 m, "
                   "at 18 and 27 deg). SciPy rows run the first %d sets (they include Table 1's rows)." %
                   (len(sets), lo["friction"], hi["friction"], lo["production_decay"], hi["production_decay"],
                    lo["height"], hi["height"], 1000 * lo["mean_rke_kJ"], 1000 * hi["mean_rke_kJ"],
                    lo["z0"], hi["z0"], a.seed, P["ns"]))
        out.append("\nChecks before timing (the references must agree with the kit to 1e-6):\n")
        out.append(P["checks"])
        out.append("")
        out.append(P["text"])
        out.append("\n" + P["notes"])
        api = by["api"]

        def ratio(k, inv=False):
            # per round: t_k / t_api, or t_api / t_k with inv
            m = by[k]
            r = [1 / x for x in m.ratio] if inv else m.ratio
            return median(r), spread(r)
        # Judged on the best rounds (see docs/benchmarks.md, "Noise"); the
        # median of the per-round ratios is shown beside them.
        for k, name, want in (("sweep", "ava.sweep (run = ava.solve) reaches >= 80% of the C API's throughput", 0.8),
                              ("problem", "ava.sweep (problem =) reaches >= 80% of the C API's throughput", 0.8),
                              ("base", "ava.sweep (base =, varied in C, rows of U_m) reaches >= 80% of the C API's throughput", 0.8),
                              ("base_all", "ava.sweep (base =, rows of every result) reaches >= 80% of the C API's throughput", 0.8),
                              ("lua", "a Lua loop of ava.solve reaches >= 80% of the C API's throughput", 0.8)):
            if k in by and by[k].seconds:
                r, s = ratio(k, True)
                b = 1 / by[k].best_ratio
                targets.append((name, "best rounds %.0f%%; median %.0f%% (spread %s)"
                                % (100 * b, 100 * r, fmt_pct(s)), b >= want))
        if "threads" in by and getattr(by["threads"], "speedup", None):
            sp = by["threads"].speedup
            targets.append(("parallel sweep, threads = %d: speedup against threads = 1 (no target)" % a.threads,
                            "%.2fx (spread %s)" % (median(sp), fmt_pct(spread(sp))), True))
        if "base_threads" in by and getattr(by["base_threads"], "speedup", None):
            sp = by["base_threads"].speedup
            targets.append(("parallel base sweep, threads = %d: speedup against threads = 1 (no target)" % a.threads,
                            "%.2fx (spread %s)" % (median(sp), fmt_pct(spread(sp))), True))
        for k, name in (("trap", "C API within 3x of the minimal loop (trapezoid, the literal limit)"),
                        ("lobatto2", "C API within 3x of the minimal loop (paired Lobatto: the kit's rule and accuracy)")):
            if k in by and by[k].seconds:
                r, s = ratio(k, True)
                targets.append((name, "%.3gx (spread %s)" % (r, fmt_pct(s)), r <= 3))
        for k, name, want in (("numpy", "kit >= 20x faster than NumPy (201-point trapezoid)", 20),
                              ("numpy_fine", "kit >= 20x faster than NumPy refined to 1e-6", 20),
                              ("quad", "kit >= 100x faster than SciPy quad", 100),
                              ("ivp", "kit >= 100x faster than SciPy solve_ivp", 100)):
            if k in by and by[k].seconds:
                r, s = ratio(k)
                targets.append((name, "%.3gx (spread %s)" % (r, fmt_pct(s)), r >= want))

    if "fit" in only:
        F = section_fit(a, work, log)
        out.append("\n## 2. Fit of b and q to 50 points\n")
        out.append("Synthetic exact data from the closed form (tests/c/test_fit.c's setup: Table 1's rows at "
                   "18 deg, z_i = h (i + 1/2)/50, start b = 0.8 b + 0.02, q = 1.3 q). The like-for-like "
                   "reference integrates the model numerically, as the kit does for every law; the "
                   "closed-form one exists only for this law and R(z).\n")
        out.append(F["text"])
        t = F["times"]
        for k, name in (("numeric", "fit >= 10x faster than curve_fit (numerical model)"),
                        ("closed", "fit >= 10x faster than curve_fit (closed-form model)")):
            r = [x / y for x, y in zip(t[k], t["kit"])]
            targets.append((name, "%.3gx (spread %s)" % (median(r), fmt_pct(spread(r))), median(r) >= 10))

    if "column" in only:
        C = section_column(a, work, log)
        out.append("\n## 3. Column (ava_column_run_solve)\n")
        out.append("27 deg, h = 2.4 m, m = 200 Pa s, from rest with R = 0, no slip, insulated, tolerance "
                   "1e-4 (default), samples every 0.1 s. U_m(end) error against a converged reference "
                   "(500 cells, tolerance 1e-8; see the last line). A run that takes more than 5 s is "
                   "timed once.")
        if C["failure"]:
            out.append("\nThe requested flow (Buser-Bartelt b = 0.2554 with alpha = 0.3, beta = 0.7) FAILS: "
                       "status %d, \"%s\" (after %.2f s) at 200 cells, 10 s." % (C["failure"]["status"], C["failure"]["message"],
                                      C["failure"]["seconds"][0]))
        out.append("\n" + C["legend"] + "\n")
        out.append(C["text"])
        out.append("\nReferences: " + C["refnote"] + ".")

    if "scaling" in only:
        S = section_scaling(a, log)
        out.append("\n## 4. Cost of ava_solve against the number of points\n")
        out.append("Table 1's thinnest layer (8448: z0 = 0.034 m, h = 3.3 m, b = 0.3148, q = 0.8424 1/s, "
                   "R_m = 150 J/m^3) at 27 deg, default tolerance (%g).\n" % S["tolerance"])
        out.append(S["text"])

    if targets:
        out.append("\n## Targets (issue 7)\n")
        out.append(table(["target", "measured", "met"],
                         [[n, v, "yes" if ok else "NO"] for n, v, ok in targets]))
    out.append("\nTotal benchmark time %.0f s; load average %.2f %.2f %.2f at the end." %
               ((time.time() - t_start,) + os.getloadavg()))
    text = "\n".join(out) + "\n"
    print(text)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
