-- tests/lua/sweep_base_spec.lua: ava.sweep's base form (one option table of
-- ava.solve, its options varied in C) against a second method: the same
-- problems built by the constructors and solved by ava.solve, row by row,
-- bit for bit, whatever threads is; cases (the lists side by side); the
-- names, values and exclusions it refuses; failures in their rows;
-- results = ; Ctrl-C keeps the finished rows (through the host program).

local ava = require "avashear"

local s = ava.slope { angle = 27, height = 2.4 }
local law = ava.buser_bartelt { friction = 0.25, production_decay = 0.9 }
local R = ava.rke.exponential { mean = 500, depth = 0.2 }
local base = { slope = s, rheology = law, rke = R, points = 51 }

-- What the base form must equal: the problem of grid point v built by the
-- constructors from the base's options with v's values put in.
local function built(v)
  local so, lo, ro = s:options(), law:options(), R:options()
  local t = { points = 51 }
  for name, value in pairs(v) do
    local part, key = name:match("^(%a+)%.(.+)$")
    key = key or name
    if part == "slope" or (not part and so[key] ~= nil) then so[key] = value
    elseif part == "rke" or (not part and (key == "mean" or key == "depth" or key == "base")) then
      ro[key] = value
      if key == "base" then ro.mean = nil elseif key == "mean" then ro.base = nil end
    elseif part == "rheology" or (not part and lo[key] ~= nil) then lo[key] = value
    else t[key] = value end
  end
  t.slope, t.rheology, t.rke = ava.slope(so), ava.buser_bartelt(lo), ava.rke.exponential(ro)
  return t
end

local over = { angle = { 26, 30 }, friction = { 0.2, 0.3 }, depth = { 0.1, 0.3 },
               points = { 31, 52 } }

describe("ava.sweep{ base = }", function()
  local reference = ava.sweep { over = over, run = function(v) return ava.solve(built(v)) end }

  it("gives the rows of ava.solve on the constructed problems, bit for bit, on any threads", function()
    expect_equal(#reference, 16)
    for _, threads in ipairs { 1, 2, 3, "all" } do
      local rows = ava.sweep { base = base, over = over, threads = threads }
      expect_same_rows(reference, rows)
      expect_equal(rows.complete, true)
      for i = 1, #rows do
        local p, where = rows[i].profile, ("threads = %s, row %d"):format(tostring(threads), i)
        expect_same_profile(reference[i].profile, p, where)
        -- the profile's problem is the varied one
        expect_equal(p.problem.slope.angle, rows[i].angle)
        expect_equal(p.problem.rheology.friction, rows[i].friction)
        expect_equal(p.problem.rheology.production_decay, 0.9)
        expect_equal(p.problem.rke.depth, rows[i].depth)
        expect_equal(#p.u, rows[i].points)
      end
    end
    -- the base objects are unchanged
    expect_equal(law.friction, 0.25)
    expect_equal(R.depth, 0.2)
  end)

  it("keeps the values as given and only the scalars with keep_profiles = false", function()
    for _, threads in ipairs { 1, 2 } do
      local rows = ava.sweep { base = base, over = over, threads = threads, keep_profiles = false }
      expect_same_rows(reference, rows)
      for i = 1, #rows do
        expect_equal(rows[i].profile, nil)
        expect_equal(math.type(rows[i].points), "integer")
        expect_equal(math.type(rows[i].angle), "integer")
      end
    end
  end)

  it("takes dotted names, and the lists side by side with cases", function()
    local cases = { ["slope.height"] = { 1.5, 2.4, 3.3 }, ["rke.mean"] = { 200, 500, 900 },
                    ["rheology.production_decay"] = { 0.5, 0.9, 1.3 } }
    local rows = ava.sweep { base = base, cases = cases, threads = 2 }
    expect_equal(#rows, 3)
    for i = 1, 3 do
      local v = { ["slope.height"] = cases["slope.height"][i], ["rke.mean"] = cases["rke.mean"][i],
                  ["rheology.production_decay"] = cases["rheology.production_decay"][i] }
      local p = ava.solve(built(v))
      expect_equal(rows[i]["slope.height"], v["slope.height"])
      expect_equal(rows[i].mean_velocity, p.mean_velocity)
      expect_equal(rows[i].dissipation, p.dissipation)
    end
    -- cases work in the other forms too, with the same rows
    local again = ava.sweep { cases = cases, run = function(v) return ava.solve(built(v)) end }
    expect_same_rows(again, rows)
    expect_equal(error_of(ava.sweep, { base = base, cases = { friction = { 0.2, 0.3 },
                                                              depth = { 0.1 } } }),
                 "ava.sweep: cases.depth has 1 values and cases.friction has 2; the lists "
                 .. "of cases go side by side and must be of one length")
    expect_equal(error_of(ava.sweep, { base = base, over = over, cases = over }),
                 "ava.sweep: give 'over' (every combination of the values) or 'cases' (the "
                 .. "lists side by side, one row per index), not both")
  end)

  it("gives one of two exclusive options and unsets the other, as the constructor does", function()
    -- q through alpha and beta in the base; production_decay varied unsets them
    local ab = ava.buser_bartelt { friction = 0.25, alpha = 0.2, beta = 0.6 }
    local rows = ava.sweep { base = { slope = s, rheology = ab, points = 51 },
                             over = { production_decay = { 0.4, 1.1 } } }
    for i, q in ipairs { 0.4, 1.1 } do
      local p = ava.solve { slope = s, points = 51,
                            rheology = ava.buser_bartelt { friction = 0.25, production_decay = q } }
      expect_equal(rows[i].mean_velocity, p.mean_velocity)
      expect_equal(rows[i].profile.problem.rheology.alpha, nil)
      expect_equal(rows[i].profile.problem.rheology.production_decay, q)
    end
    -- R0 in the base; the mean varied unsets it
    local r0 = ava.rke.exponential { base = 3000, depth = 0.2 }
    rows = ava.sweep { base = { slope = s, rheology = law, rke = r0, points = 51 },
                       over = { mean = { 300, 800 } } }
    for i, m in ipairs { 300, 800 } do
      local p = ava.solve { slope = s, rheology = law, points = 51,
                            rke = ava.rke.exponential { mean = m, depth = 0.2 } }
      expect_equal(rows[i].mean_velocity, p.mean_velocity)
      expect_equal(rows[i].mean_rke, p.mean_rke)
    end
    expect_equal(error_of(ava.sweep, { base = base, over = { mean = { 1 }, base = { 2 } } }),
                 "ava.sweep: rke.base and rke.mean exclude each other (ava.rke.exponential "
                 .. "takes one or the other); vary one")
  end)

  it("names what it refuses: unknown, ambiguous and repeated names, bad values", function()
    expect_equal(error_of(ava.sweep, { base = base, over = { frction = { 1 } } }),
                 "ava.sweep: 'frction' is not an option of the base problem that can vary; "
                 .. "these can: solve (ava.solve): slip, points, tolerance; slope (ava.slope): "
                 .. "angle, height, density, gravity; rheology (ava.buser_bartelt): cohesion, "
                 .. "friction, friction_exponent, viscosity, exponent, production_decay, "
                 .. "alpha, beta; rke (ava.rke.exponential): base, mean, depth")
    local ab = ava.buser_bartelt { alpha = 0.2, beta = 0.6 }
    local balance = { slope = s, rheology = ab, rke = ava.rke.balance { alpha = 0.2, beta = 0.6 } }
    expect_equal(error_of(ava.sweep, { base = balance, over = { alpha = { 0.1 } } }),
                 "ava.sweep: 'alpha' is an option of both the rheology (ava.buser_bartelt) "
                 .. "and the rke (ava.rke.balance); say which: 'rheology.alpha' or 'rke.alpha'")
    expect_equal(error_of(ava.sweep, { base = base, over = { friction = { 1 },
                                                             ["rheology.friction"] = { 2 } } }),
                 "ava.sweep: 'rheology.friction' varies rheology.friction, which another name "
                 .. "varies too")
    expect_equal(error_of(ava.sweep, { base = base, over = { friction = { 0.2, "x" } } }),
                 "ava.sweep: value 2 of 'friction' is string; rheology.friction takes numbers")
    expect_equal(error_of(ava.sweep, { base = base, over = { points = { 21, 2.5 } } }),
                 "ava.sweep: value 2 of 'points' is 2.5; solve.points takes a count (an "
                 .. "integer >= 0)")
    expect_equal(error_of(ava.sweep, { base = base, over = { label = { 1 } } }),
                 "ava.sweep: 'label' is not an option of the base problem that can vary; "
                 .. "these can: solve (ava.solve): slip, points, tolerance; slope (ava.slope): "
                 .. "angle, height, density, gravity; rheology (ava.buser_bartelt): cohesion, "
                 .. "friction, friction_exponent, viscosity, exponent, production_decay, "
                 .. "alpha, beta; rke (ava.rke.exponential): base, mean, depth")
    -- the base is read as ava.solve reads its options
    expect_equal(error_of(ava.sweep, { base = { slope = s, rheolgy = law }, over = over }),
                 "ava.sweep: base: unknown option 'rheolgy' (did you mean 'rheology'?)")
    expect_equal(error_of(ava.sweep, { base = 5, over = over }),
                 "ava.sweep: 'base' must be the options of ava.solve (a table), got number")
    expect_equal(error_of(ava.sweep, { base = base, over = over, run = print }),
                 "ava.sweep: give one of 'run' (any result), 'problem' (a function returning "
                 .. "the options of ava.solve) and 'base' (the options of ava.solve, varied by "
                 .. "the sweep)")
  end)

  it("checks every value as ava.solve does: a stop with the grid point, or a row's error", function()
    for _, threads in ipairs { 1, 2 } do
      local err = error_of(ava.sweep, { base = base, threads = threads,
                                        over = { friction = { 0.2, -0.1, 0.3 } } })
      expect_equal(err, "ava.sweep: solve failed at friction=-0.1: ava.solve: rheology: "
                        .. "friction = -0.1 is outside [0, inf)")
      expect_equal(#ava.sweep.last, 1)
      local rows = ava.sweep { base = base, threads = threads, on_error = "record",
                               over = { friction = { 0.2, -0.1, 0.3 } } }
      expect_equal(#rows, 3)
      expect_equal(rows[2].error, "ava.solve: rheology: friction = -0.1 is outside [0, inf)")
      expect_equal(rows[3].mean_velocity, ava.solve(built { friction = 0.3 }).mean_velocity)
    end
    -- alpha varied on a law given q: as the constructor, which wants beta too
    expect_match(error_of(ava.sweep, { base = base, over = { alpha = { 0.1 } } }),
                 "^ava%.sweep: solve failed at alpha=0%.1: ava%.solve: rheology: alpha given "
                 .. "without beta")
  end)

  it("records honest failures in their rows and goes on", function()
    -- b > tan(phi): only R makes it flow, and policy error refuses m' > m
    local b = { slope = ava.slope { angle = 18, height = 2.4 }, policy = "error",
                rheology = ava.coulomb_viscous { friction = 0.5, production_decay = 1 },
                rke = ava.rke.constant(500), points = 21 }
    local rows = ava.sweep { base = b, over = { value = { 0, 500, 0 } }, threads = 2 }
    expect_equal(rows[1].error, nil)
    expect_match(rows[2].error, "^ava%.solve: .*m' > m")
    expect_equal(rows[2].mean_velocity, nil)
    local _, message = ava.solve { slope = b.slope, rheology = b.rheology, policy = "error",
                                   rke = ava.rke.constant(500), points = 21 }
    expect_equal(rows[2].error, message)
    expect_equal(rows[3].mean_velocity, rows[1].mean_velocity)
  end)

  it("solves every branch of a self-consistent R as ava.solve does", function()
    local ab = ava.buser_bartelt { friction = 0.6, alpha = 0.2, beta = 0.8 }
    local b = { slope = ava.slope { angle = 28, height = 2 }, rheology = ab, policy = "allow",
                rke = ava.rke.balance { alpha = 0.2, beta = 0.8 }, points = 41 }
    local grid = { angle = { 28, 30 } }
    local one = ava.sweep { over = grid, run = function(v)
      return ava.solve { slope = ava.slope { angle = v.angle, height = 2 }, rheology = ab,
                         rke = b.rke, policy = "allow", points = 41 }
    end }
    for _, threads in ipairs { 1, 2 } do
      local two = ava.sweep { base = b, over = grid, threads = threads }
      expect_same_rows(one, two)
      for i = 1, #one do
        local x, y = one[i].profile.branches, two[i].profile.branches
        expect_equal(#x, #y)
        expect_true(#x >= 1, "branches")
        for k = 1, #x do expect_same_profile(x[k], y[k], "branch " .. k) end
        expect_equal(y[1], two[i].profile)
      end
    end
  end)

  it("runs a law written in Lua on the Lua thread, and refuses it off it", function()
    local lua_law = ava.custom_rheology(function(g, N) return 200 * g + 0.2 * N end)
    local b = { slope = s, rheology = lua_law, rke = R, points = 31 }
    local rows = ava.sweep { base = b, over = { angle = { 25, 29 }, depth = { 0.1, 0.2 } } }
    for i, row in ipairs(rows) do
      local p = ava.solve { slope = ava.slope { angle = row.angle, height = 2.4 }, points = 31,
                            rheology = lua_law,
                            rke = ava.rke.exponential { mean = 500, depth = row.depth } }
      expect_equal(row.mean_velocity, p.mean_velocity, "row " .. i)
    end
    expect_equal(error_of(ava.sweep, { base = b, over = { angle = { 25 } }, threads = 2 }),
                 "ava.sweep: threads = 2: the rheology of the base problem is a Lua function "
                 .. "(ava.custom_rheology), and Lua runs on one thread only; use threads = 1")
    -- its fields are not varied by the base form
    expect_match(error_of(ava.sweep, { base = b, over = { shear_rate_scale = { 1 } } }),
                 "^ava%.sweep: 'shear_rate_scale' is not an option of the base problem")
    -- an error inside it says where
    local bad = ava.custom_rheology(function() error("no stress here") end)
    expect_match(error_of(ava.sweep, { base = { slope = s, rheology = bad },
                                       over = { angle = { 25 } } }),
                 "^ava%.sweep: solve failed at angle=25: ava%.solve: .*no stress here")
  end)

  it("runs many batches in grid order, keeps the rows before a stop", function()
    local list = {}
    for i = 1, 1500 do list[i] = 0.2 + i * 1e-4 end
    local b = { slope = s, rheology = law, points = 11 }
    local serial = ava.sweep { base = b, over = { friction = list }, keep_profiles = false }
    for i = 1, 1500, 149 do
      expect_equal(serial[i].mean_velocity,
                   ava.solve { slope = s, points = 11, rheology = ava.buser_bartelt {
                     friction = list[i], production_decay = 0.9 } }.mean_velocity)
    end
    for _, threads in ipairs { 2, 3 } do
      local parallel = ava.sweep { base = b, over = { friction = list }, threads = threads,
                                   keep_profiles = false }
      expect_same_rows(serial, parallel)
      local bad = table.move(list, 1, #list, 1, {})
      bad[1100] = -1
      local err = error_of(ava.sweep, { base = b, over = { friction = bad }, threads = threads,
                                        keep_profiles = false })
      expect_match(err, "^ava%.sweep: solve failed at friction=%-1: ")
      expect_equal(#ava.sweep.last, 1099)
      for i = 1, 1099, 98 do expect_equal(ava.sweep.last[i].mean_velocity, serial[i].mean_velocity) end
    end
  end)

  it("holds the results asked for, in every form", function()
    local want = { "mean_velocity", "plug_thickness" }
    local rows = ava.sweep { base = base, over = over, results = want, threads = 2 }
    local runs = ava.sweep { over = over, results = want,
                             run = function(v) return ava.solve(built(v)) end }
    local probs = ava.sweep { over = over, results = want, problem = built }
    for i = 1, #reference do
      for _, t in ipairs { rows, runs, probs } do
        expect_equal(t[i].mean_velocity, reference[i].mean_velocity)
        expect_equal(t[i].plug_thickness, reference[i].plug_thickness)
        expect_equal(t[i].dissipation, nil)
        expect_equal(t[i].friction, reference[i].friction)
      end
    end
    local keys = {}
    for _, c in ipairs(rows:columns()) do keys[#keys + 1] = c.key end
    expect_equal(table.concat(keys, ","), "angle,depth,friction,points,mean_velocity,plug_thickness")
  end)

  it("calls progress for every row, in order", function()
    local seen = {}
    ava.sweep { base = base, over = over, threads = 2, progress = function(done, total, row)
      seen[#seen + 1] = done
      expect_equal(total, 16)
      expect_true(row.mean_velocity ~= nil, "a finished row")
    end }
    expect_equal(#seen, 16)
    for i = 1, 16 do expect_equal(seen[i], i) end
  end)
end)

describe("results", function()
  it("names the result it does not know, and the ones it does", function()
    expect_equal(error_of(ava.sweep, { base = base, over = over, results = { "velocity" } }),
                 "ava.sweep: results[1] = 'velocity' is not a scalar result of a profile; "
                 .. "these are: mean_velocity, surface_velocity, mean_rke, basal_shear_rate, "
                 .. "plug_thickness, surface_factor, shear_factor, momentum_factor, dissipation")
    expect_equal(error_of(ava.sweep, { base = base, over = over, results = {} }),
                 "ava.sweep: 'results' must be a non-empty list of result names "
                 .. "(mean_velocity, surface_velocity, mean_rke, basal_shear_rate, "
                 .. "plug_thickness, surface_factor, shear_factor, momentum_factor, "
                 .. "dissipation), got {}")
    expect_equal(error_of(ava.sweep, { base = base, over = over,
                                       results = { "mean_rke", "mean_rke" } }),
                 "ava.sweep: results names 'mean_rke' twice")
  end)
end)

describe("Ctrl-C in a parallel base sweep", function()
  it("stops it and keeps the finished rows in order (host program)", function()
    local out, err, code, seconds = run_in_host([[
local ava = require "avashear"
local s = ava.slope{ angle = 27, height = 2.4 }
local law = ava.buser_bartelt{ friction = 0.2 }
local R = ava.rke.exponential{ mean = 700, depth = 0.24 }
local list = {}
for i = 1, 40000 do list[i] = 0.2 + 1e-6 * i end
-- after Ctrl-C the engine stays stopped: the references come first
local want = {}
for k = 1, 16 do
  want[k * k * 100] = ava.solve{ slope = s, rke = R, points = 1001,
    rheology = ava.buser_bartelt{ friction = list[k * k * 100] } }.mean_velocity
end
local sent = false
local rows = ava.sweep{ base = { slope = s, rheology = law, rke = R, points = 1001 },
  over = { friction = list }, threads = 2, keep_profiles = false, on_interrupt = "return",
  progress = function()
    if not sent then sent = true; os.execute("(sleep 0.2; kill -INT $PPID) &") end
  end }
local ok = rows.interrupted == true and rows.complete == false and #rows > 0 and #rows < 40000
for k = 1, #rows do
  ok = ok and rows[k].friction == list[k] and rows[k].error == nil
  if want[k] then ok = ok and rows[k].mean_velocity == want[k] end
end
print(ok, ava.sweep.last == rows)
]])
    if not out then print("       (skipped: AVASHEAR_HOST not set)") return end
    expect_equal(out, "true\ttrue\n")
    expect_equal(err, "")
    expect_equal(code, 0)
    expect_true(seconds < 60, "stopped early")
  end)
end)
