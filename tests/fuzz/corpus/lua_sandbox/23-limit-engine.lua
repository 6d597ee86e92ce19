P
-- Limits: engine memory and time outside the Lua heap.
local sl = ava.slope{ angle = 30, height = 2 }
print(pcall(ava.solve, { slope = sl, rheology = ava.bingham{}, points = 1e12 }))
print(pcall(ava.solve, { slope = sl, rheology = ava.bingham{}, points = 2^62 }))
local p = ava.solve{ slope = sl, rheology = ava.bingham{}, points = 1e5 }
print(p.mean_velocity, #p.u)
print(pcall(ava.column, { slope = sl, rheology = ava.bingham{}, duration = 1e9, cells = 1e9, progress = false }))
print(pcall(ava.rke.diffusive, { alpha = 0.3, beta = 1, diffusivity = 1, cells = 1e12 }))
