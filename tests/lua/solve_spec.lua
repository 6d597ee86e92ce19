-- tests/lua/solve_spec.lua: ava.solve's options, the profile object (fields, p:at, p:write_csv, p:summary, closing).

local ava = require "avashear"

local RHO, G = 350, 9.81
local phi, h, m = 18, 2.4, 200
local s = ava.slope { angle = phi, height = h }
local newtonian = ava.newtonian { viscosity = m }
local Gs = RHO * G * math.sin(math.rad(phi))
local K = Gs / m
local function u_exact(z, u0) return (u0 or 0) + K * (h * z - z * z / 2) end

describe("ava.solve", function()
  it("puts points uniform heights z_i = h (i-1)/(points-1) in 1-based arrays", function()
    local p = ava.solve { slope = s, rheology = newtonian, points = 51 }
    expect_equal(p.points, 51)
    for _, name in ipairs { "z", "u", "shear_rate", "rke", "stress", "normal_stress", "mprime", "state" } do
      expect_equal(#p[name], 51)
    end
    for i = 1, 51 do expect_close(p.z[i], h * (i - 1) / 50, 1e-15, 1e-15) end
    expect_equal(p.u, p.u)               -- built once, then cached
  end)

  it("uses 201 points by default", function()
    expect_equal(#ava.solve { slope = s, rheology = newtonian }.u, 201)
  end)

  it("adds the slip velocity and keeps the energy invariant", function()
    local u0 = 1.0
    local p = ava.solve { slope = s, rheology = newtonian, slip = u0 }
    expect_close(p.u[1], u0, 1e-14)
    expect_close(p.mean_velocity, u0 + K * h * h / 3, 1e-10)
    expect_close(p.basal_work, Gs * h * u0, 1e-12)
    -- int S gdot dz = int rho g sin(phi) u dz - S(0) u0 (physics.md 4)
    expect_close(p.dissipation, p.gravity_work - p.basal_work, 1e-8)
    expect_close(p.gravity_work, Gs * h * p.mean_velocity, 1e-10)
  end)

  it("exposes every scalar of the engine's profile", function()
    local p = ava.solve { slope = s, rheology = newtonian }
    for _, f in ipairs(ava._options.Profile.fields) do
      expect_equal(type(p[f.name]), "number")
    end
    -- shape factors of the parabola: u(h)/U_m = 3/2, gdot(0) h/U_m = 3,
    -- int u^2 dz/(h U_m^2) = 6/5
    expect_close(p.surface_factor, 1.5, 1e-9)
    expect_close(p.shear_factor, 3, 1e-9)
    expect_close(p.momentum_factor, 1.2, 1e-9)
    expect_equal(p.unresolved, 0)
    expect_true(p.evaluations > 0 and p.panels > 0, "work counters")
    expect_equal(p.nonexistent_field, nil)
  end)

  it("honours the tolerance option", function()
    local p = ava.solve { slope = s, rheology = newtonian, tolerance = 1e-6 }
    expect_close(p.mean_velocity, K * h * h / 3, 1e-6)
    expect_equal(p.problem.tolerance, 1e-6)
  end)

  it("keeps the options that reproduce it in p.problem", function()
    local R = ava.rke.exponential { mean = 700, depth = 0.24 }
    local r = ava.buser_bartelt {}
    local p = ava.solve { slope = s, rheology = r, rke = R, points = 101, slip = 0.5 }
    expect_equal(p.problem.slope, s)
    expect_equal(p.problem.rheology, r)
    expect_equal(p.problem.rke, R)
    expect_equal(p.problem.points, 101)
    expect_equal(p.problem.policy, "clip")
    local q = ava.solve(p.problem)
    expect_equal(q.mean_velocity, p.mean_velocity)
  end)

  it("prints its key results with units", function()
    local text = tostring(ava.solve { slope = s, rheology = newtonian })
    expect_match(text, "m/s")
    expect_match(text, ("%.6f"):format(K * h * h / 3):sub(1, 6))
  end)
end)

describe("m' > m policies", function()
  -- b > tan(phi): D < 0 everywhere, yet R > 0 would make it flow
  local r = ava.coulomb_viscous { friction = 0.5, production_decay = 1 }
  local R = ava.rke.constant(500)

  it("clip treats the layer as rigid there", function()
    local p = ava.solve { slope = s, rheology = r, rke = R, policy = "clip" }
    expect_equal(p.overthin_thickness, 0)
    for i = 1, #p.state do expect_true(p.state[i] ~= "overthin", "no overthin state") end
  end)

  it("allow lets it flow and reports where m' > m", function()
    local p = ava.solve { slope = s, rheology = r, rke = R, policy = "allow" }
    expect_true(p.overthin_thickness > 0, "an overthin layer")
    expect_close(p.overthin_thickness, p.overthin_to - p.overthin_from, 1e-9, 1e-9)
    local n = 0
    for i = 1, #p.state do
      if p.state[i] == "overthin" then
        n = n + 1
        expect_true(p.mprime[i] > 200, "m' > m where overthin")
      end
    end
    expect_true(n > 0, "overthin points")
  end)

  it("error refuses with nil and a message", function()
    local p, msg = ava.solve { slope = s, rheology = r, rke = R, policy = "error" }
    expect_equal(p, nil)
    expect_match(msg, "^ava%.solve: ")
    expect_match(msg, "m' > m")
  end)
end)

describe("profile methods", function()
  local p = ava.solve { slope = s, rheology = newtonian, points = 11 }

  it("p:at(z) interpolates u (exact on a parabola)", function()
    for _, z in ipairs { 0, 0.013, 0.5, 1.234, 2.4 } do
      expect_close(p:at(z), u_exact(z), 1e-10, 1e-12)
    end
    expect_error("Profile:at: z = 5 m is outside [0, 2.4] m", p.at, p, 5)
  end)

  it("p:write_csv writes the arrays with units and replaces the old file", function()
    local dir = os.tmpname()
    os.remove(dir)
    local path = dir .. ".csv"
    local f = assert(io.open(path, "w"))
    f:write("old\n")
    f:close()
    expect_equal(p:write_csv(path), true)
    local lines = {}
    for line in io.lines(path) do lines[#lines + 1] = line end
    os.remove(path)
    expect_equal(lines[1], "z [m],u [m/s],shear_rate [1/s],rke [J/m^3],stress [Pa],"
                        .. "normal_stress [Pa],mprime [Pa s^n],state")
    expect_equal(#lines, 12)
    for i = 1, 11 do
      local z, u = lines[i + 1]:match("^([^,]+),([^,]+),")
      expect_equal(tonumber(z), p.z[i])   -- written with 17 digits: exact
      expect_close(tonumber(u), u_exact(p.z[i]), 1e-10, 1e-12)
      -- at z = h, gdot = 0: the engine may call the surface rigid
      if i < 11 then expect_match(lines[i + 1], ",sheared$") end
      expect_match(lines[i + 1], "," .. p.state[i] .. "$")
    end
    -- no temporary file left beside it
    local ls = io.popen("ls " .. path .. "* 2>/dev/null")
    local left = ls:read("a")
    ls:close()
    expect_equal(left, "")
  end)

  it("p:write_csv returns nil and a message when it cannot write", function()
    local ok, msg = p:write_csv("/nonexistent-dir/x.csv")
    expect_equal(ok, nil)
    expect_match(msg, "^Profile:write_csv: ")
  end)

  it("p:summary() lists every scalar with its unit", function()
    local text = p:summary()
    for _, f in ipairs(ava._options.Profile.fields) do expect_match(text, f.name) end
    expect_match(text, "mean_velocity%s+" .. ("%.10g"):format(p.mean_velocity):gsub("%.", "%%."))
    expect_match(text, "m/s")
    expect_match(text, "W/m%^2")
  end)

  it("frees its C memory on close and refuses use afterwards", function()
    local q
    do
      local c <close> = ava.solve { slope = s, rheology = newtonian }
      q = c
      expect_close(c.mean_velocity, K * h * h / 3, 1e-10)
    end
    expect_equal(tostring(q), "profile (closed)")
    expect_error("avashear.Profile: the profile is closed", function() return q.u end)
    expect_error("avashear.Profile: the profile is closed", q.at, q, 1)
  end)

  it("survives garbage collection of many profiles", function()
    local before = collectgarbage("count")
    for _ = 1, 200 do ava.solve { slope = s, rheology = newtonian, points = 1001 } end
    collectgarbage()
    collectgarbage()
    expect_true(collectgarbage("count") < before + 2000, "memory is returned")
  end)
end)
