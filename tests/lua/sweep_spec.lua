-- tests/lua/sweep_spec.lua: ava.sweep's problem form against the engine: the
-- same rows bit for bit as a loop of ava.solve, whatever threads is; Lua
-- callbacks refused off the Lua thread; bad threads values; failures in
-- their rows; Ctrl-C keeps the finished rows (through the host program).

local ava = require "avashear"

local s = ava.slope { angle = 27, height = 2.4 }
local over = { friction = { 0.20, 0.25, 0.30, 0.35 }, depth = { 0.1, 0.2, 0.3 },
               mean = { 300, 700 } }

local function problem(v)
  return { slope = s, rheology = ava.buser_bartelt { friction = v.friction },
           rke = ava.rke.exponential { mean = v.mean, depth = v.depth }, points = 51 }
end

describe("ava.sweep{ problem = }", function()
  local reference = ava.sweep { over = over, run = function(v) return ava.solve(problem(v)) end }

  it("gives the rows of run = ava.solve(problem(v)), bit for bit, on any threads", function()
    for _, threads in ipairs { 1, 2, 3, 4, 0, "all" } do
      local rows = ava.sweep { over = over, problem = problem, threads = threads }
      expect_same_rows(reference, rows)
      expect_equal(rows.complete, true)
      for i = 1, #rows do
        expect_same_profile(reference[i].profile, rows[i].profile,
                            ("threads = %s, row %d"):format(tostring(threads), i))
        expect_equal(rows[i].profile.problem.rheology.friction, rows[i].friction)
      end
    end
  end)

  it("keeps only the scalars with keep_profiles = false, the same ones", function()
    for _, threads in ipairs { 1, 2 } do
      local rows = ava.sweep { over = over, problem = problem, threads = threads,
                               keep_profiles = false }
      for i = 1, #rows do
        expect_equal(rows[i].profile, nil)
        expect_equal(rows[i].mean_velocity, reference[i].mean_velocity)
        expect_equal(rows[i].dissipation, reference[i].dissipation)
      end
    end
  end)

  it("runs batches larger than one chunk in grid order", function()
    local index = {}
    for i = 1, 700 do index[i] = i end
    local function p(v)
      return { slope = s, rheology = ava.buser_bartelt { friction = 0.2 + v.i * 1e-4 },
               points = 11 }
    end
    local serial = ava.sweep { over = { i = index }, problem = p, keep_profiles = false }
    local parallel = ava.sweep { over = { i = index }, problem = p, threads = 2,
                                 keep_profiles = false }
    expect_same_rows(serial, parallel)
    for i = 1, 700 do expect_equal(parallel[i].i, i) end
  end)

  it("solves every branch of a self-consistent R as ava.solve does", function()
    -- thinned roots below the yield stress: three branches under allow
    local law = ava.buser_bartelt { friction = 0.6, alpha = 0.2, beta = 0.8 }
    local function p(v)
      return { slope = ava.slope { angle = v.angle, height = 2 }, rheology = law,
               rke = ava.rke.balance { alpha = 0.2, beta = 0.8 }, policy = "allow", points = 41 }
    end
    local grid = { angle = { 28, 30 } }
    local one = ava.sweep { over = grid, run = function(v) return ava.solve(p(v)) end }
    local two = ava.sweep { over = grid, problem = p, threads = 2 }
    expect_same_rows(one, two)
    for i = 1, #one do
      local a, b = one[i].profile.branches, two[i].profile.branches
      expect_equal(#a, #b)
      expect_true(#a >= 1, "branches")
      for k = 1, #a do expect_same_profile(a[k], b[k], "branch " .. k) end
      expect_equal(b[1], two[i].profile)
    end
  end)

  it("records honest failures in their rows and goes on", function()
    -- b > tan(phi): only R makes it flow, and policy error refuses m' > m
    local function p(v)
      local t = problem(v)
      if v.friction == 0.25 then
        t.slope, t.policy = ava.slope { angle = 18, height = 2.4 }, "error"
        t.rheology = ava.coulomb_viscous { friction = 0.5, production_decay = 1 }
        t.rke = ava.rke.constant(500)
      end
      return t
    end
    local one = ava.sweep { over = over, run = function(v) return ava.solve(p(v)) end }
    local two = ava.sweep { over = over, problem = p, threads = 2 }
    expect_same_rows(one, two)
    local failed = 0
    for i = 1, #two do
      if two[i].friction == 0.25 then
        failed = failed + 1
        expect_match(two[i].error, "^ava%.solve: .*m' > m")
        expect_equal(two[i].mean_velocity, nil)
      else
        expect_equal(two[i].error, nil)
      end
    end
    expect_equal(failed, 6)
  end)

  it("stops at misuse with the grid point, keeping the rows before it", function()
    local function p(v)
      local t = problem(v)
      if v.friction == 0.30 and v.depth == 0.2 then t.points = 1 end
      return t
    end
    for _, threads in ipairs { 1, 2 } do
      local err = error_of(ava.sweep, { over = over, problem = p, threads = threads })
      expect_equal(err, "ava.sweep: solve failed at depth=0.2, friction=0.3, mean=300: "
                        .. "ava.solve: points = 1 is outside [2, inf)")
      local last = ava.sweep.last      -- (0.1, *, *) then (0.2, 0.2 and 0.25, *)
      expect_equal(#last, 12)
      expect_equal(last.complete, false)
      for i = 1, #last do expect_equal(last[i].mean_velocity, reference[i].mean_velocity) end
    end
    -- on_error = "record": the row says why, the sweep goes on
    local rows = ava.sweep { over = over, problem = p, threads = 2, on_error = "record" }
    expect_equal(#rows, 24)
    expect_equal(rows[13].error, "ava.solve: points = 1 is outside [2, inf)")
    expect_equal(rows[14].error, rows[13].error)
    expect_equal(rows[15].mean_velocity, reference[15].mean_velocity)
  end)

  it("keeps the rows before a stop when batches overlap (several chunks)", function()
    local index = {}
    for i = 1, 1500 do index[i] = i end
    local function p(v)
      if v.i == 1200 then error("no problem here", 0) end
      return { slope = s, rheology = ava.buser_bartelt { friction = 0.2 + v.i * 1e-4 },
               points = v.i == 700 and 1 or 11 }
    end
    for _, threads in ipairs { 1, 2, 3 } do
      local err = error_of(ava.sweep, { over = { i = index }, problem = p, threads = threads,
                                        keep_profiles = false })
      expect_equal(err, "ava.sweep: solve failed at i=700: ava.solve: points = 1 is outside "
                        .. "[2, inf)")
      expect_equal(#ava.sweep.last, 699)
      local rows = ava.sweep { over = { i = index }, problem = p, threads = threads,
                               on_error = "record" }
      expect_equal(#rows, 1500)
      expect_equal(rows[700].error, "ava.solve: points = 1 is outside [2, inf)")
      expect_equal(rows[1200].error, "no problem here")
      expect_equal(rows[1500].i, 1500)
      expect_true(rows[1500].profile ~= nil, "profiles kept")
    end
    local q = function(v)
      if v.i == 1200 then error("no problem here", 0) end
      return p { i = 1 }
    end
    expect_equal(error_of(ava.sweep, { over = { i = index }, problem = q, threads = 2 }),
                 "ava.sweep: problem failed at i=1200: no problem here")
    expect_equal(#ava.sweep.last, 1199)
  end)

  it("reports bad options of ava.solve as ava.solve does, with the grid point", function()
    local err = error_of(ava.sweep, { over = { x = { 1 } }, problem = function()
      return { slope = s, rheolgy = ava.newtonian {} }
    end })
    expect_equal(err, "ava.sweep: problem failed at x=1: ava.solve: unknown option "
                      .. "'rheolgy' (did you mean 'rheology'?)")
    err = error_of(ava.sweep, { over = { x = { 1 } }, problem = function() return 5 end })
    expect_match(err, "^ava%.sweep: problem failed at x=1: problem must return the options "
                      .. "of ava%.solve")
    local rows = ava.sweep { over = { x = { 1, 2 } }, problem = function(v)
      if v.x == 1 then return nil, "not this one" end
      return problem { friction = 0.2, depth = 0.2, mean = 300 }
    end, threads = 2 }
    expect_equal(rows[1].error, "not this one")
    expect_equal(rows[2].mean_velocity, reference[9].mean_velocity)
  end)

  it("calls progress for every row, in order", function()
    local seen = {}
    ava.sweep { over = over, problem = problem, threads = 2,
                progress = function(done, total, row)
                  seen[#seen + 1] = done
                  expect_equal(total, 24)
                  expect_true(row.mean_velocity ~= nil, "a finished row")
                end }
    expect_equal(#seen, 24)
    for i = 1, 24 do expect_equal(seen[i], i) end
  end)
end)

describe("threads", function()
  it("refuses a law written in Lua off the Lua thread, naming the option", function()
    local law = ava.custom_rheology(function(g, N) return 200 * g + 0.2 * N end)
    local err = error_of(ava.sweep, { over = { x = { 1, 2 } }, threads = 2, problem = function()
      return { slope = s, rheology = law }
    end })
    expect_equal(err, "ava.sweep: threads = 2: the rheology of the problem at x=1 is a Lua "
                      .. "function (ava.custom_rheology), and Lua runs on one thread only; "
                      .. "use threads = 1")
    local R = ava.rke.fn(function(z) return 100 * (2.4 - z) end)
    err = error_of(ava.sweep, { over = { x = { 1 } }, threads = 4, problem = function()
      return { slope = s, rheology = ava.buser_bartelt {}, rke = R }
    end })
    expect_equal(err, "ava.sweep: threads = 4: the rke of the problem at x=1 is a Lua "
                      .. "function (ava.rke.fn), and Lua runs on one thread only; use threads = 1")
    -- on the Lua thread they run, as in ava.solve
    local rows = ava.sweep { over = { x = { 1 } }, threads = 1, problem = function()
      return { slope = s, rheology = law, rke = R }
    end }
    expect_equal(rows[1].mean_velocity,
                 ava.solve { slope = s, rheology = law, rke = R }.mean_velocity)
    -- and an error inside one says where, with its traceback
    local bad = ava.rke.fn(function() error("no R here") end)
    err = error_of(ava.sweep, { over = { x = { 1 } }, problem = function()
      return { slope = s, rheology = ava.buser_bartelt {}, rke = bad }
    end })
    expect_match(err, "^ava%.sweep: solve failed at x=1: ava%.solve: .*no R here")
  end)

  it("names the option and its range when it is bad", function()
    local range = " is not an integer in [0, 256] or \"all\" (0 and \"all\": one thread per core)"
    for _, v in ipairs { 1.5, -1, 257, "many", true } do
      local shown = type(v) == "string" and ("'" .. v .. "'") or tostring(v)
      expect_equal(error_of(ava.sweep, { over = { x = { 1 } }, problem = problem, threads = v }),
                   "ava.sweep: threads = " .. shown .. range)
    end
    expect_equal(error_of(ava.sweep, { over = { x = { 1 } }, threads = 2,
                                       run = function() return 1 end }),
                 "ava.sweep: threads = 2 needs 'problem' or 'base' (the options of ava.solve) "
                 .. "instead of 'run': run is Lua code, and Lua runs on one thread only")
    expect_equal(error_of(ava.sweep, { over = { x = { 1 } }, problem = problem,
                                       run = function() return 1 end }),
                 "ava.sweep: give one of 'run' (any result), 'problem' (a function returning "
                 .. "the options of ava.solve) and 'base' (the options of ava.solve, varied by "
                 .. "the sweep)")
    -- 0 and "all" are every core; 2.0 is 2
    local rows = ava.sweep { over = { friction = { 0.2 }, depth = { 0.1 }, mean = { 300 } },
                             problem = problem, threads = 2.0 }
    expect_equal(rows[1].mean_velocity, ava.solve(problem(rows[1])).mean_velocity)
  end)
end)

describe("Ctrl-C in a parallel sweep", function()
  it("stops it and keeps the finished rows in order (host program)", function()
    -- the first progress call starts a shell that sends SIGINT to the host
    local out, err, code, seconds = run_in_host([[
local ava = require "avashear"
local s = ava.slope{ angle = 27, height = 2.4 }
local sent = false
local index = {}
for i = 1, 40000 do index[i] = i end
local function problem(v)
  return { slope = s, rheology = ava.buser_bartelt{ friction = 0.2 + 1e-6 * v.i },
           rke = ava.rke.exponential{ mean = 700, depth = 0.24 }, points = 1001 }
end
-- after Ctrl-C the engine stays stopped: the references come first
local want = {}
for k = 1, 16 do want[k * k * 100] = ava.solve(problem{ i = k * k * 100 }).mean_velocity end
local rows = ava.sweep{ over = { i = index }, problem = problem, threads = 2,
  keep_profiles = false, on_interrupt = "return",
  progress = function()
    if not sent then sent = true; os.execute("(sleep 0.2; kill -INT $PPID) &") end
  end }
local ok = rows.interrupted == true and rows.complete == false and #rows > 0 and #rows < 40000
for k = 1, #rows do
  ok = ok and rows[k].i == k and rows[k].error == nil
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

describe("core._batch_start", function()
  it("keeps its problems alive while the threads read them", function()
    -- The caller's table is emptied and the collector run while the batch
    -- solves: the job's own copy of the problems keeps their objects.
    local core = require "avashear.core"
    local items, want = {}, {}
    for i = 1, 32 do
      local opts = { slope = s, points = 501, rheology = ava.buser_bartelt{ friction = 0.15 + 0.005 * i },
                     rke = ava.rke.exponential{ mean = 300, depth = 0.2 } }
      want[i] = ava.solve(opts).mean_velocity
      items[i] = core._problem(opts)
    end
    local job = core._batch_start(items, 2, false)
    for i = 1, #items do items[i] = nil end
    for _ = 1, 5 do
      collectgarbage()
      local junk = {}
      for k = 1, 20000 do junk[k] = { k } end
    end
    local rows, out = {}, {}
    for i = 1, 32 do rows[i] = { i = i } end
    core._batch_rows(job, rows, out, 1, { "mean_velocity" }, false)
    for i = 1, 32 do expect_equal(out[i].mean_velocity, want[i]) end
  end)
end)
