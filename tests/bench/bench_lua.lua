-- bench_lua.lua: the Lua side of the profile benchmark, as a user writes it.
--
--   avashear tests/bench/bench_lua.lua MODE SETS OUT [THREADS]
--
-- MODE:
--   solve      a plain loop: for every set, build the slope, the law and the
--              R assumption, call ava.solve, keep p.mean_velocity
--   sweep      the same through ava.sweep{ over = { i = 1..n }, run = ... }
--              (the sets are not a grid, so the sweep runs over their index),
--              keep_profiles = false
--   problem    ava.sweep's problem form: problem = function(v) returns the
--              options of ava.solve, the sweep solves them (threads = 1)
--   threads    the problem form with threads = THREADS (default 2)
--   base       ava.sweep's base form: one ava.solve option table, the six
--              parameters varied side by side in C (cases = { angle =
--              {...}, ... }), keep_profiles = false, results = {
--              "mean_velocity" } (what the C loop keeps: U_m)
--   base_all   the same with every scalar result in the rows (the default)
--   base_threads  the base form with threads = THREADS
--   construct  the loop without ava.solve: what building the three objects
--              from option tables costs (a diagnostic of the binding)
--   prebuilt   the objects of every set built first (not timed), then the
--              loop of ava.solve alone: what one call costs beyond the C API
--              (a diagnostic of the binding)
--
-- Prints one JSON line: CPU seconds from os.clock (the clock of the C and
-- Python benchmarks too; with several threads, the CPU time of all of
-- them) and "wall", seconds of a monotonic clock; writes U_m, one a line,
-- to OUT.  The loop is warmed up on the first sets before it is timed.
local ava = require "avashear"

local mode, sets_path, out_path = arg[1], arg[2], arg[3]
local threads = math.tointeger(tonumber(arg[4] or "2"))
assert(mode and sets_path and out_path and threads,
       "usage: bench_lua.lua MODE SETS OUT [THREADS]")
local wallclock = require("avashear.core")._wallclock

local sets = {}
do
  local f = assert(io.open(sets_path))
  f:read("l")                                       -- header
  for line in f:lines() do
    local a, h, b, q, rm, z0 = line:match(
      "([^,]+),([^,]+),([^,]+),([^,]+),([^,]+),([^,]+)")
    sets[#sets + 1] = { angle = tonumber(a), height = tonumber(h),
                        friction = tonumber(b), production_decay = tonumber(q),
                        mean_rke = tonumber(rm), depth = tonumber(z0) }
  end
  f:close()
end
local n = #sets

-- The three objects of a set, its ava.solve options, its profile.
local function construct_one(s)
  local slope = ava.slope{ angle = s.angle, height = s.height,
                           density = 350, gravity = 9.81 }
  local law = ava.buser_bartelt{ friction = s.friction,
                                 production_decay = s.production_decay }
  local rke = ava.rke.exponential{ mean = s.mean_rke, depth = s.depth }
  return slope, law, rke
end

local function problem_one(s)
  local slope, law, rke = construct_one(s)
  return { slope = slope, rheology = law, rke = rke }
end

local function solve_one(s)
  return ava.solve(problem_one(s))
end

local um = {}
local run
if mode == "solve" then
  run = function(first, last)
    for i = first, last do um[i] = solve_one(sets[i]).mean_velocity end
  end
elseif mode == "sweep" then
  run = function(first, last)
    local index = {}
    for i = first, last do index[#index + 1] = i end
    local rows = ava.sweep{
      over = { i = index },
      run = function(v) return solve_one(sets[v.i]) end,
      keep_profiles = false,
    }
    for k, row in ipairs(rows) do um[first + k - 1] = row.mean_velocity end
  end
elseif mode == "problem" or mode == "threads" then
  local nthreads = mode == "threads" and threads or 1
  run = function(first, last)
    local index = {}
    for i = first, last do index[#index + 1] = i end
    local rows = ava.sweep{
      over = { i = index },
      problem = function(v) return problem_one(sets[v.i]) end,
      keep_profiles = false,
      threads = nthreads,
    }
    for k, row in ipairs(rows) do um[first + k - 1] = row.mean_velocity end
  end
elseif mode == "base" or mode == "base_all" or mode == "base_threads" then
  local nthreads = mode == "base_threads" and threads or 1
  local results = mode ~= "base_all" and { "mean_velocity" } or nil
  local base = {
    slope = ava.slope{ angle = 30, height = 1, density = 350, gravity = 9.81 },
    rheology = ava.buser_bartelt{ friction = 0.3, production_decay = 1 },
    rke = ava.rke.exponential{ mean = 100, depth = 0.1 },
  }
  local keys = { angle = "angle", height = "height", friction = "friction",
                 production_decay = "production_decay", mean = "mean_rke",
                 depth = "depth" }
  -- The sets as the six lists the base form takes, made before the timed
  -- loop (as the C loop's sets are read into an array before its loop).
  local columns = {}
  for name, key in pairs(keys) do
    local list = {}
    for i = 1, n do list[i] = sets[i][key] end
    columns[name] = list
  end
  run = function(first, last)
    local cases = columns
    if first ~= 1 or last ~= n then            -- the warm-up's first sets
      cases = {}
      for name, list in pairs(columns) do
        cases[name] = table.move(list, first, last, 1, {})
      end
    end
    local rows = ava.sweep{ base = base, cases = cases, results = results,
                            keep_profiles = false, threads = nthreads }
    for k, row in ipairs(rows) do um[first + k - 1] = row.mean_velocity end
  end
elseif mode == "prebuilt" then
  local built = {}
  for i = 1, n do built[i] = { construct_one(sets[i]) } end
  run = function(first, last)
    for i = first, last do
      local o = built[i]
      um[i] = ava.solve{ slope = o[1], rheology = o[2], rke = o[3] }.mean_velocity
    end
  end
elseif mode == "construct" then
  run = function(first, last)
    for i = first, last do construct_one(sets[i]); um[i] = 0 end
  end
else
  error("unknown mode " .. tostring(mode))
end

run(1, math.min(n, 500))                           -- warm-up
collectgarbage()
local w0, t0 = wallclock(), os.clock()
run(1, n)
local t, w = os.clock() - t0, wallclock() - w0

local f = assert(io.open(out_path, "w"))
for i = 1, n do f:write(string.format("%.17g\n", um[i])) end
f:close()
print(string.format('{"mode": "lua", "lua_mode": "%s", "sets": %d, "seconds": %.9g, '
                    .. '"wall": %.9g, "threads": %d, "lua": "%s"}',
                    mode, n, t, w, (mode == "threads" or mode == "base_threads") and threads or 1, _VERSION))
