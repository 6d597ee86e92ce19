-- Spec of avashear.sweep (pure Lua, against stand-in profiles): grid order,
-- what a run may return, failures, and interruption keeping finished rows.
--
--   lua5.4 spec_sweep.lua REPO_ROOT WORK_DIR

local root, work = assert(arg[1], "repository root"), assert(arg[2], "work dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root)
local sweep = require "avashear.sweep"
local csv = require "avashear.csv"

local function solve(v)   -- a stand-in for ava.solve
  return check.mock_profile(v.friction or 1, v.depth or 1)
end

check.it("sorted names, the last varies fastest", function()
  local rows = sweep{ over = { friction = { 1, 2, 3 }, depth = { 0.5, 1 } },
                      run = solve }
  check.equal(#rows, 6, "rows")
  local expected = { { 0.5, 1 }, { 0.5, 2 }, { 0.5, 3 }, { 1, 1 }, { 1, 2 },
                     { 1, 3 } }
  for i, e in ipairs(expected) do
    check.equal(rows[i].depth, e[1], "depth of row " .. i)
    check.equal(rows[i].friction, e[2], "friction of row " .. i)
  end
  check.equal(rows.complete, true, "complete")
  check.equal(rows.order[1], "depth", "order")
end)

check.it("order = {...} sets the nesting", function()
  local rows = sweep{ over = { friction = { 1, 2 }, depth = { 0.5, 1 } },
                      order = { "friction", "depth" }, run = solve }
  check.equal(rows[2].friction, 1, "outer loop")
  check.equal(rows[2].depth, 1, "inner loop")
end)

check.it("a profile gives its scalars and row.profile", function()
  local rows = sweep{ over = { friction = { 3 } }, run = solve }
  local p = solve{ friction = 3 }
  check.equal(rows[1].mean_velocity, p.mean_velocity, "U_m")
  check.equal(rows[1].plug_thickness, 0, "plug")
  check.truthy(rows[1].profile ~= nil, "profile kept")
  local lean = sweep{ over = { friction = { 3 } }, run = solve,
                      keep_profiles = false }
  check.equal(lean[1].profile, nil, "keep_profiles = false")
end)

check.it("a plain table or a number is kept as such", function()
  local rows = sweep{ over = { x = { 1, 2 } },
                      run = function(v) return { square = v.x ^ 2, tag = "t" } end }
  check.equal(rows[2].square, 4, "field")
  check.equal(rows[2].x, 2, "parameter")
  local numbers = sweep{ over = { x = { 1, 2 } },
                         run = function(v) return 10 * v.x end }
  check.equal(numbers[2].value, 20, "value")
  check.match(tostring(rows), "square", "shown in the table")
end)

check.it("nil, message (an honest failure) is recorded, the sweep goes on",
         function()
  local rows = sweep{ over = { x = { 1, 2, 3 } }, run = function(v)
    if v.x == 2 then return nil, "no steady profile" end
    return solve{ friction = v.x }
  end }
  check.equal(#rows, 3, "rows")
  check.equal(rows[2].error, "no steady profile", "error")
  check.equal(rows[3].mean_velocity, solve{ friction = 3 }.mean_velocity, "goes on")
  check.match(tostring(rows), "no steady profile", "error column")
end)

check.it("an error in run is raised with the grid point; finished rows kept",
         function()
  local err = check.error_of(sweep, { over = { x = { 1, 2, 3 } },
    run = function(v) if v.x == 3 then error("boom", 0) end return v.x end })
  check.equal(err, "ava.sweep: run failed at x=3: boom", "message")
  check.equal(#sweep.last, 2, "finished rows in sweep.last")
  check.equal(sweep.last.complete, false, "not complete")
end)

check.it("on_error = 'record' keeps going", function()
  local rows = sweep{ on_error = "record", over = { x = { 1, 2, 3 } },
    run = function(v) if v.x == 2 then error("boom", 0) end return v.x end }
  check.equal(#rows, 3, "rows")
  check.equal(rows[2].error, "boom", "error recorded")
end)

-- What the host does on Ctrl-C: the running code raises "interrupted".
local function interrupted_at(n)
  return function(v)
    if v.x == n then error("interrupted", 0) end
    return solve{ friction = v.x }
  end
end

check.it("Ctrl-C: the error is raised unchanged, rows kept in sweep.last",
         function()
  sweep.last = nil
  local err = check.error_of(sweep, { over = { x = { 1, 2, 3, 4 } },
                                      run = interrupted_at(3) })
  check.equal(err, "interrupted", "error unchanged")
  check.equal(#sweep.last, 2, "two rows kept")
  check.equal(sweep.last.interrupted, true, "flag")
  check.equal(sweep.last.total, 4, "total")
  check.match(tostring(sweep.last), "interrupted: 2 of 4 runs done", "table note")
end)

check.it("Ctrl-C with on_interrupt = 'return': the rows are returned",
         function()
  local rows = sweep{ over = { x = { 1, 2, 3, 4 } }, run = interrupted_at(2),
                      on_interrupt = "return" }
  check.equal(#rows, 1, "one row")
  check.equal(rows.interrupted, true, "flag")
  check.equal(rows.complete, false, "not complete")
end)

check.it("progress is called after every run", function()
  local seen = {}
  sweep{ over = { x = { 1, 2 } }, run = function(v) return v.x end,
         progress = function(done, total) seen[#seen + 1] = done .. "/" .. total end }
  check.equal(table.concat(seen, " "), "1/2 2/2", "calls")
end)

check.it("misuse names the option", function()
  check.match(check.error_of(sweep, { ovr = {}, run = solve }),
              "unknown option 'ovr'")
  check.match(check.error_of(sweep, { over = {}, run = solve }),
              "'over' must be a table")
  check.match(check.error_of(sweep, { over = { x = {} }, run = solve }),
              "'over.x' must be a non%-empty list")
  check.match(check.error_of(sweep, { over = { x = { 1 } } }),
              "'run' must be a function")
  check.match(check.error_of(sweep, { over = { x = { 1 } }, run = solve,
                                      order = { "y" } }),
              "'order' names 'y'")
  check.match(check.error_of(sweep, { over = { x = { 1 } }, run = solve,
                                      threads = 4 }),
              "threads = 4 needs 'problem'")
  check.match(check.error_of(sweep, { over = { x = { 1 } }, run = solve,
                                      threads = 1.5 }),
              "threads = 1.5 is not an integer in %[0, 256%] or \"all\"")
  check.match(check.error_of(sweep, { over = { x = { 1 } }, run = solve,
                                      on_error = "ignore" }),
              "'on_error' must be 'raise' or 'record'")
end)

check.it("linspace includes both ends", function()
  local v = sweep.linspace(0.2, 0.3, 3)
  check.equal(#v, 3, "count")
  check.equal(v[1], 0.2, "first")
  check.close(v[2], 0.25, 1e-15, 0, "middle")
  check.equal(v[3], 0.3, "last exactly")
  check.match(check.error_of(sweep.linspace, 0, 1, 0), "count must be")
end)

check.it("rows:column and rows:write_csv", function()
  local dir = check.fresh_dir(work, "spec_sweep")
  local rows = sweep{ over = { friction = { 1, 2 } }, run = solve }
  local u = rows:column("mean_velocity")
  check.equal(u[2], solve{ friction = 2 }.mean_velocity, "column")
  assert(rows:write_csv(dir .. "/sweep.csv"))
  local back, info = assert(csv.read(dir .. "/sweep.csv"))
  check.equal(info.columns[1], "friction", "parameter first")
  check.equal(info.columns[2], "mean_velocity [m/s]", "unit in header")
  check.equal(back[2]["mean_velocity [m/s]"], u[2], "value")
  check.no_temp_files(dir)
end)

os.exit(check.finish())
