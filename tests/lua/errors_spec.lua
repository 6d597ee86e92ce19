-- tests/lua/errors_spec.lua: the exact error for each kind of bad argument, and nil, message for honest failures.

local ava = require "avashear"

local s = ava.slope { angle = 18, height = 2.4 }
local r = ava.newtonian { viscosity = 200 }

describe("unknown option names", function()
  it("are refused with the nearest valid name", function()
    expect_error("ava.slope: unknown option 'angel' (did you mean 'angle'?)",
                 ava.slope, { angel = 18, height = 2.4 })
    expect_error("ava.rheology: unknown option 'viscosty' (did you mean 'viscosity'?)",
                 ava.rheology, { viscosty = 200 })
    expect_error("ava.solve: unknown option 'rheolgy' (did you mean 'rheology'?)",
                 ava.solve, { slope = s, rheolgy = r })
    expect_error("ava.rke.exponential: unknown option 'Depth' (did you mean 'depth'?)",
                 ava.rke.exponential, { mean = 1, Depth = 1 })
  end)

  it("list the valid names when none is near", function()
    expect_error("ava.slope: unknown option 'colour' (options: angle, height, density, gravity)",
                 ava.slope, { angle = 18, height = 2.4, colour = "red" })
    expect_error("ava.rke.none: unknown option 'x' (it takes no options)", ava.rke.none, { x = 1 })
    expect_error("ava.slope: options are given by name (angle, height, density, gravity), got [1]",
                 ava.slope, { 18, 2.4 })
  end)
end)

describe("wrong types", function()
  it("name the option, the unit and the type given", function()
    expect_error("ava.slope: angle must be a number (deg), got string '18'",
                 ava.slope, { angle = "18", height = 2.4 })
    expect_error("ava.rheology: friction must be a number, got boolean",
                 ava.rheology, { friction = true })
    expect_error("ava.solve: slope must be a slope (ava.slope), got table",
                 ava.solve, { slope = {}, rheology = r })
    expect_error("ava.solve: rheology must be a rheology (ava.rheology or a preset), got an avashear slope",
                 ava.solve, { slope = s, rheology = s })
    expect_error("ava.solve: rke must be an R assumption (ava.rke.*), got number",
                 ava.solve, { slope = s, rheology = r, rke = 3 })
    expect_error("ava.solve: points must be a non-negative integer, got 2.5",
                 ava.solve, { slope = s, rheology = r, points = 2.5 })
    expect_error("ava.custom_rheology: stress must be a function, got number",
                 ava.custom_rheology, 5)
    expect_error("ava.rke.constant: value must be a number (J/m^3), got string 'a'",
                 ava.rke.constant, "a")
    expect_error("ava.slope: expected an option table, got number", ava.slope, 5)
    expect_error("ava.rke.table: z[2] must be a number (m), got string 'a'",
                 ava.rke.table, { z = { 0, "a" }, value = { 1, 2 } })
    expect_error("ava.rke.diffusive: base must be a table {flux = W/m^2} or {value = J/m^3}, got number",
                 ava.rke.diffusive, { alpha = 0.1, beta = 1, diffusivity = 0.1, base = 0 })
    expect_error("ava.rke.diffusive: base: unknown option 'flx' (did you mean 'flux'?)",
                 ava.rke.diffusive, { alpha = 0.1, beta = 1, diffusivity = 0.1, base = { flx = 0 } })
  end)

  it("report missing required options with their unit", function()
    expect_error("ava.slope: missing option 'height' (h: flow height, bed-normal, m)",
                 ava.slope, { angle = 18 })
    expect_error("ava.solve: missing option 'slope' (the slope and flow height, made by ava.slope)",
                 ava.solve, {})
  end)
end)

describe("values out of range", function()
  it("name the option, the value and the range with units", function()
    expect_error("ava.slope: angle = 95 deg is outside (0, 90) deg",
                 ava.slope, { angle = 95, height = 2.4 })
    expect_error("ava.slope: height = -2 m is outside (0, inf) m",
                 ava.slope, { angle = 18, height = -2 })
    expect_error("ava.rheology: alpha = 1.5 is outside [0, 1)",
                 ava.rheology, { alpha = 1.5, beta = 1 })
    expect_error("ava.rheology: viscosity = -1 Pa s is outside (0, inf) Pa s",
                 ava.rheology, { viscosity = -1 })
    expect_error("ava.rke.constant: value = -1 J/m^3 is outside [0, inf) J/m^3",
                 ava.rke.constant, -1)
    expect_error("ava.solve: points = 1 is outside [2, inf)",
                 ava.solve, { slope = s, rheology = r, points = 1 })
  end)

  it("come from obj:with{} as from the constructor", function()
    expect_error("ava.slope: unknown option 'angel' (did you mean 'angle'?)", s.with, s, { angel = 3 })
    expect_error("ava.slope: angle = 95 deg is outside (0, 90) deg", s.with, s, { angle = 95 })
  end)

  it("reject a bad policy word", function()
    expect_error("ava.solve: policy = 'clamp' is not one of 'clip', 'allow', 'error'",
                 ava.solve, { slope = s, rheology = r, policy = "clamp" })
  end)

  it("reject a table whose z does not increase, or whose lists differ in length", function()
    expect_error("ava.rke.table: z must increase strictly: z[3] = 1 m follows z[2] = 1 m",
                 ava.rke.table, { z = { 0, 1, 1 }, value = { 1, 2, 3 } })
    expect_error("ava.rke.table: z has 2 entries and value has 3; they must pair up",
                 ava.rke.table, { z = { 0, 1 }, value = { 1, 2, 3 } })
  end)

  it("reject inconsistent pairs", function()
    expect_error("ava.rke.exponential: give exactly one of base (R0 [J/m^3]) and mean (R_m [J/m^3]), not both",
                 ava.rke.exponential, { base = 1, mean = 2, depth = 1 })
    expect_error("ava.rheology: alpha given without beta: give both, or production_decay alone",
                 ava.rheology, { alpha = 0.5 })
  end)

  it("point at the caller's line", function()
    local line
    local ok, err = pcall(function()
      line = debug.getinfo(1, "l").currentline; ava.slope { angle = 95, height = 1 }
    end)
    expect_equal(ok, false)
    expect_match(err, "^[^:]*errors_spec%.lua:" .. line .. ": ava%.slope: ")
    ok, err = pcall(function()
      line = debug.getinfo(1, "l").currentline; ava.slope { angel = 1, height = 1 }
    end)
    expect_match(err, "^[^:]*errors_spec%.lua:" .. line .. ": ava%.slope: unknown")
  end)
end)

describe("honest numerical failures", function()
  it("return nil and a message instead of raising", function()
    local p, msg = ava.solve { slope = s, rke = ava.rke.constant(500), policy = "error",
                               rheology = ava.coulomb_viscous { friction = 0.5, production_decay = 1 } }
    expect_equal(p, nil)
    expect_match(msg, "^ava%.solve: ")
    local a, amsg = ava.calibrate_angle { slope = s, rheology = ava.coulomb_viscous { friction = 0.5 },
                                          mean_velocity = 1e6 }
    expect_equal(a, nil)
    expect_match(amsg, "^ava%.calibrate_angle: ")
  end)
end)

-- Fuzz finding S1: the pure-Lua helpers name themselves and the argument.
describe("the helpers' argument errors", function()
  local function message_of(f, ...)
    local ok, err = pcall(f, ...)
    expect_equal(ok, false)
    return (tostring(err):gsub("^[^:]*:%d+: ", ""))
  end
  it("name the helper, the argument and what it must be", function()
    expect_equal(message_of(ava.scenario.options, "demo", 5),
                 "avashear.scenario.options: defaults must be a table, got number")
    expect_equal(message_of(ava.scenario.options, "demo", { angle = 18 }, 5),
                 "demo: argument 1 must be a string key=value, got number")
    expect_equal(message_of(ava.csv.read, "x.csv", { numbers = 5 }),
                 "avashear.csv.read: option 'numbers' must be a list of strings, got number")
    expect_equal(message_of(ava.csv.write, "x.csv", { { a = 1 } }, { columns = { 1 } }),
                 "avashear.csv.write: option 'columns' must be a list of strings, got a table with other values")
    expect_equal(message_of(ava.csv.read, "x.csv", { comment = 1 }),
                 "avashear.csv.read: option 'comment' must be a string or false, got number")
    expect_equal(message_of(ava.csv.temp_name, 5),
                 "avashear.csv.temp_name: path must be a non-empty string, got number")
    expect_equal(message_of(ava.compare.format_table, 5),
                 "avashear.compare.format_table: expects a table { columns =, rows = }, got number")
    expect_equal(message_of(ava.compare.format_table, { columjs = {}, rows = {} }),
                 "avashear.compare.format_table: unknown option 'columjs' (allowed: columns, format, rows, title)")
    expect_equal(message_of(ava.compare.format_table, { columns = { 3 }, rows = {} }),
                 "avashear.compare.format_table: columns[1] must be a table, got number")
    local c = ava.compare{ ava.solve{ slope = s, rheology = ava.buser_bartelt{}, points = 5 } }
    local rows = ava.sweep{ over = { angle = { 20 } }, keep_profiles = false,
                            run = function(v) return v.angle end }
    expect_equal(message_of(rows.column, 5),
                 "ava.sweep rows:column: call it with a colon (rows:column(...)), got number")
    expect_equal(message_of(c.column, 5),
                 "ava.compare comparison:column: call it with a colon (comparison:column(...)), got number")
  end)
end)
