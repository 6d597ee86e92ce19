-- rke_profiles.lua: how the shape of R(z) localises shear.
--
-- Question.  In the paper's law the random kinetic energy R thins the
-- viscosity (tau_R = 2 sqrt(m q R), eqs. 32, 36).  The same amount of R,
-- spread differently over the depth, gives which velocity profile?  Where
-- does the shear go?
--
-- Assumptions.  One rheology, Buser-Bartelt with b = 0.40, m = 200 Pa s,
-- q = beta/(1-alpha) = 1/s (alpha = 0.1, beta = 0.9/s), on a 25 deg slope
-- (tan = 0.466 > b: the layer flows even without R), h = 1 m,
-- rho = 350 kg/m^3, no slip.  Prescribed R profiles all have the same mean
-- R_m = 300 J/m^3: constant; exponential (eq. 49) with z0 = 0.05, 0.1,
-- 0.2, 0.5 m; linear from 600 J/m^3 at the bed to 0 at the surface; a table
-- falling linearly to 0 at z = 0.2 m; a Lua function, a Gaussian band
-- around z = 0.6 m (an internal shear band).  Two self-consistent ones set
-- their own mean: the local production-decay balance R = (alpha/beta) S
-- gdot (eq. 26 steady, no diffusion) and the same with diffusion (eq. 28,
-- k_R = 0.01 m^2/s, no flux through bed or surface).  And R = 0 as the
-- reference.
--
-- What to look at.  The column "half-gain height": the height below which
-- the flow gains half its surface velocity, over h (Newtonian: 1 - 1/sqrt 2
-- = 0.293).  R concentrated at the bed (small z0, the table) pulls it down
-- to 0.1: the shear localises in the basal layer and the rest rides on it.
-- A uniform R only adds a uniform shear rate 2 sqrt(q R/m) and pushes it
-- up; the Gaussian band puts a step into u(z) at its height.  The local
-- balance keeps the Newtonian shape exactly: R ~ S gdot ~ (h - z)^2, so
-- tau_R ~ h - z falls like the stress and only lowers the viscosity.  The
-- sweep over z0 at fixed R_m: U_m peaks near z0 = 0.2 h, because the
-- thinning goes with sqrt(R) (spreading R out gives more of it) while
-- shear near the bed moves more of the column (keeping R low gives more).
-- The plot (out/rke_profiles.png) shows u/U_m, R/R_m and gdot h/U_m
-- against z/h.
--
-- Run:  avashear scenarios/rke_profiles.lua [out=DIR] [plot=yes|no|text]
--       [points=N]

local ava = require "avashear"

local format = string.format

local options = { out = "out", plot = "yes", points = 401 }
options = ava.scenario.options("rke_profiles", options, ...)

local ANGLE, HEIGHT = 25, 1.0               -- [deg], [m]
local MEAN_RKE = 300                        -- R_m of every prescribed R [J/m^3]
local ALPHA, BETA = 0.1, 0.9                -- [-], [1/s]: q = 1/s
local DIFFUSIVITY = 0.01                    -- k_R [m^2/s]
local BAND_CENTRE, BAND_WIDTH = 0.6, 0.05   -- Gaussian band [m]

local DENSITY, GRAVITY = 350, 9.81          -- [kg/m^3], [m/s^2]
local FRICTION, VISCOSITY = 0.40, 200       -- b [-], m [Pa s]

local slope = ava.slope{ angle = ANGLE, height = HEIGHT, density = DENSITY,
                         gravity = GRAVITY }
local rheology = ava.buser_bartelt{ friction = FRICTION, viscosity = VISCOSITY,
                                    alpha = ALPHA, beta = BETA }

-- The Gaussian band, scaled so that its mean over [0, h] is MEAN_RKE
-- (Simpson's rule on 2000 intervals; the band is 0.05 m wide, well resolved).
local function band_shape(z)
  return math.exp(-((z - BAND_CENTRE) / BAND_WIDTH) ^ 2)
end
local band_mean
do
  local n, sum = 2000, band_shape(0) + band_shape(HEIGHT)
  for i = 1, n - 1 do
    sum = sum + (i % 2 == 1 and 4 or 2) * band_shape(HEIGHT * i / n)
  end
  band_mean = sum * (HEIGHT / n) / 3 / HEIGHT
end
local band_peak = MEAN_RKE / band_mean

local cases = {
  { name = "none", rke = ava.rke.none() },
  { name = "constant", rke = ava.rke.constant(MEAN_RKE) },
  { name = "exponential z0=0.05", rke = ava.rke.exponential{ mean = MEAN_RKE,
                                                              depth = 0.05 } },
  { name = "exponential z0=0.1", rke = ava.rke.exponential{ mean = MEAN_RKE,
                                                             depth = 0.1 } },
  { name = "exponential z0=0.2", rke = ava.rke.exponential{ mean = MEAN_RKE,
                                                             depth = 0.2 } },
  { name = "exponential z0=0.5", rke = ava.rke.exponential{ mean = MEAN_RKE,
                                                             depth = 0.5 } },
  { name = "linear", rke = ava.rke.linear{ base = 2 * MEAN_RKE, top = 0 } },
  { name = "table (0 above 0.2 m)",
    rke = ava.rke.table{ z = { 0, 0.2, HEIGHT },
                         value = { 2 * MEAN_RKE * HEIGHT / 0.2, 0, 0 } } },
  { name = "fn (band at 0.6 m)",
    rke = ava.rke.fn(function(z) return band_peak * band_shape(z) end) },
  { name = "balance", rke = ava.rke.balance{ alpha = ALPHA, beta = BETA } },
  { name = "diffusive", rke = ava.rke.diffusive{ alpha = ALPHA, beta = BETA,
                                                diffusivity = DIFFUSIVITY } },
}

-- Height [m] below which u - u0 reaches half of u(h) - u0 (linear
-- interpolation between output points).
local function half_gain_height(p)
  local z, u = p.z, p.u
  local target = u[1] + 0.5 * (u[#u] - u[1])
  for i = 2, #u do
    if u[i] >= target then
      local t = (target - u[i - 1]) / (u[i] - u[i - 1])
      return z[i - 1] + t * (z[i] - z[i - 1])
    end
  end
  return z[#z]
end

local profiles, labels = {}, {}
local results = { cases = {}, mean_rke = MEAN_RKE, files = {},
                  band_peak = band_peak, parameters = {
                    angle = ANGLE, height = HEIGHT, density = DENSITY,
                    gravity = GRAVITY, friction = FRICTION,
                    viscosity = VISCOSITY, alpha = ALPHA, beta = BETA,
                    diffusivity = DIFFUSIVITY } }
for i, case in ipairs(cases) do
  local p = assert(ava.solve{ slope = slope, rheology = rheology,
                              rke = case.rke, points = options.points })
  profiles[i], labels[i] = p, case.name
  local r = { name = case.name, basal_rke = p.rke[1],
              half_gain = half_gain_height(p) / HEIGHT }
  for _, column in ipairs(ava.compare.columns) do r[column.key] = p[column.key] end
  results.cases[i], results.cases[case.name] = r, r
end

print(format("One law, eleven R profiles: phi = %g deg, h = %g m, R_m = %g "
             .. "J/m^3 where prescribed", ANGLE, HEIGHT, MEAN_RKE))
print(tostring(rheology))
print()
print(ava.compare{ labels = labels,
  columns = { "mean_velocity", "surface_velocity", "mean_rke",
              { key = "basal_rke", title = "R at\nthe bed", unit = "J/m^3",
                format = "%.1f", value = function(p) return p.rke[1] end },
              "basal_shear_rate", "surface_factor",
              { key = "half_gain", title = "half-gain\nheight / h", unit = "-",
                format = "%.3f",
                value = function(p) return half_gain_height(p) / HEIGHT end } },
  table.unpack(profiles) })
print()

-- The same question as a sweep: U_m against the penetration depth z0 at
-- fixed R_m (exponential R).  The base form: one problem, its R's depth
-- varied by the sweep itself (no Lua runs per row).
local rows = ava.sweep{
  title = format("Sweep: exponential R with R_m = %g J/m^3, U_m against z0",
                 MEAN_RKE),
  base = { slope = slope, rheology = rheology, points = 101,
           rke = ava.rke.exponential{ mean = MEAN_RKE, depth = 0.1 } },
  over = { depth = { 0.02, 0.05, 0.1, 0.2, 0.5, 1.0 } },
}
print(rows)
print()
results.sweep = {}
for i, row in ipairs(rows) do
  results.sweep[i] = { depth = row.depth, mean_velocity = row.mean_velocity }
end

if options.plot ~= "no" then
  os.execute("mkdir -p '" .. options.out:gsub("'", "'\\''") .. "'")
  -- z0 = 0.1 and 0.5 m are left out of the plot: the table shows them and
  -- nine curves are about what a reader can tell apart.
  local shown, shown_labels = {}, {}
  for i, case in ipairs(cases) do
    if case.name ~= "exponential z0=0.1" and case.name ~= "exponential z0=0.5"
    then
      shown[#shown + 1], shown_labels[#shown_labels + 1] = profiles[i], labels[i]
    end
  end
  local picture = assert(ava.plot{
    file = options.out .. "/rke_profiles.png", labels = shown_labels,
    quantities = { "u", "rke", "shear_rate" }, normalise = true,
    title = "Buser-Bartelt law, one slope, different R(z)",
    table.unpack(shown) })
  results.files.plot = picture.file
  print(tostring(picture))
  if options.plot == "text" then
    ava.plot{ labels = shown_labels, normalise = true, table.unpack(shown) }
  end
end

return results
