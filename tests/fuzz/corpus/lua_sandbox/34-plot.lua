A
-- ava.plot: quantities, normalisation, files of every suffix, labels; no gnuplot runs.
local q = ava.solve{ slope = s, rheology = ava.bingham{}, points = 6 }
for _, opt in ipairs{
  { p, q, labels = { "a", "b" }, file = "u.png" },
  { p, quantity = "rke", file = "r.svg", title = "R" },
  { p, quantity = "shear_rate", file = "g.pdf", normalise = true },
  { p, quantities = { "u", "stress" }, file = "both.eps", normalise = "mean" },
  { p, file = "t.txt", normalise = "surface", size = { 60, 20 } },
  { p, quantity = "nope" }, { file = "empty.png" }, { p, file = OUTSIDE .. "/o.png" }, { p, quiet = true },
} do
  opt.quiet = true
  local ok, r, e = pcall(ava.plot, opt)
  print(ok, r, e)
end
