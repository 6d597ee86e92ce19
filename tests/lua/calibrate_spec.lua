-- tests/lua/calibrate_spec.lua: ava.calibrate_angle against the Newtonian closed form and as a round trip.

local ava = require "avashear"

local RHO, G = 350, 9.81

describe("ava.calibrate_angle", function()
  it("finds phi = asin(3 m U_m/(rho g h^2)) for a Newtonian flow", function()
    local h, m, U = 2.4, 200, 5.4
    local s = ava.slope { angle = 45, height = h }      -- the angle is ignored
    local angle, p = ava.calibrate_angle { slope = s, rheology = ava.newtonian { viscosity = m },
                                           mean_velocity = U }
    expect_close(angle, math.deg(math.asin(3 * m * U / (RHO * G * h * h))), 1e-9)
    expect_close(p.mean_velocity, U, 1e-9)
    expect_equal(p.problem.slope.angle, angle)
    expect_equal(p.problem.slope.height, h)
    expect_equal(s.angle, 45)                           -- the input is unchanged
    expect_equal(p.branches[1], p)
  end)

  it("inverts ava.solve (round trip with R)", function()
    local s = ava.slope { angle = 18, height = 2.4 }
    local r = ava.rheology { friction = 0.2554, viscosity = 200, production_decay = 1.0737 }
    local R = ava.rke.exponential { mean = 700, depth = 0.24 }
    local p = ava.solve { slope = s, rheology = r, rke = R }
    local angle, q = ava.calibrate_angle { slope = ava.slope { angle = 30, height = 2.4 },
                                           rheology = r, rke = R,
                                           mean_velocity = p.mean_velocity }
    expect_close(angle, 18, 1e-8)
    expect_close(q.mean_velocity, p.mean_velocity, 1e-9)
  end)

  it("returns nil and a message when no angle in (0, 90) gives the velocity", function()
    local angle, msg = ava.calibrate_angle {
      slope = ava.slope { angle = 20, height = 1 },
      rheology = ava.coulomb_viscous { friction = 0.5 }, mean_velocity = 1e6 }
    expect_equal(angle, nil)
    expect_match(msg, "^ava%.calibrate_angle: no slope angle in %(0, 90%) deg gives mean_velocity = 1e%+06 m/s")
  end)

  it("needs the mean velocity", function()
    expect_error("ava.calibrate_angle: missing option 'mean_velocity' (U_m to reproduce, m/s)",
                 ava.calibrate_angle, { slope = ava.slope { angle = 20, height = 1 },
                                        rheology = ava.newtonian {} })
  end)
end)
