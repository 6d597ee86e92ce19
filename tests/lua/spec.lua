-- tests/lua/spec.lua: a small spec runner: lua5.4 spec.lua FILE... (exit 1 on any failure).
--
-- A spec file calls describe(name, fn) and it(name, fn); inside, the
-- expectations below raise on failure.  Each `it` runs under xpcall, so
-- one failure does not hide the others.

local passed, failed, names = 0, 0, {}

function describe(name, fn)
  names[#names + 1] = name
  fn()
  names[#names] = nil
end

function it(name, fn)
  local title = table.concat(names, " ") .. " " .. name
  local ok, err = xpcall(fn, debug.traceback)
  if ok then
    passed = passed + 1
    print("ok     " .. title)
  else
    failed = failed + 1
    print("FAILED " .. title .. "\n" .. tostring(err):gsub("\n", "\n       "))
  end
end

local function fail(fmt, ...)
  error(fmt:format(...), 3)
end

-- |actual - expected| <= max(atol, rtol |expected|)
function expect_close(actual, expected, rtol, atol)
  if type(actual) ~= "number" or type(expected) ~= "number" then
    fail("expected numbers, got %s and %s", type(actual), type(expected))
  end
  local tol = math.max(atol or 0, (rtol or 0) * math.abs(expected))
  if not (math.abs(actual - expected) <= tol) then
    fail("%.17g is not within %.3g of %.17g (difference %.3g)", actual, tol,
         expected, math.abs(actual - expected))
  end
end

function expect_equal(actual, expected)
  if actual ~= expected then
    fail("expected %s, got %s", tostring(expected), tostring(actual))
  end
end

function expect_true(value, what)
  if not value then fail("expected %s", what or "a true value") end
end

function expect_match(s, pattern)
  if type(s) ~= "string" or not s:find(pattern) then
    fail("%q does not match %q", tostring(s), pattern)
  end
end

-- The error message of f(...), with the leading "file:line: " removed.
-- Runs shell command cmd; its stdout and stderr, and its exit code.
function shell(cmd)
  local err = os.tmpname()
  local pipe = io.popen(cmd .. " 2>" .. err)
  local out = pipe:read("a")
  local _, _, code = pipe:close()
  local f = io.open(err)
  local e = f:read("a")
  f:close()
  os.remove(err)
  return out, e, code
end

-- Every scalar of a profile, and its arrays, equal bit for bit (NaN too).
function same_number(a, b)
  return a == b or (a ~= a and b ~= b)
end

function expect_same_profile(p, q, where)
  local ava = require "avashear"
  for _, f in ipairs(ava._options.Profile.fields) do
    if not same_number(p[f.name], q[f.name]) then
      error(("%s: %s = %.17g, against %.17g"):format(where, f.name, p[f.name], q[f.name]), 2)
    end
  end
  for _, a in ipairs(ava._options.Profile.arrays) do
    local x, y = p[a.name], q[a.name]
    expect_equal(#x, #y)
    for i = 1, #x do
      if not same_number(x[i], y[i]) then
        error(("%s: %s[%d] = %s, against %s"):format(where, a.name, i, tostring(x[i]),
                                                     tostring(y[i])), 2)
      end
    end
  end
end

-- Two lists of sweep rows with the same fields, equal bit for bit (the
-- profiles left out).
function expect_same_rows(a, b)
  expect_equal(#a, #b)
  for i = 1, #a do
    for k, v in pairs(a[i]) do
      if k ~= "profile" and not same_number(b[i][k], v) then
        error(("row %d: %s = %s, against %s"):format(i, k, tostring(b[i][k]), tostring(v)), 2)
      end
    end
    for k in pairs(b[i]) do
      if a[i][k] == nil then error(("row %d: %s only on one side"):format(i, k), 2) end
    end
  end
end

-- Runs a Lua script (text) through the host program $AVASHEAR_HOST under
-- `timeout 120`: its stdout, stderr, exit code and the seconds it took;
-- nil when AVASHEAR_HOST is not set (the caller skips).
function run_in_host(code)
  local host = os.getenv("AVASHEAR_HOST")
  if not host then return nil end
  local script = os.tmpname()
  local f = io.open(script, "w")
  f:write(code)
  f:close()
  local t0 = os.time()
  local out, err, status = shell(("timeout 120 %q %q"):format(host, script))
  os.remove(script)
  return out, err, status, os.time() - t0
end

function error_of(f, ...)
  local ok, err = pcall(f, ...)
  if ok then fail("expected an error, got none") end
  return (tostring(err):gsub("^[^\n:]+:%d+: ", "", 1))
end

function expect_error(expected, f, ...)
  local ok, err = pcall(f, ...)
  if ok then fail("expected the error %q, got none", expected) end
  err = tostring(err):gsub("^[^\n:]+:%d+: ", "", 1)
  if err ~= expected then
    fail("expected the error\n  %s\ngot\n  %s", expected, err)
  end
end

for _, file in ipairs(arg) do
  local chunk, err = loadfile(file)
  if not chunk then
    failed = failed + 1
    print("FAILED loading " .. err)
  else
    local ok, e = xpcall(chunk, debug.traceback)
    if not ok then
      failed = failed + 1
      print("FAILED running " .. file .. "\n" .. e)
    end
  end
end

print(("%d passed, %d failed"):format(passed, failed))
os.exit(failed == 0 and passed > 0, true)   -- close the state: __gc runs
