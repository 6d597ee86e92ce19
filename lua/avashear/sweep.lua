-- avashear.sweep: run a function over a grid of parameter values and keep
-- one row per grid point.
--
--   local rows = ava.sweep{
--     over = { friction = { 0.20, 0.25, 0.30 }, depth = { 0.1, 0.2 } },
--     run = function(v)                       -- v.friction, v.depth
--       return ava.solve{ slope = s, rke = ava.rke.exponential{ mean = 700,
--                         depth = v.depth },
--                         rheology = ava.buser_bartelt{ friction = v.friction } }
--     end,
--   }
--   print(rows)               -- a table: parameters, then the scalar results
--   rows[1].friction, rows[1].depth, rows[1].mean_velocity, rows[1].profile
--   rows:column("mean_velocity")   -- one column as a list
--
-- Order of the rows: parameters are nested loops taken in `order` (default:
-- the parameter names sorted alphabetically); the last one varies fastest.
-- In the example the order is depth, friction: (0.1, 0.20), (0.1, 0.25),
-- (0.1, 0.30), (0.2, 0.20), ...
--
-- What run(v) may return, and what the row then holds:
--   a profile (what ava.solve returns): its scalar results (the fields of
--     avashear.compare.columns) copied into the row, and row.profile;
--   a plain table (no metatable): its fields, copied into the row (so a run
--     can return { profile = p, mean_velocity = ..., my_measure = ... });
--   a number: row.value;
--   nil, message (an honest numerical failure, as ava.solve reports it):
--     row.error = message; the sweep goes on.
-- A Lua error in run stops the sweep: with on_error = "raise" (default) it
-- is raised again, prefixed with the grid point; with on_error = "record"
-- it is stored in row.error and the sweep goes on.
--
-- Interruption (Ctrl-C in the host program raises the error "interrupted"):
-- the finished rows are kept in ava.sweep.last (with .interrupted = true)
-- before the error is raised again unchanged, so the script stops as the
-- user asked and the REPL can still look at what was done.  With
-- on_interrupt = "return" the sweep returns those rows instead of raising.
--
-- threads: reserved (issue 7).  Grid points are built first and handed to
-- an executor, so that a parallel executor can replace the serial one;
-- today only threads = 1 is accepted.

local sweep = {}

local concat, sort = table.concat, table.sort
local format = string.format
local ipairs, pairs, pcall, type, tostring = ipairs, pairs, pcall, type, tostring

local compare = require "avashear.compare"
local field = compare.field

local options = {
  over = true,          -- { name = { values... }, ... }
  order = true,         -- parameter names, outermost loop first
  run = true,           -- function(values) -> profile | table | number
  keep_profiles = true, -- keep row.profile (default true)
  on_error = true,      -- "raise" (default) | "record"
  on_interrupt = true,  -- "raise" (default) | "return"
  progress = true,      -- function(done, total, row) called after each run
  threads = true,       -- reserved (issue 7): 1
  title = true,         -- a line printed above the table
}

local function fail(msg, ...)
  error("ava.sweep: " .. format(msg, ...), 3)
end

local function is_interrupt(err)
  return type(err) == "string" and err:find("interrupted", 1, true) ~= nil
end

---------------------------------------------------------------------------
-- The grid.

-- Returns the grid points in row order: a list of { name = value } tables.
function sweep.points(over, order)
  local total = 1
  for _, name in ipairs(order) do total = total * #over[name] end
  local points = {}
  for index = 0, total - 1 do
    local point, rest = {}, index
    for k = #order, 1, -1 do          -- last name varies fastest
      local values = over[order[k]]
      point[order[k]] = values[rest % #values + 1]
      rest = rest // #values
    end
    points[#points + 1] = point
  end
  return points
end

-- count equally spaced values from first to last, both included.
function sweep.linspace(first, last, count)
  if type(first) ~= "number" or type(last) ~= "number" then
    error("ava.sweep.linspace: first and last must be numbers", 2)
  end
  if math.type(count) ~= "integer" or count < 1 then
    error("ava.sweep.linspace: count must be an integer >= 1, got "
          .. tostring(count), 2)
  end
  if count == 1 then return { first } end
  local values = {}
  for i = 0, count - 1 do
    values[i + 1] = first + (last - first) * i / (count - 1)
  end
  values[count] = last       -- exact end point, no rounding drift
  return values
end

---------------------------------------------------------------------------
-- The rows object.

local Rows = {}
Rows.__index = Rows
Rows.__name = "avashear.SweepRows"

-- The values of one column, in row order (nil where a row has none).
function Rows:column(name)
  local values = {}
  for i, row in ipairs(self) do values[i] = row[name] end
  return values
end

-- Column specs: the parameters, then the result fields any row has.
function Rows:columns()
  local columns = {}
  for _, name in ipairs(self.order) do
    columns[#columns + 1] = { key = name, title = name:gsub("_", " ") }
  end
  local seen = {}
  for _, column in ipairs(compare.columns) do
    for _, row in ipairs(self) do
      if row[column.key] ~= nil then
        columns[#columns + 1] = column
        seen[column.key] = true
        break
      end
    end
  end
  -- Fields a run returned as a plain table, then the errors.
  local extra = {}
  for _, row in ipairs(self) do
    for key, value in pairs(row) do
      if not seen[key] and not self.over[key] and key ~= "profile"
         and key ~= "error" and type(key) == "string"
         and (type(value) == "number" or type(value) == "string"
              or type(value) == "boolean") then
        seen[key] = true
        extra[#extra + 1] = key
      end
    end
  end
  sort(extra)
  for _, key in ipairs(extra) do
    columns[#columns + 1] = { key = key, title = key:gsub("_", " ") }
  end
  for _, row in ipairs(self) do
    if row.error then
      columns[#columns + 1] = { key = "error" }
      break
    end
  end
  return columns
end

function Rows.__tostring(self)
  local text = compare.format_table{ columns = self:columns(), rows = self,
                                     title = self.title }
  if self.interrupted then
    text = text .. format("\n(interrupted: %d of %d runs done)", #self,
                          self.total)
  end
  return text
end

-- Writes the rows as CSV (atomically), one column per table column, units
-- in the header names.  Profiles themselves are not written.
function Rows:write_csv(path)
  local csv = require "avashear.csv"
  local columns = self:columns()
  local header, out = {}, {}
  for j, column in ipairs(columns) do
    header[j] = column.key .. (column.unit and (" [" .. column.unit .. "]")
                               or "")
  end
  out[1] = header
  for i, row in ipairs(self) do
    local fields = {}
    for j, column in ipairs(columns) do fields[j] = row[column.key] end
    out[i + 1] = fields
  end
  return csv.write(path, out)
end

---------------------------------------------------------------------------
-- Running.

local function describe_point(point, order)
  local parts = {}
  for _, name in ipairs(order) do
    parts[#parts + 1] = format("%s=%s", name, tostring(point[name]))
  end
  return concat(parts, ", ")
end

-- Turns what run returned into the fields of a row.
local function fill_row(row, result, message, keep_profile)
  local kind = type(result)
  if result == nil then
    row.error = tostring(message or "run returned nothing")
  elseif kind == "table" and getmetatable(result) == nil then
    for key, value in pairs(result) do
      if row[key] == nil then row[key] = value end
    end
  elseif (kind == "userdata" or kind == "table")
         and field(result, "mean_velocity") ~= nil then
    -- A profile from ava.solve (userdata, or a table with a metatable).
    for _, column in ipairs(compare.columns) do
      row[column.key] = field(result, column.key)
    end
    if keep_profile then row.profile = result end
  else
    row.value = result
  end
end

-- The serial executor.  Any executor takes the same arguments and fills
-- rows in grid order; it returns nil on success or the error that stopped
-- it (with the rows so far already in place).
local function run_serial(points, run, rows, opts)
  for i, point in ipairs(points) do
    local row = {}
    for name, value in pairs(point) do row[name] = value end
    local values = {}
    for name, value in pairs(point) do values[name] = value end
    local ok, result, message = pcall(run, values)
    if not ok then
      if is_interrupt(result) then return result end
      if opts.on_error ~= "record" then
        return format("ava.sweep: run failed at %s: %s",
                      describe_point(point, rows.order), tostring(result))
      end
      row.error = tostring(result)
    else
      fill_row(row, result, message, opts.keep_profiles ~= false)
    end
    rows[i] = row
    if opts.progress then opts.progress(i, #points, row) end
  end
  return nil
end

-- ava.sweep{ over =, run =, ... } -> rows (see the header comment)
function sweep.run(opts)
  if type(opts) ~= "table" then
    error("ava.sweep: expected an option table { over = {...}, run = fn }, got "
          .. type(opts), 2)
  end
  for key in pairs(opts) do
    if not options[key] then
      local names = {}
      for name in pairs(options) do names[#names + 1] = name end
      sort(names)
      fail("unknown option '%s' (allowed: %s)", tostring(key),
           concat(names, ", "))
    end
  end
  local over, run = opts.over, opts.run
  if type(over) ~= "table" or next(over) == nil then
    fail("'over' must be a table { name = { values... } } with at least one "
         .. "parameter")
  end
  if type(run) ~= "function" then
    fail("'run' must be a function(values), got %s", type(run))
  end
  for name, values in pairs(over) do
    if type(name) ~= "string" then
      fail("parameter names in 'over' must be strings, got %s", type(name))
    end
    if type(values) ~= "table" or #values == 0 then
      fail("'over.%s' must be a non-empty list of values", name)
    end
  end
  local order = opts.order
  if order == nil then
    order = {}
    for name in pairs(over) do order[#order + 1] = name end
    sort(order)
  else
    if type(order) ~= "table" then fail("'order' must be a list of names") end
    local listed = {}
    for _, name in ipairs(order) do
      if over[name] == nil then
        fail("'order' names '%s', which is not in 'over'", tostring(name))
      end
      if listed[name] then fail("'order' names '%s' twice", name) end
      listed[name] = true
    end
    for name in pairs(over) do
      if not listed[name] then fail("'order' misses '%s'", name) end
    end
  end
  for _, choice in ipairs{ { "on_error", { raise = true, record = true } },
                           { "on_interrupt", { raise = true, ["return"] = true } } } do
    local value = opts[choice[1]]
    if value ~= nil and not choice[2][value] then
      fail("'%s' must be %s, got %s", choice[1],
           choice[1] == "on_error" and "'raise' or 'record'"
                                    or "'raise' or 'return'", tostring(value))
    end
  end
  if opts.threads ~= nil and opts.threads ~= 1 then
    fail("threads = %s: parallel sweeps are not available yet (issue 7); "
         .. "use threads = 1", tostring(opts.threads))
  end

  local points = sweep.points(over, order)
  local rows = setmetatable({ over = over, order = order, total = #points,
                              title = opts.title }, Rows)
  -- The rows fill in place and are reachable from the start, and the whole
  -- run is protected: Ctrl-C can land between two runs, outside run's own
  -- pcall, and the finished rows must survive it.
  sweep.last = rows
  local protected, err = pcall(run_serial, points, run, rows, opts)
  if not protected and not is_interrupt(err) then error(err, 0) end
  if err ~= nil then
    rows.interrupted = is_interrupt(err) or nil
    rows.complete = false
    if rows.interrupted then
      if opts.on_interrupt == "return" then return rows end
      -- The REPL user should know the work is not lost.
      io.stderr:write(format("ava.sweep: interrupted after %d of %d runs; "
                             .. "the finished rows are in ava.sweep.last\n",
                             #rows, rows.total))
    end
    error(err, 0)
  end
  rows.complete = true
  return rows
end

sweep.Rows = Rows

return setmetatable(sweep, {
  __call = function(_, opts) return sweep.run(opts) end,
})
