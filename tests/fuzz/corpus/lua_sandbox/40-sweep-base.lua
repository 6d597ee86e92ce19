G
-- The base form of ava.sweep: options varied in C, side by side, narrowed rows, bad names.
local b = { slope = s, rheology = law, points = 5 }
print(ava.sweep{ base = b, over = { friction = { 0.1, 0.2 }, angle = { 20, 30 } }, threads = 2 })
print(ava.sweep{ base = b, cases = { ["slope.height"] = { 1, 2 }, points = { 3, 4 } }, results = { "mean_velocity" } })
print(pcall(ava.sweep, { base = b, over = { alpha = { 0.1 } } }))
print(pcall(ava.sweep, { base = b, over = { nope = { 1 } }, keep_profiles = false }))
print(ava.sweep{ base = b, over = { friction = { -1, 0.2 } }, on_error = "record" })
