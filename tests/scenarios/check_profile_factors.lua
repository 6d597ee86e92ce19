-- Checks scenarios/profile_factors.lua: the shape factors of the laws with
-- closed-form profiles (physics.md 7) and of the Vallee de la Sionne rows.
--
--   lua5.4 check_profile_factors.lua REPO_ROOT OUT_DIR [CMODULE_DIR]
-- (CMODULE_DIR: the folder with avashear/core.so, else LUA_CPATH is used)

local root = assert(arg[1], "repository root")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root, arg[3])

local results = check.run_scenario(root, "profile_factors")
local rows = results.rows

local function factors(name, surface, shear, momentum, tol)
  local r = rows[name]
  check.truthy(r, "a row " .. name)
  check.close(r.surface_factor, surface, tol, 0, name .. " u(h)/U_m")
  check.close(r.shear_factor, shear, tol, 0, name .. " gdot(0) h/U_m")
  check.close(r.momentum_factor, momentum, tol, 0, name .. " <u^2>/U_m^2")
end

check.it("twelve profiles", function() check.equal(#rows, 12, "rows") end)

check.it("Newtonian: 3/2, 3, 6/5 to 1e-8", function()
  factors("Newtonian", 3 / 2, 3, 6 / 5, 1e-8)
end)

check.it("Coulomb-viscous: the Newtonian factors, 3/2, 3, 6/5", function()
  factors("Coulomb-viscous", 3 / 2, 3, 6 / 5, 1e-8)
end)

check.it("Bagnold: 5/3, 5/2, 5/4 to 1e-8", function()
  factors("Bagnold", 5 / 3, 5 / 2, 5 / 4, 1e-8)
end)

check.it("mu(I): the Bagnold factors, 5/3, 5/2, 5/4", function()
  factors("mu(I)", 5 / 3, 5 / 2, 5 / 4, 1e-8)
end)

-- Bingham: sheared below zp = h - a/(rho g sin phi), u ~ zp z - z^2/2 there
-- and zp^2/2 in the plug (in units of rho g sin phi / m).
check.it("Bingham: factors of the sheared layer plus plug", function()
  local h = 1.0
  local zp = h - 500 / (350 * 9.81 * math.sin(math.rad(25)))
  local mean = (zp ^ 3 / 3 + (h - zp) * zp ^ 2 / 2) / h
  local square = (2 * zp ^ 5 / 15 + (h - zp) * zp ^ 4 / 4) / h
  factors("Bingham", zp ^ 2 / 2 / mean, zp * h / mean, square / mean ^ 2, 1e-8)
end)

check.it("closure ratios are the factors over 3, 5/2 and 6/5", function()
  for _, r in ipairs(rows) do
    check.close(r.shear_vs_newtonian, r.shear_factor / 3, 1e-12, 0, r.name)
    check.close(r.shear_vs_bagnold, r.shear_factor / 2.5, 1e-12, 0, r.name)
    check.close(r.momentum_vs_newtonian, r.momentum_factor / 1.2, 1e-12, 0,
                r.name)
  end
end)

-- The VdlS rows at 18 deg: gdot(0) = C h/m + 2 sqrt(q R0/m), U_m as in
-- check_vdls_table1.lua.
check.it("VdlS rows: shear factor in closed form", function()
  local paper = {
    { "VdlS 7226 [44.8, 44.9] s", 2.40, 0.240, 700, 0.2554, 1.0737, 0 },
    { "VdlS 7226 [55, 57] s", 2.40, 0.135, 40, 0.3214, 1.0336, 0 },
    { "VdlS 816 [2.1, 5.4] s", 3.50, 1.500, 7740, 0.1607, 0.7708, 0 },
    { "VdlS 816 [32.4, 33.15] s", 2.50, 0.100, 1200, 0.2916, 0.8818, 0 },
    { "VdlS 816 [40.4, 42.5] s", 1.60, 0.090, 390, 0.3046, 0.7271, 0 },
    { "VdlS 8448 [72, 74] s", 3.30, 0.034, 150, 0.3148, 0.8424, 1 },
  }
  local phi, m = math.rad(18), 200
  for _, t in ipairs(paper) do
    local name, h, z0, Rm, b, q, u0 = table.unpack(t)
    local C = 350 * 9.81 * (math.sin(phi) - b * math.cos(phi))
    local R0 = Rm * h / (z0 * (1 - math.exp(-h / z0)))
    local k, l = 2 * math.sqrt(q * R0 / m), 2 * z0
    local mean = u0 + C * h ^ 2 / (3 * m)
                 + k * l * (1 - (l / h) * (1 - math.exp(-h / l)))
    check.truthy(rows[name], "a row " .. name)
    check.close(rows[name].shear_factor, (C * h / m + k) * h / mean, 1e-8, 0,
                name)
  end
end)

check.it("R at the bed: the fits shear far faster than 3 U_m/h", function()
  check.truthy(rows["VdlS 8448 [72, 74] s"].shear_vs_newtonian > 5,
               "8448 tail: more than 5 times 3 U_m/h")
  check.truthy(rows["VdlS 816 [32.4, 33.15] s"].momentum_factor < 1.1,
               "816 interior: momentum factor below 1.1")
end)

os.exit(check.finish())
