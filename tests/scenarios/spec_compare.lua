-- Spec of avashear.compare (pure Lua, against stand-in profiles).
--
--   lua5.4 spec_compare.lua REPO_ROOT WORK_DIR

local root, work = assert(arg[1], "repository root"), assert(arg[2], "work dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root)
local compare = require "avashear.compare"
local csv = require "avashear.csv"

local slow = check.mock_profile(2, 1.0)
local fast = check.mock_profile(10, 2.0, 500)

check.it("the table has every scalar with its unit in the header", function()
  local text = tostring(compare{ slow, fast, labels = { "slow", "fast" } })
  for _, unit in ipairs{ "%[m/s%]", "%[J/m%^3%]", "%[1/s%]", "%[m%]", "%[%-%]",
                         "%[W/m%^2%]" } do
    check.match(text, unit, "unit " .. unit)
  end
  for _, word in ipairs{ "mean", "velocity", "surface", "shear rate", "plug",
                         "thickness", "momentum", "dissipation" } do
    check.match(text, word, "title " .. word)
  end
  check.match(text, "\nslow +0%.66667 +1 ", "first row")
  check.match(text, "\nfast +13%.333 +20 +500 ", "second row")
end)

check.it("columns line up: every body line has the same width", function()
  local text = tostring(compare{ slow, fast, labels = { "a", "long label" } })
  local lines = {}
  for line in text:gmatch("[^\n]+") do lines[#lines + 1] = line end
  local rule = lines[#lines - 2]
  check.match(rule, "^%-+  %-+", "rule line")
  for i = #lines - 1, #lines do
    check.equal(#lines[i], #rule, "line " .. i .. " width")
  end
  -- Every column starts where its rule starts (numbers right-aligned end
  -- where the rule ends).
  for stop in rule:gmatch("()%-  ") do
    check.equal(lines[#lines]:sub(stop, stop):match("%S") ~= nil, true,
                "a character at the end of column at " .. stop)
  end
end)

check.it("the rows hold the numbers, by label and field", function()
  local c = compare{ slow, fast, labels = { "slow", "fast" } }
  check.equal(c.rows[2].label, "fast", "label")
  check.equal(c.rows[2].mean_velocity, fast.mean_velocity, "U_m")
  check.equal(c:column("mean_rke")[2], 500, "column()")
  check.equal(getmetatable(c).__name, "avashear.Comparison", "type name")
end)

check.it("default labels are 1, 2, ...", function()
  local c = compare{ slow, fast }
  check.equal(c.rows[1].label, "1", "first")
  check.equal(c.rows[2].label, "2", "second")
end)

check.it("columns and extra choose what is shown", function()
  local c = compare{ slow, fast, columns = { "mean_velocity" },
    extra = { { key = "ratio", title = "u(h)/U_m\ncheck", unit = "-",
                value = function(p) return p.surface_velocity / p.mean_velocity end } } }
  local text = tostring(c)
  check.truthy(not text:find("dissipation"), "dissipation not shown")
  check.match(text, "check", "extra title")
  check.equal(c.rows[1].ratio, 1.5, "extra value")
end)

check.it("misuse names the problem", function()
  check.match(check.error_of(compare, { slow, lables = {} }),
              "unknown option 'lables'")
  check.match(check.error_of(compare, { slow, fast, labels = { "one" } }),
              "1 labels for 2 profiles")
  check.match(check.error_of(compare, { slow, 42 }),
              "entry 2 is a number without mean_velocity")
  check.match(check.error_of(compare, {}), "no profiles")
  check.match(check.error_of(compare, "x"), "expected a table")
end)

check.it("format_table: nil, booleans, NaN, integers, text", function()
  local text = compare.format_table{
    columns = { { key = "name" }, { key = "x", unit = "m" }, { key = "flag" } },
    rows = { { name = "a", x = 0 / 0, flag = true },
             { name = "b", x = 3, flag = false }, { name = "c" } },
  }
  check.match(text, "\na +nan +yes", "NaN and true")
  check.match(text, "\nb +3 +no", "integer and false")
  check.match(text, "\nc +%- +%-", "nil shows as -")
end)

check.it("write_csv: the table as CSV with units in the header", function()
  local dir = check.fresh_dir(work, "spec_compare")
  local c = compare{ slow, fast, labels = { "slow", "fast" } }
  assert(c:write_csv(dir .. "/cmp.csv"))
  local rows, info = assert(csv.read(dir .. "/cmp.csv"))
  check.equal(info.columns[2], "mean_velocity [m/s]", "header with unit")
  check.equal(rows[2]["mean_velocity [m/s]"], fast.mean_velocity, "value")
  check.no_temp_files(dir)
end)

os.exit(check.finish())
