-- Spec of avashear.plot (pure Lua, against stand-in profiles): the script
-- and data kept beside the picture, the format from the suffix, text plots,
-- a missing gnuplot, and atomic writes.
--
--   lua5.4 spec_plot.lua REPO_ROOT WORK_DIR

local root, work = assert(arg[1], "repository root"), assert(arg[2], "work dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root)
local plot = require "avashear.plot"

local dir = check.fresh_dir(work, "spec_plot")
local slow = check.mock_profile(2, 1.0)
local fast = check.mock_profile(10, 2.0, 500)
local terminals = plot.terminals()
local have_gnuplot = terminals ~= nil
if not have_gnuplot then
  print("note: gnuplot not found; rendering checks are skipped")
end

check.it("PNG: picture, NAME.gp and NAME.dat side by side, no temp files",
         function()
  local r = assert(plot{ slow, fast, labels = { "slow", "fast" },
                         file = dir .. "/u.png" })
  check.equal(r.script, dir .. "/u.gp", "script path")
  check.equal(r.data, dir .. "/u.dat", "data path")
  check.truthy(check.file_exists(r.script), "script written")
  check.truthy(check.file_exists(r.data), "data written")
  if have_gnuplot then
    check.equal(r.rendered, true, "rendered")
    check.picture(dir .. "/u.png", "png")
    check.match(r.terminal, "png", "a PNG terminal")
  end
  check.match(tostring(r), "u%.png", "tostring")
  check.no_temp_files(dir)
end)

check.it("the script: labelled axes with units, one curve per profile",
         function()
  local text = check.read_file(dir .. "/u.gp")
  check.match(text, "set xlabel 'u %[m/s%]'", "x label")
  check.match(text, "set ylabel 'z %[m%]'", "y label")
  check.match(text, "index 0 using 3:1 with lines lw 2 title 'slow'", "curve 1")
  check.match(text, "index 1 using 3:1 with lines lw 2 title 'fast'", "curve 2")
  check.match(text, "outfile = 'u%.png'", "picture name, relative")
  check.match(text, "cd .* && gnuplot u%.gp", "how to draw it again")
end)

check.it("the data: one block per profile, every column", function()
  local text = check.read_file(dir .. "/u.dat")
  local blocks = select(2, text:gsub("\n# profile %d+:", ""))
            + (text:find("^# profile") and 1 or 0)
  check.equal(blocks, 2, "blocks")
  check.match(text, "columns: 1 z %[m%], 2 z/h %[%-%], 3 u %[m/s%]", "header")
  check.match(text, "\n\n\n# profile 2: fast", "blocks split for index")
  local first = text:match("# profile 1:[^\n]*\n([^\n]+)")
  local fields = {}
  for f in first:gmatch("%S+") do fields[#fields + 1] = f end
  check.equal(#fields, 12, "columns in a row")
end)

if have_gnuplot then
  check.it("the kept script draws the picture again on its own", function()
    os.remove(dir .. "/u.png")
    local ok = os.execute("cd '" .. dir .. "' && gnuplot u.gp 2>/dev/null")
    check.truthy(ok, "gnuplot u.gp succeeds")
    check.picture(dir .. "/u.png", "png")
  end)

  check.it("SVG and PDF by suffix", function()
    local svg = assert(plot{ slow, file = dir .. "/u.svg" })
    check.equal(svg.terminal, "svg", "terminal")
    check.picture(dir .. "/u.svg", "svg")
    if terminals.pdfcairo then
      local pdf = assert(plot{ slow, file = dir .. "/u.pdf" })
      check.equal(pdf.terminal, "pdfcairo", "terminal")
      check.picture(dir .. "/u.pdf", "pdf")
    end
    check.no_temp_files(dir)
  end)

  check.it("without a file: a text plot, printed and returned", function()
    local r = assert(plot{ slow, fast, labels = { "slow", "fast" },
                           quiet = true, size = { 70, 20 } })
    check.equal(r.terminal, "dumb", "terminal")
    check.equal(r.file, nil, "no file")
    check.match(r.text, "u %[m/s%]", "x label in the picture")
    check.match(r.text, "slow", "key")
    check.match(tostring(r), "drawn as text", "tostring")
  end)

  check.it("quantities side by side, normalised", function()
    local r = assert(plot{ slow, fast, quantities = { "u", "rke", "shear_rate" },
                           normalise = true, file = dir .. "/all.png" })
    local text = check.read_file(r.script)
    check.match(text, "set multiplot layout 1,3", "three panels")
    check.match(text, "set ylabel 'z / h %[%-%]'", "z/h")
    check.match(text, "using 7:2", "u/U_m")
    check.match(text, "using 9:2", "R/R_m")
    check.match(text, "using 10:2", "gdot h/U_m")
    check.picture(dir .. "/all.png", "png")
  end)

  check.it("normalise = 'surface' plots u/u(h)", function()
    local r = assert(plot{ slow, normalise = "surface", file = dir .. "/s.png" })
    check.match(check.read_file(r.script), "using 8:2", "u/u(h) column")
    check.match(check.read_file(r.script), "u / u%(h%)", "label")
  end)

  check.it("labels with quotes survive the script", function()
    local r = assert(plot{ slow, labels = { "O'Brien \"x\"" },
                           file = dir .. "/q.png" })
    check.equal(r.rendered, true, "rendered")
    check.match(check.read_file(r.script), "title 'O''Brien \"x\"'", "escaped")
  end)

  check.it("many curves: the key moves beside the panels", function()
    local many, labels = {}, {}
    for i = 1, 9 do many[i], labels[i] = check.mock_profile(i, 1), "p" .. i end
    local r = assert(plot{ labels = labels, file = dir .. "/many.png",
                           table.unpack(many) })
    local text = check.read_file(r.script)
    check.match(text, "set key at screen", "key outside")
    check.match(text, "dashtype 2 title 'p9'", "ninth curve dashed")
    check.picture(dir .. "/many.png", "png")
  end)
end

check.it("without gnuplot: script and data written, and how to render",
         function()
  local sub = check.fresh_dir(dir, "nognuplot")
  local r = assert(plot{ slow, file = sub .. "/u.png", quiet = true,
                         gnuplot = sub .. "/no-such-gnuplot" })
  check.equal(r.rendered, false, "not rendered")
  check.truthy(check.file_exists(sub .. "/u.gp"), "script")
  check.truthy(check.file_exists(sub .. "/u.dat"), "data")
  check.truthy(not check.file_exists(sub .. "/u.png"), "no picture")
  check.match(r.message, "gnuplot not found", "says why")
  check.match(r.message, "cd .*nognuplot && gnuplot u%.gp", "says how")
  check.match(tostring(r), "not drawn", "tostring")
  check.no_temp_files(sub)
  local text = assert(plot{ slow, quiet = true,
                            gnuplot = sub .. "/no-such-gnuplot" })
  check.equal(text.rendered, false, "text plot not drawn either")
end)

check.it("misuse names the problem", function()
  check.match(check.error_of(plot, { slow, file = dir .. "/x.jpg" }),
              "cannot tell the picture format from")
  check.match(check.error_of(plot, { slow, quantity = "speed" }),
              "unknown quantity 'speed'")
  check.match(check.error_of(plot, { slow, colour = "red" }),
              "unknown option 'colour'")
  check.match(check.error_of(plot, { slow, labels = { "a", "b" } }),
              "labels must be a list of 1 names")
  check.match(check.error_of(plot, { 42 }), "entry 1 is a number without z")
  check.match(check.error_of(plot, {}), "no profiles")
  check.match(check.error_of(plot, { slow, normalise = "max" }),
              "normalise must be")
end)

check.it("a sweep row can be plotted (its .profile)", function()
  local r = assert(plot{ { profile = slow, friction = 1 }, quiet = true,
                         file = dir .. "/row.png" })
  check.truthy(check.file_exists(r.data), "data written")
end)

check.no_temp_files(dir)
os.exit(check.finish())
