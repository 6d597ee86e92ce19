-- avashear.help: help() on the module's functions and Tab completion for the REPL.
--
-- help(ava.solve), help "solve", help "rke.exponential", help(p.at),
-- help "Profile" print a summary, the call, and the options with units,
-- defaults and ranges from avashear.options; help(obj) describes an
-- object; help() lists everything.  complete(word, before) gives the
-- completions of a word such as "ava.so", "p.mean_" or "p:su" (and of the
-- names after `help "`); the host program calls it on Tab.  Everything is
-- looked up when asked, so this file loads, and help says what is missing,
-- even when avashear or its options do not load.

local M = {}

local KEYWORDS = {
  "and", "break", "do", "else", "elseif", "end", "false", "for", "function",
  "goto", "if", "in", "local", "nil", "not", "or", "repeat", "return", "then",
  "true", "until", "while",
}

local function is_name(k)
  return type(k) == "string" and k:match("^[%a_][%w_]*$") ~= nil
end

local function is_callable(v)
  if type(v) == "function" then return true end
  local mt = getmetatable(v)
  return type(mt) == "table" and rawget(mt, "__call") ~= nil
end

-- v[k], without letting an __index that raises stop us.
local function get(v, k)
  local ok, x = pcall(function() return v[k] end)
  if ok then return x end
  return nil
end

local function sorted(set)
  local list = {}
  for k in pairs(set) do list[#list + 1] = k end
  table.sort(list, function(a, b) return tostring(a) < tostring(b) end)
  return list
end

------------------------------------------------------------------------
-- Fields of a value: what can follow "v." or "v:".
------------------------------------------------------------------------

-- Own keys of a table, the keys of a __pairs metamethod (how avashear's
-- objects list their computed fields), the names ava._fields gives, and
-- the keys of __index tables up the chain.
local function fields(v, set, depth)
  set, depth = set or {}, depth or 1
  if type(v) == "table" then
    for k in next, v do
      if is_name(k) then set[k] = true end
    end
  end
  local ava = package.loaded["avashear"]
  if depth == 1 and type(ava) == "table" and type(ava._fields) == "function" then
    local ok, names = pcall(ava._fields, v)
    if ok and type(names) == "table" then
      for _, k in ipairs(names) do
        if is_name(k) then set[k] = true end
      end
    end
  end
  local mt = getmetatable(v)
  if type(mt) ~= "table" or depth > 8 then return set end
  if rawget(mt, "__pairs") ~= nil then
    pcall(function()
      local n = 0
      for k in pairs(v) do
        if is_name(k) then set[k] = true end
        n = n + 1
        if n >= 10000 then break end
      end
    end)
  end
  local index = rawget(mt, "__index")
  if type(index) == "table" then fields(index, set, depth + 1) end
  return set
end

-- The value a dotted path ("ava.rke") names in root (the globals), or nil.
local function resolve(path, root)
  local v = root or _G
  for name in (path .. "."):gmatch("(.-)%.") do
    if not is_name(name) then return nil end
    v = get(v, name)
    if v == nil then return nil end
  end
  return v
end

local help_names -- below: every name help knows

--- Completions of word, sorted: globals and keywords for a plain name,
--- fields for "a.b.c", methods (callable fields) for "a.b:c", and the
--- names help knows when before (the text before word) ends in `help "`.
function M.complete(word, before)
  local out = {}
  if before and before:match("help%s*%(?%s*[\"']$") then
    for _, name in ipairs(help_names()) do
      if name:sub(1, #word) == word then out[#out + 1] = name end
    end
    return out
  end
  local path, sep, part = word:match("^(.-)([.:])([%w_]*)$")
  local names, prefix, v
  if path == nil then
    if not word:match("^[%w_]*$") then return out end
    names, prefix, part = fields(_G), "", word
    for _, k in ipairs(KEYWORDS) do names[k] = true end
  else
    v = resolve(path)
    if v == nil then return out end
    names, prefix = fields(v), path .. sep
  end
  for k in pairs(names) do
    if k:sub(1, #part) == part and (sep ~= ":" or is_callable(get(v, k))) then
      out[#out + 1] = prefix .. k
    end
  end
  table.sort(out)
  return out
end

------------------------------------------------------------------------
-- Names.  A function is "solve" or "rke.exponential" (shown as
-- ava.solve); a type is "Profile" and a method "Profile:at", as in
-- avashear.options, where "Object:with" documents the method of every
-- slope, rheology and R assumption.
------------------------------------------------------------------------

local function module()
  local ok, ava = pcall(require, "avashear")
  if ok and type(ava) == "table" then return ava end
  return nil, tostring(ava)
end

local function options()
  local ok, opts = pcall(require, "avashear.options")
  if ok and type(opts) == "table" then return opts end
  return nil, tostring(opts)
end

local function display(name)
  if name:match("^%u") then return name end
  return "ava." .. name
end

-- name_of[value] for the module's functions and groups ("rke") and the
-- objects' methods, and the sorted list of function names.  Keys are
-- walked in sorted order, so a function with two names always gets the
-- same one; names starting with "_" are private.
local function index(ava)
  local name_of, list = {}, {}
  local function walk(t, prefix, depth)
    for _, k in ipairs(sorted(t)) do
      local v, name = t[k], prefix .. tostring(k)
      if not is_name(k) or k:sub(1, 1) == "_" then
        -- not a public name
      elseif is_callable(v) then
        if name_of[v] == nil then name_of[v] = name end
        list[#list + 1] = name
      elseif type(v) == "table" and depth < 3 and name_of[v] == nil then
        name_of[v] = name
        walk(v, name .. ".", depth + 1)
      end
    end
  end
  if ava then walk(ava, "", 1) end
  local core = package.loaded["avashear.core"]
  local methods = type(core) == "table" and core.methods
  if type(methods) == "table" then
    for tname, t in pairs(methods) do
      if type(t) == "table" then
        for m, f in pairs(t) do
          if is_callable(f) and name_of[f] == nil then
            name_of[f] = tostring(tname) .. ":" .. tostring(m)
          end
        end
      end
    end
  end
  return name_of, list
end

-- The documentation of a name, and the name it is filed under.
local function entry_of(opts, name)
  if opts == nil then return nil end
  if type(opts[name]) == "table" then return opts[name], name end
  local method = name:match("^%u[%w_]*:([%w_]+)$")
  if method and type(opts["Object:" .. method]) == "table" then
    return opts["Object:" .. method], "Object:" .. method
  end
  return nil
end

function help_names()
  local _, names = index(module())
  local set = {}
  for _, n in ipairs(names) do set[n] = true end
  for n in pairs(options() or {}) do
    if type(n) == "string" then set[n] = true end
  end
  return sorted(set)
end

-- Levenshtein distance, for "did you mean".
local function distance(a, b)
  local prev = {}
  for j = 0, #b do prev[j] = j end
  for i = 1, #a do
    local cur = { [0] = i }
    for j = 1, #b do
      local cost = a:sub(i, i) == b:sub(j, j) and 0 or 1
      cur[j] = math.min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
    end
    prev = cur
  end
  return prev[#b]
end

local function nearest(name, candidates)
  local best, best_d
  for _, c in ipairs(candidates) do
    local d = distance(name, c)
    if best_d == nil or d < best_d then best, best_d = c, d end
  end
  if best_d and best_d <= math.max(2, #name // 3) then return best end
  return nil
end

------------------------------------------------------------------------
-- Formatting.
------------------------------------------------------------------------

local function number(x)
  if math.type(x) == "integer" then return tostring(x) end
  return string.format("%.14g", x)
end

-- A default as one would write it: strings quoted only where the option
-- is a string ("clip"), not where they name a value (ava.rke.none()).
local function default(o)
  local x = o.default
  if x == nil then return o.required and "required" or "" end
  if type(x) == "number" then return number(x) end
  if type(x) == "string" and (o.type == nil or o.type == "string") then
    return string.format("%q", x)
  end
  return tostring(x)
end

-- A range is text ("(0, 90)"), a pair {lo, hi} or {min =, max =}, or a
-- list of the allowed values; without one, the option's `values`.
local function range(o)
  local r = o.range
  if (r == nil or r == "") and type(o.values) == "table" then r = o.values end
  if r == nil then return "" end
  if type(r) ~= "table" then return tostring(r) end
  local lo, hi = r.min or r[1], r.max or r[2]
  if type(lo) == "number" and type(hi) == "number" and #r <= 2 then
    return "[" .. number(lo) .. ", " .. number(hi) .. "]"
  end
  local parts = {}
  for i, x in ipairs(r) do parts[i] = tostring(x) end
  return table.concat(parts, "|")
end

local function text_of(x)
  if x == nil then return "" end
  return tostring(x)
end

-- Rows of cells as aligned columns; the last column is not padded.
local function columns(rows, indent)
  local width = {}
  local function len(s) return utf8.len(s) or #s end
  for _, row in ipairs(rows) do
    for i = 1, #row - 1 do width[i] = math.max(width[i] or 0, len(row[i])) end
  end
  local lines = {}
  for r, row in ipairs(rows) do
    local cells = {}
    for i, cell in ipairs(row) do
      cells[i] = i < #row and cell .. string.rep(" ", width[i] - len(cell)) or cell
    end
    lines[r] = (indent .. table.concat(cells, "  ")):gsub("%s+$", "")
  end
  return table.concat(lines, "\n")
end

-- "fields" and "arrays" of a type: name, unit, meaning.
local function members(out, title, list)
  if type(list) ~= "table" or #list == 0 then return end
  local rows = { { title, "unit", "meaning" } }
  for _, f in ipairs(list) do
    rows[#rows + 1] = { text_of(f.name), text_of(f.unit), text_of(f.doc) }
  end
  out[#out + 1] = columns(rows, "  ")
end

local function entry_text(name, entry)
  local out = { display(name) .. ": " .. text_of(entry.summary) }
  if type(entry.example) == "string" then out[#out + 1] = "  " .. entry.example end
  local opts = type(entry.options) == "table" and entry.options or {}
  if #opts > 0 then
    local rows = { { "option", "unit", "default", "range", "meaning" } }
    for _, o in ipairs(opts) do
      rows[#rows + 1] = { text_of(o.name), text_of(o.unit), default(o),
                          range(o), text_of(o.doc) }
    end
    out[#out + 1] = columns(rows, "  ")
  elseif not name:match("^%u") and not entry.fields then
    out[#out + 1] = "  (no options)"
  end
  members(out, "field", entry.fields)
  members(out, "array", entry.arrays)
  for _, key in ipairs { "returns", "see" } do
    if type(entry[key]) == "string" then
      out[#out + 1] = "  " .. key .. ": " .. entry[key]
    end
  end
  return table.concat(out, "\n")
end

-- The functions (and documented names) that start with prefix.
local function list_text(prefix, names, opts)
  local rows, seen = {}, {}
  local function add(name)
    if seen[name] or name:sub(1, #prefix) ~= prefix then return end
    seen[name] = true
    local e = entry_of(opts, name)
    rows[#rows + 1] = { display(name), e and text_of(e.summary) or "" }
  end
  for _, name in ipairs(names) do add(name) end
  for _, name in ipairs(sorted(opts or {})) do
    if type(name) == "string" then add(name) end
  end
  if #rows == 0 then return "help: no avashear functions found" end
  -- functions first, then types and their methods
  table.sort(rows, function(a, b)
    local ua, ub = a[1]:match("^%u") ~= nil, b[1]:match("^%u") ~= nil
    if ua ~= ub then return ub end
    return a[1] < b[1]
  end)
  return 'avashear (help "name" or help(ava.name) shows one):\n'
         .. columns(rows, "  ")
end

-- A value that is not a module function: what it is, its documentation
-- if its type has some, and what it answers to.
local function object_text(x, opts, ava)
  local out = { tostring(x) }
  local mt = getmetatable(x)
  local tname = type(mt) == "table" and rawget(mt, "__name")
  tname = type(tname) == "string" and tname:match("^avashear%.(.+)$") or nil
  local entry = tname and entry_of(opts, tname)
  -- the constructor's name: obj.kind ("bingham", "rke.exponential"),
  -- else the general kind ava.type gives ("rke")
  local kind = get(x, "kind")
  if type(kind) ~= "string" and ava and type(ava.type) == "function" then
    local ok, k = pcall(ava.type, x)
    kind = ok and k or nil
  end
  if entry then
    out[#out + 1] = entry_text(tname, entry)
  elseif type(kind) == "string" and entry_of(opts, kind) then
    out[#out + 1] = string.format('  made by %s: help "%s" shows its options',
                                  display(kind), kind)
  elseif type(kind) == "string" and kind == "rke" then
    out[#out + 1] = '  made by ava.rke.*: help "rke" lists them'
  end
  local methods, data = {}, {}
  for _, k in ipairs(sorted(fields(x))) do
    if is_callable(get(x, k)) then methods[#methods + 1] = k else data[#data + 1] = k end
  end
  if #data > 0 and not (entry and entry.fields) then
    out[#out + 1] = "  fields: " .. table.concat(data, ", ")
  end
  if #methods > 0 then
    out[#out + 1] = "  methods: " .. table.concat(methods, ", ")
  end
  return table.concat(out, "\n")
end

-- Name of a standard Lua function, for a clearer "not avashear's".
local function lua_name(f)
  for k, v in pairs(_G) do
    if v == f then return k end
    if type(v) == "table" and is_name(k) and k ~= "_G" then
      for k2, v2 in pairs(v) do
        if v2 == f then return k .. "." .. tostring(k2) end
      end
    end
  end
  return nil
end

-- The pure-Lua helpers (compare, sweep, plot, csv, scenario) are described
-- in avashear.helpers_doc, not avashear.options: the entries for name or
-- for its first component ("csv.write" -> "csv"), as plain text.
local function helper_text(name)
  local ok, docs = pcall(require, "avashear.helpers_doc")
  if not ok or type(docs) ~= "table" then return nil end
  local head = name:match("^[^.]+")
  local out = {}
  for _, h in ipairs(docs) do
    if h.name == name or h.name == head then
      out[#out + 1] = "ava." .. h.name .. ": " .. (h.text:gsub("`", ""):gsub("\n", "\n  "))
    end
  end
  return #out > 0 and table.concat(out, "\n") or nil
end

--- The help text for x: nil or the module (the list), a name, a function,
--- group or method of the module, or any other value.
function M.text(x)
  local ava, why = module()
  local opts, why_opts = options()
  local name_of, names = index(ava)
  local name
  if x == nil or (ava ~= nil and x == ava) then
    local text = list_text("", names, opts)
    if ava == nil then text = text .. "\n(avashear did not load: " .. why .. ")" end
    return text
  elseif type(x) == "string" then
    name = x:gsub("^ava%.", ""):gsub("[%(%{].*$", "")
  else
    name = name_of[x]
  end
  if name == nil then
    if is_callable(x) then
      local lname = lua_name(x)
      if lname then
        return "help: " .. lname .. " is a Lua function, not avashear's; see the Lua manual"
      end
      return "help: this function is not part of avashear"
    end
    return object_text(x, opts, ava)
  end
  local entry = entry_of(opts, name)
  if entry then return entry_text(name, entry) end
  -- a group such as "rke": the functions under it
  local group = ava and resolve(name, ava) or nil
  if type(group) == "table" and not is_callable(group) and name_of[group] == name then
    return list_text(name .. ".", names, opts)
  end
  local helper = helper_text(name)
  if helper then return helper end
  for _, n in ipairs(names) do
    if n == name then
      return display(name) .. ": no documentation in avashear.options"
             .. (opts and "" or " (" .. why_opts .. ")")
    end
  end
  local guess = nearest(name, help_names())
  return "help: no function '" .. name .. "' in avashear"
         .. (guess and '; did you mean "' .. guess .. '"?' or "")
end

--- Prints the help text for x (see M.text).
function M.help(x)
  print(M.text(x))
end

return setmetatable(M, { __call = function(_, x) return M.help(x) end })
