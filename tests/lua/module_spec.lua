-- tests/lua/module_spec.lua: require "avashear" in a stock lua5.4, the public names and the help data.

local ava = require "avashear"
local core = require "avashear.core"

describe("require 'avashear'", function()
  it("loads the C module from the build tree", function()
    local path = package.searchpath("avashear.core", package.cpath)
    expect_match(path, "avashear/core%.so$")
    expect_equal(package.loaded.avashear, ava)
  end)

  it("reports the project's version", function()
    expect_equal(ava.version, os.getenv("AVASHEAR_VERSION"))
  end)

  it("has every function of the public contract", function()
    for _, name in ipairs { "slope", "rheology", "newtonian", "bingham",
                            "coulomb_viscous", "bagnold", "buser_bartelt",
                            "mu_i", "custom_rheology", "solve",
                            "calibrate_angle", "type" } do
      expect_equal(type(ava[name]), "function")
    end
    for _, name in ipairs { "none", "constant", "exponential", "linear",
                            "table", "fn", "balance", "diffusive" } do
      expect_equal(type(ava.rke[name]), "function")
    end
    for _, name in ipairs { "compare", "sweep", "plot", "csv" } do
      expect_true(ava[name] ~= nil, "ava." .. name)
    end
  end)

  it("checks options even when avashear.core is required alone", function()
    -- a fresh interpreter, with the same LUA_PATH and LUA_CPATH
    local lua = arg[-1] or "lua5.4"
    local code = "local core = require 'avashear.core' "
              .. "print(select(2, pcall(core.slope, { angel = 1 })))"
    local pipe = io.popen(("%q -e %q"):format(lua, code))
    local out = pipe:read("a")
    pipe:close()
    expect_equal(out, "ava.slope: unknown option 'angel' (did you mean 'angle'?)\n")
  end)

  it("names the metatables avashear.<Type>", function()
    local s = ava.slope { angle = 18, height = 2.4 }
    local r = ava.newtonian { viscosity = 200 }
    local R = ava.rke.none()
    local p = ava.solve { slope = s, rheology = r, rke = R }
    expect_equal(getmetatable(s).__name, "avashear.Slope")
    expect_equal(getmetatable(r).__name, "avashear.Rheology")
    expect_equal(getmetatable(R).__name, "avashear.Rke")
    expect_equal(getmetatable(p).__name, "avashear.Profile")
    expect_equal(ava.type(s), "slope")
    expect_equal(ava.type(r), "rheology")
    expect_equal(ava.type(R), "rke")
    expect_equal(ava.type(p), "profile")
    expect_equal(ava.type({}), nil)
    expect_equal(ava.type(io.stdout), nil)
  end)
end)

describe("help data (ava._options)", function()
  local options = ava._options

  it("describes every public function", function()
    for _, name in ipairs { "slope", "rheology", "newtonian", "bingham",
                            "coulomb_viscous", "bagnold", "buser_bartelt",
                            "mu_i", "custom_rheology", "rke.none",
                            "rke.constant", "rke.exponential", "rke.linear",
                            "rke.table", "rke.fn", "rke.balance",
                            "rke.diffusive", "solve", "calibrate_angle" } do
      local e = options[name]
      expect_true(e, "an entry for " .. name)
      expect_equal(type(e.summary), "string")
      for _, o in ipairs(e.options) do
        expect_equal(type(o.name), "string")
        expect_equal(type(o.unit), "string")
        expect_equal(type(o.doc), "string")
      end
    end
  end)

  it("is the list the binding accepts", function()
    for name, e in pairs(options) do
      local f = ava
      for part in name:gmatch("[^.]+") do f = f and f[part] end
      if type(f) == "function" and #e.options > 0 and name ~= "type" then
        local msg = error_of(f, { zz_not_an_option = 1 })
        expect_match(msg, "^ava%." .. name:gsub("%.", "%%.") .. ": unknown option 'zz_not_an_option'")
      end
    end
    -- every listed option is accepted by name (a type error, not "unknown")
    for _, o in ipairs(options.slope.options) do
      expect_true(not error_of(ava.slope, { [o.name] = {} }):find("unknown"), o.name)
    end
  end)

  it("carries the engine's defaults with units", function()
    local function default(fname, oname)
      for _, o in ipairs(options[fname].options) do
        if o.name == oname then return o.default, o.unit end
      end
    end
    -- values stated in physics.md (paper: rho = 350 kg/m^3, g = 9.81 m/s^2)
    -- and in the engine (201 points, clip, tolerance 1e-8, u0 = 0)
    expect_equal(default("slope", "density"), 350)
    expect_equal(select(2, default("slope", "density")), "kg/m^3")
    expect_equal(default("slope", "gravity"), 9.81)
    expect_equal(select(2, default("slope", "angle")), "deg")
    expect_equal(default("solve", "points"), 201)
    expect_equal(default("solve", "policy"), "clip")
    expect_equal(default("solve", "tolerance"), 1e-8)
    expect_equal(default("solve", "slip"), 0)
    expect_equal(default("newtonian", "exponent"), 1)
    expect_equal(default("bagnold", "exponent"), 2)
    expect_equal(select(2, default("rheology", "viscosity")), "Pa s^n")
    expect_equal(select(2, default("rke.exponential", "depth")), "m")
  end)

  it("lists the fields of objects for completion", function()
    local s = ava.slope { angle = 18, height = 2.4 }
    local p = ava.solve { slope = s, rheology = ava.newtonian { viscosity = 200 } }
    local set = {}
    for _, k in ipairs(ava._fields(p)) do set[k] = true end
    for _, k in ipairs { "mean_velocity", "u", "state", "at", "write_csv", "summary", "branches" } do
      expect_true(set[k], k)
      expect_true(p[k] ~= nil, "p." .. k)
    end
    set = {}
    for _, k in ipairs(ava._fields(s)) do set[k] = true end
    for _, k in ipairs { "angle", "height", "density", "gravity", "kind", "options", "with" } do
      expect_true(set[k], k)
    end
  end)
end)

describe("help for the pure-Lua helpers", function()
  local help = require "avashear.help"
  local docs = require "avashear.helpers_doc"
  it("shows avashear.helpers_doc's entries, the source of docs/lua-api.md's section", function()
    local text = help.text("sweep")
    expect_match(text, "^ava%.sweep: ava%.sweep{ over = { name = {values%.%.%.}")
    expect_match(text, "\nava%.sweep: ava%.sweep{ over =, problem = function%(v%)")   -- both entries
    expect_match(help.text("csv.write"), "^ava%.csv: ava%.csv%.read%(path")
    expect_match(help.text(ava.compare), "^ava%.compare: ava%.compare{ p1, p2")
    expect_match(help.text("scenario.options"), "^ava%.scenario: ava%.scenario%.options%(name, defaults")
    local names = {}
    for _, h in ipairs(docs) do names[h.name] = true end
    for _, n in ipairs{ "compare", "sweep", "plot", "csv", "scenario" } do
      expect_true(names[n], n .. " is documented")
      expect_true(not help.text(n):find("no documentation"), "help " .. n)
    end
  end)
end)
