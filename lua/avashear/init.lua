-- avashear: the public module, the C binding avashear.core plus what is simpler in Lua.
--
-- Errors: misuse (an unknown option, a wrong type, a value out of range)
-- raises an error naming the function, the option, the value and the range
-- with units; an honest numerical failure (no steady profile, no
-- convergence, no root, m' > m refused under policy "error") returns nil
-- and a message.  Ctrl-C in the host raises "interrupted".

local core = require "avashear.core"
local options = require "avashear.options"

local ava = {
  slope = core.slope,
  rheology = core.rheology,
  newtonian = core.newtonian,
  bingham = core.bingham,
  coulomb_viscous = core.coulomb_viscous,
  bagnold = core.bagnold,
  buser_bartelt = core.buser_bartelt,
  mu_i = core.mu_i,
  custom_rheology = core.custom_rheology,
  rke = core.rke,
  solve = core.solve,
  calibrate_angle = core.calibrate_angle,
  type = core.type,
  version = core.version,
  _options = options,          -- help data, see avashear/options.lua
}

---------------------------------------------------------------------------
-- Option checking.  The C constructors call core._check(name, t) first, so
-- the names, types and units in options.lua are the only list there is.
---------------------------------------------------------------------------

-- Optimal string alignment distance: edits, with a swap of two neighbours
-- counted as one ("angel" is one edit from "angle").
local function distance(a, b)
  local d = {}
  for i = 0, #a do d[i] = { [0] = i } end
  for j = 0, #b do d[0][j] = j end
  for i = 1, #a do
    for j = 1, #b do
      local cost = a:byte(i) == b:byte(j) and 0 or 1
      local v = math.min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
      if i > 1 and j > 1 and a:byte(i) == b:byte(j - 1) and a:byte(i - 1) == b:byte(j) then
        v = math.min(v, d[i - 2][j - 2] + 1)
      end
      d[i][j] = v
    end
  end
  return d[#a][#b]
end

local function names_of(list)
  local names = {}
  for i, o in ipairs(list) do names[i] = o.name end
  return names
end

-- what: the kind of name ("option" unless told, "parameter" for ava.fit).
local function unknown(key, list, what)
  what = what or "option"
  local names = names_of(list)
  if type(key) ~= "string" then
    if #names == 0 then return ("takes no %ss"):format(what) end
    return ("%ss are given by name (%s), got [%s]"):format(
      what, table.concat(names, ", "), tostring(key))
  end
  local best, bestd
  for _, n in ipairs(names) do
    local d = distance(key:lower(), n)
    if not bestd or d < bestd then best, bestd = n, d end
  end
  if best and bestd <= math.max(2, #key // 3) then
    return ("unknown %s '%s' (did you mean '%s'?)"):format(what, key, best)
  elseif #names == 0 then
    return ("unknown %s '%s' (it takes no %ss)"):format(what, key, what)
  end
  return ("unknown %s '%s' (%ss: %s)"):format(what, key, what, table.concat(names, ", "))
end

local function kind_of(v)
  local t = core.type(v)
  if t then return "an avashear " .. t end
  if type(v) == "string" then
    return ("string '%s'"):format(#v > 40 and v:sub(1, 37) .. "..." or v)
  end
  return type(v)
end

local function unit(o)
  if o.unit == "" or o.unit == "-" then return "" end
  return " (" .. o.unit .. ")"
end

local objects = {
  slope = "a slope (ava.slope)",
  rheology = "a rheology (ava.rheology or a preset)",
  rke = "an R assumption (ava.rke.*)",
  profile = "a profile (ava.solve)",
}

local bc_options = {
  { name = "flux", type = "number", unit = "W/m^2" },
  { name = "value", type = "number", unit = "J/m^3" },
}

-- The message for a bad value v of option o, or nil if v is fine.
local function bad_value(o, v, label)
  local t = o.type
  if t == "number" then
    if type(v) ~= "number" then
      return ("%s must be a number%s, got %s"):format(label, unit(o), kind_of(v))
    end
  elseif t == "count" then
    if math.type(v) == "float" then v = math.tointeger(v) or v end
    if math.type(v) ~= "integer" or v < 0 then
      return ("%s must be a non-negative integer, got %s"):format(
        label, type(v) == "number" and tostring(v) or kind_of(v))
    end
  elseif t == "string" then
    if type(v) ~= "string" then
      return ("%s must be a string, got %s"):format(label, kind_of(v))
    end
    if o.values then
      for _, w in ipairs(o.values) do if v == w then return nil end end
      return ("%s = '%s' is not one of '%s'"):format(label, v, table.concat(o.values, "', '"))
    end
  elseif t == "function" then
    if type(v) ~= "function" then
      return ("%s must be a function, got %s"):format(label, kind_of(v))
    end
  elseif objects[t] then
    if core.type(v) ~= t then
      return ("%s must be %s, got %s"):format(label, objects[t], kind_of(v))
    end
  elseif t == "list" then
    if type(v) ~= "table" then
      return ("%s must be a list of numbers%s, got %s"):format(label, unit(o), kind_of(v))
    end
    local n = 0
    for _ in pairs(v) do n = n + 1 end
    if n ~= #v then
      return ("%s must be a list of numbers%s, without holes or named keys"):format(label, unit(o))
    end
    for i = 1, #v do
      if type(v[i]) ~= "number" then
        return ("%s[%d] must be a number%s, got %s"):format(label, i, unit(o), kind_of(v[i]))
      end
    end
  elseif t == "bc" then
    if type(v) ~= "table" then
      return ("%s must be a table {flux = W/m^2} or {value = J/m^3}, got %s"):format(label, kind_of(v))
    end
    for k in pairs(v) do
      if k ~= "flux" and k ~= "value" then return label .. ": " .. unknown(k, bc_options) end
    end
    if v.flux ~= nil and v.value ~= nil then
      return ("%s takes flux or value, not both"):format(label)
    end
    if v.flux == nil and v.value == nil then
      return ("%s needs flux (W/m^2) or value (J/m^3)"):format(label)
    end
    local b = v.flux ~= nil and bc_options[1] or bc_options[2]
    return bad_value(b, v[b.name], label .. "." .. b.name)
  elseif t == "names" or t == "by_name" then
    -- o.values: the allowed names; o.what: what they are ("parameter")
    local words, allowed = {}, {}
    for i, w in ipairs(o.values) do words[i], allowed[w] = { name = w }, true end
    if t == "names" then
      if type(v) ~= "table" or #v == 0 then
        return ("%s must be a non-empty list of %s names (%s), got %s"):format(
          label, o.what or "option", table.concat(o.values, ", "),
          type(v) == "table" and "an empty list" or kind_of(v))
      end
      local n, seen = 0, {}
      for _ in pairs(v) do n = n + 1 end
      if n ~= #v then return ("%s must be a list, without holes or named keys"):format(label) end
      for i, w in ipairs(v) do
        if type(w) ~= "string" then
          return ("%s[%d] must be a %s name, got %s"):format(label, i, o.what or "option", kind_of(w))
        elseif not allowed[w] then
          return ("%s[%d]: %s"):format(label, i, unknown(w, words, o.what))
        elseif seen[w] then
          return ("%s[%d]: '%s' is listed twice"):format(label, i, w)
        end
        seen[w] = true
      end
      return nil
    end
    -- by_name: {name = value}, each value of type o.item in o.units[name]
    if type(v) ~= "table" then
      return ("%s must be a table keyed by %s name, got %s"):format(label, o.what or "option", kind_of(v))
    end
    local keys = {}
    for k in pairs(v) do keys[#keys + 1] = k end
    table.sort(keys, function(a, b) return tostring(a) < tostring(b) end)
    for _, k in ipairs(keys) do
      if not allowed[k] then return label .. ": " .. unknown(k, words, o.what) end
      local item = { type = o.item, unit = o.units and o.units[k] or "" }
      local msg = bad_value(item, v[k], label .. "." .. k)
      if msg then return msg end
    end
  elseif t == "interval" then
    if type(v) ~= "table" or type(v[1]) ~= "number" or type(v[2]) ~= "number" or #v ~= 2 then
      return ("%s must be a pair {lower, upper}%s (-math.huge or math.huge for no bound), got %s"):format(
        label, unit(o), type(v) == "table" and "a table of other shape" or kind_of(v))
    end
    if not (v[1] < v[2]) then
      return ("%s = {%.14g, %.14g}%s: lower must be below upper"):format(label, v[1], v[2], unit(o))
    end
  elseif t == "boolean" then
    if type(v) ~= "boolean" then
      return ("%s must be true or false, got %s"):format(label, kind_of(v))
    end
  elseif t == "either" then
    -- ava.column: one of the types in o.types, e.g. a profile, a function or a number
    for _, ty in ipairs(o.types) do
      if not bad_value({ type = ty, unit = o.unit }, v, label) then return nil end
    end
    local words = {}
    for i, ty in ipairs(o.types) do
      words[i] = objects[ty] or (ty == "number" and "a number" .. unit(o)) or ("a " .. ty)
    end
    return ("%s must be %s, got %s"):format(label, table.concat(words, ", or "), kind_of(v))
  elseif t == "fields" then
    -- ava.column: a table of named sub-options, o.fields (option specs)
    if type(v) ~= "table" then
      return ("%s must be a table {%s =}, got %s"):format(
        label, table.concat(names_of(o.fields), " =, "), kind_of(v))
    end
    local known = {}
    for _, f in ipairs(o.fields) do known[f.name] = true end
    local keys = {}
    for k in pairs(v) do keys[#keys + 1] = k end
    table.sort(keys, function(a, b) return tostring(a) < tostring(b) end)
    for _, k in ipairs(keys) do
      if not known[k] then return label .. ": " .. unknown(k, o.fields) end
    end
    for _, f in ipairs(o.fields) do
      local x = rawget(v, f.name)
      if x == nil and f.required then
        return ("%s: missing '%s' (%s%s)"):format(label, f.name, f.doc,
          (f.unit ~= "" and f.unit ~= "-") and ", " .. f.unit or "")
      elseif x ~= nil then
        local msg = bad_value(f, x, label .. "." .. f.name)
        if msg then return msg end
      end
    end
  elseif t == "heat_bc" then
    -- ava.column: a heat condition {flux = W/m^2} or {value = K} (temperature rise)
    local parts = { { name = "flux", type = "number", unit = "W/m^2" },
                    { name = "value", type = "number", unit = "K" } }
    if type(v) ~= "table" then
      return ("%s must be a table {flux = W/m^2} or {value = K}, got %s"):format(label, kind_of(v))
    end
    for k in pairs(v) do
      if k ~= "flux" and k ~= "value" then return label .. ": " .. unknown(k, parts) end
    end
    if v.flux ~= nil and v.value ~= nil then
      return ("%s takes flux or value, not both"):format(label)
    end
    if v.flux == nil and v.value == nil then
      return ("%s needs flux (W/m^2) or value (K)"):format(label)
    end
    local b = v.flux ~= nil and parts[1] or parts[2]
    return bad_value(b, v[b.name], label .. "." .. b.name)
  end
  return nil
end

-- The first problem with option table t of public function `name`, or nil.
local function problem(name, t)
  local spec = options[name]
  if type(t) ~= "table" then
    return ("expected an option table, got %s"):format(kind_of(t))
  end
  local known, bad = {}, {}
  for _, o in ipairs(spec.options) do known[o.name] = true end
  for k in next, t do
    if not known[k] then bad[#bad + 1] = k end
  end
  if #bad > 0 then
    table.sort(bad, function(a, b) return tostring(a) < tostring(b) end)
    return unknown(bad[1], spec.options)
  end
  for _, o in ipairs(spec.options) do
    local v = rawget(t, o.name)
    if v == nil then
      if o.required then
        return ("missing option '%s' (%s%s)"):format(o.name, o.doc,
          (o.unit ~= "" and o.unit ~= "-") and ", " .. o.unit or "")
      end
    else
      local msg = bad_value(o, v, o.name)
      if msg then return msg end
    end
  end
  return nil
end

-- Called by the C side with the public name; the error points at the
-- caller of the C function (level 1 is here, 2 is the C function).  The C
-- side checks the common case itself first, from these specs compiled on
-- first use, and calls this only for what it cannot pass.
core._options = options
function core._check(name, t)
  local msg = problem(name, t)
  if msg then error(("ava.%s: %s"):format(name, msg), 3) end
end

---------------------------------------------------------------------------
-- Methods written in Lua.
---------------------------------------------------------------------------

local methods = core.methods
local Profile = methods.Profile

local function constructor(kind)
  local f = ava
  for part in kind:gmatch("[^.]+") do f = f[part] end
  return f
end

-- obj:with{...}: the same kind of object with some options changed; an
-- option replaces those it excludes (production_decay versus alpha, beta).
local function with(obj, changes)
  if type(changes) ~= "table" then
    error(("%s:with: expected an option table, got %s"):format(obj.kind, kind_of(changes)), 2)
  end
  local o, byname = obj:options(), {}
  for _, s in ipairs(options[obj.kind].options) do byname[s.name] = s end
  for k, v in pairs(changes) do
    for _, x in ipairs(byname[k] and byname[k].excludes or {}) do
      if changes[x] == nil then o[x] = nil end
    end
    o[k] = v
  end
  local ok, r = pcall(constructor(obj.kind), o)
  if not ok then error((tostring(r):gsub("^[^\n]-:%d+: ", "", 1)), 2) end
  return r
end
methods.Slope.with, methods.Rheology.with, methods.Rke.with = with, with, with

local function format_number(x)
  if x ~= x then return "nan" end
  return ("%.17g"):format(x)
end

-- p:write_csv(path): the arrays with units in the header, written to a
-- temporary file beside path and renamed into place, so that an
-- interrupted run never leaves a truncated file or destroys the old one.
function Profile:write_csv(path)
  if type(path) ~= "string" then
    error(("Profile:write_csv: path must be a string, got %s"):format(kind_of(path)), 2)
  end
  local cols = options.Profile.arrays
  local header, data = {}, {}
  for i, c in ipairs(cols) do
    header[i] = c.unit ~= "" and ("%s [%s]"):format(c.name, c.unit) or c.name
    data[i] = self[c.name]
  end
  local lines = { table.concat(header, ",") }
  for r = 1, self.points do
    local row = {}
    for i, c in ipairs(cols) do
      row[i] = c.name == "state" and data[i][r] or format_number(data[i][r])
    end
    lines[#lines + 1] = table.concat(row, ",")
  end
  lines[#lines + 1] = ""

  -- the kit's one atomic writer: a hidden temp file beside path, renamed
  local ok, err = require("avashear.csv").write_text(path, table.concat(lines, "\n"))
  if not ok then return nil, "Profile:write_csv: " .. tostring(err) end
  return true
end

-- p:summary(): every scalar with its unit and meaning, one per line.
function Profile:summary()
  local lines, width = {}, 0
  for _, f in ipairs(options.Profile.fields) do width = math.max(width, #f.name) end
  for _, f in ipairs(options.Profile.fields) do
    local v = self[f.name]
    local text = math.type(v) == "integer" and tostring(v) or ("%.10g"):format(v)
    local u = (f.unit ~= "-" and f.unit ~= "") and " " .. f.unit or ""
    lines[#lines + 1] = ("%-" .. width .. "s  %s%s  (%s)"):format(f.name, text, u, f.doc)
  end
  return table.concat(lines, "\n")
end

-- ava._fields(obj): the names obj answers to, for the host's Tab completion.
function ava._fields(obj)
  local t = core.type(obj)
  if not t then return nil end
  local names = {}
  local mt = ({ slope = "Slope", rheology = "Rheology", rke = "Rke", profile = "Profile",
                column = "Column" })[t]
  for k in pairs(methods[mt]) do names[#names + 1] = k end
  if t == "profile" then
    for _, f in ipairs(options.Profile.fields) do names[#names + 1] = f.name end
    for _, f in ipairs(options.Profile.arrays) do names[#names + 1] = f.name end
    names[#names + 1] = "problem"
    names[#names + 1] = "branches"
  elseif t == "column" then
    for _, f in ipairs(options.Column.fields) do names[#names + 1] = f.name end
    for _, f in ipairs(options.Column.arrays) do names[#names + 1] = f.name end
  else
    names[#names + 1] = "kind"
    for k in pairs(obj:options()) do names[#names + 1] = k end
  end
  table.sort(names)
  return names
end

-- pairs(obj) walks every name obj answers to, methods included: that is
-- how the host's Tab completion (avashear/help.lua) sees computed fields.
local function object_pairs(obj)
  local names, i = ava._fields(obj), 0
  return function()
    i = i + 1
    local k = names[i]
    if k ~= nil then return k, obj[k] end
  end, obj, nil
end
for _, mt in pairs(core.metatables) do mt.__pairs = object_pairs end

---------------------------------------------------------------------------
-- The pure-Lua layer.  Registered first so that these modules may
-- require "avashear" themselves while they load.
---------------------------------------------------------------------------

package.loaded["avashear"] = ava
ava.csv = require "avashear.csv"
ava.compare = require "avashear.compare"
ava.sweep = require "avashear.sweep"
ava.scenario = require "avashear.scenario"
ava.plot = require "avashear.plot"
ava.fit = require("avashear.fit").fit
ava.column = require("avashear.column").column

return ava
