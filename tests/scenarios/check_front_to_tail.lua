-- Checks scenarios/front_to_tail.lua: the fit of R_m(t) against a fit done
-- here another way from the paper's numbers, Fig. 9 and eq. 52 along the
-- sequence, and every U_m against the closed form.
--
--   lua5.4 check_front_to_tail.lua REPO_ROOT OUT_DIR [CMODULE_DIR]
-- (CMODULE_DIR: the folder with avashear/core.so, else LUA_CPATH is used)

local root, out = assert(arg[1], "repository root"), assert(arg[2], "out dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root, arg[3])

local results = check.run_scenario(root, "front_to_tail", "out=" .. out)
local rows, fit = results.rows, results.fit

-- (t_start, t_end, R_m [kJ/m^3], q [1/s]) of Table 1, typed in from the paper.
local paper = {
  { 44.8, 44.9, 0.70, 1.0737 }, { 55, 57, 0.04, 1.0336 },
  { 2.1, 5.4, 7.74, 0.7708 }, { 32.4, 33.15, 1.20, 0.8818 },
  { 40.4, 42.5, 0.39, 0.7271 }, { 72, 74, 0.15, 0.8424 },
}

check.it("R_m(t) fit: the normal equations of ln R_m = a + s t agree",
         function()
  -- [n, St; St, Stt] [a; s] = [Sy; Sty], solved by Cramer's rule.
  local n, St, Stt, Sy, Sty = 0, 0, 0, 0, 0
  for _, row in ipairs(paper) do
    local t, y = 0.5 * (row[1] + row[2]), math.log(row[3] * 1000)
    n, St, Stt, Sy, Sty = n + 1, St + t, Stt + t * t, Sy + y, Sty + t * y
  end
  local det = n * Stt - St * St
  local a, s = (Sy * Stt - St * Sty) / det, (n * Sty - St * Sy) / det
  check.close(fit.base, math.exp(a), 1e-9, 0, "A [J/m^3]")
  check.close(fit.time_scale, -1 / s, 1e-9, 0, "T [s]")
  check.equal(fit.points, 6, "points")
end)

check.it("q is the mean of the table's q", function()
  local sum = 0
  for _, row in ipairs(paper) do sum = sum + row[4] end
  check.close(results.production_decay, sum / #paper, 1e-12)
end)

check.it("fifteen times, 0 to 70 s", function()
  check.equal(#rows, 15, "rows")
  check.equal(rows[1].time, 0, "first")
  check.equal(rows[15].time, 70, "last")
end)

check.it("Fig. 9 and eq. 52 along the sequence, R_m as fitted", function()
  for _, r in ipairs(rows) do
    local Rm = fit.base * math.exp(-r.time / fit.time_scale)
    check.close(r.z0_over_h, 0.52 * math.exp(-0.05 * r.time), 1e-12, 0,
                "z0/h at t = " .. r.time)
    check.close(r.friction, 0.32 * math.exp(-Rm / 10e3), 1e-12, 0,
                "b at t = " .. r.time)
    check.close(r.mean_rke, Rm, 1e-8, 0, "computed R_m at t = " .. r.time)
  end
end)

check.it("U_m and u(h) in closed form at every time", function()
  local phi, h = math.rad(results.angle), results.height
  local m, q = results.viscosity, results.production_decay
  for _, r in ipairs(rows) do
    local C = results.density * results.gravity
              * (math.sin(phi) - r.friction * math.cos(phi))
    check.truthy(C > 0, "tan(phi) > b at t = " .. r.time)
    local depth = r.z0_over_h * h
    local base = r.mean_rke_fit * h / (depth * (1 - math.exp(-h / depth)))
    local k, l = 2 * math.sqrt(q * base / m), 2 * depth
    local e = math.exp(-h / l)
    check.close(r.mean_velocity,
                C * h ^ 2 / (3 * m) + k * l * (1 - (l / h) * (1 - e)), 1e-8, 0,
                "U_m at t = " .. r.time)
    check.close(r.surface_velocity, C * h ^ 2 / (2 * m) + k * l * (1 - e),
                1e-8, 0, "u(h) at t = " .. r.time)
  end
end)

check.it("front to tail: U_m falls, the shape flattens", function()
  for i = 2, #rows do
    check.truthy(rows[i].mean_velocity < rows[i - 1].mean_velocity,
                 "U_m decreasing at t = " .. rows[i].time)
  end
  check.truthy(rows[1].mean_velocity / rows[#rows].mean_velocity > 10,
               "more than a factor 10 from front to tail")
  check.truthy(rows[1].surface_factor > 1.5, "front: u(h)/U_m above 3/2")
  check.truthy(rows[#rows].surface_factor < 1.2, "tail: u(h)/U_m below 1.2")
  for _, r in ipairs(rows) do
    check.close(r.plug_thickness, 0, 0, 1e-12, "plug at t = " .. r.time)
  end
end)

check.it("plots written with script and data", function()
  for _, stem in ipairs{ "front_to_tail_u", "front_to_tail_shape" } do
    check.picture(out .. "/" .. stem .. ".png", "png")
    check.truthy(check.file_exists(out .. "/" .. stem .. ".gp"), ".gp")
    check.truthy(check.file_exists(out .. "/" .. stem .. ".dat"), ".dat")
  end
  check.no_temp_files(out)
end)

os.exit(check.finish())
