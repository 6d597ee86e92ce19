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
-- The problem form: instead of run, problem(v) returns the option table of
-- ava.solve (or nil, message) and the sweep solves it:
--
--   local rows = ava.sweep{
--     over = { friction = { 0.20, 0.25, 0.30 }, depth = { 0.1, 0.2 } },
--     problem = function(v)
--       return { slope = s, rke = ava.rke.exponential{ mean = 700,
--                                                      depth = v.depth },
--                rheology = ava.buser_bartelt{ friction = v.friction } }
--     end,
--     threads = 2,            -- or 0 / "all": one per core
--   }
--
-- The rows are those of run = function(v) return ava.solve(problem(v))
-- end, bit for bit, whatever threads is.  The points are taken in batches
-- (growing to CHUNK per thread): problem(v) is called and its table
-- checked and read on the Lua thread, then the batch is solved (with
-- threads > 1 by the engine's ava_batch_start on `threads` threads, while
-- the Lua thread builds the next batch) and its rows filled in grid order;
-- progress is called for each row as its batch is filled in.
-- A law or R assumption written in Lua (ava.custom_rheology, ava.rke.fn)
-- can only run on the Lua thread: with threads > 1 it is refused, naming
-- the option.  run is Lua code, so with run threads must be 1.  Ctrl-C
-- stops the batch being solved (the running solves stop, the others do not
-- start); the rows before the first unfinished one are kept, as above.
--
-- The base form: one option table of ava.solve, whose numeric options the
-- sweep varies itself, in C (no Lua runs per row; the fastest form):
--
--   local rows = ava.sweep{
--     base = { slope = s, rheology = ava.buser_bartelt{ friction = 0.25 },
--              rke = ava.rke.exponential{ mean = 700, depth = 0.1 } },
--     over = { friction = { 0.20, 0.25, 0.30 }, depth = { 0.1, 0.2 } },
--     threads = 2,
--   }
--
-- A name is an option of one part of the base: the slope's, the law's, the
-- R assumption's (their constructors' numeric options) or ava.solve's own
-- (slip, points, tolerance); "rke.alpha" says which part when two have it.
-- Each row's problem is the base with the row's values put in as its
-- constructor would take them (an option that excludes another unsets it:
-- production_decay unsets alpha and beta, mean unsets base), checked by the
-- engine as ava.solve checks it; the rows are those of ava.solve on the
-- constructed problems, bit for bit (tests/lua/sweep_base_spec.lua).
--
-- cases = { name = { values... }, ... } instead of over: the lists go side
-- by side, row i takes the i-th value of each (all of one length); every
-- form takes it.  results = { "mean_velocity", ... }: the scalar results a
-- row holds (default: all of avashear.compare.columns); every form.

local sweep = {}

local concat, sort = table.concat, table.sort
local format = string.format
local ipairs, pairs, pcall, type, tostring = ipairs, pairs, pcall, type, tostring

local compare = require "avashear.compare"
local field = compare.field

-- The C module, when there is one (the specs of this file run without it):
-- it copies a profile's scalars into a row in one call, and runs batches.
local has_core, core = pcall(require, "avashear.core")
if not has_core then core = nil end

-- The scalar results a profile gives a row: the keys of compare.columns.
local column_keys = {}
for i, column in ipairs(compare.columns) do column_keys[i] = column.key end
local column_codes = core and core._profile_codes(column_keys)

local CHUNK = 256            -- grid points per thread in one batch
local MAX_THREADS = 256      -- the engine's AVA_BATCH_MAX_THREADS

local options = {
  over = true,          -- { name = { values... }, ... }: every combination
  cases = true,         -- { name = { values... }, ... }: side by side
  base = true,          -- the options of ava.solve, varied by `over` in C
  order = true,         -- parameter names, outermost loop first
  run = true,           -- function(values) -> profile | table | number
  problem = true,       -- function(values) -> options of ava.solve
  keep_profiles = true, -- keep row.profile (default true)
  on_error = true,      -- "raise" (default) | "record"
  on_interrupt = true,  -- "raise" (default) | "return"
  progress = true,      -- function(done, total, row) called after each run
  results = true,       -- the scalar results a row holds (default: all)
  threads = true,       -- threads of the problem form: N, 0 or "all" (cores)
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

-- The grid point of row i (1-based), a { name = value } table.  The
-- executors make each point when they reach it: a sweep keeps its rows,
-- not a second table per row.  zip: the lists go side by side (cases).
local function point_of(over, order, i, zip)
  local point, rest = {}, i - 1
  if zip then
    for _, name in ipairs(order) do point[name] = over[name][i] end
    return point
  end
  for k = #order, 1, -1 do            -- last name varies fastest
    local values = over[order[k]]
    point[order[k]] = values[rest % #values + 1]
    rest = rest // #values
  end
  return point
end

local function grid_size(over, order, zip)
  if zip then return #over[order[1]] end
  local total = 1
  for _, name in ipairs(order) do total = total * #over[name] end
  return total
end

-- Returns the grid points in row order: a list of { name = value } tables
-- (zip: the points of cases, the lists side by side).
function sweep.points(over, order, zip)
  local points = {}
  for i = 1, grid_size(over, order, zip) do
    points[i] = point_of(over, order, i, zip)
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

local function check_self(self, method)
  if getmetatable(self) ~= Rows then
    error(format("ava.sweep rows:%s: call it with a colon (rows:%s(...)), got %s", method, method, type(self)), 3)
  end
end

-- The values of one column, in row order (nil where a row has none).
function Rows:column(name)
  check_self(self, "column")
  local values = {}
  for i, row in ipairs(self) do values[i] = row[name] end
  return values
end

-- Column specs: the parameters, then the result fields any row has.
function Rows:columns()
  check_self(self, "columns")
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
  check_self(self, "write_csv")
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

local function copy(point)
  local t = {}
  for name, value in pairs(point) do t[name] = value end
  return t
end

-- The row of grid point `point` for what run returned.  A profile's row is
-- made in C, sized at once: the parameters and the scalars in one call.
local function make_row(point, result, message, keep_profile, results)
  local kind = type(result)
  if kind == "userdata" and core then
    local row = core._profile_row(point, result, results.keys, results.codes)
    if row then
      if keep_profile then row.profile = result end
      return row
    end
  end
  local row = copy(point)
  if result == nil then
    row.error = tostring(message or "run returned nothing")
  elseif kind == "table" and getmetatable(result) == nil then
    for key, value in pairs(result) do
      if row[key] == nil then row[key] = value end
    end
  elseif (kind == "userdata" or kind == "table")
         and field(result, "mean_velocity") ~= nil then
    -- A profile from ava.solve (userdata, or a table with a metatable).
    for _, key in ipairs(results.keys) do row[key] = field(result, key) end
    if keep_profile then row.profile = result end
  else
    row.value = result
  end
  return row
end

-- The serial executor.  Any executor takes the same arguments and fills
-- rows in grid order; it returns nil on success or the error that stopped
-- it (with the rows so far already in place).
local function run_serial(over, run, rows, opts, results)
  local order, n = rows.order, rows.total
  for i = 1, n do
    local point = point_of(over, order, i, rows.zip)
    local ok, result, message = pcall(run, copy(point))
    local row
    if not ok then
      if is_interrupt(result) then return result end
      if opts.on_error ~= "record" then
        return format("ava.sweep: run failed at %s: %s",
                      describe_point(point, rows.order), tostring(result))
      end
      row = copy(point)
      row.error = tostring(result)
    else
      row = make_row(point, result, message, opts.keep_profiles ~= false,
                     results)
    end
    rows[i] = row
    if opts.progress then opts.progress(i, n, row) end
  end
  return nil
end

-- After a batch of count rows from row first was placed (j, message, kind
-- as core._solve_rows returns them): progress for each row in place, and
-- the message that stops the sweep, or nil.
local function placed(over, rows, opts, first, count, j, message, kind)
  if opts.progress then
    for k = first, first + (j or count + 1) - 2 do
      opts.progress(k, rows.total, rows[k])
    end
  end
  if j then
    if kind == "interrupted" then return message end
    return format("ava.sweep: solve failed at %s: %s",
                  describe_point(point_of(over, rows.order, first + j - 1,
                                          rows.zip), rows.order), message)
  end
  return nil
end

-- The batches of rows 1 .. n on `threads` threads: an iterator of their
-- first and last rows.  They start small (the first rows, and progress,
-- come soon, also when a solve is slow) and double up to CHUNK rows per
-- thread (at most 1024, what one C call takes).
local function batches(n, threads)
  local first, chunk, most = 1, 4 * threads, math.min(1024, CHUNK * threads)
  return function()
    if first > n then return nil end
    local f, l = first, math.min(n, first + chunk - 1)
    chunk, first = math.min(most, 2 * chunk), l + 1
    return f, l
  end
end

-- The batch still pending at the end, placed.
local function place_last(state, place)
  local pending = state.pending
  if pending then
    local err = place(pending)
    state.pending = nil
    return err
  end
  return nil
end

-- The problem executor: batches of points, each built on the Lua thread
-- (problem(v), then its table checked and read by core._problem) and
-- solved in C, which puts the rows in place in grid order.  With threads >
-- 1 a batch solves in the background (core._batch_start) while the next
-- one is built, and its rows are written (core._batch_rows) before that
-- one starts.  state.pending is the batch still solving, and state.place
-- what writes its rows: if anything goes wrong in between, sweep.run
-- writes them, so that the finished rows are kept.
local function run_problems(over, problem, rows, opts, threads, state, results)
  local keep, record = opts.keep_profiles ~= false, opts.on_error == "record"
  local order, n = rows.order, rows.total

  -- Solves batch c (or waits for it) and puts its rows in place; returns
  -- the message that stops the sweep, or nil.
  local function place(c)
    local j, message, kind
    if c.job then
      j, message, kind = core._batch_rows(c.job, c.batch, rows, c.first,
                                          results.keys, record)
    else
      j, message, kind = core._solve_rows(c.items, c.batch, rows, c.first,
                                          keep, results.keys, record)
    end
    return placed(over, rows, opts, c.first, #c.items, j, message, kind)
  end
  state.place = place

  for first, last in batches(n, threads) do
    local c, stop = { items = {}, batch = {}, first = first }, nil
    local items, batch, count = c.items, c.batch, 0
    for i = first, last do
      local point = point_of(over, order, i, rows.zip)
      local row, item = point, false
      local ok, t, message = pcall(problem, copy(point))
      if ok and t ~= nil and type(t) ~= "table" then
        ok, t = false, format("problem must return the options of ava.solve "
                              .. "(a table) or nil, message; got %s", type(t))
      end
      if ok and t == nil then
        row = copy(point)
        row.error = tostring(message or "problem returned nothing")
      elseif ok then
        local callback
        ok, t, callback = pcall(core._problem, t)
        if ok and callback and threads > 1 then
          stop = format("ava.sweep: threads = %d: the %s of the problem at %s "
                        .. "is a Lua function (%s), and Lua runs on one thread "
                        .. "only; use threads = 1", threads, callback,
                        describe_point(point, order),
                        callback == "rke" and "ava.rke.fn" or "ava.custom_rheology")
          break
        end
        if ok then item = t end
      end
      if not ok then
        if is_interrupt(t) then stop = t break end
        local why = format("ava.sweep: problem failed at %s: %s",
                           describe_point(point, order), tostring(t))
        if not record then stop = why break end
        row = copy(point)
        row.error = tostring(t)
      end
      count = count + 1
      items[count], batch[count] = item, row
    end
    -- The batch before this one goes first: its rows come first.
    -- A batch stays in state.pending until its rows are placed, so that an
    -- interrupt anywhere in between leaves it to sweep.run's recovery
    -- (placing a batch twice writes the same rows).
    local pending = state.pending
    if pending then
      local err = place(pending)
      state.pending = nil
      if err then return err end
    end
    if stop then
      -- The points built before the stop are finished rows.
      if count > 0 then
        if threads > 1 then
          state.pending = c
          c.job = core._batch_start(items, threads, keep)
        end
        local err = place(c)
        state.pending = nil
        if err then return err end
      end
      return stop
    end
    if threads > 1 then
      state.pending = c
      c.job = core._batch_start(items, threads, keep)
    else
      local err = place(c)
      if err then return err end
    end
  end
  return place_last(state, place)
end

-- The base executor: one problem (the base), its options varied in C
-- (core._plan): a batch of rows is one call that builds its problems
-- (core._plan_start, which with threads > 1 starts solving them in the
-- background) and one that solves or waits and writes the rows
-- (core._plan_rows); no Lua runs per row.  With threads > 1 the next batch
-- starts before the rows of this one are written.  state as in
-- run_problems.
local function run_base(over, base, rows, opts, threads, state, results)
  local keep, record = opts.keep_profiles ~= false, opts.on_error == "record"
  local order, n = rows.order, rows.total
  local lists = {}
  for k, name in ipairs(order) do lists[k] = over[name] end
  local ok, plan, callback = pcall(core._plan, base, order, lists, rows.zip)
  if not ok then
    if is_interrupt(plan) then return plan end
    plan = tostring(plan):gsub("^ava%.solve: ", "ava.sweep: base: ")
    return plan
  end
  if callback and threads > 1 then
    return format("ava.sweep: threads = %d: the %s of the base problem is a "
                  .. "Lua function (%s), and Lua runs on one thread only; use "
                  .. "threads = 1", threads, callback,
                  callback == "rke" and "ava.rke.fn" or "ava.custom_rheology")
  end
  local function place(c)
    -- a window of one instruction after _plan_start may leave job unset
    c.job = c.job or core._plan_start(plan, c.first, c.last, 1, keep)
    local j, message, kind = core._plan_rows(c.job, rows, results.keys, record)
    return placed(over, rows, opts, c.first, c.last - c.first + 1, j, message,
                  kind)
  end
  -- Two batches can be unplaced: c and the one before it (c.before),
  -- whose rows come first.  Placing a batch twice writes nothing.
  local function place_chain(c)
    if c.before then
      local err = place(c.before)
      c.before = nil
      if err then return err end
    end
    return place(c)
  end
  state.place = place_chain

  for first, last in batches(n, threads) do
    local c = { first = first, last = last }
    if threads > 1 then
      -- c starts before the batch before it is placed: the threads solve
      -- while this thread writes rows
      c.before = state.pending
      state.pending = c
      c.job = core._plan_start(plan, first, last, threads, keep)
      if c.before then
        local err = place(c.before)
        c.before = nil
        if err then state.pending = nil return err end
      end
    else
      c.job = core._plan_start(plan, first, last, 1, keep)
      local err = place(c)
      if err then return err end
    end
  end
  return place_last(state, place)
end

-- results: nil (every scalar result: compare.columns) or a list of their
-- names; returns { keys = names, codes = their codes for the C module },
-- or nil and the message.
local default_results = { keys = column_keys, codes = column_codes }
local function resolve_results(list)
  if list == nil then return default_results end
  if type(list) ~= "table" or #list == 0 then
    return nil, format("'results' must be a non-empty list of result names (%s), got %s",
         concat(column_keys, ", "), type(list) == "table" and "{}" or type(list))
  end
  local known, seen, keys = {}, {}, {}
  for _, key in ipairs(column_keys) do known[key] = true end
  for i, key in ipairs(list) do
    if not known[key] then
      return nil, format("results[%d] = %s is not a scalar result of a profile; these are: %s",
           i, type(key) == "string" and ("'" .. key .. "'") or tostring(key),
           concat(column_keys, ", "))
    end
    if seen[key] then return nil, format("results names '%s' twice", key) end
    seen[key] = true
    keys[i] = key
  end
  return { keys = keys, codes = core and core._profile_codes(keys) }
end

-- threads: nil (1), an integer in [0, MAX_THREADS] or "all" (0 and "all":
-- one per core).  Returns the count, or nil and the message.
local function resolve_threads(value)
  if value == nil or value == 1 then return 1 end
  local n = value
  if math.type(n) == "float" then n = math.tointeger(n) or n end
  if not (n == "all" or (math.type(n) == "integer" and n >= 0
                         and n <= MAX_THREADS)) then
    return nil, format("threads = %s is not an integer in [0, %d] or \"all\" "
                       .. "(0 and \"all\": one thread per core)",
                       type(value) == "string" and ("'" .. value .. "'")
                       or tostring(value), MAX_THREADS)
  end
  if n == "all" or n == 0 then
    if not core then
      return nil, format("threads = %s needs the C module avashear.core",
                         tostring(value))
    end
    return core._cores()
  end
  return n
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
  local over, run, problem, base = opts.over, opts.run, opts.problem, opts.base
  local zip = opts.cases ~= nil
  if zip and over ~= nil then
    fail("give 'over' (every combination of the values) or 'cases' (the "
         .. "lists side by side, one row per index), not both")
  end
  local what = zip and "cases" or "over"
  if zip then over = opts.cases end
  if type(over) ~= "table" or next(over) == nil then
    fail("'%s' must be a table { name = { values... } } with at least one "
         .. "parameter", what)
  end
  local forms = (run ~= nil and 1 or 0) + (problem ~= nil and 1 or 0)
                + (base ~= nil and 1 or 0)
  if forms > 1 then
    fail("give one of 'run' (any result), 'problem' (a function returning "
         .. "the options of ava.solve) and 'base' (the options of ava.solve, "
         .. "varied by the sweep)")
  end
  if base ~= nil then
    if type(base) ~= "table" then
      fail("'base' must be the options of ava.solve (a table), got %s",
           type(base))
    end
    if not core then fail("'base' needs the C module avashear.core") end
  elseif problem ~= nil then
    if type(problem) ~= "function" then
      fail("'problem' must be a function(values) returning the options of "
           .. "ava.solve, got %s", type(problem))
    end
    if not core then fail("'problem' needs the C module avashear.core") end
  elseif type(run) ~= "function" then
    fail("'run' must be a function(values), got %s", type(run))
  end
  for name, values in pairs(over) do
    if type(name) ~= "string" then
      fail("parameter names in 'over' must be strings, got %s", type(name))
    end
    if type(values) ~= "table" or #values == 0 then
      fail("'%s.%s' must be a non-empty list of values", what, name)
    end
  end
  if zip then
    local first_name, count
    for name, values in pairs(over) do
      if count and #values ~= count then
        local a, b = first_name, name
        if b < a then a, b = b, a end
        fail("cases.%s has %d values and cases.%s has %d; the lists of cases "
             .. "go side by side and must be of one length", a, #over[a], b,
             #over[b])
      end
      first_name, count = first_name or name, count or #values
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
        fail("'order' names '%s', which is not in '%s'", tostring(name), what)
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
  local threads, why = resolve_threads(opts.threads)
  if not threads then fail("%s", why) end
  local results
  results, why = resolve_results(opts.results)
  if not results then fail("%s", why) end
  if run ~= nil and threads > 1 then
    fail("threads = %s needs 'problem' or 'base' (the options of ava.solve) "
         .. "instead of 'run': run is Lua code, and Lua "
         .. "runs on one thread only", tostring(opts.threads))
  end

  -- The values as they are now: run may change the lists it was given.
  local values = {}
  for name, list in pairs(over) do values[name] = table.move(list, 1, #list, 1, {}) end
  local rows = setmetatable({ over = over, order = order, zip = zip or nil,
                              total = grid_size(values, order, zip),
                              title = opts.title }, Rows)
  -- The rows fill in place and are reachable from the start, and the whole
  -- run is protected: Ctrl-C can land between two runs, outside run's own
  -- pcall, and the finished rows must survive it.
  sweep.last = rows
  local protected, err
  if problem ~= nil or base ~= nil then
    local state = {}
    if base ~= nil then
      protected, err = pcall(run_base, values, base, rows, opts, threads, state,
                             results)
    else
      protected, err = pcall(run_problems, values, problem, rows, opts,
                             threads, state, results)
    end
    if state.pending then
      -- Stopped while a batch was solving (Ctrl-C between two runs): wait
      -- for it and keep its finished rows.
      local pending = state.pending
      state.pending = nil
      -- a window of one instruction after _batch_start may leave job unset:
      -- then the batch is solved again here, on this thread
      pcall(state.place, pending)
    end
  else
    protected, err = pcall(run_serial, values, run, rows, opts, results)
  end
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
