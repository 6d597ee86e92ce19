-- avashear.compare: the scalar results of several profiles side by side, as
-- an aligned plain-text table with units in the header.
--
--   local c = ava.compare{ p1, p2, labels = { "Newtonian", "Bingham" } }
--   print(c)                     -- the table
--   c.rows[2].plug_thickness     -- the numbers, by profile and field name
--   c:write_csv("out/cmp.csv")   -- the same table as CSV, units in the header
--
-- Options (all optional except the profiles):
--   labels   one name per profile (default "1", "2", ...)
--   columns  which columns, in order: field names of the built-in set (see
--            compare.columns) and/or column specs { key =, title =, unit =,
--            format =, value = function(profile, label) }
--   extra    column specs appended after the chosen columns
--   format   string.format pattern for numbers (default "%.5g")
--   title    a line printed above the table
--
-- compare.format_table{ columns =, rows =, title =, format = } is the
-- formatter itself, for any list of rows (the scenarios and avashear.sweep
-- use it for their own tables).

local compare = {}

local concat, sort = table.concat, table.sort
local format, rep = string.format, string.rep
local ipairs, pairs, pcall, type, tostring = ipairs, pairs, pcall, type, tostring
local math_type = math.type

-- The scalar results every profile has, in the order a reader wants them:
-- velocities first, then what R does, then the shape, then the energy.
-- A title may hold "\n" to stack words and keep the columns narrow.
compare.columns = {
  { key = "mean_velocity",    title = "mean\nvelocity",      unit = "m/s" },
  { key = "surface_velocity", title = "surface\nvelocity",   unit = "m/s" },
  { key = "mean_rke",         title = "mean R",              unit = "J/m^3" },
  { key = "basal_shear_rate", title = "basal\nshear rate",   unit = "1/s" },
  { key = "plug_thickness",   title = "plug\nthickness",     unit = "m" },
  { key = "surface_factor",   title = "surface\nfactor",     unit = "-" },
  { key = "shear_factor",     title = "shear\nfactor",       unit = "-" },
  { key = "momentum_factor",  title = "momentum\nfactor",    unit = "-" },
  { key = "dissipation",      title = "dissipation",         unit = "W/m^2" },
}

local by_key = {}
for _, column in ipairs(compare.columns) do by_key[column.key] = column end

---------------------------------------------------------------------------
-- Formatting.

-- Reads a field from a profile.  A profile is userdata from the binding (or
-- a table); a strict __index may raise on a name it does not know, which
-- here only means "no such value".
local function field(object, key)
  local ok, value = pcall(function() return object[key] end)
  if ok then return value end
  return nil
end
compare.field = field

local function cell_text(value, number_format)
  if value == nil then return "-" end
  if type(value) == "boolean" then return value and "yes" or "no" end
  if type(value) == "number" then
    if value ~= value then return "nan" end
    if value == math.huge then return "inf" end
    if value == -math.huge then return "-inf" end
    if math_type(value) == "integer" then return tostring(value) end
    local text = format(number_format, value)
    if text == "-0" then text = "0" end
    return text
  end
  return tostring(value)
end

local function split_lines(text)
  local lines = {}
  for line in (text .. "\n"):gmatch("(.-)\n") do lines[#lines + 1] = line end
  return lines
end

-- Renders rows as an aligned table.  spec.columns: list of
-- { key =, title =, unit =, format =, value = function(row, i) } (value
-- overrides row[key]; title defaults to key); spec.rows: list of tables.
-- Numbers are right-aligned, text left-aligned; nil prints "-".
local format_table_options = { columns = true, rows = true, format = true, title = true }

function compare.format_table(spec)
  local fname = "avashear.compare.format_table"
  if type(spec) ~= "table" then
    error(format("%s: expects a table { columns =, rows = }, got %s", fname, type(spec)), 2)
  end
  for key in pairs(spec) do
    if not format_table_options[key] then
      error(format("%s: unknown option '%s' (allowed: columns, format, rows, title)", fname,
                   tostring(key)), 2)
    end
  end
  for _, key in ipairs{ "columns", "rows" } do
    if type(spec[key]) ~= "table" then
      error(format("%s: '%s' must be a list of tables, got %s", fname, key, type(spec[key])), 2)
    end
    for i, item in ipairs(spec[key]) do
      if type(item) ~= "table" then
        error(format("%s: %s[%d] must be a table, got %s", fname, key, i, type(item)), 2)
      end
    end
  end
  local columns, rows = spec.columns, spec.rows
  local default_format = spec.format or "%.5g"
  local header_height = 0
  local cells, numeric, titles, widths = {}, {}, {}, {}
  for j, column in ipairs(columns) do
    local lines = split_lines(column.title or column.key or "")
    if column.unit then lines[#lines + 1] = "[" .. column.unit .. "]" end
    titles[j] = lines
    if #lines > header_height then header_height = #lines end
    local width = 0
    for _, line in ipairs(lines) do width = math.max(width, #line) end
    widths[j] = width
    numeric[j] = true
  end
  for i, row in ipairs(rows) do
    cells[i] = {}
    for j, column in ipairs(columns) do
      local value
      if column.value then value = column.value(row, i)
      else value = row[column.key] end
      if value ~= nil and type(value) ~= "number" then numeric[j] = false end
      local text = cell_text(value, column.format or default_format)
      cells[i][j] = text
      if #text > widths[j] then widths[j] = #text end
    end
  end
  local function pad(text, j, right)
    local fill = rep(" ", widths[j] - #text)
    if right then return fill .. text end
    return text .. fill
  end
  local out = {}
  if spec.title then out[#out + 1] = spec.title end
  -- Header lines are bottom-aligned so that units share the last line.
  for line = 1, header_height do
    local parts = {}
    for j = 1, #columns do
      local lines = titles[j]
      local text = lines[line - (header_height - #lines)] or ""
      parts[j] = pad(text, j, numeric[j])
    end
    out[#out + 1] = concat(parts, "  "):gsub("%s+$", "")
  end
  local rules = {}
  for j = 1, #columns do rules[j] = rep("-", widths[j]) end
  out[#out + 1] = concat(rules, "  ")
  for i = 1, #rows do
    local parts = {}
    for j = 1, #columns do parts[j] = pad(cells[i][j], j, numeric[j]) end
    out[#out + 1] = concat(parts, "  "):gsub("%s+$", "")
  end
  return concat(out, "\n")
end

---------------------------------------------------------------------------
-- The comparison object.

local Comparison = {}
Comparison.__index = Comparison
Comparison.__name = "avashear.Comparison"

function Comparison.__tostring(self)
  return compare.format_table{ columns = self.columns, rows = self.rows,
                               title = self.title, format = self.format }
end

local function check_self(self, method)
  if getmetatable(self) ~= Comparison then
    error(format("ava.compare comparison:%s: call it with a colon (comparison:%s(...)), got %s", method, method,
                 type(self)), 3)
  end
end

-- The values of one column, in profile order.
function Comparison:column(key)
  check_self(self, "column")
  local values = {}
  for i, row in ipairs(self.rows) do values[i] = row[key] end
  return values
end

-- Writes the table as CSV (atomically); header names are "key [unit]".
function Comparison:write_csv(path)
  check_self(self, "write_csv")
  local csv = require "avashear.csv"
  local names, rows = { "label" }, {}
  for _, column in ipairs(self.columns) do
    if column.key ~= "label" then
      names[#names + 1] = column.key .. (column.unit and
                                         (" [" .. column.unit .. "]") or "")
    end
  end
  for i, row in ipairs(self.rows) do
    local out = { row.label }
    for _, column in ipairs(self.columns) do
      if column.key ~= "label" then out[#out + 1] = row[column.key] end
    end
    rows[i] = out
  end
  local header = {}
  for i, name in ipairs(names) do header[i] = name end
  table.insert(rows, 1, header)
  return csv.write(path, rows)
end

local options = { labels = true, columns = true, extra = true, format = true,
                  title = true }

local function fail(msg, ...)
  error("ava.compare: " .. format(msg, ...), 3)
end

local function resolve_column(spec, j)
  if type(spec) == "string" then
    local column = by_key[spec]
    if column then return column end
    return { key = spec, title = spec:gsub("_", " ") }
  elseif type(spec) == "table" and (spec.key or spec.value) then
    return { key = spec.key or ("column" .. j), title = spec.title or spec.key,
             unit = spec.unit, format = spec.format, value = spec.value }
  end
  fail("column %d must be a field name or a { key =, title =, unit = } table",
       j)
end

-- ava.compare{ p1, p2, ..., labels = {...} } -> Comparison
function compare.new(opts)
  if type(opts) ~= "table" then
    error("ava.compare: expected a table { p1, p2, ..., labels = {...} }, got "
          .. type(opts), 2)
  end
  local names = {}
  for key in pairs(opts) do
    if type(key) ~= "number" and not options[key] then
      for name in pairs(options) do names[#names + 1] = name end
      sort(names)
      fail("unknown option '%s' (allowed: %s)", tostring(key),
           concat(names, ", "))
    end
  end
  local profiles = {}
  for i, p in ipairs(opts) do
    if field(p, "mean_velocity") == nil then
      fail("entry %d is a %s without mean_velocity, not a profile", i, type(p))
    end
    profiles[i] = p
  end
  if #profiles == 0 then fail("no profiles given") end
  local labels = opts.labels or {}
  if type(labels) ~= "table" then fail("labels must be a list of names") end
  if opts.labels and #labels ~= #profiles then
    fail("%d labels for %d profiles", #labels, #profiles)
  end

  local columns = { { key = "label", title = "profile" } }
  for j, spec in ipairs(opts.columns or compare.columns) do
    columns[#columns + 1] = resolve_column(spec, j)
  end
  for j, spec in ipairs(opts.extra or {}) do
    columns[#columns + 1] = resolve_column(spec, #columns + j)
  end

  -- Rows hold plain numbers, read once: the table, column() and write_csv()
  -- then need no access to the profiles (which may be closed later).
  local rows = {}
  for i, p in ipairs(profiles) do
    local label = tostring(labels[i] or i)
    local row = { label = label }
    for _, column in ipairs(columns) do
      if column.key ~= "label" then
        if column.value then row[column.key] = column.value(p, label)
        else row[column.key] = field(p, column.key) end
      end
    end
    rows[i] = row
  end
  -- The rows now carry the values; value functions must not run again.
  local shown = {}
  for j, column in ipairs(columns) do
    shown[j] = { key = column.key, title = column.title, unit = column.unit,
                 format = column.format }
  end
  return setmetatable({ profiles = profiles, labels = labels, rows = rows,
                        columns = shown, title = opts.title,
                        format = opts.format }, Comparison)
end

compare.Comparison = Comparison

return setmetatable(compare, {
  __call = function(_, opts) return compare.new(opts) end,
})
