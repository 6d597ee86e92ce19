-- tests/lua/fit_spec.lua: ava.fit: exact recovery, identifiability, bounds, CSV data, failures, the scenario.

local ava = require "avashear"

local RHO, G, M, ANGLE = 350, 9.81, 200, 18
local here = debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local root = here .. "../../"

-- Table 1 (typed in from the paper): avalanche, h [m], z0 [m],
-- R_m [J/m^3], b [-], q [1/s], u0 [m/s].
local ROWS = {
  { 7226, 2.40, 0.240, 700, 0.2554, 1.0737, 0 },
  { 7226, 2.40, 0.135, 40, 0.3214, 1.0336, 0 },
  { 816, 3.50, 1.500, 7740, 0.1607, 0.7708, 0 },
  { 816, 2.50, 0.100, 1200, 0.2916, 0.8818, 0 },
  { 816, 1.60, 0.090, 390, 0.3046, 0.7271, 0 },
  { 8448, 3.30, 0.034, 150, 0.3148, 0.8424, 1 },
}

local function row_of(k)
  local t = ROWS[k]
  return { avalanche = t[1], height = t[2], depth = t[3], mean_rke = t[4],
           friction = t[5], production_decay = t[6], slip = t[7] }
end

-- The closed form of the n = 1 law with R = R0 exp(-z/z0) where tan(phi) > b:
-- u(z) = u0 + (C/m)(h z - z^2/2) + 4 z0 s (1 - exp(-z/(2 z0))),
-- C = rho g (sin phi - b cos phi), s = sqrt(q R0/m), R0 = R_m h/(z0 (1 - exp(-h/z0))).
local function exact_u(r, z)
  local phi = math.rad(ANGLE)
  local C = RHO * G * (math.sin(phi) - r.friction * math.cos(phi))
  local R0 = r.mean_rke * r.height / (r.depth * (1 - math.exp(-r.height / r.depth)))
  local s = math.sqrt(r.production_decay * R0 / M)
  return r.slip + C / M * (r.height * z - z * z / 2)
         + 4 * r.depth * s * (1 - math.exp(-z / (2 * r.depth)))
end

local function exact_data(r, n)
  local d = { z = {}, u = {} }
  for i = 1, n do
    d.z[i] = r.height * (i - 0.5) / n
    d.u[i] = exact_u(r, d.z[i])
  end
  return d
end

-- The fit problem of a row; the rheology holds other b, q than the data.
local function problem(r, extra)
  local t = {
    slope = ava.slope { angle = ANGLE, height = r.height, density = RHO, gravity = G },
    rheology = ava.buser_bartelt { friction = 0.2, viscosity = M, production_decay = 0.5 },
    rke = ava.rke.exponential { mean = r.mean_rke, depth = r.depth },
    slip = r.slip,
    data = exact_data(r, 20),
    free = { "friction", "production_decay" },
  }
  for k, v in pairs(extra or {}) do t[k] = v end
  return t
end

local function write_temp(text)
  local path = os.tmpname()
  local f = assert(io.open(path, "w"))
  f:write(text)
  f:close()
  return path
end

-- The error of ava.fit on CSV text, with the temp path replaced by "P".
local function csv_error(text, r)
  local path = write_temp(text)
  local msg = error_of(ava.fit, problem(r or row_of(1), { data = path }))
  os.remove(path)
  return (msg:gsub(path:gsub("%p", "%%%0"), "P"))
end

describe("ava.fit on exact data", function()
  for k = 1, #ROWS do
    local r = row_of(k)
    it(("recovers b and q of row %d (%d) to 1e-6"):format(k, r.avalanche), function()
      local f = assert(ava.fit(problem(r, {
        start = { friction = 0.8 * r.friction + 0.02, production_decay = 1.3 * r.production_decay } })))
      expect_close(f.values.friction, r.friction, 1e-6)
      expect_close(f.values.production_decay, r.production_decay, 1e-6)
      expect_true(f.goodness_of_fit > 1 - 1e-12, "R^2 = 1")
      expect_true(f.converged and f.identifiable, "converged and identifiable")
    end)
  end

  it("returns the documented fields", function()
    local r = row_of(1)
    local p = problem(r)
    local f = assert(ava.fit(p))
    expect_equal(f.free[1], "friction")
    expect_equal(f.free[2], "production_decay")
    expect_equal(#f.free, 2)
    expect_equal(f.units.production_decay, "1/s")
    expect_equal(f.points, 20)
    expect_equal(f.weighted, false)
    expect_equal(#f.residuals, 20)
    expect_equal(#f.fitted, 20)
    for i = 1, 20 do
      expect_close(f.fitted[i] + f.residuals[i], p.data.u[i], 1e-12, 1e-12)
      expect_close(f.fitted[i], exact_u(r, p.data.z[i]), 1e-6)
    end
    expect_close(f.correlation[1][1], 1, 1e-12)
    expect_close(f.correlation[1][2], f.correlation[2][1], 1e-12)
    expect_close(f.covariance[1][2], f.correlation[1][2] * f.errors.friction * f.errors.production_decay,
                 1e-9, 1e-300)
    expect_true(f.chi2 >= 0 and f.reduced_chi2 >= 0, "chi2")
    expect_true(f.iterations >= 1 and f.evaluations > f.iterations, "work counters")
    expect_equal(type(f.message), "string")
    expect_equal(f.warning, nil)
    expect_true(f.rcond > 0, "rcond")
    -- the fitted profile is an ordinary profile of the fitted objects
    expect_equal(ava.type(f.profile), "profile")
    expect_equal(f.profile.problem.rheology.friction, f.values.friction)
    expect_equal(f.problem.rheology.production_decay, f.values.production_decay)
    expect_equal(f.problem.rheology.viscosity, M)
    expect_close(f.profile:at(p.data.z[7]), exact_u(r, p.data.z[7]), 1e-6)
    expect_equal(p.rheology.friction, 0.2)      -- the inputs are not changed
    local text = tostring(f)
    expect_match(text, "friction")
    expect_match(text, "1/s")
    expect_match(text, "R%^2 = 1%.000000")
  end)

  it("fits slip, the R level (as given: base) and the law's other parameters", function()
    local r = row_of(6)                -- 8448's tail slides at 1 m/s
    local R0 = r.mean_rke * r.height / (r.depth * (1 - math.exp(-r.height / r.depth)))
    local f = assert(ava.fit(problem(r, {
      rheology = ava.buser_bartelt { friction = r.friction, viscosity = M,
                                     alpha = 0.5, beta = 0.2 },     -- q = 0.4 1/s
      rke = ava.rke.exponential { base = 0.5 * R0, depth = r.depth },
      slip = 0.2, free = { "slip", "rke_level" } })))
    -- q R enters as a product: with q = 0.4 1/s fixed, R0 takes up the rest
    expect_close(f.values.slip, 1, 1e-6)
    expect_close(f.values.rke_level, R0 * r.production_decay / 0.4, 1e-6)
    expect_equal(f.problem.rke.base, f.values.rke_level)
    expect_equal(f.problem.rke.mean, nil)
    expect_equal(f.problem.slip, f.values.slip)
    expect_match(tostring(f), "rke_level %(R0%)")

    f = assert(ava.fit(problem(r, {
      rheology = ava.buser_bartelt { friction = r.friction, viscosity = M,
                                     alpha = 0.5, beta = 0.2 },
      free = { "production_decay" } })))
    expect_close(f.values.production_decay, r.production_decay, 1e-6)
    expect_equal(f.problem.rheology.production_decay, f.values.production_decay)
    expect_equal(f.problem.rheology.alpha, nil)
  end)

  it("uses sigma: errors from sigma instead of the scatter", function()
    local r = row_of(1)
    local p = problem(r)
    for i = 1, #p.data.u do p.data.u[i] = p.data.u[i] + 0.01 * math.sin(7 * i) end
    local plain = assert(ava.fit(p))
    local sigma = {}
    for i = 1, #p.data.u do sigma[i] = 0.05 end
    p.data.sigma = sigma
    local weighted = assert(ava.fit(p))
    expect_equal(weighted.weighted, true)
    expect_close(weighted.values.friction, plain.values.friction, 1e-8)
    -- same covariance shape, scaled by sigma^2 instead of chi2/(n - p)
    local scale = 0.05 / math.sqrt(plain.reduced_chi2)
    expect_close(weighted.errors.friction, plain.errors.friction * scale, 1e-6)
    expect_close(weighted.errors.production_decay, plain.errors.production_decay * scale, 1e-6)
    expect_close(weighted.chi2, plain.chi2 / 0.05 ^ 2, 1e-8)
    expect_close(weighted.goodness_of_fit, plain.goodness_of_fit, 1e-10)
    expect_equal(weighted.data.sigma[3], 0.05)
  end)
end)

describe("ava.fit on noisy data", function()
  -- splitmix64 and Box-Muller, seeded: the same draws on every run
  local state = 20261214
  local function uniform()
    state = state + 0x9E3779B97F4A7C15
    local z = state
    z = (z ~ (z >> 30)) * 0xBF58476D1CE4E5B9
    z = (z ~ (z >> 27)) * 0x94D049BB133111EB
    z = z ~ (z >> 31)
    return ((z >> 11) + 0.5) * 2.0 ^ -53
  end
  local function normal()
    return math.sqrt(-2 * math.log(uniform())) * math.cos(2 * math.pi * uniform())
  end

  -- +-2 standard errors cover the truth in 95.45% of trials; over 200 the
  -- binomial 1% quantile is 185 (tests/c/test_fit.c explains the choice).
  it("covers the truth within 2 standard errors in at least 185 of 200 trials", function()
    local r = row_of(1)
    local p = problem(r, { start = { friction = r.friction, production_decay = r.production_decay } })
    local exact, noise = p.data.u, 0.01 * 6.9          -- 1% of U_m [m/s]
    local sigma = {}
    for i = 1, #exact do sigma[i] = noise end
    local inside_b, inside_q = 0, 0
    for _ = 1, 200 do
      local u = {}
      for i = 1, #exact do u[i] = exact[i] + noise * normal() end
      p.data = { z = p.data.z, u = u, sigma = sigma }
      local f = assert(ava.fit(p))
      if math.abs(f.values.friction - r.friction) <= 2 * f.errors.friction then
        inside_b = inside_b + 1
      end
      if math.abs(f.values.production_decay - r.production_decay) <= 2 * f.errors.production_decay then
        inside_q = inside_q + 1
      end
    end
    print(("       coverage: b %d, q %d of 200"):format(inside_b, inside_q))
    expect_true(inside_b >= 185 and inside_q >= 185,
                ("inside 2 errors: b %d, q %d of 200"):format(inside_b, inside_q))
  end)
end)

describe("ava.fit identifiability", function()
  local r = row_of(1)

  it("does not warn for b with q on row 1", function()
    local f = assert(ava.fit(problem(r)))
    expect_equal(f.identifiable, true)
    expect_equal(f.warning, nil)
    expect_true(not tostring(f):find("warning"), "no warning printed")
  end)

  it("warns when the R level is freed with q, and pins their product", function()
    local p = problem(r, { free = { "rke_level", "production_decay" },
                           start = { rke_level = 0.7 * r.mean_rke } })
    p.rheology = ava.buser_bartelt { friction = r.friction, viscosity = M, production_decay = 0.5 }
    local f, msg, last = ava.fit(p)
    f = f or last
    expect_true(f ~= nil, "a result: " .. tostring(msg))
    expect_equal(f.identifiable, false)
    expect_match(f.warning, "rke_level")
    expect_match(f.warning, "production_decay")
    expect_match(tostring(f), "warning: not identifiable")
    expect_close(f.values.rke_level * f.values.production_decay, r.mean_rke * r.production_decay, 1e-6)
  end)
end)

describe("ava.fit bounds", function()
  local r = row_of(1)

  it("keeps the fit inside when the truth is outside", function()
    local lo, hi = r.friction + 0.01, 0.5
    local f, _, last = ava.fit(problem(r, { bounds = { friction = { lo, hi } },
                                            start = { friction = r.friction + 0.05 } }))
    f = f or last
    expect_true(f.values.friction >= lo and f.values.friction <= hi,
                ("b = %.17g in [%g, %g]"):format(f.values.friction, lo, hi))
    expect_true(f.goodness_of_fit < 1, "not a perfect fit")
  end)

  it("recovers an interior truth as without bounds; one-sided bounds work", function()
    local f = assert(ava.fit(problem(r, { bounds = { friction = { 0, 1 },
                                                     production_decay = { 0, math.huge } } })))
    expect_close(f.values.friction, r.friction, 1e-6)
    expect_close(f.values.production_decay, r.production_decay, 1e-6)
  end)

  it("refuses a start outside its bounds, and reversed bounds", function()
    expect_error("ava.fit: start.friction = 2 is not strictly inside bounds.friction = [0, 1]",
                 ava.fit, problem(r, { bounds = { friction = { 0, 1 } }, start = { friction = 2 } }))
    expect_error("ava.fit: bounds.production_decay = {1, 0} (1/s): lower must be below upper",
                 ava.fit, problem(r, { bounds = { production_decay = { 1, 0 } } }))
    expect_match(error_of(ava.fit, problem(r, { bounds = { friction = 0 } })),
                 "^ava.fit: bounds.friction must be a pair {lower, upper}")
  end)
end)

describe("ava.fit data from CSV", function()
  local r = row_of(1)

  it("reads z, u, sigma with units and comments, as the tables", function()
    local d = exact_data(r, 20)
    local lines = { "# a measured profile", "# z [m], u [m/s]", "z [m],u [m/s],sigma [m/s]" }
    for i = 1, 20 do lines[#lines + 1] = ("%.17g,%.17g,0.05"):format(d.z[i], d.u[i]) end
    local path = write_temp(table.concat(lines, "\n") .. "\n")
    local f = assert(ava.fit(problem(r, { data = path })))
    os.remove(path)
    expect_close(f.values.friction, r.friction, 1e-6)
    expect_close(f.values.production_decay, r.production_decay, 1e-6)
    expect_equal(f.weighted, true)
    expect_equal(f.data.file, path)
    expect_equal(#f.data.z, 20)
  end)

  it("rejects bad rows by line number, and nothing is fitted", function()
    expect_equal(csv_error("# c\nz,u\n0.1,1\n0.2,2\n0.3,3\n0.4,4\n0.5,abc\n0.6,6\n"),
                 "ava.fit: P:7: u = 'abc' is not a number")
    expect_equal(csv_error("z,u,sigma\n0.1,1,0.1\n\n0.2,2,0\n"),
                 "ava.fit: P:4: sigma = 0 m/s must be > 0")
    expect_equal(csv_error("z,u\n0.1,1\n3,2\n"),
                 "ava.fit: P:3: z = 3 m is outside the flow [0, 2.4] m")
    expect_equal(csv_error("z,u\n0.1,1\n0.2,\n"), "ava.fit: P:3: u is empty")
    expect_equal(csv_error("z,u\n0.1,1\n0.2,nan\n"), "ava.fit: P:3: u = nan is not a finite number")
    expect_equal(csv_error("z,u\n0.1,1\n0.2\n"), "ava.fit: P:3: expected 2 fields, got 1")
    expect_equal(csv_error("z,u,sigam\n0.1,1,1\n"),
                 "ava.fit: P: unknown column 'sigam' (columns: z [m], u [m/s], sigma [m/s])")
    expect_equal(csv_error("z [cm],u\n10,1\n"), "ava.fit: P: column 'z [cm]' is in cm; z must be in m")
    expect_equal(csv_error("# only a comment\nz,u\n"), "ava.fit: P: no data rows")
    expect_match(error_of(ava.fit, problem(r, { data = "/nonexistent/profile.csv" })),
                 "^ava.fit: /nonexistent/profile.csv: ")
  end)
end)

describe("ava.fit misuse and failures", function()
  local r = row_of(1)

  it("returns nil, a message and the last iterate when it does not converge", function()
    local f, msg, last = ava.fit(problem(r, { start = { friction = 0.1, production_decay = 3 },
                                              max_iterations = 1 }))
    expect_equal(f, nil)
    expect_match(msg, "^ava.fit: did not converge")
    expect_equal(last.converged, false)
    expect_equal(type(last.values.friction), "number")
    expect_match(tostring(last), "did not converge")
  end)

  it("suggests a name for an unknown parameter", function()
    expect_error("ava.fit: free[2]: unknown parameter 'production_decy' (did you mean 'production_decay'?)",
                 ava.fit, problem(r, { free = { "friction", "production_decy" } }))
    expect_error("ava.fit: start: unknown parameter 'frction' (did you mean 'friction'?)",
                 ava.fit, problem(r, { start = { frction = 0.3 } }))
    expect_error("ava.fit: unknown option 'bound' (did you mean 'bounds'?)",
                 ava.fit, problem(r, { bound = {} }))
  end)

  it("names the field, the value and the range", function()
    expect_error("ava.fit: free[2]: 'friction' is listed twice",
                 ava.fit, problem(r, { free = { "friction", "friction" } }))
    expect_error("ava.fit: start.viscosity is given but viscosity is not in free",
                 ava.fit, problem(r, { start = { viscosity = 100 } }))
    expect_error("ava.fit: start.friction must be a number, got string 'x'",
                 ava.fit, problem(r, { start = { friction = "x" } }))
    expect_error("ava.fit: data.u has 2 entries and data.z has 3; they must pair up",
                 ava.fit, problem(r, { data = { z = { 0.1, 0.2, 0.3 }, u = { 1, 2 } } }))
    expect_error("ava.fit: data.u[2] must be a number (m/s), got 'x'",
                 ava.fit, problem(r, { data = { z = { 0.1, 0.2, 0.3 }, u = { 1, "x", 3 } } }))
    expect_error("ava.fit: data z[3] = 30 m is outside [0, 2.4] m",
                 ava.fit, problem(r, { data = { z = { 0.1, 0.2, 30 }, u = { 1, 2, 3 } } }))
    expect_error("ava.fit: data sigma[2] = -1 m/s is outside (0, inf) m/s",
                 ava.fit, problem(r, { data = { z = { 0.1, 0.2, 0.3 }, u = { 1, 2, 3 },
                                                sigma = { 1, -1, 1 } } }))
    expect_error("ava.fit: 2 data points for 2 free parameters: need more points than parameters",
                 ava.fit, problem(r, { data = { z = { 0.1, 0.2 }, u = { 1, 2 } } }))
    expect_error("ava.fit: friction can be fitted only for the Norem family, not the mu_i law",
                 ava.fit, problem(r, { rheology = ava.mu_i {} }))
    expect_error("ava.fit: max_iterations = 0 is outside [1, inf)",
                 ava.fit, problem(r, { max_iterations = 0 }))
    expect_match(error_of(ava.fit, problem(r, { data = 3 })),
                 "^ava.fit: data must be a table {z =, u =, sigma =} or a CSV file path, got number")
    expect_match(error_of(ava.fit, { data = exact_data(r, 5), free = { "slip" } }),
                 "^ava.fit: missing option 'slope'")
  end)

  it("places errors at the caller's line", function()
    local ok, err = pcall(function()
      local f = ava.fit(problem(r, { start = { viscosity = 1 } }))   -- not a tail call
      return f
    end)
    expect_true(not ok, "an error")
    expect_match(err, "^[^:]*fit_spec%.lua:%d+: ava%.fit: start%.viscosity")
    ok, err = pcall(function()
      local f = ava.fit(problem(r, { start = { frction = 1 } }))
      return f
    end)
    expect_match(err, "^[^:]*fit_spec%.lua:%d+: ava%.fit: start: unknown")
    local path = write_temp("z,u\n0.1,x\n")
    ok, err = pcall(function()
      local f = ava.fit(problem(r, { data = path }))
      return f
    end)
    os.remove(path)
    expect_match(err, "^[^:]*fit_spec%.lua:%d+: ava%.fit: .*:2: u = 'x'")
  end)

  it("is documented, with the engine's defaults", function()
    local spec = ava._options.fit
    expect_true(spec ~= nil, "options.fit")
    for _, o in ipairs(spec.options) do
      if o.name == "max_iterations" then expect_equal(o.default, 200) end
      expect_true(o.name ~= "points", "no points option")
    end
    local text = require("avashear.help").text("Fit")
    expect_match(text, "goodness_of_fit")
    expect_match(text, "unweighted coefficient of determination")
  end)
end)

describe("scenarios/fit_vdls.lua", function()
  it("recovers b and q within 3 standard errors on all six rows", function()
    local dir = os.tmpname()
    os.remove(dir)
    local chunk = assert(loadfile(root .. "scenarios/fit_vdls.lua"))
    local real_print = print
    print = function() end              -- the table is for people
    local ok, results = pcall(chunk, "out=" .. dir)
    print = real_print
    assert(ok, results)
    expect_equal(#results.rows, 6)
    for k, row in ipairs(results.rows) do
      expect_equal(row.friction_true, ROWS[k][5])
      expect_equal(row.production_decay_true, ROWS[k][6])
      expect_true(math.abs(row.friction - row.friction_true) <= 3 * row.friction_err,
                  ("row %d: b = %g +- %g, true %g"):format(k, row.friction, row.friction_err, row.friction_true))
      expect_true(math.abs(row.production_decay - row.production_decay_true) <= 3 * row.production_decay_err,
                  ("row %d: q = %g +- %g, true %g"):format(k, row.production_decay,
                                                          row.production_decay_err, row.production_decay_true))
    end
    expect_equal(results.rows[1].warning, nil)
    expect_equal(results.degenerate.identifiable, false)
    expect_match(results.degenerate.warning, "rke_level")
    local file = assert(io.open(dir .. "/fit_vdls.csv"))
    local text = file:read("a")
    file:close()
    expect_match(text, "avalanche,t_start")
    os.execute("rm -rf '" .. dir .. "'")
  end)
end)
