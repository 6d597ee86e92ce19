-- front_to_tail_dynamic.lua: the front profile of avalanche 816 left to
-- itself, with random kinetic energy produced by shear and destroyed by
-- collisions (the time-dependent column, beyond the paper's steady fits).
--
-- Question.  Behind the front the paper sees R_m and z0/h decay
-- exponentially (Fig. 7; Fig. 9: z0/h = 0.52 exp(-0.05 t)) and profiles go
-- from sheared to plug-like; it concludes that 1/beta, the lifetime of the
-- random energy, is much smaller than 50 s.  If the front profile of 816
-- evolves under production alpha S gdot and decay beta R alone (eq. 26),
-- how do R_m, z0/h and the profile shape evolve, and which alpha and beta
-- make R_m decay as fast as Table 1 says it does?
--
-- Assumptions.  The row of 816 at t = 2.1-5.4 s (h = 3.5 m, z0 = 1.5 m,
-- R_m = 7.74 kJ/m^3, b = 0.1607, q = beta/(1 - alpha) = 0.7708/s), the
-- paper's law S = b N + m gdot - 2 sqrt(m q R) with m = 200 Pa s,
-- rho = 350 kg/m^3, u(0) = 0, policy clip.  The slope angle is the one
-- whose steady profile has the table's U_m = 30.9 m/s (ava.calibrate_angle);
-- the depth and the angle stay fixed, b stays fixed (eq. 52 is not applied),
-- R does not diffuse, and t = 0 of the run is the middle of the row's
-- interval, 3.75 s behind the front.  alpha and beta keep beta/(1 - alpha)
-- = q, so the law's thinning and the column's R agree; beta is scanned and
-- then found by a root find (on ln alpha) so that the least-squares decay
-- rate of ln R_m over the table's span of 816 (3.75 to 41.45 s behind the
-- front, 37.7 s of run) equals the table's: fitted to the three rows of
-- 816, and to all six rows as in Fig. 7.  max_step = 0.02 s keeps beta dt
-- small (backward Euler in R: rate error about beta^2 dt/2, under 1%); the
-- engine's step control also holds (beta dt)^2/2 to its tolerance.
--
-- What to look at.  The scan: with q fixed, R_m grows for beta below
-- about 0.65/s (alpha above 0.16) and decays at the observed rate only
-- when alpha is a few per mille: at 30 m/s the shear work is so large that
-- any sizeable alpha keeps R up.  Then 1/beta = 1/q = 1.3 s, much smaller
-- than 50 s, as the paper says.  But the decay is not exponential: R_m
-- falls at about rate beta to the local balance alpha S gdot/beta and
-- stays there (7740 -> 490 J/m^3 in 5 s, then 110 J/m^3 where Table 1 has
-- 1200), so the fitted rate averages a fast fall and a plateau.  z0/h
-- hardly moves (0.43 -> 0.36, where Fig. 9 falls to 0.06): without
-- diffusion R takes the shape of the shear work, which stays spread over
-- the depth.  The profile relaxes to the Newtonian-like shape (u(h)/U_m ->
-- 1.5, a quarter of the gain in the upper half), not to a plug, and U_m
-- falls only to about 12 m/s, towards the 9.3 m/s of the same law without
-- R, because tan(phi) > b.  The observed front-to-tail change needs the
-- avalanche to slow down (b rising as R falls, eq. 52, or a flatter
-- run-out), not production and decay on a fixed slope.  The energy
-- residual of eq. 19 is first order in the time step (backward Euler's
-- numerical dissipation) and does not depend on the cells.  Plots:
-- out/front_to_tail_dynamic_u.png (u and R against z) and
-- out/front_to_tail_dynamic_shape.png (u/U_m and R/R_m against z/h); the
-- time series in out/front_to_tail_dynamic.csv.
--
-- Run:  avashear scenarios/front_to_tail_dynamic.lua [out=DIR]
--       [plot=yes|no|text] [cells=N] [duration=S] [data=CSV]

local ava = require "avashear"
local csv = require "avashear.csv"

local format = string.format
local exp, log = math.exp, math.log

local here = debug and debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local root = here:match("^(.*/)scenarios/$")
             or (here == "scenarios/" and "") or (here .. "../")
local options = { out = "out", plot = "yes", cells = 100, duration = 60,
                  data = root .. "data/vdls_table1.csv" }
options = ava.scenario.options("front_to_tail_dynamic", options, ...)

local VISCOSITY, DENSITY, GRAVITY = 200, 350, 9.81
local MAX_STEP = 0.02                 -- [s], see the note on step control
local Z0_RATIO, Z0_RATE = 0.52, 0.05  -- Fig. 9: z0/h = 0.52 exp(-0.05 t)

---------------------------------------------------------------------------
-- Table 1: the front row of 816 and the decay of R_m behind the front.

local table1 = assert(csv.read(options.data, {
  numbers = { "t_start", "t_end", "mean_velocity", "height", "z0",
              "mean_rke_kJ", "friction", "production_decay", "slip" } }))

-- Least squares on logs: ln y = a - rate t; returns rate, a, r^2.
local function log_fit(t, y)
  local n, mt, my = 0, 0, 0
  local xs, ys = {}, {}
  for i = 1, #t do
    if y[i] > 0 and y[i] < math.huge then
      n = n + 1
      xs[n], ys[n] = t[i], log(y[i])
      mt, my = mt + t[i], my + ys[n]
    end
  end
  mt, my = mt / n, my / n
  local sxx, sxy, syy = 0, 0, 0
  for i = 1, n do
    sxx = sxx + (xs[i] - mt) ^ 2
    sxy = sxy + (xs[i] - mt) * (ys[i] - my)
    syy = syy + (ys[i] - my) ^ 2
  end
  local slope = sxy / sxx
  return -slope, my - slope * mt, syy > 0 and sxy * sxy / (sxx * syy) or 1
end

local front, times816, rke816, times_all, rke_all = nil, {}, {}, {}, {}
for _, row in ipairs(table1) do
  local t = 0.5 * (row.t_start + row.t_end)
  times_all[#times_all + 1], rke_all[#rke_all + 1] = t, row.mean_rke_kJ * 1000
  if tostring(row.avalanche) == "816" then
    times816[#times816 + 1], rke816[#rke816 + 1] = t, row.mean_rke_kJ * 1000
    if row.t_start == 2.1 then front = row end
  end
end
assert(front, "no row 816 at t = 2.1 s in " .. options.data)
local T0 = 0.5 * (front.t_start + front.t_end)       -- 3.75 s behind the front
local window = times816[#times816] - T0               -- the table's span [s]

local decay = {}
do
  local rate, a, r2 = log_fit(times816, rke816)
  decay.avalanche_816 = { rate = rate, time = 1 / rate, r_squared = r2,
                          points = #times816, base = exp(a) }
  rate, a, r2 = log_fit(times_all, rke_all)
  decay.all_rows = { rate = rate, time = 1 / rate, r_squared = r2,
                     points = #times_all, base = exp(a) }
end

local height, q = front.height, front.production_decay
print("Front to tail, dynamically: the front of avalanche 816 under production "
      .. "and decay of R")
print(format("front: h = %g m, z0 = %g m (z0/h = %.3f), R_m = %g J/m^3, b = %g, "
             .. "q = %g 1/s, U_m = %g m/s", height, front.z0,
             front.z0 / height, front.mean_rke_kJ * 1000, front.friction, q,
             front.mean_velocity))
print(format("Table 1, ln R_m against t: avalanche 816 (%d rows) rate %.4f 1/s "
             .. "(decay time %.2f s, r^2 = %.3f); all rows (%d, Fig. 7) rate %.4f "
             .. "1/s (%.2f s, r^2 = %.3f); Fig. 9: z0/h rate %.3f 1/s",
             decay.avalanche_816.points, decay.avalanche_816.rate,
             decay.avalanche_816.time, decay.avalanche_816.r_squared,
             decay.all_rows.points, decay.all_rows.rate, decay.all_rows.time,
             decay.all_rows.r_squared, Z0_RATE))

---------------------------------------------------------------------------
-- The front profile, at the angle calibrated to its U_m.

local law = ava.buser_bartelt{ friction = front.friction, viscosity = VISCOSITY,
                               production_decay = q }
local front_rke = ava.rke.exponential{ mean = front.mean_rke_kJ * 1000,
                                       depth = front.z0 }
local angle, profile = assert(ava.calibrate_angle{
  slope = ava.slope{ angle = 18, height = height, density = DENSITY,
                     gravity = GRAVITY },
  rheology = law, rke = front_rke, mean_velocity = front.mean_velocity,
  policy = "clip" })
local slope = profile.problem.slope
local without_rke = assert(ava.solve{ slope = slope, rheology = law, policy = "clip" })
print(format("calibrated angle %.4f deg (tan = %.4f > b = %g); steady U_m = %.4f "
             .. "m/s, u(h) = %.3f m/s; without R the same law has U_m = %.3f m/s",
             angle, math.tan(math.rad(angle)), front.friction,
             profile.mean_velocity, profile.surface_velocity,
             without_rke.mean_velocity))
print(format("run: %d cells, %g s, samples every 1 s, max_step %g s, no diffusion",
             options.cells, options.duration, MAX_STEP))
print()

---------------------------------------------------------------------------
-- Runs.  alpha given, beta = q (1 - alpha) follows from the law.

local function simulate(alpha, extra)
  local o = { slope = slope, rheology = law, alpha = alpha,
              duration = options.duration, output_every = 1,
              cells = options.cells, max_step = MAX_STEP, policy = "clip",
              initial = { u = profile, rke = front_rke } }
  for k, v in pairs(extra or {}) do o[k] = v end
  return ava.column(o)
end

local function z0_over_h(run)
  local r = {}
  for k = 1, run.samples do r[k] = run.penetration_depth[k] / height end
  return r
end

-- Decay rates over the table's span (t <= window) of the run.
local function rates(run)
  local t, R, Z, zh = {}, {}, {}, z0_over_h(run)
  for k = 1, run.samples do
    if run.time[k] <= window + 1e-9 then
      t[#t + 1], R[#R + 1], Z[#Z + 1] = run.time[k], run.mean_rke[k], zh[k]
    end
  end
  return (log_fit(t, R)), (log_fit(t, Z))
end

local function summary_row(alpha, run, msg)
  local row = { alpha = alpha, beta = q * (1 - alpha),
                lifetime = 1 / (q * (1 - alpha)) }
  if not run then
    row.note = "engine: " .. (msg or "?"):gsub("^ava%.column: ", "")
    return row
  end
  row.rke_rate, row.z0_rate = rates(run)
  local n = run.samples
  row.mean_rke_end, row.mean_velocity_end = run.mean_rke[n], run.mean_velocity[n]
  row.z0_over_h_end = run.penetration_depth[n] / height
  row.note = ""
  return row
end

local scan = {}
for _, beta in ipairs { 0.40, 0.50, 0.60, 0.65, 0.70, 0.74, 0.76, 0.77 } do
  local alpha = 1 - beta / q
  local run, msg = simulate(alpha)
  scan[#scan + 1] = summary_row(alpha, run, msg)
end
scan[#scan + 1] = summary_row(0, simulate(0))

local scan_columns = {
  { key = "beta", title = "beta", unit = "1/s", format = "%.4f" },
  { key = "alpha", title = "alpha", unit = "-", format = "%.5f" },
  { key = "lifetime", title = "1/beta", unit = "s", format = "%.3f" },
  { key = "rke_rate", title = "R_m decay\nrate", unit = "1/s", format = "%.4f" },
  { key = "z0_rate", title = "z0/h decay\nrate", unit = "1/s", format = "%.4f" },
  { key = "mean_rke_end", title = format("R_m at\n%g s", options.duration),
    unit = "J/m^3", format = "%.4g" },
  { key = "z0_over_h_end", title = format("z0/h at\n%g s", options.duration),
    unit = "-", format = "%.3f" },
  { key = "mean_velocity_end", title = format("U_m at\n%g s", options.duration),
    unit = "m/s", format = "%.2f" },
}
for _, row in ipairs(scan) do
  if row.note ~= "" then scan_columns[#scan_columns + 1] = { key = "note", title = "" } break end
end
print(ava.compare.format_table{
  title = format("Scan over beta with q = beta/(1 - alpha) = %g 1/s fixed "
                 .. "(rates: least squares on logs, run time 0 to %.2f s)", q,
                 window),
  rows = scan, columns = scan_columns })
print()

---------------------------------------------------------------------------
-- Matching the table's decay: a root of rate(ln alpha) - target by
-- regula falsi (Illinois variant) on a bracket.  More production (larger
-- alpha) means slower decay; at alpha = 0 R_m decays at rate q.  The runs
-- of the search stop at the end of the table's span.

local function match(target)
  local span = { duration = math.ceil(window) }
  local function f(la)
    local r = assert(simulate(exp(la), span))
    return (rates(r)) - target
  end
  local a, b = log(1e-9), log(0.2)       -- f(a) > 0 > f(b)
  local fa, fb = f(a), f(b)
  assert(fa > 0 and fb < 0, "the target decay rate is not bracketed")
  local side, evaluations = 0, 2
  for _ = 1, 40 do
    local c = (a * fb - b * fa) / (fb - fa)
    local fc = f(c)
    evaluations = evaluations + 1
    if fc > 0 then
      a, fa = c, fc
      if side == 1 then fb = 0.5 * fb end
      side = 1
    else
      b, fb = c, fc
      if side == -1 then fa = 0.5 * fa end
      side = -1
    end
    if math.abs(fc) <= 1e-6 * target or b - a < 1e-9 then break end
  end
  local la = math.abs(fa) < math.abs(fb) and a or b
  local alpha = exp(la)
  local run = assert(simulate(alpha))
  local rke_rate, z0_rate = rates(run)
  return { alpha = alpha, beta = q * (1 - alpha), lifetime = 1 / (q * (1 - alpha)),
           target = target, rke_rate = rke_rate, z0_rate = z0_rate,
           evaluations = evaluations }, run
end

local matched_816, run = match(decay.avalanche_816.rate)
local matched_all = match(decay.all_rows.rate)
matched_816.name, matched_all.name = "816 (3 rows)", "all rows (Fig. 7)"
print(ava.compare.format_table{
  title = "alpha and beta whose R_m decays as fast as Table 1's",
  rows = { matched_816, matched_all },
  columns = {
    { key = "name", title = "fitted to" },
    { key = "target", title = "table's\nrate", unit = "1/s", format = "%.4f" },
    { key = "rke_rate", title = "run's\nrate", unit = "1/s", format = "%.4f" },
    { key = "alpha", title = "alpha", unit = "-", format = "%.3e" },
    { key = "beta", title = "beta", unit = "1/s", format = "%.5f" },
    { key = "lifetime", title = "1/beta", unit = "s", format = "%.3f" },
    { key = "z0_rate", title = "z0/h\nrate", unit = "1/s", format = "%.4f" },
  } })
print()

---------------------------------------------------------------------------
-- The evolution for the match to 816, beside the table and Fig. 9.

local zh = z0_over_h(run)
local table816 = {}
for i, t in ipairs(times816) do table816[t] = rke816[i] end
local rows = {}
for _, t in ipairs { 0, 2, 5, 10, 20, 29, 30, 38, 40, 50, 60 } do
  if t <= options.duration then
    local s = run:at_time(t)
    local mid = s.u[(#s.u + 1) // 2]                  -- u at z = h/2 (a node)
    local k = s.index
    local behind = T0 + s.time
    local row = {
      time = s.time, behind = behind, mean_velocity = s.mean_velocity,
      mean_rke = s.mean_rke, z0_over_h = zh[k], fig9 = Z0_RATIO * exp(-Z0_RATE * behind),
      plug_thickness = s.plug_thickness,
      surface_factor = s.surface_velocity / s.mean_velocity,
      upper_half_share = (s.surface_velocity - mid) / (s.surface_velocity - s.u[1]),
      table_rke = "",
    }
    for tt, R in pairs(table816) do
      if math.abs(tt - behind) < 0.6 then row.table_rke = format("%.0f", R) end
    end
    rows[#rows + 1] = row
  end
end
print(ava.compare.format_table{
  title = format("Evolution with alpha = %.3e, beta = %.5f 1/s (matched to 816)",
                 matched_816.alpha, matched_816.beta),
  rows = rows,
  columns = {
    { key = "time", title = "t", unit = "s", format = "%.0f" },
    { key = "behind", title = "behind\nfront", unit = "s", format = "%.2f" },
    { key = "mean_velocity", title = "U_m", unit = "m/s", format = "%.2f" },
    { key = "mean_rke", title = "R_m", unit = "J/m^3", format = "%.4g" },
    { key = "table_rke", title = "R_m\nTable 1", unit = "J/m^3" },
    { key = "z0_over_h", title = "z0/h", unit = "-", format = "%.3f" },
    { key = "fig9", title = "z0/h\nFig. 9", unit = "-", format = "%.3f" },
    { key = "plug_thickness", title = "plug\nthickness", unit = "m", format = "%.3f" },
    { key = "surface_factor", title = "u(h)/U_m", unit = "-", format = "%.3f" },
    { key = "upper_half_share", title = "gain in\nupper half", unit = "-", format = "%.3f" },
  } })
print()

---------------------------------------------------------------------------
-- The energy budget (eq. 19) at three resolutions in time and in space.

local function budget(extra)
  local r = assert(simulate(matched_816.alpha, extra))
  local worst, n = 0, r.samples
  for k = 1, n do worst = math.max(worst, math.abs(r.residual[k])) end
  return { max_step = extra.max_step or MAX_STEP, cells = extra.cells or options.cells,
           residual = worst, gravity_work = r.gravity_work[n],
           relative = worst / r.gravity_work[n], steps = r.steps }
end
-- A loose tolerance, so that the steps are the max_step and the order in
-- dt shows (the step control would otherwise refine where it sees fit).
local LOOSE = 0.5
local budgets = {
  budget { max_step = 2 * MAX_STEP, tolerance = LOOSE }, budget { max_step = MAX_STEP, tolerance = LOOSE },
  budget { max_step = MAX_STEP / 2, tolerance = LOOSE },
  budget { cells = options.cells // 2, tolerance = LOOSE }, budget { cells = 2 * options.cells, tolerance = LOOSE },
}
for i = 2, 3 do
  budgets[i].order = log(budgets[i - 1].residual / budgets[i].residual)
                     / log(budgets[i - 1].max_step / budgets[i].max_step)
end
print(ava.compare.format_table{
  title = "Energy budget: largest |residual of eq. 19| over the run",
  rows = budgets,
  columns = {
    { key = "cells", title = "cells", unit = "-" },
    { key = "max_step", title = "max_step", unit = "s", format = "%g" },
    { key = "steps", title = "steps", unit = "-" },
    { key = "residual", title = "residual", unit = "J/m^2", format = "%.4g" },
    { key = "gravity_work", title = "gravity\nwork", unit = "J/m^2", format = "%.4g" },
    { key = "relative", title = "residual/\ngravity work", unit = "-", format = "%.3e" },
    { key = "order", title = "order\nin dt", unit = "-", format = "%.2f" },
  } })
print()

local results = {
  angle = angle, height = height, production_decay = q, front = front,
  mean_velocity_without_rke = without_rke.mean_velocity,
  table_decay = decay, window = window, scan = scan,
  matched = { avalanche_816 = matched_816, all_rows = matched_all },
  rows = rows, budgets = budgets, files = {},
  initial_z0_over_h = zh[1], final_z0_over_h = zh[#zh],
}

---------------------------------------------------------------------------
-- Files: the time series and the plots of the profile sequence.

if options.plot ~= "no" then
  os.execute("mkdir -p '" .. options.out:gsub("'", "'\\''") .. "'")
  local series = options.out .. "/front_to_tail_dynamic.csv"
  assert(run:write_csv(series))
  results.files.series = series
  print("series: " .. series)
  local times = { 0, 2, 5, 10, 20, 40, options.duration }
  local velocity = assert(ava.plot.sequence{
    run, times = times, quantities = { "u", "rke" },
    file = options.out .. "/front_to_tail_dynamic_u.png",
    title = format("816 front under production and decay (alpha = %.2e, beta = %.3f 1/s)",
                   matched_816.alpha, matched_816.beta) })
  local shape = assert(ava.plot.sequence{
    run, times = times, quantities = { "u", "rke" }, normalise = true,
    file = options.out .. "/front_to_tail_dynamic_shape.png",
    title = "Shape: u/U_m and R/R_m against z/h" })
  results.files.velocity_plot, results.files.shape_plot = velocity.file, shape.file
  print(tostring(velocity))
  print(tostring(shape))
  if options.plot == "text" then
    ava.plot.sequence{ run, times = times, normalise = true }
  end
end

return results
