-- tests/lua/column_spec.lua: ava.column (options, initial state, the run and its series, the
-- physics against closed forms and ava.solve, progress and Ctrl-C), ava.plot of snapshots, and
-- the scenario front_to_tail_dynamic.

local ava = require "avashear"
local csv = require "avashear.csv"

local RHO, G = 350, 9.81
local phi, h, m = 18, 2.4, 200
local s = ava.slope { angle = phi, height = h }
local newtonian = ava.newtonian { viscosity = m }
local Gs = RHO * G * math.sin(math.rad(phi))

local here = debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local root = here .. "../../"
local lua = arg[-1] or "lua5.4"

local function with(t, extra)
  local o = {}
  for k, v in pairs(t) do o[k] = v end
  for k, v in pairs(extra or {}) do o[k] = v end
  return o
end
local base = { slope = s, rheology = newtonian, duration = 1 }

-- A layer at rest that stays at rest: the friction exceeds tan(phi).
local rigid = ava.coulomb_viscous { friction = 0.6, viscosity = m }

local function tmpdir()
  local d = os.tmpname()
  os.remove(d)
  assert(os.execute("mkdir -p '" .. d .. "'"))
  return d
end

local function lua_env()
  return ("LUA_PATH=%q LUA_CPATH=%q "):format(package.path, package.cpath)
end

describe("ava.column options", function()
  it("refuses an unknown option with the nearest name", function()
    expect_equal(error_of(ava.column, with(base, { diffusivty = 1 })),
                 "ava.column: unknown option 'diffusivty' (did you mean 'diffusivity'?)")
    expect_equal(error_of(ava.column, with(base, { initial = { uu = 1 } })),
                 "ava.column: initial: unknown option 'uu' (did you mean 'u'?)")
    expect_equal(error_of(ava.column, with(base, { heat_top = { temp = 1 } })),
                 "ava.column: heat_top: unknown option 'temp' (options: flux, value)")
  end)

  it("names missing options with their units", function()
    expect_equal(error_of(ava.column, { slope = s, rheology = newtonian }),
                 "ava.column: missing option 'duration' (simulated time, s)")
    expect_equal(error_of(ava.column, with(base, { basal = { friction = 0.3 } })),
                 "ava.column: basal: missing 'viscosity' (k_b: basal viscous drag, Pa s/m)")
  end)

  it("refuses values out of range, with the value, the range and the units", function()
    expect_equal(error_of(ava.column, with(base, { duration = -1 })),
                 "ava.column: duration = -1 s is outside [1e-12, 1e+12] s")
    expect_equal(error_of(ava.column, with(base, { diffusivity = -1 })),
                 "ava.column: diffusivity = -1 m^2/s is outside [0, inf) m^2/s")
    expect_equal(error_of(ava.column, with(base, { alpha = 1.5 })),
                 "ava.column: alpha = 1.5 is outside [0, 1)")
    expect_equal(error_of(ava.column, with(base, { basal = { viscosity = 0 } })),
                 "ava.column: basal.viscosity = 0 Pa s/m is outside [1e-12, 1e+12] Pa s/m")
    expect_equal(error_of(ava.column, with(base, { diffusivity = 1e300 })),
                 "ava.column: diffusivity = 1e+300 m^2/s is outside 0 or [1e-12, 1e+12] m^2/s")
    expect_equal(error_of(ava.column, with(base, { cells = 2 })),
                 "ava.column: cells = 2 is outside [4, 1000000]")
    expect_equal(error_of(ava.column, with(base, { initial = { rke = -1 } })),
                 "ava.column: initial.rke[1] = -1 J/m^3 is outside [0, 1e+12] J/m^3")
  end)

  it("checks types, inside the nested tables too", function()
    expect_equal(error_of(ava.column, with(base, { initial = { u = "fast" } })),
                 "ava.column: initial.u must be a profile (ava.solve), or a function, or a number "
                 .. "(m/s), got string 'fast'")
    expect_equal(error_of(ava.column, with(base, { heat_top = { value = "x" } })),
                 "ava.column: heat_top.value must be a number (K), got string 'x'")
    expect_equal(error_of(ava.column, with(base, { rke_base = { value = "x" } })),
                 "ava.column: rke_base.value must be a number (J/m^3), got string 'x'")
    expect_equal(error_of(ava.column, with(base, { progress = 1 })),
                 "ava.column: progress must be a boolean, or a function, got number")
    expect_equal(error_of(ava.column, with(base, { policy = "cut" })),
                 "ava.column: policy = 'cut' is not one of 'clip', 'allow', 'error'")
    expect_equal(error_of(ava.column, with(base, { basal = { viscosity = 1 }, slip = 1 })),
                 "ava.column: give slip (u(0) fixed) or basal (a friction law at the base), not both")
  end)

  it("reports errors at the caller's line", function()
    local ok, err = pcall(function()
      local run = ava.column(with(base, { duration = -1 }))   -- not a tail call
      return run
    end)
    expect_true(not ok)
    expect_match(err, "^[^\n]*column_spec%.lua:%d+: ava%.column: duration")
  end)

  it("keeps alpha and beta consistent with the law's production_decay q", function()
    local q = 0.77
    local law = ava.buser_bartelt { friction = 0.16, viscosity = m, production_decay = q }
    local b = { slope = s, rheology = law, duration = 0.1, cells = 8 }
    expect_equal(error_of(ava.column, b),
                 "ava.column: give alpha or beta: the rheology's production_decay q = 0.77 1/s "
                 .. "fixes only beta/(1 - alpha)")
    expect_match(error_of(ava.column, with(b, { alpha = 0.5, beta = 0.5 })),
                 "^ava%.column: beta/%(1 %- alpha%) = 1 1/s %(alpha = 0%.5, beta = 0%.5 1/s%) differs "
                 .. "from the rheology's production_decay q = 0%.77 1/s")
    expect_match(error_of(ava.column, with(b, { beta = 0.9 })),
                 "^ava%.column: beta = 0%.9 1/s is outside %[0, q%] = %[0, 0%.77%] 1/s")
    local run = ava.column(with(b, { beta = 0.7 }))
    expect_close(run.problem.alpha, 1 - 0.7 / q, 1e-15)
    run = ava.column(with(b, { alpha = 0.2 }))
    expect_close(run.problem.beta, q * 0.8, 1e-15)
    run = ava.column(with(b, { alpha = 0.2, beta = q * 0.8 }))
    expect_close(run.problem.beta, q * 0.8, 1e-15)
    -- a law made with alpha and beta lends them
    local law2 = ava.buser_bartelt { friction = 0.16, viscosity = m, alpha = 0.3, beta = 0.5 }
    run = ava.column { slope = s, rheology = law2, duration = 0.1, cells = 8 }
    expect_equal(run.problem.alpha, 0.3)
    expect_equal(run.problem.beta, 0.5)
    -- a law without thinning leaves R passive: alpha, beta default to 0
    run = ava.column(with(base, { cells = 8 }))
    expect_equal(run.problem.alpha, 0)
    expect_equal(run.problem.beta, 0)
  end)

  it("is documented with units, and the help data carries the engine's defaults", function()
    local spec = ava._options.column
    local byname = {}
    for _, o in ipairs(spec.options) do byname[o.name] = o end
    expect_equal(byname.cells.default, 200)
    expect_equal(byname.tolerance.default, 1e-4)
    expect_equal(byname.heat_capacity.default, 2100)
    expect_equal(byname.policy.default, "clip")
    expect_equal(byname.duration.unit, "s")
    expect_equal(byname.diffusivity.unit, "m^2/s")
    expect_true(byname.duration.required, "duration required")
    local units = {}
    for _, f in ipairs(ava._options.Column.arrays) do units[f.name] = f.unit end
    expect_equal(units.time, "s")
    expect_equal(units.mean_velocity, "m/s")
    expect_equal(units.mean_rke, "J/m^3")
    expect_equal(units.residual, "J/m^2")
    expect_equal(units.gravity_work, "J/m^2")
  end)
end)

describe("ava.column initial state", function()
  local M = 20
  local b = with(base, { cells = M, duration = 0.01, output_every = 0.01 })

  it("starts at rest with R = 0 by default", function()
    local first = ava.column(b):snapshot(1)
    for j = 1, M + 1 do expect_equal(first.u[j], 0) end
    for j = 1, M do expect_equal(first.rke[j], 0) end
    expect_equal(first.time, 0)
  end)

  it("takes u as a number, at every node but the base (u(0) = slip)", function()
    local first = ava.column(with(b, { initial = { u = 2 }, slip = 0.5 })):snapshot(1)
    expect_equal(first.u[1], 0.5)
    for j = 2, M + 1 do expect_equal(first.u[j], 2) end
  end)

  it("takes u as a function of z at the nodes and R as one at the centres", function()
    local run = ava.column(with(b, { initial = { u = function(z) return 3 * z end,
                                                 rke = function(z) return 100 + z end } }))
    local first = run:snapshot(1)
    expect_equal(#first.z, M + 1)
    expect_equal(#first.z_centres, M)
    for j = 2, M + 1 do expect_close(first.u[j], 3 * first.z[j], 1e-15) end
    for j = 1, M do
      expect_close(first.z_centres[j], h * (j - 0.5) / M, 1e-15)
      expect_close(first.rke[j], 100 + first.z_centres[j], 1e-15)
    end
  end)

  it("evaluates a steady profile at the nodes (p:at)", function()
    local p = ava.solve { slope = s, rheology = newtonian }
    local first = ava.column(with(b, { initial = { u = p } })):snapshot(1)
    for j = 1, M + 1 do expect_close(first.u[j], p:at(first.z[j]), 1e-15, 1e-15) end
    expect_equal(error_of(ava.column, with(b, {
      initial = { u = ava.solve { slope = ava.slope { angle = phi, height = 3 }, rheology = newtonian } } })),
      "ava.column: initial.u is a profile of height 3 m, but the slope's height is 2.4 m")
  end)

  it("evaluates R assumptions at the centres, and solves self-consistent ones", function()
    local R = ava.rke.exponential { mean = 700, depth = 0.5 }
    local R0 = 700 / ((0.5 / h) * (1 - math.exp(-h / 0.5)))
    local first = ava.column(with(b, { initial = { rke = R } })):snapshot(1)
    for j = 1, M do
      expect_close(first.rke[j], R0 * math.exp(-first.z_centres[j] / 0.5), 1e-12)
    end
    first = ava.column(with(b, { initial = { rke = ava.rke.fn(function(z) return 5 * z end) } })):snapshot(1)
    for j = 1, M do expect_close(first.rke[j], 5 * first.z_centres[j], 1e-15) end
    -- balance: R = (alpha/beta) S gdot, solved with the column's law
    local law = ava.buser_bartelt { friction = 0.1, viscosity = m, alpha = 0.2, beta = 0.8 }
    local bal = ava.rke.balance { alpha = 0.2, beta = 0.8 }
    local run = ava.column { slope = s, rheology = law, cells = M, duration = 0.01,
                             output_every = 0.01, initial = { rke = bal } }
    first = run:snapshot(1)
    local heights = { 0 }
    for j = 1, M do heights[j + 1] = first.z_centres[j] end
    local p = ava.solve { slope = s, rheology = law, rke = bal, points = 401 }
    for j = 1, M do
      local z = first.z_centres[j]
      local k = z / h * 400 + 1
      local lo = math.floor(k)
      local Rp = p.rke[lo] + (k - lo) * (p.rke[lo + 1] - p.rke[lo])
      expect_close(first.rke[j], Rp, 2e-3)
    end
    expect_true(first.mean_rke > 0, "R from the balance")
  end)

  it("takes R from the profile's own assumption when u is a profile", function()
    local R = ava.rke.exponential { mean = 700, depth = 0.5 }
    local law = ava.buser_bartelt { friction = 0.1, viscosity = m, alpha = 0.2, beta = 0.8 }
    local p = ava.solve { slope = s, rheology = law, rke = R }
    local a = ava.column { slope = s, rheology = law, cells = M, duration = 0.01,
                           output_every = 0.01, initial = { u = p } }:snapshot(1)
    local c = ava.column { slope = s, rheology = law, cells = M, duration = 0.01,
                           output_every = 0.01, initial = { u = p, rke = R } }:snapshot(1)
    for j = 1, M do expect_equal(a.rke[j], c.rke[j]) end
    expect_close(a.mean_rke, 700, 1e-2)
  end)

  it("reports a function that returns something else", function()
    expect_equal(error_of(ava.column, with(b, { initial = { u = function() return "x" end } })),
                 "ava.column: initial.u(z = 0 m) returned string, expected a number (m/s)")
    local ok, err = pcall(ava.column, with(b, { initial = { rke = function() error("boom") end } }))
    expect_true(not ok)
    expect_match(err, "boom")
  end)
end)

describe("ava.column run", function()
  local run = ava.column { slope = s, rheology = newtonian, duration = 2, output_every = 0.5,
                           cells = 40 }
  local names = {}
  for _, f in ipairs(ava._options.Column.arrays) do names[#names + 1] = f.name end

  it("has every time series, one entry per sample, at output_every", function()
    expect_equal(run.status, "done")
    expect_equal(run.samples, 5)
    for _, name in ipairs(names) do
      expect_equal(#run[name], 5)
      expect_equal(run.series[name], run[name])
    end
    for k = 1, 5 do expect_close(run.time[k], 0.5 * (k - 1), 1e-12) end
    expect_equal(run.end_time, 2)
    expect_equal(run.duration, 2)
    expect_equal(run.cells, 40)
    expect_equal(run.nodes, 41)
    expect_equal(run.height, h)
    expect_true(run.steps > 0 and run.rejected >= 0 and run.newton_iterations > 0, "counters")
    expect_equal(run.stopped_at, nil)
    expect_equal(ava.type(run), "column")
  end)

  it("has series in their units: U_m [m/s] = (1/h) int u dz, K [J/m^2] = int rho u^2/2 dz", function()
    local last = run:snapshot(-1)
    -- trapezoid on the nodes, as the scheme's node volumes
    local um, K = 0, 0
    for j = 1, #last.z - 1 do
      local dz = last.z[j + 1] - last.z[j]
      um = um + 0.5 * dz * (last.u[j] + last.u[j + 1])
      K = K + 0.25 * RHO * dz * (last.u[j] ^ 2 + last.u[j + 1] ^ 2)
    end
    expect_close(run.mean_velocity[5], um / h, 1e-12)
    expect_close(run.kinetic[5], K, 1e-12)
    expect_equal(run.surface_velocity[5], last.u[#last.u])
    -- gravity work [J/m^2] ~ int_0^t rho g sin(phi) h U_m dt (trapezoid in t)
    local w = 0
    for k = 2, 5 do w = w + 0.25 * Gs * h * (run.mean_velocity[k] + run.mean_velocity[k - 1]) end
    expect_close(run.gravity_work[5], w, 2e-2)
  end)

  it("gives snapshots with u at the nodes and cell quantities at the centres", function()
    local all = run:snapshots()
    expect_equal(#all, 5)
    local last = run:snapshot(5)
    expect_equal(last.index, 5)
    expect_equal(last.time, 2)
    expect_equal(#last.z, 41)
    expect_equal(#last.u, 41)
    for _, name in ipairs { "rke", "shear_rate", "stress", "temperature" } do
      expect_equal(#last[name], 40)
    end
    for j = 1, 40 do
      expect_close(last.shear_rate[j], (last.u[j + 1] - last.u[j]) / (h / 40), 1e-9)
    end
    expect_equal(last.mean_velocity, run.mean_velocity[5])
    expect_equal(run:snapshot(-1).time, 2)
    expect_equal(run:at_time(1.2).time, 1)
    expect_equal(run:at_time(1.3).time, 1.5)
    expect_equal(run:at_time(2).index, 5)
    expect_equal(error_of(run.snapshot, run, 6),
                 "Column:snapshot: k = 6 is outside [1, 5] (or [-5, -1] from the end)")
    expect_equal(error_of(run.at_time, run, 3),
                 "Column:at_time: t = 3 s is outside the run, [0, 2] s")
  end)

  it("keeps the options that rebuild it in run.problem", function()
    local again = ava.column(run.problem)
    expect_equal(again.mean_velocity[5], run.mean_velocity[5])
    expect_equal(run.problem.cells, 40)
    expect_equal(run.problem.output_every, 0.5)
    expect_equal(run.problem.policy, "clip")
  end)

  it("writes its time series as CSV with units, atomically", function()
    local dir = tmpdir()
    local path = dir .. "/series.csv"
    assert(run:write_csv(path))
    local rows, info = assert(csv.read(path))
    expect_equal(#rows, 5)
    expect_equal(info.columns[1], "time [s]")
    expect_equal(info.columns[2], "mean_velocity [m/s]")
    expect_equal(#info.columns, #names)
    expect_close(tonumber(rows[5]["mean_velocity [m/s]"]), run.mean_velocity[5], 1e-15)
    local ls = io.popen("ls -A '" .. dir .. "'"):read("a")
    expect_equal(ls, "series.csv\n")
    os.execute("rm -r '" .. dir .. "'")
    local ok, msg = run:write_csv("/nonexistent/dir/x.csv")
    expect_equal(ok, nil)
    expect_match(msg, "^Column:write_csv: ")
  end)

  it("prints itself and its summary with units", function()
    expect_match(tostring(run), "^column run %(done%): 5 samples from t = 0 to 2 s, 40 cells")
    expect_match(tostring(run), "m/s")
    local text = run:summary()
    expect_match(text, "mean_velocity +0 %-> [%d.]+ +m/s")
    expect_match(text, "residual .* J/m%^2")
    local fields = {}
    for _, k in ipairs(ava._fields(run)) do fields[k] = true end
    for _, k in ipairs { "snapshot", "at_time", "summary", "write_csv", "mean_rke", "status" } do
      expect_true(fields[k], k)
    end
  end)

  it("returns nil, a message and the partial run when the engine gives up", function()
    local r, msg, part = ava.column(with(base, { max_steps = 5, cells = 8 }))
    expect_equal(r, nil)
    expect_match(msg, "^ava%.column: 5 steps reached at t = ")
    expect_equal(part.status, "failed")
    expect_equal(part.samples, 1)
  end)
end)

describe("ava.column physics", function()
  local nu = m / RHO
  local function series_u(z, t)
    local u = Gs / m * (h * z - z * z / 2)
    for n = 1, 400 do
      local l = (2 * n - 1) * math.pi / (2 * h)
      u = u - 2 * Gs / (m * h) * math.sin(l * z) * math.exp(-nu * l * l * t) / l ^ 3
    end
    return u
  end

  it("starts a Newtonian layer from rest as the classical series solution", function()
    -- default cells (200) and tolerance (1e-4): first order in time, about 2e-3
    local run = ava.column { slope = s, rheology = newtonian, duration = 2, output_every = 0.5 }
    for _, t in ipairs { 0.5, 1, 2 } do
      local snap = run:at_time(t)
      local worst = 0
      for j = 1, #snap.z do worst = math.max(worst, math.abs(snap.u[j] - series_u(snap.z[j], t))) end
      expect_true(worst <= 5e-3 * series_u(h, t),
                  ("max |u - series| = %.3g m/s at t = %g s"):format(worst, t))
    end
    -- and the error falls with the tolerance, as the square root (first order)
    local fine = ava.column { slope = s, rheology = newtonian, duration = 2, output_every = 2,
                              tolerance = 1e-6 }:at_time(2)
    local worst = 0
    for j = 1, #fine.z do worst = math.max(worst, math.abs(fine.u[j] - series_u(fine.z[j], 2))) end
    expect_true(worst <= 1e-3 * series_u(h, 2), ("tolerance 1e-6: %.3g m/s"):format(worst))
  end)

  it("reaches the steady Newtonian profile, U_m = rho g sin(phi) h^2/(3 m), second order in space", function()
    local exact = Gs * h * h / (3 * m)
    local p = ava.solve { slope = s, rheology = newtonian }
    local err = {}
    for i, M in ipairs { 100, 200 } do
      local run = ava.column { slope = s, rheology = newtonian, duration = 100, output_every = 50,
                               cells = M }
      local U = run.mean_velocity[run.samples]
      expect_close(U, exact, 1e-3)
      expect_close(U, p.mean_velocity, 1e-3)
      err[i] = math.abs(U / exact - 1)
    end
    expect_true(err[2] < 1e-5, ("200 cells: %.3g"):format(err[2]))
    expect_close(err[1] / err[2], 4, 0.1)
  end)

  it("reaches ava.solve's profile for the same final R", function()
    local law = ava.buser_bartelt { friction = 0.1, viscosity = m, alpha = 0.2, beta = 0.8 }
    local run = ava.column { slope = s, rheology = law, duration = 200, output_every = 100,
                             cells = 200, initial = { rke = 500 } }
    local last = run:snapshot(-1)
    local z, R = { 0 }, { last.rke[1] }
    for j = 1, #last.z_centres do z[j + 1], R[j + 1] = last.z_centres[j], last.rke[j] end
    z[#z + 1], R[#R + 1] = h, last.rke[#last.rke]
    local p = ava.solve { slope = s, rheology = law, rke = ava.rke.table { z = z, value = R } }
    expect_true(last.mean_rke > 10, "R is produced")
    expect_close(last.mean_velocity, p.mean_velocity, 1e-3)
    expect_close(last.surface_velocity, p.surface_velocity, 1e-3)
  end)

  it("stops a Coulomb plug on a basal friction law at t = ln(1 + lambda U0/A)/lambda", function()
    local phi2, h2, mub, kb, U0 = 15, 1, 0.4, 350, 5
    local c = math.cos(math.rad(phi2))
    local A = G * (mub * c - math.sin(math.rad(phi2)))
    local lambda = kb / (RHO * h2)
    local t_stop = math.log(1 + lambda * U0 / A) / lambda
    local run = ava.column { slope = ava.slope { angle = phi2, height = h2 },
                             rheology = ava.coulomb_viscous { friction = 1.5, viscosity = m },
                             basal = { friction = mub, viscosity = kb }, duration = 3,
                             output_every = 0.1, initial = { u = U0 } }
    expect_close(run.stopped_at, t_stop, 1e-2)
    for k = 1, run.samples do
      expect_equal(run.plug_thickness[k], h2)           -- a rigid plug all along
      if run.time[k] >= run.stopped_at then
        expect_equal(run.mean_velocity[k], 0)           -- and at rest for good
      else
        -- u(t) = (U0 + A/lambda) exp(-lambda t) - A/lambda
        local u = (U0 + A / lambda) * math.exp(-lambda * run.time[k]) - A / lambda
        expect_close(run.basal_velocity[k], u, 2e-2, 2e-2)
      end
    end
    expect_match(tostring(run), "at rest from t = ")
  end)

  it("lets R decay as exp(-beta t) without shear (first order in the step)", function()
    local function final(max_step)
      local run = ava.column { slope = s, rheology = rigid, alpha = 0.5, beta = 0.5, duration = 10,
                               output_every = 1, initial = { rke = 100 }, max_step = max_step }
      expect_equal(run.mean_velocity[run.samples], 0)
      return run.mean_rke[run.samples]
    end
    local exact = 100 * math.exp(-5)
    local e1, e2 = final(0.01) / exact - 1, final(0.005) / exact - 1
    expect_true(math.abs(e2) < 1e-2, ("R_m error %.3g"):format(e2))
    expect_close(e1 / e2, 2, 0.05)
  end)

  it("conserves int R dz under diffusion alone with zero-flux boundaries", function()
    local run = ava.column { slope = s, rheology = rigid, diffusivity = 0.05, duration = 20,
                             output_every = 5, cells = 50,
                             initial = { rke = function(z) return 1000 * math.exp(-((z - 0.5) / 0.2) ^ 2) end } }
    for k = 1, run.samples do
      expect_close(run.random[k], run.random[1], 1e-12)
      expect_equal(run.rke_inflow[k], 0)
    end
    local last = run:snapshot(-1)
    expect_true(last.rke[#last.rke] > 0 and last.rke[1] < 1000, "R spreads")
  end)

  it("counts R that leaves through the top, and closes the budget", function()
    local run = ava.column { slope = s, rheology = rigid, diffusivity = 0.05, duration = 20,
                             output_every = 5, cells = 50, rke_top = { value = 0 },
                             initial = { rke = 100 } }
    local n = run.samples
    expect_true(run.rke_top_outflow[n] > 0, "outflow")
    expect_close(run.rke_inflow[n], -run.rke_top_outflow[n], 1e-12)
    expect_close(run.random[1] - run.random[n], run.rke_top_outflow[n], 1e-9)
  end)

  it("has an eq. 19 residual small against the energy turnover, first order in dt", function()
    -- halving every step (max_step / 2, tolerance / 4: the step control's
    -- steps go as sqrt(tolerance)) halves the residual: backward Euler's
    -- numerical dissipation (the scenario's check shows that it does not
    -- depend on the cells)
    local law = ava.buser_bartelt { friction = 0.1, viscosity = m, alpha = 0.2, beta = 0.8 }
    local function worst(f)
      local run = ava.column { slope = s, rheology = law, duration = 20, output_every = 1,
                               cells = 100, initial = { rke = 500 },
                               max_step = 0.04 / f, tolerance = 1e-4 / f ^ 2 }
      local r = 0
      for k = 1, run.samples do r = math.max(r, math.abs(run.residual[k])) end
      return r, run.gravity_work[run.samples]
    end
    local r1, W = worst(1)
    local r2 = worst(2)
    expect_true(r1 < 1e-3 * W, ("residual %.3g of %.3g J/m^2"):format(r1, W))
    expect_close(r1 / r2, 2, 0.15)
  end)
end)

describe("ava.column progress and Ctrl-C", function()
  it("calls a progress function after every sample with t and the duration", function()
    local calls = {}
    ava.column(with(base, { cells = 8, output_every = 0.25,
                            progress = function(t, d) calls[#calls + 1] = { t, d } end }))
    expect_equal(#calls, 5)
    for k, c in ipairs(calls) do
      expect_close(c[1], 0.25 * (k - 1), 1e-12)
      expect_equal(c[2], 1)
    end
  end)

  it("raises the error of a progress function after the run", function()
    local n = 0
    local ok, err = pcall(ava.column, with(base, { cells = 8, output_every = 0.25,
      progress = function() n = n + 1; error("stop it") end }))
    expect_true(not ok)
    expect_match(err, "^ava%.column: the progress function failed: .*stop it")
    expect_equal(n, 1)
  end)

  local long_run = "local ava = require 'avashear'; "
    .. "local run = ava.column{ slope = ava.slope{ angle = 18, height = 2.4 }, "
    .. "rheology = ava.newtonian{ viscosity = 200 }, duration = 1.5, output_every = 0.01, "
    .. "cells = 200, max_step = 1e-4 }; print(run.status)"

  it("draws nothing on stderr when it is not a terminal", function()
    local out, err = shell(lua_env() .. ("%q -e %q"):format(lua, long_run))
    expect_equal(out, "done\n")
    expect_equal(err, "")
  end)

  it("draws a progress line on a terminal and clears it", function()
    local ok = os.execute("script --version >/dev/null 2>&1")
    if not ok then print("       (skipped: no script(1) for a pseudo-terminal)") return end
    local cmd = lua_env() .. ("script -qec %q /dev/null"):format(("%q -e %q"):format(lua, long_run))
    local out = shell(cmd)
    expect_match(out, "ava%.column: t = [%d.]+ of 1%.5 s %(%d+%%%) in [%d.]+ s")
    expect_match(out, "\r\27%[K\r?\n?done")
  end)

  it("returns the partial run on Ctrl-C in the host, and the script goes on", function()
    -- the first progress call starts a shell that sends SIGINT to the host
    local out, err, code, seconds = run_in_host([[
local ava = require "avashear"
local sent = false
local run = ava.column{ slope = ava.slope{ angle = 18, height = 2.4 },
  rheology = ava.newtonian{ viscosity = 200 }, duration = 100, output_every = 0.01,
  cells = 200, max_step = 1e-4,
  progress = function()
    if not sent then sent = true; os.execute("(sleep 0.3; kill -INT $PPID) &") end
  end }
print(run.status, run.samples < 10001, run.samples > 0, run.time[run.samples] < 100)
print(pcall(ava.solve, { slope = ava.slope{ angle = 18, height = 2.4 },
                         rheology = ava.newtonian{ viscosity = 200 } }))
]])
    if not out then print("       (skipped: AVASHEAR_HOST not set)") return end
    expect_equal(out, "interrupted\ttrue\ttrue\ttrue\nfalse\tinterrupted\n")
    expect_equal(err, "")
    expect_equal(code, 0)
    expect_true(seconds < 60, "stopped early")
  end)
end)

describe("ava.plot of snapshots", function()
  local run = ava.column { slope = s, rheology = newtonian, duration = 2, output_every = 0.5, cells = 10,
                           initial = { rke = function(z) return 100 * (h - z) end } }

  it("puts a snapshot on nodes and centres interleaved", function()
    local snap = run:snapshot(-1)
    local p = ava.plot.snapshot_profile(snap)
    expect_equal(#p.z, 21)
    for j = 1, 11 do
      expect_equal(p.z[2 * j - 1], snap.z[j])
      expect_equal(p.u[2 * j - 1], snap.u[j])
    end
    for j = 1, 10 do
      expect_equal(p.z[2 * j], snap.z_centres[j])
      expect_equal(p.rke[2 * j], snap.rke[j])
      expect_close(p.u[2 * j], 0.5 * (snap.u[j] + snap.u[j + 1]), 1e-15)
    end
    -- R is linear in z here (no production, no diffusion, uniform decay 0):
    -- the extrapolation to the ends is exact
    expect_close(p.rke[1], 100 * h, 1e-12)
    expect_close(p.rke[21], 0, 0, 1e-9)
    expect_equal(p.mean_velocity, snap.mean_velocity)
  end)

  it("draws snapshots with ava.plot and a run's sequence with ava.plot.sequence", function()
    local dir = tmpdir()
    local a = assert(ava.plot { run:snapshot(1), run:snapshot(-1), file = dir .. "/two.txt",
                                quiet = true })
    local data = io.open(a.data):read("a")
    local rows = 0
    for line in data:gmatch("[^\n]+") do if not line:find("^#") then rows = rows + 1 end end
    expect_equal(rows, 2 * 21)
    local b = assert(ava.plot.sequence { run, file = dir .. "/seq.txt", quiet = true, count = 3 })
    local script = io.open(b.script):read("a")
    expect_match(script, "title 't = 0 s'")
    expect_match(script, "title 't = 1 s'")
    expect_match(script, "title 't = 2 s'")
    local c = assert(ava.plot.sequence { run, times = { 0.5, 2 }, quantities = { "u", "rke" },
                                         normalise = true, file = dir .. "/t.txt", quiet = true })
    expect_match(io.open(c.script):read("a"), "title 't = 0.5 s'")
    local d = assert(ava.plot.sequence { run:snapshot(2), run:snapshot(3), file = dir .. "/l.txt",
                                         quiet = true })
    expect_match(io.open(d.script):read("a"), "title 't = 1 s'")
    os.execute("rm -r '" .. dir .. "'")
    expect_match(error_of(ava.plot.sequence, { run, times = { 5 } }),
                 "^ava%.plot%.sequence: times%[1%]: Column:at_time: t = 5 s is outside the run")
    expect_match(error_of(ava.plot.sequence, { run:snapshot(1), times = { 1 } }),
                 "^ava%.plot%.sequence: times and count pick from a run")
  end)
end)

describe("scenario front_to_tail_dynamic", function()
  local chunk = assert(loadfile(root .. "scenarios/front_to_tail_dynamic.lua"))
  local out = {}
  local real_print = print
  print = function(...) local t = table.pack(...) for i = 1, t.n do t[i] = tostring(t[i]) end
                        out[#out + 1] = table.concat(t, "\t") end
  local ok, results = pcall(chunk, "plot=no")
  print = real_print

  it("runs and reports the table's decay and the fitted alpha, beta", function()
    expect_true(ok, tostring(results))
    local text = table.concat(out, "\n")
    expect_match(text, "alpha and beta whose R_m decays as fast as Table 1's")
    expect_match(text, "Energy budget")
    local d = results.table_decay
    expect_true(d.avalanche_816.rate > 0 and d.all_rows.rate > 0, "the table's R_m decays")
    expect_equal(d.avalanche_816.points, 3)
    expect_equal(d.all_rows.points, 6)
    -- the 816 rows by hand: ln R_m against the middle of each interval
    local t = { 3.75, 32.775, 41.45 }
    local y = { math.log(7740), math.log(1200), math.log(390) }
    local mt, my = (t[1] + t[2] + t[3]) / 3, (y[1] + y[2] + y[3]) / 3
    local sxy, sxx = 0, 0
    for i = 1, 3 do sxy, sxx = sxy + (t[i] - mt) * (y[i] - my), sxx + (t[i] - mt) ^ 2 end
    expect_close(d.avalanche_816.rate, -sxy / sxx, 1e-12)
  end)

  it("matches the decay rates with beta/(1 - alpha) = q and 1/beta well below 50 s", function()
    local q = results.production_decay
    expect_equal(q, 0.7708)
    for _, key in ipairs { "avalanche_816", "all_rows" } do
      local mt = results.matched[key]
      expect_close(mt.rke_rate, results.table_decay[key].rate, 1e-4)
      expect_true(mt.alpha > 0 and mt.alpha < 1, "alpha in (0, 1)")
      expect_close(mt.beta / (1 - mt.alpha), q, 1e-12)
      expect_true(mt.lifetime < 5, "1/beta much smaller than 50 s")
      expect_true(mt.rke_rate > 0 and mt.z0_rate > 0, "R_m and z0/h decay")
    end
  end)

  it("starts from the front of 816 and lets z0/h fall", function()
    expect_close(results.rows[1].mean_velocity, 30.9, 1e-4)
    expect_close(results.rows[1].mean_rke, 7740, 1e-3)
    expect_close(results.initial_z0_over_h, 1.5 / 3.5, 2e-2)
    expect_true(results.final_z0_over_h < results.initial_z0_over_h, "z0/h falls")
    local last = results.rows[#results.rows]
    expect_true(last.mean_velocity < results.rows[1].mean_velocity, "U_m falls")
    expect_true(last.mean_velocity > results.mean_velocity_without_rke, "towards the law without R")
  end)

  it("closes the energy budget: residual small, first order in dt, not in the cells", function()
    local b = results.budgets
    for _, row in ipairs(b) do expect_true(row.relative < 1e-3, "residual / gravity work") end
    expect_close(b[2].order, 1, 0.1)
    expect_close(b[3].order, 1, 0.1)
    expect_close(b[4].residual, b[2].residual, 0.05)
    expect_close(b[5].residual, b[2].residual, 0.05)
  end)
end)
