-- tests/lua/callback_spec.lua: Lua callbacks (custom rheology, R(z)): errors with tracebacks, nesting, coroutines.

local ava = require "avashear"

local RHO, G = 350, 9.81
local phi, h, m = 18, 2.4, 200
local s = ava.slope { angle = phi, height = h }
local Um = RHO * G * math.sin(math.rad(phi)) * h * h / (3 * m)

describe("an error inside a Lua callback", function()
  it("is raised with the engine's message, the Lua error and its traceback", function()
    local c = ava.custom_rheology(function(gdot) if gdot > 1 then error("boom") end return m * gdot end)
    local msg = error_of(ava.solve, { slope = s, rheology = c })
    expect_match(msg, "^ava%.solve: custom_rheology: stress function failed at shear rate ")
    expect_match(msg, "\n[^\n]*callback_spec%.lua:%d+: boom\nstack traceback:\n")
    expect_match(msg, "in function 'error'")
  end)

  it("reports a result that is not a number", function()
    local c = ava.custom_rheology(function() return "much" end)
    local msg = error_of(ava.solve, { slope = s, rheology = c })
    expect_match(msg, "custom rheology stress%(shear_rate, normal_stress, rke%) %[Pa%]: "
                   .. "the function returned string, expected a number")
  end)

  it("reports an R(z) function's failure and a non-string error object", function()
    local f = ava.rke.fn(function(z) if z > 1 then error({}) end return 100 end)
    local msg = error_of(ava.solve, { slope = s, rheology = ava.buser_bartelt {}, rke = f })
    expect_match(msg, "^ava%.solve: rke fn: ")
    expect_match(msg, "%(error object is a table value%)")
  end)

  it("reports a negative R from a function as a bad value", function()
    local f = ava.rke.fn(function() return -1 end)
    expect_error("ava.solve: rke fn: R(z = 0 m) = -1 J/m^3 is outside [0, inf) J/m^3",
                 ava.solve, { slope = s, rheology = ava.buser_bartelt {}, rke = f })
  end)

  it("leaves the objects usable", function()
    local fail = true
    local c = ava.custom_rheology(function(gdot)
      if fail then error("once") end
      return m * gdot
    end)
    expect_true(not pcall(ava.solve, { slope = s, rheology = c }), "the first call fails")
    fail = false
    expect_close(ava.solve { slope = s, rheology = c }.mean_velocity, Um, 1e-9)
  end)
end)

describe("callbacks", function()
  it("may solve another problem, with the same object, inside the callback", function()
    local inner, c
    c = ava.custom_rheology(function(gdot)
      if inner == nil then
        inner = false
        inner = ava.solve { slope = s, rheology = c }.mean_velocity
        -- a failing inner solve, caught here, must not disturb the outer one
        assert(not pcall(ava.solve, { slope = s, rheology = c, points = 1 }))
      end
      return m * gdot
    end)
    -- extra arguments shift the outer call's stack slots away from the inner's
    local p = ava.solve({ slope = s, rheology = c }, 1, 2, 3)
    expect_close(inner, Um, 1e-9)
    expect_close(p.mean_velocity, Um, 1e-9)
  end)

  it("run in the coroutine that calls ava.solve", function()
    local main = coroutine.running()
    local seen
    local c = ava.custom_rheology(function(gdot)
      seen = coroutine.running()
      return m * gdot
    end)
    local co = coroutine.create(function() return ava.solve { slope = s, rheology = c }.mean_velocity end)
    local ok, U = coroutine.resume(co)
    expect_true(ok, tostring(U))
    expect_close(U, Um, 1e-9)
    expect_equal(seen, co)
    expect_true(seen ~= main, "not the main thread")
  end)

  it("cannot yield across the engine, and say so", function()
    local c = ava.custom_rheology(function(gdot) coroutine.yield() return m * gdot end)
    local co = coroutine.wrap(function() return pcall(ava.solve, { slope = s, rheology = c }) end)
    local ok, msg = co()
    expect_equal(ok, false)
    expect_match(msg, "yield across")
  end)

  it("stay alive as long as the object", function()
    local c = ava.custom_rheology(function(gdot) return m * gdot end)
    local p = ava.solve { slope = s, rheology = c }
    c = nil
    collectgarbage()
    collectgarbage()
    local q = ava.solve(p.problem)
    expect_close(q.mean_velocity, Um, 1e-9)
  end)
end)
