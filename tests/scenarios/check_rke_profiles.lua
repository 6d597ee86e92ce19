-- Checks scenarios/rke_profiles.lua: the prescribed R profiles against the
-- closed forms of the paper's law where S > b N everywhere, the local
-- balance against its exact solution, and the diffusive one against its
-- integral energy balance.
--
--   lua5.4 check_rke_profiles.lua REPO_ROOT OUT_DIR [CMODULE_DIR]
-- (CMODULE_DIR: the folder with avashear/core.so, else LUA_CPATH is used)

local root, out = assert(arg[1], "repository root"), assert(arg[2], "out dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root, arg[3])

local results = check.run_scenario(root, "rke_profiles", "out=" .. out)
local P, cases, mean = results.parameters, results.cases, results.mean_rke
local h, m = P.height, P.viscosity
local phi = math.rad(P.angle)
local q = P.beta / (1 - P.alpha)                     -- [1/s]
local drive = P.density * P.gravity * math.sin(phi)  -- dS/dz magnitude [Pa/m]
local C = P.density * P.gravity * (math.sin(phi) - P.friction * math.cos(phi))
local newtonian_part = C * h ^ 2 / (3 * m)           -- U_m without R [m/s]

-- U_m of exponential R with mean R_m and depth z0 (see check_vdls_table1).
local function exponential_mean_velocity(depth)
  local base = mean * h / (depth * (1 - math.exp(-h / depth)))
  local k, l = 2 * math.sqrt(q * base / m), 2 * depth
  return newtonian_part + k * l * (1 - (l / h) * (1 - math.exp(-h / l)))
end

check.it("eleven cases", function() check.equal(#cases, 11, "cases") end)

check.it("prescribed profiles all have R_m = 300 J/m^3", function()
  for _, name in ipairs{ "constant", "exponential z0=0.05", "exponential z0=0.1",
                         "exponential z0=0.2", "exponential z0=0.5", "linear",
                         "table (0 above 0.2 m)", "fn (band at 0.6 m)" } do
    check.close(cases[name].mean_rke, mean, 1e-8, 0, name .. " R_m")
  end
  check.close(cases.none.mean_rke, 0, 0, 1e-12, "none R_m")
end)

check.it("none: Coulomb-viscous U_m and Newtonian half-gain height",
         function()
  check.close(cases.none.mean_velocity, newtonian_part, 1e-8)
  check.close(cases.none.half_gain, 1 - 1 / math.sqrt(2), 0, 1e-3,
              "half-gain height")
end)

check.it("constant R adds a uniform shear rate 2 sqrt(q R/m)", function()
  local extra = 2 * math.sqrt(q * mean / m)
  check.close(cases.constant.mean_velocity, newtonian_part + extra * h / 2,
              1e-8)
  check.close(cases.constant.surface_velocity,
              C * h ^ 2 / (2 * m) + extra * h, 1e-8)
end)

check.it("exponential R: U_m in closed form, for the cases and the sweep",
         function()
  for _, depth in ipairs{ 0.05, 0.1, 0.2, 0.5 } do
    local name = "exponential z0=" .. depth
    check.close(cases[name].mean_velocity, exponential_mean_velocity(depth),
                1e-8, 0, name)
  end
  for _, row in ipairs(results.sweep) do
    check.close(row.mean_velocity, exponential_mean_velocity(row.depth), 1e-8,
                0, "sweep z0=" .. row.depth)
  end
end)

check.it("linear R from 2 R_m to 0: U_m = C h^2/(3m) + (4/5) sqrt(q R0/m) h",
         function()
  local extra = 0.8 * math.sqrt(q * 2 * mean / m) * h
  check.close(cases.linear.mean_velocity, newtonian_part + extra, 1e-8)
end)

check.it("R at the bed concentrates the shear", function()
  check.truthy(cases["table (0 above 0.2 m)"].half_gain < 0.15,
               "table: half the velocity gained below 0.15 h")
  check.truthy(cases["exponential z0=0.05"].half_gain < 0.15,
               "z0 = 0.05 m: half the velocity gained below 0.15 h")
  check.truthy(cases["fn (band at 0.6 m)"].half_gain > 0.5,
               "band at 0.6 h: half the velocity gained above 0.5 h")
end)

-- Local balance R = (alpha/beta) S gdot: gdot = k (h - z) solves it exactly,
-- with sqrt(k) the positive root of m x^2 - 2 B x - C = 0,
-- B = sqrt(m q (alpha/beta) rho g sin phi).
check.it("balance: exact Newtonian-shaped solution", function()
  local B = math.sqrt(m * q * (P.alpha / P.beta) * drive)
  local x = (B + math.sqrt(B * B + m * C)) / m
  local k = x * x                                   -- [1/(m s)]
  check.close(cases.balance.mean_velocity, k * h ^ 2 / 3, 1e-6, 0, "U_m")
  check.close(cases.balance.mean_rke, (P.alpha / P.beta) * drive * k * h ^ 2 / 3,
              1e-6, 0, "R_m")
  check.close(cases.balance.surface_factor, 1.5, 1e-6, 0, "u(h)/U_m")
end)

-- Diffusive with insulated bed and surface: integrating eq. 28 over the
-- depth leaves beta R_m h = alpha int S gdot dz.
check.it("diffusive: production equals decay over the depth", function()
  local r = cases.diffusive
  check.close(P.beta * r.mean_rke * h, P.alpha * r.dissipation, 1e-4, 0,
              "beta R_m h against alpha int S gdot")
end)

check.it("plot written with script and data", function()
  check.picture(out .. "/rke_profiles.png", "png")
  check.truthy(check.file_exists(out .. "/rke_profiles.gp"), ".gp")
  check.truthy(check.file_exists(out .. "/rke_profiles.dat"), ".dat")
  check.no_temp_files(out)
end)

os.exit(check.finish())
