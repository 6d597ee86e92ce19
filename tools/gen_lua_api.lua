-- gen_lua_api.lua: writes docs/lua-api.md from lua/avashear/options.lua,
-- the one list of every public function's options, so the reference
-- cannot drift from what the binding accepts.
--   lua5.4 tools/gen_lua_api.lua > docs/lua-api.md
-- (with LUA_PATH/LUA_CPATH pointing at lua/ and the build's core module;
-- tests/lua runs it and compares with the committed file).

local options = require "avashear.options"

local out = {}
local function put(s) out[#out + 1] = s end

local function show(v)
  if type(v) ~= "table" then return tostring(v) end
  local keys, parts = {}, {}
  for k in pairs(v) do keys[#keys + 1] = tostring(k) end
  table.sort(keys)
  for _, k in ipairs(keys) do parts[#parts + 1] = k .. " = " .. show(v[k]) end
  return "{" .. table.concat(parts, ", ") .. "}"
end

local function cell(v)
  if v == nil then return "" end
  return (show(v):gsub("|", "\\|"):gsub("\n", " "))
end

-- Functions first in a reading order, then objects and methods.
local order = {
  "slope", "rheology", "newtonian", "bingham", "coulomb_viscous", "bagnold",
  "buser_bartelt", "mu_i", "custom_rheology",
  "rke.none", "rke.constant", "rke.exponential", "rke.linear", "rke.table",
  "rke.fn", "rke.balance", "rke.diffusive",
  "solve", "calibrate_angle", "fit", "column",
}
local seen, names = {}, {}
for _, n in ipairs(order) do
  if options[n] then names[#names + 1] = n; seen[n] = true end
end
local rest = {}
for n in pairs(options) do if not seen[n] then rest[#rest + 1] = n end end
table.sort(rest)
for _, n in ipairs(rest) do names[#names + 1] = n end

put("# avashear Lua API")
put("")
put("Generated from `lua/avashear/options.lua` by `tools/gen_lua_api.lua`;")
put("do not edit by hand. In the REPL, `help \"name\"` prints the same.")
put("")
put("```lua")
put("local ava = require \"avashear\"")
put("```")
put("")
put("Every constructor takes one option table. Unknown option names are")
put("refused with the nearest valid name suggested; wrong types and")
put("out-of-range values raise an error naming the function, the option, the")
put("value and the allowed range with units. An honest numerical failure")
put("(no steady profile, no convergence, no root) returns `nil, message`.")
put("Units are SI; R is in J/m^3.")
put("")
for _, n in ipairs(names) do
  local spec = options[n]
  local title = n:find("^%u") and n or ("ava." .. n)
  put("## " .. title)
  put("")
  if spec.summary then put(cell(spec.summary)); put("") end
  if spec.example then put("    " .. spec.example); put("") end
  if spec.options and #spec.options > 0 then
    put("| option | unit | default | range | meaning |")
    put("|---|---|---|---|---|")
    for _, o in ipairs(spec.options) do
      local default = o.required and "required" or cell(o.default)
      put(("| `%s` | %s | %s | %s | %s |"):format(o.name, cell(o.unit), default,
                                               cell(o.range), cell(o.doc)))
    end
    put("")
  end
  for _, part in ipairs{ "fields", "arrays" } do
    if spec[part] and #spec[part] > 0 then
      put(("| %s | unit | meaning |"):format(part == "fields" and "field" or "array"))
      put("|---|---|---|")
      for _, f in ipairs(spec[part]) do
        put(("| `%s` | %s | %s |"):format(f.name, cell(f.unit), cell(f.doc)))
      end
      put("")
    end
  end
end
put("## Pure-Lua helpers")
put("")
put("These live in `lua/avashear/` and take the objects above.")
put("")
for _, h in ipairs(require "avashear.helpers_doc") do
  put("- " .. h.text:gsub("\n", "\n  "))
end
put("")
io.write(table.concat(out, "\n"), "\n")
