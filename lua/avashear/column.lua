-- avashear.column: ava.column, the time-dependent column, and the run's
-- methods written in Lua (summary, write_csv).
--
--   local run = ava.column{ slope = s, rheology = r, alpha = 0.5, beta = 0.4,
--                           duration = 60, output_every = 1,
--                           initial = { u = p, rke = ava.rke.exponential{...} } }
--   run.time, run.mean_rke, run:snapshot(-1), run:at_time(10), run:summary()
--
-- The engine and the run object are C (src/lua/l_column.c); the options
-- and units are in avashear/options.lua (help "column", help "Column").
--
-- Ctrl-C.  The host program stops a long run through the interrupt flag
-- it hands the binding: the engine ends the run and keeps every sample
-- (run.status == "interrupted").  The host also arms a hook that raises
-- "interrupted!" at the next Lua instruction, which would drop the run on
-- its way back to the caller.  So the C function is called inside a small
-- protected Lua function and stores its results in a holder table first:
-- the hook then fires inside the protection, and an interrupted run is
-- returned.  Any other error, and an interrupt that came too late to stop
-- the engine (the run had finished), is raised as it was.

local core = require "avashear.core"
local options = require "avashear.options"
local csv = require "avashear.csv"

local format = string.format

local M = {}

local function call(opts, holder)
  core.column(opts, holder)
  -- the host's hook, if armed, fires here, inside the pcall
end

-- The C function's errors carry the position of its caller, call() above;
-- they are raised again at the position of ava.column's caller, as every
-- other function of the binding reports them.
local here = debug and debug.getinfo and debug.getinfo(call, "S").short_src .. ":"

function M.column(opts)
  core._check("column", opts)          -- errors point at the caller
  local holder = {}
  local ok, err = pcall(call, opts, holder)
  local run = holder[1]
  if not ok and not (core.type(run) == "column" and run.status == "interrupted") then
    if type(err) == "string" and (here and err:sub(1, #here) == here
                                  or not here and err:match("^[^\n]-column%.lua:%d+: ")) then
      error((err:gsub("^[^\n]-:%d+: ", "", 1)), 2)
    end
    error(err, 0)
  end
  return table.unpack(holder, 1, holder.n)
end

---------------------------------------------------------------------------
-- Methods.

local Column = core.methods.Column

local function kind_of(v)
  local t = core.type(v)
  return t and "an avashear " .. t or type(v)
end

local function number_text(x)
  if x ~= x then return "nan" end
  if x == math.huge then return "inf" end
  if x == -math.huge then return "-inf" end
  return format("%.17g", x)
end

-- run:write_csv(path): the time series, one row per sample, units in the
-- header, written to a temporary file and renamed into place.
function Column:write_csv(path)
  if type(path) ~= "string" or path == "" then
    error(("Column:write_csv: path must be a non-empty string, got %s"):format(kind_of(path)), 2)
  end
  local cols, header, data = options.Column.arrays, {}, {}
  for i, c in ipairs(cols) do
    header[i] = c.unit ~= "" and ("%s [%s]"):format(c.name, c.unit) or c.name
    data[i] = self[c.name]
  end
  local problem = self.problem
  local lines = {
    ("# avashear column run: status %s, %d samples, %d cells, h = %s m"):format(
      self.status, self.samples, self.cells, number_text(self.height)),
    ("# alpha = %s, beta = %s 1/s, diffusivity = %s m^2/s; energies per unit area, "
     .. "works and inflows integrated since t = 0"):format(
      number_text(problem.alpha), number_text(problem.beta),
      number_text(problem.diffusivity or 0)),
    table.concat(header, ","),
  }
  for r = 1, self.samples do
    local row = {}
    for i = 1, #cols do row[i] = number_text(data[i][r]) end
    lines[#lines + 1] = table.concat(row, ",")
  end
  lines[#lines + 1] = ""
  local ok, err = csv.write_text(path, table.concat(lines, "\n"))
  if not ok then return nil, "Column:write_csv: " .. tostring(err) end
  return true
end

-- The largest magnitude of the energy terms of sample k [J/m^2]: the
-- scale against which the residual of eq. 19 is judged.
local function turnover(self, k)
  local scale = 0
  for _, name in ipairs { "kinetic", "random", "heat", "gravity_work", "basal_work" } do
    scale = math.max(scale, math.abs(self[name][k]), math.abs(self[name][1]))
  end
  return scale
end

-- run:summary(): what the run did, with units, one item per line.
function Column:summary()
  local n = self.samples
  local lines = {}
  local function add(name, value, unit, doc)
    lines[#lines + 1] = { name, value, unit or "", doc or "" }
  end
  add("status", self.status, "", "done, interrupted (Ctrl-C) or failed")
  add("samples", tostring(n), "", format("from t = 0 to %.6g s of %.6g s", self.end_time, self.duration))
  add("cells", tostring(self.cells), "", format("h = %.6g m", self.height))
  add("steps", tostring(self.steps), "", format("%d rejected, %d Newton iterations",
                                                  self.rejected, self.newton_iterations))
  add("stopped_at", self.stopped_at and format("%.10g", self.stopped_at) or "-", "s",
      "time from which the layer is at rest (- if it is not)")
  if n > 0 then
    local function series(name, unit, doc, fmt)
      local s = self[name]
      add(name, format((fmt or "%.6g") .. " -> " .. (fmt or "%.6g"), s[1], s[n]), unit, doc)
    end
    series("mean_velocity", "m/s", "U_m, first -> last sample")
    series("surface_velocity", "m/s", "u(h)")
    series("basal_velocity", "m/s", "u(0)")
    series("mean_rke", "J/m^3", "R_m")
    series("penetration_depth", "m", "z0 from R_m/R(0) (eq. 51)")
    series("plug_thickness", "m", "rigid layer below the surface")
    series("kinetic", "J/m^2", "K = int rho u^2/2 dz")
    series("random", "J/m^2", "int R dz")
    series("heat", "J/m^2", "int Phi dz")
    add("gravity_work", format("%.6g", self.gravity_work[n]), "J/m^2", "work of gravity since t = 0")
    add("basal_work", format("%.6g", self.basal_work[n]), "J/m^2", "work against the base")
    add("rke_top_outflow", format("%.6g", self.rke_top_outflow[n]), "J/m^2",
        "R that left through z = h")
    local worst = 0
    for k = 1, n do worst = math.max(worst, math.abs(self.residual[k])) end
    local scale = turnover(self, n)
    add("residual", format("%.3g", worst), "J/m^2",
        format("largest |eq. 19 residual|; %.3g of the energy turnover", scale > 0 and worst / scale or 0))
  end
  local width = { 0, 0, 0 }
  for _, l in ipairs(lines) do
    for i = 1, 3 do width[i] = math.max(width[i], #l[i]) end
  end
  local out = {}
  for i, l in ipairs(lines) do
    out[i] = (("%-" .. width[1] .. "s  %-" .. width[2] .. "s  %-" .. width[3] .. "s  %s"):format(
      l[1], l[2], l[3], l[4] ~= "" and "(" .. l[4] .. ")" or "")):gsub("%s+$", "")
  end
  return table.concat(out, "\n")
end

return M
