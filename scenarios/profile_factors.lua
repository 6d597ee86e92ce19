-- profile_factors.lua: the shape factors of u(z) that depth-averaged codes
-- assume, against the ones each rheology gives.
--
-- Question.  A depth-averaged avalanche model knows only the mean velocity
-- U_m and the flow height h.  Where it needs the basal shear rate, the
-- surface velocity or the momentum flux it multiplies by constants that
-- belong to an assumed profile shape: gdot(0) = 3 U_m/h in one open code
-- (the Newtonian value), 5/2 U_m/h for Bagnold's profile, and a Boussinesq
-- momentum factor <u^2>/U_m^2 of 6/5 (Newtonian) or 5/4 (Bagnold).  How
-- far from those constants are the profiles of other laws, and of the
-- paper's Vallee de la Sionne fits?
--
-- Definitions (dimensionless, per profile):
--   surface factor  = u(h) / U_m
--   shear factor    = gdot(0) h / U_m        (3: Newtonian, 5/2: Bagnold)
--   momentum factor = (1/h) int u^2 dz / U_m^2  (6/5: Newtonian, 5/4: Bagnold)
-- so the basal shear rate a code assumes, c U_m/h, is off by the ratio
-- shear factor / c.
--
-- Assumptions.  The laws of rheologies.lua on a 25 deg slope, h = 1 m,
-- rho = 350 kg/m^3: Newtonian (m = 200 Pa s), Bingham (a = 500 Pa),
-- Coulomb-viscous (b = 0.3), Bagnold (m = 50 Pa s^2), mu(I) (mu_s = 0.38,
-- mu_2 = 0.64, I0 = 0.279, d = 5 cm, rho_p = 917 kg/m^3), Buser-Bartelt
-- (b = 0.4, q = 1/s, exponential R with R_m = 300 J/m^3 and z0 = 0.1 m);
-- then the six Table 1 profiles at 18 deg (the angle vdls_table1.lua
-- assumes).
--
-- What to look at.  Newtonian and Coulomb-viscous share 3/2, 3, 6/5
-- exactly (the Coulomb term only lowers the driving stress uniformly);
-- Bagnold and mu(I) share 5/3, 5/2, 5/4 (both have gdot ~ sqrt(h - z)).
-- Bingham's plug pulls the surface and momentum factors towards 1 and the
-- shear factor up.  With R concentrated at the bed the shear factor is far
-- above 3: only the sheared front of 816 (z0/h = 0.43) is near the
-- Newtonian value; the other Vallee de la Sionne fits shear 1.7 to 6.7
-- times faster at the bed than a 3 U_m/h closure says, while their
-- momentum factors are close to 1 (plug-like).  The ratio columns give
-- each factor over the closure constant.
--
-- Run:  avashear scenarios/profile_factors.lua [points=N] [data=CSV]

local ava = require "avashear"
local csv = require "avashear.csv"

local format = string.format

local here = debug and debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local root = here:match("^(.*/)scenarios/$")
             or (here == "scenarios/" and "") or (here .. "../")
local options = { points = 401, data = root .. "data/vdls_table1.csv",
                  out = "out" }      -- out: accepted for symmetry, unused
options = ava.scenario.options("profile_factors", options, ...)

-- The constants of the closures, and the profiles they belong to.
local NEWTONIAN = { surface = 3 / 2, shear = 3, momentum = 6 / 5 }
local BAGNOLD = { surface = 5 / 3, shear = 5 / 2, momentum = 5 / 4 }

local slope = ava.slope{ angle = 25, height = 1.0, density = 350,
                         gravity = 9.81 }
local laws = {
  { name = "Newtonian", rheology = ava.newtonian{ viscosity = 200 } },
  { name = "Bingham", rheology = ava.bingham{ cohesion = 500,
                                               viscosity = 200 } },
  { name = "Coulomb-viscous", rheology = ava.coulomb_viscous{
      friction = 0.3, viscosity = 200 } },
  { name = "Bagnold", rheology = ava.bagnold{ viscosity = 50 } },
  { name = "mu(I)", rheology = ava.mu_i{ mu_s = 0.38, mu_2 = 0.64, i0 = 0.279,
                                         grain_diameter = 0.05,
                                         particle_density = 917 } },
  { name = "Buser-Bartelt", rheology = ava.buser_bartelt{
      friction = 0.4, viscosity = 200, production_decay = 1 },
    rke = ava.rke.exponential{ mean = 300, depth = 0.1 } },
}

local entries = {}
for _, law in ipairs(laws) do
  local p = assert(ava.solve{ slope = slope, rheology = law.rheology,
                              rke = law.rke, points = options.points })
  entries[#entries + 1] = { name = law.name, profile = p }
end

-- The Table 1 rows at 18 deg, as in vdls_table1.lua.
local table1 = assert(csv.read(options.data, {
  numbers = { "height", "z0", "mean_rke_kJ", "friction", "production_decay",
              "slip" } }))
for _, row in ipairs(table1) do
  local p = assert(ava.solve{
    slope = ava.slope{ angle = 18, height = row.height, density = 350,
                       gravity = 9.81 },
    rheology = ava.buser_bartelt{ friction = row.friction, viscosity = 200,
                                  production_decay = row.production_decay },
    rke = ava.rke.exponential{ mean = row.mean_rke_kJ * 1000, depth = row.z0 },
    slip = row.slip, points = options.points })
  entries[#entries + 1] = {
    name = format("VdlS %s [%g, %g] s", row.avalanche, row.t_start, row.t_end),
    profile = p, slip = row.slip }
end

local results = { rows = {}, newtonian = NEWTONIAN, bagnold = BAGNOLD }
for i, entry in ipairs(entries) do
  local p = entry.profile
  local r = { name = entry.name, surface_factor = p.surface_factor,
              shear_factor = p.shear_factor,
              momentum_factor = p.momentum_factor,
              plug_thickness = p.plug_thickness, slip = entry.slip or 0 }
  r.shear_vs_newtonian = r.shear_factor / NEWTONIAN.shear
  r.shear_vs_bagnold = r.shear_factor / BAGNOLD.shear
  r.momentum_vs_newtonian = r.momentum_factor / NEWTONIAN.momentum
  results.rows[i], results.rows[entry.name] = r, r
end

print("Shape factors of u(z) against the constants of depth-averaged codes")
print(format("closures: Newtonian u(h)/U_m = %.4g, gdot(0) h/U_m = %g, "
             .. "<u^2>/U_m^2 = %.4g;  Bagnold %.4g, %g, %.4g",
             NEWTONIAN.surface, NEWTONIAN.shear, NEWTONIAN.momentum,
             BAGNOLD.surface, BAGNOLD.shear, BAGNOLD.momentum))
print("laws on 25 deg, h = 1 m; the VdlS rows (Table 1) at 18 deg"
      .. " (8448 slides with u0 = 1 m/s, which lowers its factors)")
print()
print(ava.compare.format_table{
  rows = results.rows,
  columns = {
    { key = "name", title = "profile" },
    { key = "surface_factor", title = "surface\nfactor\nu(h)/U_m",
      unit = "-", format = "%.4f" },
    { key = "shear_factor", title = "shear\nfactor\ngdot(0)h/U_m",
      unit = "-", format = "%.4f" },
    { key = "momentum_factor", title = "momentum\nfactor\n<u^2>/U_m^2",
      unit = "-", format = "%.4f" },
    { key = "shear_vs_newtonian", title = "gdot(0)\nagainst\n3 U_m/h",
      unit = "-", format = "%.3f" },
    { key = "shear_vs_bagnold", title = "gdot(0)\nagainst\n5/2 U_m/h",
      unit = "-", format = "%.3f" },
    { key = "momentum_vs_newtonian", title = "momentum\nagainst\n6/5",
      unit = "-", format = "%.3f" },
    { key = "plug_thickness", title = "plug\nthickness", unit = "m",
      format = "%.3f" },
  },
})

return results
