E
-- ava.column: basal law, heat, R boundaries, initial states, progress, step limits.
local opts = {
  { basal = { friction = 0.1, viscosity = 50 }, conductivity = 0.5, heat_base = { value = 1 } },
  { initial = { u = 1, rke = ava.rke.exponential{ mean = 100, depth = 0.2 } }, rke_top = { value = 0 }, diffusivity = 0.01 },
  { initial = { u = ava.solve{ slope = s, rheology = law, points = 7 } }, beta = 1 },
  { max_steps = 3 }, { tolerance = 0.5, max_step = 0.01 }, { policy = "allow" },
  { progress = function(t, d) return t end, output_every = 0.1 },
}
for i, o in ipairs(opts) do
  o.slope, o.rheology, o.duration, o.cells = s, law, o.duration or 0.3, o.cells or 6
  if o.beta == nil then o.alpha = 0.3 end
  if o.progress == nil then o.progress = false end
  local ok, r, e = pcall(ava.column, o)
  print(i, ok, r, e)
  if ok and r then print(r:snapshot(1), r:at_time(0.1), #r:snapshots(), r.series and #r.series) end
end
