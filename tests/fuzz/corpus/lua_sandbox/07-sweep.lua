G
-- Prelude 7: sweeps, compare, linspace; run functions that fail.
print(rows, #rows, ava.sweep.linspace(0, 1, 3)[2])
print(ava.compare{ ava.solve{ slope = s, rheology = law, points = 3 },
                   ava.solve{ slope = s, rheology = ava.bingham{}, points = 3 }, labels = { "a", "b" } })
print(pcall(ava.sweep, { over = { angle = { 10, 20 } }, run = function(v) error("run fails") end }))
print(ava.sweep{ over = { angle = { 10, 20 } }, on_error = "record", run = function(v) return nil, "no " .. v.angle end })
print(pcall(ava.sweep, { over = {}, run = print }))
print(pcall(ava.sweep, { over = { angle = 5 }, run = print }))
