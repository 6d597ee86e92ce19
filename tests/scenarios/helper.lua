-- tests/scenarios/helper.lua: what the scenario checks and the pure-Lua
-- specs share: named checks that keep going after a failure, closeness
-- with a stated tolerance, running a scenario for its results table, and
-- a look into a folder for stray temp files.
--
--   local check = dofile(ROOT .. "/tests/scenarios/helper.lua")
--   check.it("Newtonian U_m", function() check.close(p.mean_velocity, u, 1e-8) end)
--   os.exit(check.finish())

local check = {}

local format = string.format
local passed, failed = 0, 0

-- Runs fn as one named check; a failure is reported and counted, and the
-- next check runs.
function check.it(name, fn)
  local ok, err = xpcall(fn, debug.traceback)
  if ok then
    passed = passed + 1
    print("ok      " .. name)
  else
    failed = failed + 1
    print("FAILED  " .. name .. "\n        "
          .. tostring(err):gsub("\n", "\n        "))
  end
end

local function fail(msg, ...)
  error(format(msg, ...), 3)
end
check.fail = fail

-- |actual - expected| <= rtol |expected| + atol.
function check.close(actual, expected, rtol, atol, what)
  if type(actual) ~= "number" or type(expected) ~= "number" then
    fail("%s: expected numbers, got %s and %s", what or "value", type(actual),
         type(expected))
  end
  local tol = (rtol or 0) * math.abs(expected) + (atol or 0)
  if not (math.abs(actual - expected) <= tol) then
    fail("%s: %.17g is not within %.3g of %.17g (off by %.3g)", what or "value",
         actual, tol, expected, math.abs(actual - expected))
  end
end

function check.equal(actual, expected, what)
  if actual ~= expected then
    fail("%s: expected %s, got %s", what or "value", tostring(expected),
         tostring(actual))
  end
end

function check.truthy(value, what)
  if not value then fail("expected %s", what or "a true value") end
end

function check.match(text, pattern, what)
  if type(text) ~= "string" or not text:find(pattern) then
    fail("%s: %q does not match %q", what or "text", tostring(text), pattern)
  end
end

-- The error raised by fn(...), or a failure if it returns.
function check.error_of(fn, ...)
  local ok, err = pcall(fn, ...)
  if ok then fail("expected an error, the call returned") end
  return tostring(err)
end

-- Puts the repository's pure-Lua modules (root/lua) and, if given, the
-- folder holding avashear/core.so first on the module search paths, so a
-- check runs against this tree whatever LUA_PATH says.
function check.paths(root, cmod_dir)
  package.path = root .. "/lua/?.lua;" .. root .. "/lua/?/init.lua;"
                 .. package.path
  if cmod_dir and cmod_dir ~= "" then
    package.cpath = cmod_dir .. "/?.so;" .. package.cpath
  end
end

-- Loads scenarios/NAME.lua from the repository at root and runs it with
-- the given key=value arguments; returns its results table.
function check.run_scenario(root, name, ...)
  local path = root .. "/scenarios/" .. name .. ".lua"
  local chunk = assert(loadfile(path))
  local results = chunk(...)
  if type(results) ~= "table" then
    error(format("%s returned %s, not a results table", path, type(results)))
  end
  return results
end

function check.file_exists(path)
  local file = io.open(path, "rb")
  if file then file:close() return true end
  return false
end

function check.read_file(path)
  local file = assert(io.open(path, "rb"))
  local text = file:read("a")
  file:close()
  return text
end

-- Names in a folder (without . and ..).
function check.list(dir)
  local names = {}
  local pipe = assert(io.popen("ls -a '" .. dir:gsub("'", "'\\''") .. "'"))
  for name in pipe:lines() do
    if name ~= "." and name ~= ".." then names[#names + 1] = name end
  end
  pipe:close()
  return names
end

-- Fails if a temp file of an atomic write (".NAME.*.tmp") is left in dir.
function check.no_temp_files(dir)
  for _, name in ipairs(check.list(dir)) do
    if name:match("%.tmp$") or name:match("%.tmp%-") then
      fail("temp file left behind in %s: %s", dir, name)
    end
  end
end

-- A fresh, empty folder under base.
function check.fresh_dir(base, name)
  local dir = base .. "/" .. name
  os.execute("rm -rf '" .. dir .. "' && mkdir -p '" .. dir .. "'")
  return dir
end

local signatures = {
  png = "\137PNG\r\n\26\n",
  pdf = "%PDF",
}
-- Fails unless path holds a picture of the given kind (png, pdf, svg).
function check.picture(path, kind)
  check.truthy(check.file_exists(path), "a file at " .. path)
  local text = check.read_file(path)
  if kind == "svg" then
    check.match(text:sub(1, 400), "<svg", path)
  else
    check.equal(text:sub(1, #signatures[kind]), signatures[kind],
                path .. " signature")
  end
end

-- A stand-in for a profile from ava.solve, for the pure-Lua specs: the
-- Newtonian u = k (h z - z^2/2) [m/s] with k [1/(m s)], a constant R
-- [J/m^3], as a table with a metatable (as a solved profile has one).
function check.mock_profile(k, height, rke, points)
  points, rke = points or 11, rke or 0
  local p = { z = {}, u = {}, shear_rate = {}, rke = {}, stress = {} }
  for i = 1, points do
    local z = height * (i - 1) / (points - 1)
    p.z[i], p.u[i] = z, k * (height * z - z * z / 2)
    p.shear_rate[i], p.rke[i] = k * (height - z), rke
    p.stress[i] = 200 * k * (height - z)
  end
  p.mean_velocity = k * height ^ 2 / 3
  p.surface_velocity = k * height ^ 2 / 2
  p.mean_rke = rke
  p.basal_shear_rate = k * height
  p.plug_thickness = 0
  p.surface_factor, p.shear_factor, p.momentum_factor = 1.5, 3, 1.2
  p.dissipation = 200 * k * k * height ^ 3 / 3
  p.gravity_work = p.dissipation
  return setmetatable(p, { __name = "mock profile" })
end

-- Prints the tally; returns the exit status for os.exit.
function check.finish()
  print(format("%d passed, %d failed", passed, failed))
  return failed == 0 and 0 or 1
end

return check
