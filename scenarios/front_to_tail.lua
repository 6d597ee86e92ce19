-- front_to_tail.lua: the sequence of velocity profiles from the front of an
-- avalanche to its tail, from the paper's empirical relations.
--
-- Question.  The paper's conclusions give three trends with time t behind
-- the front: the mean random energy R_m decays exponentially (Fig. 7, no
-- coefficients in the text), the relative penetration depth follows
-- z0/h = 0.52 exp(-0.05 t) (Fig. 9), and the Coulomb friction falls with R,
-- b = b0 exp(-R/R_b), b0 = 0.32, R_b = 10 kJ/m^3 (eq. 52).  Put together,
-- on one slope and one flow height, what sequence of profiles do they
-- give, and does it go from sheared at the front to plug-like at the tail?
--
-- Assumptions.  R_m(t) = A exp(-t/T), fitted here by least squares on
-- ln R_m to the six (t, R_m) pairs of Table 1 (t the middle of each
-- interval).  eq. 52 is applied with R = R_m.  Slope 18 deg (the angle
-- vdls_table1.lua assumes), h = 2.4 m (avalanche 7226), m = 200 Pa s,
-- rho = 350 kg/m^3, q = 0.888/s (the mean of the table's q), no slip,
-- exponential R(z) with the R_m and z0 of each time, policy clip.
--
-- What to look at.  The fit line (A, T, r^2).  The table: U_m falls by a
-- factor of 25 from front to tail while b climbs to b0 = 0.32, just under
-- tan(18 deg) = 0.325; u(h)/U_m falls from above the Newtonian 1.5 towards
-- 1.15, and the share of the velocity gained in the upper half of the layer
-- from a third to 6% at about 50 s: plug-like.  After that it rises again a
-- little: R has become too weak to matter and the slow creep of the whole
-- layer (S - b N small but positive) is all that is left.  The plug
-- thickness stays 0: with b < tan(phi) the stress exceeds b N everywhere; a
-- true plug would need b > tan(phi) at the tail, where under the clip
-- policy the layer stops altogether.  Plots: out/front_to_tail_u.png
-- (u against z) and out/front_to_tail_shape.png (u/U_m and R/R_m against
-- z/h).
--
-- Run:  avashear scenarios/front_to_tail.lua [out=DIR] [angle=DEG]
--       [height=M] [plot=yes|no|text] [data=CSV]

local ava = require "avashear"
local csv = require "avashear.csv"

local format = string.format
local exp, log = math.exp, math.log

local here = debug and debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local root = here:match("^(.*/)scenarios/$")
             or (here == "scenarios/" and "") or (here .. "../")
local options = { out = "out", angle = 18, height = 2.4, plot = "yes",
                  points = 401, data = root .. "data/vdls_table1.csv" }
options = ava.scenario.options("front_to_tail", options, ...)

local B0, RB = 0.32, 10e3           -- eq. 52: b0 [-], R_b [J/m^3]
local Z0_RATIO, Z0_RATE = 0.52, 0.05 -- Fig. 9: z0/h = 0.52 exp(-0.05 t), [1/s]
local VISCOSITY, DENSITY, GRAVITY = 200, 350, 9.81

---------------------------------------------------------------------------
-- The R_m(t) fit: ln R_m = ln A - t/T, ordinary least squares.

local table1 = assert(csv.read(options.data, {
  numbers = { "t_start", "t_end", "mean_rke_kJ", "production_decay" } }))
local times, logs, q_sum = {}, {}, 0
for i, row in ipairs(table1) do
  times[i] = 0.5 * (row.t_start + row.t_end)          -- [s]
  logs[i] = log(row.mean_rke_kJ * 1000)               -- ln(R_m [J/m^3])
  q_sum = q_sum + row.production_decay
end
local production_decay = q_sum / #table1              -- q [1/s]

local function fit_line(x, y)
  local n, mx, my = #x, 0, 0
  for i = 1, n do mx, my = mx + x[i] / n, my + y[i] / n end
  local sxx, sxy, syy = 0, 0, 0
  for i = 1, n do
    sxx = sxx + (x[i] - mx) ^ 2
    sxy = sxy + (x[i] - mx) * (y[i] - my)
    syy = syy + (y[i] - my) ^ 2
  end
  local slope = sxy / sxx
  return my - slope * mx, slope, sxy * sxy / (sxx * syy)
end
local intercept, rate, r_squared = fit_line(times, logs)
local fit = { base = exp(intercept), time_scale = -1 / rate,
              r_squared = r_squared, points = #times }
local function mean_rke_at(t) return fit.base * exp(-t / fit.time_scale) end

print("From front to tail: the paper's trends on one slope")
print(format("R_m(t) = %.1f J/m^3 exp(-t / %.2f s)  (least squares on ln R_m,"
             .. " %d rows of %s, r^2 = %.3f)", fit.base, fit.time_scale,
             fit.points, options.data, fit.r_squared))
print(format("z0/h = %g exp(-%g t) (Fig. 9);  b = %g exp(-R_m / %g J/m^3) "
             .. "(eq. 52)", Z0_RATIO, Z0_RATE, B0, RB))
print(format("slope %g deg (tan = %.4f), h = %g m, m = %g Pa s, q = %.4f/s "
             .. "(mean of Table 1), rho = %g kg/m^3", options.angle,
             math.tan(math.rad(options.angle)), options.height, VISCOSITY,
             production_decay, DENSITY))
print()

---------------------------------------------------------------------------
-- The sequence.

local slope = ava.slope{ angle = options.angle, height = options.height,
                         density = DENSITY, gravity = GRAVITY }

local rows = ava.sweep{
  over = { time = { 0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70 } },
  run = function(v)
    local t = v.time
    local mean_rke = mean_rke_at(t)
    local z0_over_h = Z0_RATIO * exp(-Z0_RATE * t)
    local friction = B0 * exp(-mean_rke / RB)
    local p = assert(ava.solve{
      slope = slope,
      rheology = ava.buser_bartelt{ friction = friction, viscosity = VISCOSITY,
                                    production_decay = production_decay },
      rke = ava.rke.exponential{ mean = mean_rke,
                                 depth = z0_over_h * options.height },
      points = options.points, policy = "clip" })
    local slip = p.u[1]
    return { profile = p, mean_rke_fit = mean_rke, z0_over_h = z0_over_h,
             friction = friction, mean_velocity = p.mean_velocity,
             surface_velocity = p.surface_velocity, mean_rke = p.mean_rke,
             surface_factor = p.surface_factor,
             plug_thickness = p.plug_thickness,
             upper_half_share = (p.surface_velocity - p:at(options.height / 2))
                                / (p.surface_velocity - slip) }
  end,
}

print(ava.compare.format_table{
  title = "Profiles against time behind the front",
  rows = rows,
  columns = {
    { key = "time", title = "t", unit = "s" },
    { key = "mean_rke_fit", title = "R_m", unit = "J/m^3", format = "%.0f" },
    { key = "z0_over_h", title = "z0/h", unit = "-", format = "%.4f" },
    { key = "friction", title = "b", unit = "-", format = "%.4f" },
    { key = "mean_velocity", title = "mean\nvelocity", unit = "m/s",
      format = "%.3f" },
    { key = "surface_velocity", title = "surface\nvelocity", unit = "m/s",
      format = "%.3f" },
    { key = "surface_factor", title = "u(h)/U_m", unit = "-",
      format = "%.3f" },
    { key = "upper_half_share", title = "gain in\nupper half", unit = "-",
      format = "%.3f" },
    { key = "plug_thickness", title = "plug\nthickness", unit = "m",
      format = "%.3f" },
  },
})
print()

local results = { fit = fit, production_decay = production_decay,
                  angle = options.angle, height = options.height,
                  viscosity = VISCOSITY, density = DENSITY, gravity = GRAVITY,
                  rows = {}, files = {} }
for i, row in ipairs(rows) do
  local r = {}
  for key, value in pairs(row) do
    if key ~= "profile" then r[key] = value end
  end
  results.rows[i] = r
end

if options.plot ~= "no" then
  os.execute("mkdir -p '" .. options.out:gsub("'", "'\\''") .. "'")
  local shown, labels = {}, {}
  for _, row in ipairs(rows) do
    if row.time % 10 == 0 then
      shown[#shown + 1] = row.profile
      labels[#labels + 1] = format("t = %g s", row.time)
    end
  end
  local velocity = assert(ava.plot{
    file = options.out .. "/front_to_tail_u.png", labels = labels,
    title = format("Front to tail, phi = %g deg, h = %g m", options.angle,
                   options.height),
    table.unpack(shown) })
  local shape = assert(ava.plot{
    file = options.out .. "/front_to_tail_shape.png", labels = labels,
    quantities = { "u", "rke" }, normalise = true,
    title = "Front to tail: shape", table.unpack(shown) })
  results.files.velocity_plot, results.files.shape_plot = velocity.file,
                                                          shape.file
  print(tostring(velocity))
  print(tostring(shape))
  if options.plot == "text" then
    ava.plot{ labels = labels, normalise = true, table.unpack(shown) }
  end
end

return results
