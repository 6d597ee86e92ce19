D
-- ava.fit: several parameters, sigma, start, bounds, iterations; CSV in DIR.
data.sigma = { 0.1, 0.1, 0.2, 0.2, 0.1 }
print(pcall(ava.fit, { data = data, slope = s, rheology = law, rke = rke, free = { "friction", "production_decay" },
  start = { friction = 0.3 }, bounds = { friction = { 0, 1 }, production_decay = { 0, math.huge } }, max_iterations = 5 }))
print(pcall(ava.fit, { data = data, slope = s, rheology = law, rke = rke, free = { "rke_level", "rke_depth" } }))
print(pcall(ava.fit, { data = data, slope = s, rheology = law, rke = rke, free = { "slip", "angle" } }))
print(pcall(ava.fit, { data = data, slope = s, rheology = ava.bingham{}, free = { "cohesion", "viscosity" } }))
print(ava.csv.write("m.csv", { { z = 0.2, u = 1 }, { z = 0.6, u = 2 }, { z = 1, u = 2.5 } }, { columns = { "z", "u" } }))
print(pcall(ava.fit, { data = "m.csv", slope = s, rheology = law, free = { "friction" } }))
print(pcall(ava.fit, { data = { z = { 0.5, 0.5 }, u = { 1, 1 } }, slope = s, rheology = law, free = { "friction" } }))
print(pcall(ava.fit, { data = data, slope = s, rheology = law, free = { "friction", "friction" } }))
