-- avashear.helpers_doc: what the pure-Lua helpers (compare, sweep, plot,
-- csv, scenario) take and give, in one place: help() shows it in the REPL
-- and tools/gen_lua_api.lua writes it into docs/lua-api.md.  Their option
-- tables are checked by the helpers themselves, not by avashear.options.
-- Each entry: name (as in help "name"), text (Markdown: `code`, one paragraph).

return {
  { name = "compare", text = [[
`ava.compare{ p1, p2, ..., labels = {...}, columns =, extra =, format = "%.5g", title = }`:
an aligned table of the scalar results of profiles, with units in the
header; `print` it, or use `.rows[i].<field>`, `:column(key)`,
`:write_csv(path)`. `ava.compare.format_table{ columns =, rows = }` is the
formatter alone.]] },
  { name = "sweep", text = [[
`ava.sweep{ over = { name = {values...}, ... }, run = function(v) ... end,
order =, keep_profiles = true, on_error = "raise"|"record",
on_interrupt = "raise"|"return", progress = fn }`: runs `run` on every
point of the grid (nested loops over the names sorted alphabetically, or
in `order`; the last varies fastest) and returns rows; `run` may return a
profile (its scalars are copied into the row), a table, a number
(`row.value`) or `nil, message` (`row.error`). On Ctrl-C the finished rows
are kept in `ava.sweep.last`. `ava.sweep.linspace(a, b, n)`.]] },
  { name = "sweep", text = [[
`ava.sweep{ over =, problem = function(v) return { slope =, rheology =,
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
before the first unfinished one are kept, as above.]] },
  { name = "sweep", text = [[
`ava.sweep{ base = { slope =, rheology =, rke =, ... }, over = { friction =
{...}, depth = {...} }, threads = N }`: the fastest form. `base` holds the
options of `ava.solve`; each name of `over` is a numeric option of one of
its parts (slope: angle, height, density, gravity; the law's and the R
assumption's own options; solve: slip, points, tolerance), written
`"rke.alpha"` when two parts have it. Each row's problem is built in C
from the base with those values put in, as its constructor would (giving
`production_decay` unsets `alpha` and `beta`, `mean` unsets `base`), and
checked by the engine as `ava.solve` checks it: the rows are those of
`ava.solve` on the constructed problems, bit for bit, and no Lua runs per
row. `cases = { name = {...}, ... }` instead of `over` takes the lists
side by side (one row per index, all of one length; every form accepts
it). `results = { "mean_velocity", ... }` keeps only those scalar results
in the rows (every form; default all). threads, keep_profiles, on_error,
progress and Ctrl-C as above.]] },
  { name = "plot", text = [[
`ava.plot{ p1, p2, ..., labels =, quantity = "u"|"rke"|"shear_rate"|"stress",
quantities = {...}, normalise = true|"mean"|"surface", file =, title =,
size =, gnuplot =, quiet = }`: profiles against height through gnuplot;
the file suffix picks the output (`.png`, `.svg`, `.pdf`, `.eps`, `.txt`);
without `file` it draws in the terminal. `NAME.gp` and `NAME.dat` are kept
beside the picture; without gnuplot they are written and the result says
how to render them.]] },
  { name = "csv", text = [[
`ava.csv.read(path, {numbers =, header =, columns =, comment =})` returns
`rows, info` or `nil, "PATH:LINE: reason"`; `ava.csv.write(path, rows,
{columns =, comments =, format =})` writes through a temporary file and a
rename, so an interrupted write never leaves a truncated file.]] },
  { name = "scenario", text = [[
`ava.scenario.options(name, defaults, ...)`: a scenario's `key=value`
arguments read into a copy of `defaults` (numbers checked, integers kept
integers); an unknown key is refused with the list of valid ones.]] },
}
