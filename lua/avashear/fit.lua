-- avashear.fit: ava.fit, least-squares fits of measured profiles u(z): the
-- data (Lua lists or a CSV file) and the result object; the fit itself is
-- src/lua/l_fit.c over the engine's ava_fit.
--
--   local f = ava.fit{ data = "profile.csv", slope = s, rheology = r, rke = R,
--                      free = { "friction", "production_decay" } }
--   print(f)                -- parameter, value, error, unit; R^2; warning
--   f.values.friction, f.errors.friction, f.correlation[1][2], f.profile
--
-- Misuse (unknown option or parameter, bad data) raises an error naming
-- the option, the value and the range; a CSV row is named by its line.  No
-- convergence returns nil, a message and the last iterate.

local core = require "avashear.core"
local csv = require "avashear.csv"
local ava = require "avashear"   -- registered before this file loads

local format = string.format

local M = {}

---------------------------------------------------------------------------
-- Data.  Everything is read and checked before the fit starts, so that
-- nothing is fitted from partly read data.

local UNITS = { z = "m", u = "m/s", sigma = "m/s" }
local COLUMNS = { "z", "u", "sigma" }

local function finite(x) return x == x and x ~= math.huge and x ~= -math.huge end

-- data = {z =, u =, sigma =}: lists of numbers of one length.
local function from_table(data)
  for k in pairs(data) do
    if UNITS[k] == nil then
      return nil, format("data: unknown field '%s' (fields: z [m], u [m/s], sigma [m/s])",
                         tostring(k))
    end
  end
  local n
  for _, key in ipairs(COLUMNS) do
    local list = data[key]
    if list == nil then
      if key ~= "sigma" then
        return nil, format("data.%s is missing (a list of %s in %s)", key,
                           key == "z" and "heights" or "velocities", UNITS[key])
      end
    else
      if type(list) ~= "table" then
        return nil, format("data.%s must be a list of numbers (%s), got %s", key, UNITS[key], type(list))
      end
      local count = 0
      for _ in pairs(list) do count = count + 1 end
      if count ~= #list then
        return nil, format("data.%s must be a list of numbers (%s), without holes or named keys",
                           key, UNITS[key])
      end
      for i = 1, #list do
        if type(list[i]) ~= "number" then
          return nil, format("data.%s[%d] must be a number (%s), got %s", key, i, UNITS[key],
                             type(list[i]) == "string" and format("'%s'", list[i]) or type(list[i]))
        end
      end
      if n and #list ~= n then
        return nil, format("data.%s has %d entries and data.z has %d; they must pair up", key, #list, n)
      end
      n = n or #list
    end
  end
  if n == 0 then return nil, "data has no points" end
  return { z = data.z, u = data.u, sigma = data.sigma }
end

-- data = "profile.csv": a header naming z, u and optionally sigma (units
-- in brackets, "z [m]", as Profile:write_csv writes them), # comments.
local function from_csv(path, height)
  local rows, info = csv.read(path)
  if not rows then return nil, info end
  local column = {}
  for _, name in ipairs(info.columns) do
    local key, unit = name:match("^(.-)%s*%[(.*)%]$")
    key = key or name
    if UNITS[key] == nil then
      return nil, format("%s: unknown column '%s' (columns: z [m], u [m/s], sigma [m/s])", path, name)
    elseif unit and unit ~= UNITS[key] then
      return nil, format("%s: column '%s' is in %s; %s must be in %s", path, name, unit, key, UNITS[key])
    elseif column[key] then
      return nil, format("%s: columns '%s' and '%s' are both %s", path, column[key], name, key)
    end
    column[key] = name
  end
  if not column.z or not column.u then
    return nil, format("%s: the header must name z and u (and optionally sigma), got %s",
                       path, table.concat(info.columns, ", "))
  end
  local data = { z = {}, u = {}, sigma = column.sigma and {} or nil, file = path }
  for _, row in ipairs(rows) do
    for _, key in ipairs(COLUMNS) do
      local name = column[key]
      if name then
        local x, why = row[name], nil
        if x == nil then
          why = format("%s is empty", key)
        elseif type(x) ~= "number" then
          why = format("%s = '%s' is not a number", key, x)
        elseif not finite(x) then
          why = format("%s = %s is not a finite number", key, x ~= x and "nan" or tostring(x))
        elseif key == "z" and not (x >= 0 and x <= height) then
          why = format("z = %.14g m is outside the flow [0, %.14g] m", x, height)
        elseif key == "sigma" and not (x > 0) then
          why = format("sigma = %.14g m/s must be > 0", x)
        end
        if why then return nil, format("%s:%d: %s", path, row.line, why) end
        local list = data[key]
        list[#list + 1] = x
      end
    end
  end
  if #data.z == 0 then return nil, path .. ": no data rows" end
  return data
end

---------------------------------------------------------------------------
-- The fitted problem: the Lua objects with the fitted values, so that the
-- fitted profile is an ordinary ava.solve result (to plot, to compare).

local LAW = { friction = true, production_decay = true, viscosity = true, cohesion = true }

local function fitted_problem(opts, values)
  local slope, rheology, rke, slip = opts.slope, opts.rheology, opts.rke, opts.slip
  local law, level = {}, {}
  for name, v in pairs(values) do
    if name == "angle" then
      slope = slope:with{ angle = v }
    elseif name == "slip" then
      slip = v
    elseif name == "rke_level" then
      level[rke.base ~= nil and "base" or "mean"] = v   -- as the engine chose
    elseif name == "rke_depth" then
      level.depth = v
    elseif LAW[name] then
      law[name] = v          -- the rheology's own option names
    else
      error(format("ava.fit: no rule to rebuild the problem with %s", name), 0)
    end
  end
  if next(law) then rheology = rheology:with(law) end
  if next(level) then rke = rke:with(level) end
  return { slope = slope, rheology = rheology, rke = rke, slip = slip,
           policy = opts.policy, tolerance = opts.tolerance }
end

local Fit = { __name = "avashear.Fit" }
Fit.__index = Fit

local function finish(raw, opts, data)
  raw.data.file = data.file
  local ok, problem = pcall(fitted_problem, opts, raw.values)
  if ok then
    raw.problem = problem
    local p, why = ava.solve(problem)
    raw.profile, raw.profile_error = p, why
  else
    raw.profile_error = tostring(problem)
  end
  return setmetatable(raw, Fit)
end

---------------------------------------------------------------------------
-- ava.fit

function M.fit(opts)
  core._check("fit", opts)      -- errors point at the caller's line
  local data, why
  if type(opts.data) == "string" then
    data, why = from_csv(opts.data, opts.slope.height)
  elseif type(opts.data) == "table" then
    data, why = from_table(opts.data)
  else
    why = format("data must be a table {z =, u =, sigma =} or a CSV file path, got %s", type(opts.data))
  end
  if not data then error("ava.fit: " .. why, 2) end
  local t = {}
  for k, v in pairs(opts) do t[k] = v end
  t.data = { z = data.z, u = data.u, sigma = data.sigma }
  local ok, raw, msg, last = pcall(core.fit, t)
  if not ok then
    -- The binding's own errors are placed at the caller's line (called
    -- through pcall they have no position); anything else ("interrupted",
    -- an error object) passes unchanged.
    local own = type(raw) == "string" and (raw:match("^ava%.fit: .*")
                                           or raw:match("^[^\n]-:%d+: (ava%.fit: .*)"))
    error(own or raw, own and 2 or 0)
  end
  if not raw then
    return nil, msg, last and finish(last, opts, data)
  end
  return finish(raw, opts, data)
end

---------------------------------------------------------------------------
-- Printing: the parameters as a small table, then R^2 and the warning.

function Fit.__tostring(f)
  local rows = { { "parameter", "value", "error", "unit" } }
  for i, name in ipairs(f.free) do
    local unit = f.units[name] ~= "" and f.units[name] or "-"
    if name == "rke_level" and f.problem then
      name = name .. (f.problem.rke.base ~= nil and " (R0)" or " (R_m)")
    end
    rows[i + 1] = { name, format("%.8g", f.values[f.free[i]]),
                    format("%.3g", f.errors[f.free[i]]), unit }
  end
  local width = {}
  for _, row in ipairs(rows) do
    for j, cell in ipairs(row) do width[j] = math.max(width[j] or 0, #cell) end
  end
  local lines = { format("fit of %d parameter%s to %d points (%s): %s", #f.free,
                         #f.free == 1 and "" or "s", f.points,
                         f.weighted and "sigma given" or "errors scaled by the scatter",
                         f.message) }
  for _, row in ipairs(rows) do
    lines[#lines + 1] = format("  %-" .. width[1] .. "s  %" .. width[2] .. "s  %"
                               .. width[3] .. "s  %s", table.unpack(row))
  end
  lines[#lines + 1] = format("  R^2 = %.6f (unweighted coefficient of determination), "
                             .. "reduced chi^2 = %.4g", f.goodness_of_fit, f.reduced_chi2)
  if f.warning then lines[#lines + 1] = "  warning: " .. f.warning end
  return table.concat(lines, "\n")
end

return M
