-- avashear.plot: velocity, random-energy and shear-rate profiles through
-- gnuplot.
--
--   ava.plot{ p1, p2, labels = { "front", "tail" } }            -- terminal
--   ava.plot{ p1, p2, labels = {...}, quantity = "rke", file = "out/R.png" }
--   ava.plot{ p1, quantities = { "u", "rke", "shear_rate" },
--             normalise = true, file = "out/profiles.svg" }
--
-- The height z is the vertical axis, as in the paper's figures.  Options:
--   labels      one legend entry per profile (default "1", "2", ...)
--   quantity    "u" (default) | "rke" | "shear_rate" | "stress"
--   quantities  a list of those, drawn side by side
--   normalise   false (default); true or "mean": z/h against u/U_m, R/R_m,
--               shear rate h/U_m, S/S(0); "surface": u/u(h) (and shear
--               rate h/u(h)) instead
--   file        where the picture goes; the suffix picks the format: .png,
--               .svg, .pdf, .eps or .txt (text).  Without a file the plot is
--               drawn as text (gnuplot's dumb terminal) and printed.
--   title       a title over the plot
--   size        { width, height } in the terminal's unit (pixels for PNG and
--               SVG, inches for PDF and EPS, characters for text)
--   gnuplot     the gnuplot program (default "gnuplot")
--   quiet       true: print nothing (not even a terminal plot)
--
-- With a file NAME.EXT, the gnuplot script NAME.gp and its data NAME.dat are
-- kept beside the picture so that it can be restyled and drawn again with
-- `cd FOLDER && gnuplot NAME.gp`.  Without gnuplot they are still written,
-- and the result says how to render them.  Every file is written to a temp
-- file in the same folder and renamed into place.
--
-- Returns a Plot: { file =, script =, data =, terminal =, rendered =,
-- text = (the picture, for the text terminal), message = }, printable.

local plot = {}

local csv = require "avashear.csv"
local compare = require "avashear.compare"
local field = compare.field

local concat, sort = table.concat, table.sort
local format = string.format
local ipairs, pairs, type, tostring, tonumber = ipairs, pairs, type, tostring,
                                                 tonumber
local io_open, io_popen, os_remove, os_rename = io.open, io.popen, os.remove,
                                                 os.rename

---------------------------------------------------------------------------
-- Quantities.  `column` is the one in the data file; the data file holds
-- every quantity, raw and normalised, so a restyled script can switch
-- between them without rerunning anything.

local data_columns = {
  "z [m]", "z/h [-]", "u [m/s]", "shear_rate [1/s]", "R [J/m^3]", "S [Pa]",
  "u/U_m [-]", "u/u(h) [-]", "R/R_m [-]", "shear_rate*h/U_m [-]",
  "shear_rate*h/u(h) [-]", "S/S(0) [-]",
}

local quantities = {
  u = { column = 3, label = "u [m/s]", key = "top left",
        mean = { column = 7, label = "u / U_m [-]" },
        surface = { column = 8, label = "u / u(h) [-]" } },
  shear_rate = { column = 4, label = "shear rate [1/s]", key = "top right",
        mean = { column = 10, label = "shear rate h / U_m [-]" },
        surface = { column = 11, label = "shear rate h / u(h) [-]" } },
  rke = { column = 5, label = "R [J/m^3]", key = "top right",
        mean = { column = 9, label = "R / R_m [-]" },
        surface = { column = 9, label = "R / R_m [-]" } },
  stress = { column = 6, label = "S [Pa]", key = "top right",
        mean = { column = 12, label = "S / S(0) [-]" },
        surface = { column = 12, label = "S / S(0) [-]" } },
}

-- Terminals per file suffix, best first; the first one gnuplot has wins.
local terminals_for = {
  png = { "pngcairo", "png" },
  svg = { "svg" },
  pdf = { "pdfcairo" },
  eps = { "epscairo", "postscript" },
  txt = { "dumb" },
}

local terminal_setup = {
  pngcairo = function(w, h) return format("pngcairo size %d,%d", w, h) end,
  png = function(w, h) return format("png size %d,%d", w, h) end,
  svg = function(w, h) return format("svg size %d,%d dynamic", w, h) end,
  pdfcairo = function(w, h) return format("pdfcairo size %gin,%gin", w, h) end,
  epscairo = function(w, h) return format("epscairo size %gin,%gin", w, h) end,
  postscript = function(w, h)
    return format("postscript eps color size %gin,%gin", w, h)
  end,
  dumb = function(w, h) return format("dumb size %d,%d", w, h) end,
}

-- With many curves the key goes into a strip right of the panels (see
-- script_text); its width, in panel widths (a panel is about 600 pixels,
-- a character about 9), fits the longest label.
local function key_units(labels)
  if #labels <= 4 then return 0 end
  local longest = 0
  for _, label in ipairs(labels) do longest = math.max(longest, #label) end
  return math.max(1 / 3, (9 * longest + 70) / 600)
end

local function default_size(terminal, panels, key)
  if terminal == "dumb" then
    local width = tonumber(os.getenv("COLUMNS") or "") or 79
    return { math.max(40, width - 1), panels > 1 and 30 or 24 }
  elseif terminal == "pdfcairo" or terminal == "epscairo"
         or terminal == "postscript" then
    return { 5 * (panels + key), 4 }
  end
  return { math.floor(600 * (panels + key)), 480 }
end

---------------------------------------------------------------------------
-- Small helpers.

local function fail(msg, ...)
  error("ava.plot: " .. format(msg, ...), 3)
end

local function sh_quote(text)
  return "'" .. text:gsub("'", "'\\''") .. "'"
end

local function gp_quote(text)           -- gnuplot single-quoted string
  return "'" .. tostring(text):gsub("'", "''") .. "'"
end

local function split_path(path)
  local dir, base = path:match("^(.*)/([^/]*)$")
  if not dir then return ".", path end
  if dir == "" then dir = "/" end
  return dir, base
end

local function ratio(a, b)
  if type(a) ~= "number" or type(b) ~= "number" or b == 0 then return 0 / 0 end
  return a / b
end

local function number_text(x)
  if x ~= x then return "NaN" end
  return format("%.10g", x)
end

-- Runs a shell command; returns ok and its output (stdout and stderr).
local function run(command)
  local pipe = io_popen(command .. " 2>&1", "r")
  if not pipe then return false, "cannot start a shell" end
  local output = pipe:read("a")
  local ok, _, code = pipe:close()
  return ok == true and code == 0, output, code
end

-- The terminals gnuplot offers, as a set, or nil and why not (cached per
-- program, so a sweep of plots asks gnuplot once).
local terminal_cache = {}
function plot.terminals(gnuplot)
  gnuplot = gnuplot or "gnuplot"
  local cached = terminal_cache[gnuplot]
  if cached then return cached end
  local ok, output = run(sh_quote(gnuplot)
                         .. " -e 'print GPVAL_TERMINALS' </dev/null")
  if not ok then
    return nil, format("gnuplot not found or not working (%s): %s", gnuplot,
                       (output:gsub("%s+$", "")))
  end
  local set = {}
  for name in output:gmatch("%S+") do set[name] = true end
  if not set.dumb then
    return nil, format("%s did not list its terminals: %s", gnuplot, output)
  end
  terminal_cache[gnuplot] = set
  return set
end

---------------------------------------------------------------------------
-- Data and script.

-- One block per profile; blocks are separated by two blank lines, which is
-- what gnuplot's `index` counts.
local function data_text(profiles, labels)
  local out = {
    "# avashear profiles: one block per profile (gnuplot index 0, 1, ...)",
    "# columns: " .. (function()
      local parts = {}
      for i, name in ipairs(data_columns) do parts[i] = i .. " " .. name end
      return concat(parts, ", ")
    end)(),
  }
  for i, p in ipairs(profiles) do
    local z, u = p.z, p.u
    local gdot, rke, stress = p.shear_rate, p.rke, p.stress
    local height = z[#z]
    local mean_u = field(p.source, "mean_velocity")
    local surface_u = field(p.source, "surface_velocity") or u[#u]
    local mean_rke = field(p.source, "mean_rke")
    local basal_stress = stress and stress[1]
    if i > 1 then out[#out + 1] = "\n" end
    out[#out + 1] = format("# profile %d: %s (h = %s m, U_m = %s m/s)", i,
                           labels[i], number_text(height),
                           number_text(mean_u or 0 / 0))
    for k = 1, #z do
      local g = gdot and gdot[k] or 0 / 0
      local r = rke and rke[k] or 0 / 0
      local s = stress and stress[k] or 0 / 0
      out[#out + 1] = concat({
        number_text(z[k]), number_text(ratio(z[k], height)),
        number_text(u[k]), number_text(g), number_text(r), number_text(s),
        number_text(ratio(u[k], mean_u)), number_text(ratio(u[k], surface_u)),
        number_text(ratio(r, mean_rke)),
        number_text(ratio(g * height, mean_u)),
        number_text(ratio(g * height, surface_u)),
        number_text(ratio(s, basal_stress)),
      }, " ")
    end
  end
  out[#out + 1] = ""
  return concat(out, "\n")
end

local function script_text(spec)
  local out = {
    "# avashear plot" .. (spec.title and (": " .. spec.title) or ""),
    "# Draw again (paths are relative to this folder):",
    "#   cd " .. spec.dir .. " && gnuplot " .. spec.script_name,
    "# Data: " .. spec.data_name .. ", one block per profile (index 0, 1, ...);",
    "# its header lists the columns (raw and normalised quantities).",
    "if (!exists('outfile')) outfile = " .. gp_quote(spec.picture_name),
    "set terminal " .. spec.terminal_line,
    "set output outfile",
    "set termoption noenhanced",   -- labels are plain text: '_' stays '_'
    "set encoding utf8",
  }
  local function add(line) out[#out + 1] = line end
  if spec.terminal ~= "dumb" then
    add("set grid")
  end
  local panels = #spec.quantities
  -- Many curves: one key, in a strip right of the panels, hiding no curve.
  -- The panels then get explicit margins (screen fractions) so that they
  -- keep equal widths.
  local key_outside = spec.key_units > 0
  local units = panels + spec.key_units
  local margins = format("%.4f,%.4f,%.4f,%.4f", 0.15 / units,
                         (panels - 0.03) / units, 0.13,
                         spec.title and 0.9 or 0.95)
  if panels > 1 then
    add(format("set multiplot layout 1,%d%s%s", panels,
               spec.title and (" title " .. gp_quote(spec.title)) or "",
               key_outside and (" margins " .. margins .. " spacing "
                                .. format("%.4f", 0.17 / units)) or ""))
  else
    if spec.title then add("set title " .. gp_quote(spec.title)) end
    if key_outside then
      local l, r, b, t = margins:match("([^,]+),([^,]+),([^,]+),([^,]+)")
      add(format("set lmargin at screen %s; set rmargin at screen %s", l, r))
      add(format("set bmargin at screen %s; set tmargin at screen %s", b, t))
    end
  end
  local key_at = format("set key at screen %.4f,%.4f right top", 0.995,
                        spec.title and 0.9 or 0.95)
  add("set ylabel " .. gp_quote(spec.normalise and "z / h [-]" or "z [m]"))
  add(spec.normalise and "set yrange [0:1]" or "set yrange [0:*]")
  local z_column = spec.normalise and 2 or 1
  for k, name in ipairs(spec.quantities) do
    local q = quantities[name]
    local shown = spec.normalise and q[spec.normalise] or q
    add("set xlabel " .. gp_quote(shown.label))
    if not key_outside then
      add("set key " .. q.key)
    elseif k == panels then
      add(key_at)
    else
      add("unset key")
    end
    local parts = {}
    for i, label in ipairs(spec.labels) do
      -- Past the eight default colours, the colours repeat dashed.
      local dash = spec.terminal ~= "dumb" and i > 8
                   and format(" dashtype %d", (i - 1) // 8 + 1) or ""
      parts[#parts + 1] = format("%s index %d using %d:%d with lines lw 2%s "
                                 .. "title %s",
                                 i == 1 and gp_quote(spec.data_name) or "''",
                                 i - 1, shown.column, z_column, dash,
                                 gp_quote(label))
    end
    add("plot " .. concat(parts, ", \\\n     "))
  end
  if panels > 1 then add("unset multiplot") end
  add("")
  return concat(out, "\n")
end

---------------------------------------------------------------------------
-- The Plot object.

local Plot = {}
Plot.__index = Plot
Plot.__name = "avashear.Plot"

function Plot.__tostring(self)
  if self.rendered and self.file then
    return format("plot %s (%s; script %s, data %s)", self.file, self.terminal,
                  self.script, self.data)
  elseif self.rendered then
    return format("plot drawn as text (%s)", self.terminal)
  end
  return "plot not drawn: " .. (self.message or "?")
end

---------------------------------------------------------------------------
-- ava.plot{ ... }

local options = { labels = true, quantity = true, quantities = true,
                  normalise = true, file = true, title = true, size = true,
                  gnuplot = true, quiet = true }

local function read_profile(p, i)
  -- A sweep row carries its profile in .profile.
  if type(p) == "table" and p.profile ~= nil and field(p, "z") == nil then
    p = p.profile
  end
  -- A snapshot of ava.column keeps u at the nodes, the rest at the centres.
  if type(p) == "table" and p.z_centres ~= nil then
    p = plot.snapshot_profile(p, i)
  end
  local z, u = field(p, "z"), field(p, "u")
  if type(z) ~= "table" or type(u) ~= "table" then
    fail("entry %d is a %s without z and u arrays, not a profile", i, type(p))
  end
  if #z < 2 or #u ~= #z then
    fail("entry %d: z has %d points and u %d; need two or more, equal", i,
         #z, #u)
  end
  -- Read every array once: a binding may build a fresh table per access.
  return { source = p, z = z, u = u, shear_rate = field(p, "shear_rate"),
           rke = field(p, "rke"), stress = field(p, "stress") }
end

local function check_options(opts)
  if type(opts) ~= "table" then
    error("ava.plot: expected a table { p1, p2, ..., file = ... }, got "
          .. type(opts), 3)
  end
  for key in pairs(opts) do
    if type(key) ~= "number" and not options[key] then
      local names = {}
      for name in pairs(options) do names[#names + 1] = name end
      sort(names)
      fail("unknown option '%s' (allowed: %s)", tostring(key),
           concat(names, ", "))
    end
  end
end

function plot.new(opts)
  check_options(opts)
  local profiles = {}
  for i, p in ipairs(opts) do profiles[i] = read_profile(p, i) end
  if #profiles == 0 then fail("no profiles given") end

  local labels = {}
  if opts.labels ~= nil then
    if type(opts.labels) ~= "table" or #opts.labels ~= #profiles then
      fail("labels must be a list of %d names", #profiles)
    end
  end
  for i = 1, #profiles do
    labels[i] = tostring((opts.labels or {})[i] or i)
  end

  local list = opts.quantities or { opts.quantity or "u" }
  if opts.quantities and opts.quantity then
    fail("give either quantity or quantities, not both")
  end
  if type(list) ~= "table" or #list == 0 then
    fail("quantities must be a non-empty list")
  end
  for _, name in ipairs(list) do
    if not quantities[name] then
      fail("unknown quantity '%s' (one of: u, rke, shear_rate, stress)",
           tostring(name))
    end
  end

  local normalise = opts.normalise
  if normalise == true then normalise = "mean" end
  if normalise == false then normalise = nil end
  if normalise ~= nil and normalise ~= "mean" and normalise ~= "surface" then
    fail("normalise must be true, false, 'mean' or 'surface', got %s",
         tostring(normalise))
  end

  -- Where the files go.
  local file, suffix = opts.file, "txt"
  if file ~= nil then
    if type(file) ~= "string" or file == "" then
      fail("file must be a file name such as 'out/u.png'")
    end
    suffix = file:match("%.([%w]+)$")
    suffix = suffix and suffix:lower()
    if not terminals_for[suffix] then
      fail("cannot tell the picture format from '%s' (use .png, .svg, .pdf, "
           .. ".eps or .txt)", file)
    end
  end
  local dir, picture_name, stem, temp_base
  if file then
    dir, picture_name = split_path(file)
    stem = picture_name:gsub("%.[%w]+$", "")
  else
    -- A terminal plot keeps nothing: its files live in the temp folder.
    temp_base = os.tmpname()
    dir, stem = split_path(temp_base)
    picture_name = stem .. ".txt"
  end
  local script_name, data_name = stem .. ".gp", stem .. ".dat"
  local function inside(name)
    return dir == "." and name or (dir:gsub("/$", "") .. "/" .. name)
  end
  local result = setmetatable({ file = file, script = inside(script_name),
                                data = inside(data_name) }, Plot)

  -- Pick the terminal among those this gnuplot has.
  local available, why = plot.terminals(opts.gnuplot)
  local terminal
  for _, name in ipairs(terminals_for[suffix]) do
    if not available or available[name] then terminal = name; break end
  end
  local fallback_note
  if available and not terminal then
    fallback_note = format("this gnuplot has no terminal for .%s (%s)", suffix,
                           concat(terminals_for[suffix], " or "))
    terminal = terminals_for[suffix][1]
  end
  result.terminal = terminal
  local size = opts.size or default_size(terminal, #list, key_units(labels))
  if type(size) ~= "table" or type(size[1]) ~= "number"
     or type(size[2]) ~= "number" then
    fail("size must be { width, height }")
  end

  local script = script_text{
    title = opts.title, dir = dir, script_name = script_name,
    data_name = data_name, picture_name = picture_name, terminal = terminal,
    terminal_line = terminal_setup[terminal](size[1], size[2]),
    quantities = list, labels = labels, normalise = normalise,
    key_units = terminal == "dumb" and 0 or key_units(labels),
  }
  local function cleanup_temp()
    if temp_base then
      os_remove(result.script); os_remove(result.data)
      os_remove(inside(picture_name)); os_remove(temp_base)
    end
  end
  local ok, err = csv.write_text(result.data, data_text(profiles, labels))
  if ok then ok, err = csv.write_text(result.script, script) end
  if not ok then
    cleanup_temp()
    return nil, "ava.plot: " .. tostring(err)
  end

  local how = format("cd %s && gnuplot %s", dir, script_name)
  if not available or fallback_note then
    result.rendered = false
    result.message = format("%s; the script and data are written: render "
                            .. "with `%s`", fallback_note or why, how)
    if temp_base then
      cleanup_temp()
      result.script, result.data = nil, nil
      result.message = (fallback_note or why)
                       .. "; no terminal plot (give file = 'NAME.png' to keep "
                       .. "the script and data)"
    end
    if not opts.quiet then io.stderr:write("ava.plot: ", result.message, "\n") end
    return result
  end

  -- gnuplot writes into a temp name beside the picture; the rename then
  -- puts a complete picture in place (no half-drawn PNG for a viewer).
  local temp_picture = csv.temp_name(inside(picture_name))
  local _, temp_name = split_path(temp_picture)
  local command = format("cd %s && %s -e %s %s </dev/null", sh_quote(dir),
                         sh_quote(opts.gnuplot or "gnuplot"),
                         sh_quote("outfile=" .. gp_quote(temp_name)),
                         sh_quote(script_name))
  local ran, output = run(command)
  if not ran then
    os_remove(temp_picture)
    cleanup_temp()
    return nil, format("ava.plot: gnuplot failed (%s): %s", how,
                       (output:gsub("%s+$", "")))
  end
  if file then
    local renamed, rerr = os_rename(temp_picture, file)
    if not renamed then
      os_remove(temp_picture)
      return nil, "ava.plot: " .. tostring(rerr)
    end
  else
    local picture = io_open(temp_picture, "rb")
    -- The dumb terminal starts a page with a form feed; a REPL does not
    -- want its screen cleared.
    result.text = (picture and picture:read("a") or ""):gsub("^\f", "")
    if picture then picture:close() end
    os_remove(temp_picture)
    cleanup_temp()
    result.script, result.data = nil, nil
    if not opts.quiet then io.write(result.text) end
  end
  result.rendered = true
  -- gnuplot's warnings (an empty range, a skipped block) are worth seeing.
  if output:match("%S") then result.warnings = output end
  return result
end

---------------------------------------------------------------------------
-- Snapshots of a time-dependent run (ava.column).  A snapshot has u at the
-- M + 1 nodes z and the cell quantities (rke, shear_rate, stress) at the M
-- centres z_centres; ava.plot draws one grid per profile, so a snapshot is
-- put on the nodes and centres interleaved (z_0, c_1, z_1, ..., z_M):
-- every stored value appears as it is; u at a centre is the mean of its two
-- nodes (the scheme's u is linear in a cell); a cell quantity at an inner
-- node is the mean of its two cells and at z = 0 and z = h the linear
-- extrapolation from the two nearest centres (R kept >= 0).

function plot.snapshot_profile(s, i)
  i = i or 1
  local z, u, zc = field(s, "z"), field(s, "u"), field(s, "z_centres")
  if type(z) ~= "table" or type(u) ~= "table" or type(zc) ~= "table" then
    fail("entry %d is not a snapshot (it needs z, u and z_centres)", i)
  end
  local n = #z
  if n < 3 or #u ~= n or #zc ~= n - 1 then
    fail("entry %d: a snapshot has z and u of one length (%d and %d) and "
         .. "z_centres one shorter (%d)", i, n, #u, #zc)
  end
  local out = { z = {}, u = {}, time = s.time, height = z[n],
                mean_velocity = s.mean_velocity,
                surface_velocity = s.surface_velocity or u[n],
                mean_rke = s.mean_rke }
  for k = 1, n do
    out.z[2 * k - 1], out.u[2 * k - 1] = z[k], u[k]
    if k < n then
      out.z[2 * k], out.u[2 * k] = zc[k], 0.5 * (u[k] + u[k + 1])
    end
  end
  for _, name in ipairs { "rke", "shear_rate", "stress" } do
    local c = s[name]
    if type(c) == "table" and #c == n - 1 then
      local m, v = n - 1, {}
      local function ends(a, b, za, zb, zt)   -- line through (za, a), (zb, b) at zt
        return a + (b - a) * (zt - za) / (zb - za)
      end
      for k = 1, m do v[2 * k] = c[k] end
      for k = 2, m do v[2 * k - 1] = 0.5 * (c[k - 1] + c[k]) end
      if m >= 2 then
        v[1] = ends(c[1], c[2], zc[1], zc[2], z[1])
        v[2 * m + 1] = ends(c[m - 1], c[m], zc[m - 1], zc[m], z[n])
      else
        v[1], v[3] = c[1], c[1]
      end
      if name == "rke" then
        v[1], v[2 * m + 1] = math.max(v[1], 0), math.max(v[2 * m + 1], 0)
      end
      out[name] = v
    end
  end
  return out
end

-- ava.plot.sequence{ run, times = { 0, 10, 30 }, ... } or
-- ava.plot.sequence{ snapshot1, snapshot2, ... }: the profiles of a run at
-- several times in one plot, labelled "t = 10 s" (labels = replaces them).
-- With a run and no times, `count` samples (default 6) evenly spread over
-- the run, the first and the last included.  Every other option is
-- ava.plot's (quantity, quantities, normalise, file, title, ...).
function plot.sequence(opts)
  if type(opts) ~= "table" then
    error("ava.plot.sequence: expected a table { run, times = ... } or "
          .. "{ snapshot, ... }, got " .. type(opts), 2)
  end
  local first = opts[1]
  local ok, snapshots = pcall(function() return first.snapshots end)
  local run = ok and type(snapshots) == "function" and first or nil
  local shots = {}
  if run then
    if #opts > 1 then
      error("ava.plot.sequence: give one run, or a list of snapshots", 2)
    end
    if opts.times ~= nil then
      if type(opts.times) ~= "table" or #opts.times == 0 then
        error("ava.plot.sequence: times must be a non-empty list of times [s]", 2)
      end
      for k, t in ipairs(opts.times) do
        local got, shot = pcall(run.at_time, run, t)
        if not got then
          error("ava.plot.sequence: times[" .. k .. "]: "
                .. tostring(shot):gsub("^[^\n]-:%d+: ", ""), 2)
        end
        shots[k] = shot
      end
    else
      local n, count = run.samples, opts.count or 6
      if math.type(count) ~= "integer" or count < 1 then
        error("ava.plot.sequence: count must be a positive integer", 2)
      end
      local last
      for k = 1, math.min(count, n) do
        local index = count == 1 and n
                      or math.floor(1 + (n - 1) * (k - 1) / (count - 1) + 0.5)
        if index ~= last then shots[#shots + 1] = run:snapshot(index) end
        last = index
      end
    end
  else
    if opts.times ~= nil or opts.count ~= nil then
      error("ava.plot.sequence: times and count pick from a run; give the run "
            .. "as the first entry", 2)
    end
    for k, shot in ipairs(opts) do shots[k] = shot end
  end
  if #shots == 0 then error("ava.plot.sequence: no snapshots to draw", 2) end
  local args, labels = {}, {}
  for k, v in pairs(opts) do
    if type(k) ~= "number" and k ~= "times" and k ~= "count" then args[k] = v end
  end
  for k, shot in ipairs(shots) do
    args[k] = plot.snapshot_profile(shot, k)
    labels[k] = format("t = %g s", shot.time or 0 / 0)
  end
  if args.labels == nil then args.labels = labels end
  return plot.new(args)
end

plot.Plot = Plot

return setmetatable(plot, {
  __call = function(_, opts) return plot.new(opts) end,
})
