-- Checks scenarios/vdls_table1.lua against the paper's Table 1 (typed in
-- here from the paper, independently of data/vdls_table1.csv) and against
-- the closed-form profile of the paper's law with exponential R.
--
--   lua5.4 check_vdls_table1.lua REPO_ROOT OUT_DIR [CMODULE_DIR]
-- (CMODULE_DIR: the folder with avashear/core.so, else LUA_CPATH is used)

local root, out = assert(arg[1], "repository root"), assert(arg[2], "out dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root, arg[3])

os.execute("rm -rf '" .. out .. "'")     -- the scenario must create it
local results = check.run_scenario(root, "vdls_table1", "out=" .. out)

-- Table 1: avalanche, interval [s], U_m [m/s], h [m], z0 [m], R_m [kJ/m^3],
-- b [-], q [1/s].
local paper = {
  { 7226, 44.8, 44.9, 5.4, 2.40, 0.240, 0.70, 0.2554, 1.0737 },
  { 7226, 55, 57, 1.0, 2.40, 0.135, 0.04, 0.3214, 1.0336 },
  { 816, 2.1, 5.4, 30.9, 3.50, 1.500, 7.74, 0.1607, 0.7708 },
  { 816, 32.4, 33.15, 5.4, 2.50, 0.100, 1.20, 0.2916, 0.8818 },
  { 816, 40.4, 42.5, 1.9, 1.60, 0.090, 0.39, 0.3046, 0.7271 },
  { 8448, 72, 74, 2.6, 3.30, 0.034, 0.15, 0.3148, 0.8424 },
}
local VISCOSITY, DENSITY, GRAVITY = 200, 350, 9.81

-- Where S > b N everywhere (tan phi > b), gdot = (S - b N)/m + 2 sqrt(q R/m)
-- with R = R0 exp(-z/z0), so with l = 2 z0, k = 2 sqrt(q R0/m) and
-- C = rho g (sin phi - b cos phi):
--   u(z) = u0 + (C/m)(h z - z^2/2) + k l (1 - exp(-z/l))
-- and U_m, u(h), gdot(0) follow in closed form.
local function closed_form(angle, height, depth, mean_rke, friction, q, slip)
  local phi = math.rad(angle)
  local C = DENSITY * GRAVITY * (math.sin(phi) - friction * math.cos(phi))
  assert(C > 0, "closed form needs tan(phi) > b")
  local base = mean_rke * height / (depth * (1 - math.exp(-height / depth)))
  local k, l = 2 * math.sqrt(q * base / VISCOSITY), 2 * depth
  local e = math.exp(-height / l)
  return {
    mean_velocity = slip + C * height ^ 2 / (3 * VISCOSITY)
                    + k * l * (1 - (l / height) * (1 - e)),
    surface_velocity = slip + C * height ^ 2 / (2 * VISCOSITY) + k * l * (1 - e),
    base = base,
  }
end

check.it("six rows, in the paper's order", function()
  check.equal(#results.rows, #paper, "rows")
end)

for i, t in ipairs(paper) do
  local r = results.rows[i] or {}
  local name = string.format("%d [%g, %g] s", t[1], t[2], t[3])
  local slip = t[1] == 8448 and 1 or 0

  check.it(name .. ": the csv holds the paper's numbers", function()
    check.equal(r.avalanche, t[1], "avalanche")
    check.equal(r.t_start, t[2], "t_start")
    check.equal(r.t_end, t[3], "t_end")
    check.equal(r.mean_velocity_given, t[4], "U_m")
    check.equal(r.height, t[5], "h")
    check.equal(r.depth, t[6], "z0")
    check.close(r.mean_rke_given, t[7] * 1000, 1e-12, 0, "R_m [J/m^3]")
    check.equal(r.friction, t[8], "b")
    check.equal(r.production_decay, t[9], "q")
    check.equal(r.slip, slip, "u0")
  end)

  check.it(name .. ": the calibrated angle reproduces U_m to 1e-6 m/s",
           function()
    check.close(r.mean_velocity_calibrated, t[4], 0, 1e-6, "U_m")
  end)

  check.it(name .. ": the calibrated angle agrees with the closed form",
           function()
    check.truthy(r.calibrated_angle > math.deg(math.atan(t[8])),
                 "calibrated angle above atan(b)")
    local exact = closed_form(r.calibrated_angle, t[5], t[6], t[7] * 1000,
                              t[8], t[9], slip)
    check.close(exact.mean_velocity, t[4], 1e-8, 0, "closed-form U_m")
  end)

  check.it(name .. ": computed R_m equals the table's R_m", function()
    check.close(r.mean_rke_computed, t[7] * 1000, 1e-8, 0, "R_m")
  end)

  check.it(name .. ": U_m and u(h) at the assumed 18 deg, closed form",
           function()
    check.equal(results.assumed_angle, 18, "assumed angle")
    local exact = closed_form(18, t[5], t[6], t[7] * 1000, t[8], t[9], slip)
    check.close(r.mean_velocity_assumed, exact.mean_velocity, 1e-8, 0,
                "U_m at 18 deg")
    check.close(r.surface_velocity_assumed, exact.surface_velocity, 1e-8, 0,
                "u(h) at 18 deg")
  end)

  check.it(name .. ": z0/h, plug thickness, plug-like", function()
    check.close(r.z0_over_h, t[6] / t[5], 1e-12, 0, "z0/h")
    check.close(r.plug_thickness, 0, 0, 1e-12, "plug thickness")
    check.equal(r.plug_like, t[6] / t[5] < 0.1, "plug-like")
  end)
end

check.it("U_m at 18 deg: within 30% for every row, within 6% for five",
         function()
  local close = 0
  for _, r in ipairs(results.rows) do
    check.truthy(math.abs(r.mean_velocity_error) < 0.3, r.label .. " < 30%")
    if math.abs(r.mean_velocity_error) < 0.06 then close = close + 1 end
  end
  check.truthy(close >= 5, "five rows within 6%, got " .. close)
end)

check.it("files: table CSV and two PNG plots with their .gp and .dat",
         function()
  check.truthy(check.file_exists(out .. "/vdls_table1.csv"), "table csv")
  for _, stem in ipairs{ "vdls_table1_u", "vdls_table1_shape" } do
    check.picture(out .. "/" .. stem .. ".png", "png")
    check.truthy(check.file_exists(out .. "/" .. stem .. ".gp"), stem .. ".gp")
    check.truthy(check.file_exists(out .. "/" .. stem .. ".dat"), stem .. ".dat")
  end
  check.no_temp_files(out)
end)

check.it("the written table reads back with the same numbers", function()
  local csv = require "avashear.csv"
  local rows = assert(csv.read(out .. "/vdls_table1.csv"))
  check.equal(#rows, 6, "rows")
  for i, row in ipairs(rows) do
    check.equal(row.calibrated_angle, results.rows[i].calibrated_angle,
                "calibrated angle round trip")
  end
end)

os.exit(check.finish())
