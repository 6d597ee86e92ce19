G
-- ava.sweep with its options; its rows' methods.
local r = ava.sweep{ over = { angle = { 20, 30 }, height = ava.sweep.linspace(0.5, 1, 2) }, order = { "height", "angle" },
  keep_profiles = false, progress = function() end,
  run = function(v) return ava.solve{ slope = ava.slope{ angle = v.angle, height = v.height }, rheology = law, points = 4 } end }
print(r, #r, r:column("mean_velocity")[1], #r:columns(), r:write_csv("rows.csv"))
print(ava.sweep{ over = { x = { 1, 2, 3 } }, run = function(v) return v.x * 2 end })
print(ava.sweep{ over = { x = { 1, 2 } }, run = function(v) return { a = v.x, b = "t" } end })
print(pcall(ava.sweep, { over = { x = { 1 } }, run = function() return ava.slope end }))
print(pcall(ava.sweep, { over = { x = { 1 } }, order = { "y" }, run = print }))
print(pcall(ava.sweep.linspace, 0, 1, 1), pcall(ava.sweep.linspace, 0, 1, 0), pcall(ava.sweep.linspace, 0, 0 / 0, 3))
