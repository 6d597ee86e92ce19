-- tests/lua/rke_spec.lua: every R(z) assumption against its own formula (physics.md 3).

local ava = require "avashear"

local RHO, G = 350, 9.81
local phi, h = 30, 2.4
local s = ava.slope { angle = phi, height = h }
local r = ava.rheology { friction = 0.2554, viscosity = 200, production_decay = 1.0737 }

local function solve(R, extra)
  local o = { slope = s, rheology = r, rke = R }
  for k, v in pairs(extra or {}) do o[k] = v end
  return ava.solve(o)
end

describe("ava.rke.exponential", function()
  it("given R0: R = R0 exp(-z/z0) and R_m = R0 (z0/h)(1 - exp(-h/z0))", function()
    local R0, z0 = 2500, 0.24
    local p = solve(ava.rke.exponential { base = R0, depth = z0 })
    for i = 1, #p.z, 10 do
      expect_close(p.rke[i], R0 * math.exp(-p.z[i] / z0), 1e-12, 1e-9)
    end
    expect_close(p.mean_rke, R0 * (z0 / h) * (1 - math.exp(-h / z0)), 1e-9)
  end)

  it("given R_m: R0 = R_m h / (z0 (1 - exp(-h/z0)))", function()
    local Rm, z0 = 700, 0.034
    local p = solve(ava.rke.exponential { mean = Rm, depth = z0 })
    expect_close(p.rke[1], Rm * h / (z0 * (1 - math.exp(-h / z0))), 1e-12)
    expect_close(p.mean_rke, Rm, 1e-8)
  end)

  it("prints its formula with its numbers", function()
    local text = tostring(ava.rke.exponential { mean = 700, depth = 0.24 })
    expect_match(text, "700 J/m%^3")
    expect_match(text, "0%.24 m")
    expect_match(text, "exp")
  end)
end)

describe("ava.rke.none and ava.rke.constant", function()
  it("R = 0 gives the same profile as no R at all", function()
    local a = solve(ava.rke.none())
    local b = ava.solve { slope = s, rheology = r }
    expect_equal(a.mean_rke, 0)
    expect_close(a.mean_velocity, b.mean_velocity, 1e-14)
    expect_equal(b.problem.rke, nil)
  end)

  it("R = value everywhere, given positionally or by name", function()
    local a = solve(ava.rke.constant(400))
    local b = solve(ava.rke.constant { value = 400 })
    for i = 1, #a.rke, 25 do expect_equal(a.rke[i], 400) end
    expect_close(a.mean_rke, 400, 1e-12)
    expect_close(b.mean_velocity, a.mean_velocity, 1e-14)
    -- constant R adds 2 sqrt(m q R)/m to gdot everywhere (n = 1, no plug)
    local none = solve(ava.rke.none())
    local extra = 2 * math.sqrt(200 * 1.0737 * 400) / 200
    expect_close(a.basal_shear_rate - none.basal_shear_rate, extra, 1e-9)
    expect_close(a.mean_velocity - none.mean_velocity, extra * h / 2, 1e-9)
  end)
end)

describe("ava.rke.linear, ava.rke.table and ava.rke.fn", function()
  it("linear: R from base at z = 0 to top at z = h, R_m = (base + top)/2", function()
    local p = solve(ava.rke.linear { base = 1000, top = 200 })
    for i = 1, #p.z, 20 do
      expect_close(p.rke[i], 1000 + (200 - 1000) * p.z[i] / h, 1e-12, 1e-9)
    end
    expect_close(p.mean_rke, 600, 1e-10)
  end)

  it("table: piecewise linear through the nodes; the mean is the trapezoid sum", function()
    local z, v = { 0, 0.1, 0.5, 2.4 }, { 3000, 1000, 100, 0 }
    local R = ava.rke.table { z = z, value = v }
    z[2] = 99                            -- the object owns a copy
    local p = solve(R)
    expect_close(p.rke[1], 3000, 1e-12)
    local zz = { 0, 0.1, 0.5, 2.4 }
    local area = 0
    for i = 1, 3 do area = area + (zz[i + 1] - zz[i]) * (v[i] + v[i + 1]) / 2 end
    expect_close(p.mean_rke, area / h, 1e-9)
    expect_equal(R.z[2], 0.1)
    expect_equal(#R.value, 4)
  end)

  it("fn: a Lua function of z; linear R written as a function matches rke.linear", function()
    local seen = 0
    local f = ava.rke.fn(function(z)
      seen = math.max(seen, z)
      return 1000 - 800 * z / h
    end)
    local a = solve(f)
    local b = solve(ava.rke.linear { base = 1000, top = 200 })
    expect_close(a.mean_velocity, b.mean_velocity, 1e-9)
    expect_close(a.mean_rke, 600, 1e-9)
    expect_close(seen, h, 1e-12)
    expect_match(tostring(ava.rke.fn { fn = function() return 0 end, label = "zero R" }), "zero R")
  end)
end)

describe("ava.rke.balance", function()
  -- One material: the rheology's q and the balance's alpha, beta agree.
  local alpha, beta = 0.2, 0.8
  local ratio = alpha / beta
  local function law(b)
    return ava.rheology { friction = b, viscosity = 200, alpha = alpha, beta = beta }
  end

  it("with D >= 0 has one branch and R = (alpha/beta) S gdot at every height", function()
    local p = ava.solve { slope = ava.slope { angle = 27, height = 2 }, rheology = law(0.2),
                          rke = ava.rke.balance { alpha = alpha, beta = beta } }
    expect_equal(#p.branches, 1)
    expect_equal(p.branches[1], p)
    expect_equal(p.branch, 1)
    for i = 1, #p.z do
      expect_close(p.rke[i], ratio * p.stress[i] * p.shear_rate[i], 1e-9, 1e-9)
    end
    -- steady, no diffusion: beta int R dz = alpha int S gdot dz
    expect_close(beta * 2 * p.mean_rke, alpha * p.dissipation, 1e-9)
  end)

  it("with D < 0 returns every branch under allow, only the jammed one under clip", function()
    local phi2, h2, b, m = 28, 2, 0.6, 200
    local Gs = RHO * G * math.sin(math.rad(phi2))
    local C = RHO * G * (math.sin(math.rad(phi2)) - b * math.cos(math.rad(phi2)))
    -- roots sqrt(R) = c (h - z), c = A +- sqrt(A^2 + B) (physics.md 3.5)
    local q = beta / (1 - alpha)
    local A, B = ratio * Gs * math.sqrt(m * q) / m, ratio * Gs * C / m
    local expected = { 0, (A - math.sqrt(A * A + B)) ^ 2 * h2 * h2 / 3,
                          (A + math.sqrt(A * A + B)) ^ 2 * h2 * h2 / 3 }
    local problem = { slope = ava.slope { angle = phi2, height = h2 }, rheology = law(b),
                      rke = ava.rke.balance { alpha = alpha, beta = beta }, policy = "allow" }
    local p = ava.solve(problem)
    expect_equal(#p.branches, 3)
    local got = {}
    for i, br in ipairs(p.branches) do
      expect_equal(br.branch, i)
      got[i] = br.mean_rke
      for j = 1, #br.z, 10 do
        expect_close(br.rke[j], ratio * br.stress[j] * br.shear_rate[j], 1e-8, 1e-8)
      end
    end
    table.sort(got)
    for i = 1, 3 do expect_close(got[i], expected[i], 1e-8, 1e-9) end
    problem.policy = "clip"
    local c = ava.solve(problem)
    expect_equal(#c.branches, 1)
    expect_close(c.mean_velocity, 0, 0, 1e-14)
  end)
end)

describe("ava.rke.diffusive", function()
  local alpha, beta = 0.2, 1
  it("insulated: beta int R dz = alpha int S gdot dz", function()
    local p = solve(ava.rke.diffusive { alpha = alpha, beta = beta, diffusivity = 0.05 })
    expect_close(beta * h * p.mean_rke, alpha * p.dissipation, 1e-5)
    expect_close(p.rke_top_outflow, 0, 0, 1e-6)
  end)

  it("holds a prescribed value at the base", function()
    local R = ava.rke.diffusive { alpha = alpha, beta = beta, diffusivity = 0.05,
                                  base = { value = 1500 }, top = { flux = 0 }, cells = 400 }
    local p = solve(R)
    expect_close(p.rke[1], 1500, 1e-9)
    expect_equal(R.base.value, 1500)
    expect_equal(R.cells, 400)
    expect_match(tostring(R), "400")
  end)

  it("has zero-flux boundaries and 2000 cells by default", function()
    local R = ava.rke.diffusive { alpha = alpha, beta = beta, diffusivity = 0.05 }
    expect_equal(R.base.flux, 0)
    expect_equal(R.top.flux, 0)
    expect_equal(R.cells, 2000)
  end)
end)

describe("R objects", function()
  it("rebuild from options() and change with with{}", function()
    local R = ava.rke.exponential { mean = 700, depth = 0.24 }
    expect_equal(R.kind, "rke.exponential")
    expect_equal(tostring(ava.rke.exponential(R:options())), tostring(R))
    local R2 = R:with { base = 2000 }   -- base replaces mean
    expect_equal(R2.mean, nil)
    expect_equal(R2.base, 2000)
    expect_equal(R2.depth, 0.24)
  end)
end)
