-- fit_vdls.lua: the paper's Table 1 fits, redone on synthetic measurements.
--
-- Question.  Table 1 reports, for six Vallee de la Sionne profiles, the
-- Coulomb friction b and the production/decay ratio q = beta/(1-alpha)
-- fitted by least squares to measured u(z), with standard errors and a
-- goodness of fit.  Given profiles that follow the model with a row's b
-- and q plus realistic sensor noise, does ava.fit get b and q back, and are
-- its standard errors honest (the truth within two of them about 95% of
-- the time)?  And what does it say when the data cannot answer: the R
-- level and q enter the profile only through the product q R?
--
-- Assumptions.  The measured profiles behind Table 1 are not public, so
-- each row's parameters (data/vdls_table1.csv) make synthetic ones:
--   - the paper's law S = b N + m gdot - 2 sqrt(m q R) (eqs. 32, 36, 37),
--     m = 200 Pa s, rho = 350 kg/m^3, g = 9.81 m/s^2, R = R0 exp(-z/z0)
--     (eq. 49) given by the row's mean R_m (kJ/m^3 in the csv, J/m^3 here;
--     eq. 51) and z0, slip u0 from the csv (1 m/s for 8448's tail);
--   - a slope angle of 18 deg (not in the paper; tan 18 deg = 0.325 is
--     above every row's b, so the whole depth shears and the profile has
--     the closed form u(z) = u0 + (C/m)(h z - z^2/2) + 4 z0 s (1 -
--     exp(-z/(2 z0))), C = rho g (sin phi - b cos phi), s = sqrt(q R0/m),
--     which makes the data independently of the solver);
--   - 20 sensors at z_i = h (i - 1/2)/20, each with independent Gaussian
--     noise of standard deviation 2% of the profile's U_m, drawn from a
--     seeded splitmix64 generator with Box-Muller (below), so every run,
--     on every machine, sees the same numbers;
--   - the fit knows sigma, the slope, m, rho, R(z) and u0, and frees b and
--     q from the start b = 0.2, q = 0.5 1/s, as the paper fitted them.
--
-- What to look at.  The table puts the fitted b +- error and q +- error
-- beside the truth and says whether the truth lies within 2 standard
-- errors (expect "no" in about one case in twenty: 12 checks here).  Its
-- U_m is that of the synthetic profile at 18 deg, not the paper's measured
-- one (scenarios/vdls_table1.lua compares the two).  The
-- goodness of fit is R^2, the unweighted coefficient of determination, as
-- in the paper's table: it is close to 1 because the profile varies much
-- more than the noise, and it says nothing about the errors.  The errors
-- are small where the tail is plug-like (z0/h < 0.1: b is pinned by the
-- flowing depth) and largest at the front of 816 (z0/h = 0.43), where b and
-- q trade off strongly and ava.fit warns about the correlation.  Last, on
-- row 1, freeing the R level together with q: the fit finds q R_m but not
-- q and R_m, and its warning says so (errors of order the values or more,
-- identifiable = false).
--
-- Run:  avashear scenarios/fit_vdls.lua [out=DIR] [files=yes|no] [angle=DEG]
--       [sensors=N] [noise=FRACTION] [seed=N] [data=CSV]
-- Loaded with dofile/loadfile it returns its results table.

local ava = require "avashear"
local csv = require "avashear.csv"

local format = string.format

---------------------------------------------------------------------------
-- Options: key=value words after the script name.

local here = debug and debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local root = here:match("^(.*/)scenarios/$")
             or (here == "scenarios/" and "") or (here .. "../")
local options = {
  out = "out",                          -- folder for the CSV of the table
  files = "yes",                        -- yes | no: write the CSV
  angle = 18,                           -- slope angle [deg]
  sensors = 20,                         -- sensor heights per profile
  noise = 0.02,                         -- noise sigma / U_m [-]
  seed = 20161003,                      -- seed of the noise
  data = root .. "data/vdls_table1.csv",
}
options = ava.scenario.options("fit_vdls", options, ...)
options.sensors = assert(math.tointeger(options.sensors), "sensors must be an integer")
options.seed = assert(math.tointeger(options.seed), "seed must be an integer")

local VISCOSITY = 200       -- m [Pa s] (paper)
local DENSITY = 350         -- rho [kg/m^3] (paper)
local GRAVITY = 9.81        -- g [m/s^2]
local START = { friction = 0.2, production_decay = 0.5 }

---------------------------------------------------------------------------
-- Seeded normal noise: splitmix64 (64-bit integer arithmetic, which wraps
-- the same way in every Lua 5.4) for uniforms in (0, 1), Box-Muller for
-- standard normals.

local rng = options.seed
local function uniform()
  rng = rng + 0x9E3779B97F4A7C15
  local z = rng
  z = (z ~ (z >> 30)) * 0xBF58476D1CE4E5B9
  z = (z ~ (z >> 27)) * 0x94D049BB133111EB
  z = z ~ (z >> 31)
  return ((z >> 11) + 0.5) * 2.0 ^ -53
end
local function normal()
  return math.sqrt(-2 * math.log(uniform())) * math.cos(2 * math.pi * uniform())
end

---------------------------------------------------------------------------
-- The synthetic profile of a row: the closed form (see the header).

local function closed_form(angle, height, depth, mean_rke, friction, q, slip)
  local phi = math.rad(angle)
  local C = DENSITY * GRAVITY * (math.sin(phi) - friction * math.cos(phi))
  assert(C > 0, "the closed form needs tan(angle) > b")
  local base = mean_rke * height / (depth * (1 - math.exp(-height / depth)))
  local s, l = math.sqrt(q * base / VISCOSITY), 2 * depth
  local function u(z)
    return slip + C / VISCOSITY * (height * z - z * z / 2) + 2 * l * s * (1 - math.exp(-z / l))
  end
  local mean = slip + C * height ^ 2 / (3 * VISCOSITY)
               + 2 * l * s * (1 - (l / height) * (1 - math.exp(-height / l)))
  return u, mean
end

---------------------------------------------------------------------------
-- The fits.

local rows = assert(csv.read(options.data, {
  numbers = { "t_start", "t_end", "mean_velocity", "height", "z0", "mean_rke_kJ",
              "friction", "friction_err", "production_decay",
              "production_decay_err", "goodness_of_fit", "slip" } }))

print("Table 1 fits on synthetic measurements (the measured profiles are not public)")
print(format("law: S = b N + m gdot - 2 sqrt(m q R), m = %g Pa s, rho = %g kg/m^3, "
             .. "R = R0 exp(-z/z0); slope %g deg", VISCOSITY, DENSITY, options.angle))
print(format("data: %d sensors at z = h (i - 1/2)/%d, Gaussian noise sigma = %g U_m "
             .. "(seed %d); fitted: b and q, start b = %g, q = %g 1/s", options.sensors,
             options.sensors, options.noise, options.seed, START.friction,
             START.production_decay))
print()

local results = { options = options, rows = {}, files = {} }

local function measure(row)
  local height, mean_rke = row.height, row.mean_rke_kJ * 1000   -- kJ/m^3 -> J/m^3
  local u, mean = closed_form(options.angle, height, row.z0, mean_rke, row.friction,
                              row.production_decay, row.slip)
  local sigma = options.noise * mean
  local data = { z = {}, u = {}, sigma = {} }
  for i = 1, options.sensors do
    local z = height * (i - 0.5) / options.sensors
    data.z[i], data.u[i], data.sigma[i] = z, u(z) + sigma * normal(), sigma
  end
  return data, mean, mean_rke
end

local function problem(row, mean_rke, free, start)
  return {
    data = nil, free = free, start = start,
    slope = ava.slope{ angle = options.angle, height = row.height, density = DENSITY,
                       gravity = GRAVITY },
    rheology = ava.buser_bartelt{ friction = row.friction, viscosity = VISCOSITY,
                                  production_decay = row.production_decay },
    rke = ava.rke.exponential{ mean = mean_rke, depth = row.z0 },
    slip = row.slip,
  }
end

local first_data
for i, row in ipairs(rows) do
  local data, mean, mean_rke = measure(row)
  first_data = first_data or data
  local spec = problem(row, mean_rke, { "friction", "production_decay" }, START)
  spec.data = data
  local f, why = ava.fit(spec)
  if not f then error(format("fit_vdls: row %d: %s", i, why), 0) end
  local b, q = f.values.friction, f.values.production_decay
  local db, dq = f.errors.friction, f.errors.production_decay
  results.rows[i] = {
    avalanche = row.avalanche, time = format("%g-%g", row.t_start, row.t_end),
    t_start = row.t_start, t_end = row.t_end, height = row.height, z0 = row.z0,
    mean_rke_kJ = row.mean_rke_kJ, mean_velocity = mean, slip = row.slip,
    noise = options.noise * mean,
    friction_true = row.friction, friction = b, friction_err = db,
    friction_z = (b - row.friction) / db,
    production_decay_true = row.production_decay, production_decay = q,
    production_decay_err = dq, production_decay_z = (q - row.production_decay) / dq,
    correlation = f.correlation[1][2], goodness_of_fit = f.goodness_of_fit,
    reduced_chi2 = f.reduced_chi2, iterations = f.iterations,
    warning = f.warning, identifiable = f.identifiable,
    paper_friction_err = row.friction_err,
    paper_production_decay_err = row.production_decay_err,
    paper_goodness_of_fit = row.goodness_of_fit,
    fit = f,
  }
  local r = results.rows[i]
  r.friction_within_2 = math.abs(r.friction_z) <= 2
  r.production_decay_within_2 = math.abs(r.production_decay_z) <= 2
end

local function pm(value, err) return format("%.4f +- %.4f", value, err) end
local function yes(flag) return flag and "yes" or "NO" end

print(ava.compare.format_table{
  title = "Table 1, refitted: b and q with standard errors, beside the true values",
  rows = results.rows,
  columns = {
    { key = "avalanche" },
    { key = "time", title = "behind\nfront", unit = "s" },
    { key = "mean_velocity", title = "U_m", unit = "m/s", format = "%.1f" },
    { key = "height", title = "h", unit = "m", format = "%.2f" },
    { key = "z0", title = "z0", unit = "m", format = "%.3f" },
    { key = "mean_rke_kJ", title = "R_m", unit = "kJ/m^3", format = "%.2f" },
    { key = "friction_true", title = "b\ntrue", unit = "-", format = "%.4f" },
    { key = "friction", title = "b +- err\nfitted", unit = "-",
      value = function(r) return pm(r.friction, r.friction_err) end },
    { key = "friction_within_2", title = "b within\n2 err",
      value = function(r) return yes(r.friction_within_2) end },
    { key = "production_decay_true", title = "q\ntrue", unit = "1/s", format = "%.4f" },
    { key = "production_decay", title = "q +- err\nfitted", unit = "1/s",
      value = function(r) return pm(r.production_decay, r.production_decay_err) end },
    { key = "production_decay_within_2", title = "q within\n2 err",
      value = function(r) return yes(r.production_decay_within_2) end },
    { key = "goodness_of_fit", title = "goodness\nof fit R^2", unit = "-", format = "%.4f" },
  },
})
local inside_b, inside_q = 0, 0
for _, r in ipairs(results.rows) do
  inside_b = inside_b + (r.friction_within_2 and 1 or 0)
  inside_q = inside_q + (r.production_decay_within_2 and 1 or 0)
end
results.inside_b, results.inside_q = inside_b, inside_q
print(format("truth within 2 standard errors: b in %d of %d rows, q in %d of %d "
             .. "(about 95%% expected)", inside_b, #results.rows, inside_q, #results.rows))
local paper_b, paper_q = {}, {}
for i, row in ipairs(rows) do
  paper_b[i], paper_q[i] = format("%.4f", row.friction_err), format("%.4f", row.production_decay_err)
end
print("the paper's errors on its measured profiles, row by row: b +- "
      .. table.concat(paper_b, ", ") .. "; q +- " .. table.concat(paper_q, ", "))
for _, r in ipairs(results.rows) do
  if r.warning then
    print(format("%d %s s: b-q correlation %.4f: %s", r.avalanche, r.time, r.correlation,
                 r.warning))
  end
end
print()

---------------------------------------------------------------------------
-- What the data cannot tell: the R level together with q (row 1, same
-- data, b fixed at its true value).

do
  local row = rows[1]
  local spec = problem(row, row.mean_rke_kJ * 1000, { "rke_level", "production_decay" },
                       { rke_level = 0.7 * row.mean_rke_kJ * 1000 })
  spec.data = first_data
  local f, why, last = ava.fit(spec)
  f = f or last
  print(format("Row 1 (%s %g-%g s) with R_m freed together with q:", row.avalanche,
               row.t_start, row.t_end))
  if not f then
    print("  the fit failed: " .. tostring(why))
  else
    if why then print("  " .. why) end
    print((tostring(f):gsub("^", "  "):gsub("\n", "\n  ")))
    local product = f.values.rke_level * f.values.production_decay
    local truth = row.mean_rke_kJ * 1000 * row.production_decay
    print(format("  the product q R_m = %.6g W/m^3 is pinned down (true %.6g W/m^3); "
                 .. "its factors are not", product, truth))
    results.degenerate = {
      identifiable = f.identifiable, warning = f.warning, converged = f.converged,
      product = product, product_true = truth, fit = f,
    }
  end
  print()
end

---------------------------------------------------------------------------
-- The table as CSV.

if options.files ~= "no" then
  os.execute("mkdir -p '" .. options.out:gsub("'", "'\\''") .. "'")
  local file = options.out .. "/fit_vdls.csv"
  assert(csv.write(file, results.rows, {
    columns = { "avalanche", "t_start", "t_end", "mean_velocity", "height", "z0",
                "mean_rke_kJ", "slip", "noise", "friction_true", "friction", "friction_err",
                "friction_within_2", "production_decay_true", "production_decay",
                "production_decay_err", "production_decay_within_2", "correlation",
                "goodness_of_fit", "reduced_chi2", "iterations" },
    comments = {
      "Table 1 refitted on synthetic measurements by avashear (scenarios/fit_vdls.lua)",
      format("slope %g deg, %d sensors, noise %g U_m, seed %d; velocities m/s, heights m, "
             .. "R_m kJ/m^3, q 1/s", options.angle, options.sensors, options.noise,
             options.seed) } }))
  results.files.table = file
  print("table:  " .. file)
end

return results
