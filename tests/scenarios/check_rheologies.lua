-- Checks scenarios/rheologies.lua against the closed-form profiles of each
-- law on an incline (physics.md 7) and the plug of the Bingham law.
--
--   lua5.4 check_rheologies.lua REPO_ROOT OUT_DIR [CMODULE_DIR]
-- (CMODULE_DIR: the folder with avashear/core.so, else LUA_CPATH is used)

local root, out = assert(arg[1], "repository root"), assert(arg[2], "out dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root, arg[3])

local results = check.run_scenario(root, "rheologies", "out=" .. out)
local P, cases = results.parameters, results.cases
local h, rho, g = results.height, results.density, results.gravity
local phi = math.rad(results.angle)
local sin, cos, tan = math.sin(phi), math.cos(phi), math.tan(phi)
local m = P.viscosity

check.it("seven laws", function() check.equal(#cases, 7, "cases") end)

check.it("Newtonian: U_m = rho g sin h^2/(3m), u(h) = 3/2 U_m", function()
  local c = rho * g * sin
  check.close(cases.Newtonian.mean_velocity, c * h ^ 2 / (3 * m), 1e-8)
  check.close(cases.Newtonian.surface_velocity, c * h ^ 2 / (2 * m), 1e-8)
  check.close(cases.Newtonian.plug_thickness, 0, 0, 1e-12, "plug")
end)

check.it("Bingham: plug thickness = a/(rho g sin phi)", function()
  check.close(cases.Bingham.plug_thickness, P.cohesion / (rho * g * sin),
              1e-8, 0, "plug")
end)

check.it("Bingham: U_m and u(h) of the sheared layer below the plug",
         function()
  local c = rho * g * sin
  local zp = h - P.cohesion / c          -- top of the sheared layer [m]
  local plug_u = c * zp ^ 2 / (2 * m)
  check.close(cases.Bingham.surface_velocity, plug_u, 1e-8, 0, "u(h)")
  check.close(cases.Bingham.mean_velocity,
              c / (m * h) * (zp ^ 3 / 3 + (h - zp) * zp ^ 2 / 2), 1e-8, 0,
              "U_m")
end)

check.it("Coulomb-viscous: U_m = rho g (sin - b cos) h^2/(3m), no plug",
         function()
  local c = rho * g * (sin - P.friction * cos)
  check.close(cases["Coulomb-viscous"].mean_velocity, c * h ^ 2 / (3 * m), 1e-8)
  check.close(cases["Coulomb-viscous"].plug_thickness, 0, 0, 1e-12, "plug")
end)

check.it("Bagnold: U_m = (2/5) sqrt(C/m) h^1.5, u(h) = (2/3) sqrt(C/m) h^1.5",
         function()
  local k = math.sqrt(rho * g * sin / P.bagnold_viscosity)
  check.close(cases.Bagnold.mean_velocity, 0.4 * k * h ^ 1.5, 1e-8, 0, "U_m")
  check.close(cases.Bagnold.surface_velocity, 2 / 3 * k * h ^ 1.5, 1e-8, 0,
              "u(h)")
end)

check.it("mu(I): constant I, gdot = I sqrt(N/rho_p)/d, Bagnold-shaped",
         function()
  local I = P.i0 * (tan - P.mu_s) / (P.mu_2 - tan)
  local k = I * math.sqrt(rho * g * cos / P.particle_density)
            / P.grain_diameter             -- gdot = k sqrt(h - z)
  check.close(cases["mu(I)"].mean_velocity, 0.4 * k * h ^ 1.5, 1e-8, 0, "U_m")
  check.close(cases["mu(I)"].surface_velocity, 2 / 3 * k * h ^ 1.5, 1e-8, 0,
              "u(h)")
end)

check.it("Buser-Bartelt, b < tan: flows to the surface, plug-like", function()
  local r = cases["Buser-Bartelt, b < tan"]
  check.close(r.plug_thickness, 0, 0, 1e-12, "plug")
  check.truthy(r.surface_factor < 1.2, "u(h)/U_m < 1.2 (plug-like)")
end)

-- With b > tan(phi) and R = R0 (1 - z/zt) below zt, the layer moves where
-- 2 sqrt(m q R) > (b cos - sin) rho g (h - z): squaring gives a quadratic
-- in the plug thickness w = h - z of the boundary.
check.it("Buser-Bartelt, b > tan (allow): plug above the R layer", function()
  local r = cases["Buser-Bartelt, b > tan"]
  local c = rho * g * (P.bb_friction_jammed * cos - sin)
  local A, zt = 4 * m * P.production_decay * P.basal_rke, P.rke_top
  local b_, c_ = A / zt, A * (h / zt - 1)         -- c^2 w^2 - b_ w + c_ = 0
  local w = 2 * c_ / (b_ + math.sqrt(b_ ^ 2 - 4 * c ^ 2 * c_))
  check.close(r.plug_thickness, w, 1e-7, 0, "plug thickness")
  check.close(r.overthin_thickness, h - w, 1e-6, 0, "m' > m thickness")
end)

check.it("plot written with script and data", function()
  check.picture(out .. "/rheologies.png", "png")
  check.truthy(check.file_exists(out .. "/rheologies.gp"), "rheologies.gp")
  check.truthy(check.file_exists(out .. "/rheologies.dat"), "rheologies.dat")
  check.no_temp_files(out)
end)

os.exit(check.finish())
