-- vdls_table1.lua: the six Vallee de la Sionne velocity profiles of the
-- paper's Table 1, recomputed.
--
-- Question.  Table 1 lists, for six profiles measured at the Vallee de la
-- Sionne mast (avalanches 7226, 816, 8448), the fitted Coulomb friction b
-- and production/decay ratio q = beta/(1-alpha), the exponential random
-- energy R(z) = R0 exp(-z/z0) (eq. 49) by its mean R_m (eq. 51) and
-- penetration depth z0, and the resulting mean velocity U_m (eq. 50).  Does
-- the steady simple-shear model with these numbers give the table's U_m,
-- and at which slope angle?
--
-- Assumptions.  The law is the paper's (eqs. 32, 36, 37):
--   S = b N + m gdot - 2 sqrt(m q R),  m = 200 Pa s,  rho = 350 kg/m^3,
-- with u(0) = 0, except 8448 whose tail slides with u0 = 1 m/s.  The paper
-- does not give the slope angle at the mast, so the scenario
--   (a) computes every row at one assumed angle, 18 deg by default, and
--   (b) calibrates, per row, the angle whose profile has the table's U_m.
-- R_m is in kJ/m^3 in the csv and J/m^3 here.  Policy "clip" (m' <= m): the
-- calibrated angles all lie above atan(b), where S > b N everywhere and the
-- policy never acts (the last column of the second table shows the margin).
--
-- What to look at.  The first table: U_m at 18 deg against the table, and
-- the calibrated angles (all within a few degrees of 18).  The second: the
-- profile shapes at the calibrated angles.  At the front of 816
-- (z0/h = 0.43) R reaches the surface and the whole depth shears (u(h)/U_m
-- above the Newtonian 1.5); towards the tails (z0/h < 0.1, the paper's
-- plug-like flows) the upper half of the layer gains only a few percent of
-- the surface velocity (a Newtonian fluid: 25%) and rides on the sheared
-- base, while the calibrated angle sits less than a degree or two above
-- atan(b): the Coulomb friction carries nearly all the weight.  No row has
-- a true plug (plug thickness 0) because S > b N everywhere; a rigid plug
-- with a = 0 would need tan(phi) < b and then m' > m in the basal layer
-- (see rheologies.lua).  The plots show the six calibrated profiles as
-- measured (out/vdls_table1_u.png: u against z) and in shape
-- (out/vdls_table1_shape.png: u/U_m against z/h).
--
-- Run:  avashear scenarios/vdls_table1.lua [out=DIR] [angle=DEG]
--       [points=N] [plot=yes|no|text] [data=CSV]
-- Loaded with dofile/loadfile it returns its results table (the checks in
-- tests/scenarios use that).

local ava = require "avashear"
local csv = require "avashear.csv"

local format = string.format

---------------------------------------------------------------------------
-- Options: key=value words after the script name.

-- The repository root, found from this script's own path, so that the
-- data file is found from any working folder.
local here = debug and debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local root = here:match("^(.*/)scenarios/$")
             or (here == "scenarios/" and "") or (here .. "../")
local options = {
  out = "out",                                -- folder for plots and CSV
  angle = 18,                                 -- assumed slope angle [deg]
  points = 401,                               -- output points per profile
  plot = "yes",                               -- yes | no | text (also REPL)
  data = root .. "data/vdls_table1.csv",      -- the paper's Table 1
}
options = ava.scenario.options("vdls_table1", options, ...)

---------------------------------------------------------------------------
-- The table.

local VISCOSITY = 200       -- m [Pa s], from snow-chute experiments (paper)
local DENSITY = 350         -- rho [kg/m^3] (paper)
local GRAVITY = 9.81        -- g [m/s^2]

local rows, info = assert(csv.read(options.data, {
  numbers = { "t_start", "t_end", "mean_velocity", "height", "z0",
              "mean_rke_kJ", "friction", "production_decay", "slip" } }))

print("Vallee de la Sionne velocity profiles (the paper's Table 1)")
print("data: " .. options.data)
for _, line in ipairs(info.comments) do print("  " .. line) end
print(format("law: S = b N + m gdot - 2 sqrt(m q R), m = %g Pa s, rho = %g "
             .. "kg/m^3, g = %g m/s^2, R = R0 exp(-z/z0)", VISCOSITY,
             DENSITY, GRAVITY))
print(format("assumed slope angle (not in the paper): %g deg", options.angle))
print()

-- The share of the velocity gain u(h) - u0 that happens in the upper half
-- of the layer: 1/4 for a Newtonian fluid, 0 for a rigid plug riding on a
-- sheared base; "plug-like" profiles have a few percent.
local function upper_half_share(p, height, slip)
  return (p.surface_velocity - p:at(height / 2)) / (p.surface_velocity - slip)
end

local results = { assumed_angle = options.angle, rows = {}, files = {} }
local profiles, labels = {}, {}

for i, row in ipairs(rows) do
  local height, depth = row.height, row.z0
  local mean_rke_given = row.mean_rke_kJ * 1000         -- kJ/m^3 -> J/m^3
  local rheology = ava.buser_bartelt{ friction = row.friction,
                                      viscosity = VISCOSITY,
                                      production_decay = row.production_decay }
  local rke = ava.rke.exponential{ mean = mean_rke_given, depth = depth }
  local function slope(angle)
    return ava.slope{ angle = angle, height = height, density = DENSITY,
                      gravity = GRAVITY }
  end
  local function solve(angle)
    return assert(ava.solve{ slope = slope(angle), rheology = rheology,
                             rke = rke, slip = row.slip,
                             points = options.points, policy = "clip" })
  end

  local assumed = solve(options.angle)
  local angle = assert(ava.calibrate_angle{
    slope = slope(options.angle), rheology = rheology, rke = rke,
    slip = row.slip, mean_velocity = row.mean_velocity, policy = "clip",
    points = options.points })
  local calibrated = solve(angle)

  local label = format("%s [%g, %g] s", row.avalanche, row.t_start, row.t_end)
  local z0_over_h = depth / height
  local r = {
    avalanche = row.avalanche, label = label,
    time = format("%g-%g", row.t_start, row.t_end),
    t_start = row.t_start, t_end = row.t_end, height = height,
    friction = row.friction, production_decay = row.production_decay,
    depth = depth, slip = row.slip, z0_over_h = z0_over_h,
    mean_velocity_given = row.mean_velocity,
    mean_velocity_assumed = assumed.mean_velocity,
    surface_velocity_assumed = assumed.surface_velocity,
    mean_velocity_error = assumed.mean_velocity / row.mean_velocity - 1,
    calibrated_angle = angle,
    mean_velocity_calibrated = calibrated.mean_velocity,
    mean_rke_given = mean_rke_given,
    mean_rke_computed = calibrated.mean_rke,
    surface_velocity = calibrated.surface_velocity,
    surface_factor = calibrated.surface_factor,
    basal_shear_rate = calibrated.basal_shear_rate,
    upper_half_share = upper_half_share(calibrated, height, row.slip),
    plug_thickness = calibrated.plug_thickness,
    friction_angle = math.deg(math.atan(row.friction)),
    plug_like = z0_over_h < 0.1,        -- the paper's criterion (Fig. 9)
  }
  r.angle_margin = angle - r.friction_angle
  results.rows[i] = r
  profiles[i], labels[i] = calibrated, label
end

print(ava.compare.format_table{
  title = format("Given against computed (U_m at %g deg, and the angle that "
                 .. "reproduces the table's U_m)", options.angle),
  rows = results.rows,
  columns = {
    { key = "avalanche" },
    { key = "time", title = "behind\nfront", unit = "s" },
    { key = "height", title = "h", unit = "m", format = "%.2f" },
    { key = "mean_velocity_given", title = "U_m\ngiven", unit = "m/s",
      format = "%.1f" },
    { key = "mean_velocity_assumed",
      title = format("U_m at\n%g deg", options.angle), unit = "m/s",
      format = "%.3f" },
    { key = "mean_velocity_error", title = "differ-\nence", unit = "%",
      value = function(r) return 100 * r.mean_velocity_error end,
      format = "%+.1f" },
    { key = "calibrated_angle", title = "calibrated\nangle", unit = "deg",
      format = "%.3f" },
    { key = "mean_velocity_calibrated", title = "U_m at\ncalibrated",
      unit = "m/s", format = "%.6f" },
    { key = "mean_rke_given", title = "R_m\ngiven", unit = "J/m^3",
      format = "%.0f" },
    { key = "mean_rke_computed", title = "R_m\ncomputed", unit = "J/m^3",
      format = "%.3f" },
  },
})
print()
print(ava.compare.format_table{
  title = "Profile shape at the calibrated angle",
  rows = results.rows,
  columns = {
    { key = "avalanche" },
    { key = "time", title = "behind\nfront", unit = "s" },
    { key = "z0_over_h", title = "z0/h", unit = "-", format = "%.3f" },
    { key = "surface_velocity", title = "surface\nvelocity", unit = "m/s",
      format = "%.2f" },
    { key = "surface_factor", title = "u(h)/U_m", unit = "-",
      format = "%.3f" },
    { key = "upper_half_share", title = "gain in\nupper half", unit = "-",
      format = "%.3f" },
    { key = "plug_thickness", title = "plug\nthickness", unit = "m",
      format = "%.3f" },
    { key = "plug_like", title = "plug-like\n(z0/h<0.1)" },
    { key = "friction_angle", title = "atan(b)", unit = "deg",
      format = "%.3f" },
    { key = "angle_margin", title = "angle -\natan(b)", unit = "deg",
      format = "%.3f" },
  },
})
print()

---------------------------------------------------------------------------
-- Files: the table as CSV, and the plots.

if options.plot ~= "no" then
  os.execute("mkdir -p '" .. options.out:gsub("'", "'\\''") .. "'")
end
local table_file = options.out .. "/vdls_table1.csv"
if options.plot ~= "no" then
  local columns = { "avalanche", "t_start", "t_end", "height", "depth",
                    "z0_over_h", "friction", "production_decay", "slip",
                    "mean_velocity_given", "mean_velocity_assumed",
                    "calibrated_angle", "mean_velocity_calibrated",
                    "mean_rke_given", "mean_rke_computed", "surface_velocity",
                    "upper_half_share", "plug_thickness", "friction_angle" }
  assert(csv.write(table_file, results.rows, { columns = columns, comments = {
    "Table 1 of the paper recomputed by avashear (scenarios/vdls_table1.lua)",
    format("assumed angle %g deg; velocities m/s, heights m, R J/m^3, "
           .. "angles deg", options.angle) } }))
  results.files.table = table_file
  print("table:  " .. table_file)

  local measured = assert(ava.plot{
    file = options.out .. "/vdls_table1_u.png", labels = labels,
    title = "Vallee de la Sionne profiles at the calibrated angles",
    table.unpack(profiles) })
  local shape = assert(ava.plot{
    file = options.out .. "/vdls_table1_shape.png", labels = labels,
    normalise = true,
    title = "Shape: front (z0/h ~ 0.5) to tail (z0/h < 0.1)",
    table.unpack(profiles) })
  results.files.velocity_plot, results.files.shape_plot = measured.file,
                                                          shape.file
  print(tostring(measured))
  print(tostring(shape))
  if options.plot == "text" then
    ava.plot{ labels = labels, normalise = true, table.unpack(profiles) }
  end
end

return results
