-- tests/lua/rheology_spec.lua: every rheology constructor against closed-form profiles (physics.md 7).

local ava = require "avashear"

local RHO, G = 350, 9.81
local rad = math.rad

-- u(z) of the profile against f(z) at every output point, and U_m against
-- the mean of f computed independently (Simpson, 2000 intervals).
local function mean_of(f, h)
  local n, sum = 2000, f(0) + f(h)
  for i = 1, n - 1 do sum = sum + (i % 2 == 1 and 4 or 2) * f(h * i / n) end
  return sum * (h / n) / 3 / h
end

local function expect_profile(p, f, h, rtol)
  local scale = math.abs(f(h))
  for i = 1, #p.z do
    expect_close(p.u[i], f(p.z[i]), rtol, rtol * scale)
  end
  expect_close(p.mean_velocity, mean_of(f, h), rtol)
  expect_close(p.surface_velocity, f(h), rtol)
end

describe("ava.newtonian", function()
  it("gives u = (rho g sin(phi)/m)(h z - z^2/2)", function()
    local phi, h, m = 18, 2.4, 200
    local s = ava.slope { angle = phi, height = h }
    local p = ava.solve { slope = s, rheology = ava.newtonian { viscosity = m } }
    local K = RHO * G * math.sin(rad(phi)) / m
    expect_profile(p, function(z) return K * (h * z - z * z / 2) end, h, 1e-9)
    expect_close(p.mean_velocity, K * h * h / 3, 1e-10)      -- U_m = rho g sin h^2 / (3 m)
    expect_close(p.basal_shear_rate, K * h, 1e-10)
    expect_close(p.plug_thickness, 0, 0, 1e-12)
    expect_close(p.stress[1], RHO * G * math.sin(rad(phi)) * h, 1e-12)
    expect_close(p.normal_stress[1], RHO * G * math.cos(rad(phi)) * h, 1e-12)
  end)

  it("has a = b = q = 0 and n = 1 by default", function()
    local r = ava.newtonian {}
    expect_equal(r.cohesion, 0)
    expect_equal(r.friction, 0)
    expect_equal(r.production_decay, 0)
    expect_equal(r.exponent, 1)
    expect_equal(r.kind, "newtonian")
  end)

  it("prints its law with its numbers and units", function()
    local text = tostring(ava.newtonian { viscosity = 123.5 })
    expect_match(text, "123%.5 Pa s")
    expect_match(text, "S = ")
    expect_match(text, "1/s")
  end)
end)

describe("ava.bingham", function()
  it("has a plug of thickness a/(rho g sin(phi)) and the sheared parabola below", function()
    local phi, h, m, a = 25, 2.0, 150, 900
    local Gs = RHO * G * math.sin(rad(phi))
    local zp = h - a / Gs
    local function u(z)
      z = math.min(z, zp)
      return (Gs * (h * z - z * z / 2) - a * z) / m
    end
    local p = ava.solve { slope = ava.slope { angle = phi, height = h },
                          rheology = ava.bingham { cohesion = a, viscosity = m } }
    expect_close(p.plug_thickness, a / Gs, 1e-8)
    expect_profile(p, u, h, 1e-8)
    expect_equal(p.state[#p.state], "rigid")
    expect_equal(p.state[1], "sheared")
  end)

  it("defaults to a positive cohesion", function()
    expect_true(ava.bingham {}.cohesion > 0, "a > 0")
    expect_match(tostring(ava.bingham { cohesion = 750 }), "750 Pa")
  end)
end)

describe("ava.coulomb_viscous", function()
  it("flows as a parabola with C = rho g (sin(phi) - b cos(phi))", function()
    local phi, h, m, b = 27, 3.0, 200, 0.3
    local C = RHO * G * (math.sin(rad(phi)) - b * math.cos(rad(phi)))
    local p = ava.solve { slope = ava.slope { angle = phi, height = h },
                          rheology = ava.coulomb_viscous { friction = b, viscosity = m } }
    expect_profile(p, function(z) return C / m * (h * z - z * z / 2) end, h, 1e-9)
  end)

  it("does not flow when tan(phi) <= b", function()
    local p = ava.solve { slope = ava.slope { angle = 18, height = 2.4 },
                          rheology = ava.coulomb_viscous { friction = 0.5 } }
    expect_close(p.mean_velocity, 0, 0, 1e-14)
    expect_close(p.plug_thickness, 2.4, 1e-12)
    -- below the free surface (at z = h, S = N = 0 is the boundary)
    for i = 1, #p.state - 1 do expect_equal(p.state[i], "rigid") end
  end)
end)

describe("ava.bagnold", function()
  it("gives u = (2/3) sqrt(C/m) (h^(3/2) - (h - z)^(3/2))", function()
    local phi, h, m, b = 30, 1.5, 5, 0.2
    local C = RHO * G * (math.sin(rad(phi)) - b * math.cos(rad(phi)))
    local p = ava.solve { slope = ava.slope { angle = phi, height = h },
                          rheology = ava.bagnold { viscosity = m, friction = b } }
    expect_equal(p.problem.rheology.exponent, 2)
    expect_profile(p, function(z)
      return 2 / 3 * math.sqrt(C / m) * (h ^ 1.5 - (h - z) ^ 1.5)
    end, h, 1e-8)
  end)
end)

describe("ava.mu_i", function()
  it("gives the Bagnold shape with I = I0 (tan(phi) - mu_s)/(mu_2 - tan(phi))", function()
    local phi, h = 25, 0.05
    local o = { mu_s = 0.38, mu_2 = 0.64, i0 = 0.279, grain_diameter = 5e-4,
                particle_density = 2450 }
    local t = math.tan(rad(phi))
    local I = o.i0 * (t - o.mu_s) / (o.mu_2 - t)
    local k = I / o.grain_diameter * math.sqrt(RHO * G * math.cos(rad(phi)) / o.particle_density)
    local p = ava.solve { slope = ava.slope { angle = phi, height = h },
                          rheology = ava.mu_i(o) }
    expect_profile(p, function(z) return 2 / 3 * k * (h ^ 1.5 - (h - z) ^ 1.5) end, h, 1e-7)
    local r = ava.mu_i(o)
    expect_equal(r.mu_2, 0.64)
    expect_match(tostring(r), "0%.279")
  end)
end)

-- n = 1 with R: gdot = max(0, (D + 2 sqrt(m q R))/m), D = S - b N
-- (physics.md 2.2), integrated here independently.
local function buser_bartelt_reference(phi, h, b, m, q, R)
  local Gs, Gc = RHO * G * math.sin(rad(phi)), RHO * G * math.cos(rad(phi))
  local function gdot(z)
    local D = (Gs - b * Gc) * (h - z)
    return math.max(0, (D + 2 * math.sqrt(m * q * R(z))) / m)
  end
  local function integral(f, a, c, n)
    local s = f(a) + f(c)
    for i = 1, n - 1 do s = s + (i % 2 == 1 and 4 or 2) * f(a + (c - a) * i / n) end
    return s * (c - a) / n / 3
  end
  local function u(z) return integral(gdot, 0, z, 4000) end
  -- U_m = (1/h) int_0^h (h - z) gdot dz (integration by parts, u0 = 0)
  local Um = integral(function(z) return (h - z) * gdot(z) end, 0, h, 20000) / h
  return u, Um
end

describe("ava.rheology (Norem family with R)", function()
  local phi, h, b, m, q = 30, 2.4, 0.2554, 200, 1.0737
  local R0, z0 = 3000, 0.3
  local R = function(z) return R0 * math.exp(-z / z0) end

  it("matches the closed-form n = 1 inversion under exponential R", function()
    local u, Um = buser_bartelt_reference(phi, h, b, m, q, R)
    local p = ava.solve {
      slope = ava.slope { angle = phi, height = h },
      rheology = ava.rheology { cohesion = 0, friction = b, friction_exponent = 1,
                                viscosity = m, exponent = 1, production_decay = q },
      rke = ava.rke.exponential { base = R0, depth = z0 },
    }
    expect_close(p.mean_velocity, Um, 1e-8)
    for _, i in ipairs { 2, 11, 51, 101, 201 } do
      expect_close(p.u[i], u(p.z[i]), 1e-8)
    end
  end)

  it("takes q as production_decay or as alpha and beta, q = beta/(1 - alpha)", function()
    local s = ava.slope { angle = phi, height = h }
    local Rk = ava.rke.exponential { base = R0, depth = z0 }
    local a = ava.solve { slope = s, rke = Rk,
      rheology = ava.rheology { friction = b, viscosity = m, production_decay = 1.0 } }
    local c = ava.solve { slope = s, rke = Rk,
      rheology = ava.rheology { friction = b, viscosity = m, alpha = 0.2, beta = 0.8 } }
    expect_close(c.mean_velocity, a.mean_velocity, 1e-12)
    local r = ava.rheology { friction = b, alpha = 0.2, beta = 0.8 }
    expect_equal(r.production_decay, nil)
    expect_equal(r.alpha, 0.2)
  end)

  it("ava.buser_bartelt is the paper's law (n = 1, a = 0, with R)", function()
    local r = ava.buser_bartelt {}
    expect_equal(r.exponent, 1)
    expect_equal(r.cohesion, 0)
    expect_true(r.production_decay > 0 or (r.alpha and r.beta), "q > 0")
    local u, Um = buser_bartelt_reference(phi, h, 0.31, m, 1.0737, R)
    local p = ava.solve { slope = ava.slope { angle = phi, height = h },
      rheology = ava.buser_bartelt { friction = 0.31, viscosity = m, production_decay = 1.0737 },
      rke = ava.rke.exponential { base = R0, depth = z0 } }
    expect_close(p.mean_velocity, Um, 1e-8)
  end)

  it("rebuilds itself from options() and changes with with{}", function()
    local r = ava.rheology { friction = b, viscosity = m, production_decay = q }
    local again = ava.rheology(r:options())
    expect_equal(tostring(again), tostring(r))
    local r2 = r:with { friction = 0.3 }
    expect_equal(r2.friction, 0.3)
    expect_equal(r2.viscosity, m)
    expect_equal(r2.kind, "rheology")
    -- giving alpha and beta replaces production_decay
    local r3 = r:with { alpha = 0.5, beta = 1 }
    expect_equal(r3.production_decay, nil)
    expect_equal(r3.beta, 1)
    local r4 = r3:with { production_decay = 3 }
    expect_equal(r4.alpha, nil)
    expect_equal(r4.production_decay, 3)
  end)
end)

describe("ava.custom_rheology", function()
  it("reproduces ava.newtonian when the function is S = m gdot", function()
    local phi, h, m = 18, 2.4, 200
    local s = ava.slope { angle = phi, height = h }
    local calls = 0
    local c = ava.custom_rheology(function(gdot, N, R)
      calls = calls + 1
      return m * gdot
    end)
    local p = ava.solve { slope = s, rheology = c }
    local n = ava.solve { slope = s, rheology = ava.newtonian { viscosity = m } }
    expect_true(calls > 0, "the function was called")
    expect_close(p.mean_velocity, n.mean_velocity, 1e-9)
    for i = 1, #p.u, 20 do expect_close(p.u[i], n.u[i], 1e-9, 1e-12) end
    local K = RHO * G * math.sin(rad(phi)) / m
    expect_close(p.mean_velocity, K * h * h / 3, 1e-9)
  end)

  it("passes the normal stress and R: the paper's law written in Lua", function()
    local phi, h, b, m, q = 30, 2.4, 0.2554, 200, 1.0737
    local s = ava.slope { angle = phi, height = h }
    local Rk = ava.rke.exponential { base = 3000, depth = 0.3 }
    local c = ava.custom_rheology {
      stress = function(gdot, N, R) return b * N + m * gdot - 2 * math.sqrt(m * q * R) end,
      label = "Buser-Bartelt in Lua",
    }
    local p = ava.solve { slope = s, rheology = c, rke = Rk }
    local ref = ava.solve { slope = s, rke = Rk,
      rheology = ava.rheology { friction = b, viscosity = m, production_decay = q } }
    expect_close(p.mean_velocity, ref.mean_velocity, 1e-8)
    expect_match(tostring(c), "Buser%-Bartelt in Lua")
    expect_equal(c.label, "Buser-Bartelt in Lua")
    expect_equal(type(c.stress), "function")
  end)
end)
