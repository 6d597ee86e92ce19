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
put([[
## Pure-Lua helpers

These live in `lua/avashear/` and take the objects above.

- `ava.compare{ p1, p2, ..., labels = {...}, columns =, extra =, format = "%.5g", title = }`:
  an aligned table of the scalar results of profiles, with units in the
  header; `print` it, or use `.rows[i].<field>`, `:column(key)`,
  `:write_csv(path)`. `ava.compare.format_table{ columns =, rows = }` is the
  formatter alone.
- `ava.sweep{ over = { name = {values...}, ... }, run = function(v) ... end,
  order =, keep_profiles = true, on_error = "raise"|"record",
  on_interrupt = "raise"|"return", progress = fn }`: runs `run` on every
  point of the grid (nested loops over the names sorted alphabetically, or
  in `order`; the last varies fastest) and returns rows; `run` may return a
  profile (its scalars are copied into the row), a table, a number
  (`row.value`) or `nil, message` (`row.error`). On Ctrl-C the finished rows
  are kept in `ava.sweep.last`. `ava.sweep.linspace(a, b, n)`.
- `ava.sweep{ over =, problem = function(v) return { slope =, rheology =,
  rke =, ... } end, threads = N }`: the same rows as `run = function(v)
  return ava.solve(problem(v)) end`, bit for bit and in the same order,
  but `problem` returns the options of `ava.solve` (or `nil, message`) and
  the sweep solves them in batches, on `threads` threads (an integer in
  [0, 256] or `"all"`; 0 and `"all"`: one per core; default 1) while the
  Lua thread builds the next batch. A law or R assumption written in Lua
  (`ava.custom_rheology`, `ava.rke.fn`) runs only on the Lua thread:
  with threads > 1 it is refused, naming the option; with `run`, threads
  must be 1. With `keep_profiles = false` only the scalars are kept (one
  work profile per thread). Ctrl-C stops the running batch; the rows
  before the first unfinished one are kept, as above.
- `ava.plot{ p1, p2, ..., labels =, quantity = "u"|"rke"|"shear_rate"|"stress",
  quantities = {...}, normalise = true|"mean"|"surface", file =, title =,
  size =, gnuplot =, quiet = }`: profiles against height through gnuplot;
  the file suffix picks the output (`.png`, `.svg`, `.pdf`, `.eps`, `.txt`);
  without `file` it draws in the terminal. `NAME.gp` and `NAME.dat` are kept
  beside the picture; without gnuplot they are written and the result says
  how to render them.
- `ava.csv.read(path, {numbers =, header =, columns =, comment =})` returns
  `rows, info` or `nil, "PATH:LINE: reason"`; `ava.csv.write(path, rows,
  {columns =, comments =, format =})` writes through a temporary file and a
  rename, so an interrupted write never leaves a truncated file.
- `ava.scenario.options(name, defaults, ...)`: a scenario's `key=value`
  arguments read into a copy of `defaults` (numbers checked, integers kept
  integers); an unknown key is refused with the list of valid ones.
]])
io.write(table.concat(out, "\n"), "\n")
